//! Bevy's meshes, transforms and lights as the engine's objects, transforms and lights.

use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology, VertexAttributeValues};
use bevy::prelude::*;
use engine::scene_io::{ExportMesh, MeshFaces};
use glam::{DAffine3, DMat4, DVec3};
use shadow_dm::LightDesc;

use crate::ShadowLight;

/// A `GlobalTransform` in `f64` (the engine's glam), if every entry is finite.
pub(crate) fn affine(g: &GlobalTransform) -> Option<DAffine3> {
    let m = g.to_matrix().to_cols_array().map(f64::from);
    m.iter()
        .all(|c| c.is_finite())
        .then(|| DAffine3::from_mat4(DMat4::from_cols_array(&m)))
}

/// Why a caster's mesh gives no faces.
pub(crate) fn mesh_faces(mesh: &Mesh) -> Result<MeshFaces, String> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(format!(
            "its mesh is a {:?}, not a triangle list",
            mesh.primitive_topology()
        ));
    }
    let positions = match mesh.try_attribute(Mesh::ATTRIBUTE_POSITION) {
        Ok(VertexAttributeValues::Float32x3(p)) => p,
        Ok(_) => return Err("its mesh's positions are not float vec3".into()),
        Err(e) => return Err(format!("its mesh's positions cannot be read ({e})")),
    };
    if let Some(i) = positions
        .iter()
        .position(|p| !p.iter().all(|c| c.is_finite()))
    {
        return Err(format!("vertex {i} of its mesh is not finite"));
    }
    let index: Vec<u32> = match mesh.try_indices_option() {
        Ok(Some(Indices::U16(i))) => i.iter().map(|&k| k as u32).collect(),
        Ok(Some(Indices::U32(i))) => i.clone(),
        Ok(None) => (0..positions.len() as u32).collect(),
        Err(e) => return Err(format!("its mesh's indices cannot be read ({e})")),
    };
    if let Some(&bad) = index.iter().find(|&&i| i as usize >= positions.len()) {
        return Err(format!("index {bad} of its mesh is out of range"));
    }
    let triangles: Vec<[u32; 3]> = index.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
    if triangles.is_empty() {
        return Err("its mesh has no triangles".into());
    }
    let faces = MeshFaces::new(positions, &triangles);
    if faces.merged.faces.is_empty() {
        return Err(format!(
            "its mesh's {} triangles are all degenerate",
            triangles.len()
        ));
    }
    Ok(faces)
}

/// A colour as the engine takes it: linear RGB scaled to a largest component of 1, and that
/// component (0 for black).
fn color_and_scale(c: Color) -> ([f64; 3], f64) {
    let l = c.to_linear();
    let rgb = [l.red as f64, l.green as f64, l.blue as f64];
    let m = rgb.iter().copied().fold(0.0, f64::max);
    if m > 0.0 && m.is_finite() {
        (rgb.map(|v| v / m), m)
    } else {
        ([1.0; 3], 0.0)
    }
}

/// A `RectLight` at `g` as the engine's light: its rectangle (the entity's local XY plane,
/// lighting its -Z side), and the radiance of a one-sided Lambertian emitter of its power,
/// `L = Φ / (π A)` (Φ the intensity in lumens, `A` the rectangle's area as placed): Bevy's own
/// conversion, so that the exact term and Bevy's unshadowed one agree in the open.
pub(crate) fn rect_light(light: &RectLight, g: &GlobalTransform) -> Result<LightDesc, String> {
    let a = affine(g).ok_or("its transform is not finite")?;
    let (w, h) = (light.width as f64, light.height as f64);
    if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
        return Err(format!(
            "it is {w} x {h}: a RectLight needs a width and a height above 0"
        ));
    }
    let local = [(0.5, -0.5), (-0.5, -0.5), (-0.5, 0.5), (0.5, 0.5)];
    let vertices: Vec<DVec3> = local
        .iter()
        .map(|&(x, y)| a.transform_point3(DVec3::new(x * w, y * h, 0.0)))
        .collect();
    let area = (vertices[1] - vertices[0])
        .cross(vertices[3] - vertices[0])
        .length();
    let phi = light.intensity as f64;
    if !(phi.is_finite() && phi >= 0.0) {
        return Err(format!("its intensity is {phi} lm"));
    }
    let (color, m) = color_and_scale(light.color);
    Ok(LightDesc {
        vertices,
        radiance: m * phi / (std::f64::consts::PI * area),
        color,
    })
}

/// A [`ShadowLight`] at `g` as the engine's light.
pub(crate) fn polygon_light(light: &ShadowLight, g: &GlobalTransform) -> Result<LightDesc, String> {
    let a = affine(g).ok_or("its transform is not finite")?;
    let r = light.radiance as f64;
    if !(r.is_finite() && r >= 0.0) {
        return Err(format!("its radiance is {r}"));
    }
    let (color, m) = color_and_scale(light.color);
    Ok(LightDesc {
        vertices: light
            .vertices
            .iter()
            .map(|v| a.transform_point3(DVec3::new(v.x as f64, v.y as f64, v.z as f64)))
            .collect(),
        radiance: m * r,
        color,
    })
}

/// A receiver's buffer as a Bevy mesh: positions, normals, and its exact irradiance in the
/// vertex colour ([`crate::irradiance`]).
pub(crate) fn receiver_mesh(m: &ExportMesh) -> Mesh {
    let colors: Vec<[f32; 4]> = m.irradiance.iter().map(|&e| [e, e, e, 1.0]).collect();
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, m.positions.clone())
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, m.normals.clone())
    .with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, colors)
    .with_inserted_indices(Indices::U32(m.indices.clone()))
}
