//! Witness placements of admitted form-closure combinations.
//!
//! [`NormalTable::witness`] gives the recommended placement of the combination's most
//! robust region ([`super::region`], [`crate::grasp::Region::centre`]). Where no box of
//! doubles holds, [`NormalTable::constructed_witness`] gives a placement whose every `t`
//! is a double whenever one can be found: rectilinear parts from coordinates
//! ([`super::rectilinear::RectModel`]), four generators in closed form, the lemma's
//! construction in doubles steered to the middle of the torque intervals, each confirmed
//! by the exact test; else the exact rational construction of [`form_closure_witness`]
//! (the lemma of the module [`super`]), rounded and nudged to doubles; else that exact
//! placement itself.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};

use crate::closure::positive_span::{minors_alternate, separating_pair, spans, spans_four, SpanPredicates};
use crate::kernel::{cross3, cross_nonzero_static, det3, det3_static, minors4_static, Approx, Dyadic, ExactParam, Sign, MINOR_TRIPLES};
use crate::part::{Feature, Finger, Polygon};
use crate::wrench::WrenchSet;
use crate::wrench::normals::{circuits, normals, Circuit, Normal};
use super::rectilinear::RectModel;
use crate::closure::region::Flags;
use super::{admits_form_closure, NormalTable};

impl NormalTable<'_> {
    /// A witness placement for an admitted combination: near the centre of its most
    /// robust region, at short decimals (at least 3/4 of the region's margin about it);
    /// the constructed placement where no box of doubles with a positive margin holds.
    pub fn witness(&self, features: &[Feature]) -> Vec<Finger> {
        let flags = Flags::with_normals(self.part, features, self.normals_of(features));
        match super::region::best_region_of(flags, self.part, features, 0.0) {
            Some(r) if r.exact.is_none() && r.margin > 0.0 => r.centre(features),
            _ => self.constructed_witness(features),
        }
    }

    /// The filtered normals of a combination, from the table (as
    /// `normals::<Approx>(part, features)` computes them).
    fn normals_of(&self, features: &[Feature]) -> Vec<Normal<Approx>> {
        let mut out = Vec::with_capacity(features.len() * 2);
        for (k, f) in features.iter().enumerate() {
            let from: &[Normal<Approx>] = match *f {
                Feature::Edge(e) => std::slice::from_ref(&self.edges[e]),
                Feature::Vertex(v) => &self.vertices[v],
            };
            out.extend(from.iter().map(|x| Normal { owner: k, ..*x }));
        }
        out
    }

    /// A placement that holds, built without looking for the region: the routines the
    /// module doc lists, in order. [`Self::witness`] falls back on it where no box of
    /// doubles with a positive margin holds (near-degenerate parts).
    pub(crate) fn constructed_witness(&self, features: &[Feature]) -> Vec<Finger> {
        let confirm = |f: &[Finger]| self.spans_quick(f);
        if let Some(f) = self.rect_witness(features) {
            return f;
        }
        if let Some(f) = self.four_generator_witness(features) {
            return f;
        }
        if let Some(f) = self.float_witness(features, &confirm) {
            return f;
        }
        let exact = form_closure_witness(self.part, features).expect("admitted combination has a witness");
        round_to_doubles(&exact, &confirm).unwrap_or(exact)
    }

    /// A witness from four of the placement's frictionless generators: one normal per
    /// edge finger and one or both of a vertex finger's two, pairwise non-parallel in
    /// doubles. Every edge finger sits at one common position `theta` in its torque
    /// interval, for a positive dependence `mu` of the four normals with `sum mu_i
    /// tau_i(theta) = 0`; the four generators are confirmed to span by the signs of their
    /// four 3x3 minors ([`minors_alternate`] on [`minors4_static`]), and a superset of a
    /// spanning set spans. Four distinct edges have one choice of generators; a vertex
    /// with three edges two (one of its normals), two vertices with two edges four.
    ///
    /// Four normals that positively span the plane, no two parallel, have a cone of
    /// positive dependences with two extreme rays: the two triples that positively span
    /// the plane (`r_i = |n_j x n_k|` on a triple `i, j, k` of one orientation). With
    /// `L(mu)` and `H(mu)` the dependence's torque sums at the low and high ends (equal on
    /// a vertex's normals), `theta = -L / (H - L)` places every edge finger, and the best
    /// `mu` on the segment between the rays is read off in closed form (see
    /// [`common_theta`]). `None`, for the general construction to decide, when the
    /// features are not one finger each, no choice of generators gives a `theta` in
    /// doubles, or no bound decides the minors (the common position has rank 2 when the
    /// four lines of force are concurrent).
    fn four_generator_witness(&self, features: &[Feature]) -> Option<Vec<Finger>> {
        if features.len() > 4 || features.len() < 2 {
            return None;
        }
        // The generators: (normal, owning entry).
        let mut gens: [(&Normal<Approx>, usize); 8] = [(&self.edges[0], 0); 8];
        let mut len = 0;
        let mut edge_count = 0;
        for (k, f) in features.iter().enumerate() {
            match *f {
                Feature::Edge(e) => {
                    if features[..k].contains(f) {
                        return None; // two fingers on one edge: not at one common theta
                    }
                    gens[len] = (&self.edges[e], k);
                    len += 1;
                    edge_count += 1;
                }
                Feature::Vertex(v) => {
                    for x in &self.vertices[v] {
                        gens[len] = (x, k);
                        len += 1;
                    }
                }
            }
        }
        if len < 4 || edge_count == 0 {
            return None;
        }
        let mut owners = [0u8; 8];
        (0..len).for_each(|g| owners[g] = gens[g].1 as u8);
        for q in covering_quads(&owners[..len], features.len()) {
            let x = q.map(|g| gens[g].0);
            let Some(theta) = common_theta(&x) else { continue };
            let t = if self.part.sigma() > 0.0 { theta } else { 1.0 - theta };
            let param = ExactParam::from_f64(t).ok()?;
            let w: [[Approx; 3]; 4] = std::array::from_fn(|i| match features[gens[q[i]].1] {
                Feature::Edge(e) => self.edge_wrench_bounded(e, t),
                Feature::Vertex(_) => [x[i].n[0], x[i].n[1], x[i].lo],
            });
            // Decided on static bounds alone; an undecided minor sends it to the fallback.
            if minors_alternate(minors4_static(&w)) {
                return Some(place(features, |_| param.clone()));
            }
        }
        None
    }

    /// Rectilinear parts: the placement of [`RectModel::extreme_placement`], else of
    /// [`RectModel::placement`], as fingers, when every edge parameter lands strictly
    /// inside and the fingers hold exactly.
    fn rect_witness(&self, features: &[Feature]) -> Option<Vec<Finger>> {
        let model = self.rect.as_ref()?;
        if let Some(f) = model.extreme_placement(features).and_then(|at| self.rect_fingers(model, features, &at, false)) {
            return Some(f);
        }
        let at = model.placement(features)?;
        self.rect_fingers(model, features, &at, true)
    }

    /// The fingers at the coordinates `at` of a rectilinear placement, when they hold:
    /// decided by [`RectModel::holds_at`] on the coordinates, and when its filter cannot
    /// order two contacts, by the wrench test (`wrench_test`) or not at all.
    fn rect_fingers(&self, model: &RectModel, features: &[Feature], at: &[f64; 4], wrench_test: bool) -> Option<Vec<Finger>> {
        let mut ts = [0.0; 4];
        let mut fingers = Vec::with_capacity(features.len());
        for (i, &f) in features.iter().enumerate() {
            fingers.push(match f {
                Feature::Vertex(v) => Finger::Vertex { vertex: v },
                Feature::Edge(e) => {
                    let (a, b) = self.part.working_edge(e);
                    let axis = if a[0] == b[0] { 1 } else { 0 };
                    let t = (at[i] - a[axis]) / (b[axis] - a[axis]);
                    if !(t > 0.0 && t < 1.0) {
                        return None;
                    }
                    ts[i] = t;
                    Finger::Edge { edge: e, t: ExactParam::from_f64(t).ok()? }
                }
            });
        }
        let holds = match model.holds_at(self.part, features, &ts[..features.len()]) {
            Some(h) => h,
            None => wrench_test && self.spans_quick(&fingers),
        };
        holds.then_some(fingers)
    }

    /// Exactly: do the frictionless wrenches of `fingers` positively span? Decided on
    /// the table's filtered values alone when the static filter is sure of every sign it
    /// reads; the exact wrench set is built only for the signs it is not sure of.
    fn spans_quick(&self, fingers: &[Finger]) -> bool {
        let q = QuickSet::new(self, fingers);
        // Fewer than four distinct wrenches never positively span R^3 (a doubled edge's
        // two fingers at one parameter are one wrench).
        if (0..q.len).filter(|&w| q.twin[w] as usize == w).count() < 4 {
            return false;
        }
        match q.len {
            4 => spans_four(&q, [0, 1, 2, 3]),
            5 | 6 => q.spanning_four().is_some() || separating_pair(&q).is_ok(),
            _ => separating_pair(&q).is_ok(),
        }
    }

    /// The filtered frictionless wrench of a finger on `edge` at `t`: the edge's normal
    /// and the torque interpolated between the torques at its ends.
    fn edge_wrench(&self, edge: usize, t: &ExactParam) -> [Approx; 3] {
        let x = &self.edges[edge];
        let (ta, tb) = if self.part.sigma() > 0.0 { (x.lo, x.hi) } else { (x.hi, x.lo) };
        [x.n[0], x.n[1], ta.add(t.approx().mul(tb.add(ta.neg())))]
    }

    /// [`Self::edge_wrench`] at the double `t`, its torque's error bound a static one:
    /// a few flops instead of the error-free transformations, for the four-generator
    /// witness, which needs no exact zeros (a vanishing minor sends it to the general
    /// construction). With the table's torques `ta`, `tb` within `e_a`, `e_b` of the exact
    /// ones, `m = t (tb - ta)` and `tau = ta + m` in doubles, the exact torque is within
    /// `e_a + t (e_a + e_b)` plus the three roundings, `u (|tau| (1 + 2u) + |m| (2 + u) (1
    /// + 3u))` (`u = 2^-53`), of `tau`; the bound used is about twice that.
    fn edge_wrench_bounded(&self, edge: usize, t: f64) -> [Approx; 3] {
        let x = &self.edges[edge];
        let (ta, tb) = if self.part.sigma() > 0.0 { (x.lo, x.hi) } else { (x.hi, x.lo) };
        let m = t * (tb.v - ta.v);
        let tau = ta.v + m;
        let e = (2.0 * ta.e + tb.e) * (1.0 + 4.0 * f64::EPSILON) + f64::EPSILON * (tau.abs() + 3.0 * m.abs()) + f64::MIN_POSITIVE;
        let e = if tau.is_finite() && e.is_finite() { e } else { f64::INFINITY };
        [x.n[0], x.n[1], Approx { v: tau, e }]
    }

    /// [`WrenchSet::new`] without friction, its filtered values taken from the table
    /// (the normal and the torques at the edge's ends are already there).
    fn frictionless_set(&self, fingers: &[Finger]) -> WrenchSet {
        use crate::wrench::{Generator, GeneratorSource, PointOfApplication};
        let part = self.part;
        let (n, sigma) = (part.len(), part.sigma());
        let mut gens = Vec::with_capacity(fingers.len() * 2);
        for (k, f) in fingers.iter().enumerate() {
            match f {
                Finger::Edge { edge, t } => {
                    let approx = self.edge_wrench(*edge, t);
                    let (a, b) = part.working_edge(*edge);
                    let source = GeneratorSource {
                        a,
                        b,
                        sigma,
                        point: PointOfApplication::OnEdge(t.clone()),
                        friction: None,
                        finger: k,
                    };
                    gens.push(Generator { source, approx });
                }
                Finger::Vertex { vertex } => {
                    let p = part.working_vertex(*vertex);
                    for (j, e) in [(*vertex + n - 1) % n, *vertex].into_iter().enumerate() {
                        let x = &self.vertices[*vertex][j];
                        let (a, b) = part.working_edge(e);
                        let source = GeneratorSource {
                            a,
                            b,
                            sigma,
                            point: PointOfApplication::At(p),
                            friction: None,
                            finger: k,
                        };
                        gens.push(Generator { source, approx: [x.n[0], x.n[1], x.lo] });
                    }
                }
            }
        }
        WrenchSet::from_generators(gens)
    }

    fn float_witness(&self, features: &[Feature], confirm: &dyn Fn(&[Finger]) -> bool) -> Option<Vec<Finger>> {
        // (nx, ny, lo, hi, feature index)
        let mut ns: Vec<(f64, f64, f64, f64, usize)> = Vec::with_capacity(8);
        for (k, f) in features.iter().enumerate() {
            let src: &[Normal<Approx>] = match *f {
                Feature::Edge(i) => std::slice::from_ref(&self.edges[i]),
                Feature::Vertex(v) => &self.vertices[v],
            };
            for x in src {
                ns.push((x.n[0].v, x.n[1].v, x.lo.v, x.hi.v, k));
            }
        }
        let k = ns.len();
        let cross = |i: usize, j: usize| ns[i].0 * ns[j].1 - ns[i].1 * ns[j].0;
        let mut rays: Vec<[f64; 8]> = Vec::with_capacity(16);
        let mut push = |mut r: [f64; 8]| {
            let s: f64 = r.iter().sum();
            r.iter_mut().for_each(|x| *x /= s);
            rays.push(r);
        };
        for i in 0..k {
            for j in i + 1..k {
                let dot = ns[i].0 * ns[j].0 + ns[i].1 * ns[j].1;
                if cross(i, j) == 0.0 && dot < 0.0 {
                    let mut r = [0.0; 8];
                    r[i] = ns[j].0.hypot(ns[j].1);
                    r[j] = ns[i].0.hypot(ns[i].1);
                    push(r);
                }
                for l in j + 1..k {
                    let (a, b, c) = (cross(j, l), cross(l, i), cross(i, j));
                    if (a > 0.0 && b > 0.0 && c > 0.0) || (a < 0.0 && b < 0.0 && c < 0.0) {
                        let mut r = [0.0; 8];
                        r[i] = a.abs();
                        r[j] = b.abs();
                        r[l] = c.abs();
                        push(r);
                    }
                }
            }
        }
        if rays.is_empty() {
            return None;
        }
        let lo = |m: &[f64]| m.iter().zip(&ns).map(|(w, x)| w * x.2).sum::<f64>();
        let hi = |m: &[f64]| m.iter().zip(&ns).map(|(w, x)| w * x.3).sum::<f64>();
        let mut mu0 = [0.0; 8];
        for r in &rays {
            mu0.iter_mut().zip(r).for_each(|(m, w)| *m += w / rays.len() as f64);
        }
        let has_edge = features.iter().any(|f| matches!(f, Feature::Edge(_)));
        // Candidate equilibria: rays and pairs of rays, nudged into the open cone; keep
        // the one whose common torque position theta is nearest the middle.
        let mut best: Option<(f64, [f64; 8])> = None;
        let consider = |best: &mut Option<(f64, [f64; 8])>, m: [f64; 8]| {
            let (l, h) = (lo(&m), hi(&m));
            let theta = if has_edge { -l / (h - l) } else { 0.5 };
            if has_edge && !(theta > 0.0 && theta < 1.0) {
                return;
            }
            let score = theta.min(1.0 - theta);
            if best.as_ref().is_none_or(|b| score > b.0) {
                *best = Some((score, m));
            }
        };
        // Cheapest candidates first; stop as soon as one is well inside (theta within
        // [0.2, 0.8], then [0.1, 0.9]): most combinations need only the first phase.
        let good = |b: &Option<(f64, [f64; 8])>, at: f64| b.as_ref().is_some_and(|b| b.0 >= at);
        consider(&mut best, mu0);
        // The rays with the most negative and the most positive L + H: their
        // combination with L + H = 0 puts theta at 1/2.
        let sum = |r: &[f64]| lo(r) + hi(r);
        let (mut ia, mut ib) = (0, 0);
        for (i, r) in rays.iter().enumerate() {
            if sum(r) < sum(&rays[ia]) {
                ia = i;
            }
            if sum(r) > sum(&rays[ib]) {
                ib = i;
            }
        }
        let (sa, sb) = (sum(&rays[ia]), sum(&rays[ib]));
        if sa < 0.0 && sb > 0.0 {
            let s = -sa / sb;
            consider(&mut best, lin(&lin(&rays[ia], &rays[ib], s), &mu0, 0.01));
        }
        if has_edge && !good(&best, 0.2) {
            // The lemma's construction (as in `form_closure_witness`, in doubles): a ray
            // with L < 0 and one with H > 0, nudged into the open cone, and their
            // combination with L < 0 < H. It finds the thin combinations whose
            // placements all lie near a vertex.
            let most = |f: &dyn Fn(&[f64]) -> f64| {
                rays.iter().map(|r| (f(r), r)).fold(None, |b: Option<(f64, &[f64; 8])>, x| match b {
                    Some(b) if b.0 >= x.0 => Some(b),
                    _ => Some(x),
                })
            };
            if let (Some((ln, rm)), Some((hp, rp))) = (most(&|r| -lo(r)), most(&|r| hi(r))) {
                if ln > 0.0 && hp > 0.0 {
                    let mut eps = 1.0;
                    for _ in 0..40 {
                        let m1 = lin(rm, &mu0, eps);
                        let m2 = lin(rp, &mu0, eps);
                        let (l1, h1, l2, h2) = (lo(&m1), hi(&m1), lo(&m2), hi(&m2));
                        if l1 < 0.0 && h2 > 0.0 {
                            if h1 > 0.0 {
                                consider(&mut best, m1);
                            } else if l2 < 0.0 {
                                consider(&mut best, m2);
                            } else {
                                let lower = -h1 / h2;
                                let s = if l2 == 0.0 { lower + 1.0 } else { 0.5 * (lower - l1 / l2) };
                                consider(&mut best, lin(&m1, &m2, s));
                            }
                            break;
                        }
                        eps *= 0.25;
                    }
                }
            }
        }
        for ra in &rays {
            if good(&best, 0.2) {
                break;
            }
            for eps in [0.05, 0.5] {
                consider(&mut best, lin(ra, &mu0, eps));
            }
        }
        if !good(&best, 0.2) {
            // theta = 1/2 where -L = H along ra + s rb.
            for (a, ra) in rays.iter().enumerate() {
                for rb in &rays[a + 1..] {
                    let (la, ha, lb, hb) = (lo(ra), hi(ra), lo(rb), hi(rb));
                    let s = -(la + ha) / (lb + hb);
                    if s.is_finite() && s > 0.0 {
                        consider(&mut best, lin(&lin(ra, rb, s), &mu0, 0.01));
                    }
                }
            }
        }
        if !good(&best, 0.1) {
            // A geometric sweep of s, since the admissible s can be any interval (the
            // lemma's).
            for (a, ra) in rays.iter().enumerate() {
                for rb in &rays[a + 1..] {
                    for k in -12..=12 {
                        let s = 2f64.powi(k);
                        consider(&mut best, lin(&lin(ra, rb, s), &mu0, 0.01));
                    }
                }
            }
        }
        let (_, mu) = best?;
        let theta = if has_edge { -lo(&mu) / (hi(&mu) - lo(&mu)) } else { 0.5 };
        let sigma = self.part.sigma();
        let build = |th: &[f64]| -> Vec<Finger> {
            place(features, |i| ExactParam::from_f64(if sigma > 0.0 { th[i] } else { 1.0 - th[i] }).expect("finite"))
        };
        let mut th = vec![theta; features.len()];
        let f = build(&th);
        if confirm(&f) {
            return Some(f);
        }
        // Rank 2 at the common theta (concurrent lines, or two fingers at one point):
        // slide pairs of edge fingers apart along sum mu_j tau_j = const.
        let weight = |owner: usize| -> f64 {
            ns.iter().zip(&mu).filter(|(x, _)| x.4 == owner).map(|(x, m)| m * (x.3 - x.2)).sum()
        };
        let edges: Vec<usize> = (0..features.len()).filter(|&i| matches!(features[i], Feature::Edge(_))).collect();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        for (x, &a) in edges.iter().enumerate() {
            for &b in &edges[x + 1..] {
                pairs.push((a, b));
            }
        }
        pairs.sort_by_key(|&(a, b)| features[a] != features[b]);
        let room = theta.min(1.0 - theta);
        for frac in [0.5, 0.25, 0.1, 0.03, 0.01, 1e-3, 1e-5] {
            for &(a, b) in &pairs {
                let (wa, wb) = (weight(a), weight(b));
                for sign in [1.0, -1.0] {
                    let d = sign * frac * room;
                    th[a] = theta + d;
                    th[b] = theta - d * wa / wb;
                    if th[a] > 0.0 && th[a] < 1.0 && th[b] > 0.0 && th[b] < 1.0 {
                        let f = build(&th);
                        if confirm(&f) {
                            return Some(f);
                        }
                    }
                    th[a] = theta;
                    th[b] = theta;
                }
            }
        }
        None
    }
}

