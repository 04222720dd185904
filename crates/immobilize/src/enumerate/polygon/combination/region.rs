//! The most robust region of one form-closure combination (thesis chapter 7, and
//! beyond it for every combination type), and of one force-closure combination (the
//! same search with the friction-cone edges for normals, [`best_force_region`]).
//!
//! **The most robust box** (the *margin*): maximise the smallest half-width `delta`
//! (length units) of the intervals. For a pair of circuits `(C, C')` the conditions
//! `H_C < 0` and `L_C' > 0` of the box test ([`crate::closure::region`]) are linear in
//! the intervals' positions and in `delta`: fingers only in `C` sit at their edge's
//! low-torque end, fingers only in `C'` at the high-torque end, fingers in neither
//! anywhere, and fingers in both (at most two) trade one condition against the other, a
//! fractional knapsack. Feasibility is monotone in `delta`, so bisection finds the best
//! `delta` of each pair, and the best pair wins. The box found (in doubles) is shrunk
//! about its centre by a relative `2^-20` and then confirmed by the exact box test;
//! should that fail it is shrunk further. It is then made maximal (the interval ends
//! neither condition reads move to the edges' ends) and confirmed again. The margin is the
//! smallest half-width of the confirmed box (a construction); that the box holds is
//! exact.

use crate::closure::region::{Flags, Model};
use crate::kernel::ExactParam;
use crate::grasp::{Interval, Region};
use crate::part::{Feature, Finger, Polygon};
use super::{admits_form_closure, NormalTable};

fn vertex_sum(m: &Model, c: &[(usize, f64)]) -> f64 {
    c.iter().filter(|(j, _)| !m.items[*j].edge).map(|&(j, x)| x * m.items[j].tau).sum()
}

/// The intervals of a box, per feature (the first `features.len()`; `None` at a vertex).
type Boxed = [Option<Interval>; 8];

/// A box in arc lengths from each edge's low-torque end: `(start, half-width)`.
struct ArcBox {
    start: [f64; 8],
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
    /// Per finger: its members' weighted torques at the edge's low-torque end, in `C` and
    /// in `C'` (a frictionless finger has one member, with torque `tau_low`; under
    /// friction a finger may have two, both gaining `beta` per unit of sliding).
    hc0: [f64; 8],
    hp0: [f64; 8],
    /// Torque sums of the vertex members.
    vc: f64,
    vp: f64,
    /// Fingers in both circuits, best L per unit of H first.
    shared: [usize; 8],
    nshared: usize,
}

