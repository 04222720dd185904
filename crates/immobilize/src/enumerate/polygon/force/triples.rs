//! The pair and triple search of the force-closure enumeration: extreme rays of the
//! wrenches a pair cannot resist, and the third features that break every ray, found by
//! translate groups and bit masks (see the module [`super`]).

use std::collections::HashSet;

use crate::closure::positive_span::{sides, SpanPredicates};
use crate::grasp::Grasp;
use crate::kernel::{cross3, Approx, Dyadic, ExactParam, Sign};
use crate::part::{Feature, Polygon};
use super::decide::{closes, padded, sort_fingers, witness, Sel};
use super::table::{wrap, Arc, Group, Table, PER};
use super::table::{ANGLE_MARGIN, TORQUE_MARGIN};

/// Options of the force-closure enumeration.
#[derive(Clone, Debug)]
pub struct ForceOptions {
    /// The friction coefficient, `>= 0` (validated by the caller).
    pub mu: ExactParam,
    /// 2 or 3.
    pub max_fingers: usize,
    pub include_redundant: bool,
    /// Build witnesses (counting does not need them).
    pub witnesses: bool,
    /// `false` decides every candidate multiset with the exact check of a placement
    /// search-free test (the brute-force baseline): no classes, no gap cuts.
    pub fast_routines: bool,
}

/// An extreme ray of the cone of wrenches that a pair of features cannot resist: a
/// wrench `s = +-(g_i x g_j)` with `s . g >= 0` for every corner g of the pair.
struct Ray {
    /// `s` in doubles, largest component 1.
    f: [f64; 3],
    /// `s` with rigorous error bounds (the filter before the exact sign).
    approx: [Approx; 3],
    gi: usize,
    gj: usize,
    neg: bool,
    exact: Option<[Dyadic; 3]>,
}

impl Ray {
    fn exact(&mut self, t: &Table) -> &[Dyadic; 3] {
        let (gi, gj, neg) = (self.gi, self.gj, self.neg);
        self.exact.get_or_insert_with(|| {
            let c = cross3(&t.corners[gi].exact, &t.corners[gj].exact);
            if neg {
                [c[0].neg(), c[1].neg(), c[2].neg()]
            } else {
                c
            }
        })
    }
}

/// Largest uncovered gap of a few arcs: `(start, length)`; length 0 when covered.
fn max_gap(arcs: &[Arc]) -> (f64, f64) {
    let tau = std::f64::consts::TAU;
    if arcs.iter().any(|a| a.width >= tau) {
        return (0.0, 0.0);
    }
    // Pieces within [0, tau): an arc past tau wraps to the start.
    let mut v: Vec<(f64, f64)> = Vec::with_capacity(2 * arcs.len());
    for a in arcs {
        let end = a.start + a.width;
        if end > tau {
            v.push((a.start, tau));
            v.push((0.0, end - tau));
        } else {
            v.push((a.start, end));
        }
    }
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut best = (0.0, 0.0);
    let mut end = v[0].1;
    for &(s, e) in &v[1..] {
        if s > end && s - end > best.1 {
            best = (end, s - end);
        }
        end = end.max(e);
    }
    let wrap_gap = v[0].0 + tau - end;
    if wrap_gap > best.1 {
        best = (wrap(end), wrap_gap);
    }
    best
}

/// Can an arc `z` split the gap `(gs, len)` (`len` over a half-turn) into pieces each
/// shorter than a half-turn (up to the margin)?
fn arc_splits_gap(z: Arc, gs: f64, len: f64) -> bool {
    let pi = std::f64::consts::PI;
    let tau = std::f64::consts::TAU;
    let a = wrap(z.start - gs);
    // Covered pieces of (0, len), as intervals.
    let mut cov: [(f64, f64); 2] = [(0.0, 0.0); 2];
    let mut k = 0;
    if a < len {
        cov[k] = (a, (a + z.width).min(len));
        k += 1;
    }
    if a + z.width > tau {
        cov[k] = (0.0, (a + z.width - tau).min(len));
        k += 1;
    }
    if k == 0 {
        return len < pi + ANGLE_MARGIN;
    }
    let cov = &mut cov[..k];
    cov.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut largest: f64 = 0.0;
    let mut at = 0.0;
    for &(s, e) in cov.iter() {
        largest = largest.max(s - at);
        at = at.max(e);
    }
    largest = largest.max(len - at);
    largest < pi + ANGLE_MARGIN
}

