//! The one place engine errors become Python exceptions.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use immobilize::part::{FingerError, PolygonError};
use immobilize::query::QueryError;

create_exception!(_core, InvalidPartError, PyValueError, "The vertex list is not a valid simple polygon.");
create_exception!(_core, InvalidGraspError, PyValueError, "A finger cannot be placed as asked.");

pub fn part_error(py: Python<'_>, e: &PolygonError) -> PyErr {
    let (kind, vertices, edges): (&str, Vec<usize>, Vec<usize>) = match e {
        PolygonError::TooFewVertices { .. } => ("too-few-vertices", vec![], vec![]),
        PolygonError::NonFinite { vertex } => ("non-finite", vec![*vertex], vec![]),
        PolygonError::RepeatedVertex { first, second, .. } => ("repeated-vertex", vec![*first, *second], vec![]),
        PolygonError::ZeroLengthEdge { edge } => ("zero-length-edge", vec![], vec![*edge]),
        PolygonError::SelfIntersection { first, second, .. } => ("self-intersection", vec![], vec![*first, *second]),
        PolygonError::Span { large, small } => ("coordinate-span", vec![*large, *small], vec![]),
    };
    let err = InvalidPartError::new_err(e.to_string());
    let value = err.value(py);
    let _ = value.setattr("kind", kind);
    let _ = value.setattr("vertices", PyTuple::new(py, vertices).expect("tuple"));
    let _ = value.setattr("edges", PyTuple::new(py, edges).expect("tuple"));
    err
}

pub fn grasp_error(py: Python<'_>, e: &FingerError, grasp: Option<usize>) -> PyErr {
    let finger = match e {
        FingerError::MissingEdge { finger, .. }
        | FingerError::MissingVertex { finger, .. }
        | FingerError::TOutOfRange { finger, .. }
        | FingerError::ConvexVertex { finger, .. } => Some(*finger),
        _ => None,
    };
    let msg = match grasp {
        Some(g) => format!("grasp {g}, {e}"),
        None => e.to_string(),
    };
    let kind = match e {
        FingerError::MissingEdge { .. } => "missing-edge",
        FingerError::MissingVertex { .. } => "missing-vertex",
        FingerError::TOutOfRange { .. } => "t-out-of-range",
        FingerError::ConvexVertex { .. } => "convex-vertex",
        FingerError::TooMany { .. } => "too-many-fingers",
        FingerError::NoFingers => "no-fingers",
        FingerError::BadMu { .. } => "bad-mu",
    };
    let err = InvalidGraspError::new_err(msg);
    let value = err.value(py);
    let _ = value.setattr("finger", finger);
    let _ = value.setattr("grasp", grasp);
    let _ = value.setattr("kind", kind);
    err
}

/// A question the engine does not answer as asked: a bad finger, feature or `mu` as
/// [`grasp_error`], options that do not go together as `ValueError`.
pub fn query_error(py: Python<'_>, e: &QueryError) -> PyErr {
    match e {
        QueryError::Finger(f) => grasp_error(py, f, None),
        QueryError::Invalid(m) => PyValueError::new_err(m.clone()),
    }
}
