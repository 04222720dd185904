//! Static error bounds for the two predicates the closure tests call most: the sign of
//! a 3x3 determinant and the nonvanishing of a cross product. They cost a few flops
//! more than the plain evaluation and decide almost every generic case; what they
//! leave open goes to [`Approx`] and then to [`Dyadic`](super::Dyadic).

use super::{Approx, Dyadic, Ring, Sign};

/// 2^-48: covers the rounding of a 3x3 determinant (Shewchuk's 7u + 56u^2 permanent
/// bound) plus the rounding of the bound's own evaluation, with room to spare.
const STATIC_REL: f64 = 1.0 / 281_474_976_710_656.0;
/// Below this the relative bounds may fail to underflow; let the next filter decide.
const STATIC_TINY: f64 = 1.0e-250;

/// Sign of `det(a, b, c)` when a static bound decides it. With `x~` the computed entries
/// and `e` their error bounds, `|D(x) - D(x~)| <= P(|x~| + e) - P(|x~|)` (P the permanent
/// of absolute values: the determinant is multilinear with unit coefficients) and the
/// rounding of `D(x~)` is below `7u P(|x~|)`.
#[inline]
pub fn det3_static(a: &[Approx; 3], b: &[Approx; 3], c: &[Approx; 3]) -> Option<Sign> {
    let (a0, a1, a2) = (a[0].v, a[1].v, a[2].v);
    let (b0, b1, b2) = (b[0].v, b[1].v, b[2].v);
    let (c0, c1, c2) = (c[0].v, c[1].v, c[2].v);
    let d = a0 * (b1 * c2 - b2 * c1) - a1 * (b0 * c2 - b2 * c0) + a2 * (b0 * c1 - b1 * c0);
    let perm = |a0: f64, a1: f64, a2: f64, b0: f64, b1: f64, b2: f64, c0: f64, c1: f64, c2: f64| {
        a0 * (b1 * c2 + b2 * c1) + a1 * (b0 * c2 + b2 * c0) + a2 * (b0 * c1 + b1 * c0)
    };
    let p = perm(a0.abs(), a1.abs(), a2.abs(), b0.abs(), b1.abs(), b2.abs(), c0.abs(), c1.abs(), c2.abs());
    let exact_inputs = a.iter().chain(b).chain(c).all(|x| x.e == 0.0);
    let bound = if exact_inputs {
        STATIC_REL * p
    } else {
        let u = |x: &Approx| x.v.abs() + x.e;
        let pe = perm(u(&a[0]), u(&a[1]), u(&a[2]), u(&b[0]), u(&b[1]), u(&b[2]), u(&c[0]), u(&c[1]), u(&c[2]));
        (pe - p) + STATIC_REL * pe
    };
    // Underflow in a product loses at most 2^-1074 absolutely, scaled by one factor.
    let m = a.iter().chain(b).chain(c).fold(1.0f64, |m, x| m.max(x.v.abs() + x.e));
    let bound = bound + m * 1.0e-300;
    if !(bound.is_finite() && d.is_finite()) || p < STATIC_TINY && p != 0.0 {
        return None;
    }
    if d > bound {
        Some(Sign::Positive)
    } else if -d > bound {
        Some(Sign::Negative)
    } else {
        None
    }
}

/// The four triples of four rows, each without one index (the `l`-th without row `l`),
/// in increasing order: the minors `D_l` of Cramer's rule for four wrenches.
pub const MINOR_TRIPLES: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];

/// The signs of the four 3x3 minors of four rows, `det(w[j], w[k], w[l])` for the
/// triples of [`MINOR_TRIPLES`], each where a static bound decides
/// it, the bound of [`det3_static`]. Each minor is expanded along the torque column,
/// `t_a (b x c) - t_b (a x c) + t_c (a x b)` with the 2x2 cross products of the first two
/// columns shared among the minors: [`det3_static`]'s formula on a cyclic permutation of
/// the transposed rows, so the same value and the same rounding bound.
pub fn minors4_static(w: &[[Approx; 3]; 4]) -> [Option<Sign>; 4] {
    let v = |i: usize, k: usize| w[i][k].v;
    let u = |i: usize, k: usize| w[i][k].v.abs() + w[i][k].e;
    // Per pair x < y: the cross product, its permanent, and the permanent inflated by
    // the entries' error bounds.
    let mut c = [[0.0f64; 4]; 4];
    let mut p = [[0.0f64; 4]; 4];
    let mut pe = [[0.0f64; 4]; 4];
    for x in 0..4 {
        for y in x + 1..4 {
            c[x][y] = v(x, 0) * v(y, 1) - v(y, 0) * v(x, 1);
            p[x][y] = (v(x, 0) * v(y, 1)).abs() + (v(y, 0) * v(x, 1)).abs();
            pe[x][y] = u(x, 0) * u(y, 1) + u(y, 0) * u(x, 1);
        }
    }
    let exact: [bool; 4] = std::array::from_fn(|i| w[i].iter().all(|x| x.e == 0.0));
    let m = w.iter().flatten().fold(1.0f64, |m, x| m.max(x.v.abs() + x.e));
    MINOR_TRIPLES.map(|[a, b, cc]| {
        let (ta, tb, tc) = (v(a, 2), v(b, 2), v(cc, 2));
        let d = ta * c[b][cc] - tb * c[a][cc] + tc * c[a][b];
        let perm = ta.abs() * p[b][cc] + tb.abs() * p[a][cc] + tc.abs() * p[a][b];
        let bound = if exact[a] && exact[b] && exact[cc] {
            STATIC_REL * perm
        } else {
            let pu = u(a, 2) * pe[b][cc] + u(b, 2) * pe[a][cc] + u(cc, 2) * pe[a][b];
            (pu - perm) + STATIC_REL * pu
        };
        let bound = bound + m * 1.0e-300;
        if !(bound.is_finite() && d.is_finite()) || perm < STATIC_TINY && perm != 0.0 {
            None
        } else if d > bound {
            Some(Sign::Positive)
        } else if -d > bound {
            Some(Sign::Negative)
        } else {
            None
        }
    })
}

