//! The number types predicates are written in once: [`Ring`] over `Approx` (the filter,
//! whose signs may be unknown) and `Dyadic` (exact).

use super::{Approx, Dyadic, ExactParam, Sign};

/// The operations a predicate may use: a commutative ring with exact embedding of doubles.
///
/// Predicates are written once against this trait and evaluated in [`Approx`] (the filter)
/// or in [`Dyadic`] (exact).
pub trait Ring: Clone + Sized {
    /// The exact value of a double (for `Approx`: with a zero error bound).
    fn from_f64(x: f64) -> Self;
    fn add(&self, o: &Self) -> Self;
    fn sub(&self, o: &Self) -> Self;
    fn mul(&self, o: &Self) -> Self;
    fn neg(&self) -> Self;
    /// A parameter `num/den` as the pair `(num, den)` with `den > 0`, to be used as a
    /// positive rescaling (the filter may use `(value, 1)`).
    fn from_param(p: &ExactParam) -> (Self, Self);
    /// `Some(sign)` when the sign is certain.
    fn certain_sign(&self) -> Option<Sign>;
}

impl Ring for Approx {
    fn from_f64(x: f64) -> Self {
        Approx::exact(x)
    }
    fn add(&self, o: &Self) -> Self {
        Approx::add(*self, *o)
    }
    fn sub(&self, o: &Self) -> Self {
        Approx::add(*self, o.neg())
    }
    fn mul(&self, o: &Self) -> Self {
        Approx::mul(*self, *o)
    }
    fn neg(&self) -> Self {
        Approx::neg(*self)
    }
    fn from_param(p: &ExactParam) -> (Self, Self) {
        (p.approx(), Approx::exact(1.0))
    }
    fn certain_sign(&self) -> Option<Sign> {
        self.sign()
    }
}

impl Ring for Dyadic {
    fn from_f64(x: f64) -> Self {
        Dyadic::from_f64(x)
    }
    fn add(&self, o: &Self) -> Self {
        Dyadic::add(self, o)
    }
    fn sub(&self, o: &Self) -> Self {
        Dyadic::sub(self, o)
    }
    fn mul(&self, o: &Self) -> Self {
        Dyadic::mul(self, o)
    }
    fn neg(&self) -> Self {
        Dyadic::neg(self)
    }
    fn from_param(p: &ExactParam) -> (Self, Self) {
        p.exact_pair()
    }
    fn certain_sign(&self) -> Option<Sign> {
        Some(self.sign())
    }
}

/// `a.x * b.y - a.y * b.x`
pub fn det2<R: Ring>(ax: &R, ay: &R, bx: &R, by: &R) -> R {
    ax.mul(by).sub(&ay.mul(bx))
}

/// Determinant of the 3x3 matrix with rows a, b, c (= a . (b x c)).
pub fn det3<R: Ring>(a: &[R; 3], b: &[R; 3], c: &[R; 3]) -> R {
    let m0 = det2(&b[1], &b[2], &c[1], &c[2]);
    let m1 = det2(&b[0], &b[2], &c[0], &c[2]);
    let m2 = det2(&b[0], &b[1], &c[0], &c[1]);
    a[0].mul(&m0).sub(&a[1].mul(&m1)).add(&a[2].mul(&m2))
}

/// Cross product a x b.
pub fn cross3<R: Ring>(a: &[R; 3], b: &[R; 3]) -> [R; 3] {
    [det2(&a[1], &a[2], &b[1], &b[2]), det2(&a[2], &a[0], &b[2], &b[0]), det2(&a[0], &a[1], &b[0], &b[1])]
}

/// Dot product a . b.
pub fn dot3<R: Ring>(a: &[R; 3], b: &[R; 3]) -> R {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
}

/// Plain doubles, for constructions (reported values) only: never for decisions.
impl Ring for f64 {
    fn from_f64(x: f64) -> Self {
        x
    }
    fn add(&self, o: &Self) -> Self {
        self + o
    }
    fn sub(&self, o: &Self) -> Self {
        self - o
    }
    fn mul(&self, o: &Self) -> Self {
        self * o
    }
    fn neg(&self) -> Self {
        -self
    }
    fn from_param(p: &ExactParam) -> (Self, Self) {
        (p.value(), 1.0)
    }
    fn certain_sign(&self) -> Option<Sign> {
        None
    }
}
