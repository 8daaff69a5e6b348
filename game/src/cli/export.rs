//! `game export`: every object, a primitive per face, each receiving face a triangle mesh with
//! exact per-vertex irradiance (the others at 0); loads back as the same scene.

use std::path::PathBuf;

use anyhow::{Context, Result, ensure};
use engine::scene_io::{ExportMesh, ExportObject, export_objects, write_irradiance_glb};
use glam::DVec3;
use rayon::prelude::*;
use shadow_dm::{ExactReference, Face, FaceId, LightDesc, SamplePoint, Scene};

use crate::common;

/// Arguments of `game export`.
#[derive(clap::Args, Clone, Debug)]
pub struct ExportArgs {
    /// A glTF/GLB file, or the name of a built-in scene.
    #[arg(long)]
    pub scene: String,
    /// Output .glb.
    #[arg(long)]
    pub out: PathBuf,
    /// `dm`: the discontinuity mesh (refined), with its exact vertex values; `grid`: a
    /// uniform grid per face with exact values at its vertices.
    #[arg(long, value_enum, default_value_t = ExportSource::Dm)]
    pub method: ExportSource,
    /// Grid resolution per face for `--method grid`: N x N cells on quads, N subdivisions of
    /// each fan triangle on other faces.
    #[arg(long, default_value_t = 8)]
    pub grid: u32,
    /// With `--method dm`: no refinement.
    #[arg(long)]
    pub no_refine: bool,
    /// Translate object NAME by (X, Y, Z) through the incremental path before exporting
    /// ("NAME=X,Y,Z"; repeatable; applied in order).
    #[arg(long = "move", value_parser = crate::args::parse_move)]
    pub moves: Vec<(String, DVec3)>,
    /// Drag object NAME by (X, Y, Z) in 20 small steps (extremal detail), then release
    /// ("NAME=X,Y,Z"; repeatable).
    #[arg(long = "drag", value_parser = crate::args::parse_move)]
    pub drags: Vec<(String, DVec3)>,
    /// Do not release the last drag: export the mesh as it is during the drag.
    #[arg(long)]
    pub no_release: bool,
    /// With `--method dm`: check the mesh against the exact reference before writing it
    /// (every umbra cell dark inside, every vertex value exact); a violation ends the run with
    /// an error naming the receiver, the cell, its class and its occluders, and writes nothing.
    #[arg(long)]
    pub check: bool,
    /// With `--method dm`: how vertex values and refinement probes are computed, `kernel`
    /// (the evaluation kernel, the default) or `general` (the exact reference's path).
    #[arg(long, value_enum, default_value_t = crate::common::EvaluationArg::Kernel)]
    pub evaluation: crate::common::EvaluationArg,
}

/// What to export.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportSource {
    /// The discontinuity mesh.
    Dm,
    /// A uniform grid per face.
    Grid,
}

/// Every object with the discontinuity mesh's triangles on each receiving face, a vertex per
/// distinct corner value (corners on either side of a contact edge carry different values).
pub fn dm_objects(scene: &Scene, dm: &shadow_dm::DiscontinuityMesh) -> Vec<ExportObject> {
    let mut lit: std::collections::HashMap<FaceId, ExportMesh> = dm
        .receivers()
        .map(|r| (r.face(), engine::lit_mesh::receiver_mesh(scene, r)))
        .collect();
    export_objects(scene, |f| lit.remove(&f))
}

/// A uniform grid on a face: vertices and triangles.
pub fn face_grid(face: &Face, n: u32) -> (Vec<DVec3>, Vec<u32>) {
    let n = n as usize;
    let mut pos = Vec::new();
    let mut idx = Vec::new();
    let v = &face.vertices;
    if v.len() == 4 {
        for j in 0..=n {
            for i in 0..=n {
                let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
                let a = v[0].lerp(v[1], s);
                let b = v[3].lerp(v[2], s);
                pos.push(a.lerp(b, t));
            }
        }
        let w = (n + 1) as u32;
        for j in 0..n as u32 {
            for i in 0..n as u32 {
                let k = j * w + i;
                idx.extend_from_slice(&[k, k + 1, k + w + 1, k, k + w + 1, k + w]);
            }
        }
    } else {
        for t in 1..v.len() - 1 {
            let (a, b, c) = (v[0], v[t], v[t + 1]);
            let base = pos.len() as u32;
            // Rows j = 0..=n from edge a-b towards c; row j has n - j + 1 points.
            let mut row_start = Vec::new();
            for j in 0..=n {
                row_start.push(pos.len() as u32 - base);
                for i in 0..=(n - j) {
                    let (u, w) = (i as f64 / n as f64, j as f64 / n as f64);
                    pos.push(a + (b - a) * u + (c - a) * w);
                }
            }
            for j in 0..n {
                let (r0, r1) = (row_start[j] + base, row_start[j + 1] + base);
                for i in 0..(n - j) as u32 {
                    idx.extend_from_slice(&[r0 + i, r0 + i + 1, r1 + i]);
                    if i + 1 < (n - j) as u32 {
                        idx.extend_from_slice(&[r0 + i + 1, r1 + i + 1, r1 + i]);
                    }
                }
            }
        }
    }
    (pos, idx)
}