/// The frictionless generators of a placement as filtered values only, in the order of
/// [`NormalTable::frictionless_set`] (an edge finger one generator, a vertex finger two:
/// its incoming edge's normal, then its outgoing edge's). Signs the static filter cannot
/// certify go to that exact set, built on first need.
struct QuickSet<'a, 't, 'p> {
    table: &'t NormalTable<'p>,
    fingers: &'a [Finger],
    approx: [[Approx; 3]; 16],
    finger: [u8; 16],
    /// Per generator: the first generator of the same finger placement (two fingers at
    /// one parameter of one edge have one wrench; their determinants are exactly zero).
    twin: [u8; 16],
    len: usize,
    exact: std::cell::OnceCell<WrenchSet>,
}

impl<'a, 't, 'p> QuickSet<'a, 't, 'p> {
    pub(crate) fn new(table: &'t NormalTable<'p>, fingers: &'a [Finger]) -> Self {
        let zero = Approx::exact(0.0);
        let mut q = QuickSet {
            table,
            fingers,
            approx: [[zero; 3]; 16],
            finger: [0; 16],
            twin: [0; 16],
            len: 0,
            exact: std::cell::OnceCell::new(),
        };
        assert!(fingers.len() <= 8, "at most 8 fingers");
        for (k, f) in fingers.iter().enumerate() {
            match f {
                Finger::Edge { edge, t } => {
                    q.approx[q.len] = table.edge_wrench(*edge, t);
                    q.finger[q.len] = k as u8;
                    let same = (0..q.len).find(|&w| fingers[q.finger[w] as usize] == *f);
                    q.twin[q.len] = same.unwrap_or(q.len) as u8;
                    q.len += 1;
                }
                Finger::Vertex { vertex } => {
                    for x in &table.vertices[*vertex] {
                        q.approx[q.len] = [x.n[0], x.n[1], x.lo];
                        q.finger[q.len] = k as u8;
                        q.twin[q.len] = q.len as u8;
                        q.len += 1;
                    }
                }
            }
        }
        q
    }

