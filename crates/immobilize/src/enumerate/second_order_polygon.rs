//! Every minimal combination of two or three frictionless point fingers that immobilizes
//! a simple polygon to second order through the CSU condition (thesis chapter 6).
//!
//! - **Three edges** (Lemma 6.1, Czyzowicz, Stojmenovic and Urrutia): fingers inside
//!   three distinct edges immobilize the part iff the open normal slabs `s(e)` of the
//!   edges have a common point (where the three normals can meet) and the edges form a
//!   triangular triple (the inner half-planes meet in a bounded triangle).
//! - **A concave vertex and an edge** (Lemma 6.5): iff the inward normal of `e` lies in
//!   the open cone spanned by the negated normals of the vertex's two edges, and the
//!   vertex lies in the open simplex `S(e)` (the slab of `e` on the part's side of `e`).
//!
//! **Three edges: per-edge dominance search (section 6.2).** For each edge `e` (the
//! smallest index of the triple) the other edges are seen in the frame where `l(e)` is
//! the upward y-axis. An edge not parallel to `e` is in `L` or `U` (pointing right or
//! left); a triangular triple has one of each. Each edge of `U` is a point of six
//! coordinates: the slope `a` and intercept `b` of its line, and the four x-coordinates
//! where its slab boundaries cross the slab boundaries `s0(e)`, `s1(e)` of `e`. An edge
//! `x` of `L` closes a triple with `y` of `U` iff `a_x < a_y`, `b_x < b_y` (Lemma 6.3) and
//! either `l1_y < r1_x` and `r0_y > l0_x`, or `l1_x < r1_y` and `r0_x > l0_y` (Lemma 6.2).
//! Both alternatives are orthant (dominance) conditions on the coordinates of `y`, so
//! one kd-tree query per `x` reports every partner: the thesis' 4-D range trees, replaced
//! by a kd-tree on six coordinates searched with the union of the two orthants. That is
//! O(n^2 log n) to build and query over all `e`, plus the output, in practice.
//!
//! **Exactness.** The frame coordinates are quotients; each is an interval from the
//! rigorous [`Approx`] filter and a bounded division, so every point and every kd-tree
//! box knows for sure whether it satisfies each inequality, fails it, or cannot tell. A
//! subtree that certainly satisfies the query is reported (or counted) whole; a point the
//! intervals cannot decide is decided by the exact CSU test of [`csu_edges`], written
//! independently of the frame (the open slab parallelogram of two edges projected on the
//! third, and the circuit weights of the normals), evaluated in `Approx` and then in
//! [`Dyadic`]. Every yes and no is exact.
//!
//! **A vertex and an edge (section 6.3).** The edges are sorted once by the angle of their
//! inward normals, exactly. For each concave vertex, binary search gives the contiguous
//! range (one or two runs) of normals strictly inside its cone; each edge of the range
//! is then tested for `v in S(e)` with three exact sign tests. This is O(n log n + m log n)
//! plus the size of the ranges: the thesis' segment tree of triangle-search structures
//! answers the same query with the range's point test replaced by simplex range search,
//! which pays off only when most of an angular range fails the point test (measured in
//! `benchmarks/`).
//!
//! **Witnesses.** For three edges, the normals meet at the centre of the largest disc
//! inside the slab region (the point farthest from every slab boundary, so each finger is
//! as far as possible from the ends of its edge), checked to lie exactly inside the open
//! region (an exact rational interior point otherwise). The fingers are the feet of that
//! point on the edges: exact rationals. For a vertex and an edge, the edge finger is at the
//! foot of the vertex. Each record carries the meeting point, the area of the region of
//! possible meeting points, the radius of that disc, and the clearance (the smallest
//! distance from an edge finger to an end of its edge).
//!
//! **The candidate loop** (`fast_routines: false`) tests every edge triple and every
//! vertex-edge pair with the exact test: the baseline the searches are measured and
//! tested against.

use std::collections::BTreeMap;
use std::io;

use num_bigint::BigInt;
use rayon::prelude::*;

use super::form_polygon::{combination_type, FormGrasp};
use crate::kernel::{det2, Approx, Dyadic, ExactParam, Ring, Sign};
use crate::part::{Feature, Finger, Polygon};

/// Where the normals of a second-order grasp meet, and how much room there is.
#[derive(Clone, Debug, PartialEq)]
pub struct Meet {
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

/// Options of the second-order enumeration.
#[derive(Clone, Copy, Debug)]
pub struct SecondOrderOptions {
    /// 2 (vertex-edge pairs only) or 3.
    pub max_fingers: usize,
    /// Build witnesses (counting does not need them).
    pub witnesses: bool,
    /// `false` tests every candidate with the exact test (the brute-force baseline).
    pub fast_routines: bool,
}

impl Default for SecondOrderOptions {
    fn default() -> Self {
        SecondOrderOptions { max_fingers: 3, witnesses: true, fast_routines: true }
    }
}

// ---------------------------------------------------------------------------------------
// geometry
// ---------------------------------------------------------------------------------------

/// An edge oriented with the part on its left (counter-clockwise), whatever the file's
/// orientation.
#[derive(Clone, Copy, Debug)]
struct Seg {
    a: [f64; 2],
    b: [f64; 2],
}

struct Geometry<'a> {
    part: &'a Polygon,
    segs: Vec<Seg>,
    /// By concave vertex: (vertex, incoming edge, outgoing edge) in CCW order.
    verts: Vec<(usize, usize, usize)>,
}

