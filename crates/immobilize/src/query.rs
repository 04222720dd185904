//! What the engine is asked about a part: one [`Query`] value carries every option of an
//! enumeration (the kind of immobility, the finger limit, minimal or every combination,
//! ranking, sampling, the algorithm), so that every part kind answers every question
//! through the same few methods ([`crate::enumerate::Enumerate`]) and a new option is a
//! field, not a new function.
//!
//! ```
//! use immobilize::enumerate::Enumerate;
//! use immobilize::part::Polygon;
//! use immobilize::query::{Kind, Query};
//! use immobilize::kernel::ExactParam;
//! let part = Polygon::new(vec![[0.,0.],[3.,0.],[3.,1.],[1.,1.],[1.,3.],[0.,3.]]).unwrap();
//! let form = part.count(&Query::new(Kind::Form), &mut |_, _| true).unwrap();
//! assert_eq!(form["4e"], 4);
//! let mu = ExactParam::from_f64(0.5).unwrap();
//! let force = part.count(&Query::new(Kind::Force(mu)).max_fingers(2), &mut |_, _| true).unwrap();
//! assert!(force.values().sum::<u64>() > 0);
//! ```

use std::collections::BTreeMap;

use crate::kernel::ExactParam;
use crate::part::FingerError;

/// The kind of immobility asked for.
#[derive(Clone, Debug, PartialEq)]
pub enum Kind {
    /// Frictionless form closure (first-order immobility).
    Form,
    /// Force closure with Coulomb friction `mu >= 0` (`mu = 0` is form closure).
    Force(ExactParam),
    /// Second-order immobility with frictionless fingers (curvature effects).
    SecondOrder,
}

impl Kind {
    /// The name records and the command line use: `form`, `force`, `second-order`.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Form => "form",
            Kind::Force(_) => "force",
            Kind::SecondOrder => "second-order",
        }
    }

    /// The default finger limit: four frictionless fingers for form closure, three
    /// otherwise.
    pub fn default_fingers(&self) -> usize {
        match self {
            Kind::Form => 4,
            Kind::Force(_) | Kind::SecondOrder => 3,
        }
    }
}

/// Ranking by robustness: every combination gets its most robust region and the grasps
/// come best first (largest margin; ties by fewer fingers, then features).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rank {
    /// Keep only the best `top` combinations.
    pub top: Option<usize>,
    /// Keep only combinations whose margin is at least this (length units).
    pub min_margin: f64,
}

/// A uniform sample: `size` combinations drawn among all sets of that many, in output
/// order, deterministic per `seed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sample {
    pub size: u64,
    pub seed: u64,
}

/// How combinations are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Algorithm {
    /// The fastest exact routine per combination type.
    #[default]
    Fast,
    /// Every candidate multiset decided on its own: the brute-force baseline the fast
    /// routines are measured and tested against.
    CandidateLoop,
}

/// One question about a part's grasps.
#[derive(Clone, Debug, PartialEq)]
pub struct Query {
    pub kind: Kind,
    pub max_fingers: usize,
    /// Also report combinations of which a proper sub-multiset already holds the part.
    pub include_redundant: bool,
    pub rank: Option<Rank>,
    pub sample: Option<Sample>,
    pub algorithm: Algorithm,
    /// Build a witness placement for every grasp (counting never does).
    pub witnesses: bool,
    /// Keep only grasps whose witness has at least this quality
    /// ([`crate::closure::quality`]); counts then come from the listed grasps.
    pub min_quality: Option<f64>,
    /// Report the grasps best quality first (`Some(top)`: the first `top` only).
    pub by_quality: Option<Option<usize>>,
}

impl Query {
    /// The minimal combinations of `kind` with its default finger limit, with witnesses.
    pub fn new(kind: Kind) -> Query {
        let max_fingers = kind.default_fingers();
        Query {
            kind,
            max_fingers,
            include_redundant: false,
            rank: None,
            sample: None,
            algorithm: Algorithm::Fast,
            witnesses: true,
            min_quality: None,
            by_quality: None,
        }
    }

    pub fn max_fingers(self, k: usize) -> Query {
        Query { max_fingers: k, ..self }
    }

    pub fn include_redundant(self, yes: bool) -> Query {
        Query { include_redundant: yes, ..self }
    }

    pub fn ranked(self, rank: Rank) -> Query {
        Query { rank: Some(rank), ..self }
    }

    pub fn sampled(self, size: u64, seed: u64) -> Query {
        Query { sample: Some(Sample { size, seed }), ..self }
    }

    pub fn algorithm(self, algorithm: Algorithm) -> Query {
        Query { algorithm, ..self }
    }

    pub fn witnesses(self, yes: bool) -> Query {
        Query { witnesses: yes, ..self }
    }

    /// Keep only grasps of at least quality `q`.
    pub fn min_quality(self, q: f64) -> Query {
        Query { min_quality: Some(q), ..self }
    }

    /// Best quality first; `top`: the first `top` grasps only.
    pub fn by_quality(self, top: Option<usize>) -> Query {
        Query { by_quality: Some(top), ..self }
    }

    /// Does the answer read the grasps' qualities (a filter or a ranking by quality)?
    pub fn reads_quality(&self) -> bool {
        self.min_quality.is_some() || self.by_quality.is_some()
    }

