//! Every minimal combination of two or three frictionless point fingers that immobilizes
//! a simple polygon to second order through the CSU condition (thesis chapter 6).
//!
//! - **Three edges** (Lemma 6.1, Czyzowicz, Stojmenovic and Urrutia): fingers inside
//!   three distinct edges immobilize the part iff the open normal slabs `s(e)` of the
//!   edges have a common point (where the three normals can meet) and the edges form a
//!   triangular triple (the inner half-planes meet in a bounded triangle).
//! - **A concave vertex and an edge** (Lemma 6.5): iff the inward normal of `e` lies in
//!   the open cone spanned by the negated normals of the vertex's two edges, and the
//!   vertex lies in the open simplex `S(e)` (the slab of `e` on the part's side of `e`).
//!
//! **Three edges: per-edge dominance search (section 6.2).** For each edge `e` (the
//! smallest index of the triple) the other edges are seen in the frame where `l(e)` is
//! the upward y-axis. An edge not parallel to `e` is in `L` or `U` (pointing right or
//! left); a triangular triple has one of each. Each edge of `U` is a point of six
//! coordinates: the slope `a` and intercept `b` of its line, and the four x-coordinates
//! where its slab boundaries cross the slab boundaries `s0(e)`, `s1(e)` of `e`. An edge
//! `x` of `L` closes a triple with `y` of `U` iff `a_x < a_y`, `b_x < b_y` (Lemma 6.3) and
//! either `l1_y < r1_x` and `r0_y > l0_x`, or `l1_x < r1_y` and `r0_x > l0_y` (Lemma 6.2).
//! Both alternatives are orthant (dominance) conditions on the coordinates of `y`, so
//! one kd-tree query per `x` reports every partner: the thesis' 4-D range trees, replaced
//! by a kd-tree on six coordinates searched with the union of the two orthants. That is
//! O(n^2 log n) to build and query over all `e`, plus the output, in practice.
//!
//! **Exactness.** The frame coordinates are quotients; each is an interval from the
//! rigorous [`Approx`] filter and a bounded division, so every point and every kd-tree
//! box knows for sure whether it satisfies each inequality, fails it, or cannot tell. A
//! subtree that certainly satisfies the query is reported (or counted) whole; a point the
//! intervals cannot decide is decided by the exact CSU test of [`csu_edges`], written
//! independently of the frame (the open slab parallelogram of two edges projected on the
//! third, and the circuit weights of the normals), evaluated in `Approx` and then in
//! [`Dyadic`]. Every yes and no is exact.
//!
//! **A vertex and an edge (section 6.3).** The edges are sorted once by the angle of their
//! inward normals, exactly. For each concave vertex, binary search gives the contiguous
//! range (one or two runs) of normals strictly inside its cone; each edge of the range
//! is then tested for `v in S(e)` with three exact sign tests. This is O(n log n + m log n)
//! plus the size of the ranges: the thesis' segment tree of triangle-search structures
//! answers the same query with the range's point test replaced by simplex range search,
//! which pays off only when most of an angular range fails the point test (measured in
//! `benchmarks/`).
//!
//! **Witnesses.** For three edges, the normals meet at the centre of the largest disc
//! inside the slab region (the point farthest from every slab boundary, so each finger is
//! as far as possible from the ends of its edge), checked to lie exactly inside the open
//! region (an exact rational interior point otherwise). The fingers are the feet of that
//! point on the edges: exact rationals. For a vertex and an edge, the edge finger is at the
//! foot of the vertex. Each record carries the meeting point, the area of the region of
//! possible meeting points, the radius of that disc, and the clearance (the smallest
//! distance from an edge finger to an end of its edge).
//!
//! **The candidate loop** (`fast_routines: false`) tests every edge triple and every
//! vertex-edge pair with the exact test: the baseline the searches are measured and
//! tested against.

mod candidate;
mod decide;
mod geometry;
mod pairs;
mod triples;
mod vertex_types;
mod witness;

use std::collections::BTreeMap;
use std::io;

use rayon::prelude::*;

use crate::grasp::{combination_type, Grasp};
use crate::part::{Feature, Finger, Polygon};
use super::form::{self, FormOptions};
use candidate::{cand, key_of, Cand, Src};
use decide::redundant_triple;
use geometry::{csu_edges, Cf, Geometry};
use pairs::{pairs_of, Angles};
use triples::triples_of;
use vertex_types::{vertex_types, vertex_types_loop, VertexTypes};
use witness::{cand_grasp, triple_grasp};

pub use decide::{admits_second_order, second_order_witness};

/// Options of the second-order enumeration.
#[derive(Clone, Copy, Debug)]
pub struct SecondOrderOptions {
    /// 2 (vertex-edge pairs only) or 3.
    pub max_fingers: usize,
    /// Build witnesses (counting does not need them).
    pub witnesses: bool,
    /// `false` tests every candidate with the exact test (the brute-force baseline).
    pub fast_routines: bool,
}

