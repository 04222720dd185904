//! Four-edge form-closure grasps of a polygon without antiparallel edges, from the
//! triples of edges: O(n^3) triple tests, then work proportional to the output.
//!
//! With no two edge normals antiparallel, the circuits among four edge normals are
//! positively spanning triples, and by the criterion of [`super::combination`] four
//! edges `Q` admit form closure iff some triple `T- of Q` has `L < 0` and some `T+ of Q`
//! has `H > 0` (the fourth normal is then always covered: minus it lies in the closed cone
//! of two normals of a spanning triple). So every grasp is either a *balanced* triple
//! (`L < 0 < H`) with any fourth edge, or `{a, b, c, d}` with `{a, b, c}` negative and
//! `{a, b, d}` positive: the product `N(a, b) x P(a, b)` of the third edges that make
//! the pair `(a, b)` a negative or a positive triple. Each grasp is produced a bounded
//! number of times and kept once, from its canonical generator (the smallest balanced
//! triple, else the smallest negative and smallest positive triples). Two fingers on one
//! edge `{a, a, b, c}` admit form closure iff `{a, b, c}` is balanced.

use super::combination::{NormalTable, TripleInfo};
use super::form_polygon::FormGrasp;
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
        // Only a < b < c is stored: info[(a*n + b)*n + c].
        let rows: Vec<Vec<u8>> = (0..n)
            .into_par_iter()
            .map(|a| {
                let mut row = vec![0u8; n * n];
                if !allowed[a] {
                    return row;
                }
                for b in (a + 1..n).filter(|&b| allowed[b]) {
                    for c in (b + 1..n).filter(|&c| allowed[c]) {
                        let t = table.edge_triple(a, b, c);
                        row[b * n + c] = t.circuit as u8 | (t.neg as u8) << 1 | (t.pos as u8) << 2;
                    }
                }
                row
            })
            .collect();
        Some(EdgeTriples { n, info: rows.concat(), allowed: allowed.to_vec() })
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
    emit: &mut dyn FnMut(FormGrasp) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let n = tri.n;
    let ok = &tri.allowed;
    let mut out = |f: [Feature; 4]| -> std::io::Result<()> {
        debug_assert!(table.admits(&f), "{f:?}");
        let witness = if witnesses { table.witness(&f) } else { Vec::new() };
        emit(FormGrasp { features: f.to_vec(), redundant: false, witness, meet: None, region: None })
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

/// Counts of four-edge grasps: `(distinct edges, one edge doubled)`.
pub fn count_four_edges(tri: &EdgeTriples, table: &NormalTable<'_>) -> (u64, u64) {
    let (mut distinct, mut doubled) = (0u64, 0u64);
    let _ = enumerate_four_edges(tri, table, false, &mut |g| {
        if g.features.windows(2).any(|w| w[0] == w[1]) {
            doubled += 1;
        } else {
            distinct += 1;
        }
        Ok(())
    });
    (distinct, doubled)
}