impl<'a> Geometry<'a> {
    fn new(part: &'a Polygon) -> Geometry<'a> {
        let n = part.len();
        let ccw = part.sigma() > 0.0;
        let segs = (0..n)
            .map(|i| {
                let (p, q) = part.edge(i);
                if ccw {
                    Seg { a: p, b: q }
                } else {
                    Seg { a: q, b: p }
                }
            })
            .collect();
        let verts = part
            .concave_vertices()
            .into_iter()
            .map(|v| {
                let before = (v + n - 1) % n; // edge from v-1 to v in file order
                if ccw {
                    (v, before, v)
                } else {
                    (v, v, before)
                }
            })
            .collect();
        Geometry { part, segs, verts }
    }
}

fn pt<R: Ring>(p: [f64; 2]) -> [R; 2] {
    [R::from_f64(p[0]), R::from_f64(p[1])]
}

fn sub<R: Ring>(p: &[R; 2], q: &[R; 2]) -> [R; 2] {
    [p[0].sub(&q[0]), p[1].sub(&q[1])]
}

fn dot<R: Ring>(p: &[R; 2], q: &[R; 2]) -> R {
    p[0].mul(&q[0]).add(&p[1].mul(&q[1]))
}

fn cross<R: Ring>(p: &[R; 2], q: &[R; 2]) -> R {
    det2(&p[0], &p[1], &q[0], &q[1])
}

/// `Some(verdict)` when every sign it needs is certain in `R`.
fn csu_eval<R: Ring>(s: [Seg; 3]) -> Option<bool> {
    let a: Vec<[R; 2]> = s.iter().map(|g| pt::<R>(g.a)).collect();
    let b: Vec<[R; 2]> = s.iter().map(|g| pt::<R>(g.b)).collect();
    let d: Vec<[R; 2]> = (0..3).map(|i| sub(&b[i], &a[i])).collect();
    // Normals positively span the plane: the circuit weights share one sign.
    let l = [cross(&d[1], &d[2]), cross(&d[2], &d[0]), cross(&d[0], &d[1])];
    let s0 = l[0].certain_sign()?;
    if s0.is_zero() {
        return Some(false);
    }
    for li in &l[1..] {
        if li.certain_sign()? != s0 {
            return Some(false);
        }
    }
    // Triangular: sum l_i c_i has the sign opposite to the weights (c_i = n_i . a_i).
    let mut total = R::from_f64(0.0);
    for i in 0..3 {
        total = total.add(&l[i].mul(&cross(&d[i], &a[i])));
    }
    if total.certain_sign()?.times(s0) != Sign::Negative {
        return Some(false);
    }
    // Open slabs: the parallelogram s(e0) n s(e1), projected on d2, meets (d2.a2, d2.b2).
    let det = &l[2];
    let sd = s0; // l[2] has the common sign
    let lo = dot(&d[2], &a[2]).mul(det);
    let hi = dot(&d[2], &b[2]).mul(det);
    let (mut below, mut above) = (Some(false), Some(false));
    for p in [&a[0], &b[0]] {
        let alpha = dot(&d[0], p);
        for q in [&a[1], &b[1]] {
            let beta = dot(&d[1], q);
            let px = alpha.mul(&d[1][1]).sub(&d[0][1].mul(&beta));
            let py = d[0][0].mul(&beta).sub(&d[1][0].mul(&alpha));
            let proj = d[2][0].mul(&px).add(&d[2][1].mul(&py)); // (d2 . V) * det
            let f = |x: &R, want: Sign| -> Option<bool> { Some(x.certain_sign()?.times(sd) == want) };
            below = merge_any(below, f(&proj.sub(&hi), Sign::Negative));
            above = merge_any(above, f(&proj.sub(&lo), Sign::Positive));
        }
    }
    match (below, above) {
        (Some(true), Some(true)) => Some(true),
        (Some(false), _) | (_, Some(false)) => Some(false),
        _ => None,
    }
}

/// "Some element is true", with unknowns: true wins, then unknown, then false.
fn merge_any(acc: Option<bool>, x: Option<bool>) -> Option<bool> {
    match (acc, x) {
        (Some(true), _) | (_, Some(true)) => Some(true),
        (None, _) | (_, None) => None,
        _ => Some(false),
    }
}

/// Exactly: do fingers inside the three distinct edges admit a second-order immobilizing
/// placement (Lemma 6.1)?
fn csu_edges(g: &Geometry<'_>, i: usize, j: usize, k: usize) -> bool {
    let s = [g.segs[i], g.segs[j], g.segs[k]];
    csu_eval::<Approx>(s).unwrap_or_else(|| csu_eval::<Dyadic>(s).expect("the exact kernel always decides"))
}

fn lemma65_eval<R: Ring>(p: [f64; 2], sa: Seg, sb: Seg, e: Seg) -> Option<bool> {
    let da = sub(&pt::<R>(sa.b), &pt::<R>(sa.a));
    let db = sub(&pt::<R>(sb.b), &pt::<R>(sb.a));
    let ea = pt::<R>(e.a);
    let de = sub(&pt::<R>(e.b), &ea);
    // n_e in the open cone of -n_a, -n_b: rotate by -90 degrees, d_e in cone(-d_a, -d_b).
    let s = cross(&da, &db).certain_sign()?;
    if s.is_zero() || cross(&da, &de).certain_sign()? != s.flip() || cross(&de, &db).certain_sign()? != s.flip() {
        return Some(false);
    }
    let pp = pt::<R>(p);
    let rel = sub(&pp, &ea);
    if dot(&de, &rel).certain_sign()? != Sign::Positive {
        return Some(false);
    }
    let rel_b = sub(&pp, &pt::<R>(e.b));
    if dot(&de, &rel_b).certain_sign()? != Sign::Negative {
        return Some(false);
    }
    Some(cross(&de, &rel).certain_sign()? == Sign::Positive)
}

/// Exactly: does a finger at concave vertex `cv` (an index into `g.verts`) with one inside
/// edge `e` admit a second-order immobilizing placement (Lemma 6.5)?
fn lemma65(g: &Geometry<'_>, cv: usize, e: usize) -> bool {
    let (v, a, b) = g.verts[cv];
    if e == a || e == b {
        return false;
    }
    let p = g.part.vertex(v);
    let (sa, sb, se) = (g.segs[a], g.segs[b], g.segs[e]);
    lemma65_eval::<Approx>(p, sa, sb, se)
        .unwrap_or_else(|| lemma65_eval::<Dyadic>(p, sa, sb, se).expect("the exact kernel always decides"))
}

// ---------------------------------------------------------------------------------------
// intervals of frame coordinates
// ---------------------------------------------------------------------------------------

/// A closed interval certainly containing an exact value (possibly unbounded).
#[derive(Clone, Copy, Debug)]
struct Iv {
    lo: f64,
    hi: f64,
}

const WHOLE: Iv = Iv { lo: f64::NEG_INFINITY, hi: f64::INFINITY };

/// `n / d` as an interval from the filtered numerator and denominator.
fn div(n: Approx, d: Approx) -> Iv {
    if !(n.v.is_finite() && n.e.is_finite() && d.v.is_finite() && d.e.is_finite()) || d.v.abs() <= d.e * 2.0 {
        return WHOLE;
    }
    let q = n.v / d.v;
    if !q.is_finite() {
        return WHOLE;
    }
    // |N/D - n/d| <= (e_n + |n/d| e_d) / (|d| - e_d), plus the rounding of q itself.
    let qa = q.abs() * (1.0 + 1.0e-15);
    let err = ((n.e + qa * d.e) / (d.v.abs() - d.e)) * (1.0 + 1.0e-12) + q.abs() * 4.0e-16 + 1.0e-300;
    if !err.is_finite() {
        return WHOLE;
    }
    Iv { lo: q - err * (1.0 + 1.0e-12), hi: q + err * (1.0 + 1.0e-12) }
}

/// The six frame coordinates of an edge for the search of edge `e`, or `None` when the
/// edge is parallel to `e`. `Some((in_l, coords))` with coordinates
/// `[a, b, l0, r0, l1, r1]`.
fn frame_coords(g: &Geometry<'_>, e: usize, y: usize) -> Option<(bool, [Iv; 6])> {
    let se = g.segs[e];
    let sy = g.segs[y];
    let x = |v: f64| Approx::exact(v);
    let ax = x(se.a[0]);
    let ay = x(se.a[1]);
    let dx = x(se.b[0]).add(ax.neg());
    let dy = x(se.b[1]).add(ay.neg());
    let frame = |p: [f64; 2]| -> (Approx, Approx) {
        let rx = x(p[0]).add(ax.neg());
        let ry = x(p[1]).add(ay.neg());
        (rx.mul(dy).add(ry.mul(dx).neg()), rx.mul(dx).add(ry.mul(dy)))
    };
    let dpx = x(sy.b[0]).add(x(sy.a[0]).neg());
    let dpy = x(sy.b[1]).add(x(sy.a[1]).neg());
    let ddx = dpx.mul(dy).add(dpy.mul(dx).neg()); // cross(d', d): the x-component in the frame
    let ddy = dpx.mul(dx).add(dpy.mul(dy));
    let side = match ddx.sign() {
        Some(s) => s,
        None => {
            let d = |p: [f64; 2]| pt::<Dyadic>(p);
            let de = sub(&d(se.b), &d(se.a));
            let dd = sub(&d(sy.b), &d(sy.a));
            cross(&dd, &de).sign()
        }
    };
    if side.is_zero() {
        return None;
    }
    let in_l = side == Sign::Positive;
    let (xa, ya) = frame(sy.a);
    let (xb, yb) = frame(sy.b);
    let slope = div(ddy, ddx);
    let icpt = div(ya.mul(ddx).add(ddy.mul(xa).neg()), ddx);
    let ye = dx.mul(dx).add(dy.mul(dy));
    // Where the slab boundary through (xq, yq) crosses the line Y = y0.
    let cut = |xq: Approx, yq: Approx, y0: Option<Approx>| -> Iv {
        let dyq = match y0 {
            Some(v) => yq.add(v.neg()),
            None => yq,
        };
        div(xq.mul(ddx).add(ddy.mul(dyq)), ddx)
    };
    let (qa0, qb0) = (cut(xa, ya, None), cut(xb, yb, None));
    let (qa1, qb1) = (cut(xa, ya, Some(ye)), cut(xb, yb, Some(ye)));
    // Pointing right (L): the slab runs from the line through a' to the one through b'.
    let (l0, r0, l1, r1) = if in_l { (qa0, qb0, qa1, qb1) } else { (qb0, qa0, qb1, qa1) };
    Some((in_l, [slope, icpt, l0, r0, l1, r1]))
}

const A: usize = 0;
const B: usize = 1;
const L0: usize = 2;
const R0: usize = 3;
const L1: usize = 4;
const R1: usize = 5;

// ---------------------------------------------------------------------------------------
// the kd-tree on the points of U
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Tri {
    No,
    Maybe,
    Yes,
}

/// One inequality on a coordinate of the stored points: `point > threshold` or
/// `point < threshold`.
#[derive(Clone, Copy)]
struct Cond {
    dim: usize,
    greater: bool,
    t: Iv,
}

impl Cond {
    /// For every value in `[lo, hi]`.
    #[inline]
    fn status(&self, lo: f64, hi: f64) -> Tri {
        if self.greater {
            if lo > self.t.hi {
                Tri::Yes
            } else if hi <= self.t.lo {
                Tri::No
            } else {
                Tri::Maybe
            }
        } else if hi < self.t.lo {
            Tri::Yes
        } else if lo >= self.t.hi {
            Tri::No
        } else {
            Tri::Maybe
        }
    }
}

/// The union of two orthants, each a conjunction of four conditions.
struct Query {
    alt: [[Cond; 4]; 2],
}

impl Query {
    #[inline]
    fn status(&self, lo: &[f64; 6], hi: &[f64; 6]) -> Tri {
        let mut best = Tri::No;
        for conj in &self.alt {
            let mut s = Tri::Yes;
            for c in conj {
                s = s.min(c.status(lo[c.dim], hi[c.dim]));
                if s == Tri::No {
                    break;
                }
            }
            best = best.max(s);
            if best == Tri::Yes {
                break;
            }
        }
        best
    }
}

struct Node {
    start: u32,
    end: u32,
    /// Children (`u32::MAX` for a leaf).
    left: u32,
    right: u32,
    lo: [f64; 6],
    hi: [f64; 6],
}

struct KdTree {
    /// Point coordinates in tree order.
    lo: Vec<[f64; 6]>,
    hi: Vec<[f64; 6]>,
    id: Vec<u32>,
    nodes: Vec<Node>,
}

const LEAF: usize = 8;

impl KdTree {
    fn new(mut pts: Vec<(u32, [Iv; 6])>) -> KdTree {
        let mut nodes = Vec::new();
        if !pts.is_empty() {
            build(&mut pts, 0, &mut nodes);
        }
        KdTree {
            lo: pts.iter().map(|p| p.1.map(|c| c.lo)).collect(),
            hi: pts.iter().map(|p| p.1.map(|c| c.hi)).collect(),
            id: pts.iter().map(|p| p.0).collect(),
            nodes,
        }
    }

