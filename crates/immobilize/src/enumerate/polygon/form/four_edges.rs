//! Four-edge form-closure grasps of a polygon without antiparallel edges, from the
//! triples of edges: O(n^3) triple tests, then work proportional to the output.
//!
//! With no two edge normals antiparallel, the circuits among four edge normals are
//! positively spanning triples, and by the criterion of [`crate::enumerate::polygon::combination`] four
//! edges `Q` admit form closure iff some triple `T- of Q` has `L < 0` and some `T+ of Q`
//! has `H > 0` (the fourth normal is then always covered: minus it lies in the closed cone
//! of two normals of a spanning triple). So every grasp is either a *balanced* triple
//! (`L < 0 < H`) with any fourth edge, or `{a, b, c, d}` with `{a, b, c}` negative and
//! `{a, b, d}` positive: the product `N(a, b) x P(a, b)` of the third edges that make
//! the pair `(a, b)` a negative or a positive triple. Each grasp is produced a bounded
//! number of times and kept once, from its canonical generator (the smallest balanced
//! triple, else the smallest negative and smallest positive triples). Two fingers on one
//! edge `{a, a, b, c}` admit form closure iff `{a, b, c}` is balanced.

use crate::enumerate::polygon::combination::{NormalTable, TripleInfo};
use crate::grasp::Grasp;
use crate::part::Feature;

/// The triple table; `None` when the part has antiparallel edges (the pair circuits
/// need the general path) or is too large for a dense table.
pub struct EdgeTriples {
    n: usize,
    info: Vec<u8>,
    /// The edges that may carry fingers.
    allowed: Vec<bool>,
}

const MAX_DENSE: usize = 640;

impl EdgeTriples {
    /// No antiparallel edges, and small enough for the dense table.
    pub fn applicable(table: &NormalTable<'_>, n: usize) -> bool {
        n <= MAX_DENSE && !(0..n).any(|a| (a + 1..n).any(|b| table.antiparallel_edges(a, b)))
    }

    pub fn new(table: &NormalTable<'_>, n: usize, allowed: &[bool]) -> Option<EdgeTriples> {
        if !Self::applicable(table, n) {
            return None;
        }
        use rayon::prelude::*;
        // Only a < b < c is stored: info[(a*n + b)*n + c]. Rows are filled in place (no
        // second copy of the n^3 bytes).
        let mut info = vec![0u8; n * n * n];
        info.par_chunks_mut((n * n).max(1)).enumerate().for_each(|(a, row)| {
            if !allowed[a] {
                return;
            }
            for b in (a + 1..n).filter(|&b| allowed[b]) {
                for c in (b + 1..n).filter(|&c| allowed[c]) {
                    let t = table.edge_triple(a, b, c);
                    row[b * n + c] = t.circuit as u8 | (t.neg as u8) << 1 | (t.pos as u8) << 2;
                }
            }
        });
        Some(EdgeTriples { n, info, allowed: allowed.to_vec() })
    }

    fn get(&self, mut t: [usize; 3]) -> TripleInfo {
        t.sort_unstable();
        let x = self.info[(t[0] * self.n + t[1]) * self.n + t[2]];
        TripleInfo { circuit: x & 1 != 0, neg: x & 2 != 0, pos: x & 4 != 0 }
    }

    /// Balanced: a negative and a positive circuit at once.
    fn balanced(&self, t: [usize; 3]) -> bool {
        let i = self.get(t);
        i.neg && i.pos
    }

    /// The canonical generator of a four-edge grasp `q` (sorted): `Err(T)` for the
    /// smallest balanced triple T, else `Ok((T-, T+))`.
    fn canonical(&self, q: [usize; 4]) -> Result<([usize; 3], [usize; 3]), [usize; 3]> {
        // Triples of q in lexicographic order: drop the last element first.
        let triples = [[q[0], q[1], q[2]], [q[0], q[1], q[3]], [q[0], q[2], q[3]], [q[1], q[2], q[3]]];
        if let Some(t) = triples.iter().find(|t| self.balanced(**t)) {
            return Err(*t);
        }
        let neg = triples.iter().find(|t| self.get(**t).neg).expect("a grasp has a negative triple");
        let pos = triples.iter().find(|t| self.get(**t).pos).expect("a grasp has a positive triple");
        Ok((*neg, *pos))
    }
}

fn sorted4(mut q: [usize; 4]) -> [usize; 4] {
    q.sort_unstable();
    q
}

