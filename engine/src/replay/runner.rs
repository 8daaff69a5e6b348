//! Runs a replay through the shadow system, frame by frame, headless.

use std::time::{Duration, Instant};

use bevy_ecs::entity::Entity;
use glam::DVec3;
use serde::Serialize;
use shadow_dm::{DmOptions, FaceDesc, LightDesc, ObjectDesc, Scene};

use super::script::{Action, Replay, ReplayError, Shape, keyframe_offset, path_offset};
use crate::shadow::components::{
    AreaLight, DespawnObject, DragEnd, DragStart, Dragging, LightIndex, ObjectName, ShadowFrame,
    ShadowObject, ShadowWorld, SpawnObject, Transform,
};
use crate::shadow::pending::{Completion, ShadowBudget};
use crate::shadow::plugin::ShadowApp;

/// What one frame did.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FrameRecord {
    /// The frame.
    pub frame: u32,
    /// Wall-clock time of the shadow system's frame (events applied, mesh updated, vertex
    /// buffers rewritten), ms.
    pub ms: f64,
    /// Object updates (moves, spawns, despawns, releases, light changes).
    pub updates: usize,
    /// Receivers rebuilt.
    pub receivers_rebuilt: usize,
    /// Vertices whose value was computed (the paper's lists of vertices whose visibility
    /// changed).
    pub vertices_relit: usize,
    /// Refinement probes computed.
    pub probes: usize,
    /// Phase times, ms (summed over the frame's updates and threads).
    pub phases: PhaseMs,
    /// Requests the shadow system refused.
    pub rejected: Vec<String>,
    /// The frame took longer than the script's `budget_ms`.
    pub over_budget: bool,
    /// Receivers whose full mesh is being built off the frame after it (they show their last
    /// complete mesh), and frames until it is swapped in.
    pub pending: Option<PendingRecord>,
    /// Deferred work swapped in at this frame (at the last frame, all that was pending).
    pub completed: Vec<CompletedRecord>,
    /// Deferred work a newer update of the same thing cancelled.
    pub cancelled: usize,
    /// For each earlier move whose object's shadows this frame first shows there (or past
    /// it): the frames from the move to this one.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub lags: Vec<Lag>,
}

/// A move's lag: the frames from it to the first frame that shows its object's shadows there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Lag {
    /// Frames (0: shown in its own frame).
    pub frames: u32,
    /// `grab`: made while the object's drag bases were being built (its drag frames wait for
    /// them); `release`: shown by its release's full update (a drag frame under way at the
    /// release is dropped); `drag`: by a drag frame, or a move's own update.
    pub during: &'static str,
}

/// Work under way off the frame.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct PendingRecord {
    /// Receivers it rebuilds.
    pub receivers: usize,
    /// Frames since it started.
    pub frames: u32,
    /// Frames until it is swapped in.
    pub frames_left: Option<u32>,
}

/// Deferred work swapped in.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CompletedRecord {
    /// What it was ("release of object 3", "light rebuild", "drag bases of object 3",
    /// "1 spawned, 0 despawned").
    pub what: String,
    /// Frames from the one that started it (a release, a light change, a spawn) to this one.
    pub frames: u32,
    /// The worker's time, ms.
    pub work_ms: f64,
    /// How long the frame waited for the worker, ms (counted in its `ms`, except at the last
    /// frame, where the replay settles what is pending after the frame).
    pub waited_ms: f64,
}

/// Phase times in ms.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct PhaseMs {
    /// Building a drag's base trees.
    pub base_trees: f64,
    /// Shadow volumes.
    pub make_svs: f64,
    /// Single DM-trees.
    pub single_dm: f64,
    /// Merging.
    pub merge_dms: f64,
    /// Triangulation.
    pub mesh: f64,
    /// Illumination.
    pub illuminate: f64,
    /// Refinement.
    pub refine: f64,
}

enum Track {
    Keys(Vec<(u32, (f64, f64, f64))>),
    Path {
        start: u32,
        frames: u32,
        points: Vec<(f64, f64, f64)>,
    },
}

