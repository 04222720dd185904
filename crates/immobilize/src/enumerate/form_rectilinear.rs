//! Form-closure combinations of a rectilinear polygon from coordinate comparisons:
//! four-edge grasps as Cartesian products of sorted lists (thesis section 3.3.1), a
//! concave vertex with two edges as products too (3.3.2, [`RectVertexEdges`]), pairs of
//! concave vertices (3.3.3, [`rectilinear_vertex_pairs`]), two vertices with an edge
//! (3.3.4, [`RectVertexPairEdges`]) and three vertices ([`RectVertexTriples`]) as slot
//! ranges of merge-sort trees, and the decision of any combination ([`RectModel`]).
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

/// The class (0 = E, 1 = W, 2 = N, 3 = S) of edge `i` of a rectilinear part and its
/// open interval along its own direction (y for E and W, x for N and S).
fn edge_class(part: &Polygon, i: usize) -> (u8, Span) {
    let sigma = part.sigma();
    let (a, b) = part.edge(i);
    if a[0] == b[0] {
        // vertical: inward normal sigma (-dy, 0)
        let span = Span { lo: a[1].min(b[1]), hi: a[1].max(b[1]), edge: i };
        (if sigma * (a[1] - b[1]) > 0.0 { E } else { W }, span)
    } else {
        // horizontal: inward normal sigma (0, dx)
        let span = Span { lo: a[0].min(b[0]), hi: a[0].max(b[0]), edge: i };
        (if sigma * (b[0] - a[0]) > 0.0 { N } else { S }, span)
    }
}

const E: u8 = 0;
const W: u8 = 1;
const N: u8 = 2;
const S: u8 = 3;

/// A concave vertex's contacts: E/W class, y, N/S class, x.
type VertexContacts = (u8, f64, u8, f64);

/// Form closure of any combination of fingers on a rectilinear part, decided from
/// coordinate comparisons alone (no wrench arithmetic).
///
/// A contact of class E or W is known by its `y`, one of class N or S by its `x`: an
/// edge finger by the open interval of its edge, a concave-vertex finger by a point
/// (the vertex gives one contact of each kind). With unit forces the wrenches are
/// `(1, 0, -y)` (E), `(-1, 0, y)` (W), `(0, 1, x)` (N), `(0, -1, -x)` (S). A plane
/// `(a, b, c)` with every wrench on its non-negative side has `c != 0` when all four
/// classes are present; `c = 1` needs `max E <= min W` and `max S <= min N`, `c = -1`
/// needs `max W <= min E` and `max N <= min S`. So some placement is in form closure
/// iff every class is present and
///
/// `(A or C) and (B or D)` holds for one placement, with A: some E above some W,
/// B: some W above some E, C: some S right of some N, D: some N right of some S.
///
/// E/W placements only touch A and B, N/S placements only C and D, so this is
/// `AB or CD or (A and D) or (B and C)` with each letter decided on its own and `AB`
/// (`CD`) decided jointly: two pairs of contacts that share one contact are a chain
/// `w1 < e < w2` (or `e2 < w < e1`), feasible iff each earlier contact's lower end is
/// below each later one's upper end (points have equal ends).
pub struct RectModel {
    /// Per edge: class, open interval.
    edges: Vec<(u8, f64, f64)>,
    /// Per vertex (concave ones only): E/W class, y, N/S class, x.
    vertices: Vec<Option<VertexContacts>>,
}

/// Is there one placement of the contacts `c` (class, lower end, upper end; points
/// have equal ends) with some `p` above some `q` and some `q` above some `p`? Two pairs
/// that share a contact are a chain `j < x < i` with `i`, `j` of one class and `x` of
/// the other; two disjoint pairs are independent.
fn both_orders(c: &[(u8, f64, f64)], p: u8, q: u8) -> bool {
    let chain = c.iter().enumerate().any(|(i, &(ki, _, hii))| {
        c.iter().enumerate().any(|(j, &(kj, loj, _))| {
            i != j && ki == kj && loj < hii && c.iter().any(|&(kx, lox, hix)| kx != ki && loj < hix && lox < hii)
        })
    });
    let above = |i: usize, j: usize| c[i].2 > c[j].1;
    let of = |k: u8| (0..c.len()).filter(move |&i| c[i].0 == k);
    chain
        || of(p).any(|p1| {
            of(q).any(|q1| above(p1, q1) && of(q).any(|q2| q2 != q1 && of(p).any(|p2| p2 != p1 && above(q2, p2))))
        })
}

impl RectModel {
    /// The model of a rectilinear part, `None` for other parts.
    pub fn new(part: &Polygon) -> Option<RectModel> {
        if !part.is_rectilinear() {
            return None;
        }
        let n = part.len();
        let edges: Vec<(u8, f64, f64)> = (0..n)
            .map(|i| {
                let (k, s) = edge_class(part, i);
                (k, s.lo, s.hi)
            })
            .collect();
        let mut vertices = vec![None; n];
        for v in part.concave_vertices() {
            let (before, after) = (edges[(v + n - 1) % n].0, edges[v].0);
            let ew = if before <= W { before } else { after };
            let ns = if before >= N { before } else { after };
            let [x, y] = part.vertex(v);
            vertices[v] = Some((ew, y, ns, x));
        }
        Some(RectModel { edges, vertices })
    }

    /// The contacts of feature `f` (class, lower end, upper end) and how many there are:
    /// one for an edge, two for a vertex.
    #[inline]
    fn contacts(&self, f: Feature) -> ([(u8, f64, f64); 2], usize) {
        match f {
            Feature::Edge(e) => ([self.edges[e]; 2], 1),
            Feature::Vertex(v) => {
                let (kew, y, kns, x) = self.vertices[v].expect("a concave vertex");
                ([(kew, y, y), (kns, x, x)], 2)
            }
        }
    }

    /// Per edge: (lower end, upper end) of its interval, the order of the edges of one
    /// class in the trees of [`RectCut`] (and so in the walks' angular order).
    pub fn ties(&self) -> Vec<(f64, f64)> {
        self.edges.iter().map(|&(_, lo, hi)| (lo, hi)).collect()
    }

    /// The concave vertices with their contacts, in index order.
    fn concave(&self) -> Vec<(usize, VertexContacts)> {
        self.vertices.iter().enumerate().filter_map(|(v, x)| x.map(|x| (v, x))).collect()
    }

    /// Does some placement of one finger per entry of `ms` (a multiset: an edge may
    /// appear twice) hold the part in form closure?
    pub fn admits(&self, ms: &[Feature]) -> bool {
        let mut c = [(0u8, 0.0, 0.0); 8];
        let mut len = 0;
        for &f in ms {
            let (cs, l) = self.contacts(f);
            c[len..len + l].copy_from_slice(&cs[..l]);
            len += l;
        }
        decide(&c[..len])
    }

    /// The contacts of the first four entries of `ms`, how many, and per edge entry the
    /// position of its contact (`usize::MAX` for vertices).
    fn entry_contacts(&self, ms: &[Feature]) -> ([(u8, f64, f64); 8], [usize; 4], usize) {
        let mut c = [(0u8, 0.0, 0.0); 8];
        let mut at = [usize::MAX; 4];
        let mut len = 0;
        for (i, &f) in ms.iter().enumerate().take(4) {
            // Element by element: a copy of a slice of unknown length is a call to memcpy.
            match f {
                Feature::Edge(e) => {
                    at[i] = len;
                    c[len] = self.edges[e];
                    len += 1;
                }
                Feature::Vertex(v) => {
                    let (kew, y, kns, x) = self.vertices[v].expect("a concave vertex");
                    c[len] = (kew, y, y);
                    c[len + 1] = (kns, x, x);
                    len += 2;
                }
            }
        }
        (c, at, len)
    }

