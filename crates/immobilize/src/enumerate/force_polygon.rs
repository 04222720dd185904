//! Every minimal combination of at most three frictional point fingers that admits a
//! force-closure grasp of a simple polygon with Coulomb friction `mu` (thesis chapter 5,
//! sections 5.1-5.2, and every combination type beyond it: two or three concave
//! vertices, three edges, two fingers on one edge, ...).
//!
//! **The decision.** With `mu > 0`, a multiset of at most three features admits a
//! force-closure placement exactly when the *corner wrenches* of its features positively
//! span R^3: for an edge the four wrenches of its friction-cone edges `n +- mu d` applied
//! at its two endpoints (the corners of the thesis' edge trapezoid), for a concave
//! vertex the four cone edges of its two incident edges applied at the vertex. Proof
//! (docs/theory.md has it in full): the wrenches one finger on an edge can apply, over all
//! its placements `0 < t < 1`, form the relative interior of the convex cone `K_e`
//! spanned by its corners, because `d x (n +- mu d) = d x n` makes the torque affine in
//! `t` with one slope for both cone edges; so the fingers can balance with every
//! generator strictly loaded iff `0` is in `relint(K_1) + ... + relint(K_k) =
//! relint(K_1 + ... + K_k)`, i.e. iff the cone of all corners is a linear space, and it
//! must be R^3. Conversely at any such balance each finger pushes along two independent
//! directions from its own point, and two distinct points give rank 3. One corollary:
//! `K_e + K_e = K_e`, so a second finger on an edge never helps with friction; such
//! multisets are never minimal (they are reported with `include_redundant`).
//! Each decision is one exact positive-span test on at most twelve wrenches
//! ([`crate::closure::positive_span::separating_pair`]).
//!
//! With `mu = 0` the fingers are frictionless and the answer is the form-closure
//! enumeration restricted to three fingers ([`super::form_polygon`]).
//!
//! **The search.** Pairs: every pair of features is decided once (the closing pairs are
//! kept in a bit matrix). Triples `a < b < c` (canonical feature order): for each pair
//! `(a, b)` that does not close, the same exact scan gives every extreme ray `s` of the
//! wrenches the pair cannot resist (`s . g >= 0` for all of its corners), and a third
//! feature completes the pair only if, for every ray, one of its corners has
//! `s . g < 0`. Features are grouped into *direction classes* (parallel edges; concave
//! vertices with parallel incident edges) and each class into *translate groups*
//! (collinear edges, equal-vector translates along a line, collinear vertices), along
//! which the torque coordinate of the corners is monotone: each ray keeps a prefix and
//! a suffix of a group, found by binary search, and the survivors are what no ray cuts
//! out. On parts with at most 64 groups the runs become bit masks, minus the bit-matrix
//! rows of the features that close with `a` or `b` (their triples are redundant), so
//! redundant third features are never visited. Classes whose force directions cannot
//! close the angular gap that `a` and `b` leave (when it is at least a half-turn) are
//! skipped. Every survivor is checked against every ray and then decided exactly, with
//! only the corner pairs that can still separate scanned. The filters are floating
//! point with a wide margin (then the rigorous `Approx` filter, then the exact kernel)
//! and never reject a feature that might complete the pair; every reported yes and no
//! is the exact test's.
//!
//! **Witnesses.** Positive weights on the corners that balance them give each edge
//! finger its parameter `t` (the share of the weight at the far endpoint). The weights
//! are built in doubles, the placement is checked exactly, and if the check fails the
//! same construction is done in exact arithmetic (then `t` may be a fraction).
//!
//! Output order is deterministic: pairs, then triples, each in canonical feature order
//! (edges by index, then concave vertices by index).

use std::collections::{BTreeMap, HashSet};
use std::io;

use num_bigint::BigInt;
use rayon::prelude::*;

use super::form_polygon::{
    combination_type, count_form_polygon_progress, enumerate_form_polygon, FormGrasp, FormOptions,
};
use crate::closure::positive_span::{separating_pair, sides, Separator, SpanPredicates};
use crate::kernel::{cross3, cross_nonzero_static, det2, det3, det3_static, Approx, Dyadic, ExactParam, Ring, Sign};
use crate::part::{Feature, Finger, Polygon};
use crate::wrench::{GeneratorSource, PointOfApplication, WrenchSet};

/// Options of the force-closure enumeration.
#[derive(Clone, Debug)]
pub struct ForceOptions {
    /// The friction coefficient, `>= 0` (validated by the caller).
    pub mu: ExactParam,
    /// 2 or 3.
    pub max_fingers: usize,
    pub include_redundant: bool,
    /// Build witnesses (counting does not need them).
    pub witnesses: bool,
    /// `false` decides every candidate multiset with the exact check of a placement
    /// search-free test (the brute-force baseline): no classes, no gap cuts.
    pub fast_routines: bool,
}

impl ForceOptions {
    pub fn new(mu: ExactParam) -> ForceOptions {
        ForceOptions { mu, max_fingers: 3, include_redundant: false, witnesses: true, fast_routines: true }
    }
}

/// Angular margin (radians) of the floating-point gap filter: far above its rounding.
const ANGLE_MARGIN: f64 = 1e-7;
/// Relative margin of the floating-point torque filter.
const TORQUE_MARGIN: f64 = 1e-9;

/// One corner wrench, exactly and approximately (torque about the coordinate origin),
/// with its unit force direction and point of application in doubles for the filters.
struct Corner {
    approx: [Approx; 3],
    exact: [Dyadic; 3],
    /// The same wrench with torque about the part's centre, in doubles (witnesses).
    local: [f64; 3],
    unit: [f64; 2],
    point: [f64; 2],
    /// `(unit, point x unit)`: the wrench of the unit force, for the filters.
    wf: [f64; 3],
}

/// An extreme ray of the cone of wrenches that a pair of features cannot resist: a
/// wrench `s = +-(g_i x g_j)` with `s . g >= 0` for every corner g of the pair.
struct Ray {
    /// `s` in doubles, largest component 1.
    f: [f64; 3],
    /// `s` with rigorous error bounds (the filter before the exact sign).
    approx: [Approx; 3],
    gi: usize,
    gj: usize,
    neg: bool,
    exact: Option<[Dyadic; 3]>,
}

impl Ray {
    fn exact(&mut self, t: &Table) -> &[Dyadic; 3] {
        let (gi, gj, neg) = (self.gi, self.gj, self.neg);
        self.exact.get_or_insert_with(|| {
            let c = cross3(&t.corners[gi].exact, &t.corners[gj].exact);
            if neg {
                [c[0].neg(), c[1].neg(), c[2].neg()]
            } else {
                c
            }
        })
    }
}

/// A contiguous arc of force directions: angles `start .. start + width` (radians).
#[derive(Clone, Copy, Debug)]
struct Arc {
    start: f64,
    width: f64,
}

/// Features sharing their cone directions: parallel edges with the same inward normal,
/// or concave vertices whose incident edges are pairwise so.
struct Class {
    arc: Arc,
    /// Unit cone directions shared by the members (2 for edges, 4 for vertices).
    dirs: Vec<[f64; 2]>,
    groups: Vec<Group>,
}

/// Members of a class that are translates of one another along one line (equal edge
/// vectors, collinear start points; or collinear vertices), in order along the line.
/// The torque coordinate `p x u` of their corners along a cone direction `u` is affine
/// in the position, so the members whose corners fall below (or above) a threshold are a
/// prefix or a suffix of the order: a binary search.
struct Group {
    members: Vec<u32>,
    /// Per direction, in member order: min and max over the member's points of `p x u`.
    kmin: Vec<Vec<f64>>,
    kmax: Vec<Vec<f64>>,
    /// Per direction: the keys increase (`Some(true)`) or decrease along the order, or
    /// `None` when they barely change (then the group is never cut along it).
    mono: Vec<Option<bool>>,
    /// When the part has few groups: bit masks (one bit per feature, `words` words
    /// each) of the first `j` members, `j = 0..=len`, so that a run of members becomes
    /// a mask in a few word operations.
    prefix: Vec<u64>,
}