    /// Visits every stored point the query may accept, `(id, certain)`; with
    /// `count_whole`, subtrees that certainly satisfy it are not visited but counted, and
    /// the count is returned.
    fn search(&self, q: &Query, count_whole: bool, mut visit: impl FnMut(u32, bool)) -> u64 {
        let mut whole = 0u64;
        if self.nodes.is_empty() {
            return 0;
        }
        let mut stack = vec![0u32];
        while let Some(k) = stack.pop() {
            let nd = &self.nodes[k as usize];
            match q.status(&nd.lo, &nd.hi) {
                Tri::No => continue,
                Tri::Yes => {
                    if count_whole {
                        whole += (nd.end - nd.start) as u64;
                    } else {
                        for &i in &self.id[nd.start as usize..nd.end as usize] {
                            visit(i, true);
                        }
                    }
                }
                Tri::Maybe => {
                    if nd.left == u32::MAX {
                        for p in nd.start as usize..nd.end as usize {
                            match q.status(&self.lo[p], &self.hi[p]) {
                                Tri::No => {}
                                Tri::Yes => visit(self.id[p], true),
                                Tri::Maybe => visit(self.id[p], false),
                            }
                        }
                    } else {
                        stack.push(nd.right);
                        stack.push(nd.left);
                    }
                }
            }
        }
        whole
    }
}

fn mid(c: Iv) -> f64 {
    if c.lo.is_finite() && c.hi.is_finite() {
        0.5 * (c.lo + c.hi)
    } else {
        0.0
    }
}

fn build(pts: &mut [(u32, [Iv; 6])], offset: usize, nodes: &mut Vec<Node>) -> u32 {
    let mut lo = [f64::INFINITY; 6];
    let mut hi = [f64::NEG_INFINITY; 6];
    for p in pts.iter() {
        for d in 0..6 {
            lo[d] = lo[d].min(p.1[d].lo);
            hi[d] = hi[d].max(p.1[d].hi);
        }
    }
    let me = nodes.len() as u32;
    nodes.push(Node {
        start: offset as u32,
        end: (offset + pts.len()) as u32,
        left: u32::MAX,
        right: u32::MAX,
        lo,
        hi,
    });
    if pts.len() <= LEAF {
        return me;
    }
    let mut best = (0usize, -1.0f64);
    for d in 0..6 {
        let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in pts.iter() {
            let m = mid(p.1[d]);
            a = a.min(m);
            b = b.max(m);
        }
        if b - a > best.1 {
            best = (d, b - a);
        }
    }
    let dim = best.0;
    let h = pts.len() / 2;
    pts.select_nth_unstable_by(h, |x, y| mid(x.1[dim]).total_cmp(&mid(y.1[dim])));
    let (left, right) = pts.split_at_mut(h);
    let l = build(left, offset, nodes);
    let r = build(right, offset + h, nodes);
    nodes[me as usize].left = l;
    nodes[me as usize].right = r;
    me
}

/// Every `(x, y)` with `e < x, y`, `x` in `L`, `y` in `U`, forming a CSU triple with `e`;
/// with `count_only`, only their number (the pairs vector stays empty).
fn triples_of(g: &Geometry<'_>, e: usize, count_only: bool) -> (u64, Vec<(u32, u32)>) {
    let n = g.segs.len();
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    for y in e + 1..n {
        if let Some((in_l, c)) = frame_coords(g, e, y) {
            if in_l {
                lower.push((y as u32, c));
            } else {
                upper.push((y as u32, c));
            }
        }
    }
    let mut out = Vec::new();
    let mut count = 0u64;
    if lower.is_empty() || upper.is_empty() {
        return (0, out);
    }
    let tree = KdTree::new(upper);
    let mut found: Vec<u32> = Vec::new();
    for (x, c) in &lower {
        let q = Query {
            alt: [
                [
                    Cond { dim: A, greater: true, t: c[A] },
                    Cond { dim: B, greater: true, t: c[B] },
                    Cond { dim: L1, greater: false, t: c[R1] },
                    Cond { dim: R0, greater: true, t: c[L0] },
                ],
                [
                    Cond { dim: A, greater: true, t: c[A] },
                    Cond { dim: B, greater: true, t: c[B] },
                    Cond { dim: R1, greater: true, t: c[L1] },
                    Cond { dim: L0, greater: false, t: c[R0] },
                ],
            ],
        };
        found.clear();
        let xi = *x as usize;
        let whole = tree.search(&q, count_only, |y, certain| {
            if certain || csu_edges(g, e, xi, y as usize) {
                if count_only {
                    count += 1;
                } else {
                    found.push(y);
                }
            }
        });
        count += whole;
        if !count_only {
            count += found.len() as u64;
            out.extend(found.iter().map(|&y| (*x, y)));
        }
    }
    (count, out)
}

// ---------------------------------------------------------------------------------------
// a vertex and an edge: angular ranges
// ---------------------------------------------------------------------------------------

/// Edges sorted by the angle of their (CCW) inward normals, exactly.
struct Angles {
    order: Vec<usize>,
    /// By edge: is the normal in the half-turn `[0, pi)`?
    upper: Vec<bool>,
}

fn dir_upper(g: &Geometry<'_>, e: usize) -> bool {
    // normal = left of d = (-dy, dx): upper iff dx > 0, or dx = 0 and dy < 0
    let s = g.segs[e];
    let sx = cmp_sign(s.b[0], s.a[0]);
    let sy = cmp_sign(s.b[1], s.a[1]);
    sx == Sign::Positive || (sx.is_zero() && sy == Sign::Negative)
}

fn cmp_sign(a: f64, b: f64) -> Sign {
    if a > b {
        Sign::Positive
    } else if a < b {
        Sign::Negative
    } else {
        Sign::Zero
    }
}

/// Exact sign of `d_i x d_j` (equal to `n_i x n_j`) for direction vectors given as segments.
fn seg_cross(p: Seg, q: Seg) -> Sign {
    fn eval<R: Ring>(p: Seg, q: Seg) -> R {
        let dp = sub(&pt::<R>(p.b), &pt::<R>(p.a));
        let dq = sub(&pt::<R>(q.b), &pt::<R>(q.a));
        cross(&dp, &dq)
    }
    eval::<Approx>(p, q).certain_sign().unwrap_or_else(|| eval::<Dyadic>(p, q).sign())
}

impl Angles {
    fn new(g: &Geometry<'_>) -> Angles {
        use std::cmp::Ordering;
        let n = g.segs.len();
        let upper: Vec<bool> = (0..n).map(|e| dir_upper(g, e)).collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| {
            if upper[i] != upper[j] {
                return if upper[i] { Ordering::Less } else { Ordering::Greater };
            }
            match seg_cross(g.segs[i], g.segs[j]) {
                Sign::Positive => Ordering::Less,
                Sign::Negative => Ordering::Greater,
                Sign::Zero => i.cmp(&j),
            }
        });
        Angles { order, upper }
    }

