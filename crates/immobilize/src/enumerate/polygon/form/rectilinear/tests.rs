//! The rectilinear routines (sections 3.3.1 to 3.3.4, three vertices, the cut) against
//! every candidate decided by the general test, on random rectilinear parts.

use rand::{Rng, SeedableRng};

use crate::enumerate::polygon::combination::rectilinear::decide;
use crate::enumerate::polygon::form::{count_all, FormOptions};
use super::*;
use super::cut::RectCut;
use super::vertex_edges::{rectilinear_vertex_pairs, RectVertexEdges};
use super::vertex_pairs::RectVertexPairEdges;
use super::vertex_triples::{KindPoints, RectVertexTriples};

/// A random x-monotone rectilinear polygon on a small integer grid (ties, collinear
/// runs and thin slits are common), transposed or mirrored by `seed`.
pub(crate) fn random_rectilinear(seed: u64, columns: usize) -> Polygon {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    loop {
        let mut xs = vec![0i32];
        for _ in 0..columns {
            xs.push(xs.last().unwrap() + rng.gen_range(1..3));
        }
        let cols: Vec<(i32, i32)> = (0..columns)
            .map(|_| {
                let b = rng.gen_range(0..4);
                (b, b + rng.gen_range(1..5))
            })
            .collect();
        if cols.windows(2).any(|w| w[0].0 >= w[1].1 || w[1].0 >= w[0].1) {
            continue;
        }
        let mut v: Vec<[f64; 2]> = Vec::new();
        for (i, &(b, _)) in cols.iter().enumerate() {
            v.push([xs[i] as f64, b as f64]);
            v.push([xs[i + 1] as f64, b as f64]);
        }
        for (i, &(_, t)) in cols.iter().enumerate().rev() {
            v.push([xs[i + 1] as f64, t as f64]);
            v.push([xs[i] as f64, t as f64]);
        }
        v.dedup();
        if v.first() == v.last() {
            v.pop();
        }
        if seed % 3 == 1 {
            v.iter_mut().for_each(|p| p.swap(0, 1));
        } else if seed % 3 == 2 {
            v.iter_mut().for_each(|p| p[0] = -p[0]);
        }
        if let Ok(p) = Polygon::new(v) {
            return p;
        }
    }
}

pub(crate) fn multisets(pool: &[Feature], k: usize, from: usize, cur: &mut Vec<Feature>, out: &mut Vec<Vec<Feature>>) {
    if cur.len() == k {
        out.push(cur.clone());
        return;
    }
    for i in from..pool.len() {
        if i > from && pool[i] == pool[i - 1] {
            continue;
        }
        cur.push(pool[i]);
        multisets(pool, k, i + 1, cur, out);
        cur.pop();
    }
}