/// Exactly: is `b1 - a1 == b2 - a2`?
fn same_vector(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2]) -> bool {
    fn eval<R: Ring>(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2], c: usize) -> R {
        R::from_f64(b1[c]).sub(&R::from_f64(a1[c])).sub(&R::from_f64(b2[c])).add(&R::from_f64(a2[c]))
    }
    (0..2).all(|c| match eval::<Approx>(a1, b1, a2, b2, c).sign() {
        Some(s) => s.is_zero(),
        None => eval::<Dyadic>(a1, b1, a2, b2, c).sign().is_zero(),
    })
}

impl Group {
    /// Splits the members of a class (feature ids; their points are corners 0 and 2 for
    /// an edge, corner 0 for a vertex) into translate groups.
    fn build(members: &[usize], is_edge: bool, corners: &[Corner], dirs: &[[f64; 2]]) -> Vec<Group> {
        let pts = |k: usize| -> ([f64; 2], [f64; 2]) {
            let a = corners[k * PER].point;
            (a, if is_edge { corners[k * PER + 2].point } else { a })
        };
        // (first member, second member if any, members). First the edges on one line
        // (their order along it is the order of their torque keys), then, among the
        // rest, translates along a common line (equal edge vectors, collinear starts) and
        // collinear vertices.
        let mut raw: Vec<(usize, Option<usize>, Vec<usize>)> = Vec::new();
        let mut rest: Vec<usize> = Vec::new();
        if is_edge {
            let mut lines: Vec<Vec<usize>> = Vec::new();
            for &k in members {
                let (a, _) = pts(k);
                match lines.iter_mut().rev().take(8).find(|l| {
                    let (a0, b0) = pts(l[0]);
                    crate::kernel::orient2d(a0, b0, a).is_zero()
                }) {
                    Some(l) => l.push(k),
                    None => lines.push(vec![k]),
                }
            }
            for l in lines {
                if l.len() == 1 {
                    rest.push(l[0]);
                } else {
                    raw.push((l[0], Some(l[1]), l));
                }
            }
        } else {
            rest.extend_from_slice(members);
        }
        let lines_end = raw.len();
        for &k in &rest {
            let (a, b) = pts(k);
            let found = raw[lines_end..].iter_mut().rev().take(8).find(|(f, second, _)| {
                let (a0, b0) = pts(*f);
                (!is_edge || same_vector(a0, b0, a, b))
                    && match second {
                        None => true,
                        Some(s1) => crate::kernel::orient2d(a0, pts(*s1).0, a).is_zero(),
                    }
            });
            match found {
                Some((_, second, ms)) => {
                    if second.is_none() {
                        *second = Some(k);
                    }
                    ms.push(k);
                }
                None => raw.push((k, None, vec![k])),
            }
        }
        raw.into_iter()
            .map(|(first, second, mut ms)| {
                let a0 = pts(first).0;
                let w = match second {
                    Some(s1) => {
                        let a1 = pts(s1).0;
                        [a1[0] - a0[0], a1[1] - a0[1]]
                    }
                    None => [1.0, 0.0],
                };
                let pos = |k: usize| {
                    let a = pts(k).0;
                    (a[0] - a0[0]) * w[0] + (a[1] - a0[1]) * w[1]
                };
                ms.sort_by(|&x, &y| pos(x).total_cmp(&pos(y)).then(x.cmp(&y)));
                let wn = w[0].hypot(w[1]);
                let mut kmin = Vec::with_capacity(dirs.len());
                let mut kmax = Vec::with_capacity(dirs.len());
                let mut mono = Vec::with_capacity(dirs.len());
                for u in dirs {
                    let key = |p: [f64; 2]| p[0] * u[1] - p[1] * u[0];
                    kmin.push(ms.iter().map(|&k| key(pts(k).0).min(key(pts(k).1))).collect());
                    kmax.push(ms.iter().map(|&k| key(pts(k).0).max(key(pts(k).1))).collect());
                    let slope = w[0] * u[1] - w[1] * u[0];
                    mono.push(if ms.len() == 1 || slope.abs() > 1e-6 * wn {
                        Some(slope > 0.0 || ms.len() == 1)
                    } else {
                        None
                    });
                }
                Group { members: ms.into_iter().map(|k| k as u32).collect(), kmin, kmax, mono, prefix: Vec::new() }
            })
            .collect()
    }

    /// The members that might break the ray `s` along direction `d`, as a prefix length
    /// and a suffix length of the order (`None`: all of them).
    fn cut(&self, d: usize, s: [f64; 3], base: f64, slack: f64) -> Option<(usize, usize)> {
        let m = self.members.len();
        let inc = self.mono[d]?;
        if s[2] == 0.0 {
            return if base <= slack { None } else { Some((0, 0)) };
        }
        let thr = (slack - base) / s[2];
        Some(if s[2] > 0.0 {
            // Members with a corner key below thr.
            let k = &self.kmin[d];
            if inc {
                (k.partition_point(|&x| x < thr), 0)
            } else {
                (0, m - k.partition_point(|&x| x >= thr))
            }
        } else {
            // Members with a corner key above thr.
            let k = &self.kmax[d];
            if inc {
                (0, m - k.partition_point(|&x| x <= thr))
            } else {
                (k.partition_point(|&x| x > thr), 0)
            }
        })
    }
}

/// The corner wrenches, arcs and classes of a part for one `mu > 0`.
struct Table {
    features: Vec<Feature>,
    corners: Vec<Corner>,
    arcs: Vec<Arc>,
    classes: Vec<Class>,
    /// Bound on |p| over the part (torques of unit forces).
    radius: f64,
    /// The part's size (bounding-box diagonal), the length unit of the witnesses.
    size: f64,
    /// Groups carry prefix masks ([`Table::build_masks`]).
    masks: bool,
}

const PER: usize = 4;

fn angle(v: [f64; 2]) -> f64 {
    v[1].atan2(v[0])
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r >= t {
        0.0
    } else {
        r
    }
}

/// Exactly: do `b1 - a1` and `b2 - a2` point the same way?
fn same_direction(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2]) -> bool {
    fn eval<R: Ring>(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2]) -> (R, R) {
        let d = |a: [f64; 2], b: [f64; 2]| {
            (R::from_f64(b[0]).sub(&R::from_f64(a[0])), R::from_f64(b[1]).sub(&R::from_f64(a[1])))
        };
        let (ux, uy) = d(a1, b1);
        let (vx, vy) = d(a2, b2);
        (det2(&ux, &uy, &vx, &vy), ux.mul(&vx).add(&uy.mul(&vy)))
    }
    let (c, d) = eval::<Approx>(a1, b1, a2, b2);
    let (c, d) = match (c.sign(), d.sign()) {
        (Some(c), Some(d)) => (c, d),
        _ => {
            let (c, d) = eval::<Dyadic>(a1, b1, a2, b2);
            (c.sign(), d.sign())
        }
    };
    c.is_zero() && d == Sign::Positive
}