/// Every object with a grid on each receiving face and `E*` at each grid vertex.
pub fn grid_objects(scene: &Scene, reference: &ExactReference, grid: u32) -> Vec<ExportObject> {
    let receivers: Vec<FaceId> = scene.receivers().collect();
    let pb = common::progress(receivers.len() as u64, "exact irradiance");
    let meshes: Vec<(FaceId, ExportMesh)> = receivers
        .par_iter()
        .map(|&f| {
            let face = scene.face(f);
            let (pos, idx) = face_grid(face, grid);
            let points: Vec<SamplePoint> = pos
                .iter()
                .map(|&p| SamplePoint {
                    face: Some(f),
                    position: p,
                    normal: face.plane.normal,
                })
                .collect();
            let mut scratch = shadow_dm::ReferenceScratch::default();
            let e: Vec<f32> = points
                .iter()
                .map(|p| reference.irradiance_with_scratch(p, &mut scratch).0 as f32)
                .collect();
            pb.inc(1);
            let obj = scene.object(face.object);
            let local = f.0 - obj.first_face;
            let n = face.plane.normal.as_vec3().to_array();
            let mesh = ExportMesh {
                name: format!("{}/face{}", obj.name, local),
                positions: pos.iter().map(|p| p.as_vec3().to_array()).collect(),
                normals: vec![n; pos.len()],
                irradiance: e,
                indices: idx,
                albedo: face.albedo,
                polygon: engine::lit_mesh::face_polygon(scene, f),
            };
            (f, mesh)
        })
        .collect();
    pb.finish_and_clear();
    let mut lit: std::collections::HashMap<FaceId, ExportMesh> = meshes.into_iter().collect();
    export_objects(scene, |f| lit.remove(&f))
}

/// Runs `game export`.
pub fn run(a: &ExportArgs) -> Result<()> {
    ensure!(
        a.grid >= 1 && a.grid <= 1024,
        "--grid must be between 1 and 1024"
    );
    ensure!(
        !a.check || a.method == ExportSource::Dm,
        "--check checks the discontinuity mesh: it needs --method dm"
    );
    let mut l = common::load(&a.scene)?;
    common::check_writable(&a.out)?;
    // Check the names before any work.
    let moves = common::canonical_moves(&l.scene, &a.moves).with_context(|| l.label.clone())?;
    let drags = common::canonical_moves(&l.scene, &a.drags).with_context(|| l.label.clone())?;
    let start = std::time::Instant::now();
    let objects = match a.method {
        ExportSource::Grid => {
            for (name, d) in moves.iter().chain(&drags) {
                let id = l.scene.object_by_name(name).expect("checked");
                let t = glam::DAffine3::from_translation(*d) * l.scene.object(id).transform;
                l.scene
                    .try_set_transform(id, t)
                    .with_context(|| format!("moving '{name}'"))?;
            }
            grid_objects(&l.scene, &ExactReference::new(&l.scene), a.grid)
        }
        ExportSource::Dm => {
            let mut opts = shadow_dm::DmOptions {
                evaluation: a.evaluation.into(),
                ..Default::default()
            };
            if a.no_refine {
                opts.refine = None;
            }
            let label = l.label.clone();
            let scene = &mut l.scene;
            let mut dm = crate::common::build_watched(scene, opts, None, &label)?;
            for (name, d) in &moves {
                let id = scene.object_by_name(name).expect("checked");
                let t = glam::DAffine3::from_translation(*d) * scene.object(id).transform;
                scene
                    .try_set_transform(id, t)
                    .with_context(|| format!("moving '{name}'"))?;
                dm.update_object(scene, id, shadow_dm::Detail::Full);
            }
            for (k, (name, d)) in drags.iter().enumerate() {
                let id = scene.object_by_name(name).expect("checked");
                let start = scene.object(id).transform;
                const STEPS: usize = 20;
                for s in 1..=STEPS {
                    let t =
                        glam::DAffine3::from_translation(*d * (s as f64 / STEPS as f64)) * start;
                    scene
                        .try_set_transform(id, t)
                        .with_context(|| format!("dragging '{name}'"))?;
                    dm.update_object(scene, id, shadow_dm::Detail::Extremal);
                }
                if !(a.no_release && k + 1 == drags.len()) {
                    dm.update_object(scene, id, shadow_dm::Detail::Full);
                }
            }
            if a.check {
                common::check_mesh(&dm, &ExactReference::new(scene))?;
            }
            dm_objects(scene, &dm)
        }
    };
    let faces = objects.iter().flat_map(|o| &o.faces);
    let points: usize = faces.clone().map(|m| m.positions.len()).sum();
    let receiving = l.scene.receivers().count();
    let secs = start.elapsed().as_secs_f64();
    let lights: Vec<LightDesc> = (0..l.scene.lights().len())
        .map(|i| l.scene.light_desc(i))
        .collect();
    write_irradiance_glb(&objects, &lights, &a.out)
        .with_context(|| format!("{}: cannot write", a.out.display()))?;
    println!(
        "{}: {} objects, {} faces ({} receiving), {} vertices with exact irradiance ({:?}, {:.2} s)",
        a.out.display(),
        objects.len(),
        faces.count(),
        receiving,
        points,
        a.method,
        secs
    );
    Ok(())
}