/// Symmetric set of closing pairs: a bit matrix for up to 20,000 features, else a hash.
pub(crate) struct PairSet {
    /// Words per row of the bit matrix (0 when the hash is used).
    stride: usize,
    bits: Vec<u64>,
    hash: HashSet<u64>,
}

impl PairSet {
    pub(crate) fn new(n: usize) -> PairSet {
        if n <= 20_000 {
            let stride = n.div_ceil(64);
            PairSet { stride, bits: vec![0u64; stride * n], hash: HashSet::new() }
        } else {
            PairSet { stride: 0, bits: Vec::new(), hash: HashSet::new() }
        }
    }
    pub(crate) fn insert(&mut self, i: usize, j: usize) {
        if self.bits.is_empty() {
            self.hash.insert(((i.min(j) as u64) << 32) | i.max(j) as u64);
        } else {
            for (x, y) in [(i, j), (j, i)] {
                self.bits[x * self.stride + y / 64] |= 1 << (y % 64);
            }
        }
    }
    fn get(&self, i: usize, j: usize) -> bool {
        if self.bits.is_empty() {
            self.hash.contains(&(((i.min(j) as u64) << 32) | i.max(j) as u64))
        } else {
            self.bits[i * self.stride + j / 64] >> (j % 64) & 1 == 1
        }
    }
    /// Row `i` of the bit matrix (features closing with i), if the matrix is kept.
    pub(crate) fn row(&self, i: usize) -> Option<&[u64]> {
        if self.bits.is_empty() {
            None
        } else {
            Some(&self.bits[i * self.stride..(i + 1) * self.stride])
        }
    }
}

/// One found combination (features as table indices, ascending; a doubled edge twice).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    pub(crate) f: [u32; 3],
    pub(crate) len: u8,
    pub(crate) redundant: bool,
}

/// Per-thread scratch of the class selection.
pub(crate) struct Scratch {
    pub(crate) out: Vec<u32>,
    /// One bit per feature (the bit-mask route of [`triples_of_pair`]).
    pub(crate) mask: Vec<u64>,
}

impl Table {
    /// Features `z` (in any order) that might break every ray of a pair (a corner with
    /// `s . g < 0` for each ray `s`), among the classes that can close the angular gap:
    /// in each translate group, each ray keeps a prefix and a suffix of the order, and
    /// the survivors are what no ray cuts out. Thresholds carry a wide margin, so every
    /// feature that breaks all rays is kept; the exact test of each ray follows.
    fn select(&self, rays: &[Ray], gap: (f64, f64), sc: &mut Scratch) {
        sc.out.clear();
        let out = &mut sc.out;
        self.runs(rays, gap, |g, lo, hi| out.extend_from_slice(&g.members[lo..hi]));
    }

    /// The survivors of [`Table::select`] as runs `lo..hi` of each group's order.
    fn runs<'s>(&'s self, rays: &[Ray], gap: (f64, f64), mut run: impl FnMut(&'s Group, usize, usize)) {
        let pi = std::f64::consts::PI;
        let mut holes: Vec<(usize, usize)> = Vec::with_capacity(rays.len());
        for cl in &self.classes {
            if gap.1 > pi + ANGLE_MARGIN && !arc_splits_gap(cl.arc, gap.0, gap.1) {
                continue;
            }
            for g in &cl.groups {
                let m = g.members.len();
                holes.clear();
                for r in rays {
                    let s = r.f;
                    let slack = TORQUE_MARGIN * (1.0 + self.radius) * (s[0].abs() + s[1].abs() + s[2].abs());
                    let (mut p, mut q, mut all) = (0usize, 0usize, false);
                    for (d, u) in cl.dirs.iter().enumerate() {
                        match g.cut(d, s, s[0] * u[0] + s[1] * u[1], slack) {
                            None => {
                                all = true;
                                break;
                            }
                            Some((a, b)) => {
                                p = p.max(a);
                                q = q.max(b);
                            }
                        }
                    }
                    if !all && p + q < m {
                        holes.push((p, m - q));
                    }
                }
                holes.sort_unstable();
                let mut at = 0usize;
                for &(h0, h1) in holes.iter().chain(std::iter::once(&(m, m))) {
                    if h0 > at {
                        run(g, at, h0);
                    }
                    at = at.max(h1);
                }
            }
        }
    }