/// The coordinate-comparison decision equals the exact circuit test of the wrench
/// sets on every multiset of up to four fingers (edges twice, concave vertices once)
/// of random rectilinear parts and a comb.
#[test]
fn model_decides_like_the_circuit_test() {
    let mut parts: Vec<Polygon> = (0..60).map(|s| random_rectilinear(s, 3 + s as usize % 6)).collect();
    let comb = vec![[0., 0.], [5., 0.], [5., 3.], [4., 3.], [4., 1.], [3., 1.], [3., 3.], [2., 3.], [2., 1.], [1., 1.], [1., 3.], [0., 3.]];
    parts.push(Polygon::new(comb.clone()).unwrap());
    parts.push(Polygon::new(comb.into_iter().rev().collect()).unwrap());
    let mut kinds = [0u64; 2];
    let mut extreme = 0u64;
    for (i, part) in parts.iter().enumerate() {
        let model = RectModel::new(part).expect("rectilinear");
        let table = NormalTable::new(part);
        let mut pool: Vec<Feature> = (0..part.len()).flat_map(|e| [Feature::Edge(e), Feature::Edge(e)]).collect();
        pool.extend(part.concave_vertices().into_iter().map(Feature::Vertex));
        for k in 2..=4 {
            let mut all = Vec::new();
            multisets(&pool, k, 0, &mut Vec::new(), &mut all);
            for ms in &all {
                let want = table.admits(ms);
                assert_eq!(model.admits(ms), want, "part {i}: {ms:?}");
                // A placement exists exactly for the admitted ones, and its point
                // contacts hold.
                let at = model.placement(ms);
                assert_eq!(at.is_some(), want, "part {i}: {ms:?}");
                if let Some(at) = at {
                    let mut c = Vec::new();
                    for (j, &f) in ms.iter().enumerate() {
                        let (cs, l) = model.contacts(f);
                        for &(k, lo, hi) in &cs[..l] {
                            let x = if matches!(f, Feature::Edge(_)) { at[j] } else { lo };
                            assert!(lo <= x && x <= hi, "part {i}: {ms:?}");
                            c.push((k, x, x));
                        }
                    }
                    assert!(decide(&c), "part {i}: {ms:?} at {at:?}");
                }
                // The one-pass placement, where it applies, holds too.
                if let Some(at) = model.extreme_placement(ms) {
                    assert!(want, "part {i}: {ms:?}");
                    let mut c = Vec::new();
                    for (j, &f) in ms.iter().enumerate() {
                        let (cs, l) = model.contacts(f);
                        for &(k, lo, hi) in &cs[..l] {
                            let x = if matches!(f, Feature::Edge(_)) { at[j] } else { lo };
                            assert!(lo <= x && x <= hi && (lo == hi || lo < x && x < hi), "part {i}: {ms:?}");
                            c.push((k, x, x));
                        }
                    }
                    assert!(decide(&c), "part {i}: {ms:?} at {at:?}");
                    extreme += 1;
                }
                kinds[want as usize] += 1;
            }
        }
    }
    assert!(kinds[0] > 1000 && kinds[1] > 1000, "{kinds:?}");
    assert!(extreme > kinds[1] / 2, "{extreme} of {kinds:?}");
}

/// `holds_at` against the exact wrench test of `check_grasp`, on placements that
/// land on, next to and between the other contacts' coordinates, on integer parts and
/// on the same parts moved to coordinates that are not small integers (so that
/// `a + t (b - a)` is rarely a double).
#[test]
fn placed_fingers_hold_as_the_wrench_test_says() {
    use crate::closure::{check_grasp, CheckOptions};
    use crate::part::Finger;
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut seen = [0usize; 3]; // undecided, holds, does not hold
    for seed in 0..30u64 {
        let base = random_rectilinear(500 + seed, 3 + seed as usize % 5);
        let part = if seed % 2 == 0 {
            base
        } else {
            let v = (0..base.len()).map(|i| base.working_vertex(i).map(|x| x * 0.7 + 123.456)).collect();
            Polygon::new(v).unwrap()
        };
        let model = RectModel::new(&part).unwrap();
        let mut pool: Vec<Feature> = (0..part.len()).flat_map(|e| [Feature::Edge(e), Feature::Edge(e)]).collect();
        pool.extend(part.concave_vertices().into_iter().map(Feature::Vertex));
        let coords: Vec<f64> = (0..part.len()).flat_map(|i| part.working_vertex(i)).collect();
        let mut all = Vec::new();
        multisets(&pool, 4, 0, &mut Vec::new(), &mut all);
        multisets(&pool, 3, 0, &mut Vec::new(), &mut all);
        for ms in all.iter().filter(|ms| model.admits(ms)) {
            for _ in 0..2 {
                let mut ts = [0.0; 4];
                let mut fingers = Vec::new();
                for (i, &f) in ms.iter().enumerate() {
                    fingers.push(match f {
                        Feature::Vertex(v) => Finger::Vertex { vertex: v },
                        Feature::Edge(e) => {
                            let (a, b) = part.working_edge(e);
                            let axis = if a[0] == b[0] { 1 } else { 0 };
                            let c = coords[rng.gen_range(0..coords.len())];
                            let mut t = (c - a[axis]) / (b[axis] - a[axis]);
                            match rng.gen_range(0..4) {
                                0 => t = rng.gen_range(0.0..1.0),
                                1 => t = t.next_up(),
                                2 => t = t.next_down(),
                                _ => {}
                            }
                            if !(t > 0.0 && t < 1.0) {
                                t = 0.5;
                            }
                            ts[i] = t;
                            Finger::Edge { edge: e, t: crate::kernel::ExactParam::from_f64(t).unwrap() }
                        }
                    });
                }
                let want = check_grasp(&part, &fingers, None, CheckOptions::default()).unwrap().form_closure;
                match model.holds_at(&part, ms, &ts[..ms.len()]) {
                    None => seen[0] += 1,
                    Some(got) => {
                        assert_eq!(got, want, "seed {seed}: {fingers:?}");
                        seen[if got { 1 } else { 2 }] += 1;
                    }
                }
            }
        }
    }
    assert!(seen.iter().all(|&s| s > 100), "{seen:?}");
}

