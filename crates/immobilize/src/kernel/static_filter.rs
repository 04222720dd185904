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
