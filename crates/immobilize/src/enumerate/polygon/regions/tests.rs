//! Independent regions: the box test against every corner, the most robust regions, the
//! margin of a placement, patch tuples against every patch tuple, the ranking's bounds.

use crate::closure::positive_span::spans;
use crate::closure::region::{placement_margin, region_holds};
use crate::enumerate::polygon::combination::region::best_region;
use crate::enumerate::polygon::form::{self, FormOptions};
use crate::grasp::{Grasp, Interval};
use crate::part::{Feature, Finger, Polygon};
use crate::query::Rank;
use crate::wrench::WrenchSet;
use super::*;
use super::patches::{patch_grid, patch_tuples};
use super::rank::better;

struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
}

fn star(n: usize, seed: u64, round: bool) -> Polygon {
    let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut ang: Vec<f64> = (0..n).map(|_| r.f() * std::f64::consts::TAU).collect();
    ang.sort_by(f64::total_cmp);
    let v: Vec<[f64; 2]> = ang
        .iter()
        .map(|&a| {
            let rr = 1.0 + 2.0 * r.f();
            let p = [rr * a.cos(), rr * a.sin()];
            if round {
                [(p[0] * 4.0).round(), (p[1] * 4.0).round()]
            } else {
                p
            }
        })
        .collect();
    Polygon::new(v).unwrap_or_else(|_| star(n, seed + 1000, round))
}

fn parts() -> Vec<Polygon> {
    let mut out: Vec<Polygon> = (0..10).map(|s| star(6 + (s as usize % 4), s, false)).collect();
    out.extend((0..6).map(|s| star(7 + (s as usize % 3), 50 + s, true)));
    let l = vec![[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [1.0, 1.0], [1.0, 3.0], [0.0, 3.0]];
    let mut lcw = l.clone();
    lcw.reverse();
    out.push(Polygon::new(l).unwrap());
    out.push(Polygon::new(lcw).unwrap());
    out.push(Polygon::new(vec![[0.0, 0.0], [5.0, 0.1], [-3.0, 1.0]]).unwrap());
    out.push(Polygon::new(vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0]]).unwrap());
    out
}

fn minimal(part: &Polygon) -> Vec<Vec<Feature>> {
    let mut out = Vec::new();
    let opts = FormOptions { witnesses: false, ..Default::default() };
    form::grasps(part, opts, |g| {
        out.push(g.features);
        Ok(())
    }, |_, _| true)
    .unwrap();
    out
}

fn placement_holds(part: &Polygon, features: &[Feature], ts: &[Option<f64>]) -> bool {
    let fingers: Vec<Finger> = features
        .iter()
        .zip(ts)
        .map(|(f, t)| match *f {
            Feature::Edge(e) => Finger::edge(e, t.unwrap()),
            Feature::Vertex(v) => Finger::vertex(v),
        })
        .collect();
    spans(&WrenchSet::new(part, &fingers, None))
}

/// Every corner of the box, by the general exact positive-span test.
fn corners_hold(part: &Polygon, features: &[Feature], iv: &[Option<Interval>]) -> bool {
    let edges: Vec<usize> = (0..features.len()).filter(|&i| iv[i].is_some()).collect();
    (0..1u32 << edges.len()).all(|mask| {
        let mut ts: Vec<Option<f64>> = vec![None; features.len()];
        for (b, &i) in edges.iter().enumerate() {
            let (lo, hi) = iv[i].unwrap();
            ts[i] = Some(if mask >> b & 1 == 1 { hi } else { lo });
        }
        placement_holds(part, features, &ts)
    })
}

#[test]
fn box_test_equals_every_corner() {
    let mut r = Rng(7);
    let (mut yes, mut no) = (0, 0);
    for part in parts() {
        for fs in minimal(&part) {
            for _ in 0..6 {
                let w = [0.5, 0.1, 0.01, 0.0][(r.f() * 4.0) as usize];
                let iv: Vec<Option<Interval>> = fs
                    .iter()
                    .map(|f| match f {
                        Feature::Edge(_) => {
                            let a = 0.001 + r.f() * (0.998 - w);
                            Some((a, a + w * r.f()))
                        }
                        Feature::Vertex(_) => None,
                    })
                    .collect();
                let h = region_holds(&part, &fs, &iv);
                assert_eq!(h, corners_hold(&part, &fs, &iv), "{fs:?} {iv:?}");
                if h {
                    yes += 1;
                } else {
                    no += 1;
                }
            }
        }
    }
    assert!(yes > 50 && no > 50, "{yes} {no}");
}

