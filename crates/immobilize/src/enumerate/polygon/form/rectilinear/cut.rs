//! The cut of the four-finger walks on rectilinear parts: prefixes of one or two features
//! whose holding completions all contain a smaller holding combination ([`RectCut`]),
//! and the last vertex (and, when counting, the last edge) from its slots.

use crate::enumerate::polygon::combination::rectilinear::{decide, decide_with, E, N, S, W};
use crate::part::Feature;
use crate::search::range_tree::RangeTree;
use crate::search::slot::{slots_of, Slot};
use super::vertex_triples::{kind, KindPoints, Subs};
use super::{RectClasses, RectModel};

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
    pub(crate) fn contacts(&self, fs: &[Feature]) -> ([(u8, f64, f64); 8], usize) {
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