    /// Builds the groups' prefix masks when they are few (the bit-mask route).
    pub(crate) fn build_masks(&mut self) {
        let groups: usize = self.classes.iter().map(|c| c.groups.len()).sum();
        let words = self.len().div_ceil(64);
        let total: usize = self.classes.iter().flat_map(|c| &c.groups).map(|g| (g.members.len() + 1) * words).sum();
        if groups > 64 || total > (1 << 23) {
            return;
        }
        for cl in &mut self.classes {
            for g in &mut cl.groups {
                let mut p = vec![0u64; (g.members.len() + 1) * words];
                for (j, &z) in g.members.iter().enumerate() {
                    let (prev, next) = p.split_at_mut((j + 1) * words);
                    next[..words].copy_from_slice(&prev[j * words..]);
                    next[z as usize / 64] |= 1 << (z % 64);
                }
                g.prefix = p;
            }
        }
        self.masks = true;
    }
}

/// Emission of one hit as a grasp.
pub(crate) fn grasp(part: &Polygon, t: &Table, mu: &ExactParam, pairs: &PairSet, h: &Hit, witnesses: bool) -> Grasp {
    let feats = &h.f[..h.len as usize];
    let features: Vec<Feature> = feats.iter().map(|&f| t.features[f as usize]).collect();
    let witness = if !witnesses {
        Vec::new()
    } else if !h.redundant {
        sort_fingers(self::witness(part, t, mu, feats))
    } else {
        // A closing pair inside, and the third finger.
        let (p, extra) = if feats[0] == feats[1] {
            ([feats[0], feats[2]], feats[1])
        } else if feats[1] == feats[2] || pairs.get(feats[0] as usize, feats[1] as usize) {
            ([feats[0], feats[1]], feats[2])
        } else if pairs.get(feats[0] as usize, feats[2] as usize) {
            ([feats[0], feats[2]], feats[1])
        } else {
            ([feats[1], feats[2]], feats[0])
        };
        sort_fingers(padded(self::witness(part, t, mu, &p), t.features[extra as usize]))
    };
    Grasp { features, redundant: h.redundant, witness, meet: None, region: None, quality: f64::NAN }
}

/// Every extreme separating ray of a pair that does not close (its exact positive-span
/// scan, run to the end instead of stopping at the first separator).
fn pair_rays(t: &Table, a: u32, b: u32) -> (Vec<Ray>, bool) {
    let sel = Sel::<12>::of(t, &[a, b]);
    let m = sel.len;
    let mut rays = Vec::new();
    let mut complete = true;
    for i in 0..m {
        for j in i + 1..m {
            if sel.parallel(i, j) {
                continue;
            }
            let (pos, neg) = sides(&sel, i, j);
            if pos && neg {
                continue;
            }
            let (gi, gj) = (sel.idx[i] as usize, sel.idx[j] as usize);
            let c = cross3(&t.corners[gi].approx, &t.corners[gj].approx);
            let mx = c.iter().fold(0.0f64, |x, y| x.max(y.v.abs()));
            let err = c.iter().fold(0.0f64, |x, y| x.max(y.e));
            let approx = if neg { [c[0].neg(), c[1].neg(), c[2].neg()] } else { c };
            let mut ray = Ray { f: [0.0; 3], approx, gi, gj, neg, exact: None };
            let sgn = if neg { -1.0 } else { 1.0 };
            let v = if mx.is_finite() && err <= 1e-12 * mx {
                [sgn * c[0].v, sgn * c[1].v, sgn * c[2].v]
            } else {
                // Cancellation: the doubles of the exact ray (its sign already applied).
                let e = ray.exact(t);
                [e[0].to_f64(), e[1].to_f64(), e[2].to_f64()]
            };
            let mx = v.iter().fold(0.0f64, |x, y| x.max(y.abs()));
            if !(mx.is_finite() && mx > 0.0) {
                complete = false; // no usable double: skipping a filter is safe
                continue;
            }
            ray.f = [v[0] / mx, v[1] / mx, v[2] / mx];
            rays.push(ray);
        }
    }
    let complete = complete && !rays.is_empty();
    (rays, complete)
}

