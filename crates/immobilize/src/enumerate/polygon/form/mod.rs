//! Every minimal combination of at most four frictionless fingers that admits a
//! form-closure grasp of a simple polygon (thesis chapter 3, and every combination type
//! beyond it: two fingers on one edge, a concave vertex with three edges, ...).
//!
//! **Algorithm.** Sizes 2, 3, 4 in turn (the minimal admitted combinations of the
//! smaller sizes decide redundancy of the larger ones). For each size, every type
//! (vertices, edges):
//!
//! - four edges of a **rectilinear** part: the sorted-list products of section 3.3.1
//!   ([`rectilinear`]), counted from class sizes in O(n log n) and enumerated
//!   in output time;
//! - every three-finger type of a **rectilinear** part: coordinate comparisons and
//!   sorted-list products (two vertices 3.3.3, a vertex with two edges 3.3.2), slot runs
//!   and boxes of merge-sort trees (two vertices with an edge 3.3.4, three vertices;
//!   [`rectilinear`]), all counted without visiting a triple;
//! - four edges of **other parts without antiparallel edges** (up to 640 edges): the edge
//!   triples ([`four_edges`]), O(n^3) triple tests and then output time,
//!   counted in O(n^3) from the pairs their two circuits share;
//! - **every other type** (every type with a concave vertex, and four edges on the
//!   remaining parts): the angular walks of [`walk`], which generate only
//!   candidates whose normals can positively span the plane, cut prefixes that already
//!   contain an admitted combination (on rectilinear parts also the prefixes
//!   [`rectilinear::cut::RectCut`] proves redundant), and decide the last feature
//!   from precomputed circuit tables on parts of up to 800 force directions (450 on
//!   rectilinear parts); on rectilinear parts the last vertex, and when counting the last
//!   edge, come from the slots of `RectCut` instead (no step per record for the count).
//!
//! A multiset (an edge at most twice, a concave vertex at most once; a third finger on a
//! straight edge never helps, two at one vertex add nothing) is *redundant* when a
//! proper sub-multiset admits form closure. Every cut is a proof.
//!
//! **The candidate loop** (`fast_routines: false`) decides every multiset with the exact
//! O(k^3) circuit test of [`super::combination`]: the straightforward baseline the
//! routines above are measured and tested against.
//!
//! Output order is deterministic (the same part and options give the same records in
//! the same order, whatever the number of threads): by number of fingers; within a
//! size, four-edge grasps first, then by type with more vertices later (one vertex and
//! three edges, two and two, ...); within a type, in the order of the routine: the
//! first vertex by index, then edges in the angular order of their normals. The
//! candidate loop lists each size lexicographically by sorted features instead.

mod admitted;
mod counts;
mod driver;
pub mod four_edges;
mod item_table;
pub mod rectilinear;
mod sample;
#[cfg(test)]
mod tests;
pub mod walk;

use crate::enumerate::pipeline;
use crate::grasp::Grasp;
use crate::part::Polygon;
use super::combination::NormalTable;
use driver::{run, FourEdges};

pub(crate) use counts::{count, feature_counts};
#[cfg(test)]
pub(crate) use counts::count_all;
pub(crate) use driver::FormOptions;
pub(crate) use sample::sample;

/// Runs the enumeration, calling `emit` for each reported combination in order, and
/// `progress` with (done, total) work units between chunks (a unit is the candidates of
/// one first feature at one size); `progress` returning false stops the run with an
/// `Interrupted` error. Witnesses are built on the worker threads, a batch at a time
/// (see [`pipelined`]).
pub(crate) fn grasps(
    part: &Polygon,
    opts: FormOptions,
    mut emit: impl FnMut(Grasp) -> std::io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    if opts.witnesses {
        return pipelined(part, opts, &|b| b, |b: Vec<Grasp>| b.into_iter().try_for_each(&mut emit), progress);
    }
    run(part, &NormalTable::new(part), opts, FourEdges::Emit, None, emit, progress)
}

/// [`grasps`] delivering the grasps in order, a batch at a time, so that the caller can
/// render them in parallel. With witnesses, they are built on the worker threads while
/// the enumeration goes on (see [`pipelined`]).
pub(crate) fn batches(
    part: &Polygon,
    opts: FormOptions,
    mut emit_batch: impl FnMut(&[Grasp]) -> std::io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    if opts.witnesses {
        return pipelined(part, opts, &|b| b, |b: Vec<Grasp>| emit_batch(&b), progress);
    }
    let table = NormalTable::new(part);
    pipeline::batched(|out| run(part, &table, opts, FourEdges::Emit, None, |g| out.push(g), progress), emit_batch)
}

/// The enumeration as a pipeline ([`pipeline::pipelined`]): the calling thread
/// enumerates, a batch of grasps at a time; each batch gets its witnesses (with
/// `opts.witnesses`) and then `finish` on a worker thread of the current rayon pool,
/// while the calling thread goes on enumerating; `emit` receives the finished batches on
/// the calling thread, in order. `finish` renders records, say, so that enumeration,
/// witnesses, rendering and writing overlap on every core. `progress` is called on the
/// calling thread, as in [`grasps`].
pub(crate) fn pipelined<T: Send>(
    part: &Polygon,
    opts: FormOptions,
    finish: &(impl Fn(Vec<Grasp>) -> T + Sync),
    emit: impl FnMut(T) -> std::io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    let table = NormalTable::new(part);
    let witnesses = opts.witnesses;
    let inner = FormOptions { witnesses: false, ..opts };
    let prepare = |batch: &mut [Grasp]| {
        if witnesses {
            for g in batch {
                g.witness = table.witness(&g.features);
            }
        }
    };
    pipeline::pipelined(|pipe| run(part, &table, inner, FourEdges::Emit, None, |g| pipe.push(g), progress), &prepare, finish, emit)
}
