//! Uniform samples of the form-closure combinations of a polygon, with witnesses.

use rayon::prelude::*;

use crate::enumerate::polygon::combination::NormalTable;
use crate::enumerate::sample::sample_ranks;
use crate::grasp::Grasp;
use crate::part::Polygon;
use super::rectilinear::{RectClasses, RectProducts};
use super::counts::count;
use super::driver::{allowed_edges, run, FormOptions, FourEdges};

/// `k` of the reported combinations (all of them when there are at most `k`), chosen
/// uniformly at random among all sets of `k` (deterministic per `seed`), in output order
/// and with witnesses. The combinations are ranked in the order of
/// [`super::grasps`]; ranks among the four-edge grasps of a rectilinear part
/// are read off the sorted-list products directly, every other rank is found by the
/// enumeration without witnesses.
pub(crate) fn sample(
    part: &Polygon,
    opts: FormOptions,
    k: u64,
    seed: u64,
    mut progress: impl FnMut(u64, u64) -> bool,
) -> std::io::Result<Vec<Grasp>> {
    let witnesses = opts.witnesses;
    let counts = count(part, opts, &mut progress)?;
    let total: u64 = counts.values().sum();
    let ranks = sample_ranks(total, k, seed);
    let rect = if opts.max_fingers >= 4 && opts.fast_routines {
        RectClasses::new(part, &allowed_edges(part, opts.min_edge_length)).map(|c| RectProducts::new(&c))
    } else {
        None
    };
    let products = rect.as_ref().map_or(0, |r| r.len());
    let mut out: Vec<Grasp> = Vec::with_capacity(ranks.len());
    // Ranks in increasing order; `next` indexes the first rank not yet reached.
    let mut next = 0usize;
    let mut pos = 0u64;
    let mut shifted = false;
    // The products sit first among the four-finger combinations: read their ranks.
    let skip_products = |pos: &mut u64, next: &mut usize, out: &mut Vec<Grasp>| {
        while *next < ranks.len() && ranks[*next] < *pos + products {
            let f = rect.as_ref().expect("products").get(ranks[*next] - *pos);
            out.push(Grasp::combination(f.to_vec(), false));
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
