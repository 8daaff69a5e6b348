//! The built-in `15cubes` as Bevy entities: a caster per object (its faces as a mesh about its
//! centre, its albedo), its light as a RectLight, a camera.

use bevy::asset::RenderAssetUsages;
use bevy::camera::Exposure;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use bevy_shadow_dm::ShadowCaster;
use glam::DVec3;
use shadow_dm::{ExactReference, ObjectDesc, Scene, sample_receivers};

/// The room's centre, which the camera orbits.
pub const CENTRE: Vec3 = Vec3::new(0.0, 0.5, 0.0);

/// Where an orbiting camera at these angles and distance is.
pub fn orbit_transform(yaw: f32, pitch: f32, distance: f32) -> Transform {
    let dir = Vec3::new(
        yaw.sin() * pitch.cos(),
        pitch.sin(),
        yaw.cos() * pitch.cos(),
    );
    Transform::from_translation(CENTRE + distance * dir).looking_at(CENTRE, Vec3::Y)
}

fn v(p: DVec3) -> Vec3 {
    Vec3::new(p.x as f32, p.y as f32, p.z as f32)
}

/// An object's faces as one mesh about `centre` (each convex face a fan, flat normals).
fn object_mesh(o: &ObjectDesc, centre: DVec3) -> Mesh {
    let (mut pos, mut nor, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for f in &o.faces {
        let n = (f.vertices[1] - f.vertices[0])
            .cross(f.vertices[2] - f.vertices[0])
            .normalize();
        let base = pos.len() as u32;
        for p in &f.vertices {
            pos.push(v(*p - centre).to_array());
            nor.push(v(n).to_array());
        }
        for k in 1..f.vertices.len() as u32 - 1 {
            idx.extend([base, base + k, base + k + 1]);
        }
    }
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::default(),
    )
    .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, pos)
    .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, nor)
    .with_inserted_indices(Indices::U32(idx))
}

/// Spawns the room's casters, its light and a camera; returns the camera. The light's power
/// is set so that the brightest receiver is about 0.85 under Bevy's default exposure.
pub fn spawn(
    commands: &mut Commands,
    meshes: &mut Assets<Mesh>,
    materials: &mut Assets<StandardMaterial>,
) -> Entity {
    let loaded = engine::scenes::load_builtin("15cubes")
        .expect("a built-in scene")
        .expect("it loads");
    let desc = &loaded.desc;
    for o in &desc.objects {
        let n = o.faces.iter().map(|f| f.vertices.len()).sum::<usize>() as f64;
        let centre = o.faces.iter().flat_map(|f| &f.vertices).sum::<DVec3>() / n;
        let a = o.faces[0].albedo;
        commands.spawn((
            Name::new(o.name.clone()),
            Mesh3d(meshes.add(object_mesh(o, centre))),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: Color::linear_rgb(a[0] as f32, a[1] as f32, a[2] as f32),
                perceptual_roughness: 0.9,
                ..default()
            })),
            Transform::from_translation(v(centre)),
            if o.is_static {
                ShadowCaster::Static
            } else {
                ShadowCaster::Movable
            },
        ));
    }
    // The scene's light, a rectangle counter-clockwise seen from below: its corners are the
    // RectLight's (+x -y), (-x -y), (-x +y), (+x +y) in its local plane, lighting -z.
    let l = &desc.lights[0];
    let (x, y) = (l.vertices[0] - l.vertices[1], l.vertices[2] - l.vertices[1]);
    let centre = l.vertices.iter().sum::<DVec3>() / l.vertices.len() as f64;
    let (w, h) = (x.length(), y.length());
    let rotation = Quat::from_mat3(&Mat3::from_cols(
        v(x.normalize()),
        v(y.normalize()),
        v(x.cross(y).normalize()),
    ));
    // Bevy's default exposure (EV100 9.7): a receiver of albedo a and irradiance E shows
    // a E / π / (1.2 · 2^9.7).
    let scene = Scene::try_new(desc).expect("a valid scene");
    let points = sample_receivers(&scene, 2000, 1);
    let e_max = ExactReference::new(&scene)
        .irradiance_many(&points)
        .into_iter()
        .fold(0.0, f64::max);
    let exposure = 1.0 / (1.2 * 2f64.powf(9.7));
    let k = 0.85 / (0.8 * e_max / std::f64::consts::PI * exposure);
    let radiance = l.radiance * k;
    commands.spawn((
        RectLight {
            width: w as f32,
            height: h as f32,
            intensity: (radiance * std::f64::consts::PI * w * h) as f32,
            color: Color::linear_rgb(l.color[0] as f32, l.color[1] as f32, l.color[2] as f32),
            range: 100.0,
        },
        Transform::from_translation(v(centre)).with_rotation(rotation),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 0.0,
        ..default()
    });
    commands
        .spawn((
            Camera3d::default(),
            Exposure::default(),
            bevy::core_pipeline::tonemapping::Tonemapping::None,
            bevy::render::view::DebandDither::Disabled,
            orbit_transform(0.6, 0.8, 11.0),
        ))
        .id()
}