/// Sections 3.3.2 to 3.3.4 and three vertices against every candidate decided by the
/// circuit test: the same triples and pairs (minimal, and with the redundant ones
/// flagged), and counts from the sorted lists and tables equal to the listing;
/// the counts of the whole run with two and three fingers equal the candidate loop's.
#[test]
fn vertex_routines_equal_the_candidates() {
    let mut seen = [0usize; 6];
    for seed in 0..40 {
        let part = random_rectilinear(1000 + seed, 3 + seed as usize % 7);
        let allowed: Vec<bool> = (0..part.len()).map(|e| seed % 4 != 3 || e % 3 != 0).collect();
        let model = RectModel::new(&part).unwrap();
        let classes = RectClasses::new(&part, &allowed).unwrap();
        let table = NormalTable::new(&part);
        let cv = part.concave_vertices();
        let mut want = Vec::new();
        for &v in &cv {
            for e1 in (0..part.len()).filter(|&e| allowed[e]) {
                for e2 in (e1 + 1..part.len()).filter(|&e| allowed[e]) {
                    let f = [Feature::Edge(e1), Feature::Edge(e2), Feature::Vertex(v)];
                    if table.admits(&f) {
                        want.push(f);
                    }
                }
            }
        }
        let routine = RectVertexEdges::new(&classes, &model);
        let mut got = Vec::new();
        routine.enumerate(&mut |f, _| Ok(got.push(f))).unwrap();
        assert_eq!(routine.count(), got.len() as u64, "seed {seed}");
        got.sort();
        want.sort();
        assert_eq!(got, want, "seed {seed}");
        let mut pairs = Vec::new();
        for (i, &a) in cv.iter().enumerate() {
            for &b in &cv[i + 1..] {
                let f = [Feature::Vertex(a), Feature::Vertex(b)];
                if table.admits(&f) {
                    pairs.push(f);
                }
            }
        }
        assert_eq!(rectilinear_vertex_pairs(&model), pairs, "seed {seed}");
        for include_redundant in [false, true] {
            let mut want = Vec::new();
            for (i, &a) in cv.iter().enumerate() {
                for &b in &cv[i + 1..] {
                    let pair = table.admits(&[Feature::Vertex(a), Feature::Vertex(b)]);
                    for e in (0..part.len()).filter(|&e| allowed[e]) {
                        let mut f = [Feature::Edge(e), Feature::Vertex(a), Feature::Vertex(b)];
                        f.sort();
                        if (include_redundant || !pair) && table.admits(&f) {
                            want.push((f, pair));
                        }
                    }
                }
            }
            let routine = RectVertexPairEdges::new(&classes, &model, include_redundant);
            let mut got = Vec::new();
            routine.enumerate(&mut |f, r| Ok(got.push((f, r)))).unwrap();
            assert_eq!(routine.count(), got.len() as u64, "seed {seed}");
            got.sort();
            want.sort();
            assert_eq!(got, want, "seed {seed}, redundant {include_redundant}");
            seen[2 + include_redundant as usize] += want.len();
            let mut want = Vec::new();
            for (i, &a) in cv.iter().enumerate() {
                for (j, &b) in cv.iter().enumerate().skip(i + 1) {
                    for &c in &cv[j + 1..] {
                        let f = [a, b, c].map(Feature::Vertex);
                        let pairs = [[a, b], [a, c], [b, c]].iter().any(|p| table.admits(&p.map(Feature::Vertex)));
                        if (include_redundant || !pairs) && table.admits(&f) {
                            want.push((f, pairs));
                        }
                    }
                }
            }
            for table_entries in [KindPoints::TABLE_ENTRIES, 0] {
                let routine = RectVertexTriples::with_tables(&model, include_redundant, table_entries);
                let mut got = Vec::new();
                routine.enumerate(&mut |f, r| Ok(got.push((f, r)))).unwrap();
                assert_eq!(routine.count(), got.len() as u64, "seed {seed}, tables {table_entries}");
                got.sort();
                assert_eq!(got, want, "seed {seed}, redundant {include_redundant}");
            }
            seen[4 + include_redundant as usize] += want.len();
        }
        seen[0] += want.len();
        seen[1] += pairs.len();
        for max_fingers in [2, 3] {
            let fast = FormOptions { max_fingers, witnesses: false, ..FormOptions::default() };
            let looped = FormOptions { fast_routines: false, ..fast };
            assert_eq!(count_all(&part, fast), count_all(&part, looped), "seed {seed}");
        }
    }
    
    assert!(seen[0] > 200 && seen[1] > 10 && seen[2] > 200 && seen[3] > seen[2] && seen[4] > 50 && seen[5] > seen[4], "{seen:?}");
}

