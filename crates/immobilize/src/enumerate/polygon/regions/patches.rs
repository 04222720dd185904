//! Patch combinations (thesis chapter 7): edge `i` is cut into closed patches
//! `[t_k, t_{k+1}]`, `t_k = fl(fl(k eps) / l_i)` with `l_i = fl(sqrt(dx^2 + dy^2))`, for
//! every `k` with `t_{k+1} <= 1` (a last piece shorter than `eps` is dropped). For a
//! combination the holding patch tuples are found finger by finger: each condition
//! `H_C < 0` of the box test is monotone in every finger's patch index (torque is
//! monotone along an edge), so the relaxed conditions (the unassigned fingers at their
//! best patch) cut every dead prefix, and the last finger's holding patches form one
//! interval, found by binary search with exact signs. Time per combination: the output
//! plus `O(log K)` exact tests per prefix. The grid is computed in the working frame
//! (`eps` and `l_i` both times `2^-scale`), which gives the same `t_k` as the part's own
//! numbers would (a power of two commutes with rounding) at every scale.

use std::sync::atomic::AtomicBool;
use std::sync::atomic::Ordering::Relaxed;

use crate::closure::region::{patch_length, Flags};
use crate::enumerate::polygon::form::{self, FormOptions};
use crate::grasp::{combination_type, Interval, PatchRegion};
use crate::kernel::{Approx, Sign};
use crate::part::{Feature, Polygon};
use crate::query::{PatchQuery, QueryError};

/// Whether the patches of `edges` for patch length `eps` stay within `max` in all: an error
/// naming the longest edge's count and the bound otherwise, before any grid is built.
pub(crate) fn check_patches(part: &Polygon, edges: &[usize], eps: f64, max: u64) -> Result<(), QueryError> {
    let working = part.to_working_length(eps);
    let per = |e: usize| (patch_length(part, e) / working).floor();
    let total: f64 = edges.iter().map(|&e| per(e)).sum();
    if total <= max as f64 {
        return Ok(());
    }
    let worst = edges.iter().copied().max_by(|&a, &b| per(a).total_cmp(&per(b))).expect("an edge");
    Err(QueryError::Invalid(format!(
        "epsilon = {eps:e}: {total:.3e} patches (e{worst} alone {:.3e}); at most {max} in all: a larger epsilon, \
         or a larger max_patches (--max-patches)",
        per(worst)
    )))
}

/// The patch grid of edge `e` for patch length `eps`: `t_0 = 0 < t_1 < ... < t_K <= 1`
/// (see the module docs), `eps` in the part's unit. Empty when the edge is shorter than
/// `eps`. The caller has checked the count ([`check_patches`]).
pub fn patch_grid(part: &Polygon, e: usize, eps: f64) -> Vec<f64> {
    let eps = part.to_working_length(eps);
    let len = patch_length(part, e);
    if eps == f64::INFINITY {
        // Longer than any edge (the working frame overflowed): the one point t = 0.
        return vec![0.0];
    }
    if !(eps > 0.0) {
        return Vec::new();   // refused by check_patches before any grid is built
    }
    let t = |k: usize| (k as f64 * eps) / len;
    let mut k = (len / eps).floor().max(0.0) as usize;
    while t(k + 1) <= 1.0 {
        k += 1;
    }
    while k > 0 && t(k) > 1.0 {
        k -= 1;
    }
    (0..=k).map(t).collect()
}