/// Calls `emit` on every four-edge grasp (distinct edges, and two fingers on one edge).
pub fn enumerate_four_edges(
    tri: &EdgeTriples,
    table: &NormalTable<'_>,
    witnesses: bool,
    emit: &mut dyn FnMut(Grasp) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let n = tri.n;
    let ok = &tri.allowed;
    let mut out = |f: [Feature; 4]| -> std::io::Result<()> {
        debug_assert!(table.admits(&f), "{f:?}");
        let witness = if witnesses { table.witness(&f) } else { Vec::new() };
        emit(Grasp { features: f.to_vec(), redundant: false, witness, meet: None, region: None, quality: f64::NAN })
    };
    // Per pair (a, b): third edges making a negative / positive triple.
    for a in (0..n).filter(|&a| ok[a]) {
        for b in (a + 1..n).filter(|&b| ok[b]) {
            let mut negs = Vec::new();
            let mut poss = Vec::new();
            for c in 0..n {
                if c == a || c == b || !ok[c] {
                    continue;
                }
                let i = tri.get([a, b, c]);
                if i.neg {
                    negs.push(c);
                }
                if i.pos {
                    poss.push(c);
                }
            }
            for &c in &negs {
                for &d in &poss {
                    if c == d {
                        continue;
                    }
                    let q = sorted4([a, b, c, d]);
                    let (tm, tp) = match tri.canonical(q) {
                        Ok(x) => x,
                        Err(_) => continue,
                    };
                    let mut gen_m = [a, b, c];
                    let mut gen_p = [a, b, d];
                    gen_m.sort_unstable();
                    gen_p.sort_unstable();
                    if gen_m == tm && gen_p == tp {
                        out(q.map(Feature::Edge))?;
                    }
                }
            }
        }
    }
    // Balanced triples: with any fourth edge, and with one of their edges doubled.
    for a in (0..n).filter(|&a| ok[a]) {
        for b in (a + 1..n).filter(|&b| ok[b]) {
            for c in (b + 1..n).filter(|&c| ok[c]) {
                if !tri.balanced([a, b, c]) {
                    continue;
                }
                for x in 0..n {
                    if x == a || x == b || x == c || !ok[x] {
                        continue;
                    }
                    let q = sorted4([a, b, c, x]);
                    if tri.canonical(q) == Err([a, b, c]) {
                        out(q.map(Feature::Edge))?;
                    }
                }
                for d in [a, b, c] {
                    let mut f = [Feature::Edge(a), Feature::Edge(b), Feature::Edge(c), Feature::Edge(d)];
                    f.sort();
                    out(f)?;
                }
            }
        }
    }
    Ok(())
}

/// Per pair `(a, b)`: how many third edges `x` make `{a, b, x}` a circuit, by label:
/// `[balanced, negative only, positive only, neither]`.
fn pair_classes(tri: &EdgeTriples, a: usize, b: usize, mut each: impl FnMut(usize, usize)) -> [u64; 4] {
    let mut c = [0u64; 4];
    for x in 0..tri.n {
        if x == a || x == b || !tri.allowed[x] {
            continue;
        }
        let i = tri.get([a, b, x]);
        if !i.circuit {
            continue;
        }
        let k = match (i.neg, i.pos) {
            (true, true) => 0,
            (true, false) => 1,
            (false, true) => 2,
            (false, false) => 3,
        };
        c[k] += 1;
        each(x, k);
    }
    c
}

/// Grasps `{a, b, x, y}` whose two circuits are `{a, b, x}` and `{a, b, y}`, from the
/// pair's class counts: a balanced circuit with any other, or a negative-only with a
/// positive-only one.
fn pair_grasps([bal, neg, pos, none]: [u64; 4]) -> u64 {
    bal * bal.saturating_sub(1) / 2 + bal * (neg + pos + none) + neg * pos
}

/// How many of those grasps a third edge of label `k` is in.
fn partners([bal, neg, pos, none]: [u64; 4], k: usize) -> u64 {
    match k {
        0 => bal - 1 + neg + pos + none,
        1 => bal + pos,
        2 => bal + neg,
        _ => bal,
    }
}