    /// A placement of the fingers of `ms` (a multiset) in form closure: per entry, the
    /// coordinate of an edge finger along its edge (unused for vertices), or `None` when
    /// `ms` is not admitted. The edge fingers are fixed one at a time at the middle of a
    /// slot between the ends of the other contacts on their axis: every point of such a
    /// slot compares alike with every other contact's placements, so one slot that
    /// keeps the rest feasible always exists (the comparisons are strict).
    pub fn placement(&self, ms: &[Feature]) -> Option<[f64; 4]> {
        let (mut c, at, len) = self.entry_contacts(ms);
        if ms.len() > 4 || !decide(&c[..len]) {
            return None;
        }
        let mut out = [0.0; 4];
        for i in 0..ms.len() {
            let k = at[i];
            if k == usize::MAX {
                continue;
            }
            let (class, lo, hi) = c[k];
            let mut ts = [0.0; 18];
            let (mut n, axis) = (2, class <= W);
            ts[0] = lo;
            ts[1] = hi;
            for (j, &(kj, a, b)) in c[..len].iter().enumerate() {
                if j != k && (kj <= W) == axis {
                    for t in [a, b] {
                        if lo < t && t < hi {
                            ts[n] = t;
                            n += 1;
                        }
                    }
                }
            }
            ts[..n].sort_by(f64::total_cmp);
            let fixed = ts[..n].windows(2).find_map(|w| {
                let m = w[0] + (w[1] - w[0]) * 0.5;
                if !(w[0] < m && m < w[1]) {
                    return None;
                }
                c[k] = (class, m, m);
                decide(&c[..len]).then_some(m)
            });
            out[i] = fixed?;
        }
        Some(out)
    }

    /// The placement of [`RectModel::placement`] in one pass, without a decision per
    /// finger, for multisets held by `A and D` or `B and C` (see [`RectModel`]): each edge
    /// finger goes to the top or the bottom slot of its edge (three quarters up the top
    /// slot, a quarter up the bottom one), the classes of the pair that must lie above
    /// up, the others down. Then the contact of a class with the highest upper end lies
    /// above the one of the other class with the lowest lower end, whenever the upper end
    /// is above the lower end (the two slots are the same slot or apart), so the fingers
    /// hold. `None` for other multisets and for doubled edges (the two fingers would
    /// meet); the caller confirms the placement exactly all the same.
    pub fn extreme_placement(&self, ms: &[Feature]) -> Option<[f64; 4]> {
        if ms.len() > 4 || ms.windows(2).any(|w| w[0] == w[1] && matches!(w[0], Feature::Edge(_))) {
            return None;
        }
        let (c, at, len) = self.entry_contacts(ms);
        let mut top = [f64::NEG_INFINITY; 4];
        let mut bottom = [f64::INFINITY; 4];
        for &(k, lo, hi) in &c[..len] {
            top[k as usize] = top[k as usize].max(hi);
            bottom[k as usize] = bottom[k as usize].min(lo);
        }
        let (e, w, n, s) = (E as usize, W as usize, N as usize, S as usize);
        let up = if top[e] > bottom[w] && top[n] > bottom[s] {
            [true, false, true, false] // A: E above W, D: N above S
        } else if top[w] > bottom[e] && top[s] > bottom[n] {
            [false, true, false, true] // B: W above E, C: S right of N
        } else {
            return None;
        };
        let mut out = [0.0; 4];
        for i in 0..ms.len() {
            let k = at[i];
            if k == usize::MAX {
                continue;
            }
            let (class, lo, hi) = c[k];
            let axis = class <= W;
            let ends = c[..len].iter().enumerate().filter(|&(j, x)| j != k && (x.0 <= W) == axis);
            let ends = ends.flat_map(|(_, x)| [x.1, x.2]).filter(|&t| lo < t && t < hi);
            let x = if up[class as usize] {
                let below = ends.fold(lo, f64::max);
                below + (hi - below) * 0.75
            } else {
                let above = ends.fold(hi, f64::min);
                lo + (above - lo) * 0.25
            };
            if !(lo < x && x < hi) {
                return None;
            }
            out[i] = x;
        }
        Some(out)
    }

    /// Exactly: do the fingers of `ms` (a multiset, at most four entries), the edge
    /// fingers at parameter `ts[i]` of `part.edge(e)` (exact doubles, the records' `t`),
    /// hold the part in form closure? The contacts are points, so this is [`decide`] on
    /// their coordinates: an edge finger's is `a + t (b - a)`, a rational, filtered here.
    /// `None` when the filter cannot order two contacts on one axis; the caller then
    /// asks the wrench test.
    ///
    /// When every difference of two coordinates on an axis has a certified sign, the
    /// doubles compare as the exact coordinates do (the rounded difference of two doubles
    /// has the sign of their exact difference), so `decide` on the doubles is exact.
    pub fn holds_at(&self, part: &Polygon, ms: &[Feature], ts: &[f64]) -> Option<bool> {
        use crate::kernel::{Approx, Sign};
        if ms.len() > 4 {
            return None;
        }
        let contacts = self.entry_contacts(ms);
        // First a static bound on each placed coordinate (`placed_coordinate`); placements
        // on or next to another contact then go to the error-tracking filter, where a
        // coordinate that is exactly a double compares exactly.
        let bounded = |a: f64, b: f64, t: f64| placed_coordinate(a, b, t).map(|(v, e)| Approx { v, e });
        let apart = |p: &Approx, q: &Approx| certainly_apart(p.v, p.e, q.v, q.e);
        let tracked = |a: f64, b: f64, t: f64| {
            let (a, b, t) = (Approx::exact(a), Approx::exact(b), Approx::exact(t));
            Some(a.add(t.mul(b.add(a.neg())))).filter(|p| p.v.is_finite() && p.e.is_finite())
        };
        let signed = |p: &Approx, q: &Approx| matches!(p.add(q.neg()).sign(), Some(Sign::Positive | Sign::Negative));
        Self::holds_placed(part, ms, ts, contacts, bounded, apart)
            .or_else(|| Self::holds_placed(part, ms, ts, contacts, tracked, signed))
    }

    /// [`RectModel::holds_at`] with one filter: `place(a, b, t)` gives an edge finger's
    /// coordinate `a + t (b - a)` with an error bound, and `apart(p, q)` certifies that
    /// two filtered coordinates differ (asked of the pairs on one axis with an error);
    /// `None` when a coordinate or a pair cannot be certified. Computed `d = b - a`,
    /// `m = t d`, `p = a + m` round three times, so the static bound of
    /// [`placed_coordinate`] is `|p - exact| <= u (|p| (1 + 2u) + |m| (2 + u) (1 + 3u))`,
    /// `u = 2^-53`, doubled, with `f64::MIN_POSITIVE` for underflow.
    fn holds_placed(
        part: &Polygon,
        ms: &[Feature],
        ts: &[f64],
        (mut c, edge_at, len): ([(u8, f64, f64); 8], [usize; 4], usize),
        place: impl Fn(f64, f64, f64) -> Option<crate::kernel::Approx>,
        apart: impl Fn(&crate::kernel::Approx, &crate::kernel::Approx) -> bool,
    ) -> Option<bool> {
        use crate::kernel::Approx;
        // Vertex contacts are exact points; edge contacts get their placed coordinate.
        let mut at: [Approx; 8] = std::array::from_fn(|j| Approx::exact(c[j].1));
        for (i, &f) in ms.iter().enumerate() {
            if let Feature::Edge(e) = f {
                let k = edge_at[i];
                let (a, b) = part.edge(e);
                let axis = if c[k].0 <= W { 1 } else { 0 };
                let p = place(a[axis], b[axis], ts[i])?;
                at[k] = p;
                c[k] = (c[k].0, p.v, p.v);
            }
        }
        for i in 0..len {
            for j in i + 1..len {
                let same_axis = (c[i].0 <= W) == (c[j].0 <= W);
                if same_axis && (at[i].e > 0.0 || at[j].e > 0.0) && !apart(&at[i], &at[j]) {
                    return None;
                }
            }
        }
        Some(decide(&c[..len]))
    }
}

/// `a + t (b - a)` in doubles and a bound on its distance from the exact value (see
/// [`RectModel::holds_placed`]); `None` on overflow.
fn placed_coordinate(a: f64, b: f64, t: f64) -> Option<(f64, f64)> {
    let m = t * (b - a);
    let p = a + m;
    let bound = f64::EPSILON * (p.abs() + 3.0 * m.abs()) + f64::MIN_POSITIVE;
    (p.is_finite() && bound.is_finite()).then_some((p, bound))
}