/// Every holding patch tuple of one combination that admits form closure (features
/// sorted, at least one edge finger): `emit(patches)` with one patch index per feature
/// (`u32::MAX` for vertex fingers). A feature listed twice gets patches `p <= p'`.
/// `grids[e]` is [`patch_grid`] of edge `e`. Returns the number of tuples (with
/// `count_only`, counted from the last finger's intervals without calling `emit`).
pub fn patch_tuples(
    part: &Polygon,
    features: &[Feature],
    grids: &[Vec<f64>],
    emit: &mut dyn FnMut(&[u32]) -> std::io::Result<()>,
    count_only: bool,
    cancel: &AtomicBool,
) -> std::io::Result<u64> {
    let k = features.len();
    let flags = Flags::new(part, features);
    if !flags.covered() {
        return Ok(0);
    }
    let approx_ns = &flags.approx_ns;
    let up = part.sigma() > 0.0;
    let edge_fingers: Vec<usize> = (0..k).filter(|&f| matches!(features[f], Feature::Edge(_))).collect();
    let grid: Vec<Option<&Vec<f64>>> = features
        .iter()
        .map(|f| match *f {
            Feature::Edge(e) => Some(&grids[e]),
            Feature::Vertex(_) => None,
        })
        .collect();
    if edge_fingers.iter().any(|&f| grid[f].as_ref().unwrap().len() < 2) {
        return Ok(0);
    }
    // The finger with the most patches goes last: its holding patches come as one
    // interval per prefix, counted without listing. (Two copies of an edge stay
    // adjacent, the first before the second, for `p <= p'`.)
    let mut edge_fingers = edge_fingers;
    edge_fingers.sort_by_key(|&f| (grid[f].unwrap().len(), f));
    let npatch = |f: usize| grid[f].as_ref().unwrap().len() - 1;
    let patch = |f: usize, p: usize| -> Interval {
        let g = grid[f].as_ref().unwrap();
        (g[p], g[p + 1])
    };
    // Patch index with the smallest (largest) torque: torque grows with t iff ccw.
    let low_patch = |f: usize| if up { 0 } else { npatch(f) - 1 };
    let high_patch = |f: usize| if up { npatch(f) - 1 } else { 0 };
    let mut cur: Vec<u32> = vec![u32::MAX; k];
    let mut total = 0u64;
    // Lower limit of a finger's patch index (a repeated edge: p <= p').
    let lower = |cur: &[u32], f: usize| -> usize {
        if f > 0 && features[f - 1] == features[f] {
            cur[f - 1] as usize
        } else {
            0
        }
    };
    // Filtered torques of every normal at every grid point of its edge (vertex normals:
    // the fixed torque), and the circuits' filtered weights: the relaxed flags are sums
    // of a few products, decided in the filter; the exact kernel only when it cannot.
    let taus: Vec<Vec<Approx>> = approx_ns
        .iter()
        .map(|x| {
            if !x.edge {
                return vec![x.lo];
            }
            let (ta, tb) = if up { (x.lo, x.hi) } else { (x.hi, x.lo) };
            let d = tb.add(ta.neg());
            grid[x.owner].unwrap().iter().map(|&t| ta.add(d.mul(Approx::exact(t)))).collect()
        })
        .collect();
    let fast = |pidx: &[usize; 8], hi_side: bool| -> Option<bool> {
        let circ = flags.approx.as_ref()?;
        let mut all_certain = true;
        for c in circ {
            let mut s = Approx::exact(0.0);
            for (j, w) in c.members() {
                let x = &approx_ns[*j];
                let tau = if x.edge {
                    let p = pidx[x.owner];
                    // up: torque grows with the patch index
                    let (lo, hi) = if up { (taus[*j][p], taus[*j][p + 1]) } else { (taus[*j][p + 1], taus[*j][p]) };
                    if hi_side {
                        hi
                    } else {
                        lo
                    }
                } else {
                    taus[*j][0]
                };
                s = Approx::add(s, Approx::mul(*w, tau));
            }
            match s.sign() {
                Some(Sign::Negative) if hi_side => return Some(true),
                Some(Sign::Positive) if !hi_side => return Some(true),
                Some(_) => {}
                None => all_certain = false,
            }
        }
        if all_certain {
            Some(false)
        } else {
            None
        }
    };
    let position: Vec<usize> = (0..k).map(|f| edge_fingers.iter().position(|&x| x == f).unwrap_or(usize::MAX)).collect();
    // Relaxed flags with fingers 0..=level assigned (the patch of `level` given), the
    // rest at their best patch for each condition.
    let relaxed = |cur: &[u32], level: usize| -> (bool, bool) {
        let pick = |best: &dyn Fn(usize) -> usize| -> [usize; 8] {
            let mut p = [0usize; 8];
            for f in 0..k {
                if grid[f].is_some() {
                    p[f] = if position[f] <= level { cur[f] as usize } else { best(f) };
                }
            }
            p
        };
        let exact = |p: &[usize; 8]| -> Vec<Option<Interval>> {
            (0..k).map(|f| grid[f].map(|_| patch(f, p[f]))).collect()
        };
        let pn = pick(&low_patch);
        let neg = fast(&pn, true).unwrap_or_else(|| flags.of(&exact(&pn)).0);
        if !neg {
            return (false, false);
        }
        let pp = pick(&high_patch);
        (neg, fast(&pp, false).unwrap_or_else(|| flags.of(&exact(&pp)).1))
    };
    #[allow(clippy::too_many_arguments)]
    fn rec(
        level: usize,
        edge_fingers: &[usize],
        cur: &mut Vec<u32>,
        npatch: &dyn Fn(usize) -> usize,
        lower: &dyn Fn(&[u32], usize) -> usize,
        relaxed: &dyn Fn(&[u32], usize) -> (bool, bool),
        up: bool,
        total: &mut u64,
        emit: &mut dyn FnMut(&[u32]) -> std::io::Result<()>,
        count_only: bool,
        cancel: &AtomicBool,
    ) -> std::io::Result<()> {
        if cancel.load(Relaxed) {
            return Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"));
        }
        let f = edge_fingers[level];
        let (lo, n) = (lower(cur, f), npatch(f));
        if lo >= n {
            return Ok(());
        }
        // In torque order (r = 0 lowest torque): "neg" holds on a prefix, "pos" on a
        // suffix. Map r to the patch index.
        let idx = |r: usize| if up { lo + r } else { n - 1 - r };
        let m = n - lo;
        let test = |r: usize, cur: &mut Vec<u32>| {
            cur[f] = idx(r) as u32;
            relaxed(cur, level)
        };
        // Largest prefix where neg holds: neg(r) true for r < a.
        let (mut a, mut b) = (0usize, m);
        while a < b {
            let mid = (a + b) / 2;
            if test(mid, cur).0 {
                a = mid + 1;
            } else {
                b = mid;
            }
        }
        let neg_end = a;
        // Smallest r where pos holds (pos is monotone upward), within [0, neg_end).
        let (mut a, mut b) = (0usize, neg_end);
        while a < b {
            let mid = (a + b) / 2;
            if test(mid, cur).1 {
                b = mid;
            } else {
                a = mid + 1;
            }
        }
        let pos_start = a;
        if pos_start >= neg_end {
            cur[f] = u32::MAX;
            return Ok(());
        }
        let last = level + 1 == edge_fingers.len();
        // Patch indices increasing, whatever the torque order.
        let (p0, p1) = if up { (lo + pos_start, lo + neg_end) } else { (n - neg_end, n - pos_start) };
        if last && count_only {
            *total += (p1 - p0) as u64;
        } else {
            for p in p0..p1 {
                cur[f] = p as u32;
                if last {
                    *total += 1;
                    emit(cur)?;
                } else {
                    rec(level + 1, edge_fingers, cur, npatch, lower, relaxed, up, total, emit, count_only, cancel)?;
                }
            }
        }
        cur[f] = u32::MAX;
        Ok(())
    }
    rec(0, &edge_fingers, &mut cur, &npatch, &lower, &relaxed, up, &mut total, emit, count_only, cancel)?;
    Ok(total)
}

