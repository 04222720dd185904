//! Candidate generation by angular ranges: the combination types that contain a concave
//! vertex (and the four-edge types no faster routine covers) without visiting every
//! multiset.
//!
//! A combination can only be in form closure if its force directions (the inward
//! normals) positively span the plane, that is, if every circular gap between
//! consecutive normals is shorter than a half-turn. Every normal of a polygon is the
//! normal of one of its `n` edges (a concave vertex contributes the normals of its two
//! edges), so one exact angular sort of the edges answers every question the walk asks:
//!
//! - the edges whose normal lies in the open half-turn after a given normal form one
//!   contiguous range of the sorted order (`half`), and those in the open half-turn
//!   before it another (`back`), found by binary search once per edge;
//! - the fixed normals `F` of the vertices of a combination leave at most one gap of a
//!   half-turn or more, from normal `s` counter-clockwise to normal `t`. Listed in the
//!   sorted order that starts just after `s`, the edges of the combination that lie in
//!   the gap must step from `s` to `t` with every step shorter than a half-turn. So the
//!   next edge is confined to the range after the previous one (`half` of it), and the
//!   last one needed to the range before `t` (`back` of `t`); once the chain reaches that
//!   range the gap is closed and later edges are free;
//! - when only vertices remain to be chosen, some remaining vertex must have a normal in
//!   each of the two half-turns next to the gap, a range-maximum query over the sorted
//!   order (`vmax`).
//!
//! Minimal combinations are found size by size: a prefix that already contains an
//! admitted combination is cut (every completion is redundant), and a candidate with an
//! admitted proper sub-multiset is redundant without any test, since form closure is
//! monotone in the fingers. On rectilinear parts, prefixes of one or two features whose
//! holding completions all contain a smaller holding combination are cut as well
//! ([`super::rectilinear::cut::RectCut`], from the classes the prefix misses and their providers), and the last
//! vertex (and, when counting, the last edge) comes from its slots. Only the remaining
//! candidates go to the exact decision of
//! [`crate::enumerate::polygon::combination`]. Every cut is a proof; the tests compare the result with the
//! plain candidate loop and with the brute-force reference on every run.
//!
//! Order of the vertex-first walks: vertices in index order, then edges in the angular
//! order that starts at the gap. A type with a single edge and three vertices is walked
//! edge first, so that the vertex cuts apply.

use crate::enumerate::polygon::combination::{NormalTable, CIRCUIT, NEG, NONPARALLEL, POS};
use crate::part::{Feature, Polygon};
use crate::search::angular::{AngularIndex, Frame, Gap};
use super::admitted::{contains_admitted, key, ExtMap, KeySet};
use super::item_table::ItemTable;
use super::rectilinear::cut::RectCut;

/// What is known about a completed candidate when it reaches the leaf.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Leaf {
    /// Nothing: decide it exactly.
    Undecided,
    /// Not redundant: minimal if the exact test admits it.
    NotRedundant,
    /// Admitted and redundant.
    Redundant,
    /// Admitted and minimal.
    Minimal,
    /// This many admitted minimal candidates of the candidate's type (counting only).
    Counted(u64),
}

/// Which last edges make a prefix's candidate redundant: those that complete a proper
/// sub-multiset of the prefix to a minimal admitted combination (a prefix containing one
/// itself makes every candidate redundant).
struct Redundancy {
    all: bool,
    /// Bit `j`: the candidate with the `j`-th edge of the range is redundant.
    marks: Vec<u64>,
}

impl Redundancy {
    pub(crate) fn new(w: &Walker<'_>, prefix: &[Feature], fr: &Frame, lo: usize, len: usize) -> Redundancy {
        let mut r = Redundancy { all: false, marks: Vec::new() };
        if w.admitted.is_empty() {
            return r;
        }
        let (p, k) = Walker::sorted(prefix);
        let p = &p[..k];
        if contains_admitted(p, w.admitted, true) {
            r.all = true;
            return r;
        }
        let full = (1u32 << k) - 1;
        let mut sub = [Feature::Edge(0); 4];
        for mask in 1..full {
            let mut l = 0;
            for (i, &f) in p.iter().enumerate() {
                if mask >> i & 1 == 1 {
                    sub[l] = f;
                    l += 1;
                }
            }
            if let Some(zs) = w.ext.get(&key(&sub[..l])) {
                for &z in zs {
                    let rot = w.idx.rot(fr, z as usize);
                    if rot >= lo && rot < lo + len {
                        if r.marks.is_empty() {
                            r.marks = vec![0; len.div_ceil(64)];
                        }
                        r.marks[(rot - lo) / 64] |= 1 << ((rot - lo) % 64);
                    }
                }
            }
        }
        r
    }

