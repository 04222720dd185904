//! The second-order criterion's geometry: edges with the part on their left, normal
//! slabs, the CSU test of three contacts (Lemma 6.1), Lemma 6.5 for a concave vertex and
//! an edge, and where the lines of force of three contacts can meet; every sign exact
//! (filter, then [`Dyadic`]).

use crate::kernel::{det2, Approx, Dyadic, Ring, Sign};
use crate::part::Polygon;
use crate::search::kd_tree::{Iv, WHOLE};

/// An edge oriented with the part on its left (counter-clockwise), whatever the file's
/// orientation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Seg {
    pub(crate) a: [f64; 2],
    pub(crate) b: [f64; 2],
}

pub(crate) struct Geometry<'a> {
    pub(crate) part: &'a Polygon,
    pub(crate) segs: Vec<Seg>,
    /// By concave vertex: (vertex, incoming edge, outgoing edge) in CCW order.
    pub(crate) verts: Vec<(usize, usize, usize)>,
}

impl<'a> Geometry<'a> {
    pub(crate) fn new(part: &'a Polygon) -> Geometry<'a> {
        let n = part.len();
        let ccw = part.sigma() > 0.0;
        let segs = (0..n)
            .map(|i| {
                let (p, q) = part.working_edge(i);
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

pub(crate) fn pt<R: Ring>(p: [f64; 2]) -> [R; 2] {
    [R::from_f64(p[0]), R::from_f64(p[1])]
}

pub(crate) fn sub<R: Ring>(p: &[R; 2], q: &[R; 2]) -> [R; 2] {
    [p[0].sub(&q[0]), p[1].sub(&q[1])]
}

pub(crate) fn dot<R: Ring>(p: &[R; 2], q: &[R; 2]) -> R {
    p[0].mul(&q[0]).add(&p[1].mul(&q[1]))
}

pub(crate) fn cross<R: Ring>(p: &[R; 2], q: &[R; 2]) -> R {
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
pub(crate) fn meeting_point(g: &Geometry<'_>, cs: [Cf; 3]) -> Option<([Dyadic; 3], f64)> {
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
pub(crate) fn csu_contacts(g: &Geometry<'_>, cs: [Cf; 3]) -> bool {
    if let [Cf::Edge(i), Cf::Edge(j), Cf::Edge(k)] = cs {
        return csu_edges(g, i, j, k);
    }
    circuit_triangular(cs.map(|c| g.cf_seg(c))) && meeting_point(g, cs).is_some()
}

/// Exactly: do fingers inside the three distinct edges admit a second-order immobilizing
/// placement (Lemma 6.1)?
pub(crate) fn csu_edges(g: &Geometry<'_>, i: usize, j: usize, k: usize) -> bool {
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
pub(crate) fn lemma65(g: &Geometry<'_>, cv: usize, e: usize) -> bool {
    let (v, a, b) = g.verts[cv];
    if e == a || e == b {
        return false;
    }
    let p = g.part.working_vertex(v);
    let (sa, sb, se) = (g.segs[a], g.segs[b], g.segs[e]);
    lemma65_eval::<Approx>(p, sa, sb, se)
        .unwrap_or_else(|| lemma65_eval::<Dyadic>(p, sa, sb, se).expect("the exact kernel always decides"))
}

/// `n / d` as an interval from the filtered numerator and denominator.
pub(crate) fn div(n: Approx, d: Approx) -> Iv {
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
pub(crate) enum Cf {
    Edge(usize),
    Vc(usize, usize),
}

impl Geometry<'_> {
    pub(crate) fn cf_seg(&self, c: Cf) -> Seg {
        match c {
            Cf::Edge(e) | Cf::Vc(_, e) => self.segs[e],
        }
    }

    pub(crate) fn vpoint(&self, cv: usize) -> [f64; 2] {
        self.part.working_vertex(self.verts[cv].0)
    }

    /// The two points whose normal lines bound the contact's slab (equal for a vertex).
    pub(crate) fn cf_ends(&self, c: Cf) -> ([f64; 2], [f64; 2]) {
        match c {
            Cf::Edge(e) => (self.segs[e].a, self.segs[e].b),
            Cf::Vc(cv, _) => {
                let p = self.vpoint(cv);
                (p, p)
            }
        }
    }

    /// The two contacts of a vertex finger.
    pub(crate) fn contacts(&self, cv: usize) -> [Cf; 2] {
        let (_, a, b) = self.verts[cv];
        [Cf::Vc(cv, a), Cf::Vc(cv, b)]
    }
}

pub(crate) fn cmp_sign(a: f64, b: f64) -> Sign {
    if a > b {
        Sign::Positive
    } else if a < b {
        Sign::Negative
    } else {
        Sign::Zero
    }
}

/// Exact sign of `d_i x d_j` (equal to `n_i x n_j`) for direction vectors given as segments.
pub(crate) fn seg_cross(p: Seg, q: Seg) -> Sign {
    fn eval<R: Ring>(p: Seg, q: Seg) -> R {
        let dp = sub(&pt::<R>(p.b), &pt::<R>(p.a));
        let dq = sub(&pt::<R>(q.b), &pt::<R>(q.a));
        cross(&dp, &dq)
    }
    eval::<Approx>(p, q).certain_sign().unwrap_or_else(|| eval::<Dyadic>(p, q).sign())
}