/// The last-feature counts of [`RectCut`] against the circuit test: for every prefix
/// of three features, the edges counted per class (whole classes and sub-ranges) and
/// the vertices in the boxes are exactly the minimal completions.
#[test]
fn rect_completions_are_the_minimal_ones() {
    let mut seen = [0usize; 3];
    for seed in 0..16 {
        let part = random_rectilinear(3000 + seed, 3 + seed as usize % 4);
        let allowed: Vec<bool> = (0..part.len()).map(|e| seed % 4 != 3 || e % 3 != 2).collect();
        let model = RectModel::new(&part).unwrap();
        let classes = RectClasses::new(&part, &allowed).unwrap();
        let cut = RectCut::new(&classes, &model);
        let table = NormalTable::new(&part);
        let cv = part.concave_vertices();
        let mut pool: Vec<Feature> =
            (0..part.len()).filter(|&e| allowed[e]).flat_map(|e| [Feature::Edge(e), Feature::Edge(e)]).collect();
        pool.extend(cv.iter().map(|&v| Feature::Vertex(v)));
        let mut prefixes = Vec::new();
        multisets(&pool, 3, 0, &mut Vec::new(), &mut prefixes);
        let minimal = |m: &[Feature]| {
            table.admits(m)
                && (0..m.len()).all(|d| {
                    let sub: Vec<Feature> = (0..m.len()).filter(|&x| x != d).map(|x| m[x]).collect();
                    !table.admits(&sub)
                })
        };
        let mut boxes = Vec::new();
        for p in &prefixes {
            for k in 0..4u8 {
                let order: Vec<usize> = {
                    let mut v: Vec<&Span> = [&classes.e, &classes.w, &classes.n, &classes.s][k as usize].iter().collect();
                    v.sort_by(|a, b| a.lo.total_cmp(&b.lo).then(a.hi.total_cmp(&b.hi)).then(a.edge.cmp(&b.edge)));
                    v.into_iter().map(|x| x.edge).collect()
                };
                let ok: Vec<bool> = order
                    .iter()
                    .map(|&e| {
                        let twice = p.iter().filter(|&&f| f == Feature::Edge(e)).count() >= 2;
                        let mut m = p.clone();
                        m.push(Feature::Edge(e));
                        let want = !twice && minimal(&m);
                        if !twice {
                            assert_eq!(cut.completes_minimally(p, Feature::Edge(e)), want, "seed {seed}: {p:?} + e{e}");
                        }
                        want || (twice && cut.completes_minimally(p, Feature::Edge(e)))
                    })
                    .collect();
                let len = order.len();
                for (i, j) in [(0, len), (len / 3, len), (0, len / 2), (1.min(len), len.saturating_sub(1).max(1.min(len)))] {
                    let want = ok[i..j].iter().filter(|&&b| b).count() as u64;
                    assert_eq!(cut.count_minimal_edges(p, k, i, j), want, "seed {seed}: {p:?} class {k} {i}..{j}");
                    seen[0] += want as usize;
                }
            }
            cut.minimal_vertex_boxes(p, &mut boxes);
            let mut got = Vec::new();
            cut.each_vertex_in(&boxes, 0, cv.len(), &mut |id| Ok(got.push(cv[id]))).unwrap();
            got.sort();
            let want: Vec<usize> = cv
                .iter()
                .copied()
                .filter(|&v| !p.contains(&Feature::Vertex(v)) && {
                    let mut m = p.clone();
                    m.push(Feature::Vertex(v));
                    minimal(&m)
                })
                .collect();
            assert_eq!(got, want, "seed {seed}: {p:?}");
            seen[1] += want.len();
            seen[2] += p.windows(2).any(|w| w[0] == w[1]) as usize * want.len();
        }
    }
    assert!(seen[0] > 10_000 && seen[1] > 1000, "{seen:?}");
}

