//! Independent regions of given fingers (thesis chapter 7): does a box of placements
//! hold the part, and how far may the fingers of one placement slide?
//!
//! **Which boxes hold.** A *region* of a combination gives every edge finger a closed
//! interval of its edge (vertex fingers stay at their vertex). It *holds* when every
//! placement with each finger anywhere in its interval is in form closure. Write each
//! edge finger's wrench as `(n_j, tau_j)`, the torque `tau_j` ranging over a closed
//! interval `[lo_j, hi_j]` as the finger slides (vertex wrenches are fixed). A placement
//! fails exactly when some `u != 0` has `w_j . u >= 0` for every wrench; for a fixed `u`
//! each finger can choose its torque on its own, and the best choice is `hi_j` for every
//! finger when `u_z >= 0` and `lo_j` for every finger when `u_z < 0`. So **a box holds iff
//! its two extreme corners hold**: every finger at its largest torque, and every finger at
//! its smallest. With the circuit criterion of the form-closure decision at a fixed
//! placement (the circuits cover every normal, one circuit has a negative torque sum and
//! one a positive one), that reads: the circuits cover every normal, **some circuit has
//! `H < 0` and some circuit has `L > 0`**, where `H` sums each member's largest torque
//! over the box and `L` its smallest. Rank 3 comes with it (a rank-2 placement has every
//! circuit's torque sum zero). The corner test of the thesis (all `2^k` corners) follows.
//!
//! **The margin of one placement** ([`placement_margin`]): how far every edge finger may
//! slide along its edge and keep form closure, from the same circuits in doubles (a
//! construction). The most robust region of a combination, the ranked enumeration and
//! the patch combinations build on these tests (`enumerate::polygon::regions`).

use crate::grasp::Interval;
use crate::kernel::{det2, Approx, Dyadic, ExactParam, Ring, Sign};
use crate::part::{Feature, Finger, Polygon};
use crate::wrench::normals::{circuits, cone_normals, normals, weighted, Circuit, Normal, MAX_NORMALS};

/// The torque range `(lo, hi)` of one normal over its finger's closed interval
/// (`intervals` aligned with the features), from its range over the whole edge.
fn box_torques<R: Ring>(up: bool, x: &Normal<R>, intervals: &[Option<Interval>]) -> (R, R) {
    if !x.edge {
        return (x.lo.clone(), x.hi.clone());
    }
    let (t0, t1) = intervals[x.owner].expect("an edge finger has an interval");
    // Torque at t = 0 and t = 1 (it grows with t exactly when the part is ccw).
    let (ta, tb) = if up { (&x.lo, &x.hi) } else { (&x.hi, &x.lo) };
    let d = tb.sub(ta);
    let at = |t: f64| if t == 0.0 { ta.clone() } else if t == 1.0 { tb.clone() } else { ta.add(&d.mul(&R::from_f64(t))) };
    let (p, q) = (at(t0), at(t1));
    if up {
        (p, q)
    } else {
        (q, p)
    }
}

/// `(some circuit has H < 0, some circuit has L > 0)` for the torque ranges `lohi` (per
/// normal), or `None` when the filter cannot decide a sign.
fn box_flags<R: Ring>(lohi: &[(R, R)], circ: &[Circuit<R>]) -> Option<(bool, bool)> {
    let (mut neg, mut pos) = (false, false);
    for c in circ {
        if !neg && weighted(c, |j| lohi[j].1.clone()).certain_sign()? == Sign::Negative {
            neg = true;
        }
        if !pos && weighted(c, |j| lohi[j].0.clone()).certain_sign()? == Sign::Positive {
            pos = true;
        }
        if neg && pos {
            break;
        }
    }
    Some((neg, pos))
}

/// Do the circuits of `ns` cover every normal (and do the normals span the plane)?
fn covered<R: Ring>(ns: &[Normal<R>], circ: &[Circuit<R>]) -> Option<bool> {
    if ns.len() < 4 {
        return Some(false);
    }
    let mut spans = false;
    'outer: for i in 0..ns.len() {
        for j in i + 1..ns.len() {
            if ns[i].line != ns[j].line && !det2(&ns[i].n[0], &ns[i].n[1], &ns[j].n[0], &ns[j].n[1]).certain_sign()?.is_zero() {
                spans = true;
                break 'outer;
            }
        }
    }
    if !spans {
        return Some(false);
    }
    let mut cov = [false; MAX_NORMALS];
    let cov = &mut cov[..ns.len()];
    for c in circ {
        for (j, _) in c.members() {
            cov[*j] = true;
        }
    }
    Some(cov.iter().all(|&c| c))
}

