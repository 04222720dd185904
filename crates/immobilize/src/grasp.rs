//! What every enumerator reports: a *combination* (a multiset of features, one finger
//! each) with a *witness* (a placement of the fingers that holds the part), and what some
//! questions add to it: where the normals of a second-order grasp meet ([`Meet`]), the
//! most robust region of a form-closure grasp ([`Region`]), the patch tuples of
//! independent regions ([`PatchRegion`]). The records of `io` are these types written
//! out; the binding's numpy columns are these types laid flat.

use crate::part::{Feature, Finger};

/// One reported combination.
#[derive(Clone, Debug)]
pub struct Grasp {
    /// Sorted multiset of features, one finger each.
    pub features: Vec<Feature>,
    /// A proper sub-multiset already holds the part with the same kind of immobility.
    pub redundant: bool,
    /// A placement that holds the part (form closure, force closure or second-order
    /// immobility, as asked; exactly checked), in the order of `features`; empty when the
    /// question asked for no witnesses.
    pub witness: Vec<Finger>,
    /// Second-order records: where the normals of the witness meet, and the room there is.
    pub meet: Option<Box<Meet>>,
    /// Ranked form-closure records: the most robust region, whose centre is the witness.
    pub region: Option<Box<Region>>,
    /// The wrench-space quality of the witness ([`crate::closure::quality`]); NaN when
    /// not computed (no witness).
    pub quality: f64,
}

/// Equal when every field is; two qualities not computed (NaN) are equal.
impl PartialEq for Grasp {
    fn eq(&self, o: &Grasp) -> bool {
        self.features == o.features
            && self.redundant == o.redundant
            && self.witness == o.witness
            && self.meet == o.meet
            && self.region == o.region
            && (self.quality == o.quality || (self.quality.is_nan() && o.quality.is_nan()))
    }
}

impl Grasp {
    /// A combination without a witness (yet).
    pub fn combination(features: Vec<Feature>, redundant: bool) -> Grasp {
        Grasp { features, redundant, witness: Vec::new(), meet: None, region: None, quality: f64::NAN }
    }
}

/// How a second-order grasp holds the part.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Via {
    /// Three lines of force meet at one point (the CSU condition, Lemma 6.1, for the
    /// contacts of the fingers).
    Concurrent,
    /// Two contacts squeeze the part along one line, and the normals span the plane.
    Pinch,
    /// The witness is in form closure (first-order immobility).
    FormClosure,
}

impl Via {
    pub fn name(self) -> &'static str {
        match self {
            Via::Concurrent => "concurrent-normals",
            Via::Pinch => "pinch",
            Via::FormClosure => "form-closure",
        }
    }
}

/// Where the normals of a second-order grasp meet, and how much room there is (`point`,
/// `area` and `radius` are NaN for pinches and form closure).
#[derive(Clone, Debug, PartialEq)]
pub struct Meet {
    pub via: Via,
    /// The point where the lines of force of the witness meet.
    pub point: [f64; 2],
    /// Area of the region of possible meeting points (zero for a vertex and an edge).
    pub area: f64,
    /// Distance from `point` to the boundary of that region (at least half the radius of
    /// the largest disc inside it).
    pub radius: f64,
    /// Smallest distance from an edge finger of the witness to an end of its edge.
    pub clearance: f64,
}

/// A closed interval `[t_min, t_max]` of an edge finger.
pub type Interval = (f64, f64);

/// The most robust region found for a combination.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Aligned with the combination's features: `Some((t_min, t_max))` for an edge
    /// finger, `None` for a vertex finger.
    pub intervals: Vec<Option<Interval>>,
    /// The smallest half-width of the intervals, in the part's length unit (the part's
    /// bounding-box diagonal for vertex fingers only: nothing to misplace).
    pub margin: f64,
    /// Set when no box of doubles holds the part (every form-closure placement needs
    /// finger positions that are not doubles, on near-degenerate parts): the exact
    /// witness; `intervals` are then all `None` and `margin` is 0.
    pub exact: Option<Vec<Finger>>,
}

impl Region {
    /// The recommended placement (the witness of form-closure records): every edge finger
    /// near the middle of its interval, at the decimal with the fewest digits within a
    /// quarter of the interval's half-width of the middle (so the record prints a short
    /// `t` that reads back as the same double, and the placement keeps at least 3/4 of
    /// the region's margin on every side).
    pub fn centre(&self, features: &[Feature]) -> Vec<Finger> {
        if let Some(w) = &self.exact {
            return w.clone();
        }
        features
            .iter()
            .zip(&self.intervals)
            .map(|(f, iv)| match (*f, iv) {
                (Feature::Edge(e), Some((a, b))) => Finger::edge(e, mid(*a, *b)),
                (Feature::Vertex(v), _) => Finger::vertex(v),
                (Feature::Edge(e), None) => Finger::edge(e, 0.5),
            })
            .collect()
    }
}

fn mid(a: f64, b: f64) -> f64 {
    let m = a + 0.5 * (b - a);
    let m = m.clamp(a, b);
    let w = 0.125 * (b - a);
    short_decimal(m, (m - w).max(a), (m + w).min(b))
}

/// The double nearest to the decimal with the fewest digits after the point in
/// `[lo, hi]`, found by rounding `m` (inside it) to 1, 2, ... digits; `m` itself when no
/// decimal of up to 17 digits is found.
pub(crate) fn short_decimal(m: f64, lo: f64, hi: f64) -> f64 {
    let mut s = 1.0;
    for _ in 0..17 {
        s *= 10.0;
        // s = 10^d exactly and (m * s).round() an integer below 2^53: the division is
        // the double nearest k / 10^d.
        let x = (m * s).round() / s;
        if x >= lo && x <= hi {
            return x;
        }
    }
    m
}

/// One holding patch combination: the sorted features, a patch index per feature
/// (`u32::MAX` for vertex fingers) and the patches' intervals.
#[derive(Clone, Debug, PartialEq)]
pub struct PatchRegion {
    pub features: Vec<Feature>,
    pub patches: Vec<u32>,
    pub intervals: Vec<Option<Interval>>,
}

/// The combination type of a sorted multiset, e.g. `"1v+2e"` or `"4e(1x2)"` (one edge
/// carrying two fingers).
pub fn combination_type(ms: &[Feature]) -> String {
    let ne = ms.iter().filter(|f| matches!(f, Feature::Edge(_))).count();
    let nv = ms.len() - ne;
    let mut s = String::new();
    if nv > 0 {
        s.push_str(&format!("{nv}v"));
    }
    if ne > 0 {
        if !s.is_empty() {
            s.push('+');
        }
        s.push_str(&format!("{ne}e"));
    }
    let doubled = ms.windows(2).filter(|w| w[0] == w[1]).count();
    if doubled > 0 {
        s.push_str(&format!("({doubled}x2)"));
    }
    s
}