/// The exact positive-span test of the corners of `(a, b, c)` when `c` is known to
/// break every extreme ray of the pair `(a, b)`: then no pair of corners of `a` and `b`
/// can separate (each either has corners of the pair on both sides or is a ray, which
/// `c` breaks), so only the pairs with a corner of `c` are scanned (38 of 66).
fn closes_after_rays(t: &Table, a: u32, b: u32, c: u32) -> bool {
    let sel = Sel::<12>::of(t, &[a, b, c]);
    let m = sel.len;
    for j in 2 * PER..m {
        for i in 0..j {
            if sel.parallel(i, j) {
                continue;
            }
            let (pos, neg) = sides(&sel, i, j);
            if !(pos && neg) {
                return false;
            }
        }
    }
    true
}

/// Does some corner of feature `z` break the ray (`s . g < 0`, exactly)? Doubles with a
/// wide margin first, the exact sign only inside the margin.
fn breaks(t: &Table, ray: &mut Ray, z: u32) -> bool {
    let f = ray.f;
    let slack = TORQUE_MARGIN * (1.0 + t.radius) * (f[0].abs() + f[1].abs() + f[2].abs());
    let mut unsure = false;
    for c in 0..PER {
        let w = &t.corners[z as usize * PER + c].wf;
        let v = f[0] * w[0] + f[1] * w[1] + f[2] * w[2];
        if v < -slack {
            return true;
        }
        unsure |= v <= slack;
    }
    if !unsure {
        return false;
    }
    for c in 0..PER {
        let g = &t.corners[z as usize * PER + c];
        let sign = match crate::kernel::dot3(&ray.approx, &g.approx).sign() {
            Some(s) => s,
            None => crate::kernel::dot3(ray.exact(t), &g.exact).sign(),
        };
        if sign == Sign::Negative {
            return true;
        }
    }
    false
}

