//! glTF 2.0 in and out.
//!
//! Loading flattens the node hierarchy to world transforms, keeps node names as object names,
//! takes the emissive material's primitives as the area light, reads `extras.static`, and merges
//! coplanar adjacent triangles back into convex faces.

mod buffers;
mod builder;
mod faces;
mod load;
mod write;

pub use crate::lit_mesh::{ExportMesh, ExportObject, export_objects};
pub use builder::{GltfBuilder, glb_bytes};
pub use faces::{MeshFaces, weld};
pub use load::{LoadStats, LoadedScene, load_gltf, load_gltf_slice, load_scene};
pub use write::{
    GenMesh, GenNode, GenScene, scene_gltf_string, write_atomically, write_irradiance_glb,
    write_scene_glb, write_scene_gltf,
};

use thiserror::Error;

/// Why a glTF file could not be loaded. Every message names the file.
#[derive(Debug, Error)]
pub enum LoadError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {error}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file is not valid glTF (malformed JSON, bad GLB header, failed validation).
    #[error("{file}: not a valid glTF file: {problem}")]
    Format {
        /// The file.
        file: String,
        /// What the glTF parser said.
        problem: String,
    },
    /// A buffer is missing, truncated or unreadable.
    #[error("{file}: buffer {index} {problem}")]
    Buffer {
        /// The file.
        file: String,
        /// Buffer index.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// An accessor points outside its buffer, or has the wrong type.
    #[error("{file}: mesh '{mesh}' primitive {primitive}: {problem}")]
    Accessor {
        /// The file.
        file: String,
        /// Mesh name or index.
        mesh: String,
        /// Primitive index.
        primitive: usize,
        /// What is wrong.
        problem: String,
    },
    /// The emissive primitives do not form one convex polygon.
    #[error("{file}: {problem}")]
    Light {
        /// The file.
        file: String,
        /// What is wrong.
        problem: String,
    },
    /// The scene is geometrically invalid (see [`shadow_dm::SceneError`]).
    #[error("{file}: {error}")]
    Scene {
        /// The file.
        file: String,
        /// The validation error.
        error: shadow_dm::SceneError,
    },
}
