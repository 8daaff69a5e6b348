//! Casters and lights into the engine's shadow system, and its frame.

use std::collections::{HashMap, HashSet};
use std::time::Instant;

use bevy::prelude::*;
use engine::prelude::{
    AreaLight, DespawnObject, DragEnd, DragStart, LightIndex, ObjectName, ShadowApp, SpawnObject,
    Transform as EngineTransform,
};
use engine::scene_io::MeshFaces;
use glam::{DAffine3, DMat4};
use shadow_dm::{FaceDesc, LightDesc, ObjectDesc, ObjectId, Scene, SceneDesc};

use crate::convert::{affine, mesh_faces, polygon_light, rect_light};
use crate::material::{ExactDiffuse, ExactMaterial};
use crate::{Dragging, ShadowCaster, ShadowDmSettings, ShadowDmStats, ShadowLight};

/// The shadow system inside the Bevy app: the engine's own world (its scene, mesh, vertex
/// buffers and work off the frame), and which Bevy entity is which of its objects and lights.
#[derive(Resource, Default)]
pub struct ShadowDm {
    app: Option<ShadowApp>,
    casters: HashMap<Entity, Caster>,
    by_name: HashMap<String, Entity>,
    /// The lights' entities, in the engine's order, and their last valid descriptions.
    lights: Vec<(Entity, LightDesc)>,
    /// Entities whose problem was logged (each once).
    warned: HashSet<Entity>,
    /// Casters whose mesh gives no faces.
    ignored: HashSet<Entity>,
    /// The engine was made anew (or dropped) this frame: every receiver mesh is made again.
    pub(crate) rebuilt: bool,
    tint: Vec4,
}

/// A caster the engine has (or is about to spawn).
struct Caster {
    name: String,
    faces: MeshFaces,
    albedo: [f64; 3],
    movable: bool,
    /// Its transform where the engine's faces rest, and the last one sent.
    rest: DAffine3,
    last: DAffine3,
    /// Its entity in the engine's world, once there.
    engine: Option<Entity>,
    dragging: bool,
    pub(crate) material: Handle<ExactMaterial>,
}

impl Caster {
    fn desc(&self, at: &DAffine3) -> ObjectDesc {
        let albedo = self.albedo;
        ObjectDesc {
            name: self.name.clone(),
            faces: self
                .faces
                .placed(&DMat4::from(*at))
                .into_iter()
                .map(|vertices| FaceDesc { vertices, albedo })
                .collect(),
            is_static: !self.movable,
        }
    }
}

impl ShadowDm {
    /// The engine's app (its world holds `ShadowWorld`, `VertexBuffers`, `ShadowFrame`), once
    /// there is a caster and a light.
    pub fn app(&self) -> Option<&ShadowApp> {
        self.app.as_ref()
    }

    /// The engine's app, to change (say, to complete the work off the frame before a score).
    pub fn app_mut(&mut self) -> Option<&mut ShadowApp> {
        self.app.as_mut()
    }

    /// The caster entity of an object of the engine's scene.
    pub fn caster_of(&self, object: ObjectId) -> Option<Entity> {
        let sw = self
            .app
            .as_ref()?
            .world
            .resource::<engine::prelude::ShadowWorld>();
        let name = &sw.scene.objects().get(object.0 as usize)?.name;
        self.by_name.get(name).copied()
    }

    /// The object of the engine's scene that a caster is.
    pub fn object_of(&self, caster: Entity) -> Option<ObjectId> {
        let sw = self
            .app
            .as_ref()?
            .world
            .resource::<engine::prelude::ShadowWorld>();
        sw.scene.object_by_name(&self.casters.get(&caster)?.name)
    }

    pub(crate) fn material_of(&self, caster: Entity) -> Option<Handle<ExactMaterial>> {
        self.casters.get(&caster).map(|c| c.material.clone())
    }

    /// Logs `why` for `e`, the first time only.
    fn warn(&mut self, e: Entity, what: &str, why: &str) {
        if self.warned.insert(e) {
            warn!("bevy_shadow_dm: {what} {e} is ignored: {why}");
        }
    }
}

/// What the plugin reads of a caster.
type CasterData = (
    Entity,
    &'static ShadowCaster,
    &'static Mesh3d,
    &'static GlobalTransform,
    Option<&'static MeshMaterial3d<StandardMaterial>>,
    Option<&'static Name>,
    Has<Dragging>,
);

/// The casters and lights as this frame has them.
#[derive(bevy::ecs::system::SystemParam)]
pub(crate) struct Inputs<'w, 's> {
    casters: Query<'w, 's, CasterData>,
    rects: Query<'w, 's, (Entity, &'static RectLight, &'static GlobalTransform)>,
    polygons: Query<'w, 's, (Entity, &'static ShadowLight, &'static GlobalTransform)>,
    removed: RemovedComponents<'w, 's, ShadowCaster>,
    meshes: Res<'w, Assets<Mesh>>,
    standard: Res<'w, Assets<StandardMaterial>>,
}

