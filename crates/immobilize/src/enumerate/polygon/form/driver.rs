//! The form-closure enumeration of a polygon, size by size and type by type: the
//! candidate loop, and the output-sensitive path that hands each type to its routine
//! (rectilinear products and slot ranges, edge triples, angular walks). Every entry
//! point of [`super`] runs [`run`].

use std::collections::HashSet;

use rayon::prelude::*;

use crate::enumerate::polygon::combination::NormalTable;
use crate::grasp::{combination_type, Grasp};
use crate::part::{Feature, Polygon};
use crate::search::angular::AngularIndex;
use super::admitted::{add_extensions, features_of, key, ExtMap, KeySet};
use super::four_edges::{enumerate_four_edges, EdgeTriples};
use super::item_table::ItemTable;
use super::rectilinear::cut::RectCut;
use super::rectilinear::vertex_edges::{rectilinear_vertex_pairs, RectVertexEdges};
use super::rectilinear::vertex_pairs::RectVertexPairEdges;
use super::rectilinear::vertex_triples::RectVertexTriples;
use super::rectilinear::{enumerate_rectilinear_four_edges, RectClasses, TripleRoutine};
use super::walk::{plans, Found, Walker};

/// Options of the form-closure enumeration.
#[derive(Clone, Copy, Debug)]
pub struct FormOptions {
    pub max_fingers: usize,
    pub include_redundant: bool,
    /// Build witnesses (counting does not need them).
    pub witnesses: bool,
    /// `false` forces the plain candidate loop for every type: the brute-force baseline
    /// the faster routines are measured and tested against.
    pub fast_routines: bool,
    /// Decide the last feature of a candidate from precomputed circuit tables when the
    /// part is small enough to hold them (`false` decides every candidate on its own;
    /// the tests compare both).
    pub bit_tables: bool,
    /// Only edges at least this long carry fingers (0: every edge). The minimal
    /// combinations of the remaining features are exactly the minimal combinations of
    /// the part that use no shorter edge (minimality only looks at sub-multisets).
    pub min_edge_length: f64,
}

impl Default for FormOptions {
    fn default() -> Self {
        FormOptions {
            max_fingers: 4,
            include_redundant: false,
            witnesses: true,
            fast_routines: true,
            bit_tables: true,
            min_edge_length: 0.0,
        }
    }
}

/// Which edges may carry fingers ([`FormOptions::min_edge_length`]).
pub(crate) fn allowed_edges(part: &Polygon, min_len: f64) -> Vec<bool> {
    (0..part.len()).map(|e| min_len <= 0.0 || part.working_edge_length(e) >= min_len).collect()
}

/// The feature pool: every allowed edge twice, every concave vertex once, in canonical
/// order.
pub(crate) fn pool(part: &Polygon, allowed: &[bool]) -> Vec<Feature> {
    let mut p = Vec::new();
    for i in 0..part.len() {
        if !allowed[i] {
            continue;
        }
        p.push(Feature::Edge(i));
        p.push(Feature::Edge(i));
    }
    for v in part.concave_vertices() {
        p.push(Feature::Vertex(v));
    }
    p
}

/// Calls `f` on every sorted multiset of `k` entries of the pool (distinct as multisets)
/// whose first entry is `pool[first]`, without allocating.
pub(crate) fn for_each_multiset_from(pool: &[Feature], first: usize, k: usize, f: &mut dyn FnMut(&[Feature])) {
    fn rec(
        pool: &[Feature],
        k: usize,
        start: usize,
        cur: &mut [Feature; 4],
        len: usize,
        f: &mut dyn FnMut(&[Feature]),
    ) {
        if len == k {
            f(&cur[..k]);
            return;
        }
        let mut last: Option<Feature> = None;
        for i in start..pool.len() {
            // A repeated pool entry only extends the multiset by the copy.
            if last == Some(pool[i]) {
                continue;
            }
            last = Some(pool[i]);
            cur[len] = pool[i];
            rec(pool, k, i + 1, cur, len + 1, f);
        }
    }
    if first > 0 && pool[first - 1] == pool[first] {
        return; // the copy as a first entry repeats the original's multisets
    }
    let mut cur = [pool[first]; 4];
    rec(pool, k, first + 1, &mut cur, 1, f);
}

