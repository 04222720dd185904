//! Parts: the shapes fingers hold.
//!
//! A [`Polygon`] is a simple polygon given by its vertices in either orientation. Its
//! features (parry's `FeatureId` idea) are edges `e<i>` (vertex i to vertex i+1, in file
//! order) and vertices `v<i>`; only concave (reflex) vertices can carry a finger at the
//! vertex, where the finger pushes along both incident edge normals.

pub(crate) mod feature;
pub(crate) mod polygon;

pub use feature::{Feature, Finger, FingerError};
pub use polygon::{validate_fingers, Orientation, Polygon, PolygonError, MAX_FINGERS};

/// A part kind: the features fingers can touch and the fingers placed on them. Every part
/// kind (the simple polygon now; parts bounded by arcs, rectilinear polyhedra and hinged
/// chains to come) implements it, and then the questions the engine answers about it:
/// [`crate::closure::Check`] (one grasp), [`crate::enumerate::Enumerate`] (every grasp:
/// counts, per-feature counts, batched streams, samples, rankings, witnesses) and
/// [`crate::enumerate::Regions`] (independent regions). ARCHITECTURE.md, "Adding a part
/// kind", lists the files a new kind adds.
pub trait Part: Sync {
    /// What one finger touches (a polygon: an edge or a concave vertex).
    type Feature: Copy + Ord + std::hash::Hash + std::fmt::Debug + std::fmt::Display + Send + Sync;
    /// A finger placed on a feature (a polygon: an edge at `t`, or a concave vertex).
    type Finger: Clone + std::fmt::Debug + std::fmt::Display + Send + Sync;
    /// The part kind's name in part files (`"type"`).
    const KIND: &'static str;
    /// Checks that every feature exists on the part and can carry a finger.
    fn validate_features(&self, features: &[Self::Feature]) -> Result<(), FingerError>;
}