    fn exact(&self) -> &WrenchSet {
        self.exact.get_or_init(|| self.table.frictionless_set(self.fingers))
    }
}

impl QuickSet<'_, '_, '_> {
    /// Four generators that positively span on their own, keeping at least one of each
    /// vertex finger's two (most witnesses of combinations with a vertex press on one
    /// of its edges' normals only): four determinant signs each, a shortcut before
    /// [`separating_pair`]. A superset of a positively spanning set spans.
    fn spanning_four(&self) -> Option<[usize; 4]> {
        covering_quads(&self.finger[..self.len], self.fingers.len()).find(|&q| spans_four(self, q))
    }
}

impl SpanPredicates for QuickSet<'_, '_, '_> {
    fn len(&self) -> usize {
        self.len
    }
    fn orient(&self, i: usize, j: usize, k: usize) -> Sign {
        if self.finger[i] == self.finger[j] && self.finger[j] == self.finger[k] {
            return Sign::Zero; // as in WrenchSet::orient: forces through one point
        }
        let t = &self.twin;
        if t[i] == t[j] || t[j] == t[k] || t[i] == t[k] {
            return Sign::Zero; // two equal wrenches
        }
        if let Some(s) = det3_static(&self.approx[i], &self.approx[j], &self.approx[k]) {
            return s;
        }
        // The error-tracking filter decides the zeros of exact data (vertex fingers of a
        // part with integer coordinates) before the exact set is built.
        match det3(&self.approx[i], &self.approx[j], &self.approx[k]).sign() {
            Some(s) => s,
            None => self.exact().orient(i, j, k),
        }
    }
    fn parallel(&self, i: usize, j: usize) -> bool {
        if self.twin[i] == self.twin[j] {
            return true; // one wrench twice
        }
        if cross_nonzero_static(&self.approx[i], &self.approx[j]) {
            return false;
        }
        // As in `WrenchSet::parallel`: the tracking filter first.
        let signs = cross3(&self.approx[i], &self.approx[j]).map(|m| m.sign());
        if signs.iter().any(|s| s.is_some_and(|s| !s.is_zero())) {
            return false;
        }
        if signs.iter().all(|s| *s == Some(Sign::Zero)) {
            return true;
        }
        self.exact().parallel(i, j)
    }
}

