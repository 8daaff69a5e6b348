//! A ready-made world and schedules for the shadow system.

use bevy_ecs::message::Messages;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{Schedule, SingleThreadedExecutor};
use shadow_dm::{DiscontinuityMesh, DmOptions, Scene};

use super::components::*;
use super::pending::{PendingWork, ShadowBudget};
use super::systems::*;

/// A world with the shadow system: schedules `startup` (once), `update` (your systems: input,
/// animation), `shadow` (drag messages, spawns and despawns, the shadow system, the light) and `buffers`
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
    for i in 0..scene.lights().len() {
        world.spawn((AreaLight(scene.light_desc(i)), LightIndex(i)));
    }
    world.insert_resource(ShadowWorld::new(scene, dm));
    world.init_resource::<ShadowFrame>();
    world.init_resource::<VertexBuffers>();
    world.init_resource::<Released>();
    world.init_resource::<ShadowBudget>();
    world.init_resource::<PendingWork>();
    world.init_resource::<Messages<DragStart>>();
    world.init_resource::<Messages<DragEnd>>();
    world.init_resource::<Messages<SpawnObject>>();
    world.init_resource::<Messages<DespawnObject>>();
}

/// Adds the shadow systems to `schedule`, in order: a fresh [`ShadowFrame`], drag messages,
/// spawns and despawns, transform changes, the light, deferred work that is due swapped in,
/// the message queues advanced. Run it once
/// per frame, after the systems that move things.
pub fn add_shadow_systems(schedule: &mut Schedule) {
    schedule.add_systems(
        (
            begin_shadow_frame,
            drag_messages,
            spawn_and_despawn,
            shadow_system,
            light_system,
            complete_due_work,
            update_shadow_messages,
        )
            .chain()
            .in_set(ShadowSet::Update),
    );
}

/// Adds the vertex buffer system to `schedule`; in the same schedule as the shadow systems it
/// runs after them.
pub fn add_buffer_systems(schedule: &mut Schedule) {
    schedule.add_systems(
        vertex_buffers
            .in_set(ShadowSet::Buffers)
            .after(ShadowSet::Update),
    );
}

/// The shadow system's sets, to order your systems against: [`ShadowSet::Update`] (the mesh
/// follows the scene) and [`ShadowSet::Buffers`] (the vertex buffers follow the mesh).
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShadowSet {
    /// Messages, spawns and despawns, transform and light changes.
    Update,
    /// The vertex buffers.
    Buffers,
}

impl ShadowApp {
    /// The app for `scene`.
    /// Its schedules run their systems on the calling thread, one after another (the shadow
    /// system's own work runs on its worker threads): so that a frame run from inside another
    /// app's system (the Bevy plugin) never waits on that app's task pool.
    pub fn new(scene: Scene, opts: DmOptions) -> ShadowApp {
        let mut world = World::new();
        add_shadow_resources(&mut world, scene, opts);
        let schedule = || {
            let mut s = Schedule::default();
            s.set_executor(SingleThreadedExecutor::new());
            s
        };
        let mut shadow = schedule();
        add_shadow_systems(&mut shadow);
        let mut buffers = schedule();
        add_buffer_systems(&mut buffers);
        ShadowApp {
            world,
            startup: schedule(),
            update: schedule(),
            shadow,
            buffers,
            started: false,
        }
    }

    /// Startup: the startup systems, and every face's vertex buffer filled (what the first
    /// frame does otherwise), so that the first frame's time is a frame's. Once; `frame` calls
    /// it if nobody has.
    pub fn start(&mut self) {
        if !self.started {
            self.startup.run(&mut self.world);
            self.buffers.run(&mut self.world);
            self.started = true;
        }
    }

    /// One frame: startup (the first time), update, shadow, buffers.
    pub fn frame(&mut self) {
        self.start();
        self.update.run(&mut self.world);
        self.shadow.run(&mut self.world);
        self.buffers.run(&mut self.world);
    }

    /// Waits for work under way off the frame (see [`ShadowBudget`]) and swaps it in, with
    /// the vertex buffers it changes: then the mesh is complete (before an export, a score, a
    /// hash). [`ShadowFrame`] then says what the completion did.
    pub fn complete_pending(&mut self) {
        if !self.world.resource::<PendingWork>().is_pending() {
            return;
        }
        self.world
            .resource_scope(|world, mut pending: Mut<PendingWork>| {
                world.resource_scope(|world, mut sw: Mut<ShadowWorld>| {
                    let mut frame = world.resource_mut::<ShadowFrame>();
                    frame.updates.clear();
                    frame.changed.clear();
                    frame.moved.clear();
                    frame.completed.clear();
                    frame.shown.clear();
                    frame.cancelled = 0;
                    pending.complete(&mut sw, &mut frame);
                    frame.pending = None;
                    frame.changed.sort();
                    frame.changed.dedup();
                });
            });
        self.buffers.run(&mut self.world);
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