    /// Number of sorted edges whose normal angle is below (`strict`) or at most the angle
    /// of the direction `s` (a segment whose normal is the direction; `up` its half-turn).
    fn position(&self, g: &Geometry<'_>, s: Seg, up: bool, include_equal: bool) -> usize {
        self.order.partition_point(|&j| {
            if self.upper[j] != up {
                return self.upper[j]; // j in the upper half, s in the lower: j before s
            }
            match seg_cross(g.segs[j], s) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => include_equal,
            }
        })
    }
}

fn seg_upper(s: Seg) -> bool {
    let sx = cmp_sign(s.b[0], s.a[0]);
    let sy = cmp_sign(s.b[1], s.a[1]);
    sx == Sign::Positive || (sx.is_zero() && sy == Sign::Negative)
}

/// Every edge forming a Lemma 6.5 pair with concave vertex `cv`, in angular order.
fn pairs_of(g: &Geometry<'_>, ang: &Angles, cv: usize) -> Vec<usize> {
    let (_, a, b) = g.verts[cv];
    // The normal of a segment reversed is the negated normal.
    let rev = |s: Seg| Seg { a: s.b, b: s.a };
    let (na, nb) = (rev(g.segs[a]), rev(g.segs[b]));
    // The open arc from the first to the second, counter-clockwise (less than a half-turn).
    let (first, second) = if seg_cross(na, nb) == Sign::Positive { (na, nb) } else { (nb, na) };
    let lo = ang.position(g, first, seg_upper(first), true);
    let hi = ang.position(g, second, seg_upper(second), false);
    let n = ang.order.len();
    let range: Vec<usize> =
        if lo <= hi { (lo..hi).collect() } else { (lo..n).chain(0..hi).collect() };
    range.into_iter().map(|p| ang.order[p]).filter(|&e| lemma65(g, cv, e)).collect()
}