impl Table {
    fn new(part: &Polygon, mu: &ExactParam) -> Table {
        let n = part.len();
        let sigma = part.sigma();
        let bb = part.bbox();
        let centre = [0.5 * (bb[0] + bb[2]), 0.5 * (bb[1] + bb[3])];
        let radius = bb.iter().fold(0.0f64, |r, x| r.max(x.abs())) * std::f64::consts::SQRT_2;
        let mut features: Vec<Feature> = (0..n).map(Feature::Edge).collect();
        features.extend(part.concave_vertices().into_iter().map(Feature::Vertex));
        let corner = |a: [f64; 2], b: [f64; 2], p: [f64; 2], s: f64| {
            let source = GeneratorSource {
                a,
                b,
                sigma,
                point: PointOfApplication::At(p),
                friction: Some((mu.clone(), s)),
                finger: 0,
            };
            let approx = source.eval::<Approx>();
            let exact = source.eval::<Dyadic>();
            let l = source.about(centre).eval::<Approx>();
            let (fx, fy) = (approx[0].v, approx[1].v);
            let norm = fx.hypot(fy);
            let unit = [fx / norm, fy / norm];
            let wf = [unit[0], unit[1], p[0] * unit[1] - p[1] * unit[0]];
            Corner { approx, exact, local: [l[0].v, l[1].v, l[2].v], unit, point: p, wf }
        };
        let mut corners = Vec::with_capacity(features.len() * PER);
        for f in &features {
            match *f {
                Feature::Edge(e) => {
                    let (a, b) = part.edge(e);
                    for p in [a, b] {
                        corners.push(corner(a, b, p, 1.0));
                        corners.push(corner(a, b, p, -1.0));
                    }
                }
                Feature::Vertex(v) => {
                    let p = part.vertex(v);
                    for e in [(v + n - 1) % n, v] {
                        let (a, b) = part.edge(e);
                        corners.push(corner(a, b, p, 1.0));
                        corners.push(corner(a, b, p, -1.0));
                    }
                }
            }
        }
        // Arcs: directions relative to the feature's middle direction.
        let arcs: Vec<Arc> = (0..features.len())
            .map(|k| {
                let c = &corners[k * PER..k * PER + PER];
                let (mx, my) = c.iter().fold((0.0, 0.0), |(x, y), g| (x + g.unit[0], y + g.unit[1]));
                let mid = angle([mx, my]);
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for g in c {
                    let mut r = angle(g.unit) - mid;
                    while r > std::f64::consts::PI {
                        r -= std::f64::consts::TAU;
                    }
                    while r < -std::f64::consts::PI {
                        r += std::f64::consts::TAU;
                    }
                    lo = lo.min(r);
                    hi = hi.max(r);
                }
                Arc { start: wrap(mid + lo), width: hi - lo }
            })
            .collect();
        let classes = Self::classes(part, &features, &corners, &arcs);
        let size = part.diameter_bound();
        let mut t = Table { features, corners, arcs, classes, radius, size, masks: false };
        t.build_masks();
        t
    }

    /// Groups features whose cone directions are exactly parallel (and same-sensed).
    fn classes(part: &Polygon, features: &[Feature], corners: &[Corner], arcs: &[Arc]) -> Vec<Class> {
        let n = part.len();
        // The edges whose direction decides a feature's cone directions.
        let dir_edges = |f: Feature| -> Vec<usize> {
            match f {
                Feature::Edge(e) => vec![e],
                Feature::Vertex(v) => vec![(v + n - 1) % n, v],
            }
        };
        let mut order: Vec<usize> = (0..features.len()).collect();
        let key = |k: usize| {
            let is_v = matches!(features[k], Feature::Vertex(_));
            (is_v, corners[k * PER].unit, corners[k * PER + PER - 1].unit)
        };
        order.sort_by(|&i, &j| {
            let (vi, ai, bi) = key(i);
            let (vj, aj, bj) = key(j);
            vi.cmp(&vj).then(angle(ai).total_cmp(&angle(aj))).then(angle(bi).total_cmp(&angle(bj))).then(i.cmp(&j))
        });
        let same = |i: usize, j: usize| -> bool {
            let (ei, ej) = (dir_edges(features[i]), dir_edges(features[j]));
            ei.len() == ej.len()
                && ei.iter().zip(&ej).all(|(&x, &y)| {
                    let (a1, b1) = part.edge(x);
                    let (a2, b2) = part.edge(y);
                    same_direction(a1, b1, a2, b2)
                })
        };
        // Float keys may interleave exactly parallel groups; group by exact tests
        // against the representatives of nearby groups.
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut start_of_run = 0usize;
        for (pos, &k) in order.iter().enumerate() {
            let mut placed = false;
            // Candidate groups: those opened within the current run of float-equal keys.
            let from = start_of_run.min(groups.len());
            for g in groups[from..].iter_mut() {
                if same(g[0], k) {
                    g.push(k);
                    placed = true;
                    break;
                }
            }
            if !placed {
                let close = pos > 0 && {
                    let (vi, ai, bi) = key(order[pos - 1]);
                    let (vk, ak, bk) = key(k);
                    vi == vk && (angle(ai) - angle(ak)).abs() < 1e-9 && (angle(bi) - angle(bk)).abs() < 1e-9
                };
                if !close {
                    start_of_run = groups.len();
                }
                groups.push(vec![k]);
            }
        }
        groups
            .into_iter()
            .map(|members| {
                let first = members[0];
                let nd = if matches!(features[first], Feature::Edge(_)) { 2 } else { 4 };
                let dirs: Vec<[f64; 2]> = (0..nd).map(|d| corners[first * PER + d].unit).collect();
                let groups = Group::build(&members, nd == 2, corners, &dirs);
                // The widest member arc (vertex arcs differ with their edges' lengths
                // only by rounding).
                let arc =
                    members.iter().map(|&k| arcs[k]).fold(arcs[first], |a, b| if b.width > a.width { b } else { a });
                let arc = Arc { start: wrap(arc.start - ANGLE_MARGIN), width: arc.width + 2.0 * ANGLE_MARGIN };
                Class { arc, dirs, groups }
            })
            .collect()
    }

    fn len(&self) -> usize {
        self.features.len()
    }
}

/// A selection of corners (the generators of a candidate multiset).
struct Sel<'t> {
    t: &'t Table,
    idx: [u32; 12],
    len: usize,
}

impl<'t> Sel<'t> {
    fn of(t: &'t Table, feats: &[u32]) -> Sel<'t> {
        let mut idx = [0u32; 12];
        let mut len = 0;
        for &f in feats {
            for c in 0..PER {
                idx[len] = f * PER as u32 + c as u32;
                len += 1;
            }
        }
        Sel { t, idx, len }
    }
    fn corner(&self, i: usize) -> &Corner {
        &self.t.corners[self.idx[i] as usize]
    }
}

impl SpanPredicates for Sel<'_> {
    fn len(&self) -> usize {
        self.len
    }
    fn orient(&self, i: usize, j: usize, k: usize) -> Sign {
        let (a, b, c) = (self.corner(i), self.corner(j), self.corner(k));
        if a.point == b.point && b.point == c.point {
            // Forces through one point span a plane of wrenches: an exact zero that no
            // filter can certify on inexact data.
            return Sign::Zero;
        }
        if let Some(s) = det3_static(&a.approx, &b.approx, &c.approx) {
            return s;
        }
        if let Some(s) = det3(&a.approx, &b.approx, &c.approx).sign() {
            return s;
        }
        det3(&a.exact, &b.exact, &c.exact).sign()
    }
    fn parallel(&self, i: usize, j: usize) -> bool {
        let (a, b) = (self.corner(i), self.corner(j));
        if cross_nonzero_static(&a.approx, &b.approx) {
            return false;
        }
        let c = cross3(&a.approx, &b.approx);
        if c.iter().any(|x| matches!(x.sign(), Some(Sign::Positive | Sign::Negative))) {
            return false;
        }
        if c.iter().all(|x| x.sign() == Some(Sign::Zero)) {
            return true;
        }
        cross3(&a.exact, &b.exact).iter().all(|x| x.sign().is_zero())
    }
}

