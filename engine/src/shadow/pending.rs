//! Work that does not fit in a frame (a release's full shadows and refinement, a light
//! change's rebuild, a grabbed object's drag bases, a frame's spawns and despawns, and with
//! [`ShadowBudget::with_drag_lag`] a dragged object's drag frames) runs on a worker thread, on
//! a snapshot of the scene and its mesh, while the frames go on showing the last complete
//! mesh; the worker's mesh is swapped in whole. It runs the same update as a frame would, so
//! the mesh it gives is that update's bit for bit. Moves of a dragged object made while its
//! drag frame runs go into the next one, started when it is swapped in.
//!
//! Whatever changes the mesh while work is pending meets it first: a new move, grab or despawn
//! of the same object (or a new light change, for a light's rebuild) cancels it, since the
//! update that follows subsumes it; anything else waits for it and takes its result first, so
//! the updates apply in the order they were asked for. A grabbed object's moves wait for its
//! bases (the frames show the last complete mesh) and its drag frame runs when they are
//! swapped in; before it has moved, anything else cancels them (a release, a despawn, another
//! update: each ends the drag they were for, and the frame then does what it would have done
//! without them); once it has moved, its release or despawn cancels them (their update
//! subsumes the waiting move) and any other update takes them and runs that move first.

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use bevy_ecs::prelude::*;
use shadow_dm::{DiscontinuityMesh, FaceId, ObjectId, Scene, UpdateStats};

use super::components::{ShadowFrame, ShadowWorld};
use crate::lit_mesh::receiver_mesh;
use crate::scene_io::ExportMesh;

/// When work that does not fit in a frame is swapped in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Completion {
    /// In the frame that asks for it: the frame waits, and nothing is ever pending (the
    /// default of [`crate::shadow::plugin::ShadowApp`], so that a frame's result is its
    /// updates').
    InFrame,
    /// On a worker thread, swapped in at the first frame that finds it done; the frame that
    /// starts it waits up to the budget for it. Wall time decides the frame: for interactive
    /// use (the viewer).
    WhenDone,
    /// On a worker thread, swapped in exactly `n` frames after the one that starts it (that
    /// frame waits for the worker if it is not done): the same frames on any machine, so a
    /// replay gives the same meshes at the same frames.
    AfterFrames(u32),
}

/// The shadow system's share of a frame, and when work that does not fit in it is swapped in.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct ShadowBudget {
    frame_ms: f64,
    completion: Completion,
    drag_lag: u32,
    grab_lag: Option<u32>,
}

impl Default for ShadowBudget {
    /// 2 ms a frame, work completed in the frame that asks for it.
    fn default() -> Self {
        ShadowBudget {
            frame_ms: 2.0,
            completion: Completion::InFrame,
            drag_lag: 0,
            grab_lag: None,
        }
    }
}

/// A shadow budget that is not a finite number of milliseconds above 0.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "a shadow budget of {0} ms: it must be a finite number of milliseconds above 0 (the default is 2)"
)]
pub struct BudgetError(pub f64);

impl ShadowBudget {
    /// A budget of `frame_ms` milliseconds a frame (finite and positive).
    pub fn new(frame_ms: f64, completion: Completion) -> Result<ShadowBudget, BudgetError> {
        if !(frame_ms.is_finite() && frame_ms > 0.0) {
            return Err(BudgetError(frame_ms));
        }
        Ok(ShadowBudget {
            frame_ms,
            completion,
            drag_lag: 0,
            grab_lag: None,
        })
    }

    /// Drag frames off the frame (pipelined), `k` >= 1: a grabbed object's move starts its drag
    /// frame on the worker and the frames show the newest completed one; moves made while one
    /// runs coalesce into the next, started from the object's place when it is swapped in.
    /// With [`Completion::AfterFrames`] a drag frame is swapped in exactly `k` frames after it
    /// starts (a frame waits for the worker only if it is late); with
    /// [`Completion::WhenDone`] at the first frame that finds it done, never waited for. `0`
    /// (the default), or [`Completion::InFrame`]: drag frames run in the frame that moves the
    /// object.
    pub fn with_drag_lag(self, k: u32) -> ShadowBudget {
        ShadowBudget {
            drag_lag: k,
            ..self
        }
    }

    /// With [`Completion::AfterFrames`], a grab's drag bases swapped in `g` frames after the
    /// grab (by default when the rest is, `n` frames after): a drag's first frame waits for
    /// them, so a shorter wait shows its shadows sooner where the worker builds them in time.
    pub fn with_grab_lag(self, g: u32) -> ShadowBudget {
        ShadowBudget {
            grab_lag: Some(g),
            ..self
        }
    }

