//! Parts: the shapes fingers hold.
//!
//! A [`Polygon`] is a simple polygon given by its vertices in either orientation. Its
//! features (parry's `FeatureId` idea) are edges `e<i>` (vertex i to vertex i+1, in file
//! order) and vertices `v<i>`; only concave (reflex) vertices can carry a finger at the
//! vertex, where the finger pushes along both incident edge normals.

mod feature;
mod polygon;

pub use feature::{Feature, Finger, FingerError};
pub use polygon::{Orientation, Polygon, PolygonError};
