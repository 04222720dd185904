//! Exact scalar parameters: finger positions `t` and friction coefficients `mu`.
//!
//! A parameter is a rational `num/den` with `den > 0`. A double is the common case
//! (held as is: building big integers for every finger of a million-grasp batch would
//! cost more than deciding the grasps); a fraction such as `1/3` lets a user place fingers
//! exactly at non-dyadic points (the feet of concurrent normals, say). Predicates use the
//! pair as a positive rescaling, so no division happens in the exact kernel.

use num_bigint::BigInt;
use num_traits::{Signed, ToPrimitive, Zero};

use super::{Approx, Dyadic, Sign};

#[derive(Clone, Debug, PartialEq)]
enum Repr {
    Double(f64),
    /// Boxed: a double is the common case, and a finger (an edge and its parameter) then
    /// stays a few words (not a hundred bytes), which a batch of millions of records moves
    /// around.
    Ratio(Box<Ratio>),
}

#[derive(Clone, Debug, PartialEq)]
struct Ratio {
    num: Dyadic,
    den: Dyadic,
    approx: Approx,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ExactParam {
    repr: Repr,
}

/// A parameter that could not be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ParamError {
    NonFinite,
    ZeroDenominator,
}

/// `num / den` in doubles, both cut to their leading 1,000 bits first when longer: a
/// fraction of two integers beyond the double range (the exact witness of a part with
/// coordinates near 2^1000) still has its value, within a relative 2^-990.
fn ratio_value(num: &BigInt, den: &BigInt) -> f64 {
    let bits = num.bits().max(den.bits());
    let cut = bits.saturating_sub(1000);
    let (n, d) = if cut > 0 { (num >> cut, den >> cut) } else { (num.clone(), den.clone()) };
    n.to_f64().unwrap_or(f64::NAN) / d.to_f64().unwrap_or(f64::NAN)
}

impl ExactParam {
    pub fn from_f64(x: f64) -> Result<ExactParam, ParamError> {
        if !x.is_finite() {
            return Err(ParamError::NonFinite);
        }
        Ok(ExactParam { repr: Repr::Double(x) })
    }

    /// The rational `num/den`; the sign is carried by the numerator.
    pub fn from_ratio(num: BigInt, den: BigInt) -> Result<ExactParam, ParamError> {
        if den.is_zero() {
            return Err(ParamError::ZeroDenominator);
        }
        let (num, den) = if den.is_negative() { (-num, -den) } else { (num, den) };
        let value = ratio_value(&num, &den);
        if !value.is_finite() {
            return Err(ParamError::NonFinite);
        }
        let dyadic_den = (&den & (&den - 1u32)).is_zero();
        if dyadic_den && num.magnitude().bits() <= 53 && den.bits() <= 1000 {
            // Exactly a double: keep the fast representation.
            return Ok(ExactParam { repr: Repr::Double(value) });
        }
        // Two conversions and a division round three times: 1e-15 relative covers it.
        let e = value.abs() * 1.0e-15 + f64::MIN_POSITIVE;
        Ok(ExactParam {
            repr: Repr::Ratio(Box::new(Ratio {
                num: Dyadic::from_bigint(num),
                den: Dyadic::from_bigint(den),
                approx: Approx::with_error(value, e),
            })),
        })
    }

    pub fn approx(&self) -> Approx {
        match &self.repr {
            Repr::Double(x) => Approx::exact(*x),
            Repr::Ratio(r) => r.approx,
        }
    }

    /// `(num, den)` with `den > 0`, exactly.
    pub fn exact_pair(&self) -> (Dyadic, Dyadic) {
        match &self.repr {
            Repr::Double(x) => (Dyadic::from_f64(*x), Dyadic::one()),
            Repr::Ratio(r) => (r.num.clone(), r.den.clone()),
        }
    }

    /// Is the parameter exactly a double (so its decimal text reads back exactly)?
    pub fn is_double(&self) -> bool {
        matches!(self.repr, Repr::Double(_))
    }

    /// The nearest double (for reporting and constructions).
    pub fn value(&self) -> f64 {
        match &self.repr {
            Repr::Double(x) => *x,
            Repr::Ratio(r) => r.approx.v,
        }
    }

    /// Sign of the parameter.
    pub fn sign(&self) -> Sign {
        match &self.repr {
            Repr::Double(x) => Sign::of_f64(*x),
            Repr::Ratio(r) => r.num.sign(),
        }
    }

    /// Exact comparison with an integer.
    pub fn cmp_int(&self, k: i64) -> std::cmp::Ordering {
        match &self.repr {
            Repr::Double(x) => x.partial_cmp(&(k as f64)).expect("finite"),
            Repr::Ratio(r) => r.num.cmp_exact(&r.den.mul(&Dyadic::from_f64(k as f64))),
        }
    }

    /// The exact value as `"p/q"` (or `"p"`).
    pub fn to_fraction_string(&self) -> String {
        match &self.repr {
            Repr::Double(x) => Dyadic::from_f64(*x).to_fraction_string(),
            Repr::Ratio(r) => {
                let (nm, ne) = r.num.parts();
                let (dm, de) = r.den.parts();
                // Both exponents are >= 0 (integers); fold them into the integers.
                let n = nm.clone() << (ne as usize);
                let d = dm.clone() << (de as usize);
                // In lowest terms.
                let g = num_integer::Integer::gcd(&n, &d);
                if g > BigInt::from(1) {
                    format!("{}/{}", n / &g, d / &g)
                } else {
                    format!("{n}/{d}")
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regression: a fraction of integers beyond the double range (the exact witness of a
    /// part scaled by 2^1017) had the value inf/inf and was refused as non-finite.
    #[test]
    fn fractions_of_huge_integers_have_their_value() {
        let big = BigInt::from(1) << 2100u32;
        let cases: [(BigInt, BigInt, f64); 4] = [
            (&big + 1, &big * 3, 1.0 / 3.0),
            (&big * 2, &big * 7, 2.0 / 7.0),
            (BigInt::from(5), big.clone(), 0.0),
            (-(&big) * 3, &big * 4, -0.75),
        ];
        for (num, den, want) in cases {
            let p = ExactParam::from_ratio(num.clone(), den.clone()).expect("finite");
            let a = p.approx();
            assert!((a.v - want).abs() <= 1e-15 * want.abs() + f64::MIN_POSITIVE, "{} vs {want}", a.v);
            // The filter's interval holds the exact value: num / den - v within e.
            let sign = |x: f64| Dyadic::from_bigint(num.clone()).sub(&Dyadic::from_bigint(den.clone()).mul(&Dyadic::from_f64(x))).sign();
            assert_ne!(sign(a.v - a.e), Sign::Negative, "below the interval");
            assert_ne!(sign(a.v + a.e), Sign::Positive, "above the interval");
        }
        assert_eq!(ExactParam::from_ratio(big.clone() << 2000u32, BigInt::from(3)), Err(ParamError::NonFinite));
    }
}
