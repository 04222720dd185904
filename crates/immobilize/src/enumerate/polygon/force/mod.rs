//! Every minimal combination of at most three frictional point fingers that admits a
//! force-closure grasp of a simple polygon with Coulomb friction `mu` (thesis chapter 5,
//! sections 5.1-5.2, and every combination type beyond it: two or three concave
//! vertices, three edges, two fingers on one edge, ...).
//!
//! **The decision.** With `mu > 0`, a multiset of at most three features admits a
//! force-closure placement exactly when the *corner wrenches* of its features positively
//! span R^3: for an edge the four wrenches of its friction-cone edges `n +- mu d` applied
//! at its two endpoints (the corners of the thesis' edge trapezoid), for a concave
//! vertex the four cone edges of its two incident edges applied at the vertex. Proof
//! (docs/theory.md has it in full): the wrenches one finger on an edge can apply, over all
//! its placements `0 < t < 1`, form the relative interior of the convex cone `K_e`
//! spanned by its corners, because `d x (n +- mu d) = d x n` makes the torque affine in
//! `t` with one slope for both cone edges; so the fingers can balance with every
//! generator strictly loaded iff `0` is in `relint(K_1) + ... + relint(K_k) =
//! relint(K_1 + ... + K_k)`, i.e. iff the cone of all corners is a linear space, and it
//! must be R^3. Conversely at any such balance each finger pushes along two independent
//! directions from its own point, and two distinct points give rank 3. One corollary:
//! `K_e + K_e = K_e`, so a second finger on an edge never helps with friction; such
//! multisets are never minimal (they are reported with `include_redundant`).
//! Each decision is one exact positive-span test on at most twelve wrenches
//! ([`crate::closure::positive_span::separating_pair`]).
//!
//! With `mu = 0` the fingers are frictionless and the answer is the form-closure
//! enumeration restricted to three fingers ([`super::form`]).
//!
//! **The search.** Pairs: every pair of features is decided once (the closing pairs are
//! kept in a bit matrix). Triples `a < b < c` (canonical feature order): for each pair
//! `(a, b)` that does not close, the same exact scan gives every extreme ray `s` of the
//! wrenches the pair cannot resist (`s . g >= 0` for all of its corners), and a third
//! feature completes the pair only if, for every ray, one of its corners has
//! `s . g < 0`. Features are grouped into *direction classes* (parallel edges; concave
//! vertices with parallel incident edges) and each class into *translate groups*
//! (collinear edges, equal-vector translates along a line, collinear vertices), along
//! which the torque coordinate of the corners is monotone: each ray keeps a prefix and
//! a suffix of a group, found by binary search, and the survivors are what no ray cuts
//! out. On parts with at most 64 groups the runs become bit masks, minus the bit-matrix
//! rows of the features that close with `a` or `b` (their triples are redundant), so
//! redundant third features are never visited. Classes whose force directions cannot
//! close the angular gap that `a` and `b` leave (when it is at least a half-turn) are
//! skipped. Every survivor is checked against every ray and then decided exactly, with
//! only the corner pairs that can still separate scanned. The filters are floating
//! point with a wide margin (then the rigorous `Approx` filter, then the exact kernel)
//! and never reject a feature that might complete the pair; every reported yes and no
//! is the exact test's.
//!
//! **Witnesses.** Positive weights on the corners that balance them give each edge
//! finger its parameter `t` (the share of the weight at the far endpoint). The weights
//! are built in doubles, the placement is checked exactly, and if the check fails the
//! same construction is done in exact arithmetic (then `t` may be a fraction).
//!
//! Output order is deterministic: pairs, then triples, each in canonical feature order
//! (edges by index, then concave vertices by index).

mod decide;
mod table;
mod triples;

use std::collections::BTreeMap;
use std::io;

use rayon::prelude::*;

use crate::grasp::{combination_type, Grasp};
use crate::part::Polygon;
use super::form::{self, FormOptions};
use decide::closes;
use table::Table;
use triples::{grasp, triples_from, Hit, PairSet, Scratch};

pub use triples::ForceOptions;

pub use decide::{admits_force_closure, force_closure_witness};

