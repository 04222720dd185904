//! A concave vertex with two edges (thesis section 3.3.2) as sorted-list products, and
//! pairs of concave vertices (3.3.3), on a rectilinear polygon.

use crate::enumerate::polygon::combination::rectilinear::{Span, VertexContacts, E, N};
use crate::part::Feature;
use super::{side, Endpoints, RectClasses, RectModel, TripleRoutine};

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