/// Largest uncovered gap of a few arcs: `(start, length)`; length 0 when covered.
fn max_gap(arcs: &[Arc]) -> (f64, f64) {
    let tau = std::f64::consts::TAU;
    if arcs.iter().any(|a| a.width >= tau) {
        return (0.0, 0.0);
    }
    // Pieces within [0, tau): an arc past tau wraps to the start.
    let mut v: Vec<(f64, f64)> = Vec::with_capacity(2 * arcs.len());
    for a in arcs {
        let end = a.start + a.width;
        if end > tau {
            v.push((a.start, tau));
            v.push((0.0, end - tau));
        } else {
            v.push((a.start, end));
        }
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = (0.0, 0.0);
    let mut end = v[0].1;
    for &(s, e) in &v[1..] {
        if s > end && s - end > best.1 {
            best = (end, s - end);
        }
        end = end.max(e);
    }
    let wrap_gap = v[0].0 + tau - end;
    if wrap_gap > best.1 {
        best = (wrap(end), wrap_gap);
    }
    best
}

/// Can an arc `z` split the gap `(gs, len)` (`len` over a half-turn) into pieces each
/// shorter than a half-turn (up to the margin)?
fn arc_splits_gap(z: Arc, gs: f64, len: f64) -> bool {
    let pi = std::f64::consts::PI;
    let tau = std::f64::consts::TAU;
    let a = wrap(z.start - gs);
    // Covered pieces of (0, len), as intervals.
    let mut cov: [(f64, f64); 2] = [(0.0, 0.0); 2];
    let mut k = 0;
    if a < len {
        cov[k] = (a, (a + z.width).min(len));
        k += 1;
    }
    if a + z.width > tau {
        cov[k] = (0.0, (a + z.width - tau).min(len));
        k += 1;
    }
    if k == 0 {
        return len < pi + ANGLE_MARGIN;
    }
    let cov = &mut cov[..k];
    cov.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut largest: f64 = 0.0;
    let mut at = 0.0;
    for &(s, e) in cov.iter() {
        largest = largest.max(s - at);
        at = at.max(e);
    }
    largest = largest.max(len - at);
    largest < pi + ANGLE_MARGIN
}

/// Symmetric set of closing pairs: a bit matrix for up to 20,000 features, else a hash.
struct PairSet {
    /// Words per row of the bit matrix (0 when the hash is used).
    stride: usize,
    bits: Vec<u64>,
    hash: HashSet<u64>,
}

impl PairSet {
    fn new(n: usize) -> PairSet {
        if n <= 20_000 {
            let stride = n.div_ceil(64);
            PairSet { stride, bits: vec![0u64; stride * n], hash: HashSet::new() }
        } else {
            PairSet { stride: 0, bits: Vec::new(), hash: HashSet::new() }
        }
    }
    fn insert(&mut self, i: usize, j: usize) {
        if self.bits.is_empty() {
            self.hash.insert(((i.min(j) as u64) << 32) | i.max(j) as u64);
        } else {
            for (x, y) in [(i, j), (j, i)] {
                self.bits[x * self.stride + y / 64] |= 1 << (y % 64);
            }
        }
    }
    fn get(&self, i: usize, j: usize) -> bool {
        if self.bits.is_empty() {
            self.hash.contains(&(((i.min(j) as u64) << 32) | i.max(j) as u64))
        } else {
            self.bits[i * self.stride + j / 64] >> (j % 64) & 1 == 1
        }
    }
    /// Row `i` of the bit matrix (features closing with i), if the matrix is kept.
    fn row(&self, i: usize) -> Option<&[u64]> {
        if self.bits.is_empty() {
            None
        } else {
            Some(&self.bits[i * self.stride..(i + 1) * self.stride])
        }
    }
}

/// One found combination (features as table indices, ascending; a doubled edge twice).
#[derive(Clone, Copy, Debug)]
struct Hit {
    f: [u32; 3],
    len: u8,
    redundant: bool,
}

/// Per-thread scratch of the class selection.
struct Scratch {
    out: Vec<u32>,
    /// One bit per feature (the bit-mask route of [`triples_of_pair`]).
    mask: Vec<u64>,
}

impl Table {
    /// Features `z` (in any order) that might break every ray of a pair (a corner with
    /// `s . g < 0` for each ray `s`), among the classes that can close the angular gap:
    /// in each translate group, each ray keeps a prefix and a suffix of the order, and
    /// the survivors are what no ray cuts out. Thresholds carry a wide margin, so every
    /// feature that breaks all rays is kept; the exact test of each ray follows.
    fn select(&self, rays: &[Ray], gap: (f64, f64), sc: &mut Scratch) {
        sc.out.clear();
        let out = &mut sc.out;
        self.runs(rays, gap, |g, lo, hi| out.extend_from_slice(&g.members[lo..hi]));
    }

    /// The survivors of [`Table::select`] as runs `lo..hi` of each group's order.
    fn runs<'s>(&'s self, rays: &[Ray], gap: (f64, f64), mut run: impl FnMut(&'s Group, usize, usize)) {
        let pi = std::f64::consts::PI;
        let mut holes: Vec<(usize, usize)> = Vec::with_capacity(rays.len());
        for cl in &self.classes {
            if gap.1 > pi + ANGLE_MARGIN && !arc_splits_gap(cl.arc, gap.0, gap.1) {
                continue;
            }
            for g in &cl.groups {
                let m = g.members.len();
                holes.clear();
                for r in rays {
                    let s = r.f;
                    let slack = TORQUE_MARGIN * (1.0 + self.radius) * (s[0].abs() + s[1].abs() + s[2].abs());
                    let (mut p, mut q, mut all) = (0usize, 0usize, false);
                    for (d, u) in cl.dirs.iter().enumerate() {
                        match g.cut(d, s, s[0] * u[0] + s[1] * u[1], slack) {
                            None => {
                                all = true;
                                break;
                            }
                            Some((a, b)) => {
                                p = p.max(a);
                                q = q.max(b);
                            }
                        }
                    }
                    if !all && p + q < m {
                        holes.push((p, m - q));
                    }
                }
                holes.sort_unstable();
                let mut at = 0usize;
                for &(h0, h1) in holes.iter().chain(std::iter::once(&(m, m))) {
                    if h0 > at {
                        run(g, at, h0);
                    }
                    at = at.max(h1);
                }
            }
        }
    }

    /// Builds the groups' prefix masks when they are few (the bit-mask route).
    fn build_masks(&mut self) {
        let groups: usize = self.classes.iter().map(|c| c.groups.len()).sum();
        let words = self.len().div_ceil(64);
        let total: usize = self.classes.iter().flat_map(|c| &c.groups).map(|g| (g.members.len() + 1) * words).sum();
        if groups > 64 || total > (1 << 23) {
            return;
        }
        for cl in &mut self.classes {
            for g in &mut cl.groups {
                let mut p = vec![0u64; (g.members.len() + 1) * words];
                for (j, &z) in g.members.iter().enumerate() {
                    let (prev, next) = p.split_at_mut((j + 1) * words);
                    next[..words].copy_from_slice(&prev[j * words..]);
                    next[z as usize / 64] |= 1 << (z % 64);
                }
                g.prefix = p;
            }
        }
        self.masks = true;
    }
}

/// Does the multiset (distinct table features) admit force closure? Exact.
fn closes(t: &Table, feats: &[u32]) -> Result<(), Option<Separator>> {
    separating_pair(&Sel::of(t, feats))
}

/// Positive weights (doubles) balancing the corners of `feats`, or `None`: the
/// analytic centre of the balancing weights, so that no corner is starved and the
/// placements come out well inside the force-closure region.
fn float_weights(t: &Table, feats: &[u32]) -> Option<Vec<f64>> {
    // Torque in units of the part's size (a linear change of wrench coordinates keeps
    // every balance), each corner scaled to unit length.
    let size = t.size;
    let g: Vec<[f64; 3]> = feats
        .iter()
        .flat_map(|&f| (0..PER).map(move |c| f as usize * PER + c))
        .map(|i| {
            let w = t.corners[i].local;
            [w[0], w[1], w[2] / size]
        })
        .collect();
    let k = g.len();
    let scale: Vec<f64> = g.iter().map(|w| (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()).collect();
    let g: Vec<[f64; 3]> = g.iter().zip(&scale).map(|(w, s)| [w[0] / s, w[1] / s, w[2] / s]).collect();
    let mut lam = vec![1.0 / k as f64; k];
    if !centre(&g, &mut lam) {
        lam = triple_start(&g)?;
        let total: f64 = lam.iter().sum();
        lam.iter_mut().for_each(|l| *l /= total);
        if !centre(&g, &mut lam) {
            return None;
        }
    }
    Some(lam.iter().zip(&scale).map(|(l, s)| l / s).collect())
}

/// Positive balancing weights from one decomposition per corner: `-g` as a
/// nonnegative combination of three corners (the fallback start of [`centre`]).
fn triple_start(g: &[[f64; 3]]) -> Option<Vec<f64>> {
    let k = g.len();
    let det = |a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]| {
        a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
    };
    let mut lam = vec![0.0; k];
    for q in 0..k {
        let neg = [-g[q][0], -g[q][1], -g[q][2]];
        let mut best: Option<(f64, [usize; 3], [f64; 3])> = None;
        for a in 0..k {
            for b in a + 1..k {
                for c in b + 1..k {
                    let d = det(&g[a], &g[b], &g[c]);
                    if d.abs() < 1e-12 {
                        continue;
                    }
                    let x = [det(&neg, &g[b], &g[c]) / d, det(&g[a], &neg, &g[c]) / d, det(&g[a], &g[b], &neg) / d];
                    if x[0].min(x[1]).min(x[2]) >= 0.0 && best.is_none_or(|b| d.abs() > b.0) {
                        best = Some((d.abs(), [a, b, c], x));
                    }
                }
            }
        }
        let (_, tri, x) = best?;
        lam[q] += 1.0;
        for l in 0..3 {
            lam[tri[l]] += x[l];
        }
    }
    Some(lam)
}

/// Newton's method (with an infeasible start) for the analytic centre of
/// `{l > 0 : sum l_i g_i = 0, sum l_i = 1}`, the maximiser of `sum log l_i`. Returns
/// whether it converged to positive weights that balance to rounding.
fn centre(g: &[[f64; 3]], lam: &mut [f64]) -> bool {
    let k = g.len();
    let residual = |lam: &[f64]| {
        let mut r = [0.0f64, 0.0, 0.0, -1.0];
        for i in 0..k {
            for c in 0..3 {
                r[c] += lam[i] * g[i][c];
            }
            r[3] += lam[i];
        }
        r
    };
    let balanced = |lam: &[f64]| residual(lam).iter().all(|x| x.abs() < 1e-12) && lam.iter().all(|&l| l > 0.0);
    for _ in 0..60 {
        let r = residual(lam);
        let mut m = [[0.0f64; 5]; 4];
        for i in 0..k {
            let b = [g[i][0], g[i][1], g[i][2], 1.0];
            let d2 = lam[i] * lam[i];
            for row in 0..4 {
                for col in 0..4 {
                    m[row][col] += d2 * b[row] * b[col];
                }
            }
        }
        // M y = 2 B l - b = B l + r, with r = B l - b.
        for row in 0..4 {
            let bl = if row == 3 { r[3] + 1.0 } else { r[row] };
            m[row][4] = bl + r[row];
        }
        for col in 0..4 {
            let piv = (col..4).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs())).unwrap();
            m.swap(col, piv);
            if m[col][col].abs() < 1e-300 {
                return false;
            }
            for row in 0..4 {
                if row != col {
                    let f = m[row][col] / m[col][col];
                    for c in col..5 {
                        m[row][c] -= f * m[col][c];
                    }
                }
            }
        }
        let y: [f64; 4] = std::array::from_fn(|row| m[row][4] / m[row][row]);
        let mut step = 1.0f64;
        let mut change = 0.0f64;
        // At most 12 corners (three features of four): no allocation per step.
        let mut delta = [0.0f64; 3 * PER];
        for i in 0..k {
            let by = g[i][0] * y[0] + g[i][1] * y[1] + g[i][2] * y[2] + y[3];
            let d = lam[i] - lam[i] * lam[i] * by;
            if d < 0.0 {
                step = step.min(0.9 * lam[i] / -d);
            }
            change = change.max((d / lam[i]).abs());
            delta[i] = d;
        }
        if !step.is_finite() || step <= 0.0 {
            return false;
        }
        for i in 0..k {
            lam[i] += step * delta[i];
        }
        if change < 1e-7 && balanced(lam) {
            return true;
        }
    }
    balanced(lam)
}

