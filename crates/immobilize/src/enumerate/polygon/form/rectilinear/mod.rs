//! Form-closure combinations of a rectilinear polygon from coordinate comparisons:
//! four-edge grasps as Cartesian products of sorted lists (thesis section 3.3.1), a
//! concave vertex with two edges as products too (3.3.2, [`vertex_edges::RectVertexEdges`]), pairs of
//! concave vertices (3.3.3, [`vertex_edges::rectilinear_vertex_pairs`]), two vertices with an edge
//! (3.3.4, [`vertex_pairs::RectVertexPairEdges`]) and three vertices ([`vertex_triples::RectVertexTriples`]) as slot
//! ranges of merge-sort trees, and the decision of any combination ([`RectModel`]).
//!
//! A rectilinear polygon has four normal directions: E (+x), W (-x), N (+y), S (-y).
//! Four edge fingers can only positively span the plane with one edge of each class,
//! and then the only circuits of the normals are the antiparallel pairs EW and NS. By the
//! circuit criterion of [`crate::enumerate::polygon::combination`] (some circuit with `L < 0`, some with
//! `H > 0`), with unit forces (moment arm `-y` for E, `y` for W, `x` for N, `-x` for S):
//!
//! - `a(e, w)`: `y0(w) < y1(e)` (EW has `L < 0`), `b(e, w)`: `y0(e) < y1(w)` (`H > 0`);
//! - `c(n, s)`: `x0(n) < x1(s)`, `d(n, s)`: `x0(s) < x1(n)`;
//! - `(e, w, n, s)` admits form closure iff `(a or c) and (b or d)` (Lemma 3.6).
//!
//! `a` and `b` never fail together, so EW pairs fall in three classes: overlapping y
//! ranges (`a and b`), w entirely below e (`a`, not `b`) and e entirely below w; NS pairs
//! likewise. The grasps are the products `T11 x all NS`, `T10 x (U11 + U01)` and
//! `T01 x (U11 + U10)`: counted from class sizes in O(n log n) (binary searches in sorted
//! endpoint lists), and enumerated in time proportional to the output. Every comparison
//! is between input coordinates: exact.
//!
//! The cut of the four-finger walks and their last-feature counts are [`cut`].

use crate::enumerate::polygon::combination::NormalTable;
use crate::enumerate::polygon::combination::rectilinear::{edge_class, Span};
use crate::grasp::Grasp;
use crate::part::{Feature, Polygon};
use crate::search::range_tree::RangeTree;

pub use crate::enumerate::polygon::combination::rectilinear::RectModel;

pub mod cut;
#[cfg(test)]
pub(crate) mod tests;
pub mod vertex_edges;
pub mod vertex_pairs;
pub mod vertex_triples;

/// The four classes, or `None` when the polygon is not rectilinear.
pub struct RectClasses {
    e: Vec<Span>,
    w: Vec<Span>,
    n: Vec<Span>,
    s: Vec<Span>,
}

impl RectClasses {
    /// The classes of the `allowed` edges.
    pub fn new(part: &Polygon, allowed: &[bool]) -> Option<RectClasses> {
        if !part.is_rectilinear() {
            return None;
        }
        let mut c = RectClasses { e: vec![], w: vec![], n: vec![], s: vec![] };
        for i in 0..part.len() {
            if !allowed[i] {
                continue;
            }
            let (class, span) = edge_class(part, i);
            [&mut c.e, &mut c.w, &mut c.n, &mut c.s][class as usize].push(span);
        }
        Some(c)
    }
}

impl RectClasses {
    /// Per class (E, W, N, S): its edges in the order of their lower ends, with the
    /// merge-sort tree of their upper ends.
    fn trees(&self) -> [RangeTree; 4] {
        [&self.e, &self.w, &self.n, &self.s].map(|s| RangeTree::new(s.iter().map(|x| (x.lo, x.hi, x.edge)).collect()))
    }
}

