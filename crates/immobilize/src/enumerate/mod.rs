//! Enumeration of immobilizing grasps (thesis chapters 3 to 7): every combination of
//! features on which fingers can hold a part, with a witness placement each.
//!
//! **The engine surface.** A part kind answers every question about its grasps through
//! two traits, whatever the kind of immobility or the mode of output, which a
//! [`Query`] carries:
//!
//! - [`Enumerate`]: counts per combination type, per-feature counts, the grasps in
//!   order a batch at a time (minimal or every combination, ranked by robustness or a
//!   uniform sample, with witnesses or without), the same with each batch rendered on
//!   the worker threads, and the decision and witness of one combination;
//! - [`Regions`]: independent regions (chapter 7): the most robust region of one
//!   combination, whether a box of placements holds, and the patch combinations.
//!
//! Progress and interruption are one parameter ([`Progress`]); results stream, so memory
//! stays flat however many grasps there are.
//!
//! **Layout.** One folder per part kind ([`polygon`]; parts bounded by arcs, polyhedra
//! and chains will sit beside it), each with its per-combination decisions at the bottom
//! (`combination/`, importing no enumerator) and one module per question above them
//! (`form/`, `force/`, `second_order/`, `regions/`). What several kinds share: the
//! streaming of [`pipeline`], the rank sampling of [`sample`], and the search structures
//! of [`crate::search`].

pub(crate) mod pipeline;
pub mod polygon;
pub(crate) mod sample;

use std::io;

use rayon::prelude::*;

use crate::grasp::{Interval, PatchRegion, Region};
use crate::kernel::ExactParam;
use crate::part::Part;

pub use crate::query::{Counts, FeatureCounts, Kind, PatchQuery, Progress, Query, QueryError};

/// Every grasp of a part kind: what [`Query`] asks, counted, listed or sampled.
///
/// ```
/// use immobilize::enumerate::{Enumerate, Kind, Query};
/// use immobilize::part::{Feature, Polygon};
/// let part = Polygon::new(vec![[0.,0.],[3.,0.],[3.,1.],[1.,1.],[1.,3.],[0.,3.]]).unwrap();
/// let mut grasps = Vec::new();
/// part.grasps(&Query::new(Kind::Form), &mut |batch| Ok(grasps.extend_from_slice(batch)), &mut |_, _| true).unwrap();
/// assert_eq!(grasps.len(), 5);
/// let w = part.witness(&Kind::Form, &[Feature::Edge(0), Feature::Edge(5), Feature::Vertex(3)]).unwrap();
/// assert!(w.is_some());
/// ```
pub trait Enumerate: Part {
    /// What the enumeration reports per combination (a polygon: [`crate::grasp::Grasp`]).
    type Grasp: Send + Sync;

    /// Counts per combination type, without witnesses or records.
    fn count(&self, q: &Query, progress: Progress<'_>) -> io::Result<Counts>;

    /// Per combination type, how many combinations use each feature.
    fn feature_counts(&self, q: &Query, progress: Progress<'_>) -> io::Result<FeatureCounts>;

    /// The grasps `q` asks for, in the deterministic order, a batch at a time.
    fn grasps(
        &self,
        q: &Query,
        emit: &mut dyn FnMut(&[Self::Grasp]) -> io::Result<()>,
        progress: Progress<'_>,
    ) -> io::Result<()>;

    /// [`Enumerate::grasps`] with every batch passed through `render` on the worker
    /// threads (records rendered in parallel, say) and the results handed to `emit` in
    /// order. The default renders each batch in parallel chunks; a kind with a pipeline
    /// (the polygon's form closure) overlaps enumeration, witnesses and rendering.
    fn grasps_rendered<T: Send>(
        &self,
        q: &Query,
        render: &(dyn Fn(&[Self::Grasp]) -> T + Sync),
        emit: &mut dyn FnMut(T) -> io::Result<()>,
        progress: Progress<'_>,
    ) -> io::Result<()> {
        render_batches(self, q, render, emit, progress)
    }

    /// Exactly: does some placement of one finger per feature immobilize the part with
    /// the kind of immobility `kind`?
    fn admits(&self, kind: &Kind, features: &[Self::Feature]) -> Result<bool, QueryError>;

    /// A placement of one finger per feature that immobilizes the part (exactly
    /// checked), or `None` when the combination admits none.
    fn witness(&self, kind: &Kind, features: &[Self::Feature]) -> Result<Option<Vec<Self::Finger>>, QueryError>;
}

/// Independent regions (thesis chapter 7): boxes of placements that all hold the part.
pub trait Regions: Part {
    /// The most robust region of a combination (aligned with `features`) under form
    /// closure (`mu` `None`) or force closure with friction `mu`, or `None` when it admits
    /// neither.
    fn region(&self, features: &[Self::Feature], mu: Option<&ExactParam>) -> Result<Option<Region>, QueryError>;

    /// Exactly: does every placement with each finger in its closed interval (`None` for
    /// a finger at a vertex) hold the part in form closure (force closure with `mu`)?
    fn region_holds(
        &self,
        features: &[Self::Feature],
        intervals: &[Option<Interval>],
        mu: Option<&ExactParam>,
    ) -> Result<bool, QueryError>;

    /// The patch ends `t_0 = 0 < t_1 < ...` of a feature for patch length `epsilon`.
    fn patch_grid(&self, feature: Self::Feature, epsilon: f64) -> Result<Vec<f64>, QueryError>;

    /// Whether `q` can be answered within its bounds (its patches, say), checked before
    /// any work: [`Regions::patches`] and [`Regions::patch_counts`] refuse it otherwise.
    fn validate_patches(&self, q: &PatchQuery) -> Result<(), QueryError> {
        q.validate()
    }

    /// Every holding patch combination, in order, a batch at a time; returns how many.
    fn patches(
        &self,
        q: &PatchQuery,
        emit: &mut dyn FnMut(&[PatchRegion]) -> io::Result<()>,
        progress: Progress<'_>,
    ) -> io::Result<u64>;

    /// Counts of the holding patch combinations per combination type, without listing.
    fn patch_counts(&self, q: &PatchQuery, progress: Progress<'_>) -> io::Result<Counts>;
}

/// What [`Enumerate::grasps_rendered`] does by default: each batch of
/// [`Enumerate::grasps`] rendered in parallel chunks of 1,024 grasps, in order.
pub fn render_batches<P: Enumerate + ?Sized, T: Send>(
    part: &P,
    q: &Query,
    render: &(dyn Fn(&[P::Grasp]) -> T + Sync),
    emit: &mut dyn FnMut(T) -> io::Result<()>,
    progress: Progress<'_>,
) -> io::Result<()> {
    part.grasps(
        q,
        &mut |batch| {
            // Chunks above the record writer's 64 KiB buffer go to the sink without a copy.
            let parts: Vec<T> = batch.par_chunks(1024).map(render).collect();
            parts.into_iter().try_for_each(&mut *emit)
        },
        progress,
    )
}