/// Exact positive weights balancing the corners of `feats` (which positively span).
fn exact_weights(t: &Table, feats: &[u32]) -> Option<Vec<Dyadic>> {
    let g: Vec<&[Dyadic; 3]> =
        feats.iter().flat_map(|&f| (0..PER).map(move |c| f as usize * PER + c)).map(|i| &t.corners[i].exact).collect();
    let k = g.len();
    let mut lam = vec![Dyadic::zero(); k];
    for q in 0..k {
        let neg = [g[q][0].neg(), g[q][1].neg(), g[q][2].neg()];
        let mut found = false;
        'search: for a in 0..k {
            for b in a + 1..k {
                for c in b + 1..k {
                    let d = det3(g[a], g[b], g[c]);
                    let sd = d.sign();
                    if sd.is_zero() {
                        continue;
                    }
                    let x = [det3(&neg, g[b], g[c]), det3(g[a], &neg, g[c]), det3(g[a], g[b], &neg)];
                    if x.iter().all(|v| v.sign().is_zero() || v.sign() == sd) {
                        let flip = sd == Sign::Negative;
                        lam[q] = lam[q].add(&d.abs());
                        for (l, v) in [a, b, c].into_iter().zip(x) {
                            lam[l] = lam[l].add(&if flip { v.neg() } else { v });
                        }
                        found = true;
                        break 'search;
                    }
                }
            }
        }
        if !found {
            return None;
        }
    }
    Some(lam)
}

/// The exact rational `num / den` of two positive dyadics.
fn ratio(num: &Dyadic, den: &Dyadic) -> Option<ExactParam> {
    let (m1, e1) = num.parts();
    let (m2, e2) = den.parts();
    let (p, q): (BigInt, BigInt) =
        if e1 >= e2 { (m1 << ((e1 - e2) as usize), m2.clone()) } else { (m1.clone(), m2 << ((e2 - e1) as usize)) };
    ExactParam::from_ratio(p, q).ok()
}

/// Fingers from corner weights: an edge finger's `t` is its far endpoint's share.
fn fingers_from<W>(
    t: &Table,
    feats: &[u32],
    lam: &[W],
    share: impl Fn(&W, &W, &W, &W) -> Option<ExactParam>,
) -> Option<Vec<Finger>> {
    let mut out = Vec::with_capacity(feats.len());
    for (i, &f) in feats.iter().enumerate() {
        let w = &lam[i * PER..i * PER + PER];
        out.push(match t.features[f as usize] {
            Feature::Edge(e) => {
                let tt = share(&w[0], &w[1], &w[2], &w[3])?;
                if tt.cmp_int(0) != std::cmp::Ordering::Greater || tt.cmp_int(1) != std::cmp::Ordering::Less {
                    return None;
                }
                Finger::Edge { edge: e, t: tt }
            }
            Feature::Vertex(v) => Finger::vertex(v),
        });
    }
    Some(out)
}

fn placement_closes(part: &Polygon, fingers: &[Finger], mu: &ExactParam) -> bool {
    let ws = WrenchSet::new(part, fingers, Some(mu));
    crate::closure::positive_span::spans(&ws)
}

/// A force-closure placement of distinct features that admit one (checked exactly).
fn witness(part: &Polygon, t: &Table, mu: &ExactParam, feats: &[u32]) -> Vec<Finger> {
    if let Some(lam) = float_weights(t, feats) {
        let share = |a: &f64, b: &f64, c: &f64, d: &f64| ExactParam::from_f64((c + d) / (a + b + c + d)).ok();
        if let Some(f) = fingers_from(t, feats, &lam, share) {
            if placement_closes(part, &f, mu) {
                return f;
            }
        }
    }
    let lam = exact_weights(t, feats).expect("corners that positively span have a positive balance");
    let share = |a: &Dyadic, b: &Dyadic, c: &Dyadic, d: &Dyadic| ratio(&c.add(d), &a.add(b).add(c).add(d));
    let f = fingers_from(t, feats, &lam, share).expect("exact weights give interior placements");
    debug_assert!(placement_closes(part, &f, mu));
    f
}

