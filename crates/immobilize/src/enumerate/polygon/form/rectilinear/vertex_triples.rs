//! Three concave vertices on a rectilinear polygon: boxes of vertex points counted and
//! listed per slot of the contacts' coordinates.

use crate::enumerate::polygon::combination::rectilinear::{decide, VertexContacts, E, N, S, W};
use crate::part::Feature;
use crate::search::range_tree::RangeTree;
use crate::search::slot::{pair_slots, Slot};
use super::{RectModel, TripleRoutine};

/// Counts of points in boxes of slots: a 2-D prefix table over the ranks of the distinct
/// coordinates, O(1) per box.
struct BoxCounts {
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// `prefix[i * (ys.len() + 1) + j]`: points with x rank below `i` and y rank below `j`.
    prefix: Vec<u32>,
}

impl BoxCounts {
    pub(crate) fn new(points: &[(f64, f64)]) -> BoxCounts {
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

    pub(crate) fn count(&self, x: Slot, y: Slot) -> u64 {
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
pub(crate) struct KindPoints {
    pub(crate) trees: [RangeTree; 4],
    tables: Option<[BoxCounts; 4]>,
}

impl KindPoints {
    /// Tables beyond this many entries in all are not built (counts then come from the
    /// merge-sort trees).
    pub(crate) const TABLE_ENTRIES: usize = 1 << 24;

    pub(crate) fn new(vertices: &[(usize, VertexContacts)], table_entries: usize) -> KindPoints {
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

    pub(crate) fn len(&self, k: usize) -> usize {
        self.trees[k].len()
    }

    /// Calls `f(x, y)` for the boxes of the grid `xs` times `ys` (x outer) that hold a
    /// vertex of kind `k`, until `f` returns false; false then. With tables, the ranks
    /// of each slot are searched once per grid, not once per box.
    pub(crate) fn each_occupied(&self, k: usize, xs: &[Slot], ys: &[Slot], f: &mut dyn FnMut(Slot, Slot) -> bool) -> bool {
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
    pub(crate) fn count(&self, k: usize, x: Slot, y: Slot) -> u64 {
        match &self.tables {
            Some(t) => t[k].count(x, y),
            None => {
                let (p, q) = self.trees[k].positions(x);
                self.trees[k].count(p, q, y)
            }
        }
    }
}

/// The contacts of the sub-multisets `prefix - p` of [`RectCut::with_subs`].
pub(crate) struct Subs {
    pub(crate) c: [([(u8, f64, f64); 8], usize); 4],
    pub(crate) len: usize,
}

impl Subs {
    pub(crate) fn iter(&self) -> impl Iterator<Item = &([(u8, f64, f64); 8], usize)> {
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
pub(crate) fn kind(ew: u8, ns: u8) -> usize {
    (ew as usize - E as usize) * 2 + (ns as usize - N as usize)
}

impl RectVertexTriples {
    pub fn new(m: &RectModel, include_redundant: bool) -> RectVertexTriples {
        Self::with_tables(m, include_redundant, KindPoints::TABLE_ENTRIES)
    }

    pub(crate) fn with_tables(m: &RectModel, include_redundant: bool, table_entries: usize) -> RectVertexTriples {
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