/// Exactly: does every placement with each edge finger in its closed interval (and the
/// vertex fingers at their vertices) hold the part in form closure? `intervals` is
/// aligned with `features`; an interval may be a single point and may reach the edge's
/// ends (`0 <= t_min <= t_max <= 1`: a placement at an end is the finger pressing with
/// that edge's normal there).
pub fn region_holds(part: &Polygon, features: &[Feature], intervals: &[Option<Interval>]) -> bool {
    assert_eq!(features.len(), intervals.len());
    Flags::new(part, features).holds(intervals)
}

/// [`region_holds`] for force closure with friction `mu > 0`: is every placement of the
/// box in force closure? Exactly; as for form closure a box holds iff its two extreme
/// corners do, since the friction-cone edges of a finger gain torque at the same rate.
pub(crate) fn force_region_holds(part: &Polygon, features: &[Feature], intervals: &[Option<Interval>], mu: &ExactParam) -> bool {
    assert_eq!(features.len(), intervals.len());
    Flags::force(part, features, mu).holds(intervals)
}

/// One force direction with its torques in doubles, about the part's centre.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ItemF {
    pub(crate) owner: usize,
    pub(crate) edge: bool,
    /// Vertex: the fixed torque. Edge: the torque at the low-torque end.
    pub(crate) tau: f64,
}

/// An edge finger in doubles.
#[derive(Clone, Copy, Debug)]
pub(crate) struct EdgeF {
    /// Arc length of the edge.
    pub(crate) len: f64,
    /// Torque gained per unit of arc length from the low-torque end.
    pub(crate) beta: f64,
    pub(crate) tau_low: f64,
    /// The low-torque end is the edge's start (`t = 0`).
    pub(crate) low_at_start: bool,
}

/// A circuit in doubles: `(item, weight)` of its two or three members (a slice through
/// `Deref`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CircuitF {
    m: [(usize, f64); 3],
    len: u8,
}

impl CircuitF {
    fn of<R>(members: &[(usize, R)], value: impl Fn(&R) -> f64) -> CircuitF {
        let mut m = [(usize::MAX, 0.0); 3];
        for (slot, (j, w)) in m.iter_mut().zip(members) {
            *slot = (*j, value(w));
        }
        CircuitF { m, len: members.len() as u8 }
    }
}

impl std::ops::Deref for CircuitF {
    type Target = [(usize, f64)];
    fn deref(&self) -> &[(usize, f64)] {
        &self.m[..self.len as usize]
    }
}

/// A combination in doubles for the region constructions (fixed storage: at most 8
/// fingers, [`MAX_NORMALS`] force directions).
pub(crate) struct Model {
    pub(crate) items: [ItemF; MAX_NORMALS],
    edge_slots: [Option<EdgeF>; 8],
    nfeatures: usize,
    /// The directions are friction-cone edges (a finger may have two).
    pub(crate) friction: bool,
    /// Circuits as `(item, weight)` lists, in doubles.
    pub(crate) circuits: Vec<CircuitF>,
}

impl Model {
    /// Per feature of the combination: its edge finger, `None` at a vertex.
    #[inline]
    pub(crate) fn edges(&self) -> &[Option<EdgeF>] {
        &self.edge_slots[..self.nfeatures]
    }
}

/// The combination in doubles: frictionless normals, or the friction-cone edges of
/// [`crate::wrench::normals::cone_normals`] (same order) under friction `mu`.
pub(crate) fn model(part: &Polygon, features: &[Feature], circ: Vec<CircuitF>, mu: Option<f64>) -> Model {
    assert!(features.len() <= 8, "at most 8 features");
    let b = part.working_bbox();
    let centre = [0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])];
    let up = part.sigma() > 0.0;
    let n = part.len();
    let normal = |e: usize| {
        let (a, b) = part.working_edge(e);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        if up {
            [-dy, dx]
        } else {
            [dy, -dx]
        }
    };
    let torque = |p: [f64; 2], nv: [f64; 2]| (p[0] - centre[0]) * nv[1] - (p[1] - centre[1]) * nv[0];
    // The force directions of edge e: its normal, or its two cone edges.
    let dirs = |e: usize| -> ([[f64; 2]; 2], usize) {
        let nv = normal(e);
        match mu {
            None => ([nv, nv], 1),
            Some(m) => {
                let (a, b) = part.working_edge(e);
                let (dx, dy) = (m * (b[0] - a[0]), m * (b[1] - a[1]));
                ([[nv[0] + dx, nv[1] + dy], [nv[0] - dx, nv[1] - dy]], 2)
            }
        }
    };
    let mut items = [ItemF { owner: 0, edge: false, tau: 0.0 }; MAX_NORMALS];
    let mut nitems = 0;
    let mut edges = [None; 8];
    for (k, f) in features.iter().enumerate() {
        match *f {
            Feature::Edge(e) => {
                let (a, bb) = part.working_edge(e);
                let nv = normal(e);
                let (ta, tb) = (torque(a, nv), torque(bb, nv));
                let len = patch_length(part, e);
                let (lo, hi) = if up { (ta, tb) } else { (tb, ta) };
                edges[k] = Some(EdgeF { len, beta: (hi - lo) / len, tau_low: lo, low_at_start: up });
                let (fs, count) = dirs(e);
                let low = if up { a } else { bb };
                for f in &fs[..count] {
                    // Every direction of the finger gains the same torque per unit of
                    // sliding (d x (n +- mu d) = d x n).
                    let tau = if mu.is_none() { lo } else { torque(low, *f) };
                    items[nitems] = ItemF { owner: k, edge: true, tau };
                    nitems += 1;
                }
            }
            Feature::Vertex(v) => {
                let p = part.working_vertex(v);
                for e in [(v + n - 1) % n, v] {
                    let (fs, count) = dirs(e);
                    for f in &fs[..count] {
                        items[nitems] = ItemF { owner: k, edge: false, tau: torque(p, *f) };
                        nitems += 1;
                    }
                }
            }
        }
    }
    Model { items, edge_slots: edges, nfeatures: features.len(), friction: mu.is_some(), circuits: circ }
}

