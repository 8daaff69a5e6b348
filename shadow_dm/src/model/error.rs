//! Typed errors for scene input.

use thiserror::Error;

/// What is wrong with one polygon (a face or the light).
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("has {0} vertices; a polygon needs at least 3")]
    TooFewVertices(usize),
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} is not finite: {value:?}")]
    NonFinite {
        /// Index of the vertex.
        vertex: usize,
        /// Its coordinates.
        value: [f64; 3],
    },
    /// The polygon has (almost) no area.
    #[error("has zero area ({area:e}, diameter {diameter:e})")]
    ZeroArea {
        /// Area found.
        area: f64,
        /// Its bounding-box diagonal.
        diameter: f64,
    },
    /// A vertex lies off the polygon's plane by more than the tolerance.
    #[error(
        "is not planar: vertex {vertex} is {distance:e} off its plane (tolerance {tolerance:e})"
    )]
    NonPlanar {
        /// Index of the vertex.
        vertex: usize,
        /// Its distance to the fitted plane.
        distance: f64,
        /// The tolerance it broke.
        tolerance: f64,
    },
    /// The polygon is not convex (or winds more than once).
    #[error("is not convex at vertex {vertex}")]
    NonConvex {
        /// Index of the offending vertex.
        vertex: usize,
    },
}

/// Why a scene could not be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SceneError {
    /// A face of an object is invalid.
    #[error("object '{object}' face {face} {error}")]
    Face {
        /// Name of the object.
        object: String,
        /// Index of the face within the object.
        face: usize,
        /// What is wrong.
        error: PolygonError,
    },
    /// The light polygon is invalid.
    #[error("light {index}: the light polygon {error}")]
    Light {
        /// Which light (in the description's order).
        index: usize,
        /// What is wrong with it.
        error: PolygonError,
    },
    /// The light's radiance is not a finite positive number.
    #[error("light {index}: the radiance {radiance} is not a finite positive number")]
    LightRadiance {
        /// Which light.
        index: usize,
        /// Its radiance.
        radiance: f64,
    },
    /// A light index past the scene's lights.
    #[error("no light {index}: the scene has {count}")]
    NoSuchLight {
        /// The index asked for.
        index: usize,
        /// How many lights the scene has.
        count: usize,
    },
    /// The scene has no light.
    #[error("the scene has no area light (no emissive polygon)")]
    NoLight,
}

/// Why an object could not be moved. The scene is unchanged.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum TransformError {
    /// No object has this id.
    #[error("no object {0}")]
    UnknownObject(u32),
    /// The transform has a NaN or infinite entry.
    #[error("the transform of '{0}' is not finite")]
    NotFinite(String),
    /// The transform flattens or mirrors the object (its linear part's determinant is not
    /// positive).
    #[error(
        "the transform of '{object}' is degenerate or mirrors it (determinant {determinant:e})"
    )]
    Degenerate {
        /// The object.
        object: String,
        /// The determinant of the linear part.
        determinant: f64,
    },
    /// A static object cannot be moved.
    #[error("'{0}' is static")]
    Static(String),
}
