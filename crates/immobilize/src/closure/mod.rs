//! Closure tests for given fingers: form closure, force closure, second-order immobility,
//! a quality figure and certificates.
//!
//! - Form closure (thesis Theorem 2.2): the frictionless wrenches positively span the
//!   3-D wrench space. [`positive_span`] decides it with orientation signs only.
//! - Force closure (thesis section 2.3): the same for the friction-cone edges.
//! - Second-order immobility (thesis section 2.2): the Rimon-Burdick test on the
//!   curvature form of the contacts, and the CSU condition (Lemma 2.3) for three fingers
//!   on three edges; see [`second_order`].
//! - The margin: how far every edge finger may slide along its edge, in the part's length
//!   unit, with the grasp staying in form closure
//!   ([`region::placement_margin`]), and whether a whole box of placements holds
//!   ([`region::region_holds`]), thesis chapter 7.
//! - The quality: Ferrari and Canny's epsilon of the unit contact wrenches
//!   ([`quality::quality`]).

mod batch;
mod check;
pub mod positive_span;
pub mod quality;
pub mod region;
pub mod second_order;

pub use batch::{check_batch, BatchOptions, BatchResult};
pub use check::{check_grasp, check_valid_grasp, validate_mu, Check, CheckOptions, GraspVerdict};
pub use crate::part::{validate_fingers, MAX_FINGERS};
pub use positive_span::{positive_span, Separator};
pub use second_order::{csu_condition, SecondOrderMethod};