impl Default for SecondOrderOptions {
    fn default() -> Self {
        SecondOrderOptions { max_fingers: 3, witnesses: true, fast_routines: true }
    }
}

/// Edges handled per parallel block of the triple search.
const BLOCK: usize = 32;

/// Records per emitted batch.
const BATCH: usize = 4096;

fn run(
    part: &Polygon,
    opts: SecondOrderOptions,
    count_only: bool,
    mut emit: impl FnMut(Vec<Grasp>) -> io::Result<()>,
    mut counts: impl FnMut(&str, u64),
    mut progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    use std::collections::HashSet;
    let g = Geometry::new(part);
    let n = part.len();
    let m = g.verts.len();
    let total = (2 + if opts.max_fingers >= 3 { n } else { 0 }) as u64;
    let interrupted = || io::Error::new(io::ErrorKind::Interrupted, "interrupted");
    let mut done = 0u64;
    let mut step = |progress: &mut dyn FnMut(u64, u64) -> bool| -> io::Result<()> {
        done += 1;
        if progress(done, total) {
            Ok(())
        } else {
            Err(interrupted())
        }
    };
    let witnesses = opts.witnesses && !count_only;
    // Pairs (a concave vertex and an edge: Lemma 6.5; two concave vertices) and the
    // vertex triples.
    let ang = Angles::new(&g);
    let mut form: Vec<(Vec<Feature>, Vec<Finger>)> = Vec::new();
    let (ve, vv, mut tr): (Vec<Cand>, Vec<Cand>, Vec<Cand>) = if opts.fast_routines {
        let pairs: Vec<Vec<usize>> = (0..m).into_par_iter().map(|cv| pairs_of(&g, &ang, cv)).collect();
        let ve: Vec<Cand> = pairs
            .iter()
            .enumerate()
            .flat_map(|(cv, es)| {
                let v = g.verts[cv].0;
                let base = key_of(g.contacts(cv)[0]);
                let other = key_of(g.contacts(cv)[1]);
                es.iter().map(move |&e| cand(&[Feature::Edge(e), Feature::Vertex(v)], Src::Csu([base, other, key_of(Cf::Edge(e))])))
            })
            .collect();
        if m > 0 {
            let fo = FormOptions {
                max_fingers: opts.max_fingers,
                include_redundant: false,
                witnesses,
                fast_routines: true,
                bit_tables: true,
                min_edge_length: 0.0,
            };
            form::grasps(
                part,
                fo,
                |x| {
                    form.push((x.features, x.witness));
                    Ok(())
                },
                |_, _| true,
            )?;
        }
        let vt = if m > 0 { vertex_types(&g, &ang, &form) } else { VertexTypes { pairs: Vec::new(), triples: Vec::new() } };
        (ve, vt.pairs, if opts.max_fingers >= 3 { vt.triples } else { Vec::new() })
    } else {
        vertex_types_loop(&g, opts.max_fingers)
    };
    step(&mut progress)?;
    let l65: HashSet<(usize, usize)> = ve
        .iter()
        .filter_map(|c| match (c.f[0], c.f[1]) {
            (Feature::Edge(e), Feature::Vertex(v)) => Some((v, e)),
            _ => None,
        })
        .collect();
    let vvset: HashSet<(usize, usize)> = vv
        .iter()
        .filter_map(|c| match (c.f[0], c.f[1]) {
            (Feature::Vertex(v), Feature::Vertex(w)) => Some((v.min(w), v.max(w))),
            _ => None,
        })
        .collect();
    tr.retain(|c| !redundant_triple(c.features(), &l65, &vvset));
    tr.par_sort_unstable();
    tr.dedup_by(|a, b| a.features() == b.features());
    step(&mut progress)?;
    let build = |cs: &[Cand]| -> Vec<Grasp> {
        cs.par_chunks(256).flat_map_iter(|ch| ch.iter().map(|c| cand_grasp(&g, c, &form, opts.witnesses))).collect()
    };
    let by_type = |cs: &[Cand], counts: &mut dyn FnMut(&str, u64)| {
        let mut t: std::collections::BTreeMap<String, u64> = std::collections::BTreeMap::new();
        for c in cs {
            *t.entry(combination_type(c.features())).or_default() += 1;
        }
        for (k, v) in t {
            counts(&k, v);
        }
    };
    if count_only {
        by_type(&ve, &mut counts);
        by_type(&vv, &mut counts);
    } else {
        for chunk in ve.chunks(BATCH).chain(vv.chunks(BATCH)) {
            emit(build(chunk))?;
        }
    }
    if opts.max_fingers < 3 {
        return Ok(());
    }
    // Three edges, by the smallest edge of the triple.
    for start in (0..n).step_by(BLOCK) {
        let end = (start + BLOCK).min(n);
        let found: Vec<(u64, Vec<(u32, u32)>)> = (start..end)
            .into_par_iter()
            .map(|e| {
                if opts.fast_routines {
                    let others: Vec<Cf> = (e + 1..n).map(Cf::Edge).collect();
                    let (c, prs) = triples_of(&g, Cf::Edge(e), &others, count_only);
                    let off = (e + 1) as u32;
                    (c, prs.into_iter().map(|(x, y)| (x + off, y + off)).collect())
                } else {
                    let mut out = Vec::new();
                    for x in e + 1..n {
                        for y in x + 1..n {
                            if csu_edges(&g, e, x, y) {
                                out.push((x as u32, y as u32));
                            }
                        }
                    }
                    (out.len() as u64, if count_only { Vec::new() } else { out })
                }
            })
            .collect();
        for (k, (c, mut prs)) in found.into_iter().enumerate() {
            let e = start + k;
            if count_only {
                counts("3e", c);
            } else {
                for p in prs.iter_mut() {
                    if p.0 > p.1 {
                        *p = (p.1, p.0);
                    }
                }
                prs.sort_unstable();
                let grasps: Vec<Grasp> = prs
                    .par_chunks(256)
                    .flat_map_iter(|ch| {
                        ch.iter().map(|&(x, y)| triple_grasp(&g, [e, x as usize, y as usize], opts.witnesses))
                    })
                    .collect();
                for ch in grasps.chunks(BATCH) {
                    emit(ch.to_vec())?;
                }
            }
            step(&mut progress)?;
        }
    }
    // Three fingers with a concave vertex.
    if count_only {
        by_type(&tr, &mut counts);
    } else {
        for chunk in tr.chunks(BATCH) {
            emit(build(chunk))?;
        }
    }
    Ok(())
}