/// `work` on the rayon pool while the calling thread asks `still` every tenth of a second;
/// when `still` says stop, `cancel` is raised (the work returns early) and its error
/// returned. On a worker thread of the pool the work runs in place, unpolled.
fn polled<T: Send>(
    cancel: &AtomicBool,
    work: impl FnOnce() -> T + Send,
    still: &dyn Fn() -> std::io::Result<()>,
) -> std::io::Result<T> {
    use std::sync::mpsc::{channel, RecvTimeoutError};
    if rayon::current_thread_index().is_some() {
        return Ok(work());
    }
    rayon::in_place_scope(|s| {
        let (tx, rx) = channel();
        s.spawn(move |_| {
            let _ = tx.send(work());
        });
        loop {
            match rx.recv_timeout(std::time::Duration::from_millis(100)) {
                Ok(t) => return Ok(t),
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(e) = still() {
                        cancel.store(true, Relaxed);
                        return Err(e);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(std::io::Error::other("lost patch counts (a bug: please report it)"))
                }
            }
        }
    })
}

/// Records held at once while listing patch combinations: a group of combinations is
/// listed in parallel when its records fit, a combination with more is listed alone and
/// handed on in batches of [`PATCH_BATCH`], so memory stays flat however many there are.
const PATCH_RECORDS_HELD: u64 = 1 << 16;
/// Records per batch of a combination listed alone.
const PATCH_BATCH: usize = 4096;