#[test]
fn best_regions_hold_and_are_robust_around_their_centre() {
    let mut n = 0;
    for part in parts() {
        for fs in minimal(&part) {
            let r = best_region(&part, &fs, 0.0).expect("an admitted combination has a region");
            assert!(r.margin > 0.0, "{fs:?}");
            assert!(region_holds(&part, &fs, &r.intervals));
            assert!(corners_hold(&part, &fs, &r.intervals));
            for (f, iv) in fs.iter().zip(&r.intervals) {
                if let (Feature::Edge(e), Some((a, b))) = (f, iv) {
                    assert!(*a > 0.0 && *b < 1.0 && a <= b);
                    assert!(0.5 * (b - a) * part.working_edge_length(*e) >= r.margin * (1.0 - 1e-12));
                }
            }
            // The recommended placement (a short decimal within a quarter of each
            // half-width of the middle) keeps 3/4 of the margin.
            let c = r.centre(&fs);
            let pm = placement_margin(&part, &c);
            if fs.iter().any(|f| matches!(f, Feature::Edge(_))) {
                assert!(pm >= 0.75 * r.margin * (1.0 - 1e-6), "{fs:?} {pm} {}", r.margin);
            }
            n += 1;
        }
    }
    assert!(n > 200, "{n}");
}

#[test]
fn placement_margin_is_the_radius() {
    // Boxes of half-width just below the radius hold; just above, they fail (unless
    // the edge's end caps the radius).
    let mut r = Rng(3);
    let mut tight = 0;
    for part in parts() {
        for fs in minimal(&part) {
            if !fs.iter().any(|f| matches!(f, Feature::Edge(_))) {
                continue;
            }
            let reg = best_region(&part, &fs, 0.0).unwrap();
            // a random placement inside the region
            let fingers: Vec<Finger> = fs
                .iter()
                .zip(&reg.intervals)
                .map(|(f, iv)| match (*f, iv) {
                    (Feature::Edge(e), Some((a, b))) => Finger::edge(e, a + (b - a) * r.f()),
                    (Feature::Vertex(v), _) => Finger::vertex(v),
                    _ => unreachable!(),
                })
                .collect();
            let m = placement_margin(&part, &fingers);
            let boxed = |d: f64| -> Option<Vec<Option<Interval>>> {
                fingers
                    .iter()
                    .map(|f| match f {
                        Finger::Edge { edge, t } => {
                            let h = d / part.working_edge_length(*edge);
                            let (a, b) = (t.value() - h, t.value() + h);
                            if a > 0.0 && b < 1.0 {
                                Some(Some((a, b)))
                            } else {
                                None
                            }
                        }
                        Finger::Vertex { .. } => Some(None),
                    })
                    .collect()
            };
            let below = boxed(m * (1.0 - 1e-7)).expect("the radius stays inside the edges");
            assert!(region_holds(&part, &fs, &below), "{fs:?} {m}");
            if let Some(above) = boxed(m * (1.0 + 1e-5)) {
                assert!(!region_holds(&part, &fs, &above), "{fs:?} {m}");
                tight += 1;
            }
        }
    }
    assert!(tight > 100, "{tight}");
}

