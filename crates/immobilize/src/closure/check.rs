//! The verdicts for one grasp: validation, form and force closure, second order, margin.

use super::region::{force_placement_margin, placement_margin};
use super::positive_span::{positive_span, spans, Separator};
use super::second_order::{self, SecondOrderMethod};
use crate::kernel::{primitive_direction, Dyadic, ExactParam, Sign};
use crate::part::{validate_fingers, Finger, FingerError, Part, Polygon};
use crate::wrench::WrenchSet;

/// What to compute besides form closure.
#[derive(Clone, Copy, Debug)]
pub struct CheckOptions {
    pub second_order: bool,
    pub margin: bool,
    /// Build exact certificate vectors for negative verdicts.
    pub certificates: bool,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions { second_order: true, margin: true, certificates: true }
    }
}

/// The verdicts on one grasp.
#[derive(Clone, Debug)]
pub struct GraspVerdict {
    pub form_closure: bool,
    /// For a negative form-closure verdict: a wrench c with `c . g >= 0` for every
    /// frictionless generator g (exact, in the engine's wrench coordinates).
    pub form_certificate: Option<[Dyadic; 3]>,
    /// Only when a friction coefficient was given.
    pub force_closure: Option<bool>,
    pub force_certificate: Option<[Dyadic; 3]>,
    pub second_order: Option<bool>,
    pub second_order_method: Option<SecondOrderMethod>,
    /// Only for form-closure grasps: the exact robustness radius of the placement (see
    /// [`super::region::placement_margin`]).
    pub margin: Option<f64>,
    /// Only for force-closure grasps (a friction coefficient given): how far every edge
    /// finger may slide and keep force closure ([`super::region::force_placement_margin`];
    /// the margin when `mu = 0`).
    pub force_margin: Option<f64>,
    /// The wrench-space quality of the placement with frictionless fingers
    /// ([`super::quality`]), 0 unless in form closure.
    pub quality: f64,
    /// The same with the friction cones of `mu`, when a friction coefficient was given.
    pub force_quality: Option<f64>,
}

/// Checks a friction coefficient: finite (guaranteed by construction) and `>= 0`.
pub fn validate_mu(mu: &ExactParam) -> Result<(), FingerError> {
    if mu.sign() == Sign::Negative {
        return Err(FingerError::BadMu { mu: format!("{}", mu.value()) });
    }
    Ok(())
}

/// All verdicts on one grasp. Every boolean is decided exactly.
pub fn check_grasp(
    part: &Polygon,
    fingers: &[Finger],
    mu: Option<&ExactParam>,
    opts: CheckOptions,
) -> Result<GraspVerdict, FingerError> {
    validate_fingers(part, fingers)?;
    if let Some(m) = mu {
        validate_mu(m)?;
    }
    Ok(check_valid_grasp(part, fingers, mu, opts))
}

/// [`check_grasp`] for fingers and `mu` already validated (the batch validates once).
pub fn check_valid_grasp(
    part: &Polygon,
    fingers: &[Finger],
    mu: Option<&ExactParam>,
    opts: CheckOptions,
) -> GraspVerdict {
    let ws = WrenchSet::new(part, fingers, None);
    // The wrenches are the working frame's (torques times 2^-scale): the part's
    // certificate has its torque component scaled back, then made primitive again.
    let cert = |sep: &Separator, ws: &WrenchSet| {
        if opts.certificates {
            let [x, y, z] = sep.vector(ws);
            Some(primitive_direction(&[x, y, part.torque_component_in_part_units(&z)]))
        } else {
            None
        }
    };
    let decide = |ws: &WrenchSet| -> (bool, Option<[Dyadic; 3]>) {
        if opts.certificates {
            match positive_span(ws) {
                Ok(()) => (true, None),
                Err(s) => (false, cert(&s, ws)),
            }
        } else {
            (spans(ws), None)
        }
    };
    let (form_closure, form_certificate) = decide(&ws);
    let (force_closure, force_certificate) = match mu {
        None => (None, None),
        // Friction cones contain the normals: form closure implies force closure.
        Some(_) if form_closure => (Some(true), None),
        Some(m) => {
            let (ok, c) = decide(&WrenchSet::new(part, fingers, Some(m)));
            (Some(ok), c)
        }
    };
    let (second_order, second_order_method) = if !opts.second_order {
        (None, None)
    } else if form_closure {
        (Some(true), Some(SecondOrderMethod::FormClosure))
    } else {
        let (ok, how) = second_order::immobile(&ws);
        (Some(ok), Some(how))
    };
    let margin = if opts.margin && form_closure { Some(part.to_part_length(placement_margin(part, fingers))) } else { None };
    let force_margin = match (mu, force_closure) {
        // Frictionless fingers: force closure is form closure, and its margin the margin.
        (Some(m), Some(true)) if m.sign().is_zero() => margin,
        (Some(m), Some(true)) if opts.margin => Some(part.to_part_length(force_placement_margin(part, fingers, m))),
        _ => None,
    };
    GraspVerdict {
        form_closure,
        form_certificate,
        force_closure,
        force_certificate,
        second_order,
        second_order_method,
        margin,
        force_margin,
        quality: if form_closure { super::quality::quality(part, fingers, 0.0) } else { 0.0 },
        force_quality: match (mu, force_closure) {
            (Some(m), Some(true)) => Some(super::quality::quality(part, fingers, m.value())),
            (Some(_), _) => Some(0.0),
            _ => None,
        },
    }
}

/// The verdicts a part kind gives on one grasp: form closure, force closure with `mu`,
/// second-order immobility, the margin, with certificates.
pub trait Check: Part {
    /// All verdicts on one grasp; every boolean decided exactly. Bad fingers or a
    /// negative `mu` give the error that names them.
    fn check(&self, fingers: &[Self::Finger], mu: Option<&ExactParam>, opts: CheckOptions) -> Result<GraspVerdict, FingerError>;
}

impl Check for Polygon {
    fn check(&self, fingers: &[Finger], mu: Option<&ExactParam>, opts: CheckOptions) -> Result<GraspVerdict, FingerError> {
        check_grasp(self, fingers, mu, opts)
    }
}