/// True when some component of `a x b` is certainly nonzero (static bound as above).
#[inline]
pub fn cross_nonzero_static(a: &[Approx; 3], b: &[Approx; 3]) -> bool {
    let minor = |i: usize, j: usize| {
        let d = a[i].v * b[j].v - a[j].v * b[i].v;
        let p = (a[i].v * b[j].v).abs() + (a[j].v * b[i].v).abs();
        let pe = (a[i].v.abs() + a[i].e) * (b[j].v.abs() + b[j].e) + (a[j].v.abs() + a[j].e) * (b[i].v.abs() + b[i].e);
        let bound = (pe - p) + STATIC_REL * pe + 1.0e-300 * (1.0 + pe.sqrt());
        bound.is_finite() && !(p < STATIC_TINY) && d.abs() > bound
    };
    minor(1, 2) || minor(2, 0) || minor(0, 1)
}

/// Exact sign of the determinant of three wrench rows given as doubles: the full
/// cascade (static bound, error-tracking filter, exact).
pub fn orient3(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Sign {
    let ap = |w: [f64; 3]| [Approx::exact(w[0]), Approx::exact(w[1]), Approx::exact(w[2])];
    let (x, y, z) = (ap(a), ap(b), ap(c));
    if let Some(s) = det3_static(&x, &y, &z) {
        return s;
    }
    if let Some(s) = super::det3(&x, &y, &z).sign() {
        return s;
    }
    let ex = |w: [f64; 3]| [Dyadic::from_f64(w[0]), Dyadic::from_f64(w[1]), Dyadic::from_f64(w[2])];
    super::det3(&ex(a), &ex(b), &ex(c)).certain_sign().expect("exact")
}

#[cfg(test)]
mod tests {
    use super::{det3_static, minors4_static, orient3, MINOR_TRIPLES};
    use crate::kernel::{Approx, Sign};
    use rand::{Rng, SeedableRng};

    /// The shared minors against [`orient3`] (exact) on exact rows, with nearly dependent
    /// rows (the fourth a rounded combination of two others, a row scaled by a tiny
    /// factor), and against [`det3_static`] on rows with error bounds: wherever both
    /// decide they agree, and the shared minors decide as often.
    #[test]
    fn shared_minors_decide_like_the_determinants() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let (mut decided, mut undecided, mut fewer) = (0, 0, 0);
        for k in 0..40_000 {
            let mut rows: [[f64; 3]; 4] = std::array::from_fn(|_| std::array::from_fn(|_| rng.gen_range(-10.0..10.0)));
            match k % 4 {
                1 => {
                    let s: f64 = rng.gen_range(-2.0..2.0);
                    rows[3] = std::array::from_fn(|i| rows[0][i] + s * rows[1][i]);
                }
                2 => rows[2] = rows[2].map(|x| x * 1e-12),
                _ => {}
            }
            let err = if k % 3 == 0 { 0.0 } else { rng.gen_range(0.0..1e-9) };
            let w: [[Approx; 3]; 4] = rows.map(|r| r.map(|x| Approx { v: x, e: err * x.abs() }));
            let got = minors4_static(&w);
            for (l, [a, b, c]) in MINOR_TRIPLES.into_iter().enumerate() {
                let single = det3_static(&w[a], &w[b], &w[c]);
                match got[l] {
                    Some(s) => {
                        decided += 1;
                        if err == 0.0 {
                            assert_eq!(s, orient3(rows[a], rows[b], rows[c]), "{rows:?}");
                        }
                        if let Some(t) = single {
                            assert_eq!(s, t, "{rows:?}");
                        }
                        assert!(s != Sign::Zero);
                    }
                    None => {
                        undecided += 1;
                        fewer += single.is_some() as usize;
                    }
                }
            }
        }
        assert!(decided > 100_000 && undecided > 5_000 && fewer * 100 < decided, "{decided} {undecided} {fewer}");
    }
}