/// `#{(p, q) : q.hi <= p.lo}` for all p in `ps`, q in `qs` ("q entirely below p").
fn count_below(ps: &[Span], qs: &[Span]) -> u64 {
    let mut his: Vec<f64> = qs.iter().map(|q| q.hi).collect();
    his.sort_by(f64::total_cmp);
    ps.iter().map(|p| his.partition_point(|&h| h <= p.lo) as u64).sum()
}

/// Class sizes `(both, p-above-q, p-below-q)` of the pairs `ps x qs`.
fn classes(ps: &[Span], qs: &[Span]) -> (u64, u64, u64) {
    let total = ps.len() as u64 * qs.len() as u64;
    let above = count_below(ps, qs); // q below p
    let below = count_below(qs, ps); // p below q
    (total - above - below, above, below)
}

/// Number of four-edge form-closure grasps.
pub fn count_rectilinear_four_edges(c: &RectClasses) -> u64 {
    // EW: a = y0(w) < y1(e), b = y0(e) < y1(w). "w below e" is a and not b (T10).
    let (t11, t10, t01) = classes(&c.e, &c.w);
    // NS: c = x0(n) < x1(s), d = x0(s) < x1(n). "s left of n" (x1(s) <= x0(n)) is not c:
    // with p = n, q = s, "q below p" is U01 (d, not c); "p below q" is U10.
    let (u11, u01, u10) = classes(&c.n, &c.s);
    let all_ns = u11 + u10 + u01;
    t11 * all_ns + t10 * (u11 + u01) + t01 * (u11 + u10)
}

/// Per `p` of `ps`: `(both, q below p, p below q)` over the `q` of `qs`.
fn per_edge_classes(ps: &[Span], qs: &[Span]) -> Vec<(u64, u64, u64)> {
    let ends = Endpoints::new(qs);
    ps.iter().map(|p| ends.split(p.lo, p.hi)).collect()
}

/// Per edge (indexed by edge), the number of four-edge form-closure grasps that use it,
/// from class sizes alone (O(n log n), no grasp visited).
pub fn per_edge_rectilinear_four_edges(c: &RectClasses, n: usize) -> Vec<u64> {
    let (t11, t10, t01) = classes(&c.e, &c.w);
    let (u11, u01, u10) = classes(&c.n, &c.s);
    let all_ns = u11 + u10 + u01;
    let mut out = vec![0u64; n];
    // An EW edge with (both, w below e, e below w) partners meets every NS pair, the NS
    // pairs with d, and those with c, as the three products require.
    let ew = |(b, wb, eb): (u64, u64, u64)| b * all_ns + wb * (u11 + u01) + eb * (u11 + u10);
    for (p, k) in c.e.iter().zip(per_edge_classes(&c.e, &c.w)) {
        out[p.edge] += ew(k);
    }
    for (q, (b, eb, wb)) in c.w.iter().zip(per_edge_classes(&c.w, &c.e)) {
        out[q.edge] += ew((b, wb, eb));
    }
    let ns = |(b, sb, nb): (u64, u64, u64)| t11 * (b + sb + nb) + t10 * (b + sb) + t01 * (b + nb);
    for (p, k) in c.n.iter().zip(per_edge_classes(&c.n, &c.s)) {
        out[p.edge] += ns(k);
    }
    for (q, (b, nb, sb)) in c.s.iter().zip(per_edge_classes(&c.s, &c.n)) {
        out[q.edge] += ns((b, sb, nb));
    }
    out
}

/// The four-edge grasps as three products of pair lists, in the order
/// [`enumerate_rectilinear_four_edges`] lists them, and the grasp of any rank among them.
pub struct RectProducts {
    blocks: [(Vec<(usize, usize)>, Vec<(usize, usize)>); 3],
}

impl RectProducts {
    pub fn new(c: &RectClasses) -> RectProducts {
        let [t11, t10, t01] = pair_lists(&c.e, &c.w);
        let [u11, u01, u10] = pair_lists(&c.n, &c.s);
        let all: Vec<(usize, usize)> = u11.iter().chain(&u10).chain(&u01).copied().collect();
        let with_d: Vec<(usize, usize)> = u11.iter().chain(&u01).copied().collect();
        let with_c: Vec<(usize, usize)> = u11.iter().chain(&u10).copied().collect();
        RectProducts { blocks: [(t11, all), (t10, with_d), (t01, with_c)] }
    }