    /// Whether drag frames run off the frame (see [`ShadowBudget::with_drag_lag`]).
    pub fn pipelines_drags(&self) -> bool {
        self.drag_lag > 0 && self.completion != Completion::InFrame
    }

    /// Milliseconds a frame.
    pub fn frame_ms(&self) -> f64 {
        self.frame_ms
    }

    /// When deferred work is swapped in.
    pub fn completion(&self) -> Completion {
        self.completion
    }
}

/// The threads deferred work runs on: one fewer than the machine has (at least one), so that
/// the frames keep a core while it runs (on two cores the worker's own threads would take both
/// and slow the frames it is meant to spare: measured with pipelined drag frames on officeB's
/// bookcase at 90 Hz, the frames that only move the dragged object's faces took a median of
/// 0.14-0.19 ms with one worker thread and 0.46-0.58 ms, up to 5 ms, with two, at nice 10).
fn worker_pool() -> &'static rayon::ThreadPool {
    static POOL: std::sync::OnceLock<rayon::ThreadPool> = std::sync::OnceLock::new();
    POOL.get_or_init(|| {
        let n = std::thread::available_parallelism().map_or(1, |n| n.get());
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.saturating_sub(1).max(1))
            .thread_name(|i| format!("shadow-worker-{i}"))
            .start_handler(|_| yield_to_frames())
            .build()
            .expect("a thread pool")
    })
}

/// Lowers the calling thread's priority (nice 10, on Linux), so that the thread running the
/// frames, woken for its slot, takes its core back from work off the frame at once.
fn yield_to_frames() {
    #[cfg(target_os = "linux")]
    #[allow(unsafe_code)]
    // SAFETY: setpriority with PRIO_PROCESS and 0 changes the calling thread's nice value (on
    // Linux a thread is its own scheduling entity) and nothing else; a failure (refused by the
    // system) leaves the thread at its priority, which is only slower to yield.
    unsafe {
        libc::setpriority(libc::PRIO_PROCESS, 0, 10);
    }
}

/// With [`Completion::AfterFrames`], the frames after its start at which work of `kind` is
/// swapped in (a drag frame's `drag_lag`, a grab's `grab_lag` if set, else `n`); `None`
/// otherwise.
fn swap_after(budget: &ShadowBudget, kind: PendingKind) -> Option<u32> {
    let Completion::AfterFrames(n) = budget.completion else {
        return None;
    };
    Some(match kind {
        PendingKind::Drag(_) => budget.drag_lag,
        PendingKind::Grab(_) => budget.grab_lag.unwrap_or(n),
        _ => n,
    })
}

/// Drops `x` on a thread kept for it: a swapped-out mesh or a replaced vertex buffer is large,
/// and freeing it would be the frame's time (one thread for all, not one spawned a swap).
pub(super) fn drop_off_the_frame(x: impl Send + 'static) {
    use std::sync::mpsc::{Sender, channel};
    static BIN: std::sync::OnceLock<Sender<Box<dyn Send>>> = std::sync::OnceLock::new();
    let bin = BIN.get_or_init(|| {
        let (tx, rx) = channel::<Box<dyn Send>>();
        std::thread::Builder::new()
            .name("shadow-drop".into())
            .spawn(move || rx.into_iter().for_each(drop))
            .expect("a thread");
        tx
    });
    let _ = bin.send(Box::new(x));
}

/// What deferred work brings up to date.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PendingKind {
    /// The full shadows and refinement of an object (its release).
    Object(ObjectId),
    /// Every shadow, after a light changed.
    Lights,
    /// A grabbed object's drag made ready before it moves (the bases its first frame would
    /// build): its moves wait for it (see `PendingWork::defers_move`).
    Grab(ObjectId),
    /// A grabbed object's drag frame, pipelined (see [`ShadowBudget::with_drag_lag`]): the
    /// frames show the last completed one meanwhile.
    Drag(ObjectId),
    /// The objects spawned and despawned in one frame: until it is swapped in, the spawned
    /// are in the scene but not shown, the despawned shown with their shadows (and taken out
    /// of the scene at the swap).
    SpawnDespawn {
        /// Objects spawned.
        spawned: u32,
        /// Objects despawned.
        despawned: u32,
    },
}

