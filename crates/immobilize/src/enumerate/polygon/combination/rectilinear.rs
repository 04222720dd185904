//! Form closure of any combination of fingers on a rectilinear polygon, decided from
//! coordinate comparisons alone (no wrench arithmetic): [`RectModel`], the decision the
//! rectilinear routines of the enumeration (thesis section 3.3) are built on, and the
//! placements it gives for witnesses.

use crate::part::{Feature, Polygon};

/// An edge with its open coordinate interval along its own direction.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Span {
    pub(crate) lo: f64,
    pub(crate) hi: f64,
    pub(crate) edge: usize,
}

/// The class (0 = E, 1 = W, 2 = N, 3 = S) of edge `i` of a rectilinear part and its
/// open interval along its own direction (y for E and W, x for N and S).
pub(crate) fn edge_class(part: &Polygon, i: usize) -> (u8, Span) {
    let sigma = part.sigma();
    let (a, b) = part.working_edge(i);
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

pub(crate) const E: u8 = 0;

pub(crate) const W: u8 = 1;

pub(crate) const N: u8 = 2;

pub(crate) const S: u8 = 3;

/// A concave vertex's contacts: E/W class, y, N/S class, x.
pub(crate) type VertexContacts = (u8, f64, u8, f64);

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
    pub(crate) edges: Vec<(u8, f64, f64)>,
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
            let [x, y] = part.working_vertex(v);
            vertices[v] = Some((ew, y, ns, x));
        }
        Some(RectModel { edges, vertices })
    }

    /// The contacts of feature `f` (class, lower end, upper end) and how many there are:
    /// one for an edge, two for a vertex.
    #[inline]
    pub(crate) fn contacts(&self, f: Feature) -> ([(u8, f64, f64); 2], usize) {
        match f {
            Feature::Edge(e) => ([self.edges[e]; 2], 1),
            Feature::Vertex(v) => {
                let (kew, y, kns, x) = self.vertices[v].expect("a concave vertex");
                ([(kew, y, y), (kns, x, x)], 2)
            }
        }
    }

    /// Per edge: (lower end, upper end) of its interval, the order of the edges of one
    /// class in the trees of the rectilinear cut of the walks (and so in their angular
    /// order).
    pub fn ties(&self) -> Vec<(f64, f64)> {
        self.edges.iter().map(|&(_, lo, hi)| (lo, hi)).collect()
    }

    /// The concave vertices with their contacts, in index order.
    pub(crate) fn concave(&self) -> Vec<(usize, VertexContacts)> {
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
    /// fingers at parameter `ts[i]` of `part.working_edge(e)` (exact doubles, the records' `t`),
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
                let (a, b) = part.working_edge(e);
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
pub(crate) fn decide(c: &[(u8, f64, f64)]) -> bool {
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
pub(crate) fn decide_with(base: &[(u8, f64, f64)], extra: &[(u8, f64, f64)]) -> bool {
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