#[cfg(test)]
pub(crate) fn multisets_from(pool: &[Feature], first: usize, k: usize, out: &mut Vec<Vec<Feature>>) {
    for_each_multiset_from(pool, first, k, &mut |ms| out.push(ms.to_vec()));
}

/// Proper sub-multisets (size >= 2) of a sorted multiset.
pub(crate) fn proper_subs(ms: &[Feature]) -> Vec<Vec<Feature>> {
    let k = ms.len();
    let mut out = Vec::new();
    for mask in 1..(1u32 << k) - 1 {
        if mask.count_ones() < 2 {
            continue;
        }
        let sub: Vec<Feature> = (0..k).filter(|&i| mask >> i & 1 == 1).map(|i| ms[i]).collect();
        if !out.contains(&sub) {
            out.push(sub);
        }
    }
    out
}

/// The enumeration behind every entry point: the combinations in order, without
/// witnesses (`opts.witnesses` is for the entry points, which build them in the
/// pipeline). `progress` is called between chunks of work and, with its last figures,
/// again every [`ASK_EVERY`] combinations emitted, so that the routines that emit many
/// between two chunks (the products of rectilinear four-edge grasps: 128 million on a
/// 1,600-edge comb) stop soon when it says stop.
pub(crate) fn run(
    part: &Polygon,
    table: &NormalTable,
    opts: FormOptions,
    four_edges: FourEdges,
    tally: Option<&mut dyn FnMut(String, u64)>,
    mut emit: impl FnMut(Grasp) -> std::io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    let progress = std::cell::RefCell::new(progress);
    let last = std::cell::Cell::new((0u64, 1u64));
    let mut since = 0usize;
    run_unasked(
        part,
        table,
        opts,
        four_edges,
        tally,
        |g| {
            since += 1;
            if since >= ASK_EVERY {
                since = 0;
                let (done, total) = last.get();
                if !(progress.borrow_mut())(done, total) {
                    return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"));
                }
            }
            emit(g)
        },
        |done, total| {
            last.set((done, total));
            (progress.borrow_mut())(done, total)
        },
    )
}

/// Combinations emitted between two questions to `progress` when no chunk ends.
const ASK_EVERY: usize = 1 << 16;

/// [`run`] without its questions to `progress` between emitted combinations.
fn run_unasked(
    part: &Polygon,
    table: &NormalTable,
    opts: FormOptions,
    four_edges: FourEdges,
    tally: Option<&mut dyn FnMut(String, u64)>,
    mut emit: impl FnMut(Grasp) -> std::io::Result<()>,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    if opts.fast_routines {
        return run_walks(part, table, opts, four_edges, tally, emit, progress);
    }
    // The candidate loop: every multiset decided on its own.
    let pool = pool(part, &allowed_edges(part, opts.min_edge_length));
    let max = opts.max_fingers.min(4);
    // Admitted multisets of fewer than `max` fingers, to decide redundancy.
    let mut admitted: HashSet<Vec<Feature>> = HashSet::new();
    let total: u64 = (max.saturating_sub(1) * pool.len()) as u64;
    let mut done = 0u64;
    for k in 2..=max {
        // Chunks by first entry keep memory to one chunk's output and the order fixed.
        let chunk = 8usize;
        let firsts: Vec<usize> = (0..pool.len()).collect();
        for group in firsts.chunks(chunk) {
            let found: Vec<Vec<(Vec<Feature>, bool)>> = group
                .par_iter()
                .map(|&first| {
                    let mut hits: Vec<(Vec<Feature>, bool)> = Vec::new();
                    for_each_multiset_from(&pool, first, k, &mut |ms| {
                        if table.admits(ms) {
                            let redundant = k > 2 && proper_subs(ms).iter().any(|s| admitted.contains(s));
                            hits.push((ms.to_vec(), redundant));
                        }
                    });
                    hits
                })
                .collect();
            for hits in found {
                done += 1;
                for (ms, redundant) in hits {
                    if k < max {
                        admitted.insert(ms.clone());
                    }
                    if redundant && !opts.include_redundant {
                        continue;
                    }
                    emit(Grasp::combination(ms, redundant))?;
                }
            }
            if !progress(done, total) {
                return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"));
            }
        }
    }
    Ok(())
}