/// A replay under way.
pub struct ReplayRun {
    /// The world it runs in.
    pub app: ShadowApp,
    replay: Replay,
    frame: u32,
    /// The scene's lights as loaded (what `Light` actions scale and move).
    base_lights: Vec<LightDesc>,
    /// Rest shapes of the scene's objects, for `CopyOf`.
    rest: Vec<ObjectDesc>,
    tracks: Vec<(String, Track)>,
    /// Moves whose object's shadows no frame has shown there yet.
    unshown: Vec<Unshown>,
}

/// A move whose object's shadows no frame has shown there yet.
struct Unshown {
    object: shadow_dm::ObjectId,
    frame: u32,
    /// Made while the object's drag bases were being built.
    grab: bool,
}

fn v3(p: (f64, f64, f64)) -> DVec3 {
    DVec3::new(p.0, p.1, p.2)
}

impl ReplayRun {
    /// Starts `replay` on `scene` (as loaded). Fails, naming the event, when an event
    /// names an object that is neither in the scene nor spawned before it.
    pub fn new(replay: &Replay, scene: Scene) -> Result<ReplayRun, ReplayError> {
        ReplayRun::with_options(replay, scene, replay.dm_options())
    }

    /// As [`ReplayRun::new`], the mesh built with `opts` (the replay's are
    /// [`Replay::dm_options`]).
    pub fn with_options(
        replay: &Replay,
        scene: Scene,
        opts: DmOptions,
    ) -> Result<ReplayRun, ReplayError> {
        // Every object as it stands at the start, for `CopyOf`.
        let rest: Vec<ObjectDesc> = scene
            .objects()
            .iter()
            .map(|o| ObjectDesc {
                name: o.name.clone(),
                faces: (o.first_face..o.first_face + o.face_count)
                    .map(|f| {
                        let face = scene.face(shadow_dm::FaceId(f));
                        FaceDesc {
                            vertices: face.vertices.clone(),
                            albedo: face.albedo,
                        }
                    })
                    .collect(),
                is_static: o.is_static,
            })
            .collect();
        // Names are checked in frame order: an object exists from the frame after its spawn
        // until its despawn.
        let mut ever: Vec<String> = rest.iter().map(|o| o.name.clone()).collect();
        let mut live = ever.clone();
        // The run's copy of the script, each object name made the one the scene uses (a node's
        // own name may stand for its unique path name).
        let mut replay = replay.clone();
        let mut order: Vec<usize> = (0..replay.events.len()).collect();
        order.sort_by_key(|&i| replay.events[i].frame);
        let mut k = 0;
        while k < order.len() {
            let frame = replay.events[order[k]].frame;
            let (mut spawned, mut gone) = (Vec::new(), Vec::new());
            while k < order.len() && replay.events[order[k]].frame == frame {
                let index = order[k];
                let e = &mut replay.events[index];
                k += 1;
                let bad = |why: String| ReplayError::Event { index, frame, why };
                let need = |name: &mut String| {
                    let live: Vec<&str> = live.iter().map(String::as_str).collect();
                    match crate::names::resolve(name, &live) {
                        Ok(n) => {
                            *name = n.to_string();
                            Ok(())
                        }
                        Err(_) if ever.iter().any(|n| n == name) => Err(bad(format!(
                            "no object named '{name}' at this frame (a spawned object exists \
                             from the frame after its spawn until its despawn)"
                        ))),
                        Err(why) => Err(bad(why)),
                    }
                };
                match &mut e.action {
                    Action::Grab(n) | Action::Release(n) => need(n)?,
                    Action::Despawn(n) => {
                        need(n)?;
                        gone.push(n.clone());
                    }
                    Action::Move { object, .. }
                    | Action::Keyframes { object, .. }
                    | Action::Path { object, .. } => need(object)?,
                    Action::Spawn { name, shape } => {
                        if let Shape::CopyOf { object, .. } = shape {
                            let names: Vec<&str> = rest.iter().map(|o| o.name.as_str()).collect();
                            match crate::names::resolve(object, &names) {
                                Ok(n) => *object = n.to_string(),
                                Err(why) => return Err(bad(format!("{why}, to copy"))),
                            }
                        }
                        if ever.iter().any(|n| n == name) {
                            return Err(bad(format!("an object named '{name}' exists already")));
                        }
                        ever.push(name.clone());
                        spawned.push(name.clone());
                    }
                    Action::Light { light: Some(k), .. } if *k >= scene.lights().len() => {
                        let n = scene.lights().len();
                        return Err(bad(format!(
                            "no light {k}: the scene has {n} (lights count from 0)"
                        )));
                    }
                    Action::Light { .. } => {}
                }
            }
            live.extend(spawned);
            live.retain(|n| !gone.contains(n));
        }
        let base_lights: Vec<LightDesc> = (0..scene.lights().len())
            .map(|i| scene.light_desc(i))
            .collect();
        let mut app = ShadowApp::new(scene, opts);
        // 0 frames: in the frame itself, on the frame's own threads (as before work ran off
        // the frame).
        let completion = match replay.complete_after {
            0 => Completion::InFrame,
            n => Completion::AfterFrames(n),
        };
        let mut budget = ShadowBudget::new(replay.budget_ms, completion)
            .map_err(|e| ReplayError::Invalid(e.to_string()))?
            .with_drag_lag(replay.drag_lag);
        if let Some(g) = replay.grab_lag {
            budget = budget.with_grab_lag(g);
        }
        app.world.insert_resource(budget);
        app.start();
        Ok(ReplayRun {
            app,
            replay,
            frame: 0,
            base_lights,
            rest,
            tracks: Vec::new(),
            unshown: Vec::new(),
        })
    }

