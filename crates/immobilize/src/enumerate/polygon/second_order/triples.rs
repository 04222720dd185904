//! Three edges (thesis section 6.2): for each base edge, the other edges as points of six
//! frame coordinates, and one kd-tree dominance query per edge of `L` for its partners in
//! `U` (see the module [`super`]).

use crate::kernel::{Approx, Sign};
use crate::search::kd_tree::{Cond, Iv, KdTree, Query};
use super::geometry::{csu_contacts, div, seg_cross, Cf, Geometry};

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

/// Every pair `(i, j)` of indices into `others` (`others[i]` in `L`, `others[j]` in `U`)
/// forming a CSU triple with `base`; with `count_only`, only their number (the pairs
/// vector stays empty).
pub(crate) fn triples_of(g: &Geometry<'_>, base: Cf, others: &[Cf], count_only: bool) -> (u64, Vec<(u32, u32)>) {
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
