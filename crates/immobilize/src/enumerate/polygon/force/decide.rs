//! The force-closure decision of one combination (its corner wrenches positively span)
//! and its witness placement: below the search, importing none of it.

use num_bigint::BigInt;

use crate::closure::positive_span::{separating_pair, Separator, SpanPredicates};
use crate::kernel::{cross3, cross_nonzero_static, det3, det3_static, Dyadic, ExactParam, Sign};
use crate::enumerate::polygon::combination::region::best_force_region;
use crate::part::{Feature, Finger, Polygon};
use crate::wrench::WrenchSet;
use super::table::{Corner, Table, PER};

/// A selection of corners (the generators of a candidate multiset): at most `N / 4`
/// features (12 for the three of the search, 32 for the eight fingers of one question).
pub(crate) struct Sel<'t, const N: usize> {
    t: &'t Table,
    pub(crate) idx: [u32; N],
    pub(crate) len: usize,
}

impl<'t, const N: usize> Sel<'t, N> {
    pub(crate) fn of(t: &'t Table, feats: &[u32]) -> Sel<'t, N> {
        assert!(feats.len() * PER <= N, "{} features: at most {} in one selection", feats.len(), N / PER);
        let mut idx = [0u32; N];
        let mut len = 0;
        for &f in feats {
            for c in 0..PER {
                idx[len] = f * PER as u32 + c as u32;
                len += 1;
            }
        }
        Sel { t, idx, len }
    }
    fn corner(&self, i: usize) -> &Corner {
        &self.t.corners[self.idx[i] as usize]
    }
}

impl<const N: usize> SpanPredicates for Sel<'_, N> {
    fn len(&self) -> usize {
        self.len
    }
    fn orient(&self, i: usize, j: usize, k: usize) -> Sign {
        let (a, b, c) = (self.corner(i), self.corner(j), self.corner(k));
        if a.point == b.point && b.point == c.point {
            // Forces through one point span a plane of wrenches: an exact zero that no
            // filter can certify on inexact data.
            return Sign::Zero;
        }
        if let Some(s) = det3_static(&a.approx, &b.approx, &c.approx) {
            return s;
        }
        if let Some(s) = det3(&a.approx, &b.approx, &c.approx).sign() {
            return s;
        }
        det3(&a.exact, &b.exact, &c.exact).sign()
    }
    fn parallel(&self, i: usize, j: usize) -> bool {
        let (a, b) = (self.corner(i), self.corner(j));
        if cross_nonzero_static(&a.approx, &b.approx) {
            return false;
        }
        let c = cross3(&a.approx, &b.approx);
        if c.iter().any(|x| matches!(x.sign(), Some(Sign::Positive | Sign::Negative))) {
            return false;
        }
        if c.iter().all(|x| x.sign() == Some(Sign::Zero)) {
            return true;
        }
        cross3(&a.exact, &b.exact).iter().all(|x| x.sign().is_zero())
    }
}

/// Does the multiset (distinct table features) admit force closure? Exact. The corner
/// lemma (module [`super`]) holds for any number of features: the search asks about two
/// and three, a check about up to eight.
pub(crate) fn closes(t: &Table, feats: &[u32]) -> Result<(), Option<Separator>> {
    if feats.len() * PER <= 12 {
        separating_pair(&Sel::<12>::of(t, feats))
    } else {
        separating_pair(&Sel::<{ 4 * crate::part::MAX_FINGERS }>::of(t, feats))
    }
}