    fn state(&self, j: usize) -> Leaf {
        if self.all || self.marks.get(j / 64).is_some_and(|m| m >> (j % 64) & 1 == 1) {
            Leaf::Redundant
        } else {
            Leaf::Minimal
        }
    }
}

/// The circuits inside a candidate's prefix, from the bit tables, and the table rows
/// its last feature is read against.
struct Prefix<'t> {
    it: [usize; 8],
    k: usize,
    cov: u32,
    neg: bool,
    pos: bool,
    nonpar: bool,
    rows: [&'t [u8]; 28],
    rbits: [u32; 28],
    nr: usize,
    prow: [&'t [u8]; 8],
}

impl<'t> Prefix<'t> {
    pub(crate) fn new(w: &Walker<'_>, tab: &'t ItemTable, cur: &[Feature]) -> Prefix<'t> {
        let n = w.part.len();
        let mut it = [0usize; 8];
        let mut k = 0;
        for f in cur.iter() {
            match *f {
                Feature::Edge(i) => {
                    it[k] = w.idx.rank[i];
                    k += 1;
                }
                Feature::Vertex(v) => {
                    let c = w.idx.cv_index[v] as usize;
                    it[k] = n + 2 * c;
                    it[k + 1] = n + 2 * c + 1;
                    k += 2;
                }
            }
        }
        let mut p = Prefix {
            it,
            k,
            cov: 0,
            neg: false,
            pos: false,
            nonpar: false,
            rows: [&[]; 28],
            rbits: [0; 28],
            nr: 0,
            prow: [&[]; 8],
        };
        for i in 0..k {
            p.prow[i] = tab.pair_row(it[i]);
            for j in i + 1..k {
                if it[i] == it[j] {
                    continue;
                }
                let b = p.prow[i][it[j]];
                p.nonpar |= b & NONPARALLEL != 0;
                if b & CIRCUIT != 0 {
                    p.cov |= 1 << i | 1 << j;
                    p.neg |= b & NEG != 0;
                    p.pos |= b & POS != 0;
                }
                let row = tab.row(it[i], it[j]);
                for l in j + 1..k {
                    let t = row[it[l]];
                    if t & CIRCUIT != 0 {
                        p.cov |= 1 << i | 1 << j | 1 << l;
                        p.neg |= t & NEG != 0;
                        p.pos |= t & POS != 0;
                    }
                }
                p.rows[p.nr] = row;
                p.rbits[p.nr] = 1 << i | 1 << j;
                p.nr += 1;
            }
        }
        p
    }

    /// Adds the circuits that use item `z` (bit `zbit`) and prefix items only.
    #[inline]
    fn with(&self, z: usize, zbit: u32, acc: &mut (u32, bool, bool, bool)) {
        for q in 0..self.nr {
            let t = self.rows[q][z];
            if t & CIRCUIT != 0 {
                acc.0 |= self.rbits[q] | zbit;
                acc.1 |= t & NEG != 0;
                acc.2 |= t & POS != 0;
            }
        }
        for i in 0..self.k {
            let b = self.prow[i][z];
            acc.3 |= b & NONPARALLEL != 0;
            if b & CIRCUIT != 0 {
                acc.0 |= 1 << i | zbit;
                acc.1 |= b & NEG != 0;
                acc.2 |= b & POS != 0;
            }
        }
    }
}

/// The normals (edge indices) a feature contributes.
pub fn directions(part: &Polygon, f: Feature, out: &mut Vec<usize>) {
    match f {
        Feature::Edge(i) => out.push(i),
        Feature::Vertex(v) => {
            out.push((v + part.len() - 1) % part.len());
            out.push(v);
        }
    }
}

/// One admitted candidate of a walk: a sorted multiset.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub features: [Feature; 4],
    pub len: u8,
    pub redundant: bool,
}

impl Hit {
    pub fn features(&self) -> &[Feature] {
        &self.features[..self.len as usize]
    }
}