impl std::fmt::Display for PendingKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PendingKind::Object(o) => write!(f, "release of object {}", o.0),
            PendingKind::Lights => write!(f, "light rebuild"),
            PendingKind::Grab(o) => write!(f, "drag bases of object {}", o.0),
            PendingKind::Drag(o) => write!(f, "drag frame of object {}", o.0),
            PendingKind::SpawnDespawn { spawned, despawned } => {
                write!(f, "{spawned} spawned, {despawned} despawned")
            }
        }
    }
}

/// What the frame's scene does when work is swapped in (a frame's despawns: the worker's copy
/// of the scene was changed the same way when it started).
#[derive(Clone, Debug, Default)]
pub(super) struct AtSwap {
    /// Objects taken out of the scene.
    pub remove: Vec<ObjectId>,
    /// Objects whose faces' buffers are rewritten (shown, or no longer shown).
    pub moved: Vec<ObjectId>,
}

/// Work under way off the frame, as [`ShadowFrame::pending`] says it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PendingInfo {
    /// What it brings up to date.
    pub kind: PendingKind,
    /// Receivers it rebuilds (those a drag left in extremal detail; every receiver for a
    /// light; 0 where that is not known before it runs: a grab's bases, spawns and
    /// despawns): they show their last complete mesh until it is swapped in.
    pub receivers: usize,
    /// Frames since it started (0 in the frame that started it).
    pub frames: u32,
    /// Frames until it is swapped in: exact with [`Completion::AfterFrames`], else estimated
    /// from the last work's time per receiver and the last frame interval (`None` before any).
    pub frames_left: Option<u32>,
}

/// Deferred work swapped in this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompletedInfo {
    /// What it brought up to date.
    pub kind: PendingKind,
    /// Frames from the one that started it to this one.
    pub frames: u32,
    /// The worker's time for it.
    pub work: Duration,
    /// How long this frame waited for the worker.
    pub waited: Duration,
}

impl PendingKind {
    /// The object whose move this work brings up to date (a release, a drag frame).
    fn moves(self) -> Option<ObjectId> {
        match self {
            PendingKind::Object(x) | PendingKind::Drag(x) => Some(x),
            _ => None,
        }
    }
}

struct Done {
    dm: DiscontinuityMesh,
    /// The updates it ran, in order.
    stats: Vec<UpdateStats>,
    work: Duration,
    /// The vertex buffers of the receivers it changed, made on the worker too.
    buffers: Vec<(FaceId, Option<ExportMesh>)>,
    /// Where a drag frame found its object (see [`ShadowWorld::shadows_at`]), if the scene
    /// has it elsewhere by now: set at the swap.
    shadows_at: Option<(ObjectId, glam::DAffine3)>,
}

