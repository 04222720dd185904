//! # immobilize
//!
//! Exact decisions and enumeration of immobilizing grasps of planar parts with point
//! fingers, after J.-S. Cheong, *Immobilizing grasps* (thesis).
//!
//! Layers, bottom up (ARCHITECTURE.md draws them; `tests/test_layout.py` keeps every
//! import pointing down):
//! - [`kernel`]: number types and exact sign predicates (filter + exact fallback);
//! - [`part`]: validated parts and their features (edges, concave vertices), and the
//!   [`part::Part`] trait every part kind implements;
//! - [`grasp`]: what enumerators report (a combination with its witness, and the meet,
//!   region and patch extras);
//! - [`wrench`]: the wrenches fingers apply, as exact polynomial expressions;
//! - [`closure`]: form closure, force closure, second-order immobility, margin, of given
//!   fingers ([`closure::Check`]);
//! - [`query`]: one value for every option of a question ([`query::Query`]);
//! - [`search`]: the search structures the enumerators share;
//! - [`enumerate`]: every grasp of a part ([`enumerate::Enumerate`],
//!   [`enumerate::Regions`]), one folder per part kind;
//! - [`io`]: streaming writers of grasp records.
//!
//! ```
//! use immobilize::part::{Finger, Polygon};
//! use immobilize::closure::{check_grasp, CheckOptions};
//! // An L-shaped part: the concave vertex v3 and two edge fingers hold it.
//! let part = Polygon::new(vec![[0.,0.],[3.,0.],[3.,1.],[1.,1.],[1.,3.],[0.,3.]]).unwrap();
//! let fingers = [Finger::vertex(3), Finger::edge(0, 0.5), Finger::edge(5, 0.5)];
//! let v = check_grasp(&part, &fingers, None, CheckOptions::default()).unwrap();
//! assert!(v.form_closure);
//!
//! // Every minimal form-closure combination, counted per type and streamed.
//! use immobilize::enumerate::{Enumerate, Kind, Query};
//! let counts = part.count(&Query::new(Kind::Form), &mut |_, _| true).unwrap();
//! assert_eq!(counts.values().sum::<u64>(), 5);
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