    /// Whether the query asks for the plain stream of minimal or redundant combinations
    /// (no ranking, no sample).
    pub fn is_plain(&self) -> bool {
        self.rank.is_none() && self.sample.is_none()
    }

    /// Checks the options against each other: ranking is for minimal form-closure
    /// combinations of 2 to 4 fingers, second-order immobility for 2 or 3 minimal
    /// fingers, `mu >= 0`, sampling for plain form closure.
    pub fn validate(&self) -> Result<(), QueryError> {
        let invalid = |m: String| Err(QueryError::Invalid(m));
        if let Some(r) = &self.rank {
            let m = r.min_margin;
            if !m.is_finite() || m < 0.0 {
                return invalid(format!("min_margin = {m}: expected a finite number >= 0"));
            }
            if self.kind != Kind::Form {
                return invalid(
                    "ranking by margin (rank, top, min_margin) is for form closure: no mu, no second order".into(),
                );
            }
            if self.include_redundant {
                return invalid("ranking by margin reports minimal combinations only".into());
            }
            if !(2..=4).contains(&self.max_fingers) {
                return invalid(format!("max_fingers = {}: expected 2 to 4", self.max_fingers));
            }
        }
        match &self.kind {
            Kind::SecondOrder => {
                if !(2..=3).contains(&self.max_fingers) {
                    return invalid(format!(
                        "max_fingers = {}: expected 2 or 3 for second-order immobility",
                        self.max_fingers
                    ));
                }
                if self.include_redundant {
                    return invalid("include_redundant is not available for second-order enumeration".into());
                }
            }
            Kind::Force(mu) => crate::closure::validate_mu(mu).map_err(QueryError::Finger)?,
            Kind::Form => {}
        }
        if let Some(q) = self.min_quality {
            if !q.is_finite() || q < 0.0 {
                return invalid(format!("min_quality = {q}: expected a finite number >= 0"));
            }
        }
        if self.by_quality.is_some() && self.rank.is_some() {
            return invalid("rank by margin or by quality, not both".into());
        }
        if self.reads_quality() && !self.witnesses {
            return invalid("the quality is of a witness: min_quality and ranking by quality need witnesses".into());
        }
        if self.sample.is_some() && (self.kind != Kind::Form || self.rank.is_some()) {
            return invalid("sampling (sample=K) is for form closure: no mu, no second order, no ranking".into());
        }
        Ok(())
    }
}

/// A question the engine does not answer as asked.
#[derive(Clone, Debug, PartialEq)]
pub enum QueryError {
    /// A finger, a feature or the friction coefficient is invalid for the part.
    Finger(FingerError),
    /// Options that do not go together, or out of range.
    Invalid(String),
}

impl std::fmt::Display for QueryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            QueryError::Finger(e) => e.fmt(f),
            QueryError::Invalid(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for QueryError {}

impl From<QueryError> for std::io::Error {
    fn from(e: QueryError) -> std::io::Error {
        std::io::Error::new(std::io::ErrorKind::InvalidInput, e)
    }
}

/// Progress and interruption, one parameter: called with `(done, total)` work units
/// between chunks of work; returning `false` stops the run with an
/// [`Interrupted`](std::io::ErrorKind::Interrupted) error.
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64) -> bool;

/// Counts per combination type: `"4e"`, `"1v+2e"`, `"4e(1x2)"` (one edge carrying two
/// fingers), ... (see [`crate::grasp::combination_type`]).
pub type Counts = BTreeMap<String, u64>;

/// Per combination type, how many combinations use each feature (once per combination),
/// indexed as the part kind numbers its features (a polygon: edge `i` at `i`, vertex `i`
/// at `n + i`).
pub type FeatureCounts = BTreeMap<String, Vec<u64>>;

/// A question about independent patch regions (thesis chapter 7): every edge cut into
/// closed patches of length `epsilon` (the part's length unit), combinations of at most
/// `max_fingers` fingers, at most `max_patches` patches on all edges together (a small
/// `epsilon` asks for work and memory in proportion: the bound says so before any).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PatchQuery {
    pub epsilon: f64,
    pub max_fingers: usize,
    pub max_patches: u64,
}

impl PatchQuery {
    /// The default bound on the patches of all edges together: 2^24 (a grid of 128 MiB).
    pub const MAX_PATCHES: u64 = 1 << 24;

    pub fn new(epsilon: f64) -> PatchQuery {
        PatchQuery { epsilon, max_fingers: 4, max_patches: Self::MAX_PATCHES }
    }

    /// `epsilon` finite and positive, 2 to 4 fingers.
    pub fn validate(&self) -> Result<(), QueryError> {
        check_epsilon(self.epsilon)?;
        if !(2..=4).contains(&self.max_fingers) {
            return Err(QueryError::Invalid(format!("max_fingers = {}: expected 2 to 4", self.max_fingers)));
        }
        Ok(())
    }
}

/// A patch length: finite and positive.
pub fn check_epsilon(epsilon: f64) -> Result<(), QueryError> {
    if epsilon.is_finite() && epsilon > 0.0 {
        Ok(())
    } else {
        Err(QueryError::Invalid(format!("epsilon = {epsilon}: expected a finite patch length > 0")))
    }
}
