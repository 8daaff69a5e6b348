//! Replay scripts (RON): a scene, a fixed frame time, a frame count, and frame-indexed events.
//! The schema is in the README; [`Replay::load`] parses and checks a file, naming the event
//! and frame of anything wrong.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// A replay script.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Replay {
    /// A built-in scene name, or a glTF/GLB path (relative to the replay file).
    pub scene: String,
    /// Seconds per frame (fixed; reports use it to turn frames into time): each frame's slot.
    #[serde(default = "default_frame_time")]
    pub frame_time: f64,
    /// Frames a second, as a headset paces them: `frame_time` is then `1 / hz` (give one or
    /// the other).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "some",
        serialize_with = "plain"
    )]
    pub hz: Option<f64>,
    /// Frames to run.
    pub frames: u32,
    /// Refine the mesh (full detail) as the viewer does; `false` for extremal-free, unrefined
    /// meshes.
    #[serde(default = "yes")]
    pub refine: bool,
    /// The shadow system's share of a frame, ms: frames over it are flagged in the report.
    #[serde(default = "default_budget_ms")]
    pub budget_ms: f64,
    /// Work that does not fit in a frame (a release's full shadows and refinement, a light
    /// change's rebuild, a grab's drag bases) runs on a worker thread and is swapped in exactly this many frames
    /// after it starts (0: in its own frame, on the frame's threads), so a replay shows the
    /// same meshes at the same frames on any machine. Frames with work pending are paced to
    /// `frame_time`, as a display would pace them, so the worker gets the time it would have.
    #[serde(default = "default_complete_after")]
    pub complete_after: u32,
    /// With work off the frame (`complete_after` above 0), a grabbed object's drag frame runs
    /// on the worker too and is swapped in exactly this many frames after it starts (at least
    /// 1); moves made meanwhile go into the next one, started at the swap.
    #[serde(default = "default_drag_lag")]
    pub drag_lag: u32,
    /// A grab's drag bases, built off the frame, are swapped in this many frames after the
    /// grab (the drag's moves wait for them); by default `complete_after`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "some",
        serialize_with = "plain"
    )]
    pub grab_lag: Option<u32>,
    /// What happens, by frame.
    #[serde(default)]
    pub events: Vec<Event>,
}

fn default_frame_time() -> f64 {
    1.0 / 60.0
}

fn default_budget_ms() -> f64 {
    2.0
}

fn default_complete_after() -> u32 {
    6
}

fn default_drag_lag() -> u32 {
    1
}

fn yes() -> bool {
    true
}

/// Something that happens at a frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// The frame it happens at (0-based), before that frame's shadow update.
    pub frame: u32,
    /// What.
    pub action: Action,
}

/// What an event does. Offsets are translations from the object's rest position (where the
/// scene file put it), in scene units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Action {
    /// Start dragging an object: its shadows carry extremal detail until released.
    Grab(String),
    /// Release it: the full shadows and refinement come back.
    Release(String),
    /// Put an object at an offset at once.
    Move {
        /// The object.
        object: String,
        /// Its offset from rest.
        to: (f64, f64, f64),
    },
    /// Move an object through keyframes: (frame, offset), frames increasing; linear between
    /// them, starting at the first key's frame.
    Keyframes {
        /// The object.
        object: String,
        /// (frame, offset from rest).
        keys: Vec<(u32, (f64, f64, f64))>,
    },
    /// Move an object along a polyline of offsets over `frames` frames from this event's
    /// frame, at constant speed.
    Path {
        /// The object.
        object: String,
        /// Offsets from rest, at least two.
        points: Vec<(f64, f64, f64)>,
        /// Frames it takes.
        frames: u32,
    },
    /// Add an object (draggable).
    Spawn {
        /// Its name (unique).
        name: String,
        /// Its shape.
        shape: Shape,
    },
    /// Take an object out of the scene.
    Despawn(String),
    /// Set a light to the scene's light as loaded, scaled about its centre and moved.
    Light {
        /// Size factor (> 0).
        scale: f64,
        /// Translation.
        offset: (f64, f64, f64),
        /// Which light (the scene's order, from 0: `light: 1`); every light when left out.
        #[serde(
            default,
            skip_serializing_if = "Option::is_none",
            deserialize_with = "some",
            serialize_with = "plain"
        )]
        light: Option<usize>,
    },
}