/// Positive weights (doubles) balancing the corners of `feats`, or `None`: the
/// analytic centre of the balancing weights, so that no corner is starved and the
/// placements come out well inside the force-closure region.
fn float_weights(t: &Table, feats: &[u32]) -> Option<Vec<f64>> {
    // Torque in units of the part's size (a linear change of wrench coordinates keeps
    // every balance), each corner scaled to unit length.
    let size = t.size;
    let g: Vec<[f64; 3]> = feats
        .iter()
        .flat_map(|&f| (0..PER).map(move |c| f as usize * PER + c))
        .map(|i| {
            let w = t.corners[i].local;
            [w[0], w[1], w[2] / size]
        })
        .collect();
    let k = g.len();
    let scale: Vec<f64> = g.iter().map(|w| (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()).collect();
    let g: Vec<[f64; 3]> = g.iter().zip(&scale).map(|(w, s)| [w[0] / s, w[1] / s, w[2] / s]).collect();
    let mut lam = vec![1.0 / k as f64; k];
    if !centre(&g, &mut lam) {
        lam = triple_start(&g)?;
        let total: f64 = lam.iter().sum();
        lam.iter_mut().for_each(|l| *l /= total);
        if !centre(&g, &mut lam) {
            return None;
        }
    }
    Some(lam.iter().zip(&scale).map(|(l, s)| l / s).collect())
}

/// Positive balancing weights from one decomposition per corner: `-g` as a
/// nonnegative combination of three corners (the fallback start of [`centre`]).
fn triple_start(g: &[[f64; 3]]) -> Option<Vec<f64>> {
    let k = g.len();
    let det = |a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]| {
        a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])
    };
    let mut lam = vec![0.0; k];
    for q in 0..k {
        let neg = [-g[q][0], -g[q][1], -g[q][2]];
        let mut best: Option<(f64, [usize; 3], [f64; 3])> = None;
        for a in 0..k {
            for b in a + 1..k {
                for c in b + 1..k {
                    let d = det(&g[a], &g[b], &g[c]);
                    if d.abs() < 1e-12 {
                        continue;
                    }
                    let x = [det(&neg, &g[b], &g[c]) / d, det(&g[a], &neg, &g[c]) / d, det(&g[a], &g[b], &neg) / d];
                    if x[0].min(x[1]).min(x[2]) >= 0.0 && best.is_none_or(|b| d.abs() > b.0) {
                        best = Some((d.abs(), [a, b, c], x));
                    }
                }
            }
        }
        let (_, tri, x) = best?;
        lam[q] += 1.0;
        for l in 0..3 {
            lam[tri[l]] += x[l];
        }
    }
    Some(lam)
}

/// Newton's method (with an infeasible start) for the analytic centre of
/// `{l > 0 : sum l_i g_i = 0, sum l_i = 1}`, the maximiser of `sum log l_i`. Returns
/// whether it converged to positive weights that balance to rounding.
fn centre(g: &[[f64; 3]], lam: &mut [f64]) -> bool {
    let k = g.len();
    let residual = |lam: &[f64]| {
        let mut r = [0.0f64, 0.0, 0.0, -1.0];
        for i in 0..k {
            for c in 0..3 {
                r[c] += lam[i] * g[i][c];
            }
            r[3] += lam[i];
        }
        r
    };
    let balanced = |lam: &[f64]| residual(lam).iter().all(|x| x.abs() < 1e-12) && lam.iter().all(|&l| l > 0.0);
    for _ in 0..60 {
        let r = residual(lam);
        let mut m = [[0.0f64; 5]; 4];
        for i in 0..k {
            let b = [g[i][0], g[i][1], g[i][2], 1.0];
            let d2 = lam[i] * lam[i];
            for row in 0..4 {
                for col in 0..4 {
                    m[row][col] += d2 * b[row] * b[col];
                }
            }
        }
        // M y = 2 B l - b = B l + r, with r = B l - b.
        for row in 0..4 {
            let bl = if row == 3 { r[3] + 1.0 } else { r[row] };
            m[row][4] = bl + r[row];
        }
        for col in 0..4 {
            let piv = (col..4).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs())).unwrap();
            m.swap(col, piv);
            if m[col][col].abs() < 1e-300 {
                return false;
            }
            for row in 0..4 {
                if row != col {
                    let f = m[row][col] / m[col][col];
                    for c in col..5 {
                        m[row][c] -= f * m[col][c];
                    }
                }
            }
        }
        let y: [f64; 4] = std::array::from_fn(|row| m[row][4] / m[row][row]);
        let mut step = 1.0f64;
        let mut change = 0.0f64;
        // At most 32 corners (eight fingers of four): no allocation per step.
        let mut delta = [0.0f64; crate::part::MAX_FINGERS * PER];
        for i in 0..k {
            let by = g[i][0] * y[0] + g[i][1] * y[1] + g[i][2] * y[2] + y[3];
            let d = lam[i] - lam[i] * lam[i] * by;
            if d < 0.0 {
                step = step.min(0.9 * lam[i] / -d);
            }
            change = change.max((d / lam[i]).abs());
            delta[i] = d;
        }
        if !step.is_finite() || step <= 0.0 {
            return false;
        }
        for i in 0..k {
            lam[i] += step * delta[i];
        }
        if change < 1e-7 && balanced(lam) {
            return true;
        }
    }
    balanced(lam)
}

