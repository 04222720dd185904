//! Number types and exact sign predicates.
//!
//! Every yes/no the engine reports is the sign of a polynomial in the input numbers
//! (coordinates, finger parameters, friction coefficients). An `f64` input is an exact
//! dyadic rational, so such a sign is well defined. We evaluate each polynomial twice at
//! most:
//!
//! 1. in [`Approx`]: a double together with a rigorous bound on its absolute error,
//!    tracked operation by operation with error-free transformations (TwoSum, TwoProduct),
//!    so computations that happen to be exact (integer or small dyadic data, the usual
//!    case in CAD files) carry a zero error bound and decide even a zero sign;
//! 2. only if that is inconclusive, in [`Dyadic`]: an exact big-integer mantissa with a
//!    binary exponent. No division is ever needed: rational parameters `p/q` enter as a
//!    positive rescaling by `q`, which keeps every sign.
//!
//! The number type picks the kernel: predicates are written once, generically over
//! [`Ring`], as in georust's `robust` and CGAL's filtered kernels.

mod approx;
mod dyadic;
mod param;
mod ring;
mod sign;
mod static_filter;

pub use approx::Approx;
pub use dyadic::{primitive_direction, Dyadic};
pub(crate) use dyadic::ldexp;
pub use param::ExactParam;
pub use ring::{cross3, det2, det3, dot3, Ring};
pub use sign::Sign;
pub use static_filter::{cross_nonzero_static, det3_static, minors4_static, orient3, MINOR_TRIPLES};

/// Orientation of three points: the exact sign of `(b - a) x (c - a)`.
///
/// Shewchuk's adaptive predicate (the `robust` crate) assumes that no intermediate
/// product underflows or overflows, which parts at 2^-540 or 2^600 scale break; the
/// error-tracking filter guards both, so we run it first and the exact kernel after.
pub fn orient2d(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    fn eval<R: Ring>(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> R {
        let ux = R::from_f64(b[0]).sub(&R::from_f64(a[0]));
        let uy = R::from_f64(b[1]).sub(&R::from_f64(a[1]));
        let vx = R::from_f64(c[0]).sub(&R::from_f64(a[0]));
        let vy = R::from_f64(c[1]).sub(&R::from_f64(a[1]));
        det2(&ux, &uy, &vx, &vy)
    }
    eval::<Approx>(a, b, c).sign().unwrap_or_else(|| eval::<Dyadic>(a, b, c).sign())
}

/// Exact sign of the dot product `(b - a) . (c - b)` of two coordinate differences.
pub fn dot_diff_sign(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Sign {
    fn eval<R: Ring>(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> R {
        let ux = R::from_f64(b[0]).sub(&R::from_f64(a[0]));
        let uy = R::from_f64(b[1]).sub(&R::from_f64(a[1]));
        let vx = R::from_f64(c[0]).sub(&R::from_f64(b[0]));
        let vy = R::from_f64(c[1]).sub(&R::from_f64(b[1]));
        ux.mul(&vx).add(&uy.mul(&vy))
    }
    eval::<Approx>(a, b, c).sign().unwrap_or_else(|| eval::<Dyadic>(a, b, c).sign())
}