/// An optional field written plainly (`light: 2`, `hz: 90`), not as RON's `Some(2)`.
fn some<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Deserialize<'de>,
{
    T::deserialize(d).map(Some)
}

fn plain<S: serde::Serializer, T: Serialize>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(x) => x.serialize(s),
        None => s.serialize_none(),
    }
}

/// The shape of a spawned object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// An axis-aligned box (closed solid).
    Cuboid {
        /// Low corner.
        min: (f64, f64, f64),
        /// High corner.
        max: (f64, f64, f64),
    },
    /// A copy of an object of the scene (at its rest position), moved by `offset`.
    CopyOf {
        /// The object copied.
        object: String,
        /// Where the copy goes, relative to the original.
        offset: (f64, f64, f64),
    },
}

/// Why a replay cannot run.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file cannot be read.
    #[error("{0}: {1}")]
    Io(PathBuf, std::io::Error),
    /// Not valid RON for the schema.
    #[error("{0}: {1}")]
    Parse(PathBuf, Box<ron::error::SpannedError>),
    /// A field out of range.
    #[error("replay: {0}")]
    Invalid(String),
    /// An event that cannot be carried out.
    #[error("replay event {index} (frame {frame}): {why}")]
    Event {
        /// Its place in the list (0-based).
        index: usize,
        /// Its frame.
        frame: u32,
        /// Why.
        why: String,
    },
    /// The scene does not load.
    #[error("replay scene '{0}': {1}")]
    Scene(String, String),
}

impl Replay {
    /// Parses RON text.
    pub fn parse(text: &str, origin: &Path) -> Result<Replay, ReplayError> {
        let mut r: Replay = ron::from_str(text)
            .map_err(|e| ReplayError::Parse(origin.to_path_buf(), Box::new(e)))?;
        if let Some(h) = r.hz {
            if r.frame_time != default_frame_time() && (r.frame_time * h - 1.0).abs() > 1e-9 {
                return Err(ReplayError::Invalid(format!(
                    "hz {h} and frame_time {} disagree: give one of them",
                    r.frame_time
                )));
            }
            r.set_hz(h)?;
        }
        r.check()?;
        Ok(r)
    }

    /// The mesh's options: refined (full detail) unless `refine` is false.
    pub fn dm_options(&self) -> shadow_dm::DmOptions {
        let mut opts = shadow_dm::DmOptions::default();
        if !self.refine {
            opts.refine = None;
        }
        opts
    }

    /// Paces the replay at `hz` frames a second (finite, above 0): each frame's slot is
    /// `1 / hz` s.
    pub fn set_hz(&mut self, hz: f64) -> Result<(), ReplayError> {
        if !(hz.is_finite() && hz > 0.0) {
            return Err(ReplayError::Invalid(format!(
                "hz {hz} must be a positive number of frames a second"
            )));
        }
        self.hz = Some(hz);
        self.frame_time = 1.0 / hz;
        Ok(())
    }