/// What the walks' run does with four-edge grasps that a faster routine covers (the
/// sorted-list products of rectilinear parts, the edge triples of parts without
/// antiparallel edges); every other combination is emitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FourEdges {
    /// Emit them, in order, before the other four-finger types.
    Emit,
    /// Leave both out (the caller counts them from the products and the triples).
    Apart,
    /// Leave the rectilinear products out (the caller reads them from the products);
    /// emit the edge triples' grasps.
    RectApart,
}

/// The output-sensitive path: the angular walks of [`walk`] for every type
/// the sorted-list products and the edge triples do not cover.
#[allow(clippy::too_many_arguments)]
fn run_walks(
    part: &Polygon,
    table: &NormalTable,
    opts: FormOptions,
    four_edges: FourEdges,
    mut tally: Option<&mut dyn FnMut(String, u64)>,
    mut emit: impl FnMut(Grasp) -> std::io::Result<()>,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    let allowed = allowed_edges(part, opts.min_edge_length);
    // Rectilinear parts: four-edge grasps come from the sorted-list products.
    let four = opts.max_fingers >= 4;
    let rect_classes = RectClasses::new(part, &allowed);
    let rect = rect_classes.as_ref().filter(|_| four);
    // Other parts without antiparallel edges: four-edge grasps from the edge triples
    // (not built when only counting: the caller counts them separately).
    let counting = four_edges == FourEdges::Apart;
    let triples = if four && rect.is_none() && !counting { EdgeTriples::new(table, part.len(), &allowed) } else { None };
    let four_edges_elsewhere =
        rect.is_some() || triples.is_some() || (counting && four && EdgeTriples::applicable(table, part.len()));
    let rect_model = table.rect_model();
    let ties = rect_model.map(|m| m.ties());
    let idx = AngularIndex::new(table, part.concave_vertices(), ties.as_deref());
    let items = if opts.bit_tables { ItemTable::new(part, table, &idx) } else { None };
    let max = opts.max_fingers.min(4);
    let mut admitted = KeySet::default();
    let mut ext = ExtMap::default();
    // Rectilinear parts: every three-finger type from coordinate comparisons instead of
    // walks (3.3.2 to 3.3.4, three vertices), and the cut of the four-finger walks.
    let rect_small = rect_model.zip(rect_classes.as_ref());
    let rect_cut = rect_small.filter(|_| four).map(|(model, classes)| RectCut::new(classes, model));
    let rect_positions = rect_cut.as_ref().map(|_| idx.allowed_before(&allowed));
    let by_rect = |nv: usize, ne: usize| rect_small.is_some() && matches!((nv, ne), (2, 0) | (1, 2) | (2, 1) | (3, 0));
    let plan_list: Vec<(usize, usize, usize)> = (2..=max)
        .flat_map(|k| plans(k).iter().map(move |&(nv, ne)| (k, nv, ne)))
        .filter(|&(_, nv, _)| !(nv == 0 && four_edges_elsewhere))
        .filter(|&(_, nv, ne)| !by_rect(nv, ne))
        .collect();
    let (n, m, tables) = (part.len(), idx.cv.len(), items.is_some());
    let total: u64 = plan_list.iter().map(|&(_, nv, ne)| Walker::plan_firsts(n, m, tables, nv, ne) as u64).sum();
    let mut done = 0u64;
    for k in 2..=max {
        if k == 4 && !counting {
            if let Some(c) = rect.filter(|_| four_edges == FourEdges::Emit) {
                enumerate_rectilinear_four_edges(c, table, false, &mut emit)?;
            }
            if let Some(t) = &triples {
                enumerate_four_edges(t, table, false, &mut emit)?;
            }
        }
        // The minimal combinations of this size, as packed keys (16 bytes each; their
        // extensions are decoded from the keys once the level is done).
        let mut new_keys: Vec<u128> = Vec::new();
        let count_only = k == max && tally.is_some();
        if let Some((model, classes)) = rect_small.filter(|_| k <= 3) {
            let mut take = |ms: &[Feature], redundant: bool| -> std::io::Result<()> {
                if k < max && !redundant {
                    new_keys.push(key(ms));
                }
                emit(Grasp::combination(ms.to_vec(), redundant))
            };
            if k == 2 {
                let pairs = rectilinear_vertex_pairs(model);
                match tally.as_mut().filter(|_| count_only) {
                    Some(t) => {
                        if !pairs.is_empty() {
                            t("2v".to_string(), pairs.len() as u64);
                        }
                    }
                    None => pairs.iter().try_for_each(|f| take(f, false))?,
                }
            } else {
                let vertex_edges = RectVertexEdges::new(classes, model);
                let pair_edges = RectVertexPairEdges::new(classes, model, opts.include_redundant);
                let vertex_triples = RectVertexTriples::new(model, opts.include_redundant);
                let routines: [(&str, &dyn TripleRoutine); 3] =
                    [("1v+2e", &vertex_edges), ("2v+1e", &pair_edges), ("3v", &vertex_triples)];
                for (name, routine) in routines {
                    match tally.as_mut().filter(|_| count_only) {
                        Some(t) => {
                            let c = routine.count();
                            if c > 0 {
                                t(name.to_string(), c);
                            }
                        }
                        None => routine.enumerate(&mut |f, redundant| {
                            debug_assert!(model.admits(&f), "{f:?}");
                            take(&f, redundant)
                        })?,
                    }
                }
            }
        }
        for &(_, nv, ne) in plan_list.iter().filter(|p| p.0 == k) {
            let walker = Walker {
                part,
                table,
                idx: &idx,
                admitted: &admitted,
                include_redundant: opts.include_redundant,
                items: items.as_ref(),
                ext: &ext,
                count_only,
                allowed: &allowed,
                rect_cut: rect_cut.as_ref().filter(|_| k == 4),
                rect_positions: rect_positions.as_deref(),
            };
            let firsts: Vec<usize> = (0..walker.firsts(nv, ne)).collect();
            for group in firsts.chunks(16) {
                let found: Vec<Found> = group.par_iter().map(|&f| walker.run_first(nv, ne, f)).collect();
                for f in found {
                    done += 1;
                    if let Some(t) = tally.as_mut() {
                        for (d, &c) in f.counts.iter().enumerate() {
                            if c > 0 {
                                t(type_name(nv, ne, d), c);
                            }
                        }
                    }
                    for h in f.hits {
                        let ms = h.features();
                        if k < max && !h.redundant {
                            new_keys.push(key(ms));
                        }
                        if h.redundant && !opts.include_redundant {
                            continue;
                        }
                        emit(Grasp::combination(ms.to_vec(), h.redundant))?;
                    }
                }
                if !progress(done, total) {
                    return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"));
                }
            }
        }
        for &k in &new_keys {
            let (features, len) = features_of(k);
            add_extensions(&mut ext, &features[..len]);
        }
        admitted.extend(new_keys);
    }
    Ok(())
}