/// Every prefix [`RectCut`] cuts has only redundant holding four-finger completions
/// (decided by the circuit test), on random rectilinear parts and combs; and the cut
/// fires often enough to matter.
#[test]
fn rect_cut_is_a_proof() {
    let mut fired = [0usize; 3];
    let comb = vec![[0., 0.], [5., 0.], [5., 3.], [4., 3.], [4., 1.], [3., 1.], [3., 3.], [2., 3.], [2., 1.], [1., 1.], [1., 3.], [0., 3.]];
    let mut parts: Vec<Polygon> = (0..24).map(|s| random_rectilinear(2000 + s, 3 + s as usize % 5)).collect();
    parts.push(Polygon::new(comb.clone()).unwrap());
    parts.push(Polygon::new(comb.into_iter().rev().collect()).unwrap());
    for (i, part) in parts.iter().enumerate() {
        let allowed: Vec<bool> = (0..part.len()).map(|e| i % 5 != 4 || e % 4 != 1).collect();
        let model = RectModel::new(part).unwrap();
        let classes = RectClasses::new(part, &allowed).unwrap();
        let cut = RectCut::new(&classes, &model);
        let table = NormalTable::new(part);
        let mut pool: Vec<Feature> =
            (0..part.len()).filter(|&e| allowed[e]).flat_map(|e| [Feature::Edge(e), Feature::Edge(e)]).collect();
        pool.extend(part.concave_vertices().into_iter().map(Feature::Vertex));
        let mut all4 = Vec::new();
        multisets(&pool, 4, 0, &mut Vec::new(), &mut all4);
        let minimal: Vec<&Vec<Feature>> = all4
            .iter()
            .filter(|m| {
                table.admits(m)
                    && (0..4).all(|d| {
                        let sub: Vec<Feature> = (0..4).filter(|&x| x != d).map(|x| m[x]).collect();
                        !table.admits(&sub)
                    })
            })
            .collect();
        for k in 1..=2 {
            let mut prefixes = Vec::new();
            multisets(&pool, k, 0, &mut Vec::new(), &mut prefixes);
            for p in &prefixes {
                if !cut.cuts(p) {
                    continue;
                }
                fired[k] += 1;
                let contains = |m: &Vec<Feature>| {
                    let mut rest = m.clone();
                    p.iter().all(|f| rest.iter().position(|g| g == f).map(|i| rest.remove(i)).is_some())
                };
                assert!(!minimal.iter().any(|m| contains(m)), "part {i}: cut {p:?}");
            }
        }
        fired[0] += minimal.len();
    }
    assert!(fired[0] > 5000 && fired[1] > 4 && fired[2] > 200, "{fired:?}");
}