/// Counts of four-edge grasps: `(distinct edges, one edge doubled)`, without visiting
/// them.
///
/// Four normals that positively span the plane, no two antiparallel, contain exactly two
/// circuits, and those share two edges (the origin lies in exactly one of the two
/// triangles on each diagonal of the quadrilateral of directions; a repeated direction
/// gives the two triangles with either copy). So every grasp `{a, b, x, y}` is counted
/// once, at the pair `{a, b}` its circuits share, by [`pair_grasps`]: O(n^3) table reads
/// however many grasps there are. One edge doubled: three grasps per balanced triple.
pub fn count_four_edges(tri: &EdgeTriples, _table: &NormalTable<'_>) -> (u64, u64) {
    use rayon::prelude::*;
    let n = tri.n;
    let ok = &tri.allowed;
    (0..n)
        .into_par_iter()
        .filter(|&a| ok[a])
        .map(|a| {
            let (mut distinct, mut balanced) = (0u64, 0u64);
            for b in (a + 1..n).filter(|&b| ok[b]) {
                let c = pair_classes(tri, a, b, |x, k| balanced += (k == 0 && x > b) as u64);
                distinct += pair_grasps(c);
            }
            (distinct, 3 * balanced)
        })
        .reduce(|| (0, 0), |x, y| (x.0 + y.0, x.1 + y.1))
}

/// Per edge: `(distinct-edge grasps using it, one-edge-doubled grasps using it)`, from
/// the same pair counts as [`count_four_edges`].
pub fn per_edge_four_edges(tri: &EdgeTriples) -> (Vec<u64>, Vec<u64>) {
    let n = tri.n;
    let ok = &tri.allowed;
    let (mut distinct, mut doubled) = (vec![0u64; n], vec![0u64; n]);
    let mut members: Vec<(usize, usize)> = Vec::with_capacity(n);
    for a in (0..n).filter(|&a| ok[a]) {
        for b in (a + 1..n).filter(|&b| ok[b]) {
            members.clear();
            let c = pair_classes(tri, a, b, |x, k| members.push((x, k)));
            let g = pair_grasps(c);
            distinct[a] += g;
            distinct[b] += g;
            for &(x, k) in &members {
                distinct[x] += partners(c, k);
                if k == 0 && x > b {
                    // A balanced triple: its three doubled grasps use each of its edges.
                    for e in [a, b, x] {
                        doubled[e] += 3;
                    }
                }
            }
        }
    }
    (distinct, doubled)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::Polygon;

    fn random_part(seed: u64, n: usize) -> Polygon {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        loop {
            let mut ang: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
            ang.sort_by(f64::total_cmp);
            let v: Vec<[f64; 2]> = ang
                .iter()
                .map(|&a| {
                    let r = if seed % 3 == 0 { 1.0 } else { rng.gen_range(1.0..3.0) };
                    [r * a.cos(), r * a.sin()]
                })
                .collect();
            if let Ok(p) = Polygon::new(v) {
                return p;
            }
        }
    }

    /// Counts and per-edge counts from the pairs equal the tallies of the listing, on
    /// stars and convex polygons, every edge allowed and only the longer ones.
    #[test]
    fn pair_counts_equal_the_listing() {
        let mut tried = 0;
        for seed in 0..40u64 {
            let p = random_part(seed, 8 + (seed as usize % 13));
            let table = NormalTable::new(&p);
            for min_len in [0.0, 0.4] {
                let allowed: Vec<bool> = (0..p.len()).map(|e| p.working_edge_length(e) >= min_len).collect();
                let Some(tri) = EdgeTriples::new(&table, p.len(), &allowed) else { continue };
                tried += 1;
                let (mut d, mut dd) = (0u64, 0u64);
                let (mut per_d, mut per_dd) = (vec![0u64; p.len()], vec![0u64; p.len()]);
                enumerate_four_edges(&tri, &table, false, &mut |g| {
                    let doubled = g.features.windows(2).any(|w| w[0] == w[1]);
                    let mut fs = g.features.clone();
                    fs.dedup();
                    for f in fs {
                        let Feature::Edge(e) = f else { unreachable!() };
                        if doubled {
                            per_dd[e] += 1;
                        } else {
                            per_d[e] += 1;
                        }
                    }
                    if doubled {
                        dd += 1;
                    } else {
                        d += 1;
                    }
                    Ok(())
                })
                .unwrap();
                assert_eq!(count_four_edges(&tri, &table), (d, dd), "seed {seed}, min {min_len}");
                assert_eq!(per_edge_four_edges(&tri), (per_d, per_dd), "seed {seed}, min {min_len}");
            }
        }
        assert!(tried > 40, "{tried}");
    }
}
