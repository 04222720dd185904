//! Planar wrenches of point fingers, and the sets of them a grasp generates.
//!
//! A force along the unit direction eta through the point p is the wrench
//! `w = (eta, p x eta)` (thesis section 2.1.2): a point of the 3-D wrench space
//! `(f_x, f_y, tau)`, torque about the coordinate origin. Closure only asks whether wrenches
//! *positively span* the space, which positive scaling keeps, so we never normalise:
//!
//! - a frictionless finger on edge `e = a + t d` pushes along the inward normal `n`
//!   (`|n| = |d|`): `w = (n, a x n + t (d x n))`, affine in `t`;
//! - a finger at a concave vertex v pushes along either incident edge normal, so it
//!   generates the two wrenches `(n, v x n)`;
//! - with Coulomb friction `mu`, each normal is replaced by its two friction-cone edges
//!   `n + mu d` and `n - mu d` (thesis section 2.3); since `d x (n +- mu d) = d x n`, the
//!   position enters the torque in the same way.
//!
//! Every coordinate is a polynomial in the input doubles and the rational parameters, so
//! the generators can be evaluated in any [`Ring`](crate::kernel::Ring): approximately
//! for the filter, exactly on demand.
//!
//! [`normals`] holds the same wrenches over all placements of a combination at once: a
//! normal and an interval of torques per force direction, and the circuits of the normals.

pub mod normals;
mod planar;

pub use planar::{Generator, GeneratorSource, PointOfApplication, WrenchSet};
