//! Every minimal combination of at most four frictionless fingers that admits a
//! form-closure grasp of a simple polygon (thesis chapter 3, and every combination type
//! beyond it: two fingers on one edge, a concave vertex with three edges, ...).
//!
//! **Algorithm.** Sizes 2, 3, 4 in turn (the minimal admitted combinations of the
//! smaller sizes decide redundancy of the larger ones). For each size, every type
//! (vertices, edges):
//!
//! - four edges of a **rectilinear** part: the sorted-list products of section 3.3.1
//!   ([`super::form_rectilinear`]), counted from class sizes in O(n log n) and enumerated
//!   in output time;
//! - every three-finger type of a **rectilinear** part: coordinate comparisons and
//!   sorted-list products (two vertices 3.3.3, a vertex with two edges 3.3.2), slot runs
//!   and boxes of merge-sort trees (two vertices with an edge 3.3.4, three vertices;
//!   [`super::form_rectilinear`]), all counted without visiting a triple;
//! - four edges of **other parts without antiparallel edges** (up to 640 edges): the edge
//!   triples ([`super::form_four_edges`]), O(n^3) triple tests and then output time,
//!   counted in O(n^3) from the pairs their two circuits share;
//! - **every other type** (every type with a concave vertex, and four edges on the
//!   remaining parts): the angular walks of [`super::form_walk`], which generate only
//!   candidates whose normals can positively span the plane, cut prefixes that already
//!   contain an admitted combination (on rectilinear parts also the prefixes
//!   [`super::form_rectilinear::RectCut`] proves redundant), and decide the last feature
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

use std::collections::HashSet;

use rayon::prelude::*;

use std::collections::BTreeMap;

use super::combination::NormalTable;
use super::form_four_edges::{count_four_edges, enumerate_four_edges, per_edge_four_edges, EdgeTriples};
use super::form_rectilinear::{
    count_rectilinear_four_edges, enumerate_rectilinear_four_edges, per_edge_rectilinear_four_edges, RectClasses,
    rectilinear_vertex_pairs, RectProducts, RectVertexEdges, RectVertexPairEdges, RectVertexTriples, TripleRoutine, RectCut,
};
use super::form_walk::{add_extensions, key, plans, AngularIndex, ExtMap, Found, Hit, ItemTable, KeySet, Walker};
use crate::part::{Feature, Finger, Polygon};

/// One reported combination.
#[derive(Clone, Debug, PartialEq)]
pub struct FormGrasp {
    /// Sorted multiset of features, one finger each.
    pub features: Vec<Feature>,
    pub redundant: bool,
    /// A placement in form closure (exactly checked), in the order of `features`.
    pub witness: Vec<Finger>,
    /// Second-order records: where the normals of the witness meet, and the room there is.
    pub meet: Option<Box<super::second_order_polygon::Meet>>,
    /// Ranked form-closure records: the most robust region, whose centre is the witness.
    pub region: Option<Box<super::form_region::Region>>,
}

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
    (0..part.len()).map(|e| min_len <= 0.0 || part.edge_length(e) >= min_len).collect()
}