/// A placement for a redundant multiset: the closing sub-multiset's witness, and the
/// other fingers anywhere (more fingers never lose force closure).
fn padded(sub: Vec<Finger>, extra: Feature) -> Vec<Finger> {
    let mut f = sub;
    let placed = match extra {
        Feature::Edge(e) => {
            // A second finger on an edge already used goes half-way to its first.
            let t = f
                .iter()
                .find_map(|g| match g {
                    Finger::Edge { edge, t } if *edge == e => Some(t.value() / 2.0),
                    _ => None,
                })
                .unwrap_or(0.5);
            Finger::edge(e, t)
        }
        Feature::Vertex(v) => Finger::vertex(v),
    };
    f.push(placed);
    f
}

fn sort_fingers(mut f: Vec<Finger>) -> Vec<Finger> {
    f.sort_by(|a, b| {
        a.feature().cmp(&b.feature()).then_with(|| match (a, b) {
            (Finger::Edge { t: x, .. }, Finger::Edge { t: y, .. }) => x.value().total_cmp(&y.value()),
            _ => std::cmp::Ordering::Equal,
        })
    });
    f
}

/// Emission of one hit as a grasp.
fn grasp(part: &Polygon, t: &Table, mu: &ExactParam, pairs: &PairSet, h: &Hit, witnesses: bool) -> FormGrasp {
    let feats = &h.f[..h.len as usize];
    let features: Vec<Feature> = feats.iter().map(|&f| t.features[f as usize]).collect();
    let witness = if !witnesses {
        Vec::new()
    } else if !h.redundant {
        sort_fingers(self::witness(part, t, mu, feats))
    } else {
        // A closing pair inside, and the third finger.
        let (p, extra) = if feats[0] == feats[1] {
            ([feats[0], feats[2]], feats[1])
        } else if feats[1] == feats[2] || pairs.get(feats[0] as usize, feats[1] as usize) {
            ([feats[0], feats[1]], feats[2])
        } else if pairs.get(feats[0] as usize, feats[2] as usize) {
            ([feats[0], feats[2]], feats[1])
        } else {
            ([feats[1], feats[2]], feats[0])
        };
        sort_fingers(padded(self::witness(part, t, mu, &p), t.features[extra as usize]))
    };
    FormGrasp { features, redundant: h.redundant, witness, meet: None, region: None }
}

/// Every extreme separating ray of a pair that does not close (its exact positive-span
/// scan, run to the end instead of stopping at the first separator).
fn pair_rays(t: &Table, a: u32, b: u32) -> (Vec<Ray>, bool) {
    let sel = Sel::of(t, &[a, b]);
    let m = sel.len;
    let mut rays = Vec::new();
    let mut complete = true;
    for i in 0..m {
        for j in i + 1..m {
            if sel.parallel(i, j) {
                continue;
            }
            let (pos, neg) = sides(&sel, i, j);
            if pos && neg {
                continue;
            }
            let (gi, gj) = (sel.idx[i] as usize, sel.idx[j] as usize);
            let c = cross3(&t.corners[gi].approx, &t.corners[gj].approx);
            let mx = c.iter().fold(0.0f64, |x, y| x.max(y.v.abs()));
            let err = c.iter().fold(0.0f64, |x, y| x.max(y.e));
            let approx = if neg { [c[0].neg(), c[1].neg(), c[2].neg()] } else { c };
            let mut ray = Ray { f: [0.0; 3], approx, gi, gj, neg, exact: None };
            let sgn = if neg { -1.0 } else { 1.0 };
            let v = if mx.is_finite() && err <= 1e-12 * mx {
                [sgn * c[0].v, sgn * c[1].v, sgn * c[2].v]
            } else {
                // Cancellation: the doubles of the exact ray (its sign already applied).
                let e = ray.exact(t);
                [e[0].to_f64(), e[1].to_f64(), e[2].to_f64()]
            };
            let mx = v.iter().fold(0.0f64, |x, y| x.max(y.abs()));
            if !(mx.is_finite() && mx > 0.0) {
                complete = false; // no usable double: skipping a filter is safe
                continue;
            }
            ray.f = [v[0] / mx, v[1] / mx, v[2] / mx];
            rays.push(ray);
        }
    }
    let complete = complete && !rays.is_empty();
    (rays, complete)
}

/// The exact positive-span test of the corners of `(a, b, c)` when `c` is known to
/// break every extreme ray of the pair `(a, b)`: then no pair of corners of `a` and `b`
/// can separate (each either has corners of the pair on both sides or is a ray, which
/// `c` breaks), so only the pairs with a corner of `c` are scanned (38 of 66).
fn closes_after_rays(t: &Table, a: u32, b: u32, c: u32) -> bool {
    let sel = Sel::of(t, &[a, b, c]);
    let m = sel.len;
    for j in 2 * PER..m {
        for i in 0..j {
            if sel.parallel(i, j) {
                continue;
            }
            let (pos, neg) = sides(&sel, i, j);
            if !(pos && neg) {
                return false;
            }
        }
    }
    true
}

/// Does some corner of feature `z` break the ray (`s . g < 0`, exactly)? Doubles with a
/// wide margin first, the exact sign only inside the margin.
fn breaks(t: &Table, ray: &mut Ray, z: u32) -> bool {
    let f = ray.f;
    let slack = TORQUE_MARGIN * (1.0 + t.radius) * (f[0].abs() + f[1].abs() + f[2].abs());
    let mut unsure = false;
    for c in 0..PER {
        let w = &t.corners[z as usize * PER + c].wf;
        let v = f[0] * w[0] + f[1] * w[1] + f[2] * w[2];
        if v < -slack {
            return true;
        }
        unsure |= v <= slack;
    }
    if !unsure {
        return false;
    }
    for c in 0..PER {
        let g = &t.corners[z as usize * PER + c];
        let sign = match crate::kernel::dot3(&ray.approx, &g.approx).sign() {
            Some(s) => s,
            None => crate::kernel::dot3(ray.exact(t), &g.exact).sign(),
        };
        if sign == Sign::Negative {
            return true;
        }
    }
    false
}