/// Exact positive weights balancing the corners of `feats` (which positively span).
fn exact_weights(t: &Table, feats: &[u32]) -> Option<Vec<Dyadic>> {
    let g: Vec<&[Dyadic; 3]> =
        feats.iter().flat_map(|&f| (0..PER).map(move |c| f as usize * PER + c)).map(|i| &t.corners[i].exact).collect();
    let k = g.len();
    let mut lam = vec![Dyadic::zero(); k];
    for q in 0..k {
        let neg = [g[q][0].neg(), g[q][1].neg(), g[q][2].neg()];
        let mut found = false;
        'search: for a in 0..k {
            for b in a + 1..k {
                for c in b + 1..k {
                    let d = det3(g[a], g[b], g[c]);
                    let sd = d.sign();
                    if sd.is_zero() {
                        continue;
                    }
                    let x = [det3(&neg, g[b], g[c]), det3(g[a], &neg, g[c]), det3(g[a], g[b], &neg)];
                    if x.iter().all(|v| v.sign().is_zero() || v.sign() == sd) {
                        let flip = sd == Sign::Negative;
                        lam[q] = lam[q].add(&d.abs());
                        for (l, v) in [a, b, c].into_iter().zip(x) {
                            lam[l] = lam[l].add(&if flip { v.neg() } else { v });
                        }
                        found = true;
                        break 'search;
                    }
                }
            }
        }
        if !found {
            return None;
        }
    }
    Some(lam)
}

/// The exact rational `num / den` of two positive dyadics.
fn ratio(num: &Dyadic, den: &Dyadic) -> Option<ExactParam> {
    let (m1, e1) = num.parts();
    let (m2, e2) = den.parts();
    let (p, q): (BigInt, BigInt) =
        if e1 >= e2 { (m1 << ((e1 - e2) as usize), m2.clone()) } else { (m1.clone(), m2 << ((e2 - e1) as usize)) };
    ExactParam::from_ratio(p, q).ok()
}

/// Fingers from corner weights: an edge finger's `t` is its far endpoint's share.
fn fingers_from<W>(
    t: &Table,
    feats: &[u32],
    lam: &[W],
    share: impl Fn(&W, &W, &W, &W) -> Option<ExactParam>,
) -> Option<Vec<Finger>> {
    let mut out = Vec::with_capacity(feats.len());
    for (i, &f) in feats.iter().enumerate() {
        let w = &lam[i * PER..i * PER + PER];
        out.push(match t.features[f as usize] {
            Feature::Edge(e) => {
                let tt = share(&w[0], &w[1], &w[2], &w[3])?;
                if tt.cmp_int(0) != std::cmp::Ordering::Greater || tt.cmp_int(1) != std::cmp::Ordering::Less {
                    return None;
                }
                Finger::Edge { edge: e, t: tt }
            }
            Feature::Vertex(v) => Finger::vertex(v),
        });
    }
    Some(out)
}

pub(crate) fn placement_closes(part: &Polygon, fingers: &[Finger], mu: &ExactParam) -> bool {
    let ws = WrenchSet::new(part, fingers, Some(mu));
    crate::closure::positive_span::spans(&ws)
}

/// A force-closure placement of distinct features that admit one (checked exactly): the
/// centre of the combination's most robust force-closure box, at short decimals (at
/// least 3/4 of its margin about it), where a box of doubles with a positive margin
/// holds; else a placement built from a balance of the corner wrenches.
pub(crate) fn witness(part: &Polygon, t: &Table, mu: &ExactParam, feats: &[u32]) -> Vec<Finger> {
    let features: Vec<Feature> = feats.iter().map(|&i| t.features[i as usize]).collect();
    if let Some(r) = best_force_region(part, &features, mu, 0.0) {
        return r.centre(&features);
    }
    constructed(part, t, mu, feats)
}