/// The four-subsets of the generators `0..owners.len()` (in increasing order) that keep
/// at least one generator of each of the `entries` owners, `owners[g]` the owner of `g`.
/// Nested loops: a population count is a dozen instructions without the POPCNT
/// extension, and there are at most 70 subsets.
fn covering_quads(owners: &[u8], entries: usize) -> impl Iterator<Item = [usize; 4]> + '_ {
    let len = owners.len();
    let every = (1u32 << entries) - 1;
    (0..len)
        .flat_map(move |a| (a + 1..len).flat_map(move |b| (b + 1..len).flat_map(move |c| (c + 1..len).map(move |d| [a, b, c, d]))))
        .filter(move |q| q.iter().fold(0u32, |o, &g| o | 1 << owners[g]) == every)
}

/// The common position `theta` in the torque intervals of [`NormalTable::four_generator_witness`]
/// for four normals (torques `lo` to `hi`; equal for a vertex's), in doubles: `None` when
/// two are parallel, they do not positively span the plane with two extreme rays, or no
/// positive dependence has `L < 0 < H`.
fn common_theta(x: &[&Normal<Approx>; 4]) -> Option<f64> {
    let mut c = [[0.0f64; 4]; 4];
    for i in 0..4 {
        for j in i + 1..4 {
            c[i][j] = x[i].n[0].v * x[j].n[1].v - x[i].n[1].v * x[j].n[0].v;
            if c[i][j] == 0.0 {
                return None;
            }
            c[j][i] = -c[i][j];
        }
    }
    // The extreme rays: the triples of one orientation, `r_i = |n_j x n_k|` etc.
    let mut rays = [[0.0f64; 4]; 2];
    let mut nr = 0;
    for [i, j, k] in MINOR_TRIPLES {
        let (a, b, d) = (c[j][k], c[k][i], c[i][j]);
        if (a > 0.0 && b > 0.0 && d > 0.0) || (a < 0.0 && b < 0.0 && d < 0.0) {
            if nr == 2 {
                return None;
            }
            let s = a.abs() + b.abs() + d.abs();
            let r = &mut rays[nr];
            (r[i], r[j], r[k]) = (a.abs() / s, b.abs() / s, d.abs() / s);
            nr += 1;
        }
    }
    if nr != 2 {
        return None;
    }
    // mu(u) = (1 - u) r_a + u r_b, u in (0, 1): every positive dependence, up to scale.
    // L and H are linear in u; the feasible u (L < 0 < H) are an interval, on which
    // theta is monotone, so the best is theta = 1/2 (L + H = 0) or near an end.
    let dot = |r: &[f64; 4], f: &dyn Fn(usize) -> f64| (0..4).map(|i| r[i] * f(i)).sum::<f64>();
    let (la, lb) = (dot(&rays[0], &|i| x[i].lo.v), dot(&rays[1], &|i| x[i].lo.v));
    let (ha, hb) = (dot(&rays[0], &|i| x[i].hi.v), dot(&rays[1], &|i| x[i].hi.v));
    let (mut u1, mut u2) = (0.0f64, 1.0f64);
    // Keep the u in (u1, u2) where a + u (b - a) has the sign `s` (< 0 for L, > 0 for H).
    let mut clip = |a: f64, b: f64, s: f64| {
        let (a, b) = (a * s, b * s);
        if a > 0.0 && b > 0.0 {
            return;
        }
        if a <= 0.0 && b <= 0.0 {
            u2 = u1;
            return;
        }
        let z = a / (a - b);
        if a > 0.0 {
            u2 = u2.min(z)
        } else {
            u1 = u1.max(z)
        }
    };
    clip(la, lb, -1.0);
    clip(ha, hb, 1.0);
    if !(u1 < u2) {
        return None;
    }
    let theta_at = |u: f64| {
        let (l, h) = (la + u * (lb - la), ha + u * (hb - ha));
        let th = -l / (h - l);
        (u > u1 && u < u2 && l < 0.0 && h > 0.0 && th > 0.0 && th < 1.0).then_some(th)
    };
    let (sa, sb) = (la + ha, lb + hb);
    let w = u2 - u1;
    let mut theta: Option<f64> = None;
    for u in [sa / (sa - sb), u1 + 0.02 * w, u2 - 0.02 * w, u1 + 0.5 * w] {
        if let Some(th) = theta_at(u) {
            if theta.is_none_or(|b| th.min(1.0 - th) > b.min(1.0 - b)) {
                theta = Some(th);
            }
        }
    }
    theta
}