#[test]
fn patch_search_equals_every_patch_tuple() {
    let mut total = 0u64;
    for (pi, part) in parts().into_iter().enumerate() {
        let diam = part.working_diameter();
        for eps in [diam / 5.0, diam / 9.0] {
            let grids: Vec<Vec<f64>> = (0..part.len()).map(|e| patch_grid(&part, e, eps)).collect();
            for fs in minimal(&part) {
                if !fs.iter().any(|f| matches!(f, Feature::Edge(_))) {
                    continue;
                }
                let mut got: Vec<Vec<u32>> = Vec::new();
                let n = patch_tuples(&part, &fs, &grids, &mut |p| {
                    got.push(p.to_vec());
                    Ok(())
                }, false, &Default::default())
                .unwrap();
                assert_eq!(n as usize, got.len());
                let c = patch_tuples(&part, &fs, &grids, &mut |_| Ok(()), true, &Default::default()).unwrap();
                assert_eq!(c, n);
                // brute force over every tuple
                let mut want: Vec<Vec<u32>> = Vec::new();
                let edges: Vec<usize> = (0..fs.len()).filter(|&i| matches!(fs[i], Feature::Edge(_))).collect();
                let sizes: Vec<usize> = edges
                    .iter()
                    .map(|&i| match fs[i] {
                        Feature::Edge(e) => grids[e].len().saturating_sub(1),
                        _ => 0,
                    })
                    .collect();
                let mut idx = vec![0usize; edges.len()];
                if sizes.iter().all(|&s| s > 0) {
                    'all: loop {
                        let ok_order = (1..edges.len()).all(|b| fs[edges[b]] != fs[edges[b - 1]] || idx[b] >= idx[b - 1]);
                        if ok_order {
                            let mut iv: Vec<Option<Interval>> = vec![None; fs.len()];
                            let mut p = vec![u32::MAX; fs.len()];
                            for (b, &i) in edges.iter().enumerate() {
                                let Feature::Edge(e) = fs[i] else { unreachable!() };
                                iv[i] = Some((grids[e][idx[b]], grids[e][idx[b] + 1]));
                                p[i] = idx[b] as u32;
                            }
                            if corners_hold(&part, &fs, &iv) {
                                want.push(p);
                            }
                        }
                        for b in (0..edges.len()).rev() {
                            idx[b] += 1;
                            if idx[b] < sizes[b] {
                                continue 'all;
                            }
                            idx[b] = 0;
                        }
                        break;
                    }
                }
                got.sort();
                want.sort();
                assert_eq!(got, want, "part {pi} eps {eps} {fs:?}");
                total += n;
            }
        }
    }
    assert!(total > 500, "{total}");
}
#[test]
fn top_k_equals_the_best_of_the_full_ranking() {
    let mut ps = parts();
    // big enough for several batches, so that the bounds cut
    ps.push(star(28, 11, false));
    ps.push(star(24, 12, true));
    let mut cut = 0;
    for part in ps {
        let all = minimal(&part);
        let mut want: Vec<(f64, Vec<Feature>)> =
            all.iter().map(|f| (best_region(&part, f, 0.0).unwrap().margin, f.clone())).collect();
        want.sort_by(|a, b| better((a.0, &a.1), (b.0, &b.1)));
        let run = |rank: Rank| rank::ranked(&part, FormOptions::default(), rank, |_, _| true).unwrap();
        let full = run(Rank::default());
        let feats = |v: &[Grasp]| v.iter().map(|g| g.features.clone()).collect::<Vec<_>>();
        assert_eq!(feats(&full), want.iter().map(|w| w.1.clone()).collect::<Vec<_>>());
        for g in &full {
            let r = g.region.as_ref().unwrap();
            assert!(placement_holds(&part, &g.features, &g.witness.iter().map(|f| match f {
                Finger::Edge { t, .. } => Some(t.value()),
                Finger::Vertex { .. } => None,
            }).collect::<Vec<_>>()));
            assert!(region_holds(&part, &g.features, &r.intervals));
        }
        for k in [1usize, 3, 10, 100] {
            let top = run(Rank { top: Some(k), min_margin: 0.0 });
            assert_eq!(feats(&top), feats(&full[..k.min(full.len())]), "top {k}");
            assert_eq!(
                top.iter().map(|g| g.region.as_ref().unwrap().margin).collect::<Vec<_>>(),
                full[..k.min(full.len())].iter().map(|g| g.region.as_ref().unwrap().margin).collect::<Vec<_>>()
            );
        }
        if !want.is_empty() {
            let m = want[want.len() / 3].0;
            let mm = run(Rank { top: None, min_margin: m });
            let expect: Vec<Vec<Feature>> = want.iter().filter(|w| w.0 >= m).map(|w| w.1.clone()).collect();
            assert_eq!(feats(&mm), expect);
            let both = run(Rank { top: Some(5), min_margin: m });
            assert_eq!(feats(&both), expect[..expect.len().min(5)].to_vec());
            if all.len() > 8192 {
                cut += 1;
            }
        }
    }
    assert!(cut >= 1, "a part large enough for the bounds to cut");
}
#[test]
fn masked_enumeration_is_the_filtered_enumeration() {
    let mut ps = parts();
    ps.push(star(28, 11, false));
    ps.push(star(24, 12, true));
    let mut comb = vec![[0.0, 0.0], [9.0, 0.0], [9.0, 3.0]];
    for k in 0..4 {
        let x = 9.0 - 2.0 * k as f64 - 1.0;
        comb.extend([[x, 3.0], [x, 1.0], [x - 1.0, 1.0], [x - 1.0, 3.0]]);
    }
    comb.push([0.0, 3.0]);
    ps.push(Polygon::new(comb).unwrap());
    let mut cut = 0;
    for part in ps {
        let all = minimal(&part);
        let mut lens: Vec<f64> = (0..part.len()).map(|e| part.working_edge_length(e)).collect();
        lens.sort_by(f64::total_cmp);
        for q in [0.25, 0.5, 0.8] {
            let l = lens[(q * lens.len() as f64) as usize];
            for fast in [true, false] {
                let opts = FormOptions { witnesses: false, min_edge_length: l, fast_routines: fast, ..Default::default() };
                let mut got = Vec::new();
                form::grasps(&part, opts, |g| {
                    got.push(g.features);
                    Ok(())
                }, |_, _| true)
                .unwrap();
                let mut want: Vec<Vec<Feature>> = all
                    .iter()
                    .filter(|fs| fs.iter().all(|f| match f {
                        Feature::Edge(e) => part.working_edge_length(*e) >= l,
                        Feature::Vertex(_) => true,
                    }))
                    .cloned()
                    .collect();
                got.sort();
                want.sort();
                assert_eq!(got, want, "min length {l} fast {fast}");
                let c = form::count_all(&part, opts);
                assert_eq!(c.values().sum::<u64>() as usize, want.len());
                if want.len() < all.len() {
                    cut += 1;
                }
            }
        }
    }
    assert!(cut > 20, "{cut}");
}