/// Runs the enumeration for `mu > 0`.
fn run_friction(
    part: &Polygon,
    opts: &ForceOptions,
    mut emit_batch: impl FnMut(Vec<Grasp>) -> io::Result<()>,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    let t = Table::new(part, &opts.mu);
    let n = t.len();
    let total = if opts.max_fingers >= 3 { 2 * n as u64 } else { n as u64 };
    let interrupted = || io::Error::new(io::ErrorKind::Interrupted, "interrupted");
    // Pairs: decided once each, in parallel chunks of first features.
    let mut pairs = PairSet::new(n);
    let chunk = 64usize;
    let mut done = 0u64;
    for lo in (0..n).step_by(chunk) {
        let hi = (lo + chunk).min(n);
        let found: Vec<Vec<u32>> = (lo..hi)
            .into_par_iter()
            .map(|a| {
                // The baseline also decides the doubled edge (never closes: K_e + K_e = K_e).
                let from = if opts.fast_routines { a + 1 } else { a };
                (from..n)
                    .filter(|&b| closes(&t, &[a as u32, b as u32]).is_ok())
                    .map(|b| {
                        assert!(b != a, "two fingers on one edge closed alone: the corner lemma is violated");
                        b as u32
                    })
                    .collect()
            })
            .collect();
        let mut batch = Vec::new();
        for (a, bs) in (lo..hi).zip(found) {
            for &b in &bs {
                pairs.insert(a, b as usize);
                batch.push(Hit { f: [a as u32, b, 0], len: 2, redundant: false });
            }
        }
        let grasps: Vec<Grasp> =
            batch.par_iter().map(|h| grasp(part, &t, &opts.mu, &pairs, h, opts.witnesses)).collect();
        if !grasps.is_empty() {
            emit_batch(grasps)?;
        }
        done += (hi - lo) as u64;
        if !progress(done, total) {
            return Err(interrupted());
        }
    }
    if opts.max_fingers < 3 {
        return Ok(());
    }
    // Triples, a few first features at a time, in parallel, emitted in order.
    let per_round = 2 * rayon::current_num_threads().max(1);
    let mut a = 0usize;
    while a < n {
        let hi = (a + per_round).min(n);
        let hits: Vec<Vec<Hit>> = (a..hi)
            .into_par_iter()
            .map_init(
                || Scratch { out: Vec::new(), mask: vec![0; n.div_ceil(64)] },
                |sc, x| triples_from(&t, &pairs, x as u32, opts, sc),
            )
            .collect();
        for hs in hits {
            for c in hs.chunks(4096) {
                let grasps: Vec<Grasp> =
                    c.par_iter().map(|h| grasp(part, &t, &opts.mu, &pairs, h, opts.witnesses)).collect();
                emit_batch(grasps)?;
            }
        }
        done += (hi - a) as u64;
        if !progress(done, total) {
            return Err(interrupted());
        }
        a = hi;
    }
    Ok(())
}

/// The frictionless options equivalent to `mu = 0`.
fn form_options(opts: &ForceOptions) -> FormOptions {
    FormOptions {
        max_fingers: opts.max_fingers.min(3),
        include_redundant: opts.include_redundant,
        witnesses: opts.witnesses,
        fast_routines: opts.fast_routines,
        bit_tables: true,
        min_edge_length: 0.0,
    }
}

/// Every admitted combination (minimal, and redundant with `include_redundant`), a batch
/// at a time, in order; `progress(done, total)` between chunks, `false` stops the run
/// with an `Interrupted` error.
pub(crate) fn batches(
    part: &Polygon,
    opts: &ForceOptions,
    mut emit_batch: impl FnMut(&[Grasp]) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    if opts.mu.sign().is_zero() {
        return form::batches(part, form_options(opts), emit_batch, progress);
    }
    run_friction(part, opts, |g| emit_batch(&g), progress)
}

/// [`batches`] one grasp at a time.
#[cfg(test)]
pub(crate) fn grasps(
    part: &Polygon,
    opts: &ForceOptions,
    mut emit: impl FnMut(Grasp) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    if opts.mu.sign().is_zero() {
        return form::grasps(part, form_options(opts), emit, progress);
    }
    run_friction(
        part,
        opts,
        |g| {
            for x in g {
                emit(x)?;
            }
            Ok(())
        },
        progress,
    )
}

