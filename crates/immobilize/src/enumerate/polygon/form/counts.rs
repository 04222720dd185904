//! Counts of the form-closure combinations of a polygon, per combination type and per
//! feature, without witnesses or records: four-edge grasps from class sizes (rectilinear
//! parts) or the pairs of the edge triples, everything else from the walks' counters.

use std::collections::BTreeMap;

use crate::enumerate::polygon::combination::NormalTable;
use crate::grasp::combination_type;
use crate::part::{Feature, Polygon};
use super::four_edges::{count_four_edges, per_edge_four_edges, EdgeTriples};
use super::rectilinear::{count_rectilinear_four_edges, per_edge_rectilinear_four_edges, RectClasses};
use super::driver::{allowed_edges, run, FormOptions, FourEdges};

/// [`count`] without progress reports (tests).
#[cfg(test)]
pub(crate) fn count_all(part: &Polygon, opts: FormOptions) -> BTreeMap<String, u64> {
    count(part, opts, |_, _| true).expect("never interrupted")
}

/// Counts per combination type (see [`combination_type`]), without witnesses; four-edge
/// grasps of rectilinear polygons are counted from class sizes, not enumerated.
/// `progress(done, total)` is called between chunks; `progress` returning false stops
/// the run with an `Interrupted` error.
pub(crate) fn count(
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
pub(crate) fn feature_counts(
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