/// Every minimal second-order combination (vertex-edge pairs, then edge triples), in
/// batches: deterministic order (by vertex, then edges in angular order of their normals;
/// triples lexicographically by sorted edge indices).
pub(crate) fn batches(
    part: &Polygon,
    opts: SecondOrderOptions,
    mut emit_batch: impl FnMut(&[Grasp]) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    run(part, opts, false, |b| emit_batch(&b), |_, _| {}, progress)
}

/// [`batches`] one grasp at a time.
#[cfg(test)]
pub(crate) fn grasps(
    part: &Polygon,
    opts: SecondOrderOptions,
    mut emit: impl FnMut(Grasp) -> io::Result<()>,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<()> {
    run(
        part,
        opts,
        false,
        |b| {
            for g in b {
                emit(g)?;
            }
            Ok(())
        },
        |_, _| {},
        progress,
    )
}

/// Counts per combination type (`1v+1e`, `3e`), without building records: whole kd-tree
/// subtrees that certainly satisfy a query are counted by their size.
pub(crate) fn count(
    part: &Polygon,
    opts: SecondOrderOptions,
    progress: impl FnMut(u64, u64) -> bool,
) -> io::Result<BTreeMap<String, u64>> {
    let mut counts = BTreeMap::<String, u64>::new();
    run(part, opts, true, |_| Ok(()), |k, c| *counts.entry(k.to_string()).or_default() += c, progress)?;
    counts.retain(|_, c| *c > 0);
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::Via;
    use crate::closure::{check_grasp, CheckOptions};

    fn star(n: usize, seed: u64) -> Polygon {
        let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut rnd = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64)
        };
        let mut ang: Vec<f64> = (0..n).map(|_| rnd() * std::f64::consts::TAU).collect();
        ang.sort_by(f64::total_cmp);
        let v = ang
            .iter()
            .map(|&a| {
                let r = 1.0 + 2.0 * rnd();
                [r * a.cos(), r * a.sin()]
            })
            .collect();
        Polygon::new(v).expect("simple star")
    }

    fn all(part: &Polygon, fast: bool) -> Vec<Grasp> {
        let mut out = Vec::new();
        let opts = SecondOrderOptions { fast_routines: fast, ..Default::default() };
        grasps(part, opts, |g| {
            out.push(g);
            Ok(())
        }, |_, _| true)
        .unwrap();
        out
    }

    fn keyset(gs: &[Grasp]) -> Vec<Vec<Feature>> {
        let mut k: Vec<Vec<Feature>> = gs.iter().map(|g| g.features.clone()).collect();
        k.sort();
        k
    }

    #[test]
    fn search_equals_every_candidate_and_witnesses_hold() {
        let mut parts: Vec<Polygon> = (0..30).map(|s| star(8 + (s as usize % 5) * 6, s)).collect();
        // a clockwise copy, a far copy, a tiny copy
        let base = star(20, 99);
        let mut cw = base.vertices().to_vec();
        cw.reverse();
        parts.push(Polygon::new(cw).unwrap());
        parts.push(Polygon::new(base.vertices().iter().map(|p| [p[0] + 1e9, p[1] - 1e9]).collect()).unwrap());
        parts.push(Polygon::new(base.vertices().iter().map(|p| [p[0] * 1e-9, p[1] * 1e-9]).collect()).unwrap());
        // integer stars (exact degeneracies: parallel edges, collinear vertices, ties)
        for s in 0..12u64 {
            let b = star(10 + (s as usize % 4) * 5, 1000 + s);
            let v: Vec<[f64; 2]> = b.vertices().iter().map(|p| [(p[0] * 4.0).round(), (p[1] * 4.0).round()]).collect();
            if let Ok(p) = Polygon::new(v) {
                parts.push(p);
            }
        }
        // a saw comb, a rectilinear comb, a triangle
        let mut saw = vec![[0.0, -1.0], [16.0, -1.0]];
        for k in 0..8 {
            let x = 16.0 - 2.0 * k as f64;
            saw.push([x, 0.0]);
            saw.push([x - 0.5, 3.0]);
        }
        saw.push([0.0, 0.0]);
        parts.push(Polygon::new(saw).unwrap());
        let mut comb = vec![[0.0, 0.0], [9.0, 0.0], [9.0, 3.0]];
        for k in 0..4 {
            let x = 9.0 - 2.0 * k as f64 - 1.0;
            comb.extend([[x, 3.0], [x, 1.0], [x - 1.0, 1.0], [x - 1.0, 3.0]]);
        }
        comb.push([0.0, 3.0]);
        let comb = Polygon::new(comb).unwrap();
        assert!(
            all(&comb, true).iter().all(|g| g.features.len() == 3),
            "axis-parallel normals admit no CSU triple or Lemma 6.5 pair"
        );
        parts.push(comb);
        parts.push(Polygon::new(vec![[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]]).unwrap());
        // a U (each arm pinched between its own walls), a T, and a cross
        parts.push(Polygon::new(vec![[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [3.0, 4.0], [3.0, 1.0], [2.0, 1.0], [2.0, 4.0], [0.0, 4.0]]).unwrap());
        parts.push(Polygon::new(vec![[0.0, 3.0], [0.0, 4.0], [5.0, 4.0], [5.0, 3.0], [3.0, 3.0], [3.0, 0.0], [2.0, 0.0], [2.0, 3.0]]).unwrap());
        parts.push(Polygon::new(vec![[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [3.0, 1.0], [3.0, 2.0], [2.0, 2.0], [2.0, 3.0], [1.0, 3.0], [1.0, 2.0], [0.0, 2.0], [0.0, 1.0], [1.0, 1.0]]).unwrap());
        let tri = Polygon::new(vec![[0.0, 0.0], [5.0, 0.1], [-3.0, 1.0]]).unwrap();
        let t = all(&tri, true);
        assert_eq!(t.len(), 1, "a triangle is held by its three edges, and only so");
        parts.push(tri);
        let mut total = 0;
        let mut types = std::collections::BTreeMap::<String, usize>::new();
        for part in &parts {
            let fast = all(part, true);
            let slow = all(part, false);
            assert_eq!(keyset(&fast), keyset(&slow));
            let c = count(part, SecondOrderOptions::default(), |_, _| true).unwrap();
            assert_eq!(c.values().sum::<u64>() as usize, fast.len());
            total += fast.len();
            let mut seen = std::collections::BTreeMap::<String, usize>::new();
            for g in &fast {
                let k = seen.entry(combination_type(&g.features)).or_default();
                *k += 1;
                if *k > 40 {
                    continue;
                }
                let v = check_grasp(part, &g.witness, None, CheckOptions::default()).unwrap();
                assert_eq!(v.second_order, Some(true), "{:?} {:?}", g.features, g.witness);
                let via = g.meet.as_ref().expect("second-order records say how they hold").via;
                // (concurrent normals or a pinch may come with the other contacts' closure)
                assert!(v.form_closure || via != Via::FormClosure, "{:?}", g.features);
                if g.features.len() == 2 && via != Via::FormClosure && g.features.iter().any(|f| matches!(f, Feature::Edge(_)))
                    || g.features.iter().all(|f| matches!(f, Feature::Edge(_)))
                {
                    assert!(!v.form_closure, "{:?}", g.features);
                }
            }
            for (k, c) in &seen {
                *types.entry(k.clone()).or_default() += c;
            }
        }
        eprintln!("second-order total {total} {types:?}");
        assert!(total > 100);
    }
}