/// Arc length of edge `e` as the patch grid uses it: `sqrt(dx*dx + dy*dy)` in doubles.
pub fn patch_length(part: &Polygon, e: usize) -> f64 {
    let (a, b) = part.working_edge(e);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    (dx * dx + dy * dy).sqrt()
}

/// The exact robustness radius of one placement known to be in form closure: the largest
/// `delta` (length units) such that sliding every edge finger by at most `delta` along
/// its edge (staying inside it) keeps form closure, computed from the box criterion
/// (a construction in doubles). Vertex fingers count as exactly placed; with vertex
/// fingers only it is the part's bounding-box diagonal.
pub fn placement_margin(part: &Polygon, fingers: &[Finger]) -> f64 {
    margin_of(part, fingers, None)
}

/// [`placement_margin`] for force closure under friction `mu`: how far every edge finger
/// may slide and keep force closure (the box test holds for the friction-cone edges as
/// for normals; see [`crate::wrench::normals::cone_normals`]), for a placement known to
/// be in force closure.
pub(crate) fn force_placement_margin(part: &Polygon, fingers: &[Finger], mu: &ExactParam) -> f64 {
    margin_of(part, fingers, Some(mu))
}

fn margin_of(part: &Polygon, fingers: &[Finger], mu: Option<&ExactParam>) -> f64 {
    let features: Vec<Feature> = fingers
        .iter()
        .map(|f| match f {
            Finger::Edge { edge, .. } => Feature::Edge(*edge),
            Finger::Vertex { vertex } => Feature::Vertex(*vertex),
        })
        .collect();
    let m = Flags::of_kind(part, &features, mu).model();
    let mut cap = part.working_diameter();
    // Arc position of each edge finger from its low-torque end.
    let mut pos = vec![0.0; fingers.len()];
    for (k, f) in fingers.iter().enumerate() {
        if let (Finger::Edge { edge, t }, Some(e)) = (f, m.edges()[k]) {
            let tv = t.value();
            let x = if e.low_at_start { tv } else { 1.0 - tv };
            pos[k] = x * e.len;
            cap = cap.min(tv.min(1.0 - tv) * part.working_edge_length(*edge));
        }
    }
    let (mut rneg, mut rpos) = (0.0f64, 0.0f64);
    for c in &m.circuits {
        let (mut sum, mut rate) = (0.0, 0.0);
        for &(j, w) in c.iter() {
            let it = m.items[j];
            if it.edge {
                let e = m.edges()[it.owner].unwrap();
                sum += w * (it.tau + e.beta * pos[it.owner]);
                rate += w * e.beta;
            } else {
                sum += w * it.tau;
            }
        }
        let r = |s: f64| if rate > 0.0 { s / rate } else { f64::INFINITY };
        if sum < 0.0 {
            rneg = rneg.max(r(-sum));
        } else if sum > 0.0 {
            rpos = rpos.max(r(sum));
        }
    }
    // A placement in form (force) closure has a positive radius; only rounding could say 0.
    rneg.min(rpos).min(cap).max(f64::from_bits(1))
}