/// The feature pool: every allowed edge twice, every concave vertex once, in canonical
/// order.
fn pool(part: &Polygon, allowed: &[bool]) -> Vec<Feature> {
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
fn for_each_multiset_from(pool: &[Feature], first: usize, k: usize, f: &mut dyn FnMut(&[Feature])) {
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
fn multisets_from(pool: &[Feature], first: usize, k: usize, out: &mut Vec<Vec<Feature>>) {
    for_each_multiset_from(pool, first, k, &mut |ms| out.push(ms.to_vec()));
}

/// Proper sub-multisets (size >= 2) of a sorted multiset.
fn proper_subs(ms: &[Feature]) -> Vec<Vec<Feature>> {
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

/// Runs the enumeration, calling `emit` for each reported combination in order, and
/// `progress` with (done, total) work units between chunks (a unit is the candidates of
/// one first feature at one size); `progress` returning false stops the run with an
/// `Interrupted` error. Witnesses are built on the worker threads, a batch at a time
/// (see [`enumerate_form_polygon_pipelined`]).
pub fn enumerate_form_polygon(
    part: &Polygon,
    opts: FormOptions,
    mut emit: impl FnMut(FormGrasp) -> std::io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    if opts.witnesses {
        return enumerate_form_polygon_pipelined(part, opts, |b| b, |b| b.into_iter().try_for_each(&mut emit), progress);
    }
    run(part, &NormalTable::new(part), opts, FourEdges::Emit, None, emit, progress)
}

/// [`enumerate_form_polygon`] delivering the grasps in order, a batch at a time, so that
/// the caller can render them in parallel. With witnesses, they are built on the
/// worker threads while the enumeration goes on (see [`enumerate_form_polygon_pipelined`]).
pub fn enumerate_form_polygon_batched(
    part: &Polygon,
    opts: FormOptions,
    mut emit_batch: impl FnMut(&[FormGrasp]) -> std::io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    if opts.witnesses {
        return enumerate_form_polygon_pipelined(part, opts, |b| b, |b| emit_batch(&b), progress);
    }
    let mut pending: Vec<FormGrasp> = Vec::with_capacity(BATCH);
    run(
        part,
        &NormalTable::new(part),
        opts,
        FourEdges::Emit,
        None,
        |g| {
            pending.push(g);
            if pending.len() >= BATCH {
                emit_batch(&pending)?;
                pending.clear();
            }
            Ok(())
        },
        progress,
    )?;
    if !pending.is_empty() {
        emit_batch(&pending)?;
    }
    Ok(())
}

/// Grasps per batch of the batched and pipelined enumerations.
const BATCH: usize = 4096;
/// Batches of the pipelined enumeration that may be in work at once (memory stays
/// flat: the enumeration waits for the oldest when there are more).
const IN_FLIGHT: usize = 4;

/// The enumeration as a pipeline. The calling thread enumerates, a batch of grasps at a
/// time; each batch gets its witnesses (with `opts.witnesses`) and then `finish` on a
/// worker thread of the current rayon pool, while the calling thread goes on
/// enumerating; `emit` receives the finished batches on the calling thread, in order.
/// `finish` renders records, say, so that enumeration, witnesses, rendering and writing
/// overlap on every core. `progress` is called on the calling thread, as in
/// [`enumerate_form_polygon`].
pub fn enumerate_form_polygon_pipelined<T: Send>(
    part: &Polygon,
    opts: FormOptions,
    finish: impl Fn(Vec<FormGrasp>) -> T + Sync,
    mut emit: impl FnMut(T) -> std::io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<()> {
    let table = NormalTable::new(part);
    let (table, finish, witnesses) = (&table, &finish, opts.witnesses);
    let inner = FormOptions { witnesses: false, ..opts };
    rayon::in_place_scope(|s| {
        let mut flight: std::collections::VecDeque<std::sync::mpsc::Receiver<T>> = Default::default();
        let launch = |batch: Vec<FormGrasp>, flight: &mut std::collections::VecDeque<_>| {
            let (tx, rx) = std::sync::mpsc::sync_channel::<T>(1);
            s.spawn(move |_| {
                let mut batch = batch;
                if witnesses {
                    for g in &mut batch {
                        g.witness = table.witness(&g.features);
                    }
                }
                let _ = tx.send(finish(batch));
            });
            flight.push_back(rx);
        };
        let mut pending: Vec<FormGrasp> = Vec::with_capacity(BATCH);
        let r = run(
            part,
            table,
            inner,
            FourEdges::Emit,
            None,
            |g| {
                pending.push(g);
                if pending.len() >= BATCH {
                    if flight.len() >= IN_FLIGHT {
                        emit(wait_for(flight.pop_front().expect("in flight"))?)?;
                    }
                    launch(std::mem::replace(&mut pending, Vec::with_capacity(BATCH)), &mut flight);
                }
                Ok(())
            },
            progress,
        );
        if r.is_ok() && !pending.is_empty() {
            launch(pending, &mut flight);
        }
        // After an error the batches in work are finished (the scope waits for them)
        // but not emitted.
        r?;
        while let Some(rx) = flight.pop_front() {
            emit(wait_for(rx)?)?;
        }
        Ok(())
    })
}

/// The result of a batch in work. On a worker thread, pending jobs of the pool run
/// meanwhile (the batch may wait in this thread's own queue); elsewhere it blocks.
fn wait_for<T>(rx: std::sync::mpsc::Receiver<T>) -> std::io::Result<T> {
    let lost = || std::io::Error::other("a batch of witnesses was lost (a bug: please report it)");
    loop {
        match rx.try_recv() {
            Ok(t) => return Ok(t),
            Err(std::sync::mpsc::TryRecvError::Disconnected) => return Err(lost()),
            Err(std::sync::mpsc::TryRecvError::Empty) => {}
        }
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => continue,
            // Nothing else is pending: the batch is in work on another thread.
            _ => return rx.recv().map_err(|_| lost()),
        }
    }
}

/// Counts per combination type (see [`combination_type`]), without witnesses; four-edge
/// grasps of rectilinear polygons are counted from class sizes, not enumerated.
pub fn count_form_polygon(part: &Polygon, opts: FormOptions) -> BTreeMap<String, u64> {
    count_form_polygon_progress(part, opts, |_, _| true).expect("never interrupted")
}

/// [`count_form_polygon`] with `progress(done, total)` called between chunks; `progress`
/// returning false stops the run with an `Interrupted` error.
pub fn count_form_polygon_progress(
    part: &Polygon,
    opts: FormOptions,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<BTreeMap<String, u64>> {
    let opts = FormOptions { witnesses: false, ..opts };
    let max_fingers = opts.max_fingers;
    let table = NormalTable::new(part);
    let counts = std::cell::RefCell::new(BTreeMap::<String, u64>::new());
    let mut tally = |name: String, c: u64| *counts.borrow_mut().entry(name).or_default() += c;
    run(
        part,
        &table,
        opts,
        FourEdges::Apart,
        Some(&mut tally),
        |g| {
            *counts.borrow_mut().entry(combination_type(&g.features)).or_default() += 1;
            Ok(())
        },
        progress,
    )?;
    let mut counts = counts.into_inner();
    if max_fingers >= 4 && opts.fast_routines {
        let mut put = |key: &str, k: u64| {
            if k > 0 {
                counts.insert(key.to_string(), k);
            }
        };
        let allowed = allowed_edges(part, opts.min_edge_length);
        if let Some(c) = RectClasses::new(part, &allowed) {
            put("4e", count_rectilinear_four_edges(&c));
        } else if let Some(tri) = EdgeTriples::new(&table, part.len(), &allowed) {
            let (distinct, doubled) = count_four_edges(&tri, &table);
            put("4e", distinct);
            put("4e(1x2)", doubled);
        }
    }
    Ok(counts)
}

/// Per combination type, how many of its combinations use each feature (a combination
/// that uses a feature twice counts once): `counts[type][i]` for edge `e<i>` and
/// `counts[type][n + i]` for vertex `v<i>`. Four-edge grasps come from the class sizes of
/// the sorted-list products (rectilinear parts) or from the pair counts of the edge
/// triples (other parts without antiparallel edges), no grasp visited; every other
/// combination is tallied as the enumeration finds it, without witnesses or records.
pub fn feature_counts_form_polygon(
    part: &Polygon,
    opts: FormOptions,
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<BTreeMap<String, Vec<u64>>> {
    let opts = FormOptions { witnesses: false, ..opts };
    let n = part.len();
    let table = NormalTable::new(part);
    let mut counts: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    run(
        part,
        &table,
        opts,
        FourEdges::Apart,
        None,
        |g| {
            let row = counts.entry(combination_type(&g.features)).or_insert_with(|| vec![0; 2 * n]);
            for (i, f) in g.features.iter().enumerate() {
                if i > 0 && g.features[i - 1] == *f {
                    continue;
                }
                row[match *f {
                    Feature::Edge(e) => e,
                    Feature::Vertex(v) => n + v,
                }] += 1;
            }
            Ok(())
        },
        progress,
    )?;
    if opts.max_fingers >= 4 && opts.fast_routines {
        let mut put = |name: &str, per: Vec<u64>| {
            if per.iter().any(|&k| k > 0) {
                let row = counts.entry(name.to_string()).or_insert_with(|| vec![0; 2 * n]);
                row.iter_mut().zip(per).for_each(|(r, k)| *r += k);
            }
        };
        let allowed = allowed_edges(part, opts.min_edge_length);
        if let Some(c) = RectClasses::new(part, &allowed) {
            put("4e", per_edge_rectilinear_four_edges(&c, n));
        } else if let Some(tri) = EdgeTriples::new(&table, n, &allowed) {
            let (distinct, doubled) = per_edge_four_edges(&tri);
            put("4e", distinct);
            put("4e(1x2)", doubled);
        }
    }
    Ok(counts)
}

/// A small exact generator for sampling (splitmix64), deterministic per seed.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..bound` (`bound > 0`), exactly: draws at or above the largest
    /// multiple of `bound` below 2^64 are rejected.
    fn below(&mut self, bound: u64) -> u64 {
        let rest = (u64::MAX % bound + 1) % bound; // 2^64 mod bound
        loop {
            let x = self.next();
            if x <= u64::MAX - rest {
                return x % bound;
            }
        }
    }
}

/// `k` distinct ranks of `0..total`, uniformly among all such sets (Floyd's algorithm),
/// sorted.
fn sample_ranks(total: u64, k: u64, seed: u64) -> Vec<u64> {
    if k >= total {
        return (0..total).collect();
    }
    let mut rng = SplitMix(seed);
    let mut chosen: HashSet<u64> = HashSet::with_capacity(k as usize);
    for j in total - k..total {
        let t = rng.below(j + 1);
        if !chosen.insert(t) {
            chosen.insert(j);
        }
    }
    let mut out: Vec<u64> = chosen.into_iter().collect();
    out.sort_unstable();
    out
}

/// `k` of the reported combinations (all of them when there are at most `k`), chosen
/// uniformly at random among all sets of `k` (deterministic per `seed`), in output order
/// and with witnesses. The combinations are ranked in the order of
/// [`enumerate_form_polygon`]; ranks among the four-edge grasps of a rectilinear part
/// are read off the sorted-list products directly, every other rank is found by the
/// enumeration without witnesses.
pub fn sample_form_polygon(
    part: &Polygon,
    opts: FormOptions,
    k: u64,
    seed: u64,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<Vec<FormGrasp>> {
    let witnesses = opts.witnesses;
    let counts = count_form_polygon_progress(part, opts, &mut progress)?;
    let total: u64 = counts.values().sum();
    let ranks = sample_ranks(total, k, seed);
    let rect = if opts.max_fingers >= 4 && opts.fast_routines {
        RectClasses::new(part, &allowed_edges(part, opts.min_edge_length)).map(|c| RectProducts::new(&c))
    } else {
        None
    };
    let products = rect.as_ref().map_or(0, |r| r.len());
    let mut out: Vec<FormGrasp> = Vec::with_capacity(ranks.len());
    // Ranks in increasing order; `next` indexes the first rank not yet reached.
    let mut next = 0usize;
    let mut pos = 0u64;
    let mut shifted = false;
    // The products sit first among the four-finger combinations: read their ranks.
    let skip_products = |pos: &mut u64, next: &mut usize, out: &mut Vec<FormGrasp>| {
        while *next < ranks.len() && ranks[*next] < *pos + products {
            let f = rect.as_ref().expect("products").get(ranks[*next] - *pos);
            out.push(FormGrasp { features: f.to_vec(), redundant: false, witness: Vec::new(), meet: None, region: None });
            *next += 1;
        }
        *pos += products;
    };
    let table = NormalTable::new(part);
    if !ranks.is_empty() {
        run(
            part,
            &table,
            FormOptions { witnesses: false, ..opts },
            FourEdges::RectApart,
            None,
            |g| {
                if !shifted && g.features.len() == 4 {
                    shifted = true;
                    skip_products(&mut pos, &mut next, &mut out);
                }
                if next < ranks.len() && ranks[next] == pos {
                    next += 1;
                    out.push(g);
                }
                pos += 1;
                Ok(())
            },
            &mut progress,
        )?;
        if !shifted {
            skip_products(&mut pos, &mut next, &mut out);
        }
        debug_assert_eq!(pos, total);
    }
    debug_assert_eq!(out.len(), ranks.len());
    if witnesses {
        out.par_iter_mut().for_each(|g| g.witness = table.witness(&g.features));
    }
    Ok(out)
}

/// The enumeration behind every entry point: the combinations in order, without
/// witnesses (`opts.witnesses` is for the entry points, which build them in the
/// pipeline).
fn run(
    part: &Polygon,
    table: &NormalTable,
    opts: FormOptions,
    four_edges: FourEdges,
    tally: Option<&mut dyn FnMut(String, u64)>,
    mut emit: impl FnMut(FormGrasp) -> std::io::Result<()>,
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
                    emit(FormGrasp { features: ms, redundant, witness: Vec::new(), meet: None, region: None })?;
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
enum FourEdges {
    /// Emit them, in order, before the other four-finger types.
    Emit,
    /// Leave both out (the caller counts them from the products and the triples).
    Apart,
    /// Leave the rectilinear products out (the caller reads them from the products);
    /// emit the edge triples' grasps.
    RectApart,
}

/// The output-sensitive path: the angular walks of [`super::form_walk`] for every type
/// the sorted-list products and the edge triples do not cover.
#[allow(clippy::too_many_arguments)]
fn run_walks(
    part: &Polygon,
    table: &NormalTable,
    opts: FormOptions,
    four_edges: FourEdges,
    mut tally: Option<&mut dyn FnMut(String, u64)>,
    mut emit: impl FnMut(FormGrasp) -> std::io::Result<()>,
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
    let idx = AngularIndex::new(part, table, ties.as_deref());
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
        let mut new_keys: Vec<u128> = Vec::new();
        let mut new_ext: Vec<Hit> = Vec::new();
        let count_only = k == max && tally.is_some();
        if let Some((model, classes)) = rect_small.filter(|_| k <= 3) {
            let mut take = |ms: &[Feature], redundant: bool| -> std::io::Result<()> {
                if k < max && !redundant {
                    let mut features = [Feature::Edge(0); 4];
                    features[..ms.len()].copy_from_slice(ms);
                    new_keys.push(key(ms));
                    new_ext.push(Hit { features, len: ms.len() as u8, redundant: false });
                }
                emit(FormGrasp { features: ms.to_vec(), redundant, witness: Vec::new(), meet: None, region: None })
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
                            new_ext.push(h);
                        }
                        if h.redundant && !opts.include_redundant {
                            continue;
                        }
                        emit(FormGrasp { features: ms.to_vec(), redundant: h.redundant, witness: Vec::new(), meet: None, region: None })?;
                    }
                }
                if !progress(done, total) {
                    return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"));
                }
            }
        }
        for h in new_ext {
            add_extensions(&mut ext, h.features());
        }
        admitted.extend(new_keys);
    }
    Ok(())
}

#[cfg(test)]
fn count_multisets(pool: &[Feature], k: usize) -> u64 {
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

/// The combination type of a sorted multiset, e.g. `"1v+2e"` or `"4e(1x2)"` (one edge
/// carrying two fingers).
pub fn combination_type(ms: &[Feature]) -> String {
    let ne = ms.iter().filter(|f| matches!(f, Feature::Edge(_))).count();
    let nv = ms.len() - ne;
    let mut s = String::new();
    if nv > 0 {
        s.push_str(&format!("{nv}v"));
    }
    if ne > 0 {
        if !s.is_empty() {
            s.push('+');
        }
        s.push_str(&format!("{ne}e"));
    }
    let doubled = ms.windows(2).filter(|w| w[0] == w[1]).count();
    if doubled > 0 {
        s.push_str(&format!("({doubled}x2)"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn counts_match_the_generator() {
        let p = Polygon::new(vec![[0., 0.], [3., 0.], [3., 1.], [1., 1.], [1., 3.], [0., 3.]]).unwrap();
        let pool = pool(&p, &allowed_edges(&p, 0.0));
        for k in 2..=4 {
            let mut all = Vec::new();
            for f in 0..pool.len() {
                multisets_from(&pool, f, k, &mut all);
            }
            let set: HashSet<_> = all.iter().cloned().collect();
            assert_eq!(set.len(), all.len(), "duplicates at k = {k}");
            assert_eq!(all.len() as u64, count_multisets(&pool, k), "k = {k}");
        }
    }

    fn random_part(seed: u64, n: usize, quantized: bool) -> Polygon {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        loop {
            let mut ang: Vec<f64> = (0..n)
                .map(|_| {
                    if quantized {
                        (rng.gen_range(0..24) as f64) * std::f64::consts::PI / 12.0
                    } else {
                        rng.gen_range(0.0..std::f64::consts::TAU)
                    }
                })
                .collect();
            ang.sort_by(|a, b| a.partial_cmp(b).unwrap());
            ang.dedup();
            let v: Vec<[f64; 2]> = ang
                .iter()
                .map(|&a| {
                    if quantized {
                        // Small integer grid: many parallel and antiparallel edges.
                        let r = rng.gen_range(2..5) as f64;
                        [(r * a.cos()).round(), (r * a.sin()).round()]
                    } else {
                        let r = rng.gen_range(1.0..3.0);
                        [r * a.cos(), r * a.sin()]
                    }
                })
                .collect();
            if let Ok(p) = Polygon::new(v) {
                return p;
            }
        }
    }

    fn listing(p: &Polygon, opts: FormOptions) -> Vec<(Vec<Feature>, bool)> {
        let mut got = Vec::new();
        enumerate_form_polygon(p, opts, |g| Ok(got.push((g.features, g.redundant))), |_, _| true).unwrap();
        got.sort_by(|a, b| a.0.cmp(&b.0));
        got
    }

    /// The angular walks, with and without the bit tables, against the candidate loop,
    /// listed and counted, minimal and with redundant combinations.
    #[test]
    fn walks_equal_the_loop() {
        let mut parts = Vec::new();
        for seed in 0..12 {
            parts.push(random_part(seed, 9 + seed as usize % 7, false));
            parts.push(random_part(100 + seed, 10 + seed as usize % 6, true));
        }
        parts.push(Polygon::new(vec![[0., 0.], [3., 0.], [3., 1.], [1., 1.], [1., 3.], [0., 3.]]).unwrap());
        // Rectilinear parts: the sorted-list products and coordinate comparisons.
        parts.extend((0..12).map(|s| super::super::form_rectilinear::tests::random_rectilinear(s, 3 + s as usize % 5)));
        parts.push(comb(4));
        for (i, p) in parts.iter().enumerate() {
            for include_redundant in [false, true] {
                let base = FormOptions { include_redundant, witnesses: false, ..FormOptions::default() };
                let looped = FormOptions { fast_routines: false, ..base };
                let untabled = FormOptions { bit_tables: false, ..base };
                let want = listing(p, looped);
                assert_eq!(listing(p, base), want, "part {i}, redundant {include_redundant}");
                assert_eq!(listing(p, untabled), want, "part {i} without tables");
                let c = count_form_polygon(p, looped);
                assert_eq!(count_form_polygon(p, base), c, "part {i} counts");
                assert_eq!(count_form_polygon(p, untabled), c, "part {i} counts without tables");
                if i < 3 {
                    assert!(!want.is_empty());
                }
            }
        }
    }

    /// The pipeline emits the combinations of the enumeration without witnesses, in the
    /// same order, each with the witness built for it alone, whether it waits on a worker
    /// thread of a pool of one or two threads or outside the pool, and one at a time;
    /// an error of `emit` or an interruption ends it.
    #[test]
    fn the_pipeline_keeps_the_order() {
        let p = random_part(7, 40, false);
        let opts = FormOptions::default();
        // The combinations in order, and a witness for each, built here one by one.
        let mut want = Vec::new();
        enumerate_form_polygon(&p, FormOptions { witnesses: false, ..opts }, |g| Ok(want.push(g)), |_, _| true)
            .unwrap();
        let table = NormalTable::new(&p);
        for g in &mut want {
            g.witness = table.witness(&g.features);
        }
        assert!(want.len() > (IN_FLIGHT + 2) * BATCH, "{} records: too few to fill the pipeline", want.len());
        assert!(want.iter().all(|g| !g.witness.is_empty()));
        let piped = || {
            let mut got: Vec<FormGrasp> = Vec::new();
            let mut sizes = Vec::new();
            enumerate_form_polygon_pipelined(
                &p,
                opts,
                |b| b,
                |b| {
                    sizes.push(b.len());
                    got.extend(b);
                    Ok(())
                },
                |_, _| true,
            )
            .unwrap();
            assert!(sizes.iter().rev().skip(1).all(|&k| k == BATCH), "{sizes:?}");
            got
        };
        assert!(piped() == want, "outside the pool");
        let mut one_by_one = Vec::new();
        enumerate_form_polygon(&p, opts, |g| Ok(one_by_one.push(g)), |_, _| true).unwrap();
        assert!(one_by_one == want, "one at a time");
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            assert!(pool.install(piped) == want, "on a worker of {threads}");
        }
        // An error of `emit` is returned; the batches in work are dropped.
        let mut calls = 0;
        let e = enumerate_form_polygon_pipelined(
            &p,
            opts,
            |b| b.len(),
            |_| {
                calls += 1;
                if calls == 2 {
                    Err(std::io::Error::other("disk full"))
                } else {
                    Ok(())
                }
            },
            |_, _| true,
        )
        .unwrap_err();
        assert_eq!((e.to_string().as_str(), calls), ("disk full", 2));
        let e = enumerate_form_polygon_pipelined(&p, opts, |b| b, |_| Ok(()), |done, _| done < 3).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::Interrupted);
    }

    fn comb(teeth: usize) -> Polygon {
        let w = (2 * teeth - 1) as f64;
        let mut v = vec![[0.0, 0.0], [w, 0.0], [w, 3.0]];
        for k in 0..teeth - 1 {
            let x = w - 2.0 * k as f64 - 1.0;
            v.extend([[x, 3.0], [x, 1.0], [x - 1.0, 1.0], [x - 1.0, 3.0]]);
        }
        v.push([0.0, 3.0]);
        Polygon::new(v).unwrap()
    }

    fn stat_parts() -> Vec<Polygon> {
        let mut parts = vec![comb(4), comb(7)];
        // Rectilinear staircases and a cross: collinear runs, overlapping spans.
        parts.push(Polygon::new(vec![[0., 0.], [4., 0.], [4., 1.], [3., 1.], [3., 2.], [2., 2.], [2., 3.], [0., 3.]]).unwrap());
        parts.push(Polygon::new(vec![[1., 0.], [2., 0.], [2., 1.], [3., 1.], [3., 2.], [2., 2.], [2., 3.], [1., 3.], [1., 2.], [0., 2.], [0., 1.], [1., 1.]]).unwrap());
        for seed in 0..6 {
            parts.push(random_part(300 + seed, 9 + seed as usize % 5, false));
            parts.push(random_part(400 + seed, 10 + seed as usize % 4, true));
        }
        parts
    }

    /// Per-feature counts (rectilinear four-edge grasps from class sizes) equal the
    /// tallies of the full listing.
    #[test]
    fn feature_counts_equal_the_listing() {
        for (i, p) in stat_parts().iter().enumerate() {
            for max_fingers in [3, 4] {
                let opts = FormOptions { witnesses: false, max_fingers, ..FormOptions::default() };
                let n = p.len();
                let mut want: BTreeMap<String, Vec<u64>> = BTreeMap::new();
                for (fs, _) in listing(p, FormOptions { fast_routines: false, ..opts }) {
                    let row = want.entry(combination_type(&fs)).or_insert_with(|| vec![0; 2 * n]);
                    let mut seen = fs.clone();
                    seen.dedup();
                    for f in seen {
                        row[match f {
                            Feature::Edge(e) => e,
                            Feature::Vertex(v) => n + v,
                        }] += 1;
                    }
                }
                let got = feature_counts_form_polygon(p, opts, |_, _| true).unwrap();
                assert_eq!(got, want, "part {i}, {max_fingers} fingers");
                if i < 4 && max_fingers == 4 {
                    assert!(got.contains_key("4e"), "part {i}");
                }
            }
        }
    }

    /// A sample is a set of distinct combinations of the listing, in its order, the
    /// whole listing when it asks for as many; witnesses hold; every combination is
    /// drawn about equally often over many seeds.
    #[test]
    fn samples_come_from_the_listing_uniformly() {
        for (i, p) in stat_parts().iter().enumerate() {
            let opts = FormOptions::default();
            let mut all = Vec::new();
            enumerate_form_polygon(p, FormOptions { witnesses: false, ..opts }, |g| Ok(all.push(g.features)), |_, _| true)
                .unwrap();
            let whole = sample_form_polygon(p, opts, all.len() as u64 + 3, 1, |_, _| true).unwrap();
            assert_eq!(whole.iter().map(|g| g.features.clone()).collect::<Vec<_>>(), all, "part {i}");
            for g in &whole {
                let v = crate::closure::check_grasp(p, &g.witness, None, crate::closure::CheckOptions::default()).unwrap();
                assert!(v.form_closure, "part {i}: {:?}", g.features);
            }
            let k = (all.len() / 3).max(1) as u64;
            let rank: HashMap<&Vec<Feature>, usize> = all.iter().enumerate().map(|(r, f)| (f, r)).collect();
            let mut hits = vec![0u32; all.len()];
            let seeds = 400;
            for seed in 0..seeds {
                let s = sample_form_polygon(p, FormOptions { witnesses: false, ..opts }, k, seed, |_, _| true).unwrap();
                assert_eq!(s.len() as u64, k.min(all.len() as u64));
                let ranks: Vec<usize> = s.iter().map(|g| rank[&g.features]).collect();
                assert!(ranks.windows(2).all(|w| w[0] < w[1]), "part {i}: order and distinctness");
                for r in ranks {
                    hits[r] += 1;
                }
            }
            let again = sample_form_polygon(p, opts, k, 7, |_, _| true).unwrap();
            assert_eq!(again, sample_form_polygon(p, opts, k, 7, |_, _| true).unwrap(), "deterministic");
            // Each combination is drawn with probability k/K: binomial counts over the
            // seeds, within 6 standard deviations (fixed seeds: the check is deterministic).
            let (kk, total) = (k as f64, all.len() as f64);
            let mean = seeds as f64 * kk / total;
            let sd = (seeds as f64 * kk / total * (1.0 - kk / total)).sqrt();
            for (r, &h) in hits.iter().enumerate() {
                assert!((h as f64 - mean).abs() <= 6.0 * sd + 1e-9, "part {i}: rank {r} drawn {h}, mean {mean:.1}");
            }
        }
    }

    /// A comb whose left side leans a little: not rectilinear, antiparallel edges
    /// everywhere (four-edge grasps from the walks), many vertex types.
    fn leaning_comb(teeth: usize) -> Polygon {
        let mut p = comb(teeth).vertices().to_vec();
        let last = p.len() - 1;
        p[last][0] -= 0.25;
        Polygon::new(p).unwrap()
    }

    /// Bit tables beyond the 450 items rectilinear parts stop at: the same listing as the
    /// walks that decide every candidate, every type included.
    #[test]
    fn large_bit_tables_equal_the_untabled_walks() {
        let p = leaning_comb(60);
        let size = p.len() + 2 * p.concave_vertices().len();
        assert!(size > ItemTable::MAX_ITEMS_RECTILINEAR && size <= ItemTable::MAX_ITEMS, "{size}");
        let base = FormOptions { witnesses: false, ..FormOptions::default() };
        let t0 = std::time::Instant::now();
        let want = listing(&p, FormOptions { bit_tables: false, ..base });
        let untabled = t0.elapsed();
        assert_eq!(listing(&p, base), want);
        let types: std::collections::BTreeSet<String> = want.iter().map(|(f, _)| combination_type(f)).collect();
        eprintln!("{} combinations {types:?}; untabled {:?}", want.len(), untabled);
        assert!(types.contains("4e") && types.contains("1v+2e") && types.contains("2v+1e"), "{types:?}");
    }

    #[test]
    fn l_shape_results() {
        let p = Polygon::new(vec![[0., 0.], [3., 0.], [3., 1.], [1., 1.], [1., 3.], [0., 3.]]).unwrap();
        let mut got = Vec::new();
        enumerate_form_polygon(&p, FormOptions::default(), |g| Ok(got.push(g)), |_, _| true).unwrap();
        let names: Vec<String> =
            got.iter().map(|g| g.features.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(",")).collect();
        assert!(names.contains(&"e0,e5,v3".to_string()), "{names:?}");
        assert_eq!(got.len(), 5, "{names:?}");
    }
}