#[cfg(test)]
pub(crate) fn count_multisets(pool: &[Feature], k: usize) -> u64 {
    // Multisets of size k from e edges (multiplicity <= 2) and m vertices (<= 1).
    let e = pool.iter().filter(|f| matches!(f, Feature::Edge(_))).count() as u64 / 2;
    let m = pool.iter().filter(|f| matches!(f, Feature::Vertex(_))).count() as u64;
    let choose = |n: u64, r: u64| -> u64 {
        if r > n {
            return 0;
        }
        (0..r).fold(1u64, |acc, i| acc * (n - i) / (i + 1))
    };
    let mut total = 0;
    // d doubled edges, s single edges, v vertices: 2d + s + v = k.
    for d in 0..=k as u64 / 2 {
        for s in 0..=(k as u64 - 2 * d) {
            let v = k as u64 - 2 * d - s;
            total += choose(e, d) * choose(e - d.min(e), s) * choose(m, v);
        }
    }
    total
}

/// The combination type of `nv` vertices and `ne` edges, `doubled` of them carrying two
/// fingers.
fn type_name(nv: usize, ne: usize, doubled: usize) -> String {
    let mut f = Vec::new();
    for i in 0..doubled {
        f.push(Feature::Edge(i));
        f.push(Feature::Edge(i));
    }
    for j in 0..ne - 2 * doubled {
        f.push(Feature::Edge(doubled + j));
    }
    for v in 0..nv {
        f.push(Feature::Vertex(v));
    }
    combination_type(&f)
}