/// Are the exact values within `ep` of `p` and within `eq` of `q` certainly different
/// (so `p` and `q` compare as they do)? The rounded difference is within `2^-53` of the
/// difference of the doubles, which is within `ep + eq` of the exact one.
fn certainly_apart(p: f64, ep: f64, q: f64, eq: f64) -> bool {
    (p - q).abs() * (1.0 - f64::EPSILON) > (ep + eq) * (1.0 + f64::EPSILON)
}

/// The decision of [`RectModel`] on contacts (class, lower end, upper end; a point has
/// equal ends, an open interval may reach `-inf` or `inf`): is there one placement of
/// every contact in its interval that holds the part in form closure?
fn decide(c: &[(u8, f64, f64)]) -> bool {
    // Per class: the highest upper end and the lowest lower end.
    let mut top = [f64::NEG_INFINITY; 4];
    let mut bottom = [f64::INFINITY; 4];
    let mut present = [false; 4];
    for &(k, lo, hi) in c {
        let k = k as usize;
        present[k] = true;
        top[k] = top[k].max(hi);
        bottom[k] = bottom[k].min(lo);
    }
    if present.contains(&false) {
        return false;
    }
    let (e, w, n, s) = (E as usize, W as usize, N as usize, S as usize);
    let a = top[e] > bottom[w];
    let b = top[w] > bottom[e];
    let cc = top[s] > bottom[n];
    let d = top[n] > bottom[s];
    if (a && d) || (b && cc) {
        return true;
    }
    (a && b && jointly(c, E, W)) || (cc && d && jointly(c, S, N))
}

/// [`decide`] on the contacts `base` and `extra` together.
fn decide_with(base: &[(u8, f64, f64)], extra: &[(u8, f64, f64)]) -> bool {
    let mut all = [(0u8, 0.0, 0.0); 10];
    all[..base.len()].copy_from_slice(base);
    all[base.len()..base.len() + extra.len()].copy_from_slice(extra);
    decide(&all[..base.len() + extra.len()])
}