    /// Reads and checks a replay file.
    pub fn load(path: &Path) -> Result<Replay, ReplayError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| ReplayError::Io(path.to_path_buf(), e))?;
        Replay::parse(&text, path)
    }

    /// Where its scene is, for a replay read from `file`: a file beside the replay when
    /// there is one, else the name as given (a built-in scene or a path).
    pub fn scene_arg(&self, file: &Path) -> String {
        let beside = file
            .parent()
            .map(|d| d.join(&self.scene))
            .filter(|p| p.exists());
        match beside {
            Some(p) => p.to_string_lossy().into_owned(),
            None => self.scene.clone(),
        }
    }

    /// The replay as RON text.
    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .expect("a replay serializes")
    }

    /// Checks what can be checked without the scene: frame time, frames, event frames, key
    /// order, path lengths, light scale, finite numbers.
    pub fn check(&self) -> Result<(), ReplayError> {
        if !(self.frame_time.is_finite() && self.frame_time > 0.0) {
            return Err(ReplayError::Invalid(format!(
                "frame_time {} must be a positive number of seconds",
                self.frame_time
            )));
        }
        if self.frames == 0 {
            return Err(ReplayError::Invalid("frames must be at least 1".into()));
        }
        if self.grab_lag == Some(0) {
            return Err(ReplayError::Invalid(
                "grab_lag must be at least 1 frame (or left out: complete_after)".into(),
            ));
        }
        if self.drag_lag == 0 {
            return Err(ReplayError::Invalid(
                "drag_lag must be at least 1 frame (complete_after: 0 runs everything in its frame)"
                    .into(),
            ));
        }
        crate::shadow::pending::ShadowBudget::new(
            self.budget_ms,
            crate::shadow::pending::Completion::AfterFrames(self.complete_after),
        )
        .map_err(|e| ReplayError::Invalid(format!("budget_ms: {e}")))?;
        let finite = |v: &(f64, f64, f64)| v.0.is_finite() && v.1.is_finite() && v.2.is_finite();
        for (index, e) in self.events.iter().enumerate() {
            let bad = |why: String| ReplayError::Event {
                index,
                frame: e.frame,
                why,
            };
            if e.frame >= self.frames {
                return Err(bad(format!("frame past the end (frames: {})", self.frames)));
            }
            match &e.action {
                Action::Move { to, .. } if !finite(to) => {
                    return Err(bad("offset not finite".into()));
                }
                Action::Keyframes { keys, .. } => {
                    if keys.is_empty() {
                        return Err(bad("no keyframes".into()));
                    }
                    if keys.windows(2).any(|w| w[1].0 <= w[0].0) {
                        return Err(bad("keyframes must have increasing frames".into()));
                    }
                    if keys[0].0 < e.frame {
                        return Err(bad("the first keyframe lies before the event".into()));
                    }
                    if keys.iter().any(|k| !finite(&k.1)) {
                        return Err(bad("keyframe offset not finite".into()));
                    }
                }
                Action::Path { points, frames, .. } => {
                    if points.len() < 2 || *frames == 0 {
                        return Err(bad("a path needs two points and at least one frame".into()));
                    }
                    if points.iter().any(|p| !finite(p)) {
                        return Err(bad("path point not finite".into()));
                    }
                }
                Action::Light { scale, offset, .. }
                    if !(scale.is_finite() && *scale > 0.0 && finite(offset)) =>
                {
                    return Err(bad(format!(
                        "light scale {scale} must be positive and the offset finite"
                    )));
                }
                Action::Spawn { shape, .. } => match shape {
                    Shape::Cuboid { min, max }
                        if !(finite(min)
                            && finite(max)
                            && min.0 < max.0
                            && min.1 < max.1
                            && min.2 < max.2) =>
                    {
                        return Err(bad("a cuboid needs finite min < max on every axis".into()));
                    }
                    Shape::CopyOf { offset, .. } if !finite(offset) => {
                        return Err(bad("offset not finite".into()));
                    }
                    _ => {}
                },
                _ => {}
            }
        }
        Ok(())
    }
}

/// The offset of a keyframed object at `frame` (None before the first key).
pub fn keyframe_offset(keys: &[(u32, (f64, f64, f64))], frame: u32) -> Option<glam::DVec3> {
    let v = |p: (f64, f64, f64)| glam::DVec3::new(p.0, p.1, p.2);
    let first = keys.first()?;
    if frame < first.0 {
        return None;
    }
    for w in keys.windows(2) {
        let (a, b) = (w[0], w[1]);
        if frame <= b.0 {
            let t = (frame - a.0) as f64 / (b.0 - a.0) as f64;
            return Some(v(a.1).lerp(v(b.1), t));
        }
    }
    Some(v(keys[keys.len() - 1].1))
}

