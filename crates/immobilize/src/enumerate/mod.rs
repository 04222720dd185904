//! Enumeration of immobilizing grasps (thesis chapters 3-7).
//!
//! The building block shared by every enumerator is the exact decision whether a
//! *combination* (a multiset of features, one finger each) admits some placement that
//! immobilizes the part, with a witness placement: [`combination`].

pub mod combination;
pub mod force_polygon;
pub mod form_four_edges;
pub mod form_region;
pub mod form_polygon;
pub mod form_rectilinear;
pub mod form_walk;
pub mod second_order_polygon;

pub use combination::{admits_form_closure, form_closure_witness, validate_features, NormalTable};
pub use force_polygon::{
    admits_force_closure, count_force_polygon_progress, enumerate_force_polygon, enumerate_force_polygon_batched,
    force_closure_witness, ForceOptions,
};
pub use form_polygon::{
    combination_type, count_form_polygon, count_form_polygon_progress, enumerate_form_polygon,
    enumerate_form_polygon_batched, enumerate_form_polygon_pipelined, feature_counts_form_polygon, sample_form_polygon, FormGrasp, FormOptions,
};
pub use form_region::{
    best_region, enumerate_patch_regions, patch_grid, placement_margin, rank_form_polygon, region_holds, PatchOptions,
    PatchRegion, RankOptions, Region,
};
pub use second_order_polygon::{
    admits_second_order, count_second_order_polygon_progress, enumerate_second_order_polygon,
    enumerate_second_order_polygon_batched, second_order_witness, Meet, SecondOrderOptions, Via,
};