    /// The frame to run next.
    pub fn frame(&self) -> u32 {
        self.frame
    }

    /// All frames ran.
    pub fn done(&self) -> bool {
        self.frame >= self.replay.frames
    }

    fn entity(&mut self, name: &str) -> Option<Entity> {
        let world = &mut self.app.world;
        let mut q = world.query::<(Entity, &ObjectName)>();
        q.iter(world).find(|(_, n)| n.0 == name).map(|(e, _)| e)
    }

    fn set_offset(&mut self, name: &str, to: DVec3, rejected: &mut Vec<String>) {
        match self.entity(name) {
            Some(e) => {
                let mut t = self
                    .app
                    .world
                    .get_mut::<Transform>(e)
                    .expect("objects have one");
                if t.translation != to {
                    t.translation = to;
                    let id = self
                        .app
                        .world
                        .get::<ShadowObject>(e)
                        .expect("objects have one")
                        .0;
                    self.unshown.push(Unshown {
                        object: id,
                        frame: self.frame,
                        grab: false,
                    });
                }
            }
            None => rejected.push(format!("'{name}' is not in the scene (despawned?)")),
        }
    }

    /// Runs the next frame: its events, the tracks under way, the shadow system.
    pub fn step(&mut self) -> FrameRecord {
        let f = self.frame;
        let mut rejected = Vec::new();
        let events: Vec<_> = self
            .replay
            .events
            .iter()
            .filter(|e| e.frame == f)
            .cloned()
            .collect();
        let t0 = Instant::now();
        for e in events {
            match e.action {
                Action::Grab(n) => match self.entity(&n) {
                    Some(x) => self.app.send(DragStart(x)),
                    None => rejected.push(format!("grab: '{n}' is not in the scene")),
                },
                Action::Release(n) => match self.entity(&n) {
                    Some(x) => self.app.send(DragEnd(x)),
                    None => rejected.push(format!("release: '{n}' is not in the scene")),
                },
                Action::Move { object, to } => {
                    self.tracks.retain(|(o, _)| *o != object);
                    self.set_offset(&object, v3(to), &mut rejected);
                }
                Action::Keyframes { object, keys } => {
                    self.tracks.retain(|(o, _)| *o != object);
                    self.tracks.push((object, Track::Keys(keys)));
                }
                Action::Path {
                    object,
                    points,
                    frames,
                } => {
                    self.tracks.retain(|(o, _)| *o != object);
                    self.tracks.push((
                        object,
                        Track::Path {
                            start: f,
                            frames,
                            points,
                        },
                    ));
                }
                Action::Spawn { name, shape } => {
                    let desc = match shape {
                        Shape::Cuboid { min, max } => ObjectDesc {
                            name,
                            faces: crate::scenes::cuboid_faces(v3(min), v3(max))
                                .into_iter()
                                .map(|vertices| FaceDesc {
                                    vertices,
                                    albedo: [0.7, 0.7, 0.7],
                                })
                                .collect(),
                            is_static: false,
                        },
                        Shape::CopyOf { object, offset } => {
                            let o = self
                                .rest
                                .iter()
                                .find(|o| o.name == object)
                                .expect("checked at the start");
                            ObjectDesc {
                                name,
                                faces: o
                                    .faces
                                    .iter()
                                    .map(|fd| FaceDesc {
                                        vertices: fd
                                            .vertices
                                            .iter()
                                            .map(|v| *v + v3(offset))
                                            .collect(),
                                        albedo: fd.albedo,
                                    })
                                    .collect(),
                                is_static: false,
                            }
                        }
                    };
                    self.app.send(SpawnObject {
                        desc,
                        transform: Transform::default(),
                    });
                }
                Action::Despawn(n) => {
                    self.tracks.retain(|(o, _)| *o != n);
                    match self.entity(&n) {
                        Some(x) => self.app.send(DespawnObject(x)),
                        None => rejected.push(format!("despawn: '{n}' is not in the scene")),
                    }
                }
                Action::Light {
                    scale,
                    offset,
                    light,
                } => {
                    let world = &mut self.app.world;
                    let mut q = world.query::<(&mut AreaLight, &LightIndex)>();
                    for (mut l, &LightIndex(i)) in q.iter_mut(world) {
                        if light.is_some_and(|k| k != i) {
                            continue;
                        }
                        let b = &self.base_lights[i];
                        let n = b.vertices.len() as f64;
                        let c = b.vertices.iter().copied().sum::<DVec3>() / n;
                        l.0 = LightDesc {
                            vertices: b
                                .vertices
                                .iter()
                                .map(|&v| c + scale * (v - c) + v3(offset))
                                .collect(),
                            ..b.clone()
                        };
                    }
                }
            }
        }
        // Tracks under way.
        let mut at = Vec::new();
        self.tracks.retain(|(name, t)| match t {
            Track::Keys(keys) => {
                if let Some(o) = keyframe_offset(keys, f) {
                    at.push((name.clone(), o));
                }
                keys.last().is_some_and(|k| f < k.0)
            }
            Track::Path {
                start,
                frames,
                points,
            } => {
                let k = f - start;
                at.push((name.clone(), path_offset(points, k as f64 / *frames as f64)));
                k < *frames
            }
        });
        for (name, o) in at {
            self.set_offset(&name, o, &mut rejected);
        }
        self.app.frame();
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        let mut rec = self.record(f, ms, rejected);
        let grab = match self.app.world.resource::<ShadowFrame>().pending {
            Some(p) => match p.kind {
                crate::shadow::pending::PendingKind::Grab(x) => Some(x),
                _ => None,
            },
            None => None,
        };
        for u in self.unshown.iter_mut().filter(|u| u.frame == f) {
            u.grab = grab == Some(u.object);
        }
        rec.lags = self.shown_moves(f);
        let pending = rec.pending.is_some();
        if f + 1 == self.replay.frames && pending {
            // The last frame: the mesh is complete before anyone scores or hashes it.
            self.app.complete_pending();
            let done = self.record(f, 0.0, Vec::new());
            let lags = self.shown_moves(f);
            rec.lags.extend(lags);
            rec.completed.extend(done.completed);
            rec.updates += done.updates;
            rec.receivers_rebuilt += done.receivers_rebuilt;
            rec.vertices_relit += done.vertices_relit;
            rec.probes += done.probes;
        } else if pending {
            // Paced as a display paces frames, so that the worker has the frame's time.
            let frame_time = Duration::from_secs_f64(self.replay.frame_time);
            if let Some(rest) = frame_time.checked_sub(t0.elapsed()) {
                std::thread::sleep(rest);
            }
        }
        self.frame += 1;
        rec
    }