// ---------------------------------------------------------------------------------------
// witnesses
// ---------------------------------------------------------------------------------------

/// `num / den` of two dyadics as an exact parameter.
fn ratio(num: &Dyadic, den: &Dyadic) -> ExactParam {
    let (mn, en) = num.parts();
    let (md, ed) = den.parts();
    let (n, d): (BigInt, BigInt) =
        if en >= ed { (mn.clone() << ((en - ed) as usize), md.clone()) } else { (mn.clone(), md.clone() << ((ed - en) as usize)) };
    ExactParam::from_ratio(n, d).expect("a nonzero finite ratio")
}

/// The finger on edge `e` (file orientation) at the foot of the rational point `(x/w, y/w)`.
fn foot(part: &Polygon, e: usize, x: &Dyadic, y: &Dyadic, w: &Dyadic) -> Finger {
    let (p, q) = part.edge(e);
    let px = Dyadic::from_f64(p[0]);
    let py = Dyadic::from_f64(p[1]);
    let dx = Dyadic::from_f64(q[0]).sub(&px);
    let dy = Dyadic::from_f64(q[1]).sub(&py);
    let num = dx.mul(&x.sub(&px.mul(w))).add(&dy.mul(&y.sub(&py.mul(w))));
    let den = dx.mul(&dx).add(&dy.mul(&dy)).mul(w);
    Finger::Edge { edge: e, t: ratio(&num, &den) }
}

/// Half-planes `u . p > c` of the three open slabs (floats, with `|u|`).
fn slab_halfplanes(s: &[Seg; 3]) -> Vec<([f64; 2], f64)> {
    let mut hp = Vec::with_capacity(6);
    for g in s {
        let d = [g.b[0] - g.a[0], g.b[1] - g.a[1]];
        hp.push((d, d[0] * g.a[0] + d[1] * g.a[1]));
        hp.push(([-d[0], -d[1]], -(d[0] * g.b[0] + d[1] * g.b[1])));
    }
    hp
}

/// Centre and radius of the largest disc inside the slab region (floats).
fn chebyshev(hp: &[([f64; 2], f64)]) -> Option<([f64; 2], f64)> {
    let mut best: Option<([f64; 2], f64)> = None;
    let m = hp.len();
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                // u . p - |u| r = c for the three constraints
                let row = |h: &([f64; 2], f64)| [h.0[0], h.0[1], -(h.0[0].hypot(h.0[1])), h.1];
                let (a, b, c) = (row(&hp[i]), row(&hp[j]), row(&hp[k]));
                let det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]);
                if det.abs() < 1e-300 {
                    continue;
                }
                let solve = |col: usize| {
                    let r = |v: [f64; 4]| {
                        let mut x = [v[0], v[1], v[2]];
                        x[col] = v[3];
                        x
                    };
                    let (a, b, c) = (r(a), r(b), r(c));
                    (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                        + a[2] * (b[0] * c[1] - b[1] * c[0]))
                        / det
                };
                let (x, y, r) = (solve(0), solve(1), solve(2));
                if !(x.is_finite() && y.is_finite() && r.is_finite()) || r <= 0.0 {
                    continue;
                }
                let ok = hp.iter().all(|h| {
                    let nu = h.0[0].hypot(h.0[1]);
                    h.0[0] * x + h.0[1] * y - h.1 >= nu * r * (1.0 - 1e-9) - 1e-12 * (h.1.abs() + nu)
                });
                if ok && best.is_none_or(|b| r > b.1) {
                    best = Some(([x, y], r));
                }
            }
        }
    }
    best
}