/// The offset along a polyline `points` at fraction `t` in [0, 1] of its length.
pub fn path_offset(points: &[(f64, f64, f64)], t: f64) -> glam::DVec3 {
    let v: Vec<glam::DVec3> = points
        .iter()
        .map(|p| glam::DVec3::new(p.0, p.1, p.2))
        .collect();
    let total: f64 = v.windows(2).map(|w| w[0].distance(w[1])).sum();
    if total == 0.0 {
        return v[0];
    }
    let mut left = t.clamp(0.0, 1.0) * total;
    for w in v.windows(2) {
        let l = w[0].distance(w[1]);
        if left <= l {
            return w[0].lerp(w[1], if l > 0.0 { left / l } else { 0.0 });
        }
        left -= l;
    }
    v[v.len() - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_parses_and_bad_ones_say_where() {
        let ok = r#"Replay(scene: "15cubes", frames: 10, events: [
            (frame: 0, action: Grab("cube3")),
            (frame: 0, action: Path(object: "cube3", points: [(0, 0, 0), (1, 0, 0)], frames: 8)),
            (frame: 8, action: Release("cube3")),
            (frame: 9, action: Light(scale: 0.5, offset: (0, 0, 0))),
            (frame: 9, action: Light(scale: 0.5, offset: (0, 0, 0), light: 1)),
        ])"#;
        let r = Replay::parse(ok, Path::new("t.ron")).unwrap();
        assert_eq!(r.events.len(), 5);
        assert!(matches!(
            r.events[4].action,
            Action::Light { light: Some(1), .. }
        ));
        // It writes back as it reads.
        let again = Replay::parse(&r.to_ron(), Path::new("t.ron")).unwrap();
        assert_eq!(again, r);
        assert!(r.refine);
        assert_eq!(Replay::parse(&r.to_ron(), Path::new("again")).unwrap(), r);

        let late = ok.replace("frame: 9", "frame: 10");
        let e = Replay::parse(&late, Path::new("t.ron")).unwrap_err();
        assert!(
            matches!(
                e,
                ReplayError::Event {
                    index: 3,
                    frame: 10,
                    ..
                }
            ),
            "{e}"
        );
        let extra = ok.replace("frames: 8)", "frames: 8, speed: 2)");
        let e = Replay::parse(&extra, Path::new("t.ron")).unwrap_err();
        assert!(e.to_string().contains("speed"), "{e}");
        let typo = ok.replace("Grab", "Grub");
        let e = Replay::parse(&typo, Path::new("t.ron")).unwrap_err();
        assert!(e.to_string().starts_with("t.ron: "), "{e}");
        let keys = r#"Replay(scene: "x", frames: 10, events: [
            (frame: 0, action: Keyframes(object: "a", keys: [(5, (0, 0, 0)), (3, (1, 0, 0))]))])"#;
        assert!(Replay::parse(keys, Path::new("k")).is_err());
    }

    #[test]
    fn keyframes_and_paths_interpolate() {
        let keys = [
            (2, (0.0, 0.0, 0.0)),
            (6, (4.0, 0.0, 0.0)),
            (8, (4.0, 2.0, 0.0)),
        ];
        assert_eq!(keyframe_offset(&keys, 1), None);
        assert_eq!(keyframe_offset(&keys, 4).unwrap().x, 2.0);
        assert_eq!(keyframe_offset(&keys, 7).unwrap().y, 1.0);
        assert_eq!(keyframe_offset(&keys, 50).unwrap().y, 2.0);
        let pts = [(0.0, 0.0, 0.0), (3.0, 0.0, 0.0), (3.0, 1.0, 0.0)];
        assert_eq!(path_offset(&pts, 0.75).x, 3.0);
        assert!((path_offset(&pts, 0.5).x - 2.0).abs() < 1e-12);
    }
}