/// The walk plans of combinations of `k` fingers with at least four wrenches, as
/// (vertices, edges), in output order.
pub fn plans(k: usize) -> &'static [(usize, usize)] {
    match k {
        2 => &[(2, 0)],
        3 => &[(1, 2), (2, 1), (3, 0)],
        4 => &[(0, 4), (1, 3), (2, 2), (3, 1), (4, 0)],
        _ => &[],
    }
}

/// Runs the walks of one plan, one first choice at a time.
pub struct Walker<'a> {
    pub part: &'a Polygon,
    pub table: &'a NormalTable<'a>,
    pub idx: &'a AngularIndex,
    /// Minimal admitted multisets of the smaller sizes.
    pub admitted: &'a KeySet,
    pub include_redundant: bool,
    /// The bit tables, when the part is small enough to hold them.
    pub items: Option<&'a ItemTable>,
    /// Extensions of the minimal admitted multisets (see [`ExtMap`]).
    pub ext: &'a ExtMap,
    /// Count the candidates instead of listing them.
    pub count_only: bool,
    /// The edges that may carry fingers.
    pub allowed: &'a [bool],
    /// Rectilinear parts, four-finger plans: the cut of [`RectCut`] on short prefixes,
    /// and its counts of the last feature.
    pub rect_cut: Option<&'a RectCut<'a>>,
    /// With `rect_cut`: per sorted position, the allowed edges of its direction before it
    /// ([`AngularIndex::allowed_before`]).
    pub rect_positions: Option<&'a [usize]>,
}

/// What one first choice of a walk found.
#[derive(Default)]
pub struct Found {
    pub hits: Vec<Hit>,
    /// With `count_only`: admitted candidates by the number of edges carrying two fingers.
    pub counts: [u64; 3],
}