/// Casters and lights into the engine, and the engine's frame.
pub(crate) fn sync(
    mut dm: ResMut<ShadowDm>,
    settings: Res<ShadowDmSettings>,
    mut stats: ResMut<ShadowDmStats>,
    mut inputs: Inputs,
    mut materials: ResMut<Assets<ExactMaterial>>,
    mut commands: Commands,
) {
    let t0 = Instant::now();
    dm.rebuilt = false;
    let lights = current_lights(&mut dm, &inputs);
    let removed: Vec<Entity> = inputs.removed.read().collect();
    for e in removed {
        if let Some(c) = dm.casters.remove(&e) {
            dm.by_name.remove(&c.name);
            if let (Some(app), Some(x)) = (dm.app.as_mut(), c.engine) {
                app.send(DespawnObject(x));
            }
            if let Ok(mut ec) = commands.get_entity(e) {
                ec.insert(Visibility::Inherited);
            }
        }
        dm.ignored.remove(&e);
    }
    let new = new_casters(&mut dm, &inputs, &mut materials, &mut commands);
    let lights_changed =
        lights.len() != dm.lights.len() || lights.iter().zip(&dm.lights).any(|(a, b)| a.0 != b.0);
    if dm.app.is_none() || lights_changed {
        rebuild(&mut dm, &settings, lights);
    } else {
        for e in new {
            let c = &dm.casters[&e];
            let desc = c.desc(&c.rest);
            if let Some(app) = dm.app.as_mut() {
                app.send(SpawnObject {
                    desc,
                    transform: EngineTransform::default(),
                });
            }
        }
        update_lights(&mut dm, lights);
        moves_and_drags(&mut dm, &inputs);
    }
    update_tint(&mut dm, &mut materials);
    if let Some(app) = dm.app.as_mut() {
        app.frame();
        for r in &app
            .world
            .resource::<engine::prelude::ShadowFrame>()
            .rejected
        {
            warn!("bevy_shadow_dm: the shadow system refused a change: {r}");
        }
    }
    find_engine_entities(&mut dm);
    stats.time = t0.elapsed();
}

/// The valid lights, sorted by entity; a light whose description is invalid keeps its last
/// valid one (logged once), a new invalid one is left out.
fn current_lights(dm: &mut ShadowDm, inputs: &Inputs) -> Vec<(Entity, LightDesc)> {
    let mut found: Vec<(Entity, Result<LightDesc, String>)> = inputs
        .rects
        .iter()
        .map(|(e, l, g)| (e, rect_light(l, g)))
        .chain(
            inputs
                .polygons
                .iter()
                .map(|(e, l, g)| (e, polygon_light(l, g))),
        )
        .collect();
    found.sort_by_key(|(e, _)| *e);
    let mut out = Vec::new();
    for (e, d) in found {
        match d {
            Ok(d) => out.push((e, d)),
            Err(why) => {
                dm.warn(e, "light", &why);
                if let Some((_, last)) = dm.lights.iter().find(|(x, _)| *x == e) {
                    out.push((e, last.clone()));
                }
            }
        }
    }
    out
}

/// Casters seen for the first time whose mesh is loaded: their faces, and their own mesh
/// hidden (the receivers draw them). One whose mesh gives no faces is logged and ignored.
fn new_casters(
    dm: &mut ShadowDm,
    inputs: &Inputs,
    materials: &mut Assets<ExactMaterial>,
    commands: &mut Commands,
) -> Vec<Entity> {
    let mut new = Vec::new();
    for (e, kind, mesh, g, material, name, _) in &inputs.casters {
        if dm.casters.contains_key(&e) || dm.ignored.contains(&e) {
            continue;
        }
        let Some(mesh) = inputs.meshes.get(&mesh.0) else {
            continue; // not loaded yet
        };
        let faces = match mesh_faces(mesh) {
            Ok(f) => f,
            Err(why) => {
                dm.warn(e, "caster", &why);
                dm.ignored.insert(e);
                continue;
            }
        };
        let Some(at) = affine(g) else {
            dm.warn(e, "caster", "its transform is not finite");
            continue;
        };
        let base = material
            .and_then(|m| inputs.standard.get(&m.0))
            .cloned()
            .unwrap_or_else(|| StandardMaterial::from_color(Color::srgb(0.8, 0.8, 0.8)));
        let c = base.base_color.to_linear();
        let name = format!("{}#{}", name.map_or("caster", |n| n.as_str()), e.to_bits());
        let caster = Caster {
            name: name.clone(),
            faces,
            albedo: [c.red as f64, c.green as f64, c.blue as f64],
            movable: *kind == ShadowCaster::Movable,
            rest: at,
            last: at,
            engine: None,
            dragging: false,
            material: materials.add(ExactMaterial {
                base,
                extension: ExactDiffuse { tint: dm.tint },
            }),
        };
        dm.by_name.insert(name, e);
        dm.casters.insert(e, caster);
        commands.entity(e).insert(Visibility::Hidden);
        new.push(e);
    }
    new
}

