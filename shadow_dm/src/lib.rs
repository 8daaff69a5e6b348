#![doc = include_str!("../README.md")]

pub mod dm;
pub mod dmtree;
pub mod eval;
pub mod geom;
pub mod illum;
pub mod mesh;
pub mod model;
pub mod order;
pub mod reference;
pub mod scene;
pub mod tiling;
pub mod volumes;

pub use dm::{Detail, DiscontinuityMesh, DmOptions, DmStats, UpdateStats};
pub use eval::accuracy::{AccuracyReport, evaluate, score};
pub use eval::sampling::sample_receivers;
pub use geom::tolerances::Tolerances;
pub use model::desc::{FaceDesc, LightDesc, ObjectDesc, SceneDesc};
pub use model::error::{PolygonError, SceneError, TransformError};
pub use model::{AreaLight, Face, FaceId, Object, ObjectId};
pub use reference::exact::{ExactReference, SamplePoint};
pub use reference::monte_carlo::{McEstimate, irradiance_mc};
pub use scene::{Scene, check_transform};