/// The candidate triples `(a, b, c)`, `c > b`, for the non-closing pair `(a, b)`, in
/// ascending `c`, with their verdicts (minimal admitted, or redundant when
/// `include_redundant`).
fn triples_of_pair(
    t: &Table,
    pairs: &PairSet,
    a: u32,
    b: u32,
    opts: &ForceOptions,
    sc: &mut Scratch,
    out: &mut Vec<Hit>,
) {
    let (au, bu) = (a as usize, b as usize);
    if pairs.get(au, bu) {
        if opts.include_redundant {
            for c in b + 1..t.len() as u32 {
                out.push(Hit { f: [a, b, c], len: 3, redundant: true });
            }
        }
        return;
    }
    let mut cands: Vec<u32> = Vec::new();
    let (mut rays, complete) = pair_rays(t, a, b);
    let gap = max_gap(&[t.arcs[au], t.arcs[bu]]);
    if rays.is_empty() {
        cands.extend(b + 1..t.len() as u32);
    } else if let (true, Some(ra), Some(rb)) = (t.masks, pairs.row(au), pairs.row(bu)) {
        // The bit-mask route: runs of the groups as masks, minus the features that close
        // with a or b (their triples are redundant), from the word of b + 1 on.
        let w0 = (bu + 1) / 64;
        let words = sc.mask.len();
        sc.mask[w0..].iter_mut().for_each(|x| *x = 0);
        let mask = &mut sc.mask;
        t.runs(&rays, gap, |g, lo, hi| {
            let (p0, p1) = (&g.prefix[lo * words..(lo + 1) * words], &g.prefix[hi * words..(hi + 1) * words]);
            for w in w0..words {
                mask[w] |= p1[w] & !p0[w];
            }
        });
        for w in w0..words {
            let mut bits = sc.mask[w] & !(ra[w] | rb[w]);
            while bits != 0 {
                let c = (w * 64 + bits.trailing_zeros() as usize) as u32;
                bits &= bits - 1;
                if c > b && (0..rays.len()).all(|r| breaks(t, &mut rays[r], c)) {
                    cands.push(c);
                }
            }
        }
    } else {
        t.select(&rays, gap, sc);
        for &c in sc.out.iter() {
            if c > b && (0..rays.len()).all(|r| breaks(t, &mut rays[r], c)) {
                cands.push(c);
            }
        }
    }
    cands.sort_unstable();
    let mut redundant_cs: Vec<u32> = Vec::new();
    if opts.include_redundant {
        // Every c closing with a or b (the selection may have cut them: they need not
        // break the pair's separator).
        for c in b + 1..t.len() as u32 {
            if pairs.get(au, c as usize) || pairs.get(bu, c as usize) {
                redundant_cs.push(c);
            }
        }
    }
    let mut ri = 0;
    for &c in &cands {
        while ri < redundant_cs.len() && redundant_cs[ri] < c {
            out.push(Hit { f: [a, b, redundant_cs[ri]], len: 3, redundant: true });
            ri += 1;
        }
        if ri < redundant_cs.len() && redundant_cs[ri] == c {
            out.push(Hit { f: [a, b, c], len: 3, redundant: true });
            ri += 1;
            continue;
        }
        let cu = c as usize;
        if pairs.get(au, cu) || pairs.get(bu, cu) {
            continue;
        }
        let admitted = if complete { closes_after_rays(t, a, b, c) } else { closes(t, &[a, b, c]).is_ok() };
        if admitted {
            out.push(Hit { f: [a, b, c], len: 3, redundant: false });
        }
    }
    for &c in &redundant_cs[ri..] {
        out.push(Hit { f: [a, b, c], len: 3, redundant: true });
    }
}

/// The brute-force baseline: every multiset of three fingers starting with `a` (an edge
/// may carry two), each decided by the exact test, redundancy from the pair table.
fn triples_loop(t: &Table, pairs: &PairSet, a: u32, opts: &ForceOptions) -> Vec<Hit> {
    let mut out = Vec::new();
    let n = t.len() as u32;
    let edge = |x: u32| matches!(t.features[x as usize], Feature::Edge(_));
    let closing = |x: u32, y: u32| x != y && pairs.get(x as usize, y as usize);
    for b in a..n {
        if b == a && !edge(a) {
            continue;
        }
        for c in b..n {
            if c == b && (b == a || !edge(b)) {
                continue;
            }
            if closes(t, &[a, b, c]).is_ok() {
                let redundant = closing(a, b) || closing(a, c) || closing(b, c);
                if opts.include_redundant || !redundant {
                    out.push(Hit { f: [a, b, c], len: 3, redundant });
                }
            }
        }
    }
    out
}

/// All hits whose first feature is `a`, in order: (a, a, c) doubled-edge multisets
/// (redundant), then (a, b, c) by b and c. Only triples.
fn triples_from(t: &Table, pairs: &PairSet, a: u32, opts: &ForceOptions, sc: &mut Scratch) -> Vec<Hit> {
    if !opts.fast_routines {
        return triples_loop(t, pairs, a, opts);
    }
    let mut out = Vec::new();
    let au = a as usize;
    let a_edge = matches!(t.features[au], Feature::Edge(_));
    let n = t.len() as u32;
    if opts.include_redundant && a_edge {
        for c in a + 1..n {
            if pairs.get(au, c as usize) {
                out.push(Hit { f: [a, a, c], len: 3, redundant: true });
            }
        }
    }
    for b in a + 1..n {
        if opts.include_redundant && matches!(t.features[b as usize], Feature::Edge(_)) && pairs.get(au, b as usize) {
            out.push(Hit { f: [a, b, b], len: 3, redundant: true });
        }
        triples_of_pair(t, pairs, a, b, opts, sc, &mut out);
    }
    out
}

/// Runs the enumeration for `mu > 0`.
fn run_friction(
    part: &Polygon,
    opts: &ForceOptions,
    mut emit_batch: impl FnMut(Vec<FormGrasp>) -> io::Result<()>,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    let t = Table::new(part, &opts.mu);
    let n = t.len();
    let total = if opts.max_fingers >= 3 { 2 * n as u64 } else { n as u64 };
    let interrupted = || io::Error::new(io::ErrorKind::Interrupted, "interrupted");
    // Pairs: decided once each, in parallel chunks of first features.
    let mut pairs = PairSet::new(n);
    let chunk = 64usize;
    let mut done = 0u64;
    for lo in (0..n).step_by(chunk) {
        let hi = (lo + chunk).min(n);
        let found: Vec<Vec<u32>> = (lo..hi)
            .into_par_iter()
            .map(|a| {
                // The baseline also decides the doubled edge (never closes: K_e + K_e = K_e).
                let from = if opts.fast_routines { a + 1 } else { a };
                (from..n)
                    .filter(|&b| closes(&t, &[a as u32, b as u32]).is_ok())
                    .map(|b| {
                        assert!(b != a, "two fingers on one edge closed alone: the corner lemma is violated");
                        b as u32
                    })
                    .collect()
            })
            .collect();
        let mut batch = Vec::new();
        for (a, bs) in (lo..hi).zip(found) {
            for &b in &bs {
                pairs.insert(a, b as usize);
                batch.push(Hit { f: [a as u32, b, 0], len: 2, redundant: false });
            }
        }
        let grasps: Vec<FormGrasp> =
            batch.par_iter().map(|h| grasp(part, &t, &opts.mu, &pairs, h, opts.witnesses)).collect();
        if !grasps.is_empty() {
            emit_batch(grasps)?;
        }
        done += (hi - lo) as u64;
        if !progress(done, total) {
            return Err(interrupted());
        }
    }
    if opts.max_fingers < 3 {
        return Ok(());
    }
    // Triples, a few first features at a time, in parallel, emitted in order.
    let per_round = 2 * rayon::current_num_threads().max(1);
    let mut a = 0usize;
    while a < n {
        let hi = (a + per_round).min(n);
        let hits: Vec<Vec<Hit>> = (a..hi)
            .into_par_iter()
            .map_init(
                || Scratch { out: Vec::new(), mask: vec![0; n.div_ceil(64)] },
                |sc, x| triples_from(&t, &pairs, x as u32, opts, sc),
            )
            .collect();
        for hs in hits {
            for c in hs.chunks(4096) {
                let grasps: Vec<FormGrasp> =
                    c.par_iter().map(|h| grasp(part, &t, &opts.mu, &pairs, h, opts.witnesses)).collect();
                emit_batch(grasps)?;
            }
        }
        done += (hi - a) as u64;
        if !progress(done, total) {
            return Err(interrupted());
        }
        a = hi;
    }
    Ok(())
}

/// The frictionless options equivalent to `mu = 0`.
fn form_options(opts: &ForceOptions) -> FormOptions {
    FormOptions {
        max_fingers: opts.max_fingers.min(3),
        include_redundant: opts.include_redundant,
        witnesses: opts.witnesses,
        fast_routines: opts.fast_routines,
        bit_tables: true,
        min_edge_length: 0.0,
    }
}

/// Every admitted combination (minimal, and redundant with `include_redundant`), a batch
/// at a time, in order; `progress(done, total)` between chunks, `false` stops the run
/// with an `Interrupted` error.
pub fn enumerate_force_polygon_batched(
    part: &Polygon,
    opts: &ForceOptions,
    mut emit_batch: impl FnMut(&[FormGrasp]) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    if opts.mu.sign().is_zero() {
        return super::form_polygon::enumerate_form_polygon_batched(part, form_options(opts), emit_batch, progress);
    }
    run_friction(part, opts, |g| emit_batch(&g), progress)
}

