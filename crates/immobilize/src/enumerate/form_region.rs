//! Independent form-closure regions (thesis chapter 7, and beyond it): boxes of finger
//! placements that all hold the part, the most robust box of each combination, and the
//! patch combinations of a given size.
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
//! its smallest. With the circuit criterion of [`super::combination`] at a fixed placement
//! (the circuits cover every normal, one circuit has a negative torque sum and one a
//! positive one), that reads: the circuits cover every normal, **some circuit has
//! `H < 0` and some circuit has `L > 0`**, where `H` sums each member's largest torque
//! over the box and `L` its smallest. Rank 3 comes with it (a rank-2 placement has every
//! circuit's torque sum zero). The corner test of the thesis (all `2^k` corners) follows.
//!
//! **The most robust box** (the *margin*): maximise the smallest half-width `delta`
//! (length units) of the intervals. For a pair of circuits `(C, C')` the conditions
//! `H_C < 0` and `L_C' > 0` are linear in the intervals' positions and in `delta`:
//! fingers only in `C` sit at their edge's low-torque end, fingers only in `C'` at the
//! high-torque end, fingers in neither anywhere, and fingers in both (at most two) trade
//! one condition against the other, a fractional knapsack. Feasibility is monotone in
//! `delta`, so bisection finds the best `delta` of each pair, and the best pair wins. The
//! box found (in doubles) is shrunk about its centre by a relative `2^-20` and then
//! confirmed by the exact test above; should that fail it is shrunk further. It is then
//! made maximal (the interval ends neither condition reads move to the edges' ends) and
//! confirmed again. The margin is the smallest half-width of the confirmed box (a
//! construction); that the box holds is exact.
//!
//! **Patches** (chapter 7): edge `i` is cut into closed patches `[t_k, t_{k+1}]`,
//! `t_k = fl(fl(k eps) / l_i)` with `l_i = fl(sqrt(dx^2 + dy^2))`, for every `k` with
//! `t_{k+1} <= 1` (a last piece shorter than `eps` is dropped). For a combination the
//! holding patch tuples are found finger by finger: each condition `H_C < 0` is monotone
//! in every finger's patch index (torque is monotone along an edge), so the relaxed
//! conditions (the unassigned fingers at their best patch) cut every dead prefix, and the
//! last finger's holding patches form one interval, found by binary search with exact
//! signs. Time per combination: the output plus `O(log K)` exact tests per prefix.

use super::combination::{circuits, normals, weighted, Circuit, Normal};
use super::form_polygon::FormGrasp;
use crate::kernel::{det2, Approx, Dyadic, Ring, Sign};
use crate::part::{Feature, Finger, Polygon};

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
    /// The recommended placement: every edge finger at the middle of its interval.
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
    m.clamp(a, b)
}

/// The normals of a combination with each edge finger's torque range over its closed
/// interval (`intervals` aligned with `features`).
fn box_normals<R: Ring>(part: &Polygon, features: &[Feature], intervals: &[Option<Interval>]) -> Vec<Normal<R>> {
    let mut ns = normals::<R>(part, features);
    let up = part.sigma() > 0.0;
    for x in ns.iter_mut() {
        if !x.edge {
            continue;
        }
        let (t0, t1) = intervals[x.owner].expect("an edge finger has an interval");
        // Torque at t = 0 and t = 1 (it grows with t exactly when the part is ccw).
        let (ta, tb) = if up { (x.lo.clone(), x.hi.clone()) } else { (x.hi.clone(), x.lo.clone()) };
        let d = tb.sub(&ta);
        let at = |t: f64| if t == 0.0 { ta.clone() } else if t == 1.0 { tb.clone() } else { ta.add(&d.mul(&R::from_f64(t))) };
        let (p, q) = (at(t0), at(t1));
        if up {
            x.lo = p;
            x.hi = q;
        } else {
            x.lo = q;
            x.hi = p;
        }
    }
    ns
}