impl<'m> Pair<'m> {
    pub(crate) fn new(m: &'m Model, c: &[(usize, f64)], cp: &[(usize, f64)]) -> Pair<'m> {
        let (mut wc, mut wp) = ([0.0; 8], [0.0; 8]);
        let (mut hc0, mut hp0) = ([0.0; 8], [0.0; 8]);
        for (w, h, circ) in [(&mut wc, &mut hc0, c), (&mut wp, &mut hp0, cp)] {
            for &(j, x) in circ {
                let it = m.items[j];
                if it.edge {
                    w[it.owner] += x;
                    h[it.owner] += x * it.tau;
                }
            }
        }
        let mut shared = [0usize; 8];
        let mut nshared = 0;
        for f in 0..m.edges().len() {
            if wc[f] > 0.0 && wp[f] > 0.0 {
                shared[nshared] = f;
                nshared += 1;
            }
        }
        shared[..nshared].sort_by(|&x, &y| (wp[y] / wc[y]).total_cmp(&(wp[x] / wc[x])));
        Pair { m, wc, wp, hc0, hp0, vc: vertex_sum(m, c), vp: vertex_sum(m, cp), shared, nshared }
    }

    /// Is a box of half-width `delta` feasible? Returns the positions of the intervals'
    /// low-torque ends (arc length from the low-torque end of each edge).
    fn feasible(&self, delta: f64) -> Option<[f64; 8]> {
        let (slack, start) = self.slack(delta)?;
        (slack > 0.0).then_some(start)
    }

    /// The slack of a box of half-width `delta`: `min(-H_C, L_C')` at the best positions
    /// (positive exactly when the box is feasible; a concave, piecewise-linear function of
    /// `delta`: the fractional knapsack is a linear program whose bounds move linearly with
    /// `delta`), with those positions. `None` when an edge is shorter than `2 delta`.
    fn slack(&self, delta: f64) -> Option<(f64, [f64; 8])> {
        let m = self.m;
        let mut start = [0.0; 8];
        let (mut hfix, mut lfix) = (self.vc, self.vp);
        for (f, e) in m.edges().iter().enumerate() {
            let Some(e) = e else { continue };
            if e.len - 2.0 * delta < 0.0 {
                return None;
            }
            let (a, b) = (self.wc[f], self.wp[f]);
            // (Frictionless: one member per finger, in the rounding of the first version.)
            let single = !m.friction;
            if a > 0.0 {
                hfix += if single { a * (e.tau_low + 2.0 * e.beta * delta) } else { self.hc0[f] + a * 2.0 * e.beta * delta };
            }
            if a > 0.0 && b > 0.0 {
                lfix += self.hp0[f];
            } else if b > 0.0 {
                lfix += if single { b * (e.tau_low + e.beta * (e.len - 2.0 * delta)) } else { self.hp0[f] + b * e.beta * (e.len - 2.0 * delta) };
                start[f] = e.len - 2.0 * delta;
            } else if a > 0.0 {
                start[f] = 0.0;
            } else {
                start[f] = 0.5 * e.len - delta;
            }
        }
        let mut cap = -hfix;
        if !(cap > 0.0) {
            return Some((cap, start));
        }
        // Fractional knapsack: raise the shared fingers' torques (v = beta * start) where
        // they buy the most L per unit of H.
        let mut val = 0.0;
        for &f in &self.shared[..self.nshared] {
            let e = m.edges()[f].unwrap();
            let vmax = e.beta * (e.len - 2.0 * delta);
            let v = vmax.min(cap / self.wc[f]).max(0.0);
            start[f] = (v / e.beta).clamp(0.0, e.len - 2.0 * delta);
            val += self.wp[f] * v;
            cap -= self.wc[f] * v;
        }
        Some(((-hfix).min(val + lfix), start))
    }
}

/// The bounds on the half-width of a pair `(C, C')`: `(from C, from C')`, `H_C < 0`
/// with every member at its best end, and `L_C' > 0` likewise (`INFINITY` when the
/// condition holds whatever the width, `None` when it never holds). The pair's bound is
/// `min(dmax, both)`; each part depends on its own circuit only.
fn bounds(m: &Model, pair: &Pair<'_>) -> (Option<f64>, Option<f64>) {
    let (mut hc, mut rc, mut lp, mut rp) = (pair.vc, 0.0, pair.vp, 0.0);
    for (f, e) in m.edges().iter().enumerate() {
        let Some(e) = e else { continue };
        hc += pair.hc0[f];
        rc += pair.wc[f] * 2.0 * e.beta;
        lp += if m.friction { pair.hp0[f] + pair.wp[f] * e.beta * e.len } else { pair.wp[f] * (e.tau_low + e.beta * e.len) };
        rp += pair.wp[f] * 2.0 * e.beta;
    }
    let from_c = if rc > 0.0 { Some(-hc / rc) } else { (hc < 0.0).then_some(f64::INFINITY) };
    let from_cp = if rp > 0.0 { Some(lp / rp) } else { (lp > 0.0).then_some(f64::INFINITY) };
    (from_c, from_cp)
}

/// The best box of a pair of circuits below the pair's bound `ub` (> 0), by false
/// position on the half-width.
fn pair_best(pair: &Pair<'_>, ub: f64) -> Option<ArcBox> {
    if let Some(s) = pair.feasible(ub) {
        return Some(ArcBox { start: s, delta: ub, pair: (0, 0) });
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
    // The largest feasible delta, between lo (feasible) and ub (not): the root of the
    // concave piecewise-linear slack, by false position with the Illinois step (exact
    // once both ends lie on one linear piece), guarded by bisection; to a relative 2^-34
    // (the box is shrunk by 2^-20 afterwards).
    let mut hi = ub;
    let (mut f_lo, mut f_hi) = (pair.slack(lo).map_or(0.0, |x| x.0), pair.slack(hi).map_or(f64::NAN, |x| x.0));
    let mut side = 0i8;
    // A step that does not halve the bracket is followed by a bisection: never slower
    // than twice the bisection (the slack can be flat, even exactly 0, near its root).
    let mut bisect = false;
    for _ in 0..160 {
        let width = hi - lo;
        if !(width > hi * (1.0 / 17_179_869_184.0)) {
            break;
        }
        let secant = !bisect && f_hi <= 0.0 && f_lo > 0.0;
        let mut d = if secant { lo + width * (f_lo / (f_lo - f_hi)) } else { 0.5 * (lo + hi) };
        // A step onto an end (a root at `hi`: the slack is often exactly 0 at the upper
        // bound) is pulled inside by a tolerance, which then ends the search.
        let tol = hi * (1.0 / 68_719_476_736.0);
        d = d.clamp(lo + tol, hi - tol);
        if !(d > lo && d < hi) {
            d = 0.5 * (lo + hi);
            if !(d > lo && d < hi) {
                break;
            }
        }
        match pair.slack(d) {
            Some((v, s)) if v > 0.0 => {
                lo = d;
                f_lo = v;
                best = s;
                if side == 1 {
                    f_hi *= 0.5;
                }
                side = 1;
            }
            r => {
                hi = d;
                f_hi = r.map_or(f64::NAN, |x| x.0);
                if side == -1 {
                    f_lo *= 0.5;
                }
                side = -1;
            }
        }
        bisect = !(hi - lo <= 0.5 * width);
    }
    Some(ArcBox { start: best, delta: lo, pair: (0, 0) })
}

/// Intervals (in `t`) of a box shrunk about its centre to half-width `delta`, or `None`
/// when an interval would touch an end of its edge.
fn intervals_of(m: &Model, bx: &ArcBox, delta: f64) -> Option<Boxed> {
    let mut out = [None; 8];
    for (f, e) in m.edges().iter().enumerate() {
        let Some(e) = e else {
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
        out[f] = Some((a, b));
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
fn extend(m: &Model, pair: (usize, usize), iv: &Boxed) -> Option<Boxed> {
    let (c, cp) = (&m.circuits[pair.0], &m.circuits[pair.1]);
    let member = |circ: &[(usize, f64)], f: usize| circ.iter().any(|(j, _)| m.items[*j].edge && m.items[*j].owner == f);
    let mut grew = false;
    let mut out = *iv;
    for (f, x) in iv[..m.edges().len()].iter().enumerate() {
        let (Some(e), Some((a0, b0))) = (m.edges()[f], *x) else {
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
        out[f] = Some((a, b));
    }
    grew.then_some(out)
}

/// Smallest half-width of the edge intervals, in length units.
fn half_width(part: &Polygon, features: &[Feature], iv: &[Option<Interval>]) -> f64 {
    let mut m = f64::INFINITY;
    for (f, x) in features.iter().zip(iv) {
        if let (Feature::Edge(e), Some((a, b))) = (*f, x) {
            m = m.min(0.5 * (b - a) * part.working_edge_length(e));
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
            m = m.min(0.5 * part.working_edge_length(e));
        }
    }
    if m.is_finite() {
        m
    } else {
        part.working_diameter()
    }
}

/// The most robust region of a combination that admits form closure (features sorted or
/// not; the region is aligned with them), or `None` when the combination does not admit
/// form closure. `beat`: skip pairs of circuits that cannot exceed this half-width (pass
/// 0 for the full answer; with `beat > 0` a `None` may also mean "no better than beat").
pub fn best_region(part: &Polygon, features: &[Feature], beat: f64) -> Option<Region> {
    best_region_of(Flags::new(part, features), part, features, beat)
}

/// The most robust box of doubles that the exact test of `flags` accepts (frictionless
/// or under friction), or `None` when the search finds none.
fn best_box(flags: &Flags<'_>, part: &Polygon, features: &[Feature], beat: f64) -> Option<Region> {
    assert!(features.len() <= 8, "at most 8 features");
    if !features.iter().any(|f| matches!(f, Feature::Edge(_))) {
        let iv = vec![None; features.len()];
        return flags.holds(&iv).then(|| Region { intervals: iv, margin: part.working_diameter(), exact: None });
    }
    // The exact box tests below share the combination's circuits.
    let m = flags.model();
    let dmax = m.edges().iter().flatten().map(|e| 0.5 * e.len).fold(f64::INFINITY, f64::min);
    let mut best: Option<ArcBox> = None;
    let mut search = |i: usize, j: usize, pair: &Pair<'_>, ub: f64| {
        let floor = best.as_ref().map_or(0.0, |b: &ArcBox| b.delta).max(beat);
        if !(ub > 0.0) || ub <= floor {
            return false;
        }
        if let Some(b) = pair_best(pair, ub) {
            if best.as_ref().map_or(true, |x| b.delta > x.delta) {
                best = Some(ArcBox { pair: (i, j), ..b });
            }
        }
        true
    };
    if !m.friction {
        // A few circuits: every ordered pair, in order.
        for (i, c) in m.circuits.iter().enumerate() {
            for (j, cp) in m.circuits.iter().enumerate() {
                if i == j {
                    continue;
                }
                let pair = Pair::new(&m, c, cp);
                if let (Some(a), Some(b)) = bounds(&m, &pair) {
                    search(i, j, &pair, dmax.min(a).min(b));
                }
            }
        }
    } else {
        // Under friction, dozens of circuits: each circuit's two bounds once, then the
        // pairs of largest bound first, so that the first boxes found cut the rest.
        let per: Vec<(Option<f64>, Option<f64>)> = m.circuits.iter().map(|c| bounds(&m, &Pair::new(&m, c, c))).collect();
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (i, (from_c, _)) in per.iter().enumerate() {
            for (j, (_, from_cp)) in per.iter().enumerate() {
                if let (true, Some(a), Some(b)) = (i != j, from_c, from_cp) {
                    let ub = dmax.min(*a).min(*b);
                    if ub > 0.0 && ub > beat {
                        pairs.push((ub, i, j));
                    }
                }
            }
        }
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
        for (ub, i, j) in pairs {
            if !search(i, j, &Pair::new(&m, &m.circuits[i], &m.circuits[j]), ub) {
                break;
            }
        }
    }
    if let Some(bx) = best {
        let k = features.len();
        let holds = |iv: &Boxed| flags.holds(&iv[..k]);
        let region = |iv: &Boxed| {
            let margin = half_width(part, features, &iv[..k]);
            Some(Region { intervals: iv[..k].to_vec(), margin, exact: None })
        };
        let mut failed = 1.0;
        for shrink in [1.0 - 1.0 / 1_048_576.0, 1.0 - 1.0 / 4096.0, 1.0 - 1.0 / 64.0, 0.75, 0.5, 0.25, 0.0625, 1.0 / 1024.0] {
            let Some(mut iv) = intervals_of(&m, &bx, bx.delta * shrink) else {
                failed = shrink;
                continue;
            };
            // The common case first, one exact test: the first box's maximal extension
            // holds (and with it the box inside it), the region the steps below give.
            let big = if failed == 1.0 { extend(&m, bx.pair, &iv) } else { None };
            if let Some(big) = big {
                if holds(&big) {
                    return region(&big);
                }
            }
            if holds(&iv) {
                // Rounding in the doubles' box (thin parts): the largest shrink that the
                // exact test accepts, by bisection (boxes about one centre are nested).
                let mut ok = shrink;
                if failed < 1.0 {
                    for _ in 0..24 {
                        let s = 0.5 * (ok + failed);
                        match intervals_of(&m, &bx, bx.delta * s).filter(|v| holds(v)) {
                            Some(v) => {
                                ok = s;
                                iv = v;
                            }
                            None => failed = s,
                        }
                    }
                }
                // Maximal: every interval extended until the pair's conditions bind
                // (already tried, and failed, for the first box).
                if failed < 1.0 {
                    if let Some(big) = extend(&m, bx.pair, &iv) {
                        if holds(&big) {
                            iv = big;
                        }
                    }
                }
                return region(&iv);
            }
            failed = shrink;
        }
    }
    None
}

/// [`best_region`] with the combination's box tests prepared (their circuits).
pub(crate) fn best_region_of(flags: Flags<'_>, part: &Polygon, features: &[Feature], beat: f64) -> Option<Region> {
    if let Some(r) = best_box(&flags, part, features, beat) {
        return Some(r);
    }
    if !features.iter().any(|f| matches!(f, Feature::Edge(_))) {
        return None;
    }
    if beat > 0.0 {
        return None;
    }
    // Degenerate parts the doubles cannot resolve: the witness placement as a point region.
    if !admits_form_closure(part, features) {
        return None;
    }
    let w = NormalTable::new(part).constructed_witness(features);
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

/// The most robust region of a combination under force closure with friction `mu`: the
/// box of placements of largest smallest half-width every placement of which is in
/// force closure (a box holds iff its two extreme corners do, as for form closure: the
/// friction-cone edges of one finger gain torque at the same rate as it slides), or
/// `None` when no box of doubles with a positive margin is found (the combination may
/// still admit force closure at isolated placements, or need more care than doubles
/// give). `mu > 0`.
pub(crate) fn best_force_region(part: &Polygon, features: &[Feature], mu: &ExactParam, beat: f64) -> Option<Region> {
    best_box(&Flags::force(part, features, mu), part, features, beat).filter(|r| r.margin > 0.0)
}