/// The placement of [`witness`] built without the region: from a balance of the corner
/// wrenches (in doubles when that holds exactly, else exact).
fn constructed(part: &Polygon, t: &Table, mu: &ExactParam, feats: &[u32]) -> Vec<Finger> {
    if let Some(lam) = float_weights(t, feats) {
        let share = |a: &f64, b: &f64, c: &f64, d: &f64| ExactParam::from_f64((c + d) / (a + b + c + d)).ok();
        if let Some(f) = fingers_from(t, feats, &lam, share) {
            if placement_closes(part, &f, mu) {
                return f;
            }
        }
    }
    let lam = exact_weights(t, feats).expect("corners that positively span have a positive balance");
    let share = |a: &Dyadic, b: &Dyadic, c: &Dyadic, d: &Dyadic| ratio(&c.add(d), &a.add(b).add(c).add(d));
    let f = fingers_from(t, feats, &lam, share).expect("exact weights give interior placements");
    debug_assert!(placement_closes(part, &f, mu));
    f
}

/// A placement for a redundant multiset: the closing sub-multiset's witness, and the
/// other fingers anywhere (more fingers never lose force closure).
pub(crate) fn padded(sub: Vec<Finger>, extra: Feature) -> Vec<Finger> {
    let mut f = sub;
    let placed = match extra {
        Feature::Edge(e) => {
            // A second finger on an edge already used goes half-way to its first.
            let t = f
                .iter()
                .find_map(|g| match g {
                    Finger::Edge { edge, t } if *edge == e => Some(t.value() / 2.0),
                    _ => None,
                })
                .unwrap_or(0.5);
            Finger::edge(e, t)
        }
        Feature::Vertex(v) => Finger::vertex(v),
    };
    f.push(placed);
    f
}

pub(crate) fn sort_fingers(mut f: Vec<Finger>) -> Vec<Finger> {
    f.sort_by(|a, b| {
        a.feature().cmp(&b.feature()).then_with(|| match (a, b) {
            (Finger::Edge { t: x, .. }, Finger::Edge { t: y, .. }) => x.value().total_cmp(&y.value()),
            _ => std::cmp::Ordering::Equal,
        })
    });
    f
}

/// Does the multiset of features (validated) admit a force-closure placement with
/// friction `mu`? Exact.
pub fn admits_force_closure(part: &Polygon, features: &[Feature], mu: &ExactParam) -> bool {
    if mu.sign().is_zero() {
        return crate::enumerate::polygon::combination::admits_form_closure(part, features);
    }
    let t = Table::new(part, mu);
    closes(&t, &distinct_ids(&t, features)).is_ok()
}

/// Table indices of the distinct features (a second finger on an edge adds nothing with
/// friction, see the module docs).
fn distinct_ids(t: &Table, features: &[Feature]) -> Vec<u32> {
    let mut ids: Vec<u32> =
        features.iter().map(|f| t.features.iter().position(|g| g == f).expect("validated feature") as u32).collect();
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// A force-closure placement (one finger per entry of `features`, in sorted feature
/// order, checked exactly) for a validated multiset that admits one, else `None`.
pub fn force_closure_witness(part: &Polygon, features: &[Feature], mu: &ExactParam) -> Option<Vec<Finger>> {
    if mu.sign().is_zero() {
        return crate::enumerate::polygon::combination::witness::form_closure_witness(part, features);
    }
    let t = Table::new(part, mu);
    let ids = distinct_ids(&t, features);
    closes(&t, &ids).ok()?;
    let mut fingers = witness(part, &t, mu, &ids);
    // A repeated edge gets its second finger beside the first.
    let mut sorted: Vec<Feature> = features.to_vec();
    sorted.sort();
    for w in sorted.windows(2) {
        if w[0] == w[1] {
            fingers = padded(fingers, w[0]);
        }
    }
    Some(sort_fingers(fingers))
}