/// Area of the slab region (floats): the parallelogram of the first two slabs clipped by
/// the third.
fn region_area(hp: &[([f64; 2], f64)]) -> f64 {
    // Start from a box around the parallelogram vertices, clip by all six half-planes.
    let mut poly: Vec<[f64; 2]> = Vec::new();
    for &(i, j) in &[(0usize, 2usize), (0, 3), (1, 3), (1, 2)] {
        let (u, c) = hp[i];
        let (w, e) = hp[j];
        let det = u[0] * w[1] - u[1] * w[0];
        if det == 0.0 {
            return 0.0;
        }
        poly.push([(c * w[1] - u[1] * e) / det, (u[0] * e - w[0] * c) / det]);
    }
    for &(u, c) in &hp[4..] {
        let mut next = Vec::new();
        for k in 0..poly.len() {
            let p = poly[k];
            let q = poly[(k + 1) % poly.len()];
            let fp = u[0] * p[0] + u[1] * p[1] - c;
            let fq = u[0] * q[0] + u[1] * q[1] - c;
            if fp >= 0.0 {
                next.push(p);
            }
            if (fp >= 0.0) != (fq >= 0.0) {
                let s = fp / (fp - fq);
                next.push([p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]);
            }
        }
        poly = next;
        if poly.is_empty() {
            return 0.0;
        }
    }
    let mut a = 0.0;
    for k in 0..poly.len() {
        let p = poly[k];
        let q = poly[(k + 1) % poly.len()];
        a += p[0] * q[1] - p[1] * q[0];
    }
    0.5 * a.abs()
}

/// Exactly: is the rational point `(x/w, y/w)`, `w > 0`, inside the open slab of `s`?
fn in_slab(s: Seg, x: &Dyadic, y: &Dyadic, w: &Dyadic) -> bool {
    let ax = Dyadic::from_f64(s.a[0]);
    let ay = Dyadic::from_f64(s.a[1]);
    let bx = Dyadic::from_f64(s.b[0]);
    let by = Dyadic::from_f64(s.b[1]);
    let dx = bx.sub(&ax);
    let dy = by.sub(&ay);
    let along = |px: &Dyadic, py: &Dyadic| dx.mul(&x.sub(&px.mul(w))).add(&dy.mul(&y.sub(&py.mul(w))));
    along(&ax, &ay).sign() == Sign::Positive && along(&bx, &by).sign() == Sign::Negative
}

/// An exact rational point inside the open slab region: the average of the region's
/// vertices (each the crossing of two boundary lines, kept when it lies in every closed
/// slab).
fn exact_interior(s: &[Seg; 3]) -> (Dyadic, Dyadic, Dyadic) {
    // Boundary lines d . p = c of the slabs, with the slab's bounds (lo, hi).
    let mut lines: Vec<([Dyadic; 2], Dyadic, Dyadic, Dyadic)> = Vec::new();
    for g in s {
        let d = sub(&pt::<Dyadic>(g.b), &pt::<Dyadic>(g.a));
        let ca = dot(&d, &pt::<Dyadic>(g.a));
        let cb = dot(&d, &pt::<Dyadic>(g.b));
        lines.push((d.clone(), ca.clone(), ca.clone(), cb.clone()));
        lines.push((d, cb.clone(), ca, cb));
    }
    let (mut sx, mut sy, mut sw) = (Dyadic::zero(), Dyadic::zero(), Dyadic::one());
    let mut count = 0;
    for i in 0..6 {
        for j in i + 1..6 {
            if i / 2 == j / 2 {
                continue;
            }
            let (u, c, _, _) = &lines[i];
            let (v, e, _, _) = &lines[j];
            let mut det = cross(u, v);
            if det.sign().is_zero() {
                continue;
            }
            let mut x = c.mul(&v[1]).sub(&u[1].mul(e));
            let mut y = u[0].mul(e).sub(&v[0].mul(c));
            if det.sign() == Sign::Negative {
                det = det.neg();
                x = x.neg();
                y = y.neg();
            }
            let inside = lines.iter().all(|(d, _, lo, hi)| {
                let proj = d[0].mul(&x).add(&d[1].mul(&y));
                proj.sub(&lo.mul(&det)).sign() != Sign::Negative && proj.sub(&hi.mul(&det)).sign() != Sign::Positive
            });
            if inside {
                // sx/sw + x/det
                sx = sx.mul(&det).add(&x.mul(&sw));
                sy = sy.mul(&det).add(&y.mul(&sw));
                sw = sw.mul(&det);
                count += 1;
            }
        }
    }
    assert!(count >= 3, "an open slab region with a nonempty interior has at least three vertices");
    let k = Dyadic::from_f64(count as f64);
    (sx, sy, sw.mul(&k))
}

fn clearance(part: &Polygon, witness: &[Finger]) -> f64 {
    let mut c = f64::INFINITY;
    for f in witness {
        if let Finger::Edge { edge, t } = f {
            let t = t.value();
            c = c.min(t.min(1.0 - t) * part.edge_length(*edge));
        }
    }
    c
}

fn triple_grasp(g: &Geometry<'_>, tr: [usize; 3], witnesses: bool) -> FormGrasp {
    let features = tr.iter().map(|&e| Feature::Edge(e)).collect();
    if !witnesses {
        return FormGrasp { features, redundant: false, witness: Vec::new(), meet: None };
    }
    let s = [g.segs[tr[0]], g.segs[tr[1]], g.segs[tr[2]]];
    let hp = slab_halfplanes(&s);
    // The centre of the largest disc, rounded to the coarsest power-of-two grid that keeps
    // it within half the radius (shorter exact fractions for the fingers).
    let centre = chebyshev(&hp).map(|(c, r)| {
        let step = 2f64.powi((r / 4.0).log2().floor() as i32);
        let snap = |x: f64| if step.is_finite() && step > 0.0 { (x / step).round() * step } else { x };
        let s = [snap(c[0]), snap(c[1])];
        (if s[0].is_finite() && s[1].is_finite() { s } else { c }, r)
    });
    let (x, y, w, point) = match centre {
        Some((c, _))
            if s.iter().all(|&sg| {
                in_slab(sg, &Dyadic::from_f64(c[0]), &Dyadic::from_f64(c[1]), &Dyadic::one())
            }) =>
        {
            (Dyadic::from_f64(c[0]), Dyadic::from_f64(c[1]), Dyadic::one(), c)
        }
        _ => {
            let (x, y, w) = exact_interior(&s);
            let p = [x.to_f64() / w.to_f64(), y.to_f64() / w.to_f64()];
            (x, y, w, p)
        }
    };
    let witness: Vec<Finger> = tr.iter().map(|&e| foot(g.part, e, &x, &y, &w)).collect();
    let clear = clearance(g.part, &witness);
    let radius = hp
        .iter()
        .map(|(u, c)| (u[0] * point[0] + u[1] * point[1] - c) / u[0].hypot(u[1]))
        .fold(f64::INFINITY, f64::min)
        .max(0.0);
    let meet = Meet { point, area: region_area(&hp), radius, clearance: clear };
    FormGrasp { features, redundant: false, witness, meet: Some(Box::new(meet)) }
}