/// One finger per feature, in order; edge `i` of the list at parameter `t(i)`. The
/// constructions work with theta, the position in the torque interval: `t = theta` when
/// torque grows with `t` (counter-clockwise parts), else `1 - theta`.
fn place(features: &[Feature], t: impl Fn(usize) -> ExactParam) -> Vec<Finger> {
    features
        .iter()
        .enumerate()
        .map(|(i, f)| match *f {
            Feature::Vertex(v) => Finger::Vertex { vertex: v },
            Feature::Edge(e) => Finger::Edge { edge: e, t: t(i) },
        })
        .collect()
}

/// `a + s b`, componentwise.
fn lin(a: &[f64; 8], b: &[f64; 8], s: f64) -> [f64; 8] {
    std::array::from_fn(|i| a[i] + s * b[i])
}

/// The nearest placement with double parameters that the exact test confirms, searched
/// from the rounded exact one by small single-finger moves.
fn round_to_doubles(exact: &[Finger], confirm: &dyn Fn(&[Finger]) -> bool) -> Option<Vec<Finger>> {
    let rounded: Vec<Finger> = exact
        .iter()
        .map(|f| match f {
            Finger::Edge { edge, t } => Finger::edge(*edge, t.value().clamp(f64::EPSILON, 1.0 - f64::EPSILON)),
            v => v.clone(),
        })
        .collect();
    if confirm(&rounded) {
        return Some(rounded);
    }
    for k in 1..=50 {
        let rel = 0.5f64.powi(k);
        for j in 0..rounded.len() {
            if let Finger::Edge { edge, t } = &rounded[j] {
                let tv = t.value();
                for sign in [1.0, -1.0] {
                    let nt = tv + sign * rel * tv.min(1.0 - tv);
                    if nt > 0.0 && nt < 1.0 {
                        let mut f = rounded.clone();
                        f[j] = Finger::edge(*edge, nt);
                        if confirm(&f) {
                            return Some(f);
                        }
                    }
                }
            }
        }
    }
    None
}

