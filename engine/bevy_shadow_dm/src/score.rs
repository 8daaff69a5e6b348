//! The irradiance the plugin handed to Bevy's meshes, scored against the exact reference `E*`
//! with every caster where it is now (DESIGN's one measure of accuracy).

use std::collections::HashMap;

use bevy::mesh::{Indices, VertexAttributeValues};
use bevy::prelude::*;
use glam::{DVec2, DVec3};
use shadow_dm::{AccuracyReport, ExactReference, FaceId, evaluate, sample_receivers};

use crate::receivers::Receivers;
use crate::{ShadowDm, irradiance};

/// A receiver mesh's triangles in its plane (2D) with their vertex irradiance.
struct Flat {
    axes: (usize, usize),
    triangles: Vec<([DVec2; 3], [f64; 3])>,
}

impl Flat {
    fn new(mesh: &Mesh, normal: DVec3) -> Option<Flat> {
        let Ok(VertexAttributeValues::Float32x3(p)) = mesh.try_attribute(Mesh::ATTRIBUTE_POSITION)
        else {
            return None;
        };
        let e = irradiance(mesh)?;
        let idx: Vec<usize> = match mesh.try_indices_option().ok()?? {
            Indices::U32(i) => i.iter().map(|&k| k as usize).collect(),
            Indices::U16(i) => i.iter().map(|&k| k as usize).collect(),
        };
        let n = normal.abs();
        let axes = if n.x >= n.y && n.x >= n.z {
            (1, 2)
        } else if n.y >= n.z {
            (2, 0)
        } else {
            (0, 1)
        };
        let flat = |k: usize| DVec2::new(p[k][axes.0] as f64, p[k][axes.1] as f64);
        let triangles = idx
            .chunks_exact(3)
            .map(|t| {
                (
                    [flat(t[0]), flat(t[1]), flat(t[2])],
                    [e[t[0]] as f64, e[t[1]] as f64, e[t[2]] as f64],
                )
            })
            .collect();
        Some(Flat { axes, triangles })
    }

    /// The mesh's value at `p` (linear over the triangle holding it; the nearest triangle's,
    /// extended, for a point just outside every one).
    fn value(&self, p: DVec3) -> f64 {
        let q = DVec2::new(p[self.axes.0], p[self.axes.1]);
        let mut best = (f64::NEG_INFINITY, 0.0);
        for ([a, b, c], v) in &self.triangles {
            let d = (b - a).perp_dot(c - a);
            if d == 0.0 {
                continue;
            }
            let l1 = (c - b).perp_dot(q - b) / d;
            let l2 = (a - c).perp_dot(q - c) / d;
            let l3 = 1.0 - l1 - l2;
            let inside = l1.min(l2).min(l3);
            if inside > best.0 {
                best = (inside, l1 * v[0] + l2 * v[1] + l3 * v[2]);
                if inside >= 0.0 {
                    break;
                }
            }
        }
        best.1
    }
}

/// The receiver meshes' irradiance at `n` points (uniform by area over the receivers, from
/// `seed`) against `E*` there, with every caster where it is now; `None` before the plugin
/// has a scene. Work still under way off the frame is what the frame shows meanwhile, so it is
/// scored as shown.
pub fn accuracy(world: &World, n: usize, seed: u64) -> Option<AccuracyReport> {
    let dm = world.resource::<ShadowDm>();
    let sw = dm.app()?.world.resource::<engine::prelude::ShadowWorld>();
    let scene = &sw.scene;
    let receivers = world.resource::<Receivers>();
    let meshes = world.resource::<Assets<Mesh>>();
    let flats: HashMap<FaceId, Flat> = receivers
        .meshes()
        .filter_map(|(f, h)| {
            let m = meshes.get(h)?;
            Some((f, Flat::new(m, scene.face(f).plane.normal)?))
        })
        .collect();
    let points = sample_receivers(scene, n, seed);
    let reference = ExactReference::new(scene);
    Some(evaluate(&reference, &points, |p| {
        p.face
            .and_then(|f| flats.get(&f))
            .map_or(0.0, |m| m.value(p.position))
    }))
}
