//! Replays: RON scripts of frame-indexed events (grab, move along keyframes or a path,
//! release, spawn, despawn, move or resize the light) run headless through the shadow system,
//! deterministically (the same script gives the same mesh, bit for bit).

pub mod runner;
pub mod script;

pub use runner::{
    CompletedRecord, FrameRecord, Lag, PendingRecord, Percentiles, PhaseMs, ReplayRun, percentile,
};
pub use script::{Action, Event, Replay, ReplayError, Shape};