fn rational(d: &Dyadic) -> BigRational {
    let (m, e) = d.parts();
    if e >= 0 {
        BigRational::from_integer(m.clone() << (e as usize))
    } else {
        BigRational::new(m.clone(), BigInt::one() << ((-e) as usize))
    }
}

/// A placement that puts the part in form closure, if the combination admits one.
/// Edge parameters are exact rationals; the placement is confirmed by the exact test.
pub(crate) fn form_closure_witness(part: &Polygon, features: &[Feature]) -> Option<Vec<Finger>> {
    if !admits_form_closure(part, features) {
        return None;
    }
    let ns = normals::<Dyadic>(part, features);
    let circ = circuits(&ns).expect("exact");
    let q = |x: &Dyadic| rational(x);
    let lo: Vec<BigRational> = ns.iter().map(|x| q(&x.lo)).collect();
    let hi: Vec<BigRational> = ns.iter().map(|x| q(&x.hi)).collect();
    let k = ns.len();
    let vec_of = |c: &Circuit<Dyadic>| {
        let mut v = vec![BigRational::zero(); k];
        for (j, w) in c.members() {
            v[*j] = q(w);
        }
        v
    };
    let dot = |a: &[BigRational], b: &[BigRational]| a.iter().zip(b).fold(BigRational::zero(), |s, (x, y)| s + x * y);
    let add = |a: &[BigRational], b: &[BigRational], s: &BigRational| -> Vec<BigRational> {
        a.iter().zip(b).map(|(x, y)| x + y * s).collect()
    };
    let rays: Vec<Vec<BigRational>> = circ.iter().map(vec_of).collect();
    // mu0: strictly positive (every normal is in some circuit).
    let mut mu0 = vec![BigRational::zero(); k];
    for r in &rays {
        mu0 = add(&mu0, r, &BigRational::one());
    }
    let has_edge = ns.iter().any(|x| x.edge);
    let mu = if has_edge {
        let rm = rays.iter().find(|r| dot(r, &lo).is_negative())?;
        let rp = rays.iter().find(|r| dot(r, &hi).is_positive())?;
        // Nudge both into the open cone, keeping L(mu1) < 0 and H(mu2) > 0.
        let mut eps = BigRational::one();
        let (mu1, mu2) = loop {
            let m1 = add(rm, &mu0, &eps);
            let m2 = add(rp, &mu0, &eps);
            if dot(&m1, &lo).is_negative() && dot(&m2, &hi).is_positive() {
                break (m1, m2);
            }
            eps /= BigRational::from_integer(BigInt::from(4));
        };
        let (l1, h1) = (dot(&mu1, &lo), dot(&mu1, &hi));
        let (l2, h2) = (dot(&mu2, &lo), dot(&mu2, &hi));
        if h1.is_positive() {
            mu1
        } else if l2.is_negative() {
            mu2
        } else {
            // h1 <= 0 <= l2: any s strictly between -h1/h2 and -l1/l2 (the lemma; no
            // upper bound when l2 = 0) gives L < 0 < H.
            let lower = -&h1 / &h2;
            let s = if l2.is_zero() {
                lower + BigRational::one()
            } else {
                (lower + -&l1 / &l2) / BigRational::from_integer(BigInt::from(2))
            };
            add(&mu1, &mu2, &s)
        }
    } else {
        mu0
    };
    let fingers = |theta: &[BigRational]| -> Vec<Finger> {
        let sigma = part.sigma();
        place(features, |i| {
            let t = if sigma > 0.0 { theta[i].clone() } else { BigRational::one() - &theta[i] };
            ExactParam::from_ratio(t.numer().clone(), t.denom().clone()).expect("finite")
        })
    };
    let (l, h) = (dot(&mu, &lo), dot(&mu, &hi));
    let theta0 = if has_edge { -&l / (&h - &l) } else { BigRational::zero() };
    let mut theta = vec![theta0.clone(); features.len()];
    let edge_owners: Vec<usize> = (0..features.len()).filter(|&i| matches!(features[i], Feature::Edge(_))).collect();
    let confirm = |fs: &[Finger]| spans(&WrenchSet::new(part, fs, None));
    let f = fingers(&theta);
    if confirm(&f) {
        return Some(f);
    }
    // Rank 2 here: all lines of force concurrent, or two fingers on one edge at the same
    // point. Slide a pair of edge fingers in opposite directions, keeping
    // sum mu_j tau_j = 0, until the rank comes back (duplicated edges first).
    let weight = |owner: usize| -> BigRational {
        let j = ns.iter().position(|x| x.owner == owner).expect("edge normal");
        &mu[j] * (&hi[j] - &lo[j])
    };
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for (x, &a) in edge_owners.iter().enumerate() {
        for &b in &edge_owners[x + 1..] {
            pairs.push((a, b));
        }
    }
    pairs.sort_by_key(|&(a, b)| features[a] != features[b]);
    let inside = |x: &BigRational| x.is_positive() && *x < BigRational::one();
    for (a, b) in pairs {
        let (wa, wb) = (weight(a), weight(b));
        let mut delta = theta0.clone().min(BigRational::one() - &theta0) / BigRational::from_integer(BigInt::from(2));
        for _ in 0..64 {
            for sign in [1i32, -1] {
                let d = &delta * BigRational::from_integer(BigInt::from(sign));
                theta[a] = &theta0 + &d;
                theta[b] = &theta0 - &d * &wa / &wb;
                if inside(&theta[a]) && inside(&theta[b]) {
                    let f = fingers(&theta);
                    if confirm(&f) {
                        return Some(f);
                    }
                }
            }
            delta /= BigRational::from_integer(BigInt::from(3));
        }
        theta[a] = theta0.clone();
        theta[b] = theta0.clone();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::{check_grasp, CheckOptions};
    use rand::{Rng, SeedableRng};

    /// The static torque bound of the four-generator witness against the exact torque
    /// (rationals), on random stars with coordinates that are not small integers, both
    /// orientations, and parameters anywhere in `(0, 1)`.
    #[test]
    fn bounded_edge_torques_contain_the_exact_ones() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(21);
        let mut checked = 0;
        for seed in 0..40 {
            let Ok(star) = random_star(&mut rng, 5 + seed % 9, false) else { continue };
            let v: Vec<[f64; 2]> = (0..star.len()).map(|i| star.working_vertex(i).map(|x| x * 37.1 + 1000.3)).collect();
            let v = if seed % 2 == 0 { v } else { v.into_iter().rev().collect() };
            let part = Polygon::new(v).unwrap();
            let table = NormalTable::new(&part);
            for e in 0..part.len() {
                let exact = &normals::<Dyadic>(&part, &[Feature::Edge(e)])[0];
                let (ta, tb) = if part.sigma() > 0.0 { (&exact.lo, &exact.hi) } else { (&exact.hi, &exact.lo) };
                let (ta, tb) = (rational(ta), rational(tb));
                for _ in 0..50 {
                    let t: f64 = rng.gen_range(0.0..1.0);
                    let w = table.edge_wrench_bounded(e, t);
                    let want = &ta + BigRational::from_float(t).unwrap() * (&tb - &ta);
                    let off = (want - BigRational::from_float(w[2].v).unwrap()).abs();
                    assert!(off <= BigRational::from_float(w[2].e).unwrap(), "edge {e} t {t}: {w:?}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
    }

    /// A random star polygon of `n` vertices (radii 1 to 3), with its vertices rounded
    /// to a grid of quarters when `grid` (collinear and parallel edges, exact data).
    fn random_star(rng: &mut rand::rngs::StdRng, n: usize, grid: bool) -> Result<Polygon, crate::part::PolygonError> {
        let mut ang: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
        ang.sort_by(f64::total_cmp);
        let v = ang.iter().map(|&a| {
            let r = rng.gen_range(1.0..3.0);
            let p = [r * a.cos(), r * a.sin()];
            if grid { [(p[0] * 4.0).round(), (p[1] * 4.0).round()] } else { p }
        });
        Polygon::new(v.collect())
    }

    /// The quick wrench set's decision against `check_grasp` on random placements of
    /// two to four fingers on random star polygons (doubles, and rounded to a grid),
    /// with doubled edges at one parameter (one wrench twice) and at two.
    #[test]
    fn quick_spans_decide_like_the_wrench_test() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(11);
        let mut seen = [0usize; 2];
        let (mut doubled, mut shortcut) = (0, 0);
        for seed in 0..40 {
            let n = 6 + seed % 10;
            let Ok(part) = random_star(&mut rng, n, seed % 2 == 1) else { continue };
            let table = NormalTable::new(&part);
            let cv = part.concave_vertices();
            for _ in 0..400 {
                let k = rng.gen_range(2..=4);
                let mut fingers: Vec<Finger> = Vec::new();
                while fingers.len() < k {
                    let f = if !cv.is_empty() && rng.gen_bool(0.3) {
                        Finger::Vertex { vertex: cv[rng.gen_range(0..cv.len())] }
                    } else if !fingers.is_empty() && rng.gen_bool(0.3) {
                        // The last finger again (an edge at one parameter), or its edge elsewhere.
                        match fingers.last().unwrap().clone() {
                            Finger::Edge { edge, t } if rng.gen_bool(0.5) => Finger::Edge { edge, t },
                            Finger::Edge { edge, .. } => Finger::edge(edge, rng.gen_range(0.01..0.99)),
                            v => v,
                        }
                    } else {
                        Finger::edge(rng.gen_range(0..part.len()), rng.gen_range(0.01..0.99))
                    };
                    if matches!(f, Finger::Vertex { .. }) && fingers.contains(&f) {
                        continue;
                    }
                    fingers.push(f);
                }
                let twins = (0..k).any(|i| (0..i).any(|j| fingers[i] == fingers[j] && matches!(fingers[i], Finger::Edge { .. })));
                doubled += twins as usize;
                let want = check_grasp(&part, &fingers, None, CheckOptions::default()).unwrap().form_closure;
                assert_eq!(table.spans_quick(&fingers), want, "seed {seed}: {fingers:?}");
                seen[want as usize] += 1;
                let q = QuickSet::new(&table, &fingers);
                if (5..=6).contains(&q.len) && q.spanning_four().is_some() {
                    assert!(want, "four of the generators span, so all do: {fingers:?}");
                    shortcut += 1;
                }
            }
        }
        assert!(seen[0] > 1000 && seen[1] > 100 && doubled > 500 && shortcut > 50, "{seen:?} {doubled} {shortcut}");
    }

    /// The four-generator witness against `check_grasp`, on every combination of three
    /// or four distinct features (edges and concave vertices) of random stars (doubles
    /// and grid points) and regular polygons (parallel and concurrent normals): wherever
    /// it gives fingers they hold exactly, and it gives them for most admitted
    /// combinations of the random stars, with and without vertices, and none of the
    /// regular polygons.
    #[test]
    fn four_generator_witnesses_hold() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(12);
        let mut parts = Vec::new();
        for seed in 0..24 {
            let n = 6 + seed % 7;
            if let Ok(part) = random_star(&mut rng, n, seed % 2 == 1) {
                parts.push((part, true));
            }
        }
        for n in [5, 6, 7, 8, 12] {
            let v = (0..n).map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [a.cos(), a.sin()]
            });
            parts.push((Polygon::new(v.clone().collect()).unwrap(), false));
            parts.push((Polygon::new(v.rev().collect()).unwrap(), false));
        }
        // [admitted, direct] per kind: four edges, with vertices.
        let mut tally = [[0usize; 2]; 2];
        let mut regular = 0;
        for (part, random) in &parts {
            let table = NormalTable::new(part);
            let mut pool: Vec<Feature> = (0..part.len()).map(Feature::Edge).collect();
            pool.extend(part.concave_vertices().into_iter().map(Feature::Vertex));
            let p = pool.len();
            let mut combos: Vec<Vec<Feature>> = Vec::new();
            for a in 0..p {
                for b in a + 1..p {
                    for c in b + 1..p {
                        combos.push(vec![pool[a], pool[b], pool[c]]);
                        for d in c + 1..p {
                            combos.push(vec![pool[a], pool[b], pool[c], pool[d]]);
                        }
                    }
                }
            }
            for fs in combos {
                let ok = table.admits(&fs);
                let kind = fs.iter().any(|f| matches!(f, Feature::Vertex(_))) as usize;
                if *random && ok {
                    tally[kind][0] += 1;
                }
                let Some(w) = table.four_generator_witness(&fs) else { continue };
                assert!(ok, "a witness for a combination that does not admit one: {fs:?}");
                let held = check_grasp(part, &w, None, CheckOptions::default()).unwrap().form_closure;
                assert!(held, "{fs:?}: {w:?}");
                if *random {
                    tally[kind][1] += 1;
                } else {
                    regular += 1;
                }
            }
        }
        // Regular polygons: every normal passes through the centre at theta = 1/2, so
        // the common position has rank 2 and the general construction must decide.
        let most = |[admitted, direct]: [usize; 2]| admitted > 200 && direct * 10 > admitted * 6;
        assert!(most(tally[0]) && most(tally[1]) && regular == 0, "{tally:?}, {regular} regular");
    }
}
