//! A concave vertex and an edge (thesis section 6.3, Lemma 6.5): the edges whose normals
//! lie inside the vertex's cone form one or two runs of the exact angular order, each
//! edge of the run then tested for the vertex in its simplex.

use crate::kernel::Sign;
use super::geometry::{cmp_sign, lemma65, seg_cross, Geometry, Seg};

/// Edges sorted by the angle of their (CCW) inward normals, exactly.
pub(crate) struct Angles {
    /// Sorted position -> index into `segs`.
    pub(crate) order: Vec<usize>,
    /// By index: is the normal in the half-turn `[0, pi)`?
    pub(crate) upper: Vec<bool>,
    segs: Vec<Seg>,
}

impl Angles {
    pub(crate) fn new(g: &Geometry<'_>) -> Angles {
        Angles::of(g.segs.clone())
    }

    /// Segments sorted by the angle of their normals, exactly (ties by index).
    pub(crate) fn of(segs: Vec<Seg>) -> Angles {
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
    pub(crate) fn position(&self, _g: &Geometry<'_>, s: Seg, up: bool, include_equal: bool) -> usize {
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
    pub(crate) fn half_turn(&self, g: &Geometry<'_>, dir: Seg, side: Sign) -> impl Iterator<Item = usize> + '_ {
        let rev = Seg { a: dir.b, b: dir.a };
        let (from, to) = if side == Sign::Positive { (dir, rev) } else { (rev, dir) };
        let lo = self.position(g, from, seg_upper(from), true);
        let hi = self.position(g, to, seg_upper(to), false);
        let n = self.order.len();
        let (r1, r2) = if lo <= hi { (lo..hi, 0..0) } else { (lo..n, 0..hi) };
        r1.chain(r2).map(move |p| self.order[p])
    }
}

pub(crate) fn seg_upper(s: Seg) -> bool {
    let sx = cmp_sign(s.b[0], s.a[0]);
    let sy = cmp_sign(s.b[1], s.a[1]);
    sx == Sign::Positive || (sx.is_zero() && sy == Sign::Negative)
}

/// Every edge forming a Lemma 6.5 pair with concave vertex `cv`, in angular order.
pub(crate) fn pairs_of(g: &Geometry<'_>, ang: &Angles, cv: usize) -> Vec<usize> {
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
