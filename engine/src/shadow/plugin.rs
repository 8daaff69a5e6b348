//! A ready-made world and schedules for the shadow system.

use bevy_ecs::message::Messages;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::Schedule;
use shadow_dm::{DiscontinuityMesh, DmOptions, Scene};

use super::components::*;
use super::systems::*;

/// A world with the shadow system: schedules `startup` (once), `update` (your systems: input,
/// animation), `shadow` (drag messages, spawns and despawns, the shadow system) and `buffers`
/// (the vertex buffers), run in that order by [`ShadowApp::frame`].
pub struct ShadowApp {
    /// The world.
    pub world: World,
    /// Run once, by the first frame.
    pub startup: Schedule,
    /// Your systems.
    pub update: Schedule,
    /// The shadow systems.
    pub shadow: Schedule,
    /// The vertex buffers.
    pub buffers: Schedule,
    started: bool,
}

/// Adds the shadow system's resources and messages to `world`, with `scene` and its mesh, and
/// one entity per object.
pub fn add_shadow_resources(world: &mut World, scene: Scene, opts: DmOptions) {
    let dm = DiscontinuityMesh::build(&scene, opts);
    for (i, o) in scene.objects().iter().enumerate() {
        let mut e = world.spawn((
            ShadowObject(shadow_dm::ObjectId(i as u32)),
            ObjectName(o.name.clone()),
            Transform::default(),
        ));
        if o.is_static {
            e.insert(Static);
        } else {
            e.insert(Draggable);
        }
    }
    let light = scene.light();
    world.spawn(AreaLight(shadow_dm::LightDesc {
        vertices: light.vertices.clone(),
        radiance: light.radiance,
        color: light.color,
    }));
    world.insert_resource(ShadowWorld { scene, dm });
    world.init_resource::<ShadowFrame>();
    world.init_resource::<VertexBuffers>();
    world.init_resource::<Released>();
    world.init_resource::<Messages<DragStart>>();
    world.init_resource::<Messages<DragEnd>>();
    world.init_resource::<Messages<SpawnObject>>();
    world.init_resource::<Messages<DespawnObject>>();
}

/// Adds the shadow systems to `schedule`, in order.
pub fn add_shadow_systems(schedule: &mut Schedule) {
    schedule.add_systems((drag_messages, spawn_and_despawn, shadow_system).chain());
}

impl ShadowApp {
    /// The app for `scene`.
    pub fn new(scene: Scene, opts: DmOptions) -> ShadowApp {
        let mut world = World::new();
        add_shadow_resources(&mut world, scene, opts);
        let mut startup = Schedule::default();
        startup.add_systems(all_vertex_buffers);
        let mut shadow = Schedule::default();
        add_shadow_systems(&mut shadow);
        let mut buffers = Schedule::default();
        buffers.add_systems(vertex_buffers);
        ShadowApp {
            world,
            startup,
            update: Schedule::default(),
            shadow,
            buffers,
            started: false,
        }
    }

    /// One frame: startup (the first time), update, shadow, buffers; then the message queues
    /// advance.
    pub fn frame(&mut self) {
        if !self.started {
            self.startup.run(&mut self.world);
            self.started = true;
        }
        {
            let mut f = self.world.resource_mut::<ShadowFrame>();
            f.updates.clear();
            f.changed.clear();
            f.rejected.clear();
        }
        self.update.run(&mut self.world);
        self.shadow.run(&mut self.world);
        self.buffers.run(&mut self.world);
        self.world.resource_mut::<Messages<DragStart>>().update();
        self.world.resource_mut::<Messages<DragEnd>>().update();
        self.world.resource_mut::<Messages<SpawnObject>>().update();
        self.world
            .resource_mut::<Messages<DespawnObject>>()
            .update();
    }

    /// The entity of the object named `name`.
    pub fn entity(&mut self, name: &str) -> Option<Entity> {
        let mut q = self.world.query::<(Entity, &ObjectName)>();
        q.iter(&self.world)
            .find(|(_, n)| n.0 == name)
            .map(|(e, _)| e)
    }

    /// Sends a message.
    pub fn send<M: Message>(&mut self, m: M) {
        self.world.resource_mut::<Messages<M>>().write(m);
    }
}