fn pair_grasp(g: &Geometry<'_>, cv: usize, e: usize, witnesses: bool) -> FormGrasp {
    let v = g.verts[cv].0;
    let features = vec![Feature::Edge(e), Feature::Vertex(v)];
    if !witnesses {
        return FormGrasp { features, redundant: false, witness: Vec::new(), meet: None };
    }
    let p = g.part.vertex(v);
    let f = foot(g.part, e, &Dyadic::from_f64(p[0]), &Dyadic::from_f64(p[1]), &Dyadic::one());
    let witness = vec![f, Finger::Vertex { vertex: v }];
    let clear = clearance(g.part, &witness);
    FormGrasp {
        features,
        redundant: false,
        witness,
        meet: Some(Box::new(Meet { point: p, area: 0.0, radius: 0.0, clearance: clear })),
    }
}

// ---------------------------------------------------------------------------------------
// drivers
// ---------------------------------------------------------------------------------------

/// Edges handled per parallel block of the triple search.
const BLOCK: usize = 32;
/// Records per emitted batch.
const BATCH: usize = 4096;

fn run(
    part: &Polygon,
    opts: SecondOrderOptions,
    count_only: bool,
    mut emit: impl FnMut(Vec<FormGrasp>) -> io::Result<()>,
    mut counts: impl FnMut(&str, u64),
    mut progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    let g = Geometry::new(part);
    let n = part.len();
    let m = g.verts.len();
    let total = (m + if opts.max_fingers >= 3 { n } else { 0 }) as u64;
    let interrupted = || io::Error::new(io::ErrorKind::Interrupted, "interrupted");
    // A concave vertex and an edge.
    let pairs: Vec<Vec<usize>> = if opts.fast_routines {
        let ang = Angles::new(&g);
        (0..m).into_par_iter().map(|cv| pairs_of(&g, &ang, cv)).collect()
    } else {
        (0..m).into_par_iter().map(|cv| (0..n).filter(|&e| lemma65(&g, cv, e)).collect()).collect()
    };
    let mut batch = Vec::new();
    let mut done = 0u64;
    for (cv, es) in pairs.iter().enumerate() {
        if count_only {
            counts("1v+1e", es.len() as u64);
        } else {
            for &e in es {
                batch.push(pair_grasp(&g, cv, e, opts.witnesses));
                if batch.len() >= BATCH {
                    emit(std::mem::take(&mut batch))?;
                }
            }
        }
        done += 1;
        if !progress(done, total) {
            return Err(interrupted());
        }
    }
    if !batch.is_empty() {
        emit(std::mem::take(&mut batch))?;
    }
    if opts.max_fingers < 3 {
        return Ok(());
    }
    // Three edges, by the smallest edge of the triple.
    for start in (0..n).step_by(BLOCK) {
        let end = (start + BLOCK).min(n);
        let found: Vec<(u64, Vec<(u32, u32)>)> = (start..end)
            .into_par_iter()
            .map(|e| {
                if opts.fast_routines {
                    triples_of(&g, e, count_only)
                } else {
                    let mut out = Vec::new();
                    for x in e + 1..n {
                        for y in x + 1..n {
                            if csu_edges(&g, e, x, y) {
                                out.push((x as u32, y as u32));
                            }
                        }
                    }
                    (out.len() as u64, if count_only { Vec::new() } else { out })
                }
            })
            .collect();
        for (k, (c, mut prs)) in found.into_iter().enumerate() {
            let e = start + k;
            if count_only {
                counts("3e", c);
            } else {
                for p in prs.iter_mut() {
                    if p.0 > p.1 {
                        *p = (p.1, p.0);
                    }
                }
                prs.sort_unstable();
                let grasps: Vec<FormGrasp> = prs
                    .par_chunks(256)
                    .flat_map_iter(|ch| {
                        ch.iter().map(|&(x, y)| triple_grasp(&g, [e, x as usize, y as usize], opts.witnesses))
                    })
                    .collect();
                for ch in grasps.chunks(BATCH) {
                    emit(ch.to_vec())?;
                }
            }
            done += 1;
            if !progress(done, total) {
                return Err(interrupted());
            }
        }
    }
    Ok(())
}

/// Every minimal second-order combination (vertex-edge pairs, then edge triples), in
/// batches: deterministic order (by vertex, then edges in angular order of their normals;
/// triples lexicographically by sorted edge indices).
pub fn enumerate_second_order_polygon_batched(
    part: &Polygon,
    opts: SecondOrderOptions,
    mut emit_batch: impl FnMut(&[FormGrasp]) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    run(part, opts, false, |b| emit_batch(&b), |_, _| {}, progress)
}

/// [`enumerate_second_order_polygon_batched`] one grasp at a time.
pub fn enumerate_second_order_polygon(
    part: &Polygon,
    opts: SecondOrderOptions,
    mut emit: impl FnMut(FormGrasp) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    run(
        part,
        opts,
        false,
        |b| {
            for g in b {
                emit(g)?;
            }
            Ok(())
        },
        |_, _| {},
        progress,
    )
}

