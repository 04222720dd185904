//! Exact dyadic rationals `m * 2^e` with a big-integer mantissa.
//!
//! Every double is one, and so is every ring expression in doubles: the exact kernel
//! needs no division and no gcd. Mantissas are kept odd (or zero) so equal values share
//! one representation and the numbers stay as short as they can.

use num_bigint::{BigInt, Sign as BigSign};
use num_traits::{One, ToPrimitive, Zero};

use super::Sign;

/// An exact dyadic rational `mant * 2^exp`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Dyadic {
    mant: BigInt,
    exp: i64,
}

impl Dyadic {
    pub fn zero() -> Dyadic {
        Dyadic { mant: BigInt::zero(), exp: 0 }
    }

    pub fn one() -> Dyadic {
        Dyadic { mant: BigInt::one(), exp: 0 }
    }

    /// The exact value of a finite double. Panics on non-finite input, which validation
    /// rules out before any predicate runs.
    pub fn from_f64(x: f64) -> Dyadic {
        assert!(x.is_finite(), "Dyadic::from_f64 on a non-finite value");
        if x == 0.0 {
            return Dyadic::zero();
        }
        let bits = x.to_bits();
        let negative = bits >> 63 == 1;
        let biased = ((bits >> 52) & 0x7ff) as i64;
        let frac = bits & 0x000f_ffff_ffff_ffff;
        let (m, e) = if biased == 0 { (frac, -1074) } else { (frac | (1u64 << 52), biased - 1075) };
        let mut d = Dyadic { mant: BigInt::from(m), exp: e };
        if negative {
            d.mant = -d.mant;
        }
        d.normalize();
        d
    }

    pub fn from_bigint(m: BigInt) -> Dyadic {
        let mut d = Dyadic { mant: m, exp: 0 };
        d.normalize();
        d
    }

    fn normalize(&mut self) {
        if self.mant.is_zero() {
            self.exp = 0;
            return;
        }
        if let Some(tz) = self.mant.trailing_zeros() {
            if tz > 0 {
                self.mant >>= tz;
                self.exp += tz as i64;
            }
        }
    }

    pub fn add(&self, o: &Dyadic) -> Dyadic {
        if self.mant.is_zero() {
            return o.clone();
        }
        if o.mant.is_zero() {
            return self.clone();
        }
        let e = self.exp.min(o.exp);
        let a = &self.mant << ((self.exp - e) as usize);
        let b = &o.mant << ((o.exp - e) as usize);
        let mut d = Dyadic { mant: a + b, exp: e };
        d.normalize();
        d
    }

    pub fn sub(&self, o: &Dyadic) -> Dyadic {
        self.add(&o.neg())
    }

    pub fn mul(&self, o: &Dyadic) -> Dyadic {
        if self.mant.is_zero() || o.mant.is_zero() {
            return Dyadic::zero();
        }
        // Products of odd mantissas are odd: no normalisation needed.
        Dyadic { mant: &self.mant * &o.mant, exp: self.exp + o.exp }
    }

    pub fn neg(&self) -> Dyadic {
        Dyadic { mant: -&self.mant, exp: self.exp }
    }

    pub fn sign(&self) -> Sign {
        match self.mant.sign() {
            BigSign::Minus => Sign::Negative,
            BigSign::NoSign => Sign::Zero,
            BigSign::Plus => Sign::Positive,
        }
    }

    pub fn abs(&self) -> Dyadic {
        Dyadic { mant: self.mant.magnitude().clone().into(), exp: self.exp }
    }

    /// Exact comparison.
    pub fn cmp_exact(&self, o: &Dyadic) -> std::cmp::Ordering {
        match self.sub(o).sign() {
            Sign::Negative => std::cmp::Ordering::Less,
            Sign::Zero => std::cmp::Ordering::Equal,
            Sign::Positive => std::cmp::Ordering::Greater,
        }
    }

    /// Nearest double (for reporting constructions, never for decisions).
    pub fn to_f64(&self) -> f64 {
        if self.mant.is_zero() {
            return 0.0;
        }
        let bits = self.mant.bits() as i64;
        let (m, e) = if bits > 62 {
            let shift = bits - 62;
            (&self.mant >> (shift as usize), self.exp + shift)
        } else {
            (self.mant.clone(), self.exp)
        };
        let mf = m.to_f64().unwrap_or(0.0);
        ldexp(mf, e)
    }

    /// The value as a reduced fraction `"p/q"` (or `"p"` when an integer).
    pub fn to_fraction_string(&self) -> String {
        if self.exp >= 0 {
            format!("{}", &self.mant << (self.exp as usize))
        } else {
            let den = BigInt::one() << ((-self.exp) as usize);
            format!("{}/{}", self.mant, den)
        }
    }

    /// `self * 2^k`, exactly.
    pub fn mul_pow2(&self, k: i64) -> Dyadic {
        if self.mant.is_zero() {
            return self.clone();
        }
        Dyadic { mant: self.mant.clone(), exp: self.exp + k }
    }

    /// Mantissa and exponent (`value = mant * 2^exp`).
    pub fn parts(&self) -> (&BigInt, i64) {
        (&self.mant, self.exp)
    }
}

/// The same direction as v with coprime integer coordinates (a positive rescaling).
pub fn primitive_direction(v: &[Dyadic; 3]) -> [Dyadic; 3] {
    use num_integer::Integer;
    let nonzero: Vec<&Dyadic> = v.iter().filter(|x| !x.mant.is_zero()).collect();
    let Some(min_exp) = nonzero.iter().map(|x| x.exp).min() else { return v.clone() };
    let ints: Vec<BigInt> = v
        .iter()
        .map(|x| if x.mant.is_zero() { BigInt::zero() } else { &x.mant << ((x.exp - min_exp) as usize) })
        .collect();
    let g = ints.iter().fold(BigInt::zero(), |g, x| g.gcd(x));
    let out: Vec<Dyadic> = ints.into_iter().map(|x| Dyadic::from_bigint(x / &g)).collect();
    [out[0].clone(), out[1].clone(), out[2].clone()]
}

/// `x * 2^e`, exact whenever the result is a normal double or a subnormal that keeps
/// every bit (the working frame of a polygon scales by it, too).
pub(crate) fn ldexp(mut x: f64, mut e: i64) -> f64 {
    // Step in ranges that powi represents exactly, so no spurious overflow or underflow.
    while e > 1000 {
        x *= 2f64.powi(1000);
        e -= 1000;
        if x.is_infinite() {
            return x;
        }
    }
    while e < -1000 {
        x *= 2f64.powi(-1000);
        e += 1000;
        if x == 0.0 {
            return x;
        }
    }
    x * 2f64.powi(e as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_round_trip() {
        for &x in &[1.0, -0.1, 1e-300, 5e-324, 1.7976931348623157e308, 1e9 + 0.5, 3.0] {
            assert_eq!(Dyadic::from_f64(x).to_f64(), x);
        }
    }

    #[test]
    fn exact_cancellation() {
        let big = Dyadic::from_f64(1e17);
        let one = Dyadic::from_f64(1.0);
        let x = big.add(&one).sub(&big);
        assert_eq!(x, one);
    }

    #[test]
    fn fraction_strings() {
        assert_eq!(Dyadic::from_f64(0.75).to_fraction_string(), "3/4");
        assert_eq!(Dyadic::from_f64(-8.0).to_fraction_string(), "-8");
        assert_eq!(Dyadic::zero().to_fraction_string(), "0");
    }
}