    pub fn len(&self) -> u64 {
        self.blocks.iter().map(|(a, b)| a.len() as u64 * b.len() as u64).sum()
    }

    /// The grasp of rank `r` (`r < len()`), features sorted.
    pub fn get(&self, mut r: u64) -> [Feature; 4] {
        for (ew, ns) in &self.blocks {
            let size = ew.len() as u64 * ns.len() as u64;
            if r < size {
                let (e, w) = ew[(r / ns.len() as u64) as usize];
                let (n, s) = ns[(r % ns.len() as u64) as usize];
                let mut f = [Feature::Edge(e), Feature::Edge(w), Feature::Edge(n), Feature::Edge(s)];
                f.sort();
                return f;
            }
            r -= size;
        }
        panic!("rank beyond the products");
    }
}

/// Pairs of `ps x qs` split by class: (both, q below p, p below q).
fn pair_lists(ps: &[Span], qs: &[Span]) -> [Vec<(usize, usize)>; 3] {
    let mut out = [Vec::new(), Vec::new(), Vec::new()];
    for p in ps {
        for q in qs {
            let k = if q.hi <= p.lo {
                1
            } else if p.hi <= q.lo {
                2
            } else {
                0
            };
            out[k].push((p.edge, q.edge));
        }
    }
    out
}

/// Emits every four-edge form-closure grasp (sorted features, witness), in product order.
pub fn enumerate_rectilinear_four_edges(
    c: &RectClasses,
    table: &NormalTable<'_>,
    witnesses: bool,
    emit: &mut dyn FnMut(Grasp) -> std::io::Result<()>,
) -> std::io::Result<()> {
    for (ew, ns) in &RectProducts::new(c).blocks {
        for &(e, w) in ew {
            for &(n, s) in ns {
                let mut f = [Feature::Edge(e), Feature::Edge(w), Feature::Edge(n), Feature::Edge(s)];
                f.sort();
                debug_assert!(table.admits(&f), "{f:?}");
                let witness = if witnesses { table.witness(&f) } else { Vec::new() };
                emit(Grasp { features: f.to_vec(), redundant: false, witness, meet: None, region: None, quality: f64::NAN })?;
            }
        }
    }
    Ok(())
}

/// A routine for one three-finger type: its count, and its listing with whether each
/// triple is redundant.
pub trait TripleRoutine {
    /// Number of triples (with `include_redundant`, the redundant ones too).
    fn count(&self) -> u64;

    /// Emits every triple (sorted features) with whether it is redundant.
    fn enumerate(&self, emit: &mut dyn FnMut([Feature; 3], bool) -> std::io::Result<()>) -> std::io::Result<()>;
}

/// The sorted endpoints of one class of edges: how many lie below, straddle or lie
/// above a coordinate, by binary search.
pub(crate) struct Endpoints {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Endpoints {
    pub(crate) fn new(spans: &[Span]) -> Endpoints {
        let mut lo: Vec<f64> = spans.iter().map(|s| s.lo).collect();
        let mut hi: Vec<f64> = spans.iter().map(|s| s.hi).collect();
        lo.sort_by(f64::total_cmp);
        hi.sort_by(f64::total_cmp);
        Endpoints { lo, hi }
    }

    /// Against the range `[lo, hi]` (a point when equal): (overlapping it, entirely
    /// below: `hi' <= lo`, entirely above: `lo' >= hi`).
    pub(crate) fn split(&self, lo: f64, hi: f64) -> (u64, u64, u64) {
        let below = self.hi.partition_point(|&h| h <= lo) as u64;
        let above = (self.lo.len() - self.lo.partition_point(|&l| l < hi)) as u64;
        (self.lo.len() as u64 - below - above, below, above)
    }
}

/// Where an edge's open interval lies against a coordinate `t`.
fn side(s: &Span, t: f64) -> usize {
    if s.hi <= t {
        1
    } else if s.lo >= t {
        2
    } else {
        0
    }
}