/// Every holding patch combination of the part (thesis chapter 7: patch quadruples,
/// a concave vertex with two patches, two concave vertices with a patch; and beyond it
/// every other minimal form-closure combination with an edge finger: two patches on one
/// edge, a vertex with three patches, ...), combination by combination in the order of
/// the form enumeration, the patch tuples of one combination together. Vertex-only
/// combinations have no patch and are not reported. `emit_batch` receives the records in
/// order; with `count_only` nothing is emitted and `tally(type, count)` is called instead.
///
/// Each chunk of combinations is counted first (the last finger's holding patches are an
/// interval: counted, not listed), then listed in groups of at most
/// [`PATCH_RECORDS_HELD`] records, in parallel; between groups `progress` is asked again
/// (with its last figures), so that an interruption stops a long listing.
pub(crate) fn patch_regions(
    part: &Polygon,
    opts: PatchQuery,
    count_only: bool,
    mut emit_batch: impl FnMut(&[PatchRegion]) -> std::io::Result<()>,
    mut tally: impl FnMut(&str, u64),
    progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<u64> {
    use rayon::prelude::*;
    use std::cell::{Cell, RefCell};
    if !(opts.epsilon.is_finite() && opts.epsilon > 0.0) {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, "epsilon must be finite and positive"));
    }
    let grids: Vec<Vec<f64>> = (0..part.len()).map(|e| patch_grid(part, e, opts.epsilon)).collect();
    let fo = FormOptions { max_fingers: opts.max_fingers, witnesses: false, ..Default::default() };
    let progress = RefCell::new(progress);
    let last = Cell::new((0u64, 1u64));
    let still = || {
        let (done, all) = last.get();
        if (progress.borrow_mut())(done, all) {
            Ok(())
        } else {
            Err(std::io::Error::new(std::io::ErrorKind::Interrupted, "interrupted"))
        }
    };
    let has_edge = |fs: &[Feature]| fs.iter().any(|f| matches!(f, Feature::Edge(_)));
    let record = |fs: &[Feature], p: &[u32]| {
        let intervals = fs
            .iter()
            .zip(p)
            .map(|(f, &k)| match *f {
                Feature::Edge(e) => Some((grids[e][k as usize], grids[e][k as usize + 1])),
                Feature::Vertex(_) => None,
            })
            .collect();
        PatchRegion { features: fs.to_vec(), patches: p.to_vec(), intervals }
    };
    let cancel = AtomicBool::new(false);
    let count_of = |fs: &[Feature]| -> std::io::Result<u64> {
        if !has_edge(fs) {
            return Ok(0);
        }
        patch_tuples(part, fs, &grids, &mut |_| Ok(()), true, &cancel)
    };
    let list = |fs: &[Feature], out: &mut Vec<PatchRegion>| -> std::io::Result<u64> {
        patch_tuples(part, fs, &grids, &mut |p| {
            out.push(record(fs, p));
            Ok(())
        }, false, &cancel)
    };
    let mut total = 0u64;
    form::batches(
        part,
        fo,
        |batch| {
            for chunk in batch.chunks(64) {
                // Counted on the workers while this thread asks `progress` every tenth of a
                // second: one combination's count can take seconds at a small epsilon.
                let counts: Vec<std::io::Result<u64>> =
                    polled(&cancel, || chunk.par_iter().map(|g| count_of(&g.features)).collect(), &still)?;
                let counts: Vec<u64> = counts.into_iter().collect::<std::io::Result<_>>()?;
                for (g, &n) in chunk.iter().zip(&counts) {
                    if n > 0 {
                        total += n;
                        tally(&combination_type(&g.features), n);
                    }
                }
                if count_only {
                    continue;
                }
                let mut at = 0;
                while at < chunk.len() {
                    if counts[at] > PATCH_RECORDS_HELD {
                        // One combination with many records: alone, in batches.
                        let fs = &chunk[at].features;
                        let mut out: Vec<PatchRegion> = Vec::with_capacity(PATCH_BATCH);
                        patch_tuples(part, fs, &grids, &mut |p| {
                            out.push(record(fs, p));
                            if out.len() >= PATCH_BATCH {
                                emit_batch(&out)?;
                                out.clear();
                                still()?;
                            }
                            Ok(())
                        }, false, &cancel)?;
                        if !out.is_empty() {
                            emit_batch(&out)?;
                        }
                        at += 1;
                        continue;
                    }
                    // A group of combinations whose records fit, listed in parallel.
                    let (start, mut held) = (at, 0u64);
                    while at < chunk.len() && counts[at] <= PATCH_RECORDS_HELD && held + counts[at] <= PATCH_RECORDS_HELD {
                        held += counts[at];
                        at += 1;
                    }
                    let found: Vec<std::io::Result<Vec<PatchRegion>>> = chunk[start..at]
                        .par_iter()
                        .zip(&counts[start..at])
                        .map(|(g, &n)| {
                            let mut out = Vec::with_capacity(n as usize);
                            if n > 0 {
                                list(&g.features, &mut out)?;
                            }
                            Ok(out)
                        })
                        .collect();
                    for recs in found {
                        let recs = recs?;
                        if !recs.is_empty() {
                            emit_batch(&recs)?;
                        }
                    }
                    if held > 0 {
                        still()?;
                    }
                }
            }
            Ok(())
        },
        |done, all| {
            last.set((done, all));
            (progress.borrow_mut())(done, all)
        },
    )?;
    Ok(total)
}