/// The candidate triples `(a, b, c)`, `c > b`, for the non-closing pair `(a, b)`, in
/// ascending `c`, with their verdicts (minimal admitted, or redundant when
/// `include_redundant`).
fn triples_of_pair(
    t: &Table,
    pairs: &PairSet,
    a: u32,
    b: u32,
    opts: &ForceOptions,
    sc: &mut Scratch,
    out: &mut Vec<Hit>,
) {
    let (au, bu) = (a as usize, b as usize);
    if pairs.get(au, bu) {
        if opts.include_redundant {
            for c in b + 1..t.len() as u32 {
                out.push(Hit { f: [a, b, c], len: 3, redundant: true });
            }
        }
        return;
    }
    let mut cands: Vec<u32> = Vec::new();
    let (mut rays, complete) = pair_rays(t, a, b);
    let gap = max_gap(&[t.arcs[au], t.arcs[bu]]);
    if rays.is_empty() {
        cands.extend(b + 1..t.len() as u32);
    } else if let (true, Some(ra), Some(rb)) = (t.masks, pairs.row(au), pairs.row(bu)) {
        // The bit-mask route: runs of the groups as masks, minus the features that close
        // with a or b (their triples are redundant), from the word of b + 1 on.
        let w0 = (bu + 1) / 64;
        let words = sc.mask.len();
        sc.mask[w0..].iter_mut().for_each(|x| *x = 0);
        let mask = &mut sc.mask;
        t.runs(&rays, gap, |g, lo, hi| {
            let (p0, p1) = (&g.prefix[lo * words..(lo + 1) * words], &g.prefix[hi * words..(hi + 1) * words]);
            for w in w0..words {
                mask[w] |= p1[w] & !p0[w];
            }
        });
        for w in w0..words {
            let mut bits = sc.mask[w] & !(ra[w] | rb[w]);
            while bits != 0 {
                let c = (w * 64 + bits.trailing_zeros() as usize) as u32;
                bits &= bits - 1;
                if c > b && (0..rays.len()).all(|r| breaks(t, &mut rays[r], c)) {
                    cands.push(c);
                }
            }
        }
    } else {
        t.select(&rays, gap, sc);
        for &c in sc.out.iter() {
            if c > b && (0..rays.len()).all(|r| breaks(t, &mut rays[r], c)) {
                cands.push(c);
            }
        }
    }
    cands.sort_unstable();
    let mut redundant_cs: Vec<u32> = Vec::new();
    if opts.include_redundant {
        // Every c closing with a or b (the selection may have cut them: they need not
        // break the pair's separator).
        for c in b + 1..t.len() as u32 {
            if pairs.get(au, c as usize) || pairs.get(bu, c as usize) {
                redundant_cs.push(c);
            }
        }
    }
    let mut ri = 0;
    for &c in &cands {
        while ri < redundant_cs.len() && redundant_cs[ri] < c {
            out.push(Hit { f: [a, b, redundant_cs[ri]], len: 3, redundant: true });
            ri += 1;
        }
        if ri < redundant_cs.len() && redundant_cs[ri] == c {
            out.push(Hit { f: [a, b, c], len: 3, redundant: true });
            ri += 1;
            continue;
        }
        let cu = c as usize;
        if pairs.get(au, cu) || pairs.get(bu, cu) {
            continue;
        }
        let admitted = if complete { closes_after_rays(t, a, b, c) } else { closes(t, &[a, b, c]).is_ok() };
        if admitted {
            out.push(Hit { f: [a, b, c], len: 3, redundant: false });
        }
    }
    for &c in &redundant_cs[ri..] {
        out.push(Hit { f: [a, b, c], len: 3, redundant: true });
    }
}

/// The brute-force baseline: every multiset of three fingers starting with `a` (an edge
/// may carry two), each decided by the exact test, redundancy from the pair table.
fn triples_loop(t: &Table, pairs: &PairSet, a: u32, opts: &ForceOptions) -> Vec<Hit> {
    let mut out = Vec::new();
    let n = t.len() as u32;
    let edge = |x: u32| matches!(t.features[x as usize], Feature::Edge(_));
    let closing = |x: u32, y: u32| x != y && pairs.get(x as usize, y as usize);
    for b in a..n {
        if b == a && !edge(a) {
            continue;
        }
        for c in b..n {
            if c == b && (b == a || !edge(b)) {
                continue;
            }
            if closes(t, &[a, b, c]).is_ok() {
                let redundant = closing(a, b) || closing(a, c) || closing(b, c);
                if opts.include_redundant || !redundant {
                    out.push(Hit { f: [a, b, c], len: 3, redundant });
                }
            }
        }
    }
    out
}

/// All hits whose first feature is `a`, in order: (a, a, c) doubled-edge multisets
/// (redundant), then (a, b, c) by b and c. Only triples.
pub(crate) fn triples_from(t: &Table, pairs: &PairSet, a: u32, opts: &ForceOptions, sc: &mut Scratch) -> Vec<Hit> {
    if !opts.fast_routines {
        return triples_loop(t, pairs, a, opts);
    }
    let mut out = Vec::new();
    let au = a as usize;
    let a_edge = matches!(t.features[au], Feature::Edge(_));
    let n = t.len() as u32;
    if opts.include_redundant && a_edge {
        for c in a + 1..n {
            if pairs.get(au, c as usize) {
                out.push(Hit { f: [a, a, c], len: 3, redundant: true });
            }
        }
    }
    for b in a + 1..n {
        if opts.include_redundant && matches!(t.features[b as usize], Feature::Edge(_)) && pairs.get(au, b as usize) {
            out.push(Hit { f: [a, b, b], len: 3, redundant: true });
        }
        triples_of_pair(t, pairs, a, b, opts, sc, &mut out);
    }
    out
}
