//! The floating-point filter: a double with a rigorous absolute error bound.
//!
//! `Approx { v, e }` stands for an unknown exact value `x` with `|x - v| <= e`. Each
//! operation computes its own rounding error exactly with an error-free transformation
//! (Knuth's TwoSum, Dekker's TwoProduct with Veltkamp splitting) and adds it to the
//! propagated bounds, so a computation that is exact in floating point ends with `e == 0`
//! and decides even a zero sign. The bound itself is accumulated with rounding, which we
//! cover by inflating it by a relative `2^-48` at every step, far more than the few
//! ulps that summing three non-negative terms can lose. Overflow, non-finite values and
//! results near the underflow threshold make the value inconclusive, never wrong: the
//! exact kernel then decides.

/// A double with an absolute error bound (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approx {
    /// The computed value.
    pub v: f64,
    /// A bound on `|exact - v|`.
    pub e: f64,
}

const INFLATE: f64 = 1.0 + 1.0 / 281_474_976_710_656.0; // 1 + 2^-48
/// Below this magnitude TwoProduct may lose its exactness to underflow.
const TINY: f64 = 1.0e-280;
/// Absolute error that covers any underflow in one product near `TINY`.
const UNDERFLOW_ERR: f64 = 1.0e-290;
/// Above this magnitude Veltkamp splitting may overflow.
const HUGE: f64 = 1.0e290;
const SPLITTER: f64 = 134_217_729.0; // 2^27 + 1

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    let err = (a - (s - bb)) + (b - bb);
    (s, err)
}

#[inline]
fn split(a: f64) -> (f64, f64) {
    let c = SPLITTER * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

#[inline]
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    let err = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    (p, err)
}

impl Approx {
    /// An exactly known double.
    #[inline]
    pub fn exact(v: f64) -> Approx {
        Approx { v, e: 0.0 }
    }

    /// A value with a given error bound.
    #[inline]
    pub fn with_error(v: f64, e: f64) -> Approx {
        Approx { v, e }
    }

    #[inline]
    pub fn neg(self) -> Approx {
        Approx { v: -self.v, e: self.e }
    }

    #[inline]
    pub fn add(self, o: Approx) -> Approx {
        let (s, err) = two_sum(self.v, o.v);
        let e = self.e + o.e + err.abs();
        Approx { v: s, e: if e == 0.0 { 0.0 } else { e * INFLATE } }
    }

    #[inline]
    pub fn mul(self, o: Approx) -> Approx {
        let a = self.v;
        let b = o.v;
        if !(a.abs() < HUGE && b.abs() < HUGE) {
            // Splitting could overflow; the exact kernel will decide.
            return Approx { v: a * b, e: f64::INFINITY };
        }
        if (a == 0.0 && self.e == 0.0) || (b == 0.0 && o.e == 0.0) {
            // An exact zero factor: the product is exactly zero, however uncertain the
            // other (the zero columns of rectilinear wrenches stay certain).
            return Approx::exact(0.0);
        }
        let (p, err) = two_product(a, b);
        let mut e = a.abs() * o.e + b.abs() * self.e + self.e * o.e + err.abs();
        let inexact = self.e != 0.0 || o.e != 0.0 || err != 0.0;
        if inexact || p != 0.0 && p.abs() < TINY || (p == 0.0 && a != 0.0 && b != 0.0) {
            // The bound's own products may underflow; keep it above anything they lose.
            e = e * INFLATE + UNDERFLOW_ERR;
        }
        Approx { v: p, e }
    }

    /// The sign when it is certain, `None` when the exact kernel must decide.
    #[inline]
    pub fn sign(self) -> Option<crate::kernel::Sign> {
        use crate::kernel::Sign;
        if !self.v.is_finite() || !self.e.is_finite() {
            return None;
        }
        if self.v > self.e {
            Some(Sign::Positive)
        } else if -self.v > self.e {
            Some(Sign::Negative)
        } else if self.e == 0.0 {
            Some(Sign::Zero)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Sign;

    #[test]
    fn an_exact_zero_factor_gives_an_exact_zero() {
        let uncertain = Approx::with_error(0.1, 1e-17);
        let z = Approx::exact(0.0).mul(uncertain);
        assert_eq!((z.v, z.e), (0.0, 0.0));
        assert_eq!(uncertain.mul(Approx::exact(0.0)).sign(), Some(Sign::Zero));
        // A zero that is only approximately zero stays uncertain.
        assert_eq!(Approx::with_error(0.0, 1e-20).mul(uncertain).sign(), None);
    }

    #[test]
    fn exact_integer_computation_has_zero_error() {
        let a = Approx::exact(3.0).mul(Approx::exact(4.0));
        let b = Approx::exact(6.0).mul(Approx::exact(2.0));
        let d = a.add(b.neg());
        assert_eq!(d.e, 0.0);
        assert_eq!(d.sign(), Some(Sign::Zero));
    }

    #[test]
    fn rounding_is_bounded() {
        // 0.1 + 0.2 rounds; the bound must cover the true sum of the two doubles.
        let s = Approx::exact(0.1).add(Approx::exact(0.2));
        assert!(s.e > 0.0);
        let t = s.add(Approx::exact(-0.30000000000000004));
        // The exact sum of the doubles 0.1 and 0.2 is below 0.30000000000000004.
        assert_ne!(t.sign(), Some(Sign::Positive));
    }

    #[test]
    fn cancellation_is_inconclusive_not_wrong() {
        let big = 1.0e17;
        let x = Approx::exact(big).add(Approx::exact(1.0)).add(Approx::exact(-big));
        // exact value is 1; the filter may not know it, but must never say <= 0.
        match x.sign() {
            Some(s) => assert_eq!(s, Sign::Positive),
            None => {}
        }
    }

    #[test]
    fn overflow_is_inconclusive() {
        let x = Approx::exact(1e300).mul(Approx::exact(1e300));
        assert_eq!(x.sign(), None);
    }
}
