//! # immobilize
//!
//! Exact decisions and enumeration of immobilizing grasps of planar parts with point
//! fingers, after J.-S. Cheong, *Immobilizing grasps* (thesis).
//!
//! Layers, bottom up:
//! - [`kernel`]: number types and exact sign predicates (filter + exact fallback);
//! - [`part`]: validated parts and their features (edges, concave vertices);
//! - [`wrench`]: the wrenches fingers apply, as exact polynomial expressions;
//! - [`closure`]: form closure, force closure, second-order immobility, margin.
//!
//! ```
//! use immobilize::part::{Finger, Polygon};
//! use immobilize::closure::{check_grasp, CheckOptions};
//! // An L-shaped part: the concave vertex v3 and two edge fingers hold it.
//! let part = Polygon::new(vec![[0.,0.],[3.,0.],[3.,1.],[1.,1.],[1.,3.],[0.,3.]]).unwrap();
//! let fingers = [Finger::vertex(3), Finger::edge(0, 0.5), Finger::edge(5, 0.5)];
//! let v = check_grasp(&part, &fingers, None, CheckOptions::default()).unwrap();
//! assert!(v.form_closure);
//! ```

pub mod closure;
pub mod enumerate;
pub mod grasp;
pub mod io;
pub mod kernel;
pub mod part;
pub mod query;
pub mod search;
pub mod wrench;
