//! Four-edge form-closure grasps of a rectilinear polygon as Cartesian products of
//! sorted lists (thesis section 3.3.1).
//!
//! A rectilinear polygon has four normal directions: E (+x), W (-x), N (+y), S (-y).
//! Four edge fingers can only positively span the plane with one edge of each class,
//! and then the only circuits of the normals are the antiparallel pairs EW and NS. By the
//! circuit criterion of [`super::combination`] (some circuit with `L < 0`, some with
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

use super::combination::NormalTable;
use super::form_polygon::FormGrasp;
use crate::part::{Feature, Polygon};

/// An edge with its open coordinate interval along its own direction.
#[derive(Clone, Copy, Debug)]
struct Span {
    lo: f64,
    hi: f64,
    edge: usize,
}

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
        let sigma = part.sigma();
        let mut c = RectClasses { e: vec![], w: vec![], n: vec![], s: vec![] };
        for i in 0..part.len() {
            if !allowed[i] {
                continue;
            }
            let (a, b) = part.edge(i);
            if a[0] == b[0] {
                // vertical: inward normal sigma (-dy, 0)
                let span = Span { lo: a[1].min(b[1]), hi: a[1].max(b[1]), edge: i };
                if sigma * (a[1] - b[1]) > 0.0 {
                    c.e.push(span)
                } else {
                    c.w.push(span)
                }
            } else {
                // horizontal: inward normal sigma (0, dx)
                let span = Span { lo: a[0].min(b[0]), hi: a[0].max(b[0]), edge: i };
                if sigma * (b[0] - a[0]) > 0.0 {
                    c.n.push(span)
                } else {
                    c.s.push(span)
                }
            }
        }
        Some(c)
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
    let mut his: Vec<f64> = qs.iter().map(|q| q.hi).collect();
    let mut los: Vec<f64> = qs.iter().map(|q| q.lo).collect();
    his.sort_by(f64::total_cmp);
    los.sort_by(f64::total_cmp);
    ps.iter()
        .map(|p| {
            let below = his.partition_point(|&h| h <= p.lo) as u64;
            let above = (los.len() - los.partition_point(|&l| l < p.hi)) as u64;
            (qs.len() as u64 - below - above, below, above)
        })
        .collect()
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

    pub fn is_empty(&self) -> bool {
        self.len() == 0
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
    emit: &mut dyn FnMut(FormGrasp) -> std::io::Result<()>,
) -> std::io::Result<()> {
    for (ew, ns) in &RectProducts::new(c).blocks {
        for &(e, w) in ew {
            for &(n, s) in ns {
                let mut f = [Feature::Edge(e), Feature::Edge(w), Feature::Edge(n), Feature::Edge(s)];
                f.sort();
                debug_assert!(table.admits(&f), "{f:?}");
                let witness = if witnesses { table.witness(&f) } else { Vec::new() };
                emit(FormGrasp { features: f.to_vec(), redundant: false, witness, meet: None, region: None })?;
            }
        }
    }
    Ok(())
}