/// Counts per combination type (see [`combination_type`]).
pub(crate) fn count(
    part: &Polygon,
    opts: &ForceOptions,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<BTreeMap<String, u64>> {
    let opts = ForceOptions { witnesses: false, ..opts.clone() };
    if opts.mu.sign().is_zero() {
        return form::count(part, form_options(&opts), progress);
    }
    let mut counts = BTreeMap::<String, u64>::new();
    run_friction(
        part,
        &opts,
        |g| {
            for x in g {
                *counts.entry(combination_type(&x.features)).or_default() += 1;
            }
            Ok(())
        },
        progress,
    )?;
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::ExactParam;
    use crate::part::Feature;
    use decide::placement_closes;

    fn l_part() -> Polygon {
        Polygon::new(vec![[0., 0.], [3., 0.], [3., 1.], [1., 1.], [1., 3.], [0., 3.]]).unwrap()
    }

    fn all(part: &Polygon, mu: f64, fast: bool, red: bool) -> Vec<(Vec<Feature>, bool)> {
        let opts = ForceOptions {
            mu: ExactParam::from_f64(mu).unwrap(),
            max_fingers: 3,
            include_redundant: red,
            witnesses: true,
            fast_routines: fast,
        };
        let mut v = Vec::new();
        grasps(
            part,
            &opts,
            |g| {
                assert!(placement_closes(part, &g.witness, &opts.mu), "{:?}", g);
                v.push((g.features, g.redundant));
                Ok(())
            },
            |_, _| true,
        )
        .unwrap();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    #[test]
    fn square_opposite_edges_close_and_adjacent_need_mu_over_one() {
        let sq = Polygon::new(vec![[0., 0.], [1., 0.], [1., 1.], [0., 1.]]).unwrap();
        let r = all(&sq, 0.5, true, false);
        let pairs: Vec<_> = r.iter().filter(|x| x.0.len() == 2).map(|x| x.0.clone()).collect();
        assert_eq!(pairs, vec![vec![Feature::Edge(0), Feature::Edge(2)], vec![Feature::Edge(1), Feature::Edge(3)]]);
        let r1 = all(&sq, 1.0, true, false);
        assert_eq!(r1.iter().filter(|x| x.0.len() == 2).count(), 2, "mu = 1 is the boundary: adjacent edges fail");
        let r2 = all(&sq, 1.5, true, false);
        assert_eq!(r2.iter().filter(|x| x.0.len() == 2).count(), 6);
    }

    #[test]
    fn fast_search_equals_every_candidate() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let mut parts = vec![l_part()];
        for k in 0..36 {
            // Small parts, and larger ones with deep notches (vertex cones wider than a
            // half-turn, arcs that wrap past the angle origin).
            let n = if k % 3 != 0 { rng.gen_range(5..12) } else { rng.gen_range(16..28) };
            let mut ang: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
            ang.sort_by(|a, b| a.total_cmp(b));
            let v: Vec<[f64; 2]> = ang
                .iter()
                .map(|a| {
                    let r = rng.gen_range(if k % 3 != 0 { 0.3 } else { 0.1 }..1.0);
                    [(r * a.cos() * 64.0).round() / 64.0, (r * a.sin() * 64.0).round() / 64.0]
                })
                .collect();
            if let Ok(p) = Polygon::new(v) {
                parts.push(p);
            }
        }
        // More than 64 direction groups: the member route instead of the bit masks.
        let big: Vec<[f64; 2]> = (0..64)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 64.0;
                let r = if i % 2 == 0 { 1.0 } else { rng.gen_range(0.3..0.9) };
                [(r * a.cos() * 1024.0).round() / 1024.0, (r * a.sin() * 1024.0).round() / 1024.0]
            })
            .collect();
        let big = Polygon::new(big).unwrap();
        assert!(
            Table::new(&big, &ExactParam::from_f64(0.25).unwrap())
                .classes
                .iter()
                .map(|c| c.groups.len())
                .sum::<usize>()
                > 64
        );
        assert_eq!(all(&big, 0.25, true, false), all(&big, 0.25, false, false));
        assert!(Table::new(&parts[0], &ExactParam::from_f64(0.25).unwrap()).masks);
        // Tiny and far-away copies: cancellation in the separators' doubles.
        let tiny: Vec<[f64; 2]> = parts[1].vertices().iter().map(|p| [p[0] * 1.7e-8, p[1] * 1.3e-8]).collect();
        parts.push(Polygon::new(tiny).unwrap());
        parts.push(
            Polygon::new(vec![[1.7e-08, 2.8e-08], [-5.2e-08, 1.3e-08], [-3.2e-08, -1.9e-08], [6.8e-08, -3.5e-08]])
                .unwrap(),
        );
        let far: Vec<[f64; 2]> = l_part().vertices().iter().map(|p| [p[0] + 1e9 + 0.5, p[1] - 1e9]).collect();
        parts.push(Polygon::new(far).unwrap());
        // A comb: many parallel edges (classes with many members).
        let mut comb = vec![[0., 0.], [9., 0.], [9., 3.]];
        for k in 0..4 {
            let x = 9.0 - 2.0 * k as f64 - 1.0;
            comb.extend([[x, 3.], [x, 1.], [x - 1., 1.], [x - 1., 3.]]);
        }
        comb.push([0., 3.]);
        parts.push(Polygon::new(comb).unwrap());
        for p in &parts {
            for mu in [0.1, 0.25, 0.5, 1.0, 2.5] {
                for red in [false, true] {
                    if red && p.len() > 12 && mu != 0.25 {
                        continue; // keep the test fast: the large parts once with redundant
                    }
                    assert_eq!(all(p, mu, true, red), all(p, mu, false, red), "mu {mu} red {red} {:?}", p.vertices());
                }
            }
        }
    }
}