impl Walker<'_> {
    /// How many first choices the plan has (each is one unit of work).
    pub fn firsts(&self, nv: usize, ne: usize) -> usize {
        Self::plan_firsts(self.part.len(), self.idx.cv.len(), self.items.is_some(), nv, ne)
    }

    /// [`Walker::firsts`] from the sizes alone: `n` edges, `m` concave vertices, and
    /// whether the bit tables exist.
    pub fn plan_firsts(n: usize, m: usize, tables: bool, nv: usize, ne: usize) -> usize {
        if nv == 0 || (nv == 3 && ne == 1 && !tables) {
            n
        } else {
            m
        }
    }

    /// The admitted candidates of plan (nv, ne) whose first choice is `first`.
    pub fn run_first(&self, nv: usize, ne: usize, first: usize) -> Found {
        let mut found = Found::default();
        let mut cur: Vec<Feature> = Vec::with_capacity(4);
        let mut dirs: Vec<usize> = Vec::with_capacity(8);
        let cut = |c: &[Feature]| self.cut(c);
        let mut leaf = |c: &[Feature], state: Leaf| self.leaf(c, state, &mut found);
        if nv == 0 {
            // Four edges; `first` is a sorted position: the smallest-angle edge.
            let e1 = self.idx.order[first];
            if !self.allowed[e1] {
                return found;
            }
            let fr = self.idx.frame_from_edge(e1);
            cur.push(Feature::Edge(e1));
            self.walk_edges(&fr, &mut cur, ne - 1, first, Some(first), false, fr.end0, &cut, &mut leaf);
        } else if self.edge_first(nv, ne) {
            // Edge first, so that the vertex cuts apply.
            if !self.allowed[first] {
                return found;
            }
            cur.push(Feature::Edge(first));
            dirs.push(first);
            if self.idx.vertices_may_close(self.idx.gap(self.table, &dirs), None) {
                self.vertices(&mut cur, &mut dirs, 0, self.idx.cv.len(), nv, 0, &cut, &mut leaf);
            }
        } else {
            self.vertices(&mut cur, &mut dirs, first, first + 1, nv, ne, &cut, &mut leaf);
        }
        found
    }

    /// Three vertices and an edge: vertices first (the edge then comes from the bit
    /// tables) on parts small enough for the tables, else the edge first, so that the
    /// vertex cuts bound the cubic number of vertex triples.
    fn edge_first(&self, nv: usize, ne: usize) -> bool {
        nv == 3 && ne == 1 && self.items.is_none()
    }

    /// Chooses `rv` more vertices (the next from `cv[from..to]`), then `ne` edges.
    #[allow(clippy::too_many_arguments)]
    fn vertices(
        &self,
        cur: &mut Vec<Feature>,
        dirs: &mut Vec<usize>,
        from: usize,
        to: usize,
        rv: usize,
        ne: usize,
        cut: &dyn Fn(&[Feature]) -> bool,
        leaf: &mut dyn FnMut(&[Feature], Leaf),
    ) {
        if rv == 1 && ne == 0 {
            if let Some(rc) = self.rect_cut.filter(|_| !self.include_redundant) {
                // Rectilinear parts: the minimal completions from the boxes of slots.
                let mut boxes = Vec::new();
                rc.minimal_vertex_boxes(cur, &mut boxes);
                let mut ids = Vec::new();
                rc.each_vertex_in(&boxes, from, to, &mut |id| Ok(ids.push(id))).expect("collecting");
                ids.sort_unstable();
                for ci in ids {
                    cur.push(Feature::Vertex(self.idx.cv[ci]));
                    leaf(cur, Leaf::Minimal);
                    cur.pop();
                }
                return;
            }
            if let Some(tab) = self.items {
                return self.last_vertex(tab, cur, from, to, leaf);
            }
        }
        for ci in from..to {
            let v = self.idx.cv[ci];
            cur.push(Feature::Vertex(v));
            let nd = dirs.len();
            directions(self.part, Feature::Vertex(v), dirs);
            let gap = self.idx.gap(self.table, dirs);
            if rv == 1 {
                if ne == 0 {
                    if gap == Gap::Spans {
                        leaf(cur, Leaf::Undecided);
                    }
                } else if !cut(cur) {
                    let fr = self.idx.frame(gap);
                    self.walk_edges(&fr, cur, ne, fr.lower, None, fr.covered, fr.end0, cut, leaf);
                }
            } else if !cut(cur) && (ne > 0 || self.idx.vertices_may_close(gap, Some(ci))) {
                self.vertices(cur, dirs, ci + 1, self.idx.cv.len(), rv - 1, ne, cut, leaf);
            }
            dirs.truncate(nd);
            cur.pop();
        }
    }

    /// Appends `r` more edges to `cur` in the frame's order (an edge at most twice),
    /// calling `leaf` on each completed multiset whose normals can span (with `true`
    /// when the bit tables have already admitted it), and cutting prefixes for which
    /// `cut` holds.
    #[allow(clippy::too_many_arguments)]
    fn walk_edges(
        &self,
        fr: &Frame,
        cur: &mut Vec<Feature>,
        r: usize,
        from: usize,
        last: Option<usize>,
        covered: bool,
        end: usize,
        cut: &dyn Fn(&[Feature]) -> bool,
        leaf: &mut dyn FnMut(&[Feature], Leaf),
    ) {
        let idx = self.idx;
        let hi = if covered { self.part.len() } else { end };
        let lo = if !covered && r == 1 { from.max(fr.threshold) } else { from };
        if r == 1 && self.count_only && !self.include_redundant {
            if let Some(rc) = self.rect_cut {
                return self.count_last_edges(rc, fr, cur, lo, hi, last, leaf);
            }
        }
        if r == 1 {
            if let Some(tab) = self.items {
                return self.last_edge(tab, fr, cur, lo, hi, last, leaf);
            }
        }
        if r == 1 && hi.saturating_sub(lo) > 32 {
            // The last edge of a long range: redundancy from the extension lists, then
            // the exact test (short ranges look their candidates up one by one).
            let red = Redundancy::new(self, cur, fr, lo, hi - lo);
            for rot in lo..hi {
                let x = idx.edge_at(fr, rot);
                if (last == Some(rot) && Self::twice(cur, x)) || !self.allowed[x] {
                    continue;
                }
                cur.push(Feature::Edge(x));
                let state = match red.state(rot - lo) {
                    Leaf::Redundant => Leaf::Redundant,
                    _ => Leaf::NotRedundant,
                };
                leaf(cur, state);
                cur.pop();
            }
            return;
        }
        for rot in lo..hi {
            let x = idx.edge_at(fr, rot);
            if (last == Some(rot) && Self::twice(cur, x)) || !self.allowed[x] {
                continue;
            }
            let now_covered = covered || rot >= fr.threshold;
            cur.push(Feature::Edge(x));
            if r == 1 {
                leaf(cur, Leaf::Undecided);
            } else if !cut(cur) {
                let next_end = if now_covered { self.part.len() } else { idx.end_of(fr, x) };
                self.walk_edges(fr, cur, r - 1, rot, Some(rot), now_covered, next_end, cut, leaf);
            }
            cur.pop();
        }
    }

    /// The last vertex of a vertex-only candidate: the bit tables rule out all but the
    /// candidates whose circuits cover every normal with torque sums of both signs or
    /// none; those get the exact decision (it adds the rank test).
    fn last_vertex(
        &self,
        tab: &ItemTable,
        cur: &mut Vec<Feature>,
        from: usize,
        to: usize,
        leaf: &mut dyn FnMut(&[Feature], Leaf),
    ) {
        let n = self.part.len();
        let pre = Prefix::new(self, tab, cur);
        let k = pre.k;
        let (b1, b2) = (1u32 << k, 1u32 << (k + 1));
        let all = (b2 << 1) - 1;
        for ci in from..to {
            let (z1, z2) = (n + 2 * ci, n + 2 * ci + 1);
            let mut acc = (pre.cov, pre.neg, pre.pos, pre.nonpar);
            pre.with(z1, b1, &mut acc);
            pre.with(z2, b2, &mut acc);
            let pz = tab.pair_row(z1)[z2];
            acc.3 |= pz & NONPARALLEL != 0;
            if pz & CIRCUIT != 0 {
                acc.0 |= b1 | b2;
                acc.1 |= pz & NEG != 0;
                acc.2 |= pz & POS != 0;
            }
            let row = tab.row(z1, z2);
            for i in 0..k {
                let t = row[pre.it[i]];
                if t & CIRCUIT != 0 {
                    acc.0 |= 1 << i | b1 | b2;
                    acc.1 |= t & NEG != 0;
                    acc.2 |= t & POS != 0;
                }
            }
            let (c, ng, ps, np) = acc;
            if c == all && np && ng == ps {
                cur.push(Feature::Vertex(self.idx.cv[ci]));
                leaf(cur, Leaf::Undecided);
                cur.pop();
            }
        }
    }

    /// Rectilinear parts, counting: the minimal completions of `cur` by one edge of the
    /// rotated range `lo..hi`, class by class from [`RectCut::last_edges`] (the
    /// edges of one direction are ordered as in its trees), without visiting them. The
    /// previous edge again (`last`) is a type of its own.
    #[allow(clippy::too_many_arguments)]
    fn count_last_edges(
        &self,
        rc: &RectCut,
        fr: &Frame,
        cur: &mut Vec<Feature>,
        lo: usize,
        hi: usize,
        last: Option<usize>,
        leaf: &mut dyn FnMut(&[Feature], Leaf),
    ) {
        let idx = self.idx;
        let n = self.part.len();
        let pos = self.rect_positions.expect("rectilinear positions");
        let mut total = 0;
        let mut last_edges = rc.last_edges(cur);
        let mut rot = lo;
        while rot < hi {
            // One block of equal directions (one class) at a time.
            let p = (rot + fr.start) % n;
            let (cs, cl) = (idx.cstart[p], idx.clen[p]);
            let len = (cs + cl - p).min(hi - rot);
            let (first, end) = (p, p + len);
            let k = rc.edge_key(idx.order[first]).0;
            let (i, j) = (pos[first], pos[end - 1] + self.allowed[idx.order[end - 1]] as usize);
            total += last_edges.count(k, i, j);
            rot += len;
        }
        if let Some(l) = last.filter(|&l| (lo..hi).contains(&l)) {
            let x = idx.edge_at(fr, l);
            if self.allowed[x] && rc.completes_minimally(cur, Feature::Edge(x)) {
                total -= 1;
                if !Self::twice(cur, x) {
                    cur.push(Feature::Edge(x));
                    leaf(cur, Leaf::Counted(1));
                    cur.pop();
                }
            }
        }
        if total > 0 {
            cur.push(Feature::Edge(usize::MAX));
            leaf(cur, Leaf::Counted(total));
            cur.pop();
        }
    }

    /// Is edge `x` already on `cur` twice (the last two entries)?
    fn twice(cur: &[Feature], x: usize) -> bool {
        let l = cur.len();
        l >= 2 && cur[l - 2] == Feature::Edge(x)
    }

    /// The last edge of a candidate from the bit tables: the circuits inside the prefix
    /// once, then per edge only those that use it.
    #[allow(clippy::too_many_arguments)]
    fn last_edge(
        &self,
        tab: &ItemTable,
        fr: &Frame,
        cur: &mut Vec<Feature>,
        lo: usize,
        hi: usize,
        last: Option<usize>,
        leaf: &mut dyn FnMut(&[Feature], Leaf),
    ) {
        if lo >= hi {
            return;
        }
        let n = self.part.len();
        let pre = Prefix::new(self, tab, cur);
        let k = pre.k;
        let zbit = 1u32 << k;
        let all = (zbit << 1) - 1;
        let len = hi - lo;
        // Per position of the range: covered normals and the NEG | POS | NONPARALLEL bits
        // of the circuits and pairs that use the last edge, one pass per table row.
        // On the heap, as long as the range: zeroing two stack arrays of MAX_ITEMS entries
        // cost more than the rest of a short range's work.
        let mut scratch = vec![0u32; 2 * len];
        let (cov, fl) = scratch.split_at_mut(len);
        let first = lo + fr.start;
        let first = if first >= n { first - n } else { first };
        let split = (n - first).min(len);
        let pieces = [(first, 0, split), (0, split, len - split)];
        for q in 0..pre.nr {
            let (row, rb) = (pre.rows[q], pre.rbits[q] | zbit);
            for &(src, dst, l) in &pieces {
                for (j, &t) in row[src..src + l].iter().enumerate() {
                    let m = ((t & CIRCUIT) as u32).wrapping_neg();
                    cov[dst + j] |= m & rb;
                    fl[dst + j] |= (t & (NEG | POS)) as u32;
                }
            }
        }
        for i in 0..k {
            let (row, rb) = (pre.prow[i], 1u32 << i | zbit);
            for &(src, dst, l) in &pieces {
                for (j, &t) in row[src..src + l].iter().enumerate() {
                    let m = ((t & CIRCUIT) as u32).wrapping_neg();
                    cov[dst + j] |= m & rb;
                    fl[dst + j] |= (t & (NEG | POS | NONPARALLEL)) as u32;
                }
            }
        }
        let base = (((pre.neg as u8) * NEG) | ((pre.pos as u8) * POS) | ((pre.nonpar as u8) * NONPARALLEL)) as u32;
        let want = (NEG | POS | NONPARALLEL) as u32;
        let red = Redundancy::new(self, cur, fr, lo, len);
        for j in 0..len {
            if (cov[j] | pre.cov) != all || (fl[j] | base) & want != want {
                continue;
            }
            let rot = lo + j;
            let z = self.idx.edge_at(fr, rot);
            if (last == Some(rot) && Self::twice(cur, z)) || !self.allowed[z] {
                continue;
            }
            cur.push(Feature::Edge(z));
            leaf(cur, red.state(j));
            cur.pop();
        }
    }

    fn sorted(c: &[Feature]) -> ([Feature; 4], usize) {
        let mut s = [Feature::Edge(0); 4];
        s[..c.len()].copy_from_slice(c);
        s[..c.len()].sort_unstable();
        (s, c.len())
    }

    /// A prefix that already contains an admitted combination has only redundant
    /// completions (cut unless they are wanted).
    fn cut(&self, c: &[Feature]) -> bool {
        if self.include_redundant || c.len() < 2 {
            return false;
        }
        let (s, len) = Self::sorted(c);
        contains_admitted(&s[..len], self.admitted, true) || self.rect_cut.is_some_and(|r| r.cuts(c))
    }

    fn leaf(&self, c: &[Feature], state: Leaf, found: &mut Found) {
        let (s, len) = Self::sorted(c);
        let ms = &s[..len];
        let redundant = match state {
            Leaf::Counted(k) => {
                found.counts[ms.windows(2).filter(|w| w[0] == w[1]).count()] += k;
                return;
            }
            Leaf::Redundant => true,
            Leaf::Minimal => false,
            Leaf::NotRedundant => {
                if !self.table.admits(ms) {
                    return;
                }
                false
            }
            Leaf::Undecided => {
                // Monotone: a superset of an admitted combination is admitted.
                let r = contains_admitted(ms, self.admitted, false);
                if !r && !self.table.admits(ms) {
                    return;
                }
                r
            }
        };
        if redundant && !self.include_redundant {
            return;
        }
        if self.count_only {
            found.counts[ms.windows(2).filter(|w| w[0] == w[1]).count()] += 1;
        } else {
            found.hits.push(Hit { features: s, len: len as u8, redundant });
        }
    }
}
