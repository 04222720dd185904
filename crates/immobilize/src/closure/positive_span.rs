//! Does a finite set of wrenches positively span R^3?
//!
//! G positively spans R^3 exactly when no nonzero c has `c . g >= 0` for every g in G
//! (otherwise the external wrench c could not be resisted). The cone
//! `C = {c : c . g >= 0 for all g}` is polyhedral; if it is not {0} it either contains a
//! line (then G has rank at most 2 and c can be taken orthogonal to all of G) or it has
//! an extreme ray, on which two independent constraints are tight. Either way some
//! `c = +-(g_i x g_j)` works, unless every pair is parallel (rank 1), where
//! `c = g_0 x e_axis` does. So the test enumerates pairs and reads the signs
//! `det(g_i, g_j, g_k) = (g_i x g_j) . g_k`: O(m^3) orientation predicates for m
//! generators, each decided exactly (filter, then exact fallback), stopping at the first
//! separating pair. The failing pair is kept as an exact certificate.

use crate::kernel::{cross3, primitive_direction, Dyadic, Sign, MINOR_TRIPLES};
use crate::wrench::WrenchSet;

/// A wrench c with `c . g >= 0` for every generator g: the fingers cannot resist the
/// external wrench c. Stored symbolically; [`Separator::vector`] computes it exactly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Separator {
    /// `c = s (g_i x g_j)`.
    Pair { i: usize, j: usize, sign: Sign },
    /// All generators parallel to `g_i`: `c = g_i x e_axis`.
    Axis { i: usize, axis: usize },
}

impl Separator {
    /// The exact certificate vector (coprime integer coordinates), in wrench
    /// coordinates `(f_x, f_y, tau)` with torque about the coordinate origin.
    pub fn vector(&self, ws: &WrenchSet) -> [Dyadic; 3] {
        primitive_direction(&self.raw_vector(ws))
    }

    fn raw_vector(&self, ws: &WrenchSet) -> [Dyadic; 3] {
        let e = ws.exact();
        match *self {
            Separator::Pair { i, j, sign } => {
                let c = cross3(&e[i], &e[j]);
                if sign == Sign::Negative {
                    [c[0].neg(), c[1].neg(), c[2].neg()]
                } else {
                    c
                }
            }
            Separator::Axis { i, axis } => {
                let mut u = [Dyadic::zero(), Dyadic::zero(), Dyadic::zero()];
                u[axis] = Dyadic::one();
                cross3(&e[i], &u)
            }
        }
    }
}

/// Do four given generators positively span R^3? By Cramer's rule
/// `sum_l (-1)^l D_l w_l = 0` with `D_l` the determinant of the other three, so they do
/// exactly when the four coefficients are nonzero and of one sign (the origin strictly
/// inside their tetrahedron, thesis Theorem 2.1). Four predicates.
pub fn spans_four<P: SpanPredicates + ?Sized>(ws: &P, q: [usize; 4]) -> bool {
    let minors = MINOR_TRIPLES.iter().map(|&[a, b, c]| Some(ws.orient(q[a], q[b], q[c])));
    minors_alternate(minors)
}

/// Cramer's rule of [`spans_four`] on the signs of the four minors `D_l` (the triples of
/// [`MINOR_TRIPLES`], in order): do the `(-1)^l D_l` all have one nonzero sign? Stops at
/// the first that does not; `None` (a sign not decided) counts as failing.
pub fn minors_alternate(minors: impl IntoIterator<Item = Option<Sign>>) -> bool {
    let mut expected: Option<Sign> = None;
    for (l, s) in minors.into_iter().enumerate() {
        let Some(mut s) = s else { return false };
        if l % 2 == 1 {
            s = s.flip();
        }
        if s.is_zero() || expected.is_some_and(|e| e != s) {
            return false;
        }
        expected = Some(s);
    }
    true
}

/// The decision alone (no certificate): the four-wrench fast path, else [`positive_span`].
pub fn spans(ws: &WrenchSet) -> bool {
    match ws.len() {
        0..=3 => false,
        4 => spans_four(ws, [0, 1, 2, 3]),
        _ => positive_span(ws).is_ok(),
    }
}

/// The two exact predicates a positive-span test reads, over generators indexed
/// `0..len()`: a [`WrenchSet`], or a selection from a precomputed table.
pub trait SpanPredicates {
    fn len(&self) -> usize;
    /// Exact sign of `det(g_i, g_j, g_k)`.
    fn orient(&self, i: usize, j: usize, k: usize) -> Sign;
    /// Exactly: is `g_i x g_j == 0`?
    fn parallel(&self, i: usize, j: usize) -> bool;
}

impl SpanPredicates for WrenchSet {
    fn len(&self) -> usize {
        WrenchSet::len(self)
    }
    fn orient(&self, i: usize, j: usize, k: usize) -> Sign {
        WrenchSet::orient(self, i, j, k)
    }
    fn parallel(&self, i: usize, j: usize) -> bool {
        WrenchSet::parallel(self, i, j)
    }
}

/// Which sides of the plane through `g_i` and `g_j` the other generators lie on:
/// `(some det(g_i, g_j, g_k) > 0, some < 0)`, stopping once both are seen.
pub fn sides<P: SpanPredicates + ?Sized>(ws: &P, i: usize, j: usize) -> (bool, bool) {
    let (mut pos, mut neg) = (false, false);
    for k in 0..ws.len() {
        if k == i || k == j {
            continue;
        }
        match ws.orient(i, j, k) {
            Sign::Positive => pos = true,
            Sign::Negative => neg = true,
            Sign::Zero => {}
        }
        if pos && neg {
            break;
        }
    }
    (pos, neg)
}

/// `Ok(())` when the generators positively span R^3; else a separating pair
/// (`c = s (g_i x g_j)` has `c . g >= 0` for every g), or `Err(None)` when every pair
/// is parallel (rank at most 1).
pub fn separating_pair<P: SpanPredicates + ?Sized>(ws: &P) -> Result<(), Option<Separator>> {
    let m = ws.len();
    let mut independent_pair = false;
    for i in 0..m {
        for j in i + 1..m {
            if ws.parallel(i, j) {
                continue;
            }
            independent_pair = true;
            let (pos, neg) = sides(ws, i, j);
            if !neg {
                return Err(Some(Separator::Pair { i, j, sign: Sign::Positive }));
            }
            if !pos {
                return Err(Some(Separator::Pair { i, j, sign: Sign::Negative }));
            }
        }
    }
    if independent_pair {
        Ok(())
    } else {
        Err(None)
    }
}

/// `Ok(())` when the generators positively span R^3, else a separating wrench.
pub fn positive_span(ws: &WrenchSet) -> Result<(), Separator> {
    let m = ws.len();
    assert!(m > 0, "positive_span of an empty wrench set");
    match separating_pair(ws) {
        Ok(()) => return Ok(()),
        Err(Some(sep)) => return Err(sep),
        Err(None) => {}
    }
    // Rank 1: choose an axis not parallel to g_0.
    let e = ws.exact();
    let axis = (0..3)
        .find(|&a| {
            let mut u = [Dyadic::zero(), Dyadic::zero(), Dyadic::zero()];
            u[a] = Dyadic::one();
            cross3(&e[0], &u).iter().any(|x| !x.sign().is_zero())
        })
        .expect("a nonzero wrench is not parallel to every axis");
    Err(Separator::Axis { i: 0, axis })
}
