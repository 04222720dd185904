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

/// The circuit weights `l` of three directions and whether the normals positively span
/// the plane with triangular supporting lines through `a` (`Some((verdict, sign of l))`
/// when every sign it needs is certain in `R`).
fn circuit_eval<R: Ring>(a: &[[R; 2]; 3], d: &[[R; 2]; 3]) -> Option<(bool, Sign, [R; 3])> {
    // Normals positively span the plane: the circuit weights share one sign.
    let l = [cross(&d[1], &d[2]), cross(&d[2], &d[0]), cross(&d[0], &d[1])];
    let s0 = l[0].certain_sign()?;
    if s0.is_zero() {
        return Some((false, s0, l));
    }
    for li in &l[1..] {
        if li.certain_sign()? != s0 {
            return Some((false, s0, l));
        }
    }
    // Triangular: sum l_i c_i has the sign opposite to the weights (c_i = n_i . a_i).
    let mut total = R::from_f64(0.0);
    for i in 0..3 {
        total = total.add(&l[i].mul(&cross(&d[i], &a[i])));
    }
    Some((total.certain_sign()?.times(s0) == Sign::Negative, s0, l))
}

/// `Some(verdict)` when every sign it needs is certain in `R`.
fn csu_eval<R: Ring>(s: [Seg; 3]) -> Option<bool> {
    let a: [[R; 2]; 3] = s.map(|g| pt::<R>(g.a));
    let b: [[R; 2]; 3] = s.map(|g| pt::<R>(g.b));
    let d: [[R; 2]; 3] = [0, 1, 2].map(|i| sub(&b[i], &a[i]));
    let (ok, s0, l) = circuit_eval(&a, &d)?;
    if !ok {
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

/// Exactly: do the normals of three contacts positively span the plane, and do their
/// supporting lines form a triangular triple?
fn circuit_triangular(s: [Seg; 3]) -> bool {
    fn eval<R: Ring>(s: [Seg; 3]) -> Option<bool> {
        let a: [[R; 2]; 3] = s.map(|g| pt::<R>(g.a));
        let d: [[R; 2]; 3] = [0, 1, 2].map(|i| sub(&pt::<R>(s[i].b), &a[i]));
        Some(circuit_eval(&a, &d)?.0)
    }
    eval::<Approx>(s).unwrap_or_else(|| eval::<Dyadic>(s).expect("the exact kernel always decides"))
}

/// One contact's condition on the point where the lines of force meet: `lo < d.P < hi`
/// inside an edge's open slab, `d.P = d.w` on a vertex contact's line.
struct Slab {
    d: [Dyadic; 2],
    lo: Dyadic,
    hi: Dyadic,
    at: Option<[Dyadic; 2]>,
}

fn slab_of(g: &Geometry<'_>, c: Cf) -> Slab {
    let sg = g.cf_seg(c);
    let a = pt::<Dyadic>(sg.a);
    let d = sub(&pt::<Dyadic>(sg.b), &a);
    match c {
        Cf::Edge(_) => {
            let lo = dot(&d, &a);
            let hi = dot(&d, &pt::<Dyadic>(sg.b));
            Slab { d, lo, hi, at: None }
        }
        Cf::Vc(cv, _) => {
            let w = pt::<Dyadic>(g.vpoint(cv));
            let v = dot(&d, &w);
            Slab { d, lo: v.clone(), hi: v, at: Some(w) }
        }
    }
}

/// Exactly: the rational point where the lines of force of three contacts (at least one a
/// vertex contact) can meet, as `(x, y, w)` with `w > 0`, or `None` if they cannot. With
/// two or three vertex contacts the point is fixed; with one, it is the midpoint of the
/// open interval of the vertex contact's line inside both slabs.
fn meeting_point(g: &Geometry<'_>, cs: [Cf; 3]) -> Option<([Dyadic; 3], f64)> {
    let slabs: Vec<Slab> = cs.iter().map(|&c| slab_of(g, c)).collect();
    let eqs: Vec<&Slab> = slabs.iter().filter(|s| s.at.is_some()).collect();
    let free: Vec<&Slab> = slabs.iter().filter(|s| s.at.is_none()).collect();
    match eqs.len() {
        1 => {
            let e = eqs[0];
            let w = e.at.as_ref().expect("vertex contact");
            let m = [e.d[1].neg(), e.d[0].clone()];
            // s in (num/den, num/den) for each slab, den > 0
            let mut lows: Vec<(Dyadic, Dyadic)> = Vec::new();
            let mut highs: Vec<(Dyadic, Dyadic)> = Vec::new();
            for f in &free {
                let k = dot(&f.d, &m);
                let base = dot(&f.d, w);
                match k.sign() {
                    Sign::Zero => {
                        if !(base.sub(&f.lo).sign() == Sign::Positive && f.hi.sub(&base).sign() == Sign::Positive) {
                            return None;
                        }
                    }
                    Sign::Positive => {
                        lows.push((f.lo.sub(&base), k.clone()));
                        highs.push((f.hi.sub(&base), k));
                    }
                    Sign::Negative => {
                        lows.push((base.sub(&f.hi), k.neg()));
                        highs.push((base.sub(&f.lo), k.neg()));
                    }
                }
            }
            for l in &lows {
                for h in &highs {
                    if l.0.mul(&h.1).sub(&h.0.mul(&l.1)).sign() != Sign::Negative {
                        return None;
                    }
                }
            }
            // The midpoint of (max low, min high) (the whole line cannot be: the normals
            // span, so some slab crosses it).
            let pick = |v: &[(Dyadic, Dyadic)], want_max: bool| -> Option<(Dyadic, Dyadic)> {
                let mut best: Option<(Dyadic, Dyadic)> = None;
                for x in v {
                    best = Some(match best {
                        None => x.clone(),
                        Some(b) => {
                            let gt = x.0.mul(&b.1).sub(&b.0.mul(&x.1)).sign() == Sign::Positive;
                            if gt == want_max {
                                x.clone()
                            } else {
                                b
                            }
                        }
                    });
                }
                best
            };
            let (lo, hi) = (pick(&lows, true)?, pick(&highs, false)?);
            // s = (lo.0/lo.1 + hi.0/hi.1) / 2 = num / den
            let num = lo.0.mul(&hi.1).add(&hi.0.mul(&lo.1));
            let den = lo.1.mul(&hi.1).mul(&Dyadic::from_f64(2.0));
            let x = w[0].mul(&den).add(&m[0].mul(&num));
            let y = w[1].mul(&den).add(&m[1].mul(&num));
            // half the length of the interval, in the part's length unit
            let half = (hi.0.to_f64() / hi.1.to_f64() - lo.0.to_f64() / lo.1.to_f64()) / 2.0
                * m[0].to_f64().hypot(m[1].to_f64());
            Some(([x, y, den], half.max(0.0)))
        }
        2 | 3 => {
            let (u, v) = (eqs[0], eqs[1]);
            let mut det = cross(&u.d, &v.d);
            if det.sign().is_zero() {
                return None;
            }
            let mut x = u.lo.mul(&v.d[1]).sub(&u.d[1].mul(&v.lo));
            let mut y = u.d[0].mul(&v.lo).sub(&v.d[0].mul(&u.lo));
            if det.sign() == Sign::Negative {
                det = det.neg();
                x = x.neg();
                y = y.neg();
            }
            let rest = if eqs.len() == 3 { eqs[2] } else { free[0] };
            let proj = rest.d[0].mul(&x).add(&rest.d[1].mul(&y));
            let ok = if rest.at.is_some() {
                proj.sub(&rest.lo.mul(&det)).sign().is_zero()
            } else {
                proj.sub(&rest.lo.mul(&det)).sign() == Sign::Positive
                    && proj.sub(&rest.hi.mul(&det)).sign() == Sign::Negative
            };
            if ok {
                Some(([x, y, det], 0.0))
            } else {
                None
            }
        }
        _ => None,
    }
}

/// Exactly: can the lines of force of three contacts be concurrent with positively
/// spanning normals and triangular supporting lines (the CSU condition of Lemma 6.1 for
/// contacts; a vertex contact's slab is its fixed line)?
fn csu_contacts(g: &Geometry<'_>, cs: [Cf; 3]) -> bool {
    if let [Cf::Edge(i), Cf::Edge(j), Cf::Edge(k)] = cs {
        return csu_edges(g, i, j, k);
    }
    circuit_triangular(cs.map(|c| g.cf_seg(c))) && meeting_point(g, cs).is_some()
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
    if n.e == 0.0 && d.e == 0.0 && (n.v == 0.0 || n.v.abs() > 1e-270) && q.mul_add(d.v, -n.v) == 0.0 {
        // An exact quotient (integer data): ties between such values are decided here.
        return Iv { lo: q, hi: q };
    }
    // |N/D - n/d| <= (e_n + |n/d| e_d) / (|d| - e_d), plus the rounding of q itself.
    let qa = q.abs() * (1.0 + 1.0e-15);
    let err = ((n.e + qa * d.e) / (d.v.abs() - d.e)) * (1.0 + 1.0e-12) + q.abs() * 4.0e-16 + 1.0e-300;
    if !err.is_finite() {
        return WHOLE;
    }
    Iv { lo: q - err * (1.0 + 1.0e-12), hi: q + err * (1.0 + 1.0e-12) }
}

/// A contact feature: an edge (a finger anywhere inside it), or one of the two contacts of
/// a finger at a concave vertex (the vertex against one of its edges): `Vc(cv, edge)`,
/// `cv` an index into `Geometry::verts`. A contact's line of force is fixed: its "slab"
/// is that line.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Cf {
    Edge(usize),
    Vc(usize, usize),
}

impl Geometry<'_> {
    fn cf_seg(&self, c: Cf) -> Seg {
        match c {
            Cf::Edge(e) | Cf::Vc(_, e) => self.segs[e],
        }
    }

    fn vpoint(&self, cv: usize) -> [f64; 2] {
        self.part.vertex(self.verts[cv].0)
    }

    /// The two points whose normal lines bound the contact's slab (equal for a vertex).
    fn cf_ends(&self, c: Cf) -> ([f64; 2], [f64; 2]) {
        match c {
            Cf::Edge(e) => (self.segs[e].a, self.segs[e].b),
            Cf::Vc(cv, _) => {
                let p = self.vpoint(cv);
                (p, p)
            }
        }
    }

    /// The two contacts of a vertex finger.
    fn contacts(&self, cv: usize) -> [Cf; 2] {
        let (_, a, b) = self.verts[cv];
        [Cf::Vc(cv, a), Cf::Vc(cv, b)]
    }
}

