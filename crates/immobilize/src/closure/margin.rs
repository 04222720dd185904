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

use super::positive_span::spans_four;
use crate::kernel::{det2, det3};
use crate::part::{Finger, Polygon};
use crate::wrench::WrenchSet;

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
    // Wrench values in f64 and the torque change per unit slide of their finger.
    let w: Vec<[f64; 3]> = gens.iter().map(|g| [g.approx[0].v, g.approx[1].v, g.approx[2].v]).collect();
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
                    let r = quad_radius(&w, &slide, q);
                    best = best.max(r);
                }
            }
        }
    }
    best.min(cap)
}

fn quad_radius(w: &[[f64; 3]], slide: &[f64], q: [usize; 4]) -> f64 {
    let mut r = f64::INFINITY;
    for l in 0..4 {
        let t: Vec<usize> = (0..4).filter(|&x| x != l).map(|x| q[x]).collect();
        let d0 = det3(&w[t[0]], &w[t[1]], &w[t[2]]).abs();
        // d det / d s for a torque-only change of row k: slide_k * (minor of the other two rows' forces).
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