    /// The lags of the moves whose shadows frame `f` shows (see [`FrameRecord::lags`]).
    fn shown_moves(&mut self, f: u32) -> Vec<Lag> {
        let mut lags = Vec::new();
        for s in &self.app.world.resource::<ShadowFrame>().shown {
            let at = f.saturating_sub(s.frames_ago);
            self.unshown.retain(|u| {
                let shown = u.object == s.object && u.frame <= at;
                if shown {
                    lags.push(Lag {
                        frames: f - u.frame,
                        during: match (u.grab, s.release) {
                            (true, _) => "grab",
                            (false, true) => "release",
                            (false, false) => "drag",
                        },
                    });
                }
                !shown
            });
        }
        lags
    }

    /// What frame `f` did, from the shadow system's [`ShadowFrame`].
    fn record(&self, f: u32, ms: f64, mut rejected: Vec<String>) -> FrameRecord {
        let frame = self.app.world.resource::<ShadowFrame>();
        let d = |x: Duration| x.as_secs_f64() * 1e3;
        let mut phases = PhaseMs::default();
        for u in &frame.updates {
            phases.base_trees += d(u.bases);
            phases.make_svs += d(u.times.make_svs);
            phases.single_dm += d(u.times.single_dm);
            phases.merge_dms += d(u.times.merge_dms);
            phases.mesh += d(u.times.mesh);
            phases.illuminate += d(u.times.illuminate);
            phases.refine += d(u.times.refine);
        }
        rejected.extend(frame.rejected.iter().cloned());
        FrameRecord {
            frame: f,
            ms,
            updates: frame.updates.len(),
            receivers_rebuilt: frame.updates.iter().map(|u| u.receivers_rebuilt).sum(),
            vertices_relit: frame.vertices_relit(),
            probes: frame.updates.iter().map(|u| u.probes).sum(),
            phases,
            rejected,
            over_budget: ms > self.replay.budget_ms,
            pending: frame.pending.map(|p| PendingRecord {
                receivers: p.receivers,
                frames: p.frames,
                frames_left: p.frames_left,
            }),
            completed: frame
                .completed
                .iter()
                .map(|c| CompletedRecord {
                    what: c.kind.to_string(),
                    frames: c.frames,
                    work_ms: d(c.work),
                    waited_ms: d(c.waited),
                })
                .collect(),
            cancelled: frame.cancelled,
            lags: Vec::new(),
        }
    }

