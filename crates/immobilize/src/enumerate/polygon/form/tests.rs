//! The form-closure enumeration against its own candidate loop (walks with and without
//! bit tables, counts, per-feature counts, samples, the pipeline's order), on random,
//! quantized and rectilinear parts; the Python suite compares it with the LP reference.

use std::collections::{BTreeMap, HashMap, HashSet};

use crate::enumerate::pipeline::{BATCH, IN_FLIGHT};
use crate::grasp::combination_type;
use crate::part::Feature;
use super::*;
use super::driver::*;
use super::item_table::ItemTable;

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
    grasps(p, opts, |g| Ok(got.push((g.features, g.redundant))), |_, _| true).unwrap();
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
    parts.extend((0..12).map(|s| super::rectilinear::tests::random_rectilinear(s, 3 + s as usize % 5)));
    parts.push(comb(4));
    for (i, p) in parts.iter().enumerate() {
        for include_redundant in [false, true] {
            let base = FormOptions { include_redundant, witnesses: false, ..FormOptions::default() };
            let looped = FormOptions { fast_routines: false, ..base };
            let untabled = FormOptions { bit_tables: false, ..base };
            let want = listing(p, looped);
            assert_eq!(listing(p, base), want, "part {i}, redundant {include_redundant}");
            assert_eq!(listing(p, untabled), want, "part {i} without tables");
            let c = count_all(p, looped);
            assert_eq!(count_all(p, base), c, "part {i} counts");
            assert_eq!(count_all(p, untabled), c, "part {i} counts without tables");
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
    grasps(&p, FormOptions { witnesses: false, ..opts }, |g| Ok(want.push(g)), |_, _| true)
        .unwrap();
    let table = NormalTable::new(&p);
    for g in &mut want {
        g.witness = table.witness(&g.features);
    }
    assert!(want.len() > (IN_FLIGHT + 2) * BATCH, "{} records: too few to fill the pipeline", want.len());
    assert!(want.iter().all(|g| !g.witness.is_empty()));
    let piped = || {
        let mut got: Vec<Grasp> = Vec::new();
        let mut sizes = Vec::new();
        pipelined(
            &p,
            opts,
            &|b: Vec<Grasp>| b,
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
    grasps(&p, opts, |g| Ok(one_by_one.push(g)), |_, _| true).unwrap();
    assert!(one_by_one == want, "one at a time");
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        assert!(pool.install(piped) == want, "on a worker of {threads}");
    }
    // An error of `emit` is returned; the batches in work are dropped.
    let mut calls = 0;
    let e = pipelined(
        &p,
        opts,
        &|b: Vec<Grasp>| b.len(),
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
    let e = pipelined(&p, opts, &|b: Vec<Grasp>| b, |_| Ok(()), |done, _| done < 3).unwrap_err();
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
            let got = feature_counts(p, opts, |_, _| true).unwrap();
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
        grasps(p, FormOptions { witnesses: false, ..opts }, |g| Ok(all.push(g.features)), |_, _| true)
            .unwrap();
        let whole = sample(p, opts, all.len() as u64 + 3, 1, |_, _| true).unwrap();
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
            let s = sample(p, FormOptions { witnesses: false, ..opts }, k, seed, |_, _| true).unwrap();
            assert_eq!(s.len() as u64, k.min(all.len() as u64));
            let ranks: Vec<usize> = s.iter().map(|g| rank[&g.features]).collect();
            assert!(ranks.windows(2).all(|w| w[0] < w[1]), "part {i}: order and distinctness");
            for r in ranks {
                hits[r] += 1;
            }
        }
        let again = sample(p, opts, k, 7, |_, _| true).unwrap();
        assert_eq!(again, sample(p, opts, k, 7, |_, _| true).unwrap(), "deterministic");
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
    grasps(&p, FormOptions::default(), |g| Ok(got.push(g)), |_, _| true).unwrap();
    let names: Vec<String> =
        got.iter().map(|g| g.features.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(",")).collect();
    assert!(names.contains(&"e0,e5,v3".to_string()), "{names:?}");
    assert_eq!(got.len(), 5, "{names:?}");
}