/// Exact flags of a box with precomputed circuits (filter, then exact).
pub(crate) struct Flags<'a> {
    part: &'a Polygon,
    features: &'a [Feature],
    /// Friction: the force directions are the cone edges.
    mu: Option<&'a ExactParam>,
    /// The filtered normals of the combination (torques over whole edges).
    pub(crate) approx_ns: Vec<Normal<Approx>>,
    pub(crate) approx: Option<Vec<Circuit<Approx>>>,
    exact_ns: std::cell::OnceCell<Vec<Normal<Dyadic>>>,
    exact: std::cell::OnceCell<Vec<Circuit<Dyadic>>>,
    covered: std::cell::OnceCell<bool>,
}

impl<'a> Flags<'a> {
    /// The circuits of a combination's normals, computed once for all its boxes (they
    /// depend on the normals only).
    pub(crate) fn new(part: &'a Polygon, features: &'a [Feature]) -> Flags<'a> {
        Flags::with_normals(part, features, normals::<Approx>(part, features))
    }

    /// [`Flags::new`] with the combination's filtered normals already at hand (those of
    /// `normals::<Approx>(part, features)`, say from a table of every feature's).
    pub(crate) fn with_normals(part: &'a Polygon, features: &'a [Feature], approx_ns: Vec<Normal<Approx>>) -> Flags<'a> {
        let approx = circuits(&approx_ns);
        Flags { part, features, mu: None, approx_ns, approx, exact_ns: std::cell::OnceCell::new(), exact: std::cell::OnceCell::new(), covered: std::cell::OnceCell::new() }
    }

    /// The box tests of force closure under friction `mu` (cone edges for normals).
    pub(crate) fn force(part: &'a Polygon, features: &'a [Feature], mu: &'a ExactParam) -> Flags<'a> {
        let approx_ns = cone_normals::<Approx>(part, features, mu);
        Flags { mu: Some(mu), ..Flags::with_normals(part, features, approx_ns) }
    }

    /// Frictionless (`None`) or under friction.
    pub(crate) fn of_kind(part: &'a Polygon, features: &'a [Feature], mu: Option<&'a ExactParam>) -> Flags<'a> {
        match mu {
            None => Flags::new(part, features),
            Some(m) => Flags::force(part, features, m),
        }
    }

    /// The combination in doubles, with these circuits, for the region constructions.
    pub(crate) fn model(&self) -> Model {
        model(self.part, self.features, self.weights(), self.mu.map(|m| m.value()))
    }

    fn exact_normals(&self) -> &[Normal<Dyadic>] {
        self.exact_ns.get_or_init(|| match self.mu {
            None => normals::<Dyadic>(self.part, self.features),
            Some(m) => cone_normals::<Dyadic>(self.part, self.features, m),
        })
    }

    fn exact_circuits(&self) -> &[Circuit<Dyadic>] {
        self.exact.get_or_init(|| circuits(self.exact_normals()).expect("exact"))
    }

    /// Do the circuits cover every normal (and the normals span the plane)? Exactly,
    /// once per combination.
    pub(crate) fn covered(&self) -> bool {
        *self.covered.get_or_init(|| {
            if let Some(v) = self.approx.as_ref().and_then(|c| covered(&self.approx_ns, c)) {
                return v;
            }
            covered(self.exact_normals(), self.exact_circuits()).expect("exact")
        })
    }

    /// The box test: the circuits cover every normal, some has `H < 0`, some `L > 0`.
    pub(crate) fn holds(&self, iv: &[Option<Interval>]) -> bool {
        self.covered() && {
            let (neg, pos) = self.of(iv);
            neg && pos
        }
    }

    /// The circuits' weights in doubles (constructions).
    pub(crate) fn weights(&self) -> Vec<CircuitF> {
        match &self.approx {
            Some(c) => c.iter().map(|c| CircuitF::of(c.members(), |w| w.v)).collect(),
            None => self.exact_circuits().iter().map(|c| CircuitF::of(c.members(), |w| w.to_f64())).collect(),
        }
    }

    /// `(some circuit has H < 0, some has L > 0)` over the box, exactly.
    pub(crate) fn of(&self, iv: &[Option<Interval>]) -> (bool, bool) {
        let up = self.part.sigma() > 0.0;
        if let Some(c) = &self.approx {
            // In the filter on the stack (the common case, once or twice per record).
            let mut lohi = [(Approx::exact(0.0), Approx::exact(0.0)); MAX_NORMALS];
            for (slot, x) in lohi.iter_mut().zip(&self.approx_ns) {
                *slot = box_torques(up, x, iv);
            }
            if let Some(v) = box_flags(&lohi[..self.approx_ns.len()], c) {
                return v;
            }
        }
        let lohi: Vec<(Dyadic, Dyadic)> = self.exact_normals().iter().map(|x| box_torques(up, x, iv)).collect();
        box_flags(&lohi, self.exact_circuits()).expect("the exact kernel always decides")
    }
}
