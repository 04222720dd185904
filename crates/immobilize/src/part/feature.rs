//! Features (what a finger touches) and fingers (where it sits) of a polygon, and the
//! errors of placing them.

use crate::kernel::ExactParam;

/// A feature of a polygon that a finger can touch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Feature {
    /// Edge `e<i>`, from vertex i to vertex i+1 (mod n), in file order.
    Edge(usize),
    /// Vertex `v<i>` (a finger there must be at a concave vertex).
    Vertex(usize),
}

impl std::fmt::Display for Feature {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Feature::Edge(i) => write!(f, "e{i}"),
            Feature::Vertex(i) => write!(f, "v{i}"),
        }
    }
}

/// A point finger: on an edge at parameter `t` in (0, 1) from vertex i toward vertex
/// i+1, or at a concave vertex.
#[derive(Clone, Debug, PartialEq)]
pub enum Finger {
    Edge { edge: usize, t: ExactParam },
    Vertex { vertex: usize },
}

impl Finger {
    /// A finger on edge `e<edge>` at the double `t`. Panics if `t` is not finite (use
    /// `Finger::Edge` with [`ExactParam`] to handle that case).
    pub fn edge(edge: usize, t: f64) -> Finger {
        Finger::Edge { edge, t: ExactParam::from_f64(t).expect("finite t") }
    }
    pub fn vertex(vertex: usize) -> Finger {
        Finger::Vertex { vertex }
    }
    pub fn feature(&self) -> Feature {
        match self {
            Finger::Edge { edge, .. } => Feature::Edge(*edge),
            Finger::Vertex { vertex } => Feature::Vertex(*vertex),
        }
    }
}

impl std::fmt::Display for Finger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Finger::Edge { edge, t } => write!(f, "e{edge}:{}", t.value()),
            Finger::Vertex { vertex } => write!(f, "v{vertex}"),
        }
    }
}

/// Why a finger cannot be placed on a part.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FingerError {
    MissingEdge { finger: usize, edge: usize, n: usize },
    MissingVertex { finger: usize, vertex: usize, n: usize },
    TOutOfRange { finger: usize, edge: usize, t: String },
    ConvexVertex { finger: usize, vertex: usize, straight: bool },
    TooMany { count: usize, max: usize },
    NoFingers,
    BadMu { mu: String },
}

impl std::fmt::Display for FingerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FingerError::MissingEdge { finger, edge, n } => {
                write!(f, "finger {finger}: edge e{edge} does not exist (the part has {n} edges, e0 to e{})", n - 1)
            }
            FingerError::MissingVertex { finger, vertex, n } => write!(
                f,
                "finger {finger}: vertex v{vertex} does not exist (the part has {n} vertices, v0 to v{})",
                n - 1
            ),
            FingerError::TOutOfRange { finger, edge, t } => {
                write!(f, "finger {finger}: on edge e{edge}, t = {t} is outside the open interval (0, 1)")
            }
            FingerError::ConvexVertex { finger, vertex, straight } => write!(
                f,
                "finger {finger}: vertex v{vertex} is {}; only a concave vertex can carry a vertex finger",
                if *straight { "a straight-angle vertex" } else { "convex" }
            ),
            FingerError::TooMany { count, max } => {
                write!(f, "{count} fingers given; at most {max} are supported")
            }
            FingerError::NoFingers => write!(f, "no fingers given"),
            FingerError::BadMu { mu } => {
                write!(f, "mu = {mu}: the friction coefficient must be finite and non-negative")
            }
        }
    }
}

impl std::error::Error for FingerError {}