/// Counts per combination type (`1v+1e`, `3e`), without building records: whole kd-tree
/// subtrees that certainly satisfy a query are counted by their size.
pub fn count_second_order_polygon_progress(
    part: &Polygon,
    opts: SecondOrderOptions,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<BTreeMap<String, u64>> {
    let mut counts = BTreeMap::<String, u64>::new();
    run(part, opts, true, |_| Ok(()), |k, c| *counts.entry(k.to_string()).or_default() += c, progress)?;
    counts.retain(|_, c| *c > 0);
    Ok(counts)
}

/// Exactly: does the multiset of features (validated) admit a second-order immobilizing
/// placement of one of the enumerated types (three distinct edges, or a concave vertex
/// and an edge)? `None` for other combinations.
pub fn admits_second_order(part: &Polygon, features: &[Feature]) -> Option<bool> {
    let g = Geometry::new(part);
    let mut es: Vec<usize> = Vec::new();
    let mut vs: Vec<usize> = Vec::new();
    for f in features {
        match *f {
            Feature::Edge(e) => es.push(e),
            Feature::Vertex(v) => vs.push(v),
        }
    }
    es.sort_unstable();
    match (vs.len(), es.len()) {
        (0, 3) if es[0] != es[1] && es[1] != es[2] => Some(csu_edges(&g, es[0], es[1], es[2])),
        (1, 1) => {
            let cv = g.verts.iter().position(|t| t.0 == vs[0])?;
            Some(lemma65(&g, cv, es[0]))
        }
        _ => None,
    }
}

/// A second-order witness for an admitted combination of the enumerated types.
pub fn second_order_witness(part: &Polygon, features: &[Feature]) -> Option<FormGrasp> {
    if admits_second_order(part, features) != Some(true) {
        return None;
    }
    let g = Geometry::new(part);
    let mut es: Vec<usize> =
        features.iter().filter_map(|f| if let Feature::Edge(e) = f { Some(*e) } else { None }).collect();
    es.sort_unstable();
    let v = features.iter().find_map(|f| if let Feature::Vertex(v) = f { Some(*v) } else { None });
    Some(match v {
        None => triple_grasp(&g, [es[0], es[1], es[2]], true),
        Some(v) => {
            let cv = g.verts.iter().position(|t| t.0 == v)?;
            pair_grasp(&g, cv, es[0], true)
        }
    })
}

/// The combination type of a record (as in the form enumeration).
pub fn second_order_type(features: &[Feature]) -> String {
    combination_type(features)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::{check_grasp, CheckOptions};

    fn star(n: usize, seed: u64) -> Polygon {
        let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64)
        };
        let mut ang: Vec<f64> = (0..n).map(|_| rnd() * std::f64::consts::TAU).collect();
        ang.sort_by(f64::total_cmp);
        let v = ang
            .iter()
            .map(|&a| {
                let r = 1.0 + 2.0 * rnd();
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        Polygon::new(v).expect("simple star")
    }

    fn all(part: &Polygon, fast: bool) -> Vec<FormGrasp> {
        let mut out = Vec::new();
        let opts = SecondOrderOptions { fast_routines: fast, ..Default::default() };
        enumerate_second_order_polygon(part, opts, |g| {
            out.push(g);
            Ok(())
        }, |_, _| true)
        .unwrap();
        out
    }

    fn keyset(gs: &[FormGrasp]) -> Vec<Vec<Feature>> {
        let mut k: Vec<Vec<Feature>> = gs.iter().map(|g| g.features.clone()).collect();
        k.sort();
        k
    }

    #[test]
    fn search_equals_every_candidate_and_witnesses_hold() {
        let mut parts: Vec<Polygon> = (0..30).map(|s| star(8 + (s as usize % 5) * 6, s)).collect();
        // a clockwise copy, a far copy, a tiny copy
        let base = star(20, 99);
        let mut cw = base.vertices().to_vec();
        cw.reverse();
        parts.push(Polygon::new(cw).unwrap());
        parts.push(Polygon::new(base.vertices().iter().map(|p| [p[0] + 1e9, p[1] - 1e9]).collect()).unwrap());
        parts.push(Polygon::new(base.vertices().iter().map(|p| [p[0] * 1e-9, p[1] * 1e-9]).collect()).unwrap());
        // integer stars (exact degeneracies: parallel edges, collinear vertices, ties)
        for s in 0..12u64 {
            let b = star(10 + (s as usize % 4) * 5, 1000 + s);
            let v: Vec<[f64; 2]> = b.vertices().iter().map(|p| [(p[0] * 4.0).round(), (p[1] * 4.0).round()]).collect();
            if let Ok(p) = Polygon::new(v) {
                parts.push(p);
            }
        }
        // a saw comb, a rectilinear comb, a triangle
        let mut saw = vec![[0.0, -1.0], [16.0, -1.0]];
        for k in 0..8 {
            let x = 16.0 - 2.0 * k as f64;
            saw.push([x, 0.0]);
            saw.push([x - 0.5, 3.0]);
        }
        saw.push([0.0, 0.0]);
        parts.push(Polygon::new(saw).unwrap());
        let mut comb = vec![[0.0, 0.0], [9.0, 0.0], [9.0, 3.0]];
        for k in 0..4 {
            let x = 9.0 - 2.0 * k as f64 - 1.0;
            comb.extend([[x, 3.0], [x, 1.0], [x - 1.0, 1.0], [x - 1.0, 3.0]]);
        }
        comb.push([0.0, 3.0]);
        let comb = Polygon::new(comb).unwrap();
        assert!(all(&comb, true).is_empty(), "axis-parallel normals admit no CSU triple or Lemma 6.5 pair");
        let tri = Polygon::new(vec![[0.0, 0.0], [5.0, 0.1], [-3.0, 1.0]]).unwrap();
        let t = all(&tri, true);
        assert_eq!(t.len(), 1, "a triangle is held by its three edges, and only so");
        parts.push(tri);
        let mut total = 0;
        for part in &parts {
            let fast = all(part, true);
            let slow = all(part, false);
            assert_eq!(keyset(&fast), keyset(&slow));
            let c = count_second_order_polygon_progress(part, SecondOrderOptions::default(), |_, _| true).unwrap();
            assert_eq!(c.values().sum::<u64>() as usize, fast.len());
            total += fast.len();
            for g in fast.iter().take(200) {
                let v = check_grasp(part, &g.witness, None, CheckOptions::default()).unwrap();
                assert_eq!(v.second_order, Some(true), "{:?}", g.features);
                assert!(!v.form_closure);
            }
        }
        eprintln!("second-order total {total}");
        assert!(total > 100);
    }
}
