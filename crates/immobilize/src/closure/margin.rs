//! The form-closure margin of a grasp: how far the fingers may be misplaced.
//!
//! **Definition.** For a grasp in form closure, `margin` is the largest `delta` (in the
//! part's length unit) such that every placement obtained by sliding each edge finger by
//! at most `delta` along its edge (staying inside the edge) is still in form closure, as
//! certified by one fixed set of four of the grasp's wrenches. Fingers at concave
//! vertices are taken as exactly placed (a vertex locates a finger by itself). With
//! exactly four wrenches this is the exact robustness radius; with more it is a lower
//! bound (the best certificate among all four-wrench subsets). A grasp of vertex fingers
//! only has nothing to misplace: its margin is the bounding-box diagonal of the part.
//!
//! **Why this is cheap.** Four wrenches contain the origin in the interior of their hull
//! exactly when the four cofactors `D_l = det(w's without w_l)` alternate in strict sign.
//! Sliding finger f by `s` (length units) changes only the torque of its wrench, by
//! `s * sigma * |e_f|`, so each `D_l` is affine in every finger's displacement and the
//! product of two displacements never appears (two torque-only vectors make a zero
//! minor). Over the box `|s_f| <= delta` the worst corner moves `D_l` by
//! `delta * sum_f |dD_l/ds_f|`, hence
//! `margin = min_l |D_l| / sum_f |dD_l/ds_f|`, capped by each finger's distance to the
//! ends of its edge. This is the same multilinearity that makes a box of placements
//! all-form-closure exactly when its corners are (thesis chapter 7). The value is a
//! construction, computed in floating point; the form-closure decision it qualifies is
//! exact.
//!
//! When no four of the wrenches span (possible only in degenerate Steinitz
//! configurations of five or six wrenches), the margin is the inscribed-ball bound: if
//! the ball of radius r about the origin lies in the hull of the wrenches and sliding
//! moves every wrench by at most `delta * max |e_f|`, the hull keeps the origin inside
//! while `delta < r / max |e_f|`.

use super::positive_span::spans_four;
use crate::kernel::{det2, det3, Approx, Dyadic};
use crate::part::{Finger, Polygon};
use crate::wrench::{GeneratorSource, WrenchSet};

/// The margin of a grasp already known to be in form closure (frictionless `ws`).
pub fn margin(part: &Polygon, fingers: &[Finger], ws: &WrenchSet) -> f64 {
    let mut cap = part.diameter_bound();
    for f in fingers {
        if let Finger::Edge { edge, t } = f {
            let tv = t.value();
            cap = cap.min(tv.min(1.0 - tv) * part.edge_length(*edge));
        }
    }
    let gens = ws.generators();
    let m = gens.len();
    // Wrenches with torque about the part's centre: the shifted subtraction of
    // coordinates is where precision far from the origin would otherwise go.
    let b = part.bbox();
    let centre = [0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])];
    let local: Vec<_> = gens.iter().map(|g| g.source.about(centre)).collect();
    let w: Vec<[f64; 3]> = local.iter().map(|s| s.eval::<f64>()).collect();
    // Torque change per unit slide (length units) of each generator's finger.
    let slide: Vec<f64> = gens
        .iter()
        .map(|g| match fingers[g.source.finger] {
            Finger::Edge { edge, .. } => part.sigma() * part.edge_length(edge),
            Finger::Vertex { .. } => 0.0,
        })
        .collect();
    let mut best = 0.0f64;
    for a in 0..m {
        for b in a + 1..m {
            for c in b + 1..m {
                for d in c + 1..m {
                    let q = [a, b, c, d];
                    if !spans_four(ws, q) {
                        continue;
                    }
                    let r = quad_radius(&w, &slide, &local, q);
                    best = best.max(r);
                }
            }
        }
    }
    if best == 0.0 {
        // No four wrenches span (a Steinitz configuration, e.g. three pairs of opposite
        // vertex wrenches): fall back to the inscribed-ball bound.
        best = ball_margin(&w, &slide);
    }
    // A form-closure grasp has positive margin; only underflow could round it to 0.
    best.min(cap).max(f64::from_bits(1))
}

fn quad_radius(w: &[[f64; 3]], slide: &[f64], local: &[GeneratorSource], q: [usize; 4]) -> f64 {
    let mut r = f64::INFINITY;
    for l in 0..4 {
        let t: Vec<usize> = (0..4).filter(|&x| x != l).map(|x| q[x]).collect();
        let d0 = cofactor_magnitude(w, local, [t[0], t[1], t[2]]);
        // d det / d s for a torque-only change of one row: its slide rate times the
        // 2x2 force minor of the other two rows.
        let minor = |x: usize, y: usize| det2(&w[x][0], &w[x][1], &w[y][0], &w[y][1]).abs();
        let rate = slide[t[0]].abs() * minor(t[1], t[2])
            + slide[t[1]].abs() * minor(t[0], t[2])
            + slide[t[2]].abs() * minor(t[0], t[1]);
        if rate > 0.0 {
            r = r.min(d0 / rate);
        }
    }
    r
}

/// `|det|` of three generators (known to be nonzero): in doubles when the error bound
/// allows, exactly otherwise, so a grasp in form closure never gets a zero margin from
/// cancellation.
fn cofactor_magnitude(w: &[[f64; 3]], local: &[GeneratorSource], t: [usize; 3]) -> f64 {
    let ap: Vec<[Approx; 3]> = t.iter().map(|&i| local[i].eval::<Approx>()).collect();
    let d = det3(&ap[0], &ap[1], &ap[2]);
    if d.v.abs() > 2.0 * d.e && d.v.is_finite() {
        return det3(&w[t[0]], &w[t[1]], &w[t[2]]).abs();
    }
    let ex: Vec<[Dyadic; 3]> = t.iter().map(|&i| local[i].eval::<Dyadic>()).collect();
    let scale: f64 = t.iter().map(|&i| local[i].exact_scale()).product();
    (det3(&ex[0], &ex[1], &ex[2]).to_f64() / scale).abs()
}

/// Distance from the origin to the boundary of the hull of `w`, divided by the largest
/// wrench displacement per unit slide.
fn ball_margin(w: &[[f64; 3]], slide: &[f64]) -> f64 {
    let rate = slide.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    if rate == 0.0 {
        return f64::INFINITY;
    }
    let m = w.len();
    let sub = |a: &[f64; 3], b: &[f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut r = f64::INFINITY;
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                let u = sub(&w[j], &w[i]);
                let v = sub(&w[k], &w[i]);
                let nrm = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
                let len = dot(&nrm, &nrm).sqrt();
                if !(len > 0.0) {
                    continue;
                }
                let side: Vec<f64> = (0..m).map(|x| dot(&sub(&w[x], &w[i]), &nrm)).collect();
                let scale = len * w.iter().fold(0.0f64, |a, x| a.max(dot(x, x).sqrt()));
                // A construction, not a decision: admitting near-facets only lowers r,
                // so the bound stays a lower bound.
                let tol = 1e-12 * scale;
                let above = side.iter().any(|&x| x > tol);
                let below = side.iter().any(|&x| x < -tol);
                if above && below {
                    continue;
                }
                r = r.min(dot(&w[i], &nrm).abs() / len);
            }
        }
    }
    r / rate
}