struct Job {
    kind: PendingKind,
    receivers: usize,
    frames: u32,
    handle: JoinHandle<Option<Done>>,
    at_swap: AtSwap,
    /// Set when the job is cancelled: a worker that has not started it yet skips it.
    cancelled: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl Job {
    /// Drops the job; a worker that has not started it skips it (one that has ends it and
    /// its result is dropped).
    fn cancel(self) {
        self.cancelled
            .store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// The work under way (at most one at a time), and what the estimates go by.
#[derive(Resource, Default)]
pub struct PendingWork {
    job: Option<Job>,
    /// The last completed work's time per receiver.
    ms_per_receiver: Option<f64>,
    /// When the last frame began, and the interval before it.
    last_frame: Option<Instant>,
    frame_interval: Option<Duration>,
    /// The vertex buffers made with the last completed work, by face (sorted).
    prepared: Vec<(FaceId, Option<ExportMesh>)>,
    /// A grabbed object that moved while its drag's bases were being built: its drag frame
    /// waits for them (the frames go on showing the last complete mesh, the object's own
    /// faces included) and runs when they are swapped in.
    deferred_move: Option<ObjectId>,
}

impl PendingWork {
    /// Whether work is under way.
    pub fn is_pending(&self) -> bool {
        self.job.is_some()
    }

    /// What the work under way brings up to date, if any.
    pub fn kind(&self) -> Option<PendingKind> {
        self.job.as_ref().map(|j| j.kind)
    }

    /// Starts `update` (an object's full update, or a rebuild) on a worker thread, on copies
    /// of the scene and mesh as they are now; work already under way must have been settled.
    pub(super) fn start(
        &mut self,
        world: &ShadowWorld,
        kind: PendingKind,
        update: impl FnOnce(&Scene, &mut DiscontinuityMesh) -> UpdateStats + Send + 'static,
    ) {
        let scene = world.scene.clone();
        self.start_on(scene, world, kind, AtSwap::default(), move |s, dm| {
            vec![update(s, dm)]
        });
    }

    /// Starts `update` on a worker thread, on `scene` (the frame's scene as it was before the
    /// frame changed it in a way `update` changes its copy too) and a copy of the mesh as it
    /// is now; `at_swap` says what the frame's scene does when it is swapped in.
    pub(super) fn start_on(
        &mut self,
        mut scene: Scene,
        world: &ShadowWorld,
        kind: PendingKind,
        at_swap: AtSwap,
        update: impl FnOnce(&mut Scene, &mut DiscontinuityMesh) -> Vec<UpdateStats> + Send + 'static,
    ) {
        debug_assert!(self.job.is_none(), "work under way was not settled");
        let receivers = match kind {
            PendingKind::Object(_) => world.dm.provisional_receivers(),
            PendingKind::Lights => world.dm.receiver_count(),
            PendingKind::Grab(_) | PendingKind::Drag(_) | PendingKind::SpawnDespawn { .. } => 0,
        };
        // A drag frame reads the drag's bases, which a copy shares (a full update needs none).
        let whole = matches!(kind, PendingKind::Drag(_));
        // The mesh is copied on the worker: the frame shares it meanwhile (nothing changes
        // it before this work is settled).
        let shared = std::sync::Arc::clone(&world.dm);
        let cancelled = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = cancelled.clone();
        let handle = std::thread::Builder::new()
            .name("shadow-worker".into())
            .spawn(move || {
                yield_to_frames();
                let t = Instant::now();
                let mut dm = if whole {
                    (*shared).clone()
                } else {
                    shared.clone_for_full_update()
                };
                drop(shared);
                // Work cancelled while it waited for the pool is skipped (a light dragged
                // through many values would otherwise queue every rebuild behind the first).
                let stats = worker_pool().install(|| {
                    (!flag.load(std::sync::atomic::Ordering::Relaxed))
                        .then(|| update(&mut scene, &mut dm))
                })?;
                let mut faces: Vec<FaceId> = match kind {
                    PendingKind::Lights => (0..scene.faces().len() as u32).map(FaceId).collect(),
                    _ => stats
                        .iter()
                        .flat_map(|s| s.changed.iter().copied())
                        .collect(),
                };
                faces.sort();
                faces.dedup();
                let buffers = faces
                    .into_iter()
                    .map(|f| (f, dm.receiver(f).map(|r| receiver_mesh(&scene, r))))
                    .collect();
                let shadows_at = match kind {
                    PendingKind::Drag(x) => Some((x, scene.object(x).transform)),
                    _ => None,
                };
                Some(Done {
                    dm,
                    stats,
                    work: t.elapsed(),
                    buffers,
                    shadows_at,
                })
            })
            .expect("a worker thread");
        self.job = Some(Job {
            kind,
            receivers,
            frames: 0,
            handle,
            at_swap,
            cancelled,
        });
    }

    /// Before an update of `kind` changes the mesh: work under way for the same thing is
    /// cancelled (the update subsumes it), and so is a grab's bases unless `kind` is that
    /// object's move (which takes them); other work is waited for and swapped in first.
    pub(super) fn settle(
        &mut self,
        kind: PendingKind,
        world: &mut ShadowWorld,
        frame: &mut ShadowFrame,
    ) {
        if let (Some(y), Some(x)) = (kind.moves(), self.deferred_move)
            && x == y
        {
            // The object's own move takes its bases, and its update subsumes the one waiting.
            self.deferred_move = None;
        }
        let cancel = match (self.kind(), kind) {
            (Some(a), b) if a == b => true,
            // A grabbed object's move takes its bases; anything else ends that drag.
            (Some(PendingKind::Grab(x)), PendingKind::Object(y) | PendingKind::Drag(y)) => x != y,
            (Some(PendingKind::Grab(_)), _) => true,
            _ => false,
        };
        self.settle_as(cancel, world, frame);
    }

    /// Whether the move of grabbed object `x` (already in the scene) waits for its drag's
    /// bases: they are under way and not due (`budget`). Then its drag frame runs when they
    /// are swapped in, at the object's place then, and the frames show the last complete mesh
    /// meanwhile.
    /// Likewise a pipelined drag frame of `x` under way: the move coalesces into the next drag
    /// frame, started when this one is swapped in.
    pub(super) fn defers_move(&mut self, x: ObjectId, budget: &ShadowBudget) -> bool {
        let waiting = match &self.job {
            // Swapped in at the end of the frame (if due), the next started from there.
            Some(j) if j.kind == PendingKind::Drag(x) => true,
            Some(j) if j.kind == PendingKind::Grab(x) => !self.is_due(j, budget),
            _ => false,
        };
        if waiting {
            self.deferred_move = Some(x);
        }
        waiting
    }

    /// Before an update that ends object `x`'s drag (its release, its despawn): work under
    /// way for `x`, or any grab's bases, is cancelled (the update subsumes it or ends the drag
    /// it was for); other work is swapped in first.
    pub(super) fn settle_ending(
        &mut self,
        x: ObjectId,
        world: &mut ShadowWorld,
        frame: &mut ShadowFrame,
    ) {
        if self.deferred_move == Some(x) {
            self.deferred_move = None; // the update that ends the drag subsumes it
        }
        let cancel = match self.kind() {
            Some(PendingKind::Object(y) | PendingKind::Drag(y)) => y == x,
            Some(PendingKind::Grab(_)) => true,
            _ => false,
        };
        self.settle_as(cancel, world, frame);
    }

    /// Before an update of something no work under way is for (a spawn): a grab's bases are
    /// cancelled (the update ends that drag), other work is swapped in first.
    pub(super) fn settle_new(&mut self, world: &mut ShadowWorld, frame: &mut ShadowFrame) {
        let cancel = matches!(self.kind(), Some(PendingKind::Grab(_)));
        self.settle_as(cancel, world, frame);
    }

    /// Cancels the work under way or swaps it in; the update that follows may change the same
    /// receivers again, so the buffers it made are dropped (the frame's are made from the mesh
    /// as the frame leaves it).
    fn settle_as(&mut self, cancel: bool, world: &mut ShadowWorld, frame: &mut ShadowFrame) {
        // A grab whose object moved meanwhile is completed and its move run, never dropped:
        // the scene has the object where it moved, and every other update needs the mesh to
        // have it there too.
        if cancel && self.deferred_move.is_none() {
            if let Some(j) = self.job.take() {
                j.cancel();
                frame.cancelled += 1;
            }
        } else {
            self.complete(world, frame);
        }
        self.prepared.clear();
    }

    /// The vertex buffer the last completed work made for face `f`, if it made one and
    /// nothing changed the face since (taken: each is used once).
    pub(super) fn take_prepared(&mut self, f: FaceId) -> Option<Option<ExportMesh>> {
        let i = self.prepared.binary_search_by_key(&f, |p| p.0).ok()?;
        Some(self.prepared[i].1.take())
    }

    /// Forgets the buffers the last completed work made (the frame's buffers are written).
    pub(super) fn clear_prepared(&mut self) {
        self.prepared.clear();
    }

    /// Waits for the work under way, if any, and swaps its mesh in.
    pub fn complete(&mut self, world: &mut ShadowWorld, frame: &mut ShadowFrame) {
        self.complete_then(world, frame, None);
    }

    /// [`PendingWork::complete`]; then a move that waited for the work runs as a drag frame,
    /// started off the frame where `pipelined` is given and drags pipeline, else in the frame.
    fn complete_then(
        &mut self,
        world: &mut ShadowWorld,
        frame: &mut ShadowFrame,
        pipelined: Option<&ShadowBudget>,
    ) {
        let Some(job) = self.job.take() else {
            return;
        };
        let t = Instant::now();
        let done = match job.handle.join() {
            Ok(d) => d.expect("work not cancelled is done"),
            Err(panic) => std::panic::resume_unwind(panic),
        };
        let waited = t.elapsed();
        // The old mesh is freed off the frame too.
        let old = std::mem::replace(&mut world.dm, std::sync::Arc::new(done.dm));
        drop_off_the_frame(old);
        self.prepared = done.buffers;
        for &o in &job.at_swap.remove {
            world
                .scene
                .remove_object(o)
                .expect("a despawn checked when it started");
            if world.shadows_at.is_some_and(|(x, _)| x == o) {
                world.shadows_at = None;
            }
        }
        frame.moved.extend(job.at_swap.moved.iter().copied());
        for st in &done.stats {
            frame.changed.extend(st.changed.iter().copied());
        }
        if job.kind == PendingKind::Lights {
            frame.moved = (0..world.scene.objects().len() as u32)
                .map(ObjectId)
                .collect();
        }
        frame.updates.extend(done.stats);
        frame.completed.push(CompletedInfo {
            kind: job.kind,
            frames: job.frames,
            work: done.work,
            waited,
        });
        if job.receivers > 0 {
            self.ms_per_receiver = Some(done.work.as_secs_f64() * 1e3 / job.receivers as f64);
        }
        // The mesh now shows the moved object's shadows where the work found it.
        if let Some(x) = job.kind.moves() {
            frame.shown.push(super::components::Shown {
                object: x,
                frames_ago: job.frames,
                release: matches!(job.kind, PendingKind::Object(_)),
            });
            world.shadows_at = done
                .shadows_at
                .filter(|&(x, t)| world.scene.object(x).transform != t);
        }
        if let Some(x) = self.deferred_move.take() {
            // The drag frame that waited (for the bases, or for the last drag frame), at the
            // object's place now.
            match pipelined.filter(|b| b.pipelines_drags()) {
                Some(_) => self.start_drag(world, x),
                None => {
                    let (scene, dm) = world.parts_mut();
                    let st = dm.update_object(scene, x, shadow_dm::Detail::Extremal);
                    frame.record(Some(x), st);
                    world.shadows_at = None;
                }
            }
        }
    }

    /// Starts grabbed object `x`'s drag frame off the frame, at its place in the scene now
    /// (work under way must have been settled).
    pub(super) fn start_drag(&mut self, world: &mut ShadowWorld, x: ObjectId) {
        self.start(world, PendingKind::Drag(x), move |scene, dm| {
            dm.update_object(scene, x, shadow_dm::Detail::Extremal)
        });
    }

    /// Whether `job` is due by `budget` (without waiting for it).
    fn is_due(&self, job: &Job, budget: &ShadowBudget) -> bool {
        match (budget.completion, swap_after(budget, job.kind)) {
            (Completion::InFrame, _) => true,
            (Completion::WhenDone, _) => job.handle.is_finished(),
            (Completion::AfterFrames(_), n) => job.frames >= n.unwrap_or(0),
        }
    }

    /// The end of a frame's updates: work due by `budget` is swapped in, and what is still
    /// pending is said in `frame`.
    pub(super) fn end_frame(
        &mut self,
        budget: &ShadowBudget,
        world: &mut ShadowWorld,
        frame: &mut ShadowFrame,
    ) {
        let Some(job) = &self.job else {
            frame.pending = None;
            return;
        };
        let drag = matches!(job.kind, PendingKind::Drag(_));
        if budget.completion == Completion::WhenDone && job.frames == 0 && !drag {
            // Small work completes in the frame that starts it (a pipelined drag frame is
            // never waited for).
            let until = Instant::now() + Duration::from_secs_f64(budget.frame_ms / 1e3);
            while !job.handle.is_finished() && Instant::now() < until {
                std::thread::sleep(Duration::from_micros(100));
            }
        }
        if self.is_due(job, budget) {
            self.complete_then(world, frame, Some(budget));
            frame.pending = self.job.as_ref().map(|j| self.info(j, budget));
            return;
        }
        frame.pending = Some(self.info(job, budget));
    }

    /// What `job` is, as a frame says it.
    fn info(&self, job: &Job, budget: &ShadowBudget) -> PendingInfo {
        let frames_left = match swap_after(budget, job.kind) {
            Some(n) => Some(n.saturating_sub(job.frames)),
            None => self.estimate_frames_left(job),
        };
        PendingInfo {
            kind: job.kind,
            receivers: job.receivers,
            frames: job.frames,
            frames_left,
        }
    }

    /// Frames until `job` is done, from the last work's time per receiver.
    fn estimate_frames_left(&self, job: &Job) -> Option<u32> {
        if job.receivers == 0 {
            return None; // a grab's bases, spawns: nothing to go by
        }
        let per = self.ms_per_receiver?;
        let interval = self.frame_interval?.as_secs_f64() * 1e3;
        let left = per * job.receivers as f64 - interval * job.frames as f64;
        Some((left.max(0.0) / interval.max(1e-3)).ceil() as u32)
    }

    /// The start of a frame: the work under way is one frame older.
    pub(super) fn begin_frame(&mut self) {
        let now = Instant::now();
        if let Some(last) = self.last_frame {
            self.frame_interval = Some(now - last);
        }
        self.last_frame = Some(now);
        if let Some(j) = &mut self.job {
            j.frames += 1;
        }
    }
}
