//! The frictionless wrenches of a combination over all its placements: each feature's
//! force directions (inward normals, unnormalised) with the interval of torques a finger
//! can apply along each as it slides, and the *circuits* of those normals.
//!
//! A finger on edge `e` pushes along the edge's inward normal `n` with a torque that
//! moves affinely from `lo` to `hi` (the torques at the edge's ends, ordered) as the
//! finger slides; a concave vertex contributes the normals of both its edges with one
//! fixed torque each. The circuits are the minimal positive dependences of the planar
//! normals: antiparallel pairs and positively spanning triples (in the plane no minimal
//! positive dependence is longer). The form-closure decision of a combination
//! (`enumerate::polygon::combination`), the box test of independent regions
//! ([`crate::closure::region`]) and the robust-region search are all written in these
//! terms (thesis Theorem 2.1 and chapter 7).

use crate::kernel::{det2, ExactParam, Ring, Sign};
use crate::part::{Feature, Polygon};

/// One force direction of a combination with its torque range.
#[derive(Clone, Copy)]
pub(crate) struct Normal<R> {
    pub(crate) n: [R; 2],
    pub(crate) lo: R,
    pub(crate) hi: R,
    /// Index of the feature (in the combination) it belongs to.
    pub(crate) owner: usize,
    pub(crate) edge: bool,
    /// The edge whose normal this is: equal lines have equal normals, known without
    /// arithmetic (two fingers on one edge, a vertex and its incident edge).
    pub(crate) line: usize,
}

pub(crate) fn normals<R: Ring>(part: &Polygon, features: &[Feature]) -> Vec<Normal<R>> {
    let nverts = part.len();
    let sigma = part.sigma();
    let line = |i: usize| -> ([R; 2], R, R) {
        let (a, b) = part.working_edge(i);
        let (ax, ay) = (R::from_f64(a[0]), R::from_f64(a[1]));
        let (bx, by) = (R::from_f64(b[0]), R::from_f64(b[1]));
        let dx = bx.sub(&ax);
        let dy = by.sub(&ay);
        let n = if sigma > 0.0 { [dy.neg(), dx] } else { [dy, dx.neg()] };
        let ta = det2(&ax, &ay, &n[0], &n[1]);
        let tb = det2(&bx, &by, &n[0], &n[1]);
        (n, ta, tb)
    };
    let mut out = Vec::with_capacity(features.len() * 2);
    for (k, f) in features.iter().enumerate() {
        match *f {
            Feature::Edge(i) => {
                // Torque grows with t exactly when d x n = sigma |d|^2 > 0.
                let (n, ta, tb) = line(i);
                let (lo, hi) = if sigma > 0.0 { (ta, tb) } else { (tb, ta) };
                out.push(Normal { n, lo, hi, owner: k, edge: true, line: i });
            }
            Feature::Vertex(v) => {
                let p = part.working_vertex(v);
                let (px, py) = (R::from_f64(p[0]), R::from_f64(p[1]));
                for e in [(v + nverts - 1) % nverts, v] {
                    let (n, _, _) = line(e);
                    let tau = det2(&px, &py, &n[0], &n[1]);
                    out.push(Normal { n, lo: tau.clone(), hi: tau, owner: k, edge: false, line: e });
                }
            }
        }
    }
    out
}

/// The friction-cone edges of a combination under friction `mu` (thesis chapter 5), as
/// normals: a finger on edge `e` pushes along `den n + num d` and `den n - num d` (`mu =
/// num / den`, `d` the edge's direction), both with torques affine in its position and
/// the same torque gained per unit of sliding (`d x (n +- mu d) = d x n`), so the box
/// test and the region search of the frictionless normals apply unchanged; a concave
/// vertex gives the cone edges of both its edges, at fixed torques. Order: per feature,
/// per edge (the vertex's previous edge first), `+` then `-`; `line` is `2 e` for `+`
/// and `2 e + 1` for `-` (equal ids, equal directions).
pub(crate) fn cone_normals<R: Ring>(part: &Polygon, features: &[Feature], mu: &ExactParam) -> Vec<Normal<R>> {
    let nverts = part.len();
    let sigma = part.sigma();
    let (num, den) = R::from_param(mu);
    // The two cone edges of edge i: (direction, torque at a, torque at b).
    let cones = |i: usize| -> [([R; 2], R, R); 2] {
        let (a, b) = part.working_edge(i);
        let (ax, ay) = (R::from_f64(a[0]), R::from_f64(a[1]));
        let (bx, by) = (R::from_f64(b[0]), R::from_f64(b[1]));
        let dx = bx.sub(&ax);
        let dy = by.sub(&ay);
        let (nx, ny) = if sigma > 0.0 { (dy.neg(), dx.clone()) } else { (dy.clone(), dx.neg()) };
        let (tx, ty) = (num.mul(&dx), num.mul(&dy));
        let (cx, cy) = (den.mul(&nx), den.mul(&ny));
        let one = |f: [R; 2]| {
            let ta = det2(&ax, &ay, &f[0], &f[1]);
            let tb = det2(&bx, &by, &f[0], &f[1]);
            (f, ta, tb)
        };
        [one([cx.add(&tx), cy.add(&ty)]), one([cx.sub(&tx), cy.sub(&ty)])]
    };
    let mut out = Vec::with_capacity(features.len() * 4);
    for (k, f) in features.iter().enumerate() {
        match *f {
            Feature::Edge(i) => {
                for (side, (n, ta, tb)) in cones(i).into_iter().enumerate() {
                    let (lo, hi) = if sigma > 0.0 { (ta, tb) } else { (tb, ta) };
                    out.push(Normal { n, lo, hi, owner: k, edge: true, line: 2 * i + side });
                }
            }
            Feature::Vertex(v) => {
                let p = part.working_vertex(v);
                let (px, py) = (R::from_f64(p[0]), R::from_f64(p[1]));
                for e in [(v + nverts - 1) % nverts, v] {
                    for (side, (n, _, _)) in cones(e).into_iter().enumerate() {
                        let tau = det2(&px, &py, &n[0], &n[1]);
                        out.push(Normal { n, lo: tau.clone(), hi: tau, owner: k, edge: false, line: 2 * e + side });
                    }
                }
            }
        }
    }
    out
}