/// [`both_orders`] on the contacts of classes `p` and `q`.
fn jointly(all: &[(u8, f64, f64)], p: u8, q: u8) -> bool {
    let mut c = [(0u8, 0.0, 0.0); 8];
    let mut len = 0;
    for &x in all.iter().filter(|x| x.0 == p || x.0 == q) {
        c[len] = x;
        len += 1;
    }
    len >= 3 && both_orders(&c[..len], p, q)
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

/// The sorted endpoints of one class of edges: how many lie below, straddle or lie
/// above a coordinate, by binary search.
struct Endpoints {
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Endpoints {
    fn new(spans: &[Span]) -> Endpoints {
        let mut lo: Vec<f64> = spans.iter().map(|s| s.lo).collect();
        let mut hi: Vec<f64> = spans.iter().map(|s| s.hi).collect();
        lo.sort_by(f64::total_cmp);
        hi.sort_by(f64::total_cmp);
        Endpoints { lo, hi }
    }

    /// Against the range `[lo, hi]` (a point when equal): (overlapping it, entirely
    /// below: `hi' <= lo`, entirely above: `lo' >= hi`).
    fn split(&self, lo: f64, hi: f64) -> (u64, u64, u64) {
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

/// One concave vertex with two edges (thesis section 3.3.2), as products of the edges
/// of the two missing classes split by where they lie against the vertex.
///
/// A vertex with an E (W) contact at `y` and an N (S) contact at `x` needs one edge of
/// each missing class; with one contact of each class the joint orders cannot occur, so
/// the triple is in form closure iff `(A and D) or (B and C)` (see [`RectModel`]). Split
/// the E/W partners by `y` into straddling, below and above, and the N/S partners by `x`
/// likewise: a straddling partner gives both A and B. For an E contact, A holds for
/// partners straddling or below, B for those straddling or above (W contact: swapped);
/// for an N contact, C holds for straddling or above, D for straddling or below (S
/// contact: swapped). So the triples are `straddling x all`, `A only x D` and
/// `B only x C`: counted per vertex by binary searches, listed in output time plus one
/// pass over the partners of each vertex that has any. Every comparison is between
/// input coordinates, and none of these triples has a proper sub-multiset in form
/// closure (two features give at most three classes).
pub struct RectVertexEdges<'a> {
    classes: [&'a [Span]; 4],
    ends: [Endpoints; 4],
    vertices: Vec<(usize, VertexContacts)>,
}

impl<'a> RectVertexEdges<'a> {
    pub fn new(c: &'a RectClasses, m: &RectModel) -> RectVertexEdges<'a> {
        let classes = [&c.e[..], &c.w[..], &c.n[..], &c.s[..]];
        let ends = classes.map(Endpoints::new);
        RectVertexEdges { classes, ends, vertices: m.concave() }
    }

    /// Per vertex: the partner classes and the (A only, B only, C, D) roles of the sides
    /// (straddling 0, below 1, above 2).
    fn roles(ew: u8, ns: u8) -> (usize, usize, [usize; 2], [usize; 2]) {
        // A-only side, B-only side of the E/W partner; C and D sides of the N/S partner.
        let (a_only, b_only) = if ew == E { (1, 2) } else { (2, 1) };
        let (c, d) = if ns == N { (2, 1) } else { (1, 2) };
        ((1 - ew) as usize, (5 - ns) as usize, [a_only, b_only], [c, d])
    }
}

impl TripleRoutine for RectVertexEdges<'_> {
    fn count(&self) -> u64 {
        self.vertices
            .iter()
            .map(|&(_, (ew, y, ns, x))| {
                let (pe, pn, [a_only, b_only], [c, d]) = Self::roles(ew, ns);
                let e = self.ends[pe].split(y, y);
                let n = self.ends[pn].split(x, x);
                let (e, n) = ([e.0, e.1, e.2], [n.0, n.1, n.2]);
                let all: u64 = n.iter().sum();
                e[0] * all + e[a_only] * (n[0] + n[d]) + e[b_only] * (n[0] + n[c])
            })
            .sum()
    }

    /// Vertex by vertex in index order; none is redundant (two features give at most
    /// three classes).
    fn enumerate(&self, emit: &mut dyn FnMut([Feature; 3], bool) -> std::io::Result<()>) -> std::io::Result<()> {
        for &(v, (ew, y, ns, x)) in &self.vertices {
            let (pe, pn, [a_only, b_only], [c, d]) = Self::roles(ew, ns);
            let mut es: [Vec<usize>; 3] = Default::default();
            let mut ns_: [Vec<usize>; 3] = Default::default();
            if self.classes[pe].is_empty() || self.classes[pn].is_empty() {
                continue;
            }
            for s in self.classes[pe] {
                es[side(s, y)].push(s.edge);
            }
            for s in self.classes[pn] {
                ns_[side(s, x)].push(s.edge);
            }
            let blocks: [(&[usize], [usize; 3]); 3] =
                [(&es[0], [0, 1, 2]), (&es[a_only], [0, d, 3]), (&es[b_only], [0, c, 3])];
            for (left, sides) in blocks {
                for &e in left {
                    for &side in sides.iter().filter(|&&k| k < 3) {
                        for &n in &ns_[side] {
                            let mut f = [Feature::Edge(e), Feature::Edge(n), Feature::Vertex(v)];
                            f.sort();
                            emit(f, false)?;
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// Two concave vertices (thesis section 3.3.3): with one contact per class, the pair is
/// in form closure iff `(A and D) or (B and C)`: an EN and a WS vertex, one strictly
/// above and right of the other, or an ES and a WN vertex, one strictly above and left
/// of the other. Every pair of complementary vertices is compared (O(m^2) comparisons),
/// in index order.
pub fn rectilinear_vertex_pairs(m: &RectModel) -> Vec<[Feature; 2]> {
    let vs = m.concave();
    let mut out = Vec::new();
    for (i, &(v1, (ew1, _, ns1, _))) in vs.iter().enumerate() {
        for &(v2, (ew2, _, ns2, _)) in &vs[i + 1..] {
            if ew1 != ew2 && ns1 != ns2 {
                let f = [Feature::Vertex(v1), Feature::Vertex(v2)];
                if m.admits(&f) {
                    out.push(f);
                }
            }
        }
    }
    out
}

/// An interval of one coordinate: the open `(lo, hi)` (ends may be infinite), or the
/// point `lo` when `point`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Slot {
    lo: f64,
    hi: f64,
    point: bool,
}

impl Slot {
    fn open(lo: f64, hi: f64) -> Slot {
        Slot { lo, hi, point: false }
    }

    fn at(t: f64) -> Slot {
        Slot { lo: t, hi: t, point: true }
    }

    fn contains(&self, t: f64) -> bool {
        if self.point {
            t == self.lo
        } else {
            self.lo < t && t < self.hi
        }
    }

    /// The contact of class `k` placed anywhere in the slot, for [`decide`].
    fn contact(&self, k: u8) -> (u8, f64, f64) {
        (k, self.lo, self.hi)
    }

    /// Positions `[i, j)` of the values of the ascending `sorted` in the slot.
    fn positions<T>(&self, sorted: &[T], key: impl Fn(&T) -> f64) -> (usize, usize) {
        let lt = |t: f64| sorted.partition_point(|x| key(x) < t);
        let le = |t: f64| sorted.partition_point(|x| key(x) <= t);
        if self.point {
            (lt(self.lo), le(self.lo))
        } else {
            (le(self.lo), lt(self.hi).max(le(self.lo)))
        }
    }
}

/// Points (first key, second key, id) in the order of their first keys, with a
/// merge-sort tree of their second keys: how many, and which, of a run of consecutive
/// positions have their second key in a [`Slot`], in O(log^2 n) plus one step per point
/// listed.
struct RangeTree {
    first: Vec<f64>,
    size: usize,
    /// Node `i` (heap order, leaves from `size`): (second key, id) of its leaves,
    /// ascending, ties by id.
    nodes: Vec<Vec<(f64, usize)>>,
}

impl RangeTree {
    fn new(mut points: Vec<(f64, f64, usize)>) -> RangeTree {
        points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        let size = points.len().next_power_of_two();
        let mut nodes = vec![Vec::new(); 2 * size];
        for (i, &(_, k, id)) in points.iter().enumerate() {
            nodes[size + i] = vec![(k, id)];
        }
        for i in (1..size).rev() {
            let mut merged = [&nodes[2 * i][..], &nodes[2 * i + 1][..]].concat();
            merged.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            nodes[i] = merged;
        }
        RangeTree { first: points.iter().map(|p| p.0).collect(), size, nodes }
    }

    fn len(&self) -> usize {
        self.first.len()
    }

    /// How many first keys are below `t`.
    fn below(&self, t: f64) -> usize {
        self.first.partition_point(|&l| l < t)
    }

    /// The positions whose first key lies in `s`.
    fn positions(&self, s: Slot) -> (usize, usize) {
        s.positions(&self.first, |&x| x)
    }

    /// The nodes covering positions `i..j`, left to right.
    fn cover(&self, i: usize, j: usize) -> Vec<usize> {
        let (mut left, mut right) = (Vec::new(), Vec::new());
        let (mut l, mut r) = (i + self.size, j + self.size);
        while l < r {
            if l & 1 == 1 {
                left.push(l);
                l += 1;
            }
            if r & 1 == 1 {
                r -= 1;
                right.push(r);
            }
            l >>= 1;
            r >>= 1;
        }
        left.extend(right.into_iter().rev());
        left
    }

    /// The entries of node `k` with second key in `s`.
    fn within(&self, k: usize, s: Slot) -> &[(f64, usize)] {
        let node = &self.nodes[k];
        let (i, j) = s.positions(node, |x| x.0);
        &node[i..j]
    }

    /// `#{p in i..j : second(p) in s}`.
    fn count(&self, i: usize, j: usize, s: Slot) -> u64 {
        self.cover(i, j).into_iter().map(|k| self.within(k, s).len() as u64).sum()
    }

    /// `#{p in i..j : a < second(p) <= b}`.
    fn count_hi(&self, i: usize, j: usize, a: f64, b: f64) -> u64 {
        self.cover(i, j)
            .into_iter()
            .map(|k| {
                let node = &self.nodes[k];
                let (lo, hi) = (node.partition_point(|x| x.0 <= a), node.partition_point(|x| x.0 <= b));
                hi.saturating_sub(lo) as u64
            })
            .sum()
    }

    /// The ids of positions `i..j` with second key in `s` (`None`: all of them).
    fn each(
        &self,
        i: usize,
        j: usize,
        s: Option<Slot>,
        f: &mut dyn FnMut(usize) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        for k in self.cover(i, j) {
            let entries = match s {
                Some(s) => self.within(k, s),
                None => &self.nodes[k][..],
            };
            entries.iter().try_for_each(|&(_, id)| f(id))?;
        }
        Ok(())
    }
}

/// A routine for one three-finger type: its count, and its listing with whether each
/// triple is redundant.
pub trait TripleRoutine {
    /// Number of triples (with `include_redundant`, the redundant ones too).
    fn count(&self) -> u64;

    /// Emits every triple (sorted features) with whether it is redundant.
    fn enumerate(&self, emit: &mut dyn FnMut([Feature; 3], bool) -> std::io::Result<()>) -> std::io::Result<()>;
}

/// Which edges of one class complete a pair of concave vertices: those at positions
/// `i..j` of the class's lower-end order, all of them or (`above`) only those whose
/// upper end lies above a coordinate.
#[derive(Clone, Copy, Debug)]
struct EdgeRun {
    class: u8,
    i: usize,
    j: usize,
    above: Option<f64>,
    redundant: bool,
}

/// Two concave vertices and an edge (thesis section 3.3.4), as ranges of sorted lists per
/// vertex pair.
///
/// The pair gives four contacts; a third finger on an edge of class `X` adds one contact
/// whose coordinate `t` (y for E and W, x for N and S) ranges over the edge's open
/// interval. Form closure depends on `t` only through its order against the pair's two
/// coordinates `t0 <= t1` on that axis, and every comparison of [`RectModel`] is strict,
/// so the good values of `t` are a union of the open slots `(-inf, t0)`, `(t0, t1)`,
/// `(t1, inf)` (a point `t0` or `t1` is good only with a neighbouring slot), each
/// decided once by the model. An edge meets the slots from the one holding its lower
/// end to the one holding its upper end: with the edges in the order of their lower
/// ends, those whose lower end lies in slot `f` are one run, and they complete the pair
/// iff their upper end passes the lower bound of the first good slot at or after `f`.
/// So each pair and class is at most three runs, each all or a dominance range of a
/// merge-sort tree: counted in O(log^2 n) per pair and listed in output time plus
/// O(log^2 n). Only pairs whose four contacts miss at most one class can be completed,
/// and a pair in form closure by itself (3.3.3) has only redundant triples.
pub struct RectVertexPairEdges {
    classes: [RangeTree; 4],
    vertices: Vec<(usize, VertexContacts)>,
    include_redundant: bool,
}

impl RectVertexPairEdges {
    pub fn new(c: &RectClasses, m: &RectModel, include_redundant: bool) -> RectVertexPairEdges {
        let classes = c.trees();
        RectVertexPairEdges { classes, vertices: m.concave(), include_redundant }
    }

    /// The runs of edges that complete vertices `a` and `b`.
    fn runs(&self, a: VertexContacts, b: VertexContacts, out: &mut Vec<EdgeRun>) {
        let (ew1, y1, ns1, x1) = a;
        let (ew2, y2, ns2, x2) = b;
        let mut present = [false; 4];
        for k in [ew1, ns1, ew2, ns2] {
            present[k as usize] = true;
        }
        let missing = present.iter().filter(|&&p| !p).count();
        if missing > 1 {
            return;
        }
        let pair = [(ew1, y1, y1), (ns1, x1, x1), (ew2, y2, y2), (ns2, x2, x2)];
        let redundant = missing == 0 && decide(&pair);
        if redundant && !self.include_redundant {
            return;
        }
        for class in (0..4u8).filter(|&k| missing == 0 || !present[k as usize]) {
            let edges = &self.classes[class as usize];
            if edges.len() == 0 {
                continue;
            }
            if redundant {
                out.push(EdgeRun { class, i: 0, j: edges.len(), above: None, redundant });
                continue;
            }
            let (c1, c2) = if class <= W { (y1, y2) } else { (x1, x2) };
            let (t0, t1) = (c1.min(c2), c1.max(c2));
            let slots = [(f64::NEG_INFINITY, t0), (t0, t1), (t1, f64::INFINITY)];
            let mut good = [false; 3];
            for (s, &(lo, hi)) in slots.iter().enumerate() {
                let c = [pair[0], pair[1], pair[2], pair[3], (class, lo, hi)];
                good[s] = lo < hi && decide(&c);
            }
            let cut = [0, edges.below(t0), edges.below(t1), edges.len()];
            for f in 0..3 {
                if cut[f] == cut[f + 1] {
                    continue;
                }
                if let Some(s) = (f..3).find(|&s| good[s]) {
                    let above = (s > f).then_some(slots[s].0);
                    out.push(EdgeRun { class, i: cut[f], j: cut[f + 1], above, redundant: false });
                }
            }
        }
    }

    /// Every pair of concave vertices in index order, with its runs.
    fn each_pair(&self, mut visit: impl FnMut(usize, usize, &[EdgeRun]) -> std::io::Result<()>) -> std::io::Result<()> {
        let mut runs = Vec::new();
        for (i, &(v1, a)) in self.vertices.iter().enumerate() {
            for &(v2, b) in &self.vertices[i + 1..] {
                runs.clear();
                self.runs(a, b, &mut runs);
                if !runs.is_empty() {
                    visit(v1, v2, &runs)?;
                }
            }
        }
        Ok(())
    }
}

impl TripleRoutine for RectVertexPairEdges {
    fn count(&self) -> u64 {
        let mut total = 0;
        self.each_pair(|_, _, runs| {
            for r in runs {
                let edges = &self.classes[r.class as usize];
                total += match r.above {
                    None => (r.j - r.i) as u64,
                    Some(a) => edges.count(r.i, r.j, Slot::open(a, f64::INFINITY)),
                };
            }
            Ok(())
        })
        .expect("counting does not fail");
        total
    }

    /// Pair by pair in index order.
    fn enumerate(&self, emit: &mut dyn FnMut([Feature; 3], bool) -> std::io::Result<()>) -> std::io::Result<()> {
        self.each_pair(|v1, v2, runs| {
            for r in runs {
                let edges = &self.classes[r.class as usize];
                let mut put = |e: usize| {
                    let mut f = [Feature::Edge(e), Feature::Vertex(v1), Feature::Vertex(v2)];
                    f.sort();
                    emit(f, r.redundant)
                };
                edges.each(r.i, r.j, r.above.map(|a| Slot::open(a, f64::INFINITY)), &mut put)?;
            }
            Ok(())
        })
    }
}

/// Counts of points in boxes of slots: a 2-D prefix table over the ranks of the distinct
/// coordinates, O(1) per box.
struct BoxCounts {
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// `prefix[i * (ys.len() + 1) + j]`: points with x rank below `i` and y rank below `j`.
    prefix: Vec<u32>,
}

impl BoxCounts {
    fn new(points: &[(f64, f64)]) -> BoxCounts {
        let distinct = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.dedup();
            v
        };
        let xs = distinct(points.iter().map(|p| p.0).collect());
        let ys = distinct(points.iter().map(|p| p.1).collect());
        let w = ys.len() + 1;
        let mut prefix = vec![0u32; (xs.len() + 1) * w];
        for &(x, y) in points {
            let (i, j) = (xs.partition_point(|&t| t < x), ys.partition_point(|&t| t < y));
            prefix[(i + 1) * w + j + 1] += 1;
        }
        for i in 1..=xs.len() {
            for j in 1..w {
                prefix[i * w + j] += prefix[(i - 1) * w + j] + prefix[i * w + j - 1] - prefix[(i - 1) * w + j - 1];
            }
        }
        BoxCounts { xs, ys, prefix }
    }

    /// Table entries for `points` (to keep the tables small).
    fn entries(points: &[(f64, f64)]) -> usize {
        let distinct = |k: fn(&(f64, f64)) -> f64| {
            let mut v: Vec<f64> = points.iter().map(k).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            v.len()
        };
        (distinct(|p| p.0) + 1) * (distinct(|p| p.1) + 1)
    }

    fn count(&self, x: Slot, y: Slot) -> u64 {
        let (i0, i1) = x.positions(&self.xs, |&t| t);
        let (j0, j1) = y.positions(&self.ys, |&t| t);
        let w = self.ys.len() + 1;
        self.in_ranks(i0, i1, j0, j1, w)
    }

    /// Points with x rank in `i0..i1` and y rank in `j0..j1` (`w`: the row width).
    #[inline]
    fn in_ranks(&self, i0: usize, i1: usize, j0: usize, j1: usize, w: usize) -> u64 {
        let p = |i: usize, j: usize| self.prefix[i * w + j] as u64;
        p(i1, j1) + p(i0, j0) - p(i0, j1) - p(i1, j0)
    }
}

/// The concave vertices of a part by [`kind`], as points `(x, y)`: a merge-sort tree per
/// kind (ids: positions in [`RectModel::concave`]) and, when small enough, prefix tables
/// for O(1) box counts.
struct KindPoints {
    trees: [RangeTree; 4],
    tables: Option<[BoxCounts; 4]>,
}

impl KindPoints {
    /// Tables beyond this many entries in all are not built (counts then come from the
    /// merge-sort trees).
    const TABLE_ENTRIES: usize = 1 << 24;

    fn new(vertices: &[(usize, VertexContacts)], table_entries: usize) -> KindPoints {
        let mut points: [Vec<(f64, f64)>; 4] = Default::default();
        let mut tree_points: [Vec<(f64, f64, usize)>; 4] = Default::default();
        for (p, &(_, (ew, y, ns, x))) in vertices.iter().enumerate() {
            points[kind(ew, ns)].push((x, y));
            tree_points[kind(ew, ns)].push((x, y, p));
        }
        let entries: usize = points.iter().map(|p| BoxCounts::entries(p)).sum();
        let tables = (entries <= table_entries).then(|| points.each_ref().map(|p| BoxCounts::new(p)));
        KindPoints { trees: tree_points.map(RangeTree::new), tables }
    }

    fn len(&self, k: usize) -> usize {
        self.trees[k].len()
    }

    /// Calls `f(x, y)` for the boxes of the grid `xs` times `ys` (x outer) that hold a
    /// vertex of kind `k`, until `f` returns false; false then. With tables, the ranks
    /// of each slot are searched once per grid, not once per box.
    fn each_occupied(&self, k: usize, xs: &[Slot], ys: &[Slot], f: &mut dyn FnMut(Slot, Slot) -> bool) -> bool {
        let Some(t) = self.tables.as_ref().map(|t| &t[k]) else {
            return xs.iter().all(|&x| ys.iter().all(|&y| self.count(k, x, y) == 0 || f(x, y)));
        };
        let w = t.ys.len() + 1;
        let mut rows = [(0usize, 0usize); 17];
        for (r, y) in rows.iter_mut().zip(ys) {
            *r = y.positions(&t.ys, |&v| v);
        }
        for &x in xs {
            let (i0, i1) = x.positions(&t.xs, |&v| v);
            if i0 == i1 {
                continue;
            }
            for (&(j0, j1), &y) in rows.iter().zip(ys) {
                if j0 < j1 && t.in_ranks(i0, i1, j0, j1, w) > 0 && !f(x, y) {
                    return false;
                }
            }
        }
        true
    }

    /// How many vertices of kind `k` lie in the box `x` times `y`.
    fn count(&self, k: usize, x: Slot, y: Slot) -> u64 {
        match &self.tables {
            Some(t) => t[k].count(x, y),
            None => {
                let (p, q) = self.trees[k].positions(x);
                self.trees[k].count(p, q, y)
            }
        }
    }
}

/// The edges completing a three-feature prefix `P` minimally ([`RectCut::last_edges`]).
/// An edge completes it iff it meets a slot where `P + x` holds and no slot where some
/// `P - p + x` does (form closure is monotone: those slots are among the former). The
/// slots and their decisions are made once per class, on the first count of the class.
pub(crate) struct LastEdges<'a> {
    cut: &'a RectCut<'a>,
    c: [(u8, f64, f64); 8],
    len: usize,
    subs: Subs,
    holds: bool,
    /// Per class: thresholds, how many, slots, and per slot `P + x` holds (`g`) and some
    /// `P - p + x` holds (`u`).
    #[allow(clippy::type_complexity)]
    classes: [Option<([f64; 16], usize, usize, [bool; 17], [bool; 17])>; 4],
}

impl LastEdges<'_> {
    /// How many allowed edges of class `k` at positions `i..j` of the class's lower-end
    /// order complete the prefix minimally.
    pub(crate) fn count(&mut self, k: u8, i: usize, j: usize) -> u64 {
        if self.holds || i >= j {
            return 0;
        }
        let (c, subs) = (&self.c[..self.len], &self.subs);
        let (ts, nt, ns, g, u) = self.classes[k as usize].get_or_insert_with(|| {
            let (ts, nt) = thresholds(c, k);
            let (slots, ns) = slots_of(&ts[..nt], true);
            let mut g = [false; 17];
            let mut u = [false; 17];
            for s in 0..ns {
                let x = [slots[s].contact(k)];
                g[s] = decide_with(c, &x);
                u[s] = g[s] && subs.iter().any(|(sc, sl)| decide_with(&sc[..*sl], &x));
            }
            (ts, nt, ns, g, u)
        });
        let (ts, nt, ns) = (&ts[..*nt], *nt, *ns);
        let edges = &self.cut.edges[k as usize];
        let mut total = 0;
        for f in 0..ns {
            let a = if f == 0 { 0 } else { edges.below(ts[f - 1]) };
            let b = if f == nt { edges.len() } else { edges.below(ts[f]) };
            let (a, b) = (a.max(i), b.min(j));
            if a >= b || u[f] {
                continue;
            }
            let mut r1 = f;
            while r1 + 1 < ns && !u[r1 + 1] {
                r1 += 1;
            }
            let Some(smin) = (f..=r1).find(|&s| g[s]) else { continue };
            let lower = if smin > f { ts[smin - 1] } else { f64::NEG_INFINITY };
            let upper = if r1 + 1 < ns { ts[r1] } else { f64::INFINITY };
            total += edges.count_hi(a, b, lower, upper);
        }
        total
    }
}

/// The contacts of the sub-multisets `prefix - p` of [`RectCut::with_subs`].
struct Subs {
    c: [([(u8, f64, f64); 8], usize); 4],
    len: usize,
}

impl Subs {
    fn iter(&self) -> impl Iterator<Item = &([(u8, f64, f64); 8], usize)> {
        self.c[..self.len].iter()
    }
}

/// Three concave vertices of a rectilinear part, as boxes of sorted points per vertex
/// pair (the rectilinear counterpart of thesis section 3.2.4).
///
/// A third vertex `w` adds an E/W contact at its `y` and an N/S contact at its `x`.
/// Whether the triple is in form closure, and whether `w` with either vertex of the pair
/// is, depends on `w`'s kind and on where its `x` and `y` lie against the pair's two `x`
/// and two `y` coordinates: a box of a grid of at most 5 x 5 open slots and points
/// ([`pair_slots`]), each decided once by [`RectModel`]'s comparisons. So per pair and
/// kind the completing vertices are the points of the kind in the good boxes: counted
/// from a prefix table over coordinate ranks (a merge-sort tree when the tables would be
/// large), listed from a merge-sort tree. Every triple is seen from each of its three
/// pairs: counts are divided by three, listings keep the triples whose third vertex comes
/// last.
pub struct RectVertexTriples {
    vertices: Vec<(usize, VertexContacts)>,
    points: KindPoints,
    /// Per pair of kinds: the kinds (E/W class, N/S class) of a third vertex that give
    /// all four classes and occur on the part.
    third: [[Vec<(u8, u8)>; 4]; 4],
    include_redundant: bool,
}

/// The kind of a vertex, 0 to 3: (E or W) times (N or S).
fn kind(ew: u8, ns: u8) -> usize {
    (ew as usize - E as usize) * 2 + (ns as usize - N as usize)
}

impl RectVertexTriples {
    pub fn new(m: &RectModel, include_redundant: bool) -> RectVertexTriples {
        Self::with_tables(m, include_redundant, KindPoints::TABLE_ENTRIES)
    }

    fn with_tables(m: &RectModel, include_redundant: bool, table_entries: usize) -> RectVertexTriples {
        let vertices = m.concave();
        let points = KindPoints::new(&vertices, table_entries);
        const KINDS: [(u8, u8); 4] = [(E, N), (E, S), (W, N), (W, S)];
        let mut third: [[Vec<(u8, u8)>; 4]; 4] = Default::default();
        for (a, &(ew1, ns1)) in KINDS.iter().enumerate() {
            for (b, &(ew2, ns2)) in KINDS.iter().enumerate() {
                let ok: Vec<(u8, u8)> = KINDS
                    .iter()
                    .copied()
                    .filter(|&(ew, ns)| {
                        let mut present = [false; 4];
                        for k in [ew1, ns1, ew2, ns2, ew, ns] {
                            present[k as usize] = true;
                        }
                        !present.contains(&false) && points.len(kind(ew, ns)) > 0
                    })
                    .collect();
                third[a][b] = ok;
            }
        }
        RectVertexTriples { vertices, points, third, include_redundant }
    }

    /// For the pair at positions `i < j`: every box (kind, x slot, y slot) whose vertices
    /// complete it, with whether those triples are redundant.
    fn boxes(&self, i: usize, j: usize, out: &mut Vec<(usize, Slot, Slot, bool)>) {
        let (ew1, y1, ns1, x1) = self.vertices[i].1;
        let (ew2, y2, ns2, x2) = self.vertices[j].1;
        let (a, b) = ([(ew1, y1, y1), (ns1, x1, x1)], [(ew2, y2, y2), (ns2, x2, x2)]);
        let third = &self.third[kind(ew1, ns1)][kind(ew2, ns2)];
        if third.is_empty() {
            return;
        }
        let pair = decide(&[a[0], a[1], b[0], b[1]]);
        if pair && !self.include_redundant {
            return;
        }
        let ((xs, nx), (ys, ny)) = (pair_slots(x1, x2), pair_slots(y1, y2));
        for &(ew, ns) in third {
            for &x in &xs[..nx] {
                for &y in &ys[..ny] {
                    let w = [y.contact(ew), x.contact(ns)];
                    if !decide(&[a[0], a[1], b[0], b[1], w[0], w[1]]) {
                        continue;
                    }
                    let redundant = pair || decide(&[a[0], a[1], w[0], w[1]]) || decide(&[b[0], b[1], w[0], w[1]]);
                    if !redundant || self.include_redundant {
                        out.push((kind(ew, ns), x, y, redundant));
                    }
                }
            }
        }
    }
}

impl TripleRoutine for RectVertexTriples {
    fn count(&self) -> u64 {
        let mut boxes = Vec::new();
        let mut seen = 0u64;
        for i in 0..self.vertices.len() {
            for j in i + 1..self.vertices.len() {
                boxes.clear();
                self.boxes(i, j, &mut boxes);
                for &(k, x, y, _) in &boxes {
                    seen += self.points.count(k, x, y);
                    // The pair's own vertices lie in the boxes of their kinds.
                    for v in [i, j] {
                        let (ew, vy, ns, vx) = self.vertices[v].1;
                        if kind(ew, ns) == k && x.contains(vx) && y.contains(vy) {
                            seen -= 1;
                        }
                    }
                }
            }
        }
        debug_assert_eq!(seen % 3, 0);
        seen / 3
    }

    /// By the first two vertices, in index order.
    fn enumerate(&self, emit: &mut dyn FnMut([Feature; 3], bool) -> std::io::Result<()>) -> std::io::Result<()> {
        let mut boxes = Vec::new();
        for i in 0..self.vertices.len() {
            for j in i + 1..self.vertices.len() {
                boxes.clear();
                self.boxes(i, j, &mut boxes);
                for &(k, x, y, redundant) in &boxes {
                    let tree = &self.points.trees[k];
                    let (p, q) = tree.positions(x);
                    tree.each(p, q, Some(y), &mut |w| {
                        if w <= j {
                            return Ok(());
                        }
                        let f = [self.vertices[i].0, self.vertices[j].0, self.vertices[w].0].map(Feature::Vertex);
                        emit(f, redundant)
                    })?;
                }
            }
        }
        Ok(())
    }
}

/// The open slots and points that the sorted distinct thresholds `ts` cut an axis
/// into, in order (the first `len`); only the open slots with `open_only`.
fn slots_of(ts: &[f64], open_only: bool) -> ([Slot; 17], usize) {
    assert!(ts.len() <= 8, "at most eight thresholds");
    let mut out = [Slot::open(f64::NEG_INFINITY, f64::INFINITY); 17];
    let mut len = 0;
    let mut lo = f64::NEG_INFINITY;
    for &t in ts {
        out[len] = Slot::open(lo, t);
        len += 1;
        if !open_only {
            out[len] = Slot::at(t);
            len += 1;
        }
        lo = t;
    }
    out[len] = Slot::open(lo, f64::INFINITY);
    (out, len + 1)
}

/// The open slots and points two coordinates cut an axis into: five, or three when
/// they are equal.
fn pair_slots(c1: f64, c2: f64) -> ([Slot; 17], usize) {
    let (t0, t1) = (c1.min(c2), c1.max(c2));
    let ts = [t0, t1];
    slots_of(&ts[..if t0 < t1 { 2 } else { 1 }], false)
}

/// The sorted distinct ends of the contacts of `c` on the axis of class `k` (y for E
/// and W, x for N and S).
fn thresholds(c: &[(u8, f64, f64)], k: u8) -> ([f64; 16], usize) {
    let mut ts = [0.0; 16];
    let mut len = 0;
    for &(_, lo, hi) in c.iter().filter(|x| (x.0 <= W) == (k <= W)) {
        ts[len] = lo;
        ts[len + 1] = hi;
        len += 2;
    }
    ts[..len].sort_by(f64::total_cmp);
    let mut d = 0;
    for i in 0..len {
        if d == 0 || ts[i] != ts[d - 1] {
            ts[d] = ts[i];
            d += 1;
        }
    }
    (ts, d)
}

/// A proof-based cut for the walks of four-finger combinations on rectilinear parts:
/// a prefix of one or two features all of whose holding completions contain a smaller
/// holding combination.
///
/// A holding combination has every class, so each completion of a prefix `P` contains a
/// provider of each class `P` misses (an edge of the class, or a concave vertex with a
/// contact of it). If one class `k` is missing and every provider `x` of it makes
/// `P + x` hold, every completion contains a holding triple. If two classes `a` and `b`
/// are missing and, for some feature `p` of `P`, every provider `x1` of `a` and every
/// provider `x2` of `b` make `{p, x1, x2}` hold (a provider of both must make `P + x1`
/// hold), every completion is redundant too. "Every provider completes" is decided
/// without visiting the providers: the edges of a class by slot runs of a merge-sort
/// tree, the vertices by boxes of slots (as in [`RectVertexPairEdges`] and
/// [`RectVertexTriples`]). The two-class rule iterates over the providers of the rarer
/// class and applies only when it has at most [`RectCut::FEW`].
///
/// The same slots give the walks' last feature: the vertices and edges that complete a
/// prefix of three features minimally ([`RectCut::minimal_vertex_boxes`],
/// [`RectCut::last_edges`]).
pub struct RectCut<'a> {
    model: &'a RectModel,
    edges: [RangeTree; 4],
    points: KindPoints,
    /// Per class: its providers (allowed edges, then concave vertices).
    providers: [Vec<Feature>; 4],
}

impl<'a> RectCut<'a> {
    /// Providers of the rarer missing class the two-class rule goes through.
    pub const FEW: usize = 16;

    pub fn new(c: &RectClasses, model: &'a RectModel) -> RectCut<'a> {
        let lists = [&c.e, &c.w, &c.n, &c.s];
        let edges = c.trees();
        let vertices = model.concave();
        let mut providers: [Vec<Feature>; 4] = Default::default();
        for (k, l) in lists.iter().enumerate() {
            providers[k] = l.iter().map(|x| Feature::Edge(x.edge)).collect();
        }
        for &(v, (ew, _, ns, _)) in &vertices {
            providers[ew as usize].push(Feature::Vertex(v));
            providers[ns as usize].push(Feature::Vertex(v));
        }
        RectCut { model, edges, points: KindPoints::new(&vertices, KindPoints::TABLE_ENTRIES), providers }
    }

    /// The contacts of the features `fs` (at most three), and how many.
    fn contacts(&self, fs: &[Feature]) -> ([(u8, f64, f64); 8], usize) {
        let mut c = [(0u8, 0.0, 0.0); 8];
        let mut len = 0;
        for &f in fs {
            let (cs, l) = self.model.contacts(f);
            c[len..len + l].copy_from_slice(&cs[..l]);
            len += l;
        }
        (c, len)
    }

    /// Does every provider of class `k` make the contacts `c` hold?
    fn all_complete(&self, c: &[(u8, f64, f64)], k: u8) -> bool {
        // Edges of class k: those whose lower end lies in open slot f are one run; they
        // all complete iff their upper ends pass the first good slot at or after f.
        let (ts, nt) = thresholds(c, k);
        let ts = &ts[..nt];
        let (slots, ns) = slots_of(ts, true);
        let mut good = [false; 17];
        for (g, s) in good.iter_mut().zip(&slots[..ns]) {
            *g = decide_with(c, &[s.contact(k)]);
        }
        let edges = &self.edges[k as usize];
        for f in 0..ns {
            let i = if f == 0 { 0 } else { edges.below(ts[f - 1]) };
            let j = if f == nt { edges.len() } else { edges.below(ts[f]) };
            if i >= j {
                continue;
            }
            match (f..ns).find(|&s| good[s]) {
                None => return false,
                Some(s) if s > f => {
                    let pass = edges.count(i, j, Slot::open(ts[s - 1], f64::INFINITY));
                    if pass != (j - i) as u64 {
                        return false;
                    }
                }
                Some(_) => {}
            }
        }
        // Vertices with a contact of class k: every occupied box must complete.
        let kinds: [(u8, u8); 2] = if k <= W { [(k, N), (k, S)] } else { [(E, k), (W, k)] };
        self.each_occupied_box(c, &kinds, &mut |_, w| decide_with(c, &w))
    }

    /// Calls `f(box, contacts)` on every box of the slots around the contacts `c` that
    /// holds concave vertices of one of `kinds`, with the contacts of a vertex placed
    /// in the box, until `f` returns false; returns whether it never did.
    fn each_occupied_box(
        &self,
        c: &[(u8, f64, f64)],
        kinds: &[(u8, u8)],
        f: &mut dyn FnMut((usize, Slot, Slot), [(u8, f64, f64); 2]) -> bool,
    ) -> bool {
        let (xt, nx) = thresholds(c, N);
        let (yt, ny) = thresholds(c, E);
        let (xs, nxs) = slots_of(&xt[..nx], false);
        let (ys, nys) = slots_of(&yt[..ny], false);
        for &(ew, ns) in kinds {
            let kd = kind(ew, ns);
            if self.points.len(kd) == 0 {
                continue;
            }
            if !self.points.each_occupied(kd, &xs[..nxs], &ys[..nys], &mut |x, y| f((kd, x, y), [y.contact(ew), x.contact(ns)])) {
                return false;
            }
        }
        true
    }

    /// The contacts of `prefix` (at most four features) and of each `prefix - p` (one
    /// per distinct `p`), and whether `prefix` itself holds. No allocation: this runs
    /// once per prefix of the walks.
    #[allow(clippy::type_complexity)]
    fn with_subs(&self, prefix: &[Feature]) -> (([(u8, f64, f64); 8], usize), Subs, bool) {
        let (c, len) = self.contacts(prefix);
        let mut subs = Subs { c: [([(0u8, 0.0, 0.0); 8], 0); 4], len: 0 };
        for d in (0..prefix.len()).filter(|&d| !prefix[..d].contains(&prefix[d])) {
            let mut rest = [Feature::Edge(0); 4];
            let mut r = 0;
            for (_, &f) in prefix.iter().enumerate().filter(|&(i, _)| i != d) {
                rest[r] = f;
                r += 1;
            }
            subs.c[subs.len] = self.contacts(&rest[..r]);
            subs.len += 1;
        }
        ((c, len), subs, decide(&c[..len]))
    }

    /// The boxes (kind, x slot, y slot) holding the concave vertices `w` that complete
    /// the three features of `prefix` minimally: `prefix + w` holds and no proper
    /// sub-multiset does. With `P` not holding, the proper sub-multisets that can hold
    /// are `P - p + w`, and each is decided per box, like `P + w`.
    pub(crate) fn minimal_vertex_boxes(&self, prefix: &[Feature], out: &mut Vec<(usize, Slot, Slot)>) {
        out.clear();
        let ((c, len), subs, holds) = self.with_subs(prefix);
        if holds {
            return;
        }
        let kinds = [(E, N), (E, S), (W, N), (W, S)];
        self.each_occupied_box(&c[..len], &kinds, &mut |b, w| {
            if decide_with(&c[..len], &w) && subs.iter().all(|(sc, sl)| !decide_with(&sc[..*sl], &w)) {
                out.push(b);
            }
            true
        });
    }

    /// The concave vertices (positions in the concave list, in `from..to`) of `boxes`.
    pub(crate) fn each_vertex_in(
        &self,
        boxes: &[(usize, Slot, Slot)],
        from: usize,
        to: usize,
        f: &mut dyn FnMut(usize) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        for &(kd, x, y) in boxes {
            let tree = &self.points.trees[kd];
            let (p, q) = tree.positions(x);
            tree.each(p, q, Some(y), &mut |id| if (from..to).contains(&id) { f(id) } else { Ok(()) })?;
        }
        Ok(())
    }

    /// How many allowed edges of class `k` at positions `i..j` of the class's lower-end
    /// order complete the three features of `prefix` minimally (see [`LastEdges`]).
    #[cfg(test)]
    pub(crate) fn count_minimal_edges(&self, prefix: &[Feature], k: u8, i: usize, j: usize) -> u64 {
        self.last_edges(prefix).count(k, i, j)
    }

    /// The minimal completions of the three features of `prefix` by one edge, counted
    /// class by class and range by range without visiting an edge.
    pub(crate) fn last_edges(&self, prefix: &[Feature]) -> LastEdges<'_> {
        let ((c, len), subs, holds) = self.with_subs(prefix);
        LastEdges { cut: self, c, len, subs, holds, classes: [None; 4] }
    }

    /// Does `prefix + x` hold while no proper sub-multiset does (`prefix` of three)?
    pub(crate) fn completes_minimally(&self, prefix: &[Feature], x: Feature) -> bool {
        let ((c, len), subs, holds) = self.with_subs(prefix);
        let (cx, lx) = self.model.contacts(x);
        let x = &cx[..lx];
        !holds && decide_with(&c[..len], x) && !subs.iter().any(|(sc, sl)| decide_with(&sc[..*sl], x))
    }

    /// The class and (lower end, upper end) of every edge: the order [`RangeTree`] sorts
    /// each class in.
    pub(crate) fn edge_key(&self, e: usize) -> (u8, f64, f64) {
        self.model.edges[e]
    }

    /// Is every holding four-finger completion of `prefix` (one or two features)
    /// redundant by the rules above?
    pub fn cuts(&self, prefix: &[Feature]) -> bool {
        if prefix.is_empty() || prefix.len() > 2 {
            return false;
        }
        let (c, len) = self.contacts(prefix);
        let mut present = [false; 4];
        for x in &c[..len] {
            present[x.0 as usize] = true;
        }
        let missing: Vec<u8> = (0..4u8).filter(|&k| !present[k as usize]).collect();
        match missing[..] {
            [k] => self.all_complete(&c[..len], k),
            [k1, k2] => {
                let (a, b) = if self.providers[k1 as usize].len() <= self.providers[k2 as usize].len() {
                    (k1, k2)
                } else {
                    (k2, k1)
                };
                if self.providers[a as usize].len() > Self::FEW {
                    return false;
                }
                let distinct: &[Feature] = if prefix.len() == 2 && prefix[0] == prefix[1] { &prefix[..1] } else { prefix };
                distinct.iter().any(|&p| {
                    self.providers[a as usize].iter().all(|&x1| {
                        let (cx, lx) = self.model.contacts(x1);
                        if cx[..lx].iter().any(|x| x.0 == b) {
                            let mut fs = [Feature::Edge(0); 3];
                            fs[..prefix.len()].copy_from_slice(prefix);
                            fs[prefix.len()] = x1;
                            let (c3, l3) = self.contacts(&fs[..prefix.len() + 1]);
                            decide(&c3[..l3])
                        } else {
                            let (c2, l2) = self.contacts(&[p, x1]);
                            self.all_complete(&c2[..l2], b)
                        }
                    })
                })
            }
            _ => false,
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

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
                let v = (0..base.len()).map(|i| base.vertex(i).map(|x| x * 0.7 + 123.456)).collect();
                Polygon::new(v).unwrap()
            };
            let model = RectModel::new(&part).unwrap();
            let mut pool: Vec<Feature> = (0..part.len()).flat_map(|e| [Feature::Edge(e), Feature::Edge(e)]).collect();
            pool.extend(part.concave_vertices().into_iter().map(Feature::Vertex));
            let coords: Vec<f64> = (0..part.len()).flat_map(|i| part.vertex(i)).collect();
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
                                let (a, b) = part.edge(e);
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
}

#[cfg(test)]
mod coordinate_tests {
    use super::{certainly_apart, placed_coordinate};
    use num_rational::BigRational;
    use rand::{Rng, SeedableRng};

    /// The placed coordinate's bound against exact rationals: wherever two coordinates
    /// are certified apart, the exact values compare as the doubles do. The other
    /// coordinate is the double itself, its neighbours a few ulps away, and on parts
    /// where `a` and `t (b - a)` nearly cancel (the error is many ulps of the result).
    #[test]
    fn certified_coordinates_compare_as_the_exact_ones() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let exact = |x: f64| BigRational::from_float(x).unwrap();
        let (mut certified, mut near) = (0, 0);
        for k in 0..20_000 {
            let a: f64 = rng.gen_range(-1e3..1e3);
            let t: f64 = rng.gen_range(0.0..1.0);
            // Every other case: b chosen so that a + t (b - a) is near zero.
            let b = if k % 2 == 0 { rng.gen_range(-1e3..1e3) } else { a - a / t + rng.gen_range(-1e-9..1e-9) };
            let Some((p, e)) = placed_coordinate(a, b, t) else { continue };
            let want = exact(a) + exact(t) * (exact(b) - exact(a));
            // The double itself, its neighbours up to 40 ulps away, and points a few
            // bounds away.
            let mut qs = vec![p, p + 2.0 * e, p - 2.0 * e, p + 1.01 * e, p - 1.01 * e];
            let (mut up, mut down) = (p, p);
            for _ in 0..40 {
                up = up.next_up();
                down = down.next_down();
                qs.extend([up, down]);
            }
            for q in qs {
                if certainly_apart(p, e, q, 0.0) {
                    certified += 1;
                    near += ((p - q).abs() < 64.0 * f64::EPSILON * (1.0 + p.abs())) as usize;
                    assert_eq!(p < q, want < exact(q), "a {a:e} b {b:e} t {t:e}: {p:e} against {q:e}");
                }
            }
        }
        assert!(certified > 10_000 && near > 1_000, "{certified} {near}");
    }
}

#[cfg(test)]
mod routine_tests {
    use super::tests::{multisets, random_rectilinear};
    use super::*;
    use crate::enumerate::form_polygon::{count_form_polygon, FormOptions};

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
                assert_eq!(count_form_polygon(&part, fast), count_form_polygon(&part, looped), "seed {seed}");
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
}