/// The six frame coordinates of contact `y` for the search from `base`, or `None` when `y`
/// is parallel to the base's edge. `Some((in_l, coords))` with coordinates
/// `[a, b, l0, r0, l1, r1]`. A vertex contact as `y` has `l = r` (its slab is a line); a
/// vertex contact as the base has `s0 = s1` (the normal line at the vertex).
fn frame_coords(g: &Geometry<'_>, base: Cf, y: Cf) -> Option<(bool, [Iv; 6])> {
    let se = g.cf_seg(base);
    let sy = g.cf_seg(y);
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
        None => seg_cross(sy, se),
    };
    if side.is_zero() {
        return None;
    }
    let in_l = side == Sign::Positive;
    let (pa, pb) = g.cf_ends(y);
    let (xa, ya) = frame(pa);
    let (xb, yb) = frame(pb);
    let (xl, yl) = frame(sy.a); // a point of the supporting line
    let slope = div(ddy, ddx);
    let icpt = div(yl.mul(ddx).add(ddy.mul(xl).neg()), ddx);
    let ye = dx.mul(dx).add(dy.mul(dy));
    // The base's slab boundaries: Y = 0 and Y = |d|^2, or the normal line at the vertex.
    let (bottom, top) = match base {
        Cf::Edge(_) => (None, Some(ye)),
        Cf::Vc(cv, _) => {
            if g.vpoint(cv) == se.a {
                (None, None)
            } else {
                (Some(ye), Some(ye))
            }
        }
    };
    // Where the slab boundary through (xq, yq) crosses the line Y = y0.
    let cut = |xq: Approx, yq: Approx, y0: Option<Approx>| -> Iv {
        let dyq = match y0 {
            Some(v) => yq.add(v.neg()),
            None => yq,
        };
        div(xq.mul(ddx).add(ddy.mul(dyq)), ddx)
    };
    let (qa0, qb0) = (cut(xa, ya, bottom), cut(xb, yb, bottom));
    let (qa1, qb1) = (cut(xa, ya, top), cut(xb, yb, top));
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