/// [`enumerate_force_polygon_batched`] one grasp at a time.
pub fn enumerate_force_polygon(
    part: &Polygon,
    opts: &ForceOptions,
    mut emit: impl FnMut(FormGrasp) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    if opts.mu.sign().is_zero() {
        return enumerate_form_polygon(part, form_options(opts), emit, progress);
    }
    run_friction(
        part,
        opts,
        |g| {
            for x in g {
                emit(x)?;
            }
            Ok(())
        },
        progress,
    )
}

/// Counts per combination type (see [`combination_type`]).
pub fn count_force_polygon_progress(
    part: &Polygon,
    opts: &ForceOptions,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<BTreeMap<String, u64>> {
    let opts = ForceOptions { witnesses: false, ..opts.clone() };
    if opts.mu.sign().is_zero() {
        return count_form_polygon_progress(part, form_options(&opts), progress);
    }
    let mut counts = BTreeMap::<String, u64>::new();
    run_friction(
        part,
        &opts,
        |g| {
            for x in g {
                *counts.entry(combination_type(&x.features)).or_default() += 1;
            }
            Ok(())
        },
        progress,
    )?;
    Ok(counts)
}

/// Does the multiset of features (validated) admit a force-closure placement with
/// friction `mu`? Exact.
pub fn admits_force_closure(part: &Polygon, features: &[Feature], mu: &ExactParam) -> bool {
    if mu.sign().is_zero() {
        return super::combination::admits_form_closure(part, features);
    }
    let t = Table::new(part, mu);
    closes(&t, &distinct_ids(&t, features)).is_ok()
}

/// Table indices of the distinct features (a second finger on an edge adds nothing with
/// friction, see the module docs).
fn distinct_ids(t: &Table, features: &[Feature]) -> Vec<u32> {
    let mut ids: Vec<u32> =
        features.iter().map(|f| t.features.iter().position(|g| g == f).expect("validated feature") as u32).collect();
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// A force-closure placement (one finger per entry of `features`, in sorted feature
/// order, checked exactly) for a validated multiset that admits one, else `None`.
pub fn force_closure_witness(part: &Polygon, features: &[Feature], mu: &ExactParam) -> Option<Vec<Finger>> {
    if mu.sign().is_zero() {
        return super::combination::form_closure_witness(part, features);
    }
    let t = Table::new(part, mu);
    let ids = distinct_ids(&t, features);
    closes(&t, &ids).ok()?;
    let mut fingers = witness(part, &t, mu, &ids);
    // A repeated edge gets its second finger beside the first.
    let mut sorted: Vec<Feature> = features.to_vec();
    sorted.sort();
    for w in sorted.windows(2) {
        if w[0] == w[1] {
            fingers = padded(fingers, w[0]);
        }
    }
    Some(sort_fingers(fingers))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l_part() -> Polygon {
        Polygon::new(vec![[0., 0.], [3., 0.], [3., 1.], [1., 1.], [1., 3.], [0., 3.]]).unwrap()
    }

    fn all(part: &Polygon, mu: f64, fast: bool, red: bool) -> Vec<(Vec<Feature>, bool)> {
        let mut opts = ForceOptions::new(ExactParam::from_f64(mu).unwrap());
        opts.fast_routines = fast;
        opts.include_redundant = red;
        let mut v = Vec::new();
        enumerate_force_polygon(
            part,
            &opts,
            |g| {
                assert!(placement_closes(part, &g.witness, &opts.mu), "{:?}", g);
                v.push((g.features, g.redundant));
                Ok(())
            },
            |_, _| true,
        )
        .unwrap();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    #[test]
    fn square_opposite_edges_close_and_adjacent_need_mu_over_one() {
        let sq = Polygon::new(vec![[0., 0.], [1., 0.], [1., 1.], [0., 1.]]).unwrap();
        let r = all(&sq, 0.5, true, false);
        let pairs: Vec<_> = r.iter().filter(|x| x.0.len() == 2).map(|x| x.0.clone()).collect();
        assert_eq!(pairs, vec![vec![Feature::Edge(0), Feature::Edge(2)], vec![Feature::Edge(1), Feature::Edge(3)]]);
        let r1 = all(&sq, 1.0, true, false);
        assert_eq!(r1.iter().filter(|x| x.0.len() == 2).count(), 2, "mu = 1 is the boundary: adjacent edges fail");
        let r2 = all(&sq, 1.5, true, false);
        assert_eq!(r2.iter().filter(|x| x.0.len() == 2).count(), 6);
    }

    #[test]
    fn fast_search_equals_every_candidate() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut parts = vec![l_part()];
        for k in 0..36 {
            // Small parts, and larger ones with deep notches (vertex cones wider than a
            // half-turn, arcs that wrap past the angle origin).
            let n = if k % 3 != 0 { rng.gen_range(5..12) } else { rng.gen_range(16..28) };
            let mut ang: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
            ang.sort_by(|a, b| a.total_cmp(b));
            let v: Vec<[f64; 2]> = ang
                .iter()
                .map(|a| {
                    let r = rng.gen_range(if k % 3 != 0 { 0.3 } else { 0.1 }..1.0);
                    [(r * a.cos() * 64.0).round() / 64.0, (r * a.sin() * 64.0).round() / 64.0]
                })
                .collect();
            if let Ok(p) = Polygon::new(v) {
                parts.push(p);
            }
        }
        // More than 64 direction groups: the member route instead of the bit masks.
        let big: Vec<[f64; 2]> = (0..64)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 64.0;
                let r = if i % 2 == 0 { 1.0 } else { rng.gen_range(0.3..0.9) };
                [(r * a.cos() * 1024.0).round() / 1024.0, (r * a.sin() * 1024.0).round() / 1024.0]
            })
            .collect();
        let big = Polygon::new(big).unwrap();
        assert!(
            Table::new(&big, &ExactParam::from_f64(0.25).unwrap())
                .classes
                .iter()
                .map(|c| c.groups.len())
                .sum::<usize>()
                > 64
        );
        assert_eq!(all(&big, 0.25, true, false), all(&big, 0.25, false, false));
        assert!(Table::new(&parts[0], &ExactParam::from_f64(0.25).unwrap()).masks);
        // Tiny and far-away copies: cancellation in the separators' doubles.
        let tiny: Vec<[f64; 2]> = parts[1].vertices().iter().map(|p| [p[0] * 1.7e-8, p[1] * 1.3e-8]).collect();
        parts.push(Polygon::new(tiny).unwrap());
        parts.push(
            Polygon::new(vec![[1.7e-08, 2.8e-08], [-5.2e-08, 1.3e-08], [-3.2e-08, -1.9e-08], [6.8e-08, -3.5e-08]])
                .unwrap(),
        );
        let far: Vec<[f64; 2]> = l_part().vertices().iter().map(|p| [p[0] + 1e9 + 0.5, p[1] - 1e9]).collect();
        parts.push(Polygon::new(far).unwrap());
        // A comb: many parallel edges (classes with many members).
        let mut comb = vec![[0., 0.], [9., 0.], [9., 3.]];
        for k in 0..4 {
            let x = 9.0 - 2.0 * k as f64 - 1.0;
            comb.extend([[x, 3.], [x, 1.], [x - 1., 1.], [x - 1., 3.]]);
        }
        comb.push([0., 3.]);
        parts.push(Polygon::new(comb).unwrap());
        for p in &parts {
            for mu in [0.1, 0.25, 0.5, 1.0, 2.5] {
                for red in [false, true] {
                    if red && p.len() > 12 && mu != 0.25 {
                        continue; // keep the test fast: the large parts once with redundant
                    }
                    assert_eq!(all(p, mu, true, red), all(p, mu, false, red), "mu {mu} red {red} {:?}", p.vertices());
                }
            }
        }
    }
}
