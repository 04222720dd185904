//! Exact scalar parameters: finger positions `t` and friction coefficients `mu`.
//!
//! A parameter is a rational `num/den` with `den > 0`. A double is the common case
//! (`den` a power of two); a fraction such as `1/3` lets a user place fingers exactly at
//! non-dyadic points (the feet of concurrent normals, say). Predicates use the pair as a
//! positive rescaling, so no division happens in the exact kernel.

use num_bigint::BigInt;
use num_traits::{Signed, ToPrimitive, Zero};

use super::{Approx, Dyadic};

#[derive(Clone, Debug, PartialEq)]
pub struct ExactParam {
    approx: Approx,
    num: Dyadic,
    den: Dyadic,
    value: f64,
}

/// A parameter that could not be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ParamError {
    NonFinite,
    ZeroDenominator,
}

impl ExactParam {
    pub fn from_f64(x: f64) -> Result<ExactParam, ParamError> {
        if !x.is_finite() {
            return Err(ParamError::NonFinite);
        }
        Ok(ExactParam { approx: Approx::exact(x), num: Dyadic::from_f64(x), den: Dyadic::one(), value: x })
    }

    /// The rational `num/den`; the sign is carried by the numerator.
    pub fn from_ratio(num: BigInt, den: BigInt) -> Result<ExactParam, ParamError> {
        if den.is_zero() {
            return Err(ParamError::ZeroDenominator);
        }
        let (num, den) = if den.is_negative() { (-num, -den) } else { (num, den) };
        let nf = num.to_f64().unwrap_or(f64::NAN);
        let df = den.to_f64().unwrap_or(f64::NAN);
        let value = nf / df;
        if !value.is_finite() {
            return Err(ParamError::NonFinite);
        }
        let exact_double = den.bits() <= 1024
            && (&den & (&den - 1u32)).is_zero()
            && num.magnitude().bits() <= 53;
        // Converting each big integer and dividing rounds three times at most.
        let e = if exact_double { 0.0 } else { value.abs() * 1.0e-15 + f64::MIN_POSITIVE };
        Ok(ExactParam {
            approx: Approx::with_error(value, e),
            num: Dyadic::from_bigint(num),
            den: Dyadic::from_bigint(den),
            value,
        })
    }

    pub fn approx(&self) -> Approx {
        self.approx
    }
    pub fn num(&self) -> &Dyadic {
        &self.num
    }
    pub fn den(&self) -> &Dyadic {
        &self.den
    }
    /// The nearest double (for reporting and constructions).
    pub fn value(&self) -> f64 {
        self.value
    }

    /// Exact comparison with an integer bound: sign of `self - k`.
    pub fn cmp_int(&self, k: i64) -> std::cmp::Ordering {
        self.num.cmp_exact(&self.den.mul(&Dyadic::from_f64(k as f64)))
    }
}