/// Every pair `(i, j)` of indices into `others` (`others[i]` in `L`, `others[j]` in `U`)
/// forming a CSU triple with `base`; with `count_only`, only their number (the pairs
/// vector stays empty).
fn triples_of(g: &Geometry<'_>, base: Cf, others: &[Cf], count_only: bool) -> (u64, Vec<(u32, u32)>) {
    let mut lower = Vec::new();
    let mut upper = Vec::new();
    for (i, &y) in others.iter().enumerate() {
        if let Some((in_l, c)) = frame_coords(g, base, y) {
            if in_l {
                lower.push((i as u32, c));
            } else {
                upper.push((i as u32, c));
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
        let cx = others[*x as usize];
        let whole = tree.search(&q, count_only, |y, certain| {
            if certain || csu_contacts(g, [base, cx, others[y as usize]]) {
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
    /// Sorted position -> index into `segs`.
    order: Vec<usize>,
    /// By index: is the normal in the half-turn `[0, pi)`?
    upper: Vec<bool>,
    segs: Vec<Seg>,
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
        Angles::of(g.segs.clone())
    }

    /// Segments sorted by the angle of their normals, exactly (ties by index).
    fn of(segs: Vec<Seg>) -> Angles {
        use std::cmp::Ordering;
        let n = segs.len();
        let upper: Vec<bool> = segs.iter().map(|&s| seg_upper(s)).collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&i, &j| {
            if upper[i] != upper[j] {
                return if upper[i] { Ordering::Less } else { Ordering::Greater };
            }
            match seg_cross(segs[i], segs[j]) {
                Sign::Positive => Ordering::Less,
                Sign::Negative => Ordering::Greater,
                Sign::Zero => i.cmp(&j),
            }
        });
        Angles { order, upper, segs }
    }

    /// Number of sorted entries whose normal angle is below (or, with `include_equal`, at
    /// most) the angle of the normal of `s`.
    fn position(&self, _g: &Geometry<'_>, s: Seg, up: bool, include_equal: bool) -> usize {
        self.order.partition_point(|&j| {
            if self.upper[j] != up {
                return self.upper[j]; // j in the upper half, s in the lower: j before s
            }
            match seg_cross(self.segs[j], s) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => include_equal,
            }
        })
    }

    /// The entries whose normal lies strictly on `side` of the normal of `dir`
    /// (`sign(n_dir x n) == side`): one open half-turn, at most two runs of the order.
    fn half_turn(&self, g: &Geometry<'_>, dir: Seg, side: Sign) -> impl Iterator<Item = usize> + '_ {
        let rev = Seg { a: dir.b, b: dir.a };
        let (from, to) = if side == Sign::Positive { (dir, rev) } else { (rev, dir) };
        let lo = self.position(g, from, seg_upper(from), true);
        let hi = self.position(g, to, seg_upper(to), false);
        let n = self.order.len();
        let (r1, r2) = if lo <= hi { (lo..hi, 0..0) } else { (lo..n, 0..hi) };
        r1.chain(r2).map(move |p| self.order[p])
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
    // In lowest terms (the records print the fraction).
    let g = num_integer::Integer::gcd(&n, &d);
    let (n, d) = if g > BigInt::from(1) { (n / &g, d / &g) } else { (n, d) };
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

/// Half-planes `u . p > c` of the three open slabs (floats, in coordinates relative to
/// `o`), the best-conditioned pair of slabs first.
fn slab_halfplanes(s: &[Seg; 3], o: [f64; 2]) -> Vec<([f64; 2], f64)> {
    let dirs: Vec<[f64; 2]> = s.iter().map(|g| [g.b[0] - g.a[0], g.b[1] - g.a[1]]).collect();
    let sin = |i: usize, j: usize| {
        let (a, b) = (dirs[i], dirs[j]);
        (a[0] * b[1] - a[1] * b[0]).abs() / (a[0].hypot(a[1]) * b[0].hypot(b[1]))
    };
    let order = [[0, 1, 2], [0, 2, 1], [1, 2, 0]]
        .into_iter()
        .max_by(|x, y| sin(x[0], x[1]).total_cmp(&sin(y[0], y[1])))
        .expect("three pairs");
    let mut hp = Vec::with_capacity(6);
    for &k in &order {
        let g = &s[k];
        let d = dirs[k];
        let (a, b) = ([g.a[0] - o[0], g.a[1] - o[1]], [g.b[0] - o[0], g.b[1] - o[1]]);
        hp.push((d, d[0] * a[0] + d[1] * a[1]));
        hp.push(([-d[0], -d[1]], -(d[0] * b[0] + d[1] * b[1])));
    }
    hp
}

/// Centre and radius of the largest disc inside the slab region (floats).
fn chebyshev(hp: &[([f64; 2], f64)]) -> Option<([f64; 2], f64)> {
    let mut best: Option<([f64; 2], f64)> = None;
    let m = hp.len();
    let norm: Vec<f64> = hp.iter().map(|h| h.0[0].hypot(h.0[1])).collect();
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                // u . p - |u| r = c for the three constraints
                let row = |x: usize| [hp[x].0[0], hp[x].0[1], -norm[x], hp[x].1];
                let (a, b, c) = (row(i), row(j), row(k));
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
                let ok = hp.iter().zip(&norm).all(|(h, &nu)| {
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

/// Exactly: is the double point `c` inside the open slab of `s`?
fn in_slab_point(s: Seg, c: [f64; 2]) -> bool {
    fn eval<R: Ring>(s: Seg, c: [f64; 2]) -> Option<bool> {
        let a = pt::<R>(s.a);
        let b = pt::<R>(s.b);
        let d = sub(&b, &a);
        let p = pt::<R>(c);
        Some(
            dot(&d, &sub(&p, &a)).certain_sign()? == Sign::Positive
                && dot(&d, &sub(&p, &b)).certain_sign()? == Sign::Negative,
        )
    }
    eval::<Approx>(s, c).unwrap_or_else(|| {
        in_slab(s, &Dyadic::from_f64(c[0]), &Dyadic::from_f64(c[1]), &Dyadic::one())
    })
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
        return FormGrasp { features, redundant: false, witness: Vec::new(), meet: None, region: None };
    }
    let s = [g.segs[tr[0]], g.segs[tr[1]], g.segs[tr[2]]];
    let o = s[0].a;
    let hp = slab_halfplanes(&s, o);
    // The centre of the largest disc, rounded to the coarsest power-of-two grid that keeps
    // it within half the radius (shorter exact fractions for the fingers).
    let centre = chebyshev(&hp).map(|(c, r)| {
        let step = 2f64.powi((r / 4.0).log2().floor() as i32);
        let snap = |x: f64, o: f64| {
            let y = x + o;
            if step.is_finite() && step > 0.0 { (y / step).round() * step } else { y }
        };
        let s = [snap(c[0], o[0]), snap(c[1], o[1])];
        (if s[0].is_finite() && s[1].is_finite() { s } else { [c[0] + o[0], c[1] + o[1]] }, r)
    });
    let (x, y, w, point) = match centre {
        Some((c, _)) if s.iter().all(|&sg| in_slab_point(sg, c)) =>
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
    let local = [point[0] - o[0], point[1] - o[1]];
    let radius = hp
        .iter()
        .map(|(u, c)| (u[0] * local[0] + u[1] * local[1] - c) / u[0].hypot(u[1]))
        .fold(f64::INFINITY, f64::min)
        .max(0.0);
    let meet = Meet { via: Via::Concurrent, point, area: region_area(&hp), radius, clearance: clear };
    FormGrasp { features, redundant: false, witness, meet: Some(Box::new(meet)), region: None }
}

// ---------------------------------------------------------------------------------------
// beyond the thesis: every other combination of two or three fingers with a vertex
// ---------------------------------------------------------------------------------------

/// Exactly: are the two segments antiparallel?
fn antiparallel(p: Seg, q: Seg) -> bool {
    fn eval<R: Ring>(p: Seg, q: Seg) -> Option<bool> {
        let dp = sub(&pt::<R>(p.b), &pt::<R>(p.a));
        let dq = sub(&pt::<R>(q.b), &pt::<R>(q.a));
        if !cross(&dp, &dq).certain_sign()?.is_zero() {
            return Some(false);
        }
        Some(dot(&dp, &dq).certain_sign()? == Sign::Negative)
    }
    eval::<Approx>(p, q).unwrap_or_else(|| eval::<Dyadic>(p, q).expect("exact"))
}

/// Exactly: do two contacts pinch the part (antiparallel normals on one line, squeezing
/// it between them) for some placement?
fn pinch(g: &Geometry<'_>, c1: Cf, c2: Cf) -> bool {
    let (s1, s2) = (g.cf_seg(c1), g.cf_seg(c2));
    if !antiparallel(s1, s2) {
        return false;
    }
    fn eval<R: Ring>(g: &Geometry<'_>, c1: Cf, c2: Cf) -> Option<bool> {
        let (s1, s2) = (g.cf_seg(c1), g.cf_seg(c2));
        let a1 = pt::<R>(s1.a);
        let d1 = sub(&pt::<R>(s1.b), &a1);
        let a2 = pt::<R>(s2.a);
        let d2 = sub(&pt::<R>(s2.b), &a2);
        let pos = |x: R| -> Option<bool> { Some(x.certain_sign()? == Sign::Positive) };
        Some(match (c1, c2) {
            (Cf::Edge(_), Cf::Edge(_)) => {
                let b1 = pt::<R>(s1.b);
                let b2 = pt::<R>(s2.b);
                pos(dot(&d1, &b1).sub(&dot(&d1, &b2)))?
                    && pos(dot(&d1, &a2).sub(&dot(&d1, &a1)))?
                    && pos(cross(&d1, &sub(&a2, &a1)))?
            }
            (Cf::Vc(cv, _), Cf::Edge(_)) | (Cf::Edge(_), Cf::Vc(cv, _)) => {
                let (ae, de, be) = if matches!(c1, Cf::Edge(_)) {
                    (a1, d1, pt::<R>(s1.b))
                } else {
                    (a2, d2, pt::<R>(s2.b))
                };
                let p = pt::<R>(g.vpoint(cv));
                pos(dot(&de, &sub(&p, &ae)))? && pos(dot(&de, &sub(&be, &p)))? && pos(cross(&de, &sub(&p, &ae)))?
            }
            (Cf::Vc(v, _), Cf::Vc(w, _)) => {
                let rel = sub(&pt::<R>(g.vpoint(w)), &pt::<R>(g.vpoint(v)));
                dot(&d1, &rel).certain_sign()?.is_zero() && pos(cross(&d1, &rel))?
            }
        })
    }
    eval::<Approx>(g, c1, c2).unwrap_or_else(|| eval::<Dyadic>(g, c1, c2).expect("exact"))
}

/// Exactly: is `p` on the line of force of the vertex contact `c` (its edge's normal line
/// through its vertex)?
fn on_line(g: &Geometry<'_>, p: [f64; 2], c: Cf) -> bool {
    let Cf::Vc(cv, _) = c else { return false };
    let sg = g.cf_seg(c);
    let w = g.vpoint(cv);
    fn eval<R: Ring>(sg: Seg, w: [f64; 2], p: [f64; 2]) -> R {
        let d = sub(&pt::<R>(sg.b), &pt::<R>(sg.a));
        dot(&d, &sub(&pt::<R>(p), &pt::<R>(w)))
    }
    eval::<Approx>(sg, w, p).certain_sign().unwrap_or_else(|| eval::<Dyadic>(sg, w, p).sign()).is_zero()
}

/// What a candidate combination holds the part by, to build its witness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Src {
    // (in the order of preference when a combination is found more than once)
    Form(u32),
    Csu([CfKey; 3]),
    Pinch(CfKey, CfKey),
}

/// `Cf` with an order (for sorting candidates).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct CfKey(u32, u32);

fn key_of(c: Cf) -> CfKey {
    match c {
        Cf::Edge(e) => CfKey(u32::MAX, e as u32),
        Cf::Vc(cv, e) => CfKey(cv as u32, e as u32),
    }
}

fn cf_of(k: CfKey) -> Cf {
    if k.0 == u32::MAX {
        Cf::Edge(k.1 as usize)
    } else {
        Cf::Vc(k.0 as usize, k.1 as usize)
    }
}

#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Cand {
    /// Sorted features (the first `len`).
    f: [Feature; 3],
    len: u8,
    src: Src,
}

impl Cand {
    fn features(&self) -> &[Feature] {
        &self.f[..self.len as usize]
    }
}

fn feature_of(g: &Geometry<'_>, c: Cf) -> Feature {
    match c {
        Cf::Edge(e) => Feature::Edge(e),
        Cf::Vc(cv, _) => Feature::Vertex(g.verts[cv].0),
    }
}

fn cand(features: &[Feature], src: Src) -> Cand {
    let mut f = [features[0]; 3];
    f[..features.len()].copy_from_slice(features);
    f[..features.len()].sort_unstable();
    Cand { f, len: features.len() as u8, src }
}

/// Strict sides of the normals of `others` relative to the line of the normal of `u`:
/// (some strictly positive, some strictly negative).
fn sides(u: Seg, others: &[Seg]) -> (bool, bool) {
    let mut s = (false, false);
    for &o in others {
        match seg_cross(u, o) {
            Sign::Positive => s.0 = true,
            Sign::Negative => s.1 = true,
            Sign::Zero => {}
        }
    }
    s
}

/// The admitted pairs and the candidate triples that contain a concave vertex.
struct VertexTypes {
    /// Minimal two-vertex combinations (sorted vertex indices) with their source.
    pairs: Vec<Cand>,
    /// Candidate three-finger combinations with a vertex (not yet filtered for
    /// minimality, possibly repeated).
    triples: Vec<Cand>,
}

fn vertex_types(g: &Geometry<'_>, ang: &Angles, form: &[(Vec<Feature>, Vec<Finger>)]) -> VertexTypes {
    let n = g.segs.len();
    let m = g.verts.len();
    let segs_of = |cv: usize| {
        let (_, a, b) = g.verts[cv];
        [g.segs[a], g.segs[b]]
    };
    // Two vertices: concurrent normals (a line of one vertex through the other), pinches.
    let per_v: Vec<(Vec<Cand>, Vec<(Cf, Cf)>)> = (0..m)
        .into_par_iter()
        .map(|v| {
            let mut pairs = Vec::new();
            let mut pinches = Vec::new();
            let pv = g.vpoint(v);
            for w in v + 1..m {
                let pw = g.vpoint(w);
                let mut found = false;
                for (x, y, p) in [(v, w, pv), (w, v, pw)] {
                    for z in g.contacts(y) {
                        if !found && on_line(g, p, z) {
                            let [c1, c2] = g.contacts(x);
                            if csu_contacts(g, [c1, c2, z]) {
                                let k = [key_of(c1), key_of(c2), key_of(z)];
                                pairs.push(cand(
                                    &[Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0)],
                                    Src::Csu(k),
                                ));
                                found = true;
                            }
                        }
                    }
                }
                for c1 in g.contacts(v) {
                    for c2 in g.contacts(w) {
                        if pinch(g, c1, c2) {
                            let all = [segs_of(v), segs_of(w)].concat();
                            let (p, q) = sides(g.cf_seg(c1), &all);
                            if p && q {
                                if !found {
                                    pairs.push(cand(
                                        &[Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0)],
                                        Src::Pinch(key_of(c1), key_of(c2)),
                                    ));
                                    found = true;
                                }
                            } else {
                                pinches.push((c1, c2));
                            }
                        }
                    }
                }
            }
            (pairs, pinches)
        })
        .collect();
    let mut pairs: Vec<Cand> = Vec::new();
    let mut vv_pinches: Vec<(Cf, Cf)> = Vec::new();
    for (p, q) in per_v {
        pairs.extend(p);
        vv_pinches.extend(q);
    }
    for (i, (fs, _)) in form.iter().enumerate() {
        if fs.len() == 2 {
            pairs.push(cand(fs, Src::Form(i as u32)));
        }
    }
    pairs.sort();
    pairs.dedup_by(|a, b| a.features() == b.features());

    // Three fingers with a vertex.
    let mut triples: Vec<Cand> = Vec::new();
    // The vertex contacts sorted by the angle of their normals, and their vertices.
    let cowner: Vec<usize> = (0..m).flat_map(|v| [v, v]).collect();
    let cang = Angles::of((0..m).flat_map(segs_of).collect());
    // (1) concurrent normals of a vertex contact and two more contacts (not all three
    // vertex contacts): the dominance search from each vertex contact.
    let found: Vec<Vec<Cand>> = (0..m)
        .into_par_iter()
        .map(|v| {
            let mut out = Vec::new();
            let mut others: Vec<Cf> = (0..n).map(Cf::Edge).collect();
            for w in v + 1..m {
                others.extend(g.contacts(w));
            }
            for base in g.contacts(v) {
                let (_, prs) = triples_of(g, base, &others, false);
                for (i, j) in prs {
                    let (c1, c2) = (others[i as usize], others[j as usize]);
                    if matches!((c1, c2), (Cf::Vc(..), Cf::Vc(..))) {
                        continue;
                    }
                    let fs = [feature_of(g, base), feature_of(g, c1), feature_of(g, c2)];
                    out.push(cand(&fs, Src::Csu([key_of(base), key_of(c1), key_of(c2)])));
                }
            }
            // (2) three vertex contacts, one per vertex, concurrent: crossings along the
            // base contact's line, grouped where their intervals overlap.
            let pv = pt::<Approx>(g.vpoint(v));
            for base in g.contacts(v) {
                let sb = g.cf_seg(base);
                let db = sub(&pt::<Approx>(sb.b), &pt::<Approx>(sb.a));
                let mb = [db[1].neg(), db[0]];
                let mut cr: Vec<(Iv, Cf)> = Vec::new();
                for w in v + 1..m {
                    let pw = pt::<Approx>(g.vpoint(w));
                    for c in g.contacts(w) {
                        let s = g.cf_seg(c);
                        let d = sub(&pt::<Approx>(s.b), &pt::<Approx>(s.a));
                        let k = dot(&d, &mb);
                        if k.sign() == Some(Sign::Zero) {
                            continue;
                        }
                        cr.push((div(dot(&d, &sub(&pw, &pv)), k), c));
                    }
                }
                cr.sort_by(|a, b| a.0.lo.total_cmp(&b.0.lo));
                let mut i = 0;
                while i < cr.len() {
                    let mut hi = cr[i].0.hi;
                    let mut j = i + 1;
                    while j < cr.len() && cr[j].0.lo <= hi {
                        hi = hi.max(cr[j].0.hi);
                        j += 1;
                    }
                    // Only contacts on opposite sides of the base normal can span with it.
                    let (mut plus, mut minus) = (Vec::new(), Vec::new());
                    for x in i..j {
                        match seg_cross(sb, g.cf_seg(cr[x].1)) {
                            Sign::Positive => plus.push(x),
                            Sign::Negative => minus.push(x),
                            Sign::Zero => {}
                        }
                    }
                    // ... and then only pairs with n1 x n2 > 0 (the three normals span).
                    let mang = Angles::of(minus.iter().map(|&y| g.cf_seg(cr[y].1)).collect());
                    for &x in &plus {
                        for y in mang.half_turn(g, g.cf_seg(cr[x].1), Sign::Positive).map(|k| minus[k]) {
                            let (c1, c2) = (cr[x].1, cr[y].1);
                            let (Cf::Vc(w1, _), Cf::Vc(w2, _)) = (c1, c2) else { continue };
                            if w1 != w2 && csu_contacts(g, [base, c1, c2]) {
                                let fs = [feature_of(g, base), feature_of(g, c1), feature_of(g, c2)];
                                out.push(cand(&fs, Src::Csu([key_of(base), key_of(c1), key_of(c2)])));
                            }
                        }
                    }
                    i = j;
                }
            }
            out
        })
        .collect();
    for f in found {
        triples.extend(f);
    }
    // (3) two antiparallel edges pinching, a vertex whose normals straddle their line.
    let mut class_start = vec![0usize];
    for p in 1..n {
        let (i, j) = (ang.order[p - 1], ang.order[p]);
        if ang.upper[i] != ang.upper[j] || !seg_cross(g.segs[i], g.segs[j]).is_zero() {
            class_start.push(p);
        }
    }
    class_start.push(n);
    let rev = |s: Seg| Seg { a: s.b, b: s.a };
    for c in 0..class_start.len() - 1 {
        let first = ang.order[class_start[c]];
        let r = rev(g.segs[first]);
        let pos = ang.position(g, r, seg_upper(r), false);
        if pos >= n || !antiparallel(g.segs[first], g.segs[ang.order[pos]]) {
            continue;
        }
        let d = class_start.partition_point(|&x| x <= pos) - 1;
        if d <= c {
            continue; // each pair of classes once
        }
        let straddling: Vec<usize> = (0..m)
            .filter(|&v| {
                let (p, q) = sides(g.segs[first], &segs_of(v));
                p && q
            })
            .collect();
        if straddling.is_empty() {
            continue;
        }
        for &e1 in &ang.order[class_start[c]..class_start[c + 1]] {
            for &e2 in &ang.order[class_start[d]..class_start[d + 1]] {
                if pinch(g, Cf::Edge(e1), Cf::Edge(e2)) {
                    for &v in &straddling {
                        let fs = [Feature::Edge(e1), Feature::Edge(e2), Feature::Vertex(g.verts[v].0)];
                        triples.push(cand(&fs, Src::Pinch(key_of(Cf::Edge(e1)), key_of(Cf::Edge(e2)))));
                    }
                }
            }
        }
    }
    // (4) a vertex contact pinching with an edge, and a third finger on the other side.
    let ve: Vec<Vec<Cand>> = (0..m)
        .into_par_iter()
        .map(|v| {
            let mut out = Vec::new();
            let [ca, cb] = g.contacts(v);
            for (c, other) in [(ca, cb), (cb, ca)] {
                let sc = g.cf_seg(c);
                let so = g.cf_seg(other);
                let r = rev(sc);
                let lo = ang.position(g, r, seg_upper(r), false);
                let hi = ang.position(g, r, seg_upper(r), true);
                let want = seg_cross(sc, so).flip();
                for &e in &ang.order[lo..hi] {
                    if !pinch(g, c, Cf::Edge(e)) {
                        continue;
                    }
                    let src = Src::Pinch(key_of(c), key_of(Cf::Edge(e)));
                    for e2 in ang.half_turn(g, sc, want) {
                        let fs = [Feature::Vertex(g.verts[v].0), Feature::Edge(e), Feature::Edge(e2)];
                        out.push(cand(&fs, src));
                    }
                    let mut last = usize::MAX;
                    let mut ws: Vec<usize> = cang.half_turn(g, sc, want).map(|k| cowner[k]).collect();
                    ws.sort_unstable();
                    for w in ws {
                        if w != v && w != last {
                            let fs = [Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0), Feature::Edge(e)];
                            out.push(cand(&fs, src));
                        }
                        last = w;
                    }
                }
            }
            out
        })
        .collect();
    for f in ve {
        triples.extend(f);
    }
    // (5) two vertex contacts pinching whose other normals lie on one side: a third finger
    // with a normal on the other side.
    for &(c1, c2) in &vv_pinches {
        let (Cf::Vc(v, _), Cf::Vc(w, _)) = (c1, c2) else { continue };
        let sc = g.cf_seg(c1);
        let all = [segs_of(v), segs_of(w)].concat();
        let (p, _) = sides(sc, &all);
        let want = if p { Sign::Negative } else { Sign::Positive };
        let (fv, fw) = (Feature::Vertex(g.verts[v].0), Feature::Vertex(g.verts[w].0));
        let src = Src::Pinch(key_of(c1), key_of(c2));
        for e in ang.half_turn(g, sc, want) {
            triples.push(cand(&[fv, fw, Feature::Edge(e)], src));
        }
        let mut zs: Vec<usize> = cang.half_turn(g, sc, want).map(|k| cowner[k]).collect();
        zs.sort_unstable();
        zs.dedup();
        for z in zs {
            if z != v && z != w {
                triples.push(cand(&[fv, fw, Feature::Vertex(g.verts[z].0)], src));
            }
        }
    }
    // (6) form closure with three fingers.
    for (i, (fs, _)) in form.iter().enumerate() {
        if fs.len() == 3 {
            triples.push(cand(fs, Src::Form(i as u32)));
        }
    }
    VertexTypes { pairs, triples }
}

/// Does a three-finger candidate contain an admitted pair?
fn redundant_triple(fs: &[Feature], l65: &std::collections::HashSet<(usize, usize)>, vv: &std::collections::HashSet<(usize, usize)>) -> bool {
    for i in 0..fs.len() {
        for j in i + 1..fs.len() {
            match (fs[i], fs[j]) {
                (Feature::Edge(e), Feature::Vertex(v)) | (Feature::Vertex(v), Feature::Edge(e)) => {
                    if l65.contains(&(v, e)) {
                        return true;
                    }
                }
                (Feature::Vertex(v), Feature::Vertex(w)) => {
                    if v == w || vv.contains(&(v.min(w), v.max(w))) {
                        return true;
                    }
                }
                _ => {}
            }
        }
    }
    false
}

/// How a multiset of features (validated, at most three fingers) can hold the part to
/// second order, decided directly from the criterion (see docs/theory.md): some three
/// contacts with concurrent lines of force (CSU), or a pinching pair of contacts with
/// normals that span the plane, or form closure. `None` when it cannot. The
/// brute-force baseline of the searches; [`Src::Form`] with `u32::MAX` asks for the
/// form-closure witness.
fn admits_combo(g: &Geometry<'_>, fs: &[Feature]) -> Option<Src> {
    let mut cs: Vec<(usize, Cf)> = Vec::new(); // (finger, contact)
    for (i, f) in fs.iter().enumerate() {
        match *f {
            Feature::Edge(e) => cs.push((i, Cf::Edge(e))),
            Feature::Vertex(v) => {
                let cv = g.verts.iter().position(|t| t.0 == v)?;
                for c in g.contacts(cv) {
                    cs.push((i, c));
                }
            }
        }
    }
    if fs.len() >= 2 && super::combination::admits_form_closure(g.part, fs) {
        return Some(Src::Form(u32::MAX));
    }
    // Concurrent normals: three contacts of distinct fingers, or both of a vertex and one
    // more.
    for x in 0..cs.len() {
        for y in x + 1..cs.len() {
            for z in y + 1..cs.len() {
                let (fx, fy, fz) = (cs[x].0, cs[y].0, cs[z].0);
                let distinct = fx != fy && fy != fz && fx != fz;
                let vertex_pair = (fx == fy && fy != fz && matches!(cs[x].1, Cf::Vc(..)))
                    || (fy == fz && fx != fy && matches!(cs[y].1, Cf::Vc(..)))
                    || (fx == fz && fx != fy && matches!(cs[x].1, Cf::Vc(..)));
                if (distinct || vertex_pair) && csu_contacts(g, [cs[x].1, cs[y].1, cs[z].1]) {
                    return Some(Src::Csu([key_of(cs[x].1), key_of(cs[y].1), key_of(cs[z].1)]));
                }
            }
        }
    }
    // A pinch, with normals on both sides of its line.
    let all: Vec<Seg> = cs.iter().map(|c| g.cf_seg(c.1)).collect();
    for x in 0..cs.len() {
        for y in x + 1..cs.len() {
            if cs[x].0 != cs[y].0 && pinch(g, cs[x].1, cs[y].1) {
                let (p, q) = sides(g.cf_seg(cs[x].1), &all);
                if p && q {
                    return Some(Src::Pinch(key_of(cs[x].1), key_of(cs[y].1)));
                }
            }
        }
    }
    None
}

/// The candidate loop: every multiset of two or three fingers with a concave vertex,
/// decided by [`admits_combo`]; pairs, then the triples without an admitted pair.
fn vertex_types_loop(g: &Geometry<'_>, max_fingers: usize) -> (Vec<Cand>, Vec<Cand>, Vec<Cand>) {
    let n = g.segs.len();
    let m = g.verts.len();
    let vx = |cv: usize| Feature::Vertex(g.verts[cv].0);
    let mut ve = Vec::new();
    let mut vv = Vec::new();
    for v in 0..m {
        for e in 0..n {
            let fs = vec![Feature::Edge(e), vx(v)];
            if let Some(src) = admits_combo(g, &fs) {
                ve.push(cand(&fs, src));
            }
        }
        for w in v + 1..m {
            let fs = vec![vx(v), vx(w)];
            if let Some(src) = admits_combo(g, &fs) {
                vv.push(cand(&fs, src));
            }
        }
    }
    let l65: std::collections::HashSet<(usize, usize)> = ve
        .iter()
        .map(|c| match (c.f[0], c.f[1]) {
            (Feature::Edge(e), Feature::Vertex(v)) => (v, e),
            _ => unreachable!("an edge and a vertex"),
        })
        .collect();
    let pairs: std::collections::HashSet<(usize, usize)> = vv
        .iter()
        .map(|c| match (c.f[0], c.f[1]) {
            (Feature::Vertex(v), Feature::Vertex(w)) => (v.min(w), v.max(w)),
            _ => unreachable!("two vertices"),
        })
        .collect();
    let mut tr = Vec::new();
    if max_fingers >= 3 {
        let mut cands: Vec<Vec<Feature>> = Vec::new();
        for v in 0..m {
            for e1 in 0..n {
                for e2 in e1..n {
                    cands.push(vec![Feature::Edge(e1), Feature::Edge(e2), vx(v)]);
                }
            }
            for w in v + 1..m {
                for e in 0..n {
                    cands.push(vec![Feature::Edge(e), vx(v), vx(w)]);
                }
                for z in w + 1..m {
                    cands.push(vec![vx(v), vx(w), vx(z)]);
                }
            }
        }
        tr = cands
            .into_par_iter()
            .filter(|fs| !redundant_triple(fs, &l65, &pairs))
            .filter_map(|fs| admits_combo(g, &fs).map(|src| cand(&fs, src)))
            .collect();
    }
    (ve, vv, tr)
}

/// The witness of a candidate.
fn cand_grasp(g: &Geometry<'_>, c: &Cand, form: &[(Vec<Feature>, Vec<Finger>)], witnesses: bool) -> FormGrasp {
    let features = c.features().to_vec();
    if !witnesses {
        return FormGrasp { features, redundant: false, witness: Vec::new(), meet: None, region: None };
    }
    let nan = f64::NAN;
    let (witness, via, point, area, radius) = match c.src {
        Src::Form(u32::MAX) => (
            super::combination::form_closure_witness(g.part, &features).expect("admitted"),
            Via::FormClosure,
            [nan, nan],
            nan,
            nan,
        ),
        Src::Form(i) => (form[i as usize].1.clone(), Via::FormClosure, [nan, nan], nan, nan),
        Src::Csu(k) => {
            let cs = k.map(cf_of);
            let (q, half) = meeting_point(g, cs).expect("an admitted concurrent triple has a meeting point");
            let mut w = Vec::new();
            for &f in &features {
                w.push(match f {
                    Feature::Edge(e) => foot(g.part, e, &q[0], &q[1], &q[2]),
                    Feature::Vertex(v) => Finger::Vertex { vertex: v },
                });
            }
            // Both contacts of one vertex: their lines meet at the vertex itself.
            let shared = (0..3).find_map(|i| match (cs[i], cs[(i + 1) % 3]) {
                (Cf::Vc(a, _), Cf::Vc(b, _)) if a == b => Some(g.vpoint(a)),
                _ => None,
            });
            let p = shared.unwrap_or_else(|| [q[0].to_f64() / q[2].to_f64(), q[1].to_f64() / q[2].to_f64()]);
            (w, Via::Concurrent, p, 0.0, half)
        }
        Src::Pinch(k1, k2) => {
            let (c1, c2) = (cf_of(k1), cf_of(k2));
            // The pinching fingers on one normal line; any other edge finger at its middle.
            let line_point: Option<[Dyadic; 3]> = match (c1, c2) {
                (Cf::Edge(e1), Cf::Edge(e2)) => {
                    let (s1, s2) = (g.segs[e1], g.segs[e2]);
                    let a1 = pt::<Dyadic>(s1.a);
                    let d1 = sub(&pt::<Dyadic>(s1.b), &a1);
                    let lo = {
                        let x = dot(&d1, &a1);
                        let y = dot(&d1, &pt::<Dyadic>(s2.b));
                        if x.cmp_exact(&y) == std::cmp::Ordering::Greater { x } else { y }
                    };
                    let hi = {
                        let x = dot(&d1, &pt::<Dyadic>(s1.b));
                        let y = dot(&d1, &pt::<Dyadic>(s2.a));
                        if x.cmp_exact(&y) == std::cmp::Ordering::Less { x } else { y }
                    };
                    // sigma = (lo + hi) / 2; the point a1 + (sigma - d1.a1) / |d1|^2 d1
                    let two = Dyadic::from_f64(2.0);
                    let len2 = dot(&d1, &d1);
                    let num = lo.add(&hi).sub(&two.mul(&dot(&d1, &a1)));
                    let w = two.mul(&len2);
                    Some([a1[0].mul(&w).add(&num.mul(&d1[0])), a1[1].mul(&w).add(&num.mul(&d1[1])), w])
                }
                (Cf::Vc(cv, _), Cf::Edge(_)) | (Cf::Edge(_), Cf::Vc(cv, _)) => {
                    let p = g.vpoint(cv);
                    Some([Dyadic::from_f64(p[0]), Dyadic::from_f64(p[1]), Dyadic::one()])
                }
                _ => None,
            };
            let pinched: Vec<usize> = [c1, c2].iter().filter_map(|c| if let Cf::Edge(e) = c { Some(*e) } else { None }).collect();
            let mut w = Vec::new();
            for &f in &features {
                w.push(match f {
                    Feature::Edge(e) if pinched.contains(&e) => {
                        let q = line_point.as_ref().expect("a pinch with an edge has a line point");
                        foot(g.part, e, &q[0], &q[1], &q[2])
                    }
                    Feature::Edge(e) => Finger::Edge { edge: e, t: ExactParam::from_f64(0.5).expect("finite") },
                    Feature::Vertex(v) => Finger::Vertex { vertex: v },
                });
            }
            (w, Via::Pinch, [nan, nan], nan, nan)
        }
    };
    let clear = clearance(g.part, &witness);
    FormGrasp {
        features,
        redundant: false,
        witness,
        meet: Some(Box::new(Meet { via, point, area, radius, clearance: clear })),
        region: None,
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
    use std::collections::HashSet;
    let g = Geometry::new(part);
    let n = part.len();
    let m = g.verts.len();
    let total = (2 + if opts.max_fingers >= 3 { n } else { 0 }) as u64;
    let interrupted = || io::Error::new(io::ErrorKind::Interrupted, "interrupted");
    let mut done = 0u64;
    let mut step = |progress: &mut dyn FnMut(u64, u64) -> bool| -> io::Result<()> {
        done += 1;
        if progress(done, total) {
            Ok(())
        } else {
            Err(interrupted())
        }
    };
    let witnesses = opts.witnesses && !count_only;
    // Pairs (a concave vertex and an edge: Lemma 6.5; two concave vertices) and the
    // vertex triples.
    let ang = Angles::new(&g);
    let mut form: Vec<(Vec<Feature>, Vec<Finger>)> = Vec::new();
    let (ve, vv, mut tr): (Vec<Cand>, Vec<Cand>, Vec<Cand>) = if opts.fast_routines {
        let pairs: Vec<Vec<usize>> = (0..m).into_par_iter().map(|cv| pairs_of(&g, &ang, cv)).collect();
        let ve: Vec<Cand> = pairs
            .iter()
            .enumerate()
            .flat_map(|(cv, es)| {
                let v = g.verts[cv].0;
                let base = key_of(g.contacts(cv)[0]);
                let other = key_of(g.contacts(cv)[1]);
                es.iter().map(move |&e| cand(&[Feature::Edge(e), Feature::Vertex(v)], Src::Csu([base, other, key_of(Cf::Edge(e))])))
            })
            .collect();
        if m > 0 {
            let fo = super::form_polygon::FormOptions {
                max_fingers: opts.max_fingers,
                include_redundant: false,
                witnesses,
                fast_routines: true,
                bit_tables: true,
                min_edge_length: 0.0,
            };
            super::form_polygon::enumerate_form_polygon(
                part,
                fo,
                |x| {
                    form.push((x.features, x.witness));
                    Ok(())
                },
                |_, _| true,
            )?;
        }
        let vt = if m > 0 { vertex_types(&g, &ang, &form) } else { VertexTypes { pairs: Vec::new(), triples: Vec::new() } };
        (ve, vt.pairs, if opts.max_fingers >= 3 { vt.triples } else { Vec::new() })
    } else {
        vertex_types_loop(&g, opts.max_fingers)
    };
    step(&mut progress)?;
    let l65: HashSet<(usize, usize)> = ve
        .iter()
        .filter_map(|c| match (c.f[0], c.f[1]) {
            (Feature::Edge(e), Feature::Vertex(v)) => Some((v, e)),
            _ => None,
        })
        .collect();
    let vvset: HashSet<(usize, usize)> = vv
        .iter()
        .filter_map(|c| match (c.f[0], c.f[1]) {
            (Feature::Vertex(v), Feature::Vertex(w)) => Some((v.min(w), v.max(w))),
            _ => None,
        })
        .collect();
    tr.retain(|c| !redundant_triple(c.features(), &l65, &vvset));
    tr.par_sort_unstable();
    tr.dedup_by(|a, b| a.features() == b.features());
    step(&mut progress)?;
    let build = |cs: &[Cand]| -> Vec<FormGrasp> {
        cs.par_chunks(256).flat_map_iter(|ch| ch.iter().map(|c| cand_grasp(&g, c, &form, opts.witnesses))).collect()
    };
    let by_type = |cs: &[Cand], counts: &mut dyn FnMut(&str, u64)| {
        let mut t: std::collections::BTreeMap<String, u64> = std::collections::BTreeMap::new();
        for c in cs {
            *t.entry(combination_type(c.features())).or_default() += 1;
        }
        for (k, v) in t {
            counts(&k, v);
        }
    };
    if count_only {
        by_type(&ve, &mut counts);
        by_type(&vv, &mut counts);
    } else {
        for chunk in ve.chunks(BATCH).chain(vv.chunks(BATCH)) {
            emit(build(chunk))?;
        }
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
                    let others: Vec<Cf> = (e + 1..n).map(Cf::Edge).collect();
                    let (c, prs) = triples_of(&g, Cf::Edge(e), &others, count_only);
                    let off = (e + 1) as u32;
                    (c, prs.into_iter().map(|(x, y)| (x + off, y + off)).collect())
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
            step(&mut progress)?;
        }
    }
    // Three fingers with a concave vertex.
    if count_only {
        by_type(&tr, &mut counts);
    } else {
        for chunk in tr.chunks(BATCH) {
            emit(build(chunk))?;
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

/// Exactly: does the multiset of features (validated, at most three fingers) admit a
/// placement that immobilizes the part to second order? `None` for more than three
/// fingers.
pub fn admits_second_order(part: &Polygon, features: &[Feature]) -> Option<bool> {
    if features.len() > 3 {
        return None;
    }
    let g = Geometry::new(part);
    Some(admits_combo(&g, features).is_some())
}

/// A second-order witness (with where its normals meet) for a combination of at most
/// three fingers that admits one.
pub fn second_order_witness(part: &Polygon, features: &[Feature]) -> Option<FormGrasp> {
    if features.len() > 3 {
        return None;
    }
    let g = Geometry::new(part);
    let src = admits_combo(&g, features)?;
    let mut fs = features.to_vec();
    fs.sort_unstable();
    if let [Feature::Edge(a), Feature::Edge(b), Feature::Edge(c)] = fs[..] {
        if a != b && b != c {
            return Some(triple_grasp(&g, [a, b, c], true));
        }
    }
    Some(cand_grasp(&g, &cand(&fs, src), &[], true))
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
        assert!(
            all(&comb, true).iter().all(|g| g.features.len() == 3),
            "axis-parallel normals admit no CSU triple or Lemma 6.5 pair"
        );
        parts.push(comb);
        parts.push(Polygon::new(vec![[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]]).unwrap());
        // a U (each arm pinched between its own walls), a T, and a cross
        parts.push(Polygon::new(vec![[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [3.0, 4.0], [3.0, 1.0], [2.0, 1.0], [2.0, 4.0], [0.0, 4.0]]).unwrap());
        parts.push(Polygon::new(vec![[0.0, 3.0], [0.0, 4.0], [5.0, 4.0], [5.0, 3.0], [3.0, 3.0], [3.0, 0.0], [2.0, 0.0], [2.0, 3.0]]).unwrap());
        parts.push(Polygon::new(vec![[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [3.0, 1.0], [3.0, 2.0], [2.0, 2.0], [2.0, 3.0], [1.0, 3.0], [1.0, 2.0], [0.0, 2.0], [0.0, 1.0], [1.0, 1.0]]).unwrap());
        let tri = Polygon::new(vec![[0.0, 0.0], [5.0, 0.1], [-3.0, 1.0]]).unwrap();
        let t = all(&tri, true);
        assert_eq!(t.len(), 1, "a triangle is held by its three edges, and only so");
        parts.push(tri);
        let mut total = 0;
        let mut types = std::collections::BTreeMap::<String, usize>::new();
        for part in &parts {
            let fast = all(part, true);
            let slow = all(part, false);
            assert_eq!(keyset(&fast), keyset(&slow));
            let c = count_second_order_polygon_progress(part, SecondOrderOptions::default(), |_, _| true).unwrap();
            assert_eq!(c.values().sum::<u64>() as usize, fast.len());
            total += fast.len();
            let mut seen = std::collections::BTreeMap::<String, usize>::new();
            for g in &fast {
                let k = seen.entry(combination_type(&g.features)).or_default();
                *k += 1;
                if *k > 40 {
                    continue;
                }
                let v = check_grasp(part, &g.witness, None, CheckOptions::default()).unwrap();
                assert_eq!(v.second_order, Some(true), "{:?} {:?}", g.features, g.witness);
                let via = g.meet.as_ref().expect("second-order records say how they hold").via;
                // (concurrent normals or a pinch may come with the other contacts' closure)
                assert!(v.form_closure || via != Via::FormClosure, "{:?}", g.features);
                if g.features.len() == 2 && via != Via::FormClosure && g.features.iter().any(|f| matches!(f, Feature::Edge(_)))
                    || g.features.iter().all(|f| matches!(f, Feature::Edge(_)))
                {
                    assert!(!v.form_closure, "{:?}", g.features);
                }
            }
            for (k, c) in &seen {
                *types.entry(k.clone()).or_default() += c;
            }
        }
        eprintln!("second-order total {total} {types:?}");
        assert!(total > 100);
    }
}