    /// Drag frames in the frame that moves the object (as before they were pipelined), for
    /// comparison; off the frame, `drag_lag` frames later, is the default.
    pub fn drag_frames_in_frame(&mut self) {
        let b = *self.app.world.resource::<ShadowBudget>();
        self.app.world.insert_resource(b.with_drag_lag(0));
    }

    /// The scene and mesh as they are now.
    pub fn world(&self) -> &ShadowWorld {
        self.app.world.resource::<ShadowWorld>()
    }

    /// An object is being dragged (its shadows, and those it touches, carry extremal detail
    /// only).
    pub fn dragging(&mut self) -> bool {
        let world = &mut self.app.world;
        let mut q = world.query_filtered::<(), bevy_ecs::query::With<Dragging>>();
        q.iter(world).next().is_some()
    }

    /// The object's entity, by name.
    pub fn object(&mut self, name: &str) -> Option<shadow_dm::ObjectId> {
        let e = self.entity(name)?;
        self.app.world.get::<ShadowObject>(e).map(|o| o.0)
    }
}

/// Percentiles of frame times.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

impl Percentiles {
    /// Of `xs` (nearest rank); zeros for none.
    pub fn of(xs: &[f64]) -> Percentiles {
        if xs.is_empty() {
            return Percentiles::default();
        }
        let mut v = xs.to_vec();
        v.sort_by(f64::total_cmp);
        Percentiles {
            p50: percentile(&v, 0.5),
            p95: percentile(&v, 0.95),
            p99: percentile(&v, 0.99),
            max: v[v.len() - 1],
        }
    }
}

/// The `p` quantile (0 < p <= 1) of `sorted` (ascending) by nearest rank: the smallest value
/// with at least `p` of them at or below it; 0 for none. The one percentile of the workspace.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = (p * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}
