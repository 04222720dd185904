//! The search structures several enumerators share: the practical stand-ins for the
//! thesis' cutting trees and range-search structures (section 2.4). Each answers one
//! kind of query exactly on exact keys, or on rigorous intervals that say when they
//! cannot tell.
//!
//! - [`angular`]: directions sorted by angle, exactly, with the half-turn ranges and gap
//!   queries of the angular walks (form closure, thesis chapter 3);
//! - [`kd_tree`]: a kd-tree of interval points searched with unions of orthants, whole
//!   subtrees reported or counted when certain (the CSU triples of chapter 6);
//! - [`range_tree`]: a merge-sort tree over points in the order of one key, counting and
//!   listing a run's points whose second key lies in a [`slot::Slot`] (rectilinear
//!   routines of section 3.3);
//! - [`slot`]: intervals of one coordinate between sorted thresholds.

pub mod angular;
pub mod kd_tree;
pub mod range_tree;
pub mod slot;