/// A circuit of the normals: positive weights on its members (two or three), force sum
/// zero. Held inline: the region search builds a few per record.
pub(crate) struct Circuit<R> {
    m: [(usize, R); 3],
    len: u8,
}

impl<R: Ring> Circuit<R> {
    fn pair(a: (usize, R), b: (usize, R)) -> Circuit<R> {
        Circuit { m: [a, b, (usize::MAX, R::from_f64(0.0))], len: 2 }
    }

    fn triple(a: (usize, R), b: (usize, R), c: (usize, R)) -> Circuit<R> {
        Circuit { m: [a, b, c], len: 3 }
    }

    /// The members with their weights.
    pub(crate) fn members(&self) -> &[(usize, R)] {
        &self.m[..self.len as usize]
    }
}

pub(crate) fn weighted<R: Ring>(c: &Circuit<R>, val: impl Fn(usize) -> R) -> R {
    let mut acc = R::from_f64(0.0);
    for (j, w) in c.members() {
        acc = acc.add(&w.mul(&val(*j)));
    }
    acc
}

/// The most normals a combination has: 8 fingers, two normals at a vertex, two cone
/// edges per normal under friction.
pub(crate) const MAX_NORMALS: usize = 32;

/// The circuits, or `None` when the filter cannot decide a sign. Every cross product of
/// two normals is computed once (a triple reads three of them).
pub(crate) fn circuits<R: Ring>(ns: &[Normal<R>]) -> Option<Vec<Circuit<R>>> {
    let k = ns.len();
    assert!(k <= MAX_NORMALS, "at most {MAX_NORMALS} normals");
    // Per pair i < j: the cross product, and whether the normals are parallel.
    let mut cross: Vec<R> = Vec::with_capacity(k * k);
    let mut par = [false; MAX_NORMALS * MAX_NORMALS];
    let mut out = Vec::new();
    let zero = R::from_f64(0.0);
    for i in 0..k {
        for j in 0..k {
            if j <= i {
                cross.push(zero.clone());
                continue;
            }
            if ns[i].line == ns[j].line {
                par[i * k + j] = true; // the same normal twice: parallel, never opposite
                cross.push(zero.clone());
                continue;
            }
            let c = det2(&ns[i].n[0], &ns[i].n[1], &ns[j].n[0], &ns[j].n[1]);
            if c.certain_sign()?.is_zero() {
                par[i * k + j] = true;
                let dot = ns[i].n[0].mul(&ns[j].n[0]).add(&ns[i].n[1].mul(&ns[j].n[1]));
                if dot.certain_sign()? == Sign::Negative {
                    // n_j = -c n_i: weights |n_j|, |n_i| along any nonzero coordinate.
                    let c = if ns[i].n[0].certain_sign()?.is_zero() { 1 } else { 0 };
                    let abs = |x: &R| -> Option<R> {
                        Some(if x.certain_sign()? == Sign::Negative { x.neg() } else { x.clone() })
                    };
                    out.push(Circuit::pair((i, abs(&ns[j].n[c])?), (j, abs(&ns[i].n[c])?)));
                }
            }
            cross.push(c);
        }
    }
    for i in 0..k {
        for j in i + 1..k {
            if par[i * k + j] {
                continue;
            }
            for l in j + 1..k {
                if par[i * k + l] || par[j * k + l] {
                    continue;
                }
                // cross(l, i) = -cross(i, l)
                let (ci, cj, cl) = (&cross[j * k + l], cross[i * k + l].neg(), &cross[i * k + j]);
                let s = ci.certain_sign()?;
                if s != Sign::Zero && cj.certain_sign()? == s && cl.certain_sign()? == s {
                    let fix = |x: &R| if s == Sign::Negative { x.neg() } else { x.clone() };
                    out.push(Circuit::triple((i, fix(ci)), (j, fix(&cj)), (l, fix(cl))));
                }
            }
        }
    }
    Some(out)
}
