//! Every minimal form-closure combination with its most robust region, best first.

use crate::enumerate::polygon::combination::region::{best_region, margin_upper_bound};
use crate::enumerate::polygon::form::{self, FormOptions};
use crate::grasp::Grasp;
use crate::part::{Feature, Polygon};
use crate::query::Rank;

/// The order of ranked records: larger margin first; ties by fewer fingers, then by the
/// sorted features.
pub(crate) fn better(a: (f64, &[Feature]), b: (f64, &[Feature])) -> std::cmp::Ordering {
    b.0.total_cmp(&a.0).then(a.1.len().cmp(&b.1.len())).then_with(|| a.1.cmp(b.1))
}

struct Ranked(Grasp, f64);

impl PartialEq for Ranked {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == std::cmp::Ordering::Equal
    }
}

impl Eq for Ranked {}

impl PartialOrd for Ranked {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Ranked {
    /// The worse record is the greater, so a max-heap keeps the worst on top.
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        better((self.1, &self.0.features), (o.1, &o.0.features))
    }
}

/// Every minimal form-closure combination (as [`form::grasps`]) with its
/// most robust region, best first ([`Rank`]: the best `top`, those of margin at
/// least `min_margin`). Each record's witness is its region's centre.
///
/// **Bounds.** A region's margin is below half of each of its edges, so:
/// - edges shorter than `2 min_margin` are left out of the enumeration altogether (the
///   minimal combinations of the other features are exactly the part's minimal
///   combinations without them);
/// - with `top`, the enumeration first runs on the longest edges only (the 16 longest,
///   then 64, 256, ...: every edge at least `L` long): when `top` combinations reach
///   `L / 2`, nothing outside can beat them and the answer is final;
/// - within a run, a combination is ranked only when half its shortest edge reaches the
///   current `top`-th margin, and its pairs of circuits only when their own bound does.
///
/// Memory: the kept records.
pub(crate) fn ranked(
    part: &Polygon,
    opts: FormOptions,
    rank: Rank,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<Vec<Grasp>> {
    if rank.top == Some(0) {
        return Ok(Vec::new());
    }
    let floor_len = 2.0 * rank.min_margin;
    let Some(top) = rank.top else {
        return rank_pass(part, opts, rank, floor_len, &mut progress);
    };
    let mut lengths: Vec<f64> = (0..part.len()).map(|e| part.working_edge_length(e)).collect();
    lengths.sort_by(|a, b| b.total_cmp(a));
    let mut take = 16usize;
    loop {
        let last = take >= lengths.len();
        let len = if last { floor_len } else { lengths[take - 1].max(floor_len) };
        let out = rank_pass(part, opts, rank, len, &mut progress)?;
        // Every combination left out has an edge shorter than `len`: margin < len / 2.
        let kth = if out.len() >= top { out[top - 1].region.as_ref().map_or(0.0, |r| r.margin) } else { -1.0 };
        if last || len <= floor_len || kth >= 0.5 * len {
            return Ok(out);
        }
        take *= 4;
    }
}

/// One ranked enumeration with the edges shorter than `min_len` left out.
fn rank_pass(
    part: &Polygon,
    opts: FormOptions,
    rank: Rank,
    min_len: f64,
    progress: &mut dyn FnMut(u64, u64) -> bool,
) -> std::io::Result<Vec<Grasp>> {
    use rayon::prelude::*;
    let opts = FormOptions { witnesses: false, include_redundant: false, min_edge_length: min_len, ..opts };
    let top = rank.top.unwrap_or(usize::MAX);
    let mut heap: std::collections::BinaryHeap<Ranked> = std::collections::BinaryHeap::new();
    // Without `top` every record is kept: a plain vector, sorted once.
    let mut all: Vec<Ranked> = Vec::new();
    form::batches(
        part,
        opts,
        |batch| {
            let kth = if rank.top.is_some() && heap.len() >= top { heap.peek().map_or(0.0, |r| r.1) } else { 0.0 };
            let beat = kth.max(rank.min_margin);
            let found: Vec<Option<Ranked>> = batch
                .par_iter()
                .map(|g| {
                    if margin_upper_bound(part, &g.features) < beat {
                        return None;
                    }
                    // `beat` only skips what cannot reach it: ties at the top-th margin
                    // are ranked (and ordered by features).
                    let r = best_region(part, &g.features, beat * (1.0 - 1e-9))?;
                    if r.margin < rank.min_margin {
                        return None;
                    }
                    let witness = r.centre(&g.features);
                    let m = r.margin;
                    Some(Ranked(
                        Grasp { features: g.features.clone(), redundant: false, witness, meet: None, region: Some(Box::new(r)), quality: f64::NAN },
                        m,
                    ))
                })
                .collect();
            for r in found.into_iter().flatten() {
                if rank.top.is_none() {
                    all.push(r);
                } else if heap.len() < top {
                    heap.push(r);
                } else if heap.peek().is_some_and(|w| r < *w) {
                    heap.pop();
                    heap.push(r);
                }
            }
            Ok(())
        },
        &mut *progress,
    )?;
    let mut out: Vec<Ranked> = if rank.top.is_none() { all } else { heap.into_vec() };
    out.par_sort_unstable();
    Ok(out.into_iter().map(|r| r.0).collect())
}
