//! Independent regions of a polygon's form-closure grasps (thesis chapter 7): the ranked
//! enumeration by margin ([`rank`]) and the patch combinations ([`patches`]), both
//! consuming the form enumeration's stream of combinations and the exact box test of
//! [`crate::closure::region`].

pub mod patches;
pub mod rank;
#[cfg(test)]
mod tests;