/// The engine made anew from every caster where it is now and `lights` (none without a
/// caster and a light, or if the scene is refused: logged).
fn rebuild(dm: &mut ShadowDm, settings: &ShadowDmSettings, lights: Vec<(Entity, LightDesc)>) {
    dm.rebuilt = true;
    dm.app = None;
    dm.lights = lights;
    if dm.lights.is_empty() || dm.casters.is_empty() {
        return;
    }
    let mut order: Vec<Entity> = dm.casters.keys().copied().collect();
    order.sort();
    let mut objects = Vec::new();
    for e in &order {
        let c = dm.casters.get_mut(e).expect("a caster");
        c.rest = c.last;
        c.engine = None;
        c.dragging = false; // sent again once the engine has it
        objects.push(c.desc(&c.rest));
    }
    let desc = SceneDesc {
        objects,
        lights: dm.lights.iter().map(|(_, d)| d.clone()).collect(),
    };
    let scene = match Scene::try_new(&desc) {
        Ok(s) => s,
        Err(e) => {
            error!("bevy_shadow_dm: the scene of the casters and lights is refused: {e}");
            return;
        }
    };
    let mut app = ShadowApp::new(scene, settings.options);
    app.world.insert_resource(settings.budget);
    app.start();
    dm.app = Some(app);
    find_engine_entities(dm);
}

/// A light moved, resized or recoloured: that light of the engine's scene replaced.
fn update_lights(dm: &mut ShadowDm, lights: Vec<(Entity, LightDesc)>) {
    let Some(app) = dm.app.as_mut() else {
        return;
    };
    let mut q = app.world.query::<(&LightIndex, &mut AreaLight)>();
    for (i, mut l) in q.iter_mut(&mut app.world) {
        if let Some((_, d)) = lights.get(i.0)
            && l.0 != *d
        {
            l.0 = d.clone();
        }
    }
    dm.lights = lights;
}

/// Moved casters' transforms, and drags started and ended.
fn moves_and_drags(dm: &mut ShadowDm, inputs: &Inputs) {
    let mut warn = Vec::new();
    let ShadowDm { app, casters, .. } = dm;
    let Some(app) = app.as_mut() else {
        return;
    };
    for (e, _, _, g, _, _, dragging) in &inputs.casters {
        let Some(c) = casters.get_mut(&e) else {
            continue;
        };
        let Some(x) = c.engine else {
            continue; // spawned next frame
        };
        let dragging = dragging && c.movable;
        if dragging && !c.dragging {
            app.send(DragStart(x));
        }
        match affine(g) {
            Some(at) if at != c.last => {
                if c.movable {
                    let t = EngineTransform::from_affine(&(at * c.rest.inverse()));
                    if let Some(mut tr) = app.world.get_mut::<EngineTransform>(x) {
                        *tr = t;
                    }
                    c.last = at;
                } else {
                    warn.push((e, "a static caster moved: the move"));
                }
            }
            Some(_) => {}
            None => warn.push((e, "its transform is not finite: the move")),
        }
        if !dragging && c.dragging {
            app.send(DragEnd(x));
        }
        c.dragging = dragging;
    }
    for (e, why) in warn {
        dm.warn(e, "caster", why);
    }
}

/// The exact materials' colour: the lights' colours weighted by their radiance.
fn update_tint(dm: &mut ShadowDm, materials: &mut Assets<ExactMaterial>) {
    let (mut sum, mut w) = ([0.0f64; 3], 0.0);
    for (_, l) in &dm.lights {
        for (s, c) in sum.iter_mut().zip(l.color) {
            *s += l.radiance * c;
        }
        w += l.radiance;
    }
    let tint = if w > 0.0 {
        Vec4::new(
            (sum[0] / w) as f32,
            (sum[1] / w) as f32,
            (sum[2] / w) as f32,
            1.0,
        )
    } else {
        Vec4::ONE
    };
    if tint != dm.tint {
        dm.tint = tint;
        for c in dm.casters.values() {
            if let Some(mut m) = materials.get_mut(&c.material) {
                m.extension.tint = tint;
            }
        }
    }
}

/// Each caster's entity in the engine's world, once the engine has spawned it.
fn find_engine_entities(dm: &mut ShadowDm) {
    let ShadowDm {
        app,
        casters,
        by_name,
        ..
    } = dm;
    let Some(app) = app.as_mut() else {
        return;
    };
    if casters.values().all(|c| c.engine.is_some()) {
        return;
    }
    let mut q = app.world.query::<(Entity, &ObjectName)>();
    for (x, n) in q.iter(&app.world) {
        if let Some(e) = by_name.get(&n.0)
            && let Some(c) = casters.get_mut(e)
        {
            c.engine = Some(x);
        }
    }
}