/// `(some circuit has H < 0, some circuit has L > 0)`, or `None` when the filter cannot
/// decide a sign.
fn box_flags<R: Ring>(ns: &[Normal<R>], circ: &[Circuit<R>]) -> Option<(bool, bool)> {
    let (mut neg, mut pos) = (false, false);
    for c in circ {
        if !neg && weighted(c, |j| ns[j].hi.clone()).certain_sign()? == Sign::Negative {
            neg = true;
        }
        if !pos && weighted(c, |j| ns[j].lo.clone()).certain_sign()? == Sign::Positive {
            pos = true;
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
    let mut cov = vec![false; ns.len()];
    for c in circ {
        for (j, _) in &c.members {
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

/// One force direction with its torques in doubles, about the part's centre.
#[derive(Clone, Copy, Debug)]
struct ItemF {
    owner: usize,
    edge: bool,
    /// Vertex: the fixed torque. Edge: the torque at the low-torque end.
    tau: f64,
}

/// An edge finger in doubles.
#[derive(Clone, Copy, Debug)]
struct EdgeF {
    /// Arc length of the edge.
    len: f64,
    /// Torque gained per unit of arc length from the low-torque end.
    beta: f64,
    tau_low: f64,
    /// The low-torque end is the edge's start (`t = 0`).
    low_at_start: bool,
}

struct Model {
    items: Vec<ItemF>,
    edges: Vec<Option<EdgeF>>,
    /// Circuits as `(item, weight)` lists, in doubles.
    circuits: Vec<Vec<(usize, f64)>>,
}

fn model(part: &Polygon, features: &[Feature], circ: Vec<Vec<(usize, f64)>>) -> Model {
    let b = part.bbox();
    let centre = [0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])];
    let up = part.sigma() > 0.0;
    let n = part.len();
    let normal = |e: usize| {
        let (a, b) = part.edge(e);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        if up {
            [-dy, dx]
        } else {
            [dy, -dx]
        }
    };
    let torque = |p: [f64; 2], nv: [f64; 2]| (p[0] - centre[0]) * nv[1] - (p[1] - centre[1]) * nv[0];
    let mut items = Vec::new();
    let mut edges = vec![None; features.len()];
    for (k, f) in features.iter().enumerate() {
        match *f {
            Feature::Edge(e) => {
                let (a, bb) = part.edge(e);
                let nv = normal(e);
                let (ta, tb) = (torque(a, nv), torque(bb, nv));
                let len = patch_length(part, e);
                let (lo, hi) = if up { (ta, tb) } else { (tb, ta) };
                edges[k] = Some(EdgeF { len, beta: (hi - lo) / len, tau_low: lo, low_at_start: up });
                items.push(ItemF { owner: k, edge: true, tau: lo });
            }
            Feature::Vertex(v) => {
                let p = part.vertex(v);
                for e in [(v + n - 1) % n, v] {
                    items.push(ItemF { owner: k, edge: false, tau: torque(p, normal(e)) });
                }
            }
        }
    }
    Model { items, edges, circuits: circ }
}

/// Arc length of edge `e` as the patch grid uses it: `sqrt(dx*dx + dy*dy)` in doubles.
pub fn patch_length(part: &Polygon, e: usize) -> f64 {
    let (a, b) = part.edge(e);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    (dx * dx + dy * dy).sqrt()
}

fn vertex_sum(m: &Model, c: &[(usize, f64)]) -> f64 {
    c.iter().filter(|(j, _)| !m.items[*j].edge).map(|&(j, x)| x * m.items[j].tau).sum()
}

/// A box in arc lengths from each edge's low-torque end: `(start, half-width)`.
struct ArcBox {
    start: Vec<f64>,
    delta: f64,
    /// The pair of circuits `(C, C')` (indices into the model's circuits).
    pair: (usize, usize),
}

/// A pair of circuits `(C, C')` as the bisection sees it.
struct Pair<'m> {
    m: &'m Model,
    /// Per finger: weight in `C`, in `C'` (0 when not a member; edge fingers only).
    wc: [f64; 8],
    wp: [f64; 8],
    /// Torque sums of the vertex members.
    vc: f64,
    vp: f64,
    /// Fingers in both circuits, best L per unit of H first.
    shared: [usize; 8],
    nshared: usize,
}

impl<'m> Pair<'m> {
    fn new(m: &'m Model, c: &[(usize, f64)], cp: &[(usize, f64)]) -> Pair<'m> {
        let (mut wc, mut wp) = ([0.0; 8], [0.0; 8]);
        for (w, circ) in [(&mut wc, c), (&mut wp, cp)] {
            for &(j, x) in circ {
                if m.items[j].edge {
                    w[m.items[j].owner] += x;
                }
            }
        }
        let mut shared = [0usize; 8];
        let mut nshared = 0;
        for f in 0..m.edges.len() {
            if wc[f] > 0.0 && wp[f] > 0.0 {
                shared[nshared] = f;
                nshared += 1;
            }
        }
        shared[..nshared].sort_by(|&x, &y| (wp[y] / wc[y]).total_cmp(&(wp[x] / wc[x])));
        Pair { m, wc, wp, vc: vertex_sum(m, c), vp: vertex_sum(m, cp), shared, nshared }
    }

    /// Is a box of half-width `delta` feasible? Returns the positions of the intervals'
    /// low-torque ends (arc length from the low-torque end of each edge).
    fn feasible(&self, delta: f64) -> Option<[f64; 8]> {
        let m = self.m;
        let mut start = [0.0; 8];
        let (mut hfix, mut lfix) = (self.vc, self.vp);
        for (f, e) in m.edges.iter().enumerate() {
            let Some(e) = e else { continue };
            if e.len - 2.0 * delta < 0.0 {
                return None;
            }
            let (a, b) = (self.wc[f], self.wp[f]);
            if a > 0.0 {
                hfix += a * (e.tau_low + 2.0 * e.beta * delta);
            }
            if a > 0.0 && b > 0.0 {
                lfix += b * e.tau_low;
            } else if b > 0.0 {
                lfix += b * (e.tau_low + e.beta * (e.len - 2.0 * delta));
                start[f] = e.len - 2.0 * delta;
            } else if a > 0.0 {
                start[f] = 0.0;
            } else {
                start[f] = 0.5 * e.len - delta;
            }
        }
        let mut cap = -hfix;
        if !(cap > 0.0) {
            return None;
        }
        // Fractional knapsack: raise the shared fingers' torques (v = beta * start) where
        // they buy the most L per unit of H.
        let mut val = 0.0;
        for &f in &self.shared[..self.nshared] {
            let e = m.edges[f].unwrap();
            let vmax = e.beta * (e.len - 2.0 * delta);
            let v = vmax.min(cap / self.wc[f]).max(0.0);
            start[f] = (v / e.beta).clamp(0.0, e.len - 2.0 * delta);
            val += self.wp[f] * v;
            cap -= self.wc[f] * v;
        }
        (val + lfix > 0.0).then_some(start)
    }
}

/// The best box of a pair of circuits, by bisection on the half-width.
fn pair_best(m: &Model, c: &[(usize, f64)], cp: &[(usize, f64)], dmax: f64, beat: f64) -> Option<ArcBox> {
    let pair = Pair::new(m, c, cp);
    // Upper bound: H_C < 0 with every member at its best end, likewise L_C'.
    let mut ub = dmax;
    let (mut hc, mut rc, mut lp, mut rp) = (pair.vc, 0.0, pair.vp, 0.0);
    for (f, e) in m.edges.iter().enumerate() {
        let Some(e) = e else { continue };
        hc += pair.wc[f] * e.tau_low;
        rc += pair.wc[f] * 2.0 * e.beta;
        lp += pair.wp[f] * (e.tau_low + e.beta * e.len);
        rp += pair.wp[f] * 2.0 * e.beta;
    }
    if rc > 0.0 {
        ub = ub.min(-hc / rc);
    } else if !(hc < 0.0) {
        return None;
    }
    if rp > 0.0 {
        ub = ub.min(lp / rp);
    } else if !(lp > 0.0) {
        return None;
    }
    if !(ub > 0.0) || ub <= beat {
        return None;
    }
    let k = m.edges.len();
    if let Some(s) = pair.feasible(ub) {
        return Some(ArcBox { start: s[..k].to_vec(), delta: ub, pair: (0, 0) });
    }
    // A feasible lower end: thin parts (slots, slits) may need a delta far below ub.
    let mut lo = ub * (1.0 / 1_073_741_824.0);
    let mut best = loop {
        if let Some(s) = pair.feasible(lo) {
            break s;
        }
        lo *= 1.0 / 1_073_741_824.0;
        if !(lo > f64::MIN_POSITIVE) {
            return None;
        }
    };
    let mut hi = ub;
    // The box is shrunk by 2^-20 afterwards: a relative 2^-34 here is plenty.
    while hi - lo > hi * (1.0 / 17_179_869_184.0) {
        let d = 0.5 * (lo + hi);
        if !(d > lo && d < hi) {
            break;
        }
        match pair.feasible(d) {
            Some(s) => {
                lo = d;
                best = s;
            }
            None => hi = d,
        }
    }
    Some(ArcBox { start: best[..k].to_vec(), delta: lo, pair: (0, 0) })
}

/// Intervals (in `t`) of a box shrunk about its centre to half-width `delta`, or `None`
/// when an interval would touch an end of its edge.
fn intervals_of(m: &Model, bx: &ArcBox, delta: f64) -> Option<Vec<Option<Interval>>> {
    let mut out = Vec::with_capacity(m.edges.len());
    for (f, e) in m.edges.iter().enumerate() {
        let Some(e) = e else {
            out.push(None);
            continue;
        };
        let c = bx.start[f] + bx.delta;
        let (x0, x1) = (c - delta, c + delta);
        let (mut a, mut b) = (x0 / e.len, x1 / e.len);
        if !e.low_at_start {
            (a, b) = (1.0 - b, 1.0 - a);
        }
        if !(a > 0.0 && b < 1.0 && a <= b) {
            return None;
        }
        out.push(Some((a, b)));
    }
    Some(out)
}

/// The box `iv` with every *free* interval end moved to its edge's end (no closer to the
/// vertex than `2^-20` of the interval's length): the high-torque end of a finger outside
/// `C` and the low-torque end of a finger outside `C'`. `H_C` only reads the high ends
/// of `C`'s members and `L_C'` the low ends of `C'`'s, so the box still holds; the other
/// ends bind (the box was shrunk from the optimum by `2^-20` only), so the result is a
/// maximal box for that certificate, and independent of the order of the fingers.
/// `None` when no end is free.
fn extend(m: &Model, pair: (usize, usize), iv: &[Option<Interval>]) -> Option<Vec<Option<Interval>>> {
    let (c, cp) = (&m.circuits[pair.0], &m.circuits[pair.1]);
    let member = |circ: &[(usize, f64)], f: usize| circ.iter().any(|(j, _)| m.items[*j].edge && m.items[*j].owner == f);
    let mut grew = false;
    let mut out = Vec::with_capacity(iv.len());
    for (f, x) in iv.iter().enumerate() {
        let (Some(e), Some((a0, b0))) = (m.edges[f], *x) else {
            out.push(*x);
            continue;
        };
        // In t: the low-torque end is t = 0 when `low_at_start`.
        let keep = (b0 - a0) * (1.0 / 1_048_576.0);
        let (free_high, free_low) = (!member(c, f), !member(cp, f));
        let (free_b, free_a) = if e.low_at_start { (free_high, free_low) } else { (free_low, free_high) };
        let a = if free_a { a0.min(keep.max(f64::MIN_POSITIVE)) } else { a0 };
        let b = if free_b { b0.max(1.0 - keep.max(f64::EPSILON)) } else { b0 };
        if !(a > 0.0 && b < 1.0 && a <= a0 && b >= b0) {
            return None;
        }
        grew |= a < a0 || b > b0;
        out.push(Some((a, b)));
    }
    grew.then_some(out)
}

/// Smallest half-width of the edge intervals, in length units.
fn half_width(part: &Polygon, features: &[Feature], iv: &[Option<Interval>]) -> f64 {
    let mut m = f64::INFINITY;
    for (f, x) in features.iter().zip(iv) {
        if let (Feature::Edge(e), Some((a, b))) = (*f, x) {
            m = m.min(0.5 * (b - a) * part.edge_length(e));
        }
    }
    m
}

/// A cheap upper bound on [`best_region`]'s margin: half the shortest edge carrying a
/// finger (the part's diagonal when every finger is at a vertex).
pub fn margin_upper_bound(part: &Polygon, features: &[Feature]) -> f64 {
    let mut m = f64::INFINITY;
    for f in features {
        if let Feature::Edge(e) = *f {
            m = m.min(0.5 * part.edge_length(e));
        }
    }
    if m.is_finite() {
        m
    } else {
        part.diameter_bound()
    }
}

/// The most robust region of a combination that admits form closure (features sorted or
/// not; the region is aligned with them), or `None` when the combination does not admit
/// form closure. `beat`: skip pairs of circuits that cannot exceed this half-width (pass
/// 0 for the full answer; with `beat > 0` a `None` may also mean "no better than beat").
pub fn best_region(part: &Polygon, features: &[Feature], beat: f64) -> Option<Region> {
    assert!(features.len() <= 8, "at most 8 features");
    if !features.iter().any(|f| matches!(f, Feature::Edge(_))) {
        let iv = vec![None; features.len()];
        return region_holds(part, features, &iv).then(|| Region { intervals: iv, margin: part.diameter_bound(), exact: None });
    }
    // The exact box tests below share the combination's circuits.
    let flags = Flags::new(part, features);
    let m = model(part, features, flags.weights());
    let dmax = m.edges.iter().flatten().map(|e| 0.5 * e.len).fold(f64::INFINITY, f64::min);
    let mut best: Option<ArcBox> = None;
    for (i, c) in m.circuits.iter().enumerate() {
        for (j, cp) in m.circuits.iter().enumerate() {
            if i == j {
                continue;
            }
            let floor = best.as_ref().map_or(0.0, |b| b.delta);
            if let Some(b) = pair_best(&m, c, cp, dmax, floor.max(beat)) {
                if best.as_ref().map_or(true, |x| b.delta > x.delta) {
                    best = Some(ArcBox { pair: (i, j), ..b });
                }
            }
        }
    }
    if let Some(bx) = best {
        let holds = |s: f64| -> Option<Vec<Option<Interval>>> {
            intervals_of(&m, &bx, bx.delta * s).filter(|iv| flags.holds(iv))
        };
        let mut failed = 1.0;
        for shrink in [1.0 - 1.0 / 1_048_576.0, 1.0 - 1.0 / 4096.0, 1.0 - 1.0 / 64.0, 0.75, 0.5, 0.25, 0.0625, 1.0 / 1024.0] {
            if let Some(mut iv) = holds(shrink) {
                // Rounding in the doubles' box (thin parts): the largest shrink that the
                // exact test accepts, by bisection (boxes about one centre are nested).
                let mut ok = shrink;
                if failed < 1.0 {
                    for _ in 0..24 {
                        let s = 0.5 * (ok + failed);
                        match holds(s) {
                            Some(v) => {
                                ok = s;
                                iv = v;
                            }
                            None => failed = s,
                        }
                    }
                }
                // Maximal: every interval extended until the pair's conditions bind.
                if let Some(big) = extend(&m, bx.pair, &iv) {
                    if flags.holds(&big) {
                        iv = big;
                    }
                }
                let margin = half_width(part, features, &iv);
                return Some(Region { intervals: iv, margin, exact: None });
            }
            failed = shrink;
        }
    }
    if beat > 0.0 {
        return None;
    }
    // Degenerate parts the doubles cannot resolve: the witness placement as a point region.
    if !super::combination::admits_form_closure(part, features) {
        return None;
    }
    let w = super::combination::NormalTable::new(part).witness(features);
    let iv: Vec<Option<Interval>> = w
        .iter()
        .map(|f| match f {
            Finger::Edge { t, .. } => Some((t.value(), t.value())),
            Finger::Vertex { .. } => None,
        })
        .collect();
    let ok = w.iter().all(|f| match f {
        Finger::Edge { t, .. } => t.is_double(),
        Finger::Vertex { .. } => true,
    }) && flags.holds(&iv);
    if ok {
        return Some(Region { intervals: iv, margin: 0.0, exact: None });
    }
    Some(Region { intervals: vec![None; features.len()], margin: 0.0, exact: Some(w) })
}

/// The exact robustness radius of one placement known to be in form closure: the largest
/// `delta` (length units) such that sliding every edge finger by at most `delta` along
/// its edge (staying inside it) keeps form closure, computed from the box criterion
/// (a construction in doubles). Vertex fingers count as exactly placed; with vertex
/// fingers only it is the part's bounding-box diagonal.
pub fn placement_margin(part: &Polygon, fingers: &[Finger]) -> f64 {
    let features: Vec<Feature> = fingers
        .iter()
        .map(|f| match f {
            Finger::Edge { edge, .. } => Feature::Edge(*edge),
            Finger::Vertex { vertex } => Feature::Vertex(*vertex),
        })
        .collect();
    let m = model(part, &features, Flags::new(part, &features).weights());
    let mut cap = part.diameter_bound();
    // Arc position of each edge finger from its low-torque end.
    let mut pos = vec![0.0; fingers.len()];
    for (k, f) in fingers.iter().enumerate() {
        if let (Finger::Edge { edge, t }, Some(e)) = (f, m.edges[k]) {
            let tv = t.value();
            let x = if e.low_at_start { tv } else { 1.0 - tv };
            pos[k] = x * e.len;
            cap = cap.min(tv.min(1.0 - tv) * part.edge_length(*edge));
        }
    }
    let (mut rneg, mut rpos) = (0.0f64, 0.0f64);
    for c in &m.circuits {
        let (mut sum, mut rate) = (0.0, 0.0);
        for &(j, w) in c {
            let it = m.items[j];
            if it.edge {
                let e = m.edges[it.owner].unwrap();
                sum += w * (e.tau_low + e.beta * pos[it.owner]);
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
    // A placement in form closure has a positive radius; only rounding could say 0.
    rneg.min(rpos).min(cap).max(f64::from_bits(1))
}

// ---------------------------------------------------------------------------------
// Ranking
// ---------------------------------------------------------------------------------

/// What to keep of a ranked enumeration.
#[derive(Clone, Copy, Debug, Default)]
pub struct RankOptions {
    /// Keep only the best `top` combinations.
    pub top: Option<usize>,
    /// Keep only combinations whose margin is at least this (length units).
    pub min_margin: f64,
}

/// The order of ranked records: larger margin first; ties by fewer fingers, then by the
/// sorted features.
fn better(a: (f64, &[Feature]), b: (f64, &[Feature])) -> std::cmp::Ordering {
    b.0.total_cmp(&a.0).then(a.1.len().cmp(&b.1.len())).then_with(|| a.1.cmp(b.1))
}

struct Ranked(FormGrasp, f64);

impl PartialEq for Ranked {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == std::cmp::Ordering::Equal
    }
}
impl Eq for Ranked {}
impl PartialOrd for Ranked {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Ranked {
    /// The worse record is the greater, so a max-heap keeps the worst on top.
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        better((self.1, &self.0.features), (o.1, &o.0.features))
    }
}

/// Every minimal form-closure combination (as [`super::enumerate_form_polygon`]) with its
/// most robust region, best first ([`RankOptions`]: the best `top`, those of margin at
/// least `min_margin`). Each record's witness is its region's centre.
///
/// **Bounds.** A region's margin is below half of each of its edges, so:
/// - edges shorter than `2 min_margin` are left out of the enumeration altogether (the
///   minimal combinations of the other features are exactly the part's minimal
///   combinations without them);
/// - with `top`, the enumeration first runs on the longest edges only (the 16 longest,
///   then 64, 256, ...: every edge at least `L` long): when `top` combinations reach
///   `L / 2`, nothing outside can beat them and the answer is final;
/// - within a run, a combination is ranked only when half its shortest edge reaches the
///   current `top`-th margin, and its pairs of circuits only when their own bound does.
///
/// Memory: the kept records.
pub fn rank_form_polygon(
    part: &Polygon,
    opts: super::FormOptions,
    rank: RankOptions,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<Vec<FormGrasp>> {
    if rank.top == Some(0) {
        return Ok(Vec::new());
    }
    let floor_len = 2.0 * rank.min_margin;
    let Some(top) = rank.top else {
        return rank_pass(part, opts, rank, floor_len, &mut progress);
    };
    let mut lengths: Vec<f64> = (0..part.len()).map(|e| part.edge_length(e)).collect();
    lengths.sort_by(|a, b| b.total_cmp(a));
    let mut take = 16usize;
    loop {
        let last = take >= lengths.len();
        let len = if last { floor_len } else { lengths[take - 1].max(floor_len) };
        let out = rank_pass(part, opts, rank, len, &mut progress)?;
        // Every combination left out has an edge shorter than `len`: margin < len / 2.
        let kth = if out.len() >= top { out[top - 1].region.as_ref().map_or(0.0, |r| r.margin) } else { -1.0 };
        if last || len <= floor_len || kth >= 0.5 * len {
            return Ok(out);
        }
        take *= 4;
    }
}

/// One ranked enumeration with the edges shorter than `min_len` left out.
fn rank_pass(
    part: &Polygon,
    opts: super::FormOptions,
    rank: RankOptions,
    min_len: f64,
    progress: &mut dyn FnMut(u64, u64) -> bool,
) -> std::io::Result<Vec<FormGrasp>> {
    use rayon::prelude::*;
    let opts = super::FormOptions { witnesses: false, include_redundant: false, min_edge_length: min_len, ..opts };
    let top = rank.top.unwrap_or(usize::MAX);
    let mut heap: std::collections::BinaryHeap<Ranked> = std::collections::BinaryHeap::new();
    // Without `top` every record is kept: a plain vector, sorted once.
    let mut all: Vec<Ranked> = Vec::new();
    super::enumerate_form_polygon_batched(
        part,
        opts,
        |batch| {
            let kth = if rank.top.is_some() && heap.len() >= top { heap.peek().map_or(0.0, |r| r.1) } else { 0.0 };
            let beat = kth.max(rank.min_margin);
            let found: Vec<Option<Ranked>> = batch
                .par_iter()
                .map(|g| {
                    if margin_upper_bound(part, &g.features) < beat {
                        return None;
                    }
                    // `beat` only skips what cannot reach it: ties at the top-th margin
                    // are ranked (and ordered by features).
                    let r = best_region(part, &g.features, beat * (1.0 - 1e-9))?;
                    if r.margin < rank.min_margin {
                        return None;
                    }
                    let witness = r.centre(&g.features);
                    let m = r.margin;
                    Some(Ranked(
                        FormGrasp { features: g.features.clone(), redundant: false, witness, meet: None, region: Some(Box::new(r)) },
                        m,
                    ))
                })
                .collect();
            for r in found.into_iter().flatten() {
                if rank.top.is_none() {
                    all.push(r);
                } else if heap.len() < top {
                    heap.push(r);
                } else if heap.peek().is_some_and(|w| r < *w) {
                    heap.pop();
                    heap.push(r);
                }
            }
            Ok(())
        },
        &mut *progress,
    )?;
    let mut out: Vec<Ranked> = if rank.top.is_none() { all } else { heap.into_vec() };
    out.par_sort_unstable();
    Ok(out.into_iter().map(|r| r.0).collect())
}

// ---------------------------------------------------------------------------------
// Patches
// ---------------------------------------------------------------------------------

/// The patch grid of edge `e` for patch length `eps`: `t_0 = 0 < t_1 < ... < t_K <= 1`
/// (see the module docs). Empty when the edge is shorter than `eps`.
pub fn patch_grid(part: &Polygon, e: usize, eps: f64) -> Vec<f64> {
    let len = patch_length(part, e);
    let t = |k: usize| (k as f64 * eps) / len;
    let mut k = (len / eps).floor().max(0.0) as usize;
    while t(k + 1) <= 1.0 {
        k += 1;
    }
    while k > 0 && t(k) > 1.0 {
        k -= 1;
    }
    (0..=k).map(t).collect()
}

/// Exact flags of a box with precomputed circuits (filter, then exact).
struct Flags<'a> {
    part: &'a Polygon,
    features: &'a [Feature],
    /// The filtered normals of the combination (torques over whole edges).
    approx_ns: Vec<Normal<Approx>>,
    approx: Option<Vec<Circuit<Approx>>>,
    exact: std::cell::OnceCell<Vec<Circuit<Dyadic>>>,
    covered: std::cell::OnceCell<bool>,
}

impl<'a> Flags<'a> {
    /// The circuits of a combination's normals, computed once for all its boxes (they
    /// depend on the normals only).
    fn new(part: &'a Polygon, features: &'a [Feature]) -> Flags<'a> {
        let approx_ns = normals::<Approx>(part, features);
        let approx = circuits(&approx_ns);
        Flags { part, features, approx_ns, approx, exact: std::cell::OnceCell::new(), covered: std::cell::OnceCell::new() }
    }

    fn exact_circuits(&self) -> &[Circuit<Dyadic>] {
        self.exact.get_or_init(|| circuits(&normals::<Dyadic>(self.part, self.features)).expect("exact"))
    }

    /// Do the circuits cover every normal (and the normals span the plane)? Exactly,
    /// once per combination.
    fn covered(&self) -> bool {
        *self.covered.get_or_init(|| {
            if let Some(v) = self.approx.as_ref().and_then(|c| covered(&self.approx_ns, c)) {
                return v;
            }
            covered(&normals::<Dyadic>(self.part, self.features), self.exact_circuits()).expect("exact")
        })
    }

    /// The box test: the circuits cover every normal, some has `H < 0`, some `L > 0`.
    fn holds(&self, iv: &[Option<Interval>]) -> bool {
        self.covered() && {
            let (neg, pos) = self.of(iv);
            neg && pos
        }
    }

    /// The circuits' weights in doubles (constructions).
    fn weights(&self) -> Vec<Vec<(usize, f64)>> {
        match &self.approx {
            Some(c) => c.iter().map(|c| c.members.iter().map(|(j, w)| (*j, w.v)).collect()).collect(),
            None => self.exact_circuits().iter().map(|c| c.members.iter().map(|(j, w)| (*j, w.to_f64())).collect()).collect(),
        }
    }

    /// `(some circuit has H < 0, some has L > 0)` over the box, exactly.
    fn of(&self, iv: &[Option<Interval>]) -> (bool, bool) {
        if let Some(c) = &self.approx {
            if let Some(v) = box_flags(&box_normals::<Approx>(self.part, self.features, iv), c) {
                return v;
            }
        }
        let ns = box_normals::<Dyadic>(self.part, self.features, iv);
        box_flags(&ns, self.exact_circuits()).expect("the exact kernel always decides")
    }
}

/// Every holding patch tuple of one combination that admits form closure (features
/// sorted, at least one edge finger): `emit(patches)` with one patch index per feature
/// (`u32::MAX` for vertex fingers). A feature listed twice gets patches `p <= p'`.
/// `grids[e]` is [`patch_grid`] of edge `e`. Returns the number of tuples (with
/// `count_only`, counted from the last finger's intervals without calling `emit`).
pub fn patch_tuples(
    part: &Polygon,
    features: &[Feature],
    grids: &[Vec<f64>],
    emit: &mut dyn FnMut(&[u32]) -> std::io::Result<()>,
    count_only: bool,
) -> std::io::Result<u64> {
    let k = features.len();
    let flags = Flags::new(part, features);
    if !flags.covered() {
        return Ok(0);
    }
    let approx_ns = &flags.approx_ns;
    let up = part.sigma() > 0.0;
    let edge_fingers: Vec<usize> = (0..k).filter(|&f| matches!(features[f], Feature::Edge(_))).collect();
    let grid: Vec<Option<&Vec<f64>>> = features
        .iter()
        .map(|f| match *f {
            Feature::Edge(e) => Some(&grids[e]),
            Feature::Vertex(_) => None,
        })
        .collect();
    if edge_fingers.iter().any(|&f| grid[f].as_ref().unwrap().len() < 2) {
        return Ok(0);
    }
    // The finger with the most patches goes last: its holding patches come as one
    // interval per prefix, counted without listing. (Two copies of an edge stay
    // adjacent, the first before the second, for `p <= p'`.)
    let mut edge_fingers = edge_fingers;
    edge_fingers.sort_by_key(|&f| (grid[f].unwrap().len(), f));
    let npatch = |f: usize| grid[f].as_ref().unwrap().len() - 1;
    let patch = |f: usize, p: usize| -> Interval {
        let g = grid[f].as_ref().unwrap();
        (g[p], g[p + 1])
    };
    // Patch index with the smallest (largest) torque: torque grows with t iff ccw.
    let low_patch = |f: usize| if up { 0 } else { npatch(f) - 1 };
    let high_patch = |f: usize| if up { npatch(f) - 1 } else { 0 };
    let mut cur: Vec<u32> = vec![u32::MAX; k];
    let mut total = 0u64;
    // Lower limit of a finger's patch index (a repeated edge: p <= p').
    let lower = |cur: &[u32], f: usize| -> usize {
        if f > 0 && features[f - 1] == features[f] {
            cur[f - 1] as usize
        } else {
            0
        }
    };
    // Filtered torques of every normal at every grid point of its edge (vertex normals:
    // the fixed torque), and the circuits' filtered weights: the relaxed flags are sums
    // of a few products, decided in the filter; the exact kernel only when it cannot.
    let taus: Vec<Vec<Approx>> = approx_ns
        .iter()
        .map(|x| {
            if !x.edge {
                return vec![x.lo];
            }
            let (ta, tb) = if up { (x.lo, x.hi) } else { (x.hi, x.lo) };
            let d = tb.add(ta.neg());
            grid[x.owner].unwrap().iter().map(|&t| ta.add(d.mul(Approx::exact(t)))).collect()
        })
        .collect();
    let fast = |pidx: &[usize; 8], hi_side: bool| -> Option<bool> {
        let circ = flags.approx.as_ref()?;
        let mut all_certain = true;
        for c in circ {
            let mut s = Approx::exact(0.0);
            for (j, w) in &c.members {
                let x = &approx_ns[*j];
                let tau = if x.edge {
                    let p = pidx[x.owner];
                    // up: torque grows with the patch index
                    let (lo, hi) = if up { (taus[*j][p], taus[*j][p + 1]) } else { (taus[*j][p + 1], taus[*j][p]) };
                    if hi_side {
                        hi
                    } else {
                        lo
                    }
                } else {
                    taus[*j][0]
                };
                s = Approx::add(s, Approx::mul(*w, tau));
            }
            match s.sign() {
                Some(Sign::Negative) if hi_side => return Some(true),
                Some(Sign::Positive) if !hi_side => return Some(true),
                Some(_) => {}
                None => all_certain = false,
            }
        }
        if all_certain {
            Some(false)
        } else {
            None
        }
    };
    let position: Vec<usize> = (0..k).map(|f| edge_fingers.iter().position(|&x| x == f).unwrap_or(usize::MAX)).collect();
    // Relaxed flags with fingers 0..=level assigned (the patch of `level` given), the
    // rest at their best patch for each condition.
    let relaxed = |cur: &[u32], level: usize| -> (bool, bool) {
        let pick = |best: &dyn Fn(usize) -> usize| -> [usize; 8] {
            let mut p = [0usize; 8];
            for f in 0..k {
                if grid[f].is_some() {
                    p[f] = if position[f] <= level { cur[f] as usize } else { best(f) };
                }
            }
            p
        };
        let exact = |p: &[usize; 8]| -> Vec<Option<Interval>> {
            (0..k).map(|f| grid[f].map(|_| patch(f, p[f]))).collect()
        };
        let pn = pick(&low_patch);
        let neg = fast(&pn, true).unwrap_or_else(|| flags.of(&exact(&pn)).0);
        if !neg {
            return (false, false);
        }
        let pp = pick(&high_patch);
        (neg, fast(&pp, false).unwrap_or_else(|| flags.of(&exact(&pp)).1))
    };
    #[allow(clippy::too_many_arguments)]
    fn rec(
        level: usize,
        edge_fingers: &[usize],
        cur: &mut Vec<u32>,
        npatch: &dyn Fn(usize) -> usize,
        lower: &dyn Fn(&[u32], usize) -> usize,
        relaxed: &dyn Fn(&[u32], usize) -> (bool, bool),
        up: bool,
        total: &mut u64,
        emit: &mut dyn FnMut(&[u32]) -> std::io::Result<()>,
        count_only: bool,
    ) -> std::io::Result<()> {
        let f = edge_fingers[level];
        let (lo, n) = (lower(cur, f), npatch(f));
        if lo >= n {
            return Ok(());
        }
        // In torque order (r = 0 lowest torque): "neg" holds on a prefix, "pos" on a
        // suffix. Map r to the patch index.
        let idx = |r: usize| if up { lo + r } else { n - 1 - r };
        let m = n - lo;
        let test = |r: usize, cur: &mut Vec<u32>| {
            cur[f] = idx(r) as u32;
            relaxed(cur, level)
        };
        // Largest prefix where neg holds: neg(r) true for r < a.
        let (mut a, mut b) = (0usize, m);
        while a < b {
            let mid = (a + b) / 2;
            if test(mid, cur).0 {
                a = mid + 1;
            } else {
                b = mid;
            }
        }
        let neg_end = a;
        // Smallest r where pos holds (pos is monotone upward), within [0, neg_end).
        let (mut a, mut b) = (0usize, neg_end);
        while a < b {
            let mid = (a + b) / 2;
            if test(mid, cur).1 {
                b = mid;
            } else {
                a = mid + 1;
            }
        }
        let pos_start = a;
        if pos_start >= neg_end {
            cur[f] = u32::MAX;
            return Ok(());
        }
        let last = level + 1 == edge_fingers.len();
        // Patch indices increasing, whatever the torque order.
        let (p0, p1) = if up { (lo + pos_start, lo + neg_end) } else { (n - neg_end, n - pos_start) };
        if last && count_only {
            *total += (p1 - p0) as u64;
        } else {
            for p in p0..p1 {
                cur[f] = p as u32;
                if last {
                    *total += 1;
                    emit(cur)?;
                } else {
                    rec(level + 1, edge_fingers, cur, npatch, lower, relaxed, up, total, emit, count_only)?;
                }
            }
        }
        cur[f] = u32::MAX;
        Ok(())
    }
    rec(0, &edge_fingers, &mut cur, &npatch, &lower, &relaxed, up, &mut total, emit, count_only)?;
    Ok(total)
}

/// Options of the patch enumeration (`immobilize regions`).
#[derive(Clone, Copy, Debug)]
pub struct PatchOptions {
    /// Patch length, in the part's length unit (finite, positive).
    pub epsilon: f64,
    pub max_fingers: usize,
}

/// One holding patch combination: the sorted features, a patch index per feature
/// (`u32::MAX` for vertex fingers) and the patches' intervals.
#[derive(Clone, Debug, PartialEq)]
pub struct PatchRegion {
    pub features: Vec<Feature>,
    pub patches: Vec<u32>,
    pub intervals: Vec<Option<Interval>>,
}

/// Every holding patch combination of the part (thesis chapter 7: patch quadruples,
/// a concave vertex with two patches, two concave vertices with a patch; and beyond it
/// every other minimal form-closure combination with an edge finger: two patches on one
/// edge, a vertex with three patches, ...), combination by combination in the order of
/// the form enumeration, the patch tuples of one combination together. Vertex-only combinations
/// have no patch and are not reported. `emit_batch` receives the records in order;
/// with `count_only` nothing is emitted and `tally(type, count)` is called instead.
pub fn enumerate_patch_regions(
    part: &Polygon,
    opts: PatchOptions,
    count_only: bool,
    mut emit_batch: impl FnMut(&[PatchRegion]) -> std::io::Result<()>,
    mut tally: impl FnMut(&str, u64),
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<u64> {
    use rayon::prelude::*;
    if !(opts.epsilon.is_finite() && opts.epsilon > 0.0) {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "epsilon must be finite and positive"));
    }
    let grids: Vec<Vec<f64>> = (0..part.len()).map(|e| patch_grid(part, e, opts.epsilon)).collect();
    let fo = super::FormOptions { max_fingers: opts.max_fingers, witnesses: false, ..Default::default() };
    let mut total = 0u64;
    super::enumerate_form_polygon_batched(
        part,
        fo,
        |batch| {
            for chunk in batch.chunks(64) {
                let found: Vec<std::io::Result<(u64, Vec<PatchRegion>)>> = chunk
                    .par_iter()
                    .map(|g| {
                        let fs = &g.features;
                        if !fs.iter().any(|f| matches!(f, Feature::Edge(_))) {
                            return Ok((0, Vec::new()));
                        }
                        let mut out = Vec::new();
                        let n = patch_tuples(part, fs, &grids, &mut |p| {
                            let intervals = fs
                                .iter()
                                .zip(p)
                                .map(|(f, &k)| match *f {
                                    Feature::Edge(e) => Some((grids[e][k as usize], grids[e][k as usize + 1])),
                                    Feature::Vertex(_) => None,
                                })
                                .collect();
                            out.push(PatchRegion { features: fs.clone(), patches: p.to_vec(), intervals });
                            Ok(())
                        }, count_only)?;
                        Ok((n, out))
                    })
                    .collect();
                for (g, r) in chunk.iter().zip(found) {
                    let (n, recs) = r?;
                    if n > 0 {
                        total += n;
                        tally(&super::combination_type(&g.features), n);
                    }
                    if !recs.is_empty() {
                        emit_batch(&recs)?;
                    }
                }
            }
            Ok(())
        },
        progress,
    )?;
    Ok(total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::positive_span::spans;
    use crate::enumerate::form_polygon::{enumerate_form_polygon, FormOptions};
    use crate::wrench::WrenchSet;

    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
        }
    }

    fn star(n: usize, seed: u64, round: bool) -> Polygon {
        let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
        let mut ang: Vec<f64> = (0..n).map(|_| r.f() * std::f64::consts::TAU).collect();
        ang.sort_by(f64::total_cmp);
        let v: Vec<[f64; 2]> = ang
            .iter()
            .map(|&a| {
                let rr = 1.0 + 2.0 * r.f();
                let p = [rr * a.cos(), rr * a.sin()];
                if round {
                    [(p[0] * 4.0).round(), (p[1] * 4.0).round()]
                } else {
                    p
                }
            })
            .collect();
        Polygon::new(v).unwrap_or_else(|_| star(n, seed + 1000, round))
    }

    fn parts() -> Vec<Polygon> {
        let mut out: Vec<Polygon> = (0..10).map(|s| star(6 + (s as usize % 4), s, false)).collect();
        out.extend((0..6).map(|s| star(7 + (s as usize % 3), 50 + s, true)));
        let l = vec![[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]];
        let mut lcw = l.clone();
        lcw.reverse();
        out.push(Polygon::new(l).unwrap());
        out.push(Polygon::new(lcw).unwrap());
        out.push(Polygon::new(vec![[0.0, 0.0], [5.0, 0.1], [-3.0, 1.0]]).unwrap());
        out.push(Polygon::new(vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]]).unwrap());
        out
    }

    fn minimal(part: &Polygon) -> Vec<Vec<Feature>> {
        let mut out = Vec::new();
        let opts = FormOptions { witnesses: false, ..Default::default() };
        enumerate_form_polygon(part, opts, |g| {
            out.push(g.features);
            Ok(())
        }, |_, _| true)
        .unwrap();
        out
    }

    fn placement_holds(part: &Polygon, features: &[Feature], ts: &[Option<f64>]) -> bool {
        let fingers: Vec<Finger> = features
            .iter()
            .zip(ts)
            .map(|(f, t)| match *f {
                Feature::Edge(e) => Finger::edge(e, t.unwrap()),
                Feature::Vertex(v) => Finger::vertex(v),
            })
            .collect();
        spans(&WrenchSet::new(part, &fingers, None))
    }

    /// Every corner of the box, by the general exact positive-span test.
    fn corners_hold(part: &Polygon, features: &[Feature], iv: &[Option<Interval>]) -> bool {
        let edges: Vec<usize> = (0..features.len()).filter(|&i| iv[i].is_some()).collect();
        (0..1u32 << edges.len()).all(|mask| {
            let mut ts: Vec<Option<f64>> = vec![None; features.len()];
            for (b, &i) in edges.iter().enumerate() {
                let (lo, hi) = iv[i].unwrap();
                ts[i] = Some(if mask >> b & 1 == 1 { hi } else { lo });
            }
            placement_holds(part, features, &ts)
        })
    }

    #[test]
    fn box_test_equals_every_corner() {
        let mut r = Rng(7);
        let (mut yes, mut no) = (0, 0);
        for part in parts() {
            for fs in minimal(&part) {
                for _ in 0..6 {
                    let w = [0.5, 0.1, 0.01, 0.0][(r.f() * 4.0) as usize];
                    let iv: Vec<Option<Interval>> = fs
                        .iter()
                        .map(|f| match f {
                            Feature::Edge(_) => {
                                let a = 0.001 + r.f() * (0.998 - w);
                                Some((a, a + w * r.f()))
                            }
                            Feature::Vertex(_) => None,
                        })
                        .collect();
                    let h = region_holds(&part, &fs, &iv);
                    assert_eq!(h, corners_hold(&part, &fs, &iv), "{fs:?} {iv:?}");
                    if h {
                        yes += 1;
                    } else {
                        no += 1;
                    }
                }
            }
        }
        assert!(yes > 50 && no > 50, "{yes} {no}");
    }

    #[test]
    fn best_regions_hold_and_are_robust_around_their_centre() {
        let mut n = 0;
        for part in parts() {
            for fs in minimal(&part) {
                let r = best_region(&part, &fs, 0.0).expect("an admitted combination has a region");
                assert!(r.margin > 0.0, "{fs:?}");
                assert!(region_holds(&part, &fs, &r.intervals));
                assert!(corners_hold(&part, &fs, &r.intervals));
                for (f, iv) in fs.iter().zip(&r.intervals) {
                    if let (Feature::Edge(e), Some((a, b))) = (f, iv) {
                        assert!(*a > 0.0 && *b < 1.0 && a <= b);
                        assert!(0.5 * (b - a) * part.edge_length(*e) >= r.margin * (1.0 - 1e-12));
                    }
                }
                let c = r.centre(&fs);
                let pm = placement_margin(&part, &c);
                if fs.iter().any(|f| matches!(f, Feature::Edge(_))) {
                    assert!(pm >= r.margin * (1.0 - 1e-6), "{fs:?} {pm} {}", r.margin);
                }
                n += 1;
            }
        }
        assert!(n > 200, "{n}");
    }

    #[test]
    fn placement_margin_is_the_radius() {
        // Boxes of half-width just below the radius hold; just above, they fail (unless
        // the edge's end caps the radius).
        let mut r = Rng(3);
        let mut tight = 0;
        for part in parts() {
            for fs in minimal(&part) {
                if !fs.iter().any(|f| matches!(f, Feature::Edge(_))) {
                    continue;
                }
                let reg = best_region(&part, &fs, 0.0).unwrap();
                // a random placement inside the region
                let fingers: Vec<Finger> = fs
                    .iter()
                    .zip(&reg.intervals)
                    .map(|(f, iv)| match (*f, iv) {
                        (Feature::Edge(e), Some((a, b))) => Finger::edge(e, a + (b - a) * r.f()),
                        (Feature::Vertex(v), _) => Finger::vertex(v),
                        _ => unreachable!(),
                    })
                    .collect();
                let m = placement_margin(&part, &fingers);
                let boxed = |d: f64| -> Option<Vec<Option<Interval>>> {
                    fingers
                        .iter()
                        .map(|f| match f {
                            Finger::Edge { edge, t } => {
                                let h = d / part.edge_length(*edge);
                                let (a, b) = (t.value() - h, t.value() + h);
                                if a > 0.0 && b < 1.0 {
                                    Some(Some((a, b)))
                                } else {
                                    None
                                }
                            }
                            Finger::Vertex { .. } => Some(None),
                        })
                        .collect()
                };
                let below = boxed(m * (1.0 - 1e-7)).expect("the radius stays inside the edges");
                assert!(region_holds(&part, &fs, &below), "{fs:?} {m}");
                if let Some(above) = boxed(m * (1.0 + 1e-5)) {
                    assert!(!region_holds(&part, &fs, &above), "{fs:?} {m}");
                    tight += 1;
                }
            }
        }
        assert!(tight > 100, "{tight}");
    }

    #[test]
    fn patch_search_equals_every_patch_tuple() {
        let mut total = 0u64;
        for (pi, part) in parts().into_iter().enumerate() {
            let diam = part.diameter_bound();
            for eps in [diam / 5.0, diam / 9.0] {
                let grids: Vec<Vec<f64>> = (0..part.len()).map(|e| patch_grid(&part, e, eps)).collect();
                for fs in minimal(&part) {
                    if !fs.iter().any(|f| matches!(f, Feature::Edge(_))) {
                        continue;
                    }
                    let mut got: Vec<Vec<u32>> = Vec::new();
                    let n = patch_tuples(&part, &fs, &grids, &mut |p| {
                        got.push(p.to_vec());
                        Ok(())
                    }, false)
                    .unwrap();
                    assert_eq!(n as usize, got.len());
                    let c = patch_tuples(&part, &fs, &grids, &mut |_| Ok(()), true).unwrap();
                    assert_eq!(c, n);
                    // brute force over every tuple
                    let mut want: Vec<Vec<u32>> = Vec::new();
                    let edges: Vec<usize> = (0..fs.len()).filter(|&i| matches!(fs[i], Feature::Edge(_))).collect();
                    let sizes: Vec<usize> = edges
                        .iter()
                        .map(|&i| match fs[i] {
                            Feature::Edge(e) => grids[e].len().saturating_sub(1),
                            _ => 0,
                        })
                        .collect();
                    let mut idx = vec![0usize; edges.len()];
                    if sizes.iter().all(|&s| s > 0) {
                        'all: loop {
                            let ok_order = (1..edges.len()).all(|b| fs[edges[b]] != fs[edges[b - 1]] || idx[b] >= idx[b - 1]);
                            if ok_order {
                                let mut iv: Vec<Option<Interval>> = vec![None; fs.len()];
                                let mut p = vec![u32::MAX; fs.len()];
                                for (b, &i) in edges.iter().enumerate() {
                                    let Feature::Edge(e) = fs[i] else { unreachable!() };
                                    iv[i] = Some((grids[e][idx[b]], grids[e][idx[b] + 1]));
                                    p[i] = idx[b] as u32;
                                }
                                if corners_hold(&part, &fs, &iv) {
                                    want.push(p);
                                }
                            }
                            for b in (0..edges.len()).rev() {
                                idx[b] += 1;
                                if idx[b] < sizes[b] {
                                    continue 'all;
                                }
                                idx[b] = 0;
                            }
                            break;
                        }
                    }
                    got.sort();
                    want.sort();
                    assert_eq!(got, want, "part {pi} eps {eps} {fs:?}");
                    total += n;
                }
            }
        }
        assert!(total > 500, "{total}");
    }
    #[test]
    fn top_k_equals_the_best_of_the_full_ranking() {
        let mut ps = parts();
        // big enough for several batches, so that the bounds cut
        ps.push(star(28, 11, false));
        ps.push(star(24, 12, true));
        let mut cut = 0;
        for part in ps {
            let all = minimal(&part);
            let mut want: Vec<(f64, Vec<Feature>)> =
                all.iter().map(|f| (best_region(&part, f, 0.0).unwrap().margin, f.clone())).collect();
            want.sort_by(|a, b| better((a.0, &a.1), (b.0, &b.1)));
            let run = |rank: RankOptions| rank_form_polygon(&part, FormOptions::default(), rank, |_, _| true).unwrap();
            let full = run(RankOptions::default());
            let feats = |v: &[FormGrasp]| v.iter().map(|g| g.features.clone()).collect::<Vec<_>>();
            assert_eq!(feats(&full), want.iter().map(|w| w.1.clone()).collect::<Vec<_>>());
            for g in &full {
                let r = g.region.as_ref().unwrap();
                assert!(placement_holds(&part, &g.features, &g.witness.iter().map(|f| match f {
                    Finger::Edge { t, .. } => Some(t.value()),
                    Finger::Vertex { .. } => None,
                }).collect::<Vec<_>>()));
                assert!(region_holds(&part, &g.features, &r.intervals));
            }
            for k in [1usize, 3, 10, 100] {
                let top = run(RankOptions { top: Some(k), min_margin: 0.0 });
                assert_eq!(feats(&top), feats(&full[..k.min(full.len())]), "top {k}");
                assert_eq!(
                    top.iter().map(|g| g.region.as_ref().unwrap().margin).collect::<Vec<_>>(),
                    full[..k.min(full.len())].iter().map(|g| g.region.as_ref().unwrap().margin).collect::<Vec<_>>()
                );
            }
            if !want.is_empty() {
                let m = want[want.len() / 3].0;
                let mm = run(RankOptions { top: None, min_margin: m });
                let expect: Vec<Vec<Feature>> = want.iter().filter(|w| w.0 >= m).map(|w| w.1.clone()).collect();
                assert_eq!(feats(&mm), expect);
                let both = run(RankOptions { top: Some(5), min_margin: m });
                assert_eq!(feats(&both), expect[..expect.len().min(5)].to_vec());
                if all.len() > 8192 {
                    cut += 1;
                }
            }
        }
        assert!(cut >= 1, "a part large enough for the bounds to cut");
    }
    #[test]
    fn masked_enumeration_is_the_filtered_enumeration() {
        let mut ps = parts();
        ps.push(star(28, 11, false));
        ps.push(star(24, 12, true));
        let mut comb = vec![[0.0, 0.0], [9.0, 0.0], [9.0, 3.0]];
        for k in 0..4 {
            let x = 9.0 - 2.0 * k as f64 - 1.0;
            comb.extend([[x, 3.0], [x, 1.0], [x - 1.0, 1.0], [x - 1.0, 3.0]]);
        }
        comb.push([0.0, 3.0]);
        ps.push(Polygon::new(comb).unwrap());
        let mut cut = 0;
        for part in ps {
            let all = minimal(&part);
            let mut lens: Vec<f64> = (0..part.len()).map(|e| part.edge_length(e)).collect();
            lens.sort_by(f64::total_cmp);
            for q in [0.25, 0.5, 0.8] {
                let l = lens[(q * lens.len() as f64) as usize];
                for fast in [true, false] {
                    let opts = FormOptions { witnesses: false, min_edge_length: l, fast_routines: fast, ..Default::default() };
                    let mut got = Vec::new();
                    enumerate_form_polygon(&part, opts, |g| {
                        got.push(g.features);
                        Ok(())
                    }, |_, _| true)
                    .unwrap();
                    let mut want: Vec<Vec<Feature>> = all
                        .iter()
                        .filter(|fs| fs.iter().all(|f| match f {
                            Feature::Edge(e) => part.edge_length(*e) >= l,
                            Feature::Vertex(_) => true,
                        }))
                        .cloned()
                        .collect();
                    got.sort();
                    want.sort();
                    assert_eq!(got, want, "min length {l} fast {fast}");
                    let c = crate::enumerate::count_form_polygon(&part, opts);
                    assert_eq!(c.values().sum::<u64>() as usize, want.len());
                    if want.len() < all.len() {
                        cut += 1;
                    }
                }
            }
        }
        assert!(cut > 20, "{cut}");
    }
}
