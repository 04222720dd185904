//! Two concave vertices with an edge (thesis section 3.3.4) on a rectilinear polygon: the
//! edges that complete a pair of vertices are slot runs of the merge-sort trees of the
//! edge classes.

use crate::enumerate::polygon::combination::rectilinear::{decide, VertexContacts, W};
use crate::part::Feature;
use crate::search::range_tree::RangeTree;
use crate::search::slot::Slot;
use super::{RectClasses, RectModel, TripleRoutine};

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
