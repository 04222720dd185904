//! The corner wrenches of a polygon's features for one `mu > 0`, with the direction
//! classes and translate groups the triple search cuts by.

use crate::kernel::{det2, Approx, Dyadic, ExactParam, Ring, Sign};
use crate::part::{Feature, Polygon};
use crate::wrench::{GeneratorSource, PointOfApplication};

/// Angular margin (radians) of the floating-point gap filter: far above its rounding.
pub(crate) const ANGLE_MARGIN: f64 = 1e-7;

/// Relative margin of the floating-point torque filter.
pub(crate) const TORQUE_MARGIN: f64 = 1e-9;

/// One corner wrench, exactly and approximately (torque about the coordinate origin),
/// with its unit force direction and point of application in doubles for the filters.
pub(crate) struct Corner {
    pub(crate) approx: [Approx; 3],
    pub(crate) exact: [Dyadic; 3],
    /// The same wrench with torque about the part's centre, in doubles (witnesses).
    pub(crate) local: [f64; 3],
    unit: [f64; 2],
    pub(crate) point: [f64; 2],
    /// `(unit, point x unit)`: the wrench of the unit force, for the filters.
    pub(crate) wf: [f64; 3],
}

/// A contiguous arc of force directions: angles `start .. start + width` (radians).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Arc {
    pub(crate) start: f64,
    pub(crate) width: f64,
}

/// Features sharing their cone directions: parallel edges with the same inward normal,
/// or concave vertices whose incident edges are pairwise so.
pub(crate) struct Class {
    pub(crate) arc: Arc,
    /// Unit cone directions shared by the members (2 for edges, 4 for vertices).
    pub(crate) dirs: Vec<[f64; 2]>,
    pub(crate) groups: Vec<Group>,
}

/// Members of a class that are translates of one another along one line (equal edge
/// vectors, collinear start points; or collinear vertices), in order along the line.
/// The torque coordinate `p x u` of their corners along a cone direction `u` is affine
/// in the position, so the members whose corners fall below (or above) a threshold are a
/// prefix or a suffix of the order: a binary search.
pub(crate) struct Group {
    pub(crate) members: Vec<u32>,
    /// Per direction, in member order: min and max over the member's points of `p x u`.
    kmin: Vec<Vec<f64>>,
    kmax: Vec<Vec<f64>>,
    /// Per direction: the keys increase (`Some(true)`) or decrease along the order, or
    /// `None` when they barely change (then the group is never cut along it).
    mono: Vec<Option<bool>>,
    /// When the part has few groups: bit masks (one bit per feature, `words` words
    /// each) of the first `j` members, `j = 0..=len`, so that a run of members becomes
    /// a mask in a few word operations.
    pub(crate) prefix: Vec<u64>,
}

/// Exactly: is `b1 - a1 == b2 - a2`?
fn same_vector(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2]) -> bool {
    fn eval<R: Ring>(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2], c: usize) -> R {
        R::from_f64(b1[c]).sub(&R::from_f64(a1[c])).sub(&R::from_f64(b2[c])).add(&R::from_f64(a2[c]))
    }
    (0..2).all(|c| match eval::<Approx>(a1, b1, a2, b2, c).sign() {
        Some(s) => s.is_zero(),
        None => eval::<Dyadic>(a1, b1, a2, b2, c).sign().is_zero(),
    })
}

impl Group {
    /// Splits the members of a class (feature ids; their points are corners 0 and 2 for
    /// an edge, corner 0 for a vertex) into translate groups.
    fn build(members: &[usize], is_edge: bool, corners: &[Corner], dirs: &[[f64; 2]]) -> Vec<Group> {
        let pts = |k: usize| -> ([f64; 2], [f64; 2]) {
            let a = corners[k * PER].point;
            (a, if is_edge { corners[k * PER + 2].point } else { a })
        };
        // (first member, second member if any, members). First the edges on one line
        // (their order along it is the order of their torque keys), then, among the
        // rest, translates along a common line (equal edge vectors, collinear starts) and
        // collinear vertices.
        let mut raw: Vec<(usize, Option<usize>, Vec<usize>)> = Vec::new();
        let mut rest: Vec<usize> = Vec::new();
        if is_edge {
            let mut lines: Vec<Vec<usize>> = Vec::new();
            for &k in members {
                let (a, _) = pts(k);
                match lines.iter_mut().rev().take(8).find(|l| {
                    let (a0, b0) = pts(l[0]);
                    crate::kernel::orient2d(a0, b0, a).is_zero()
                }) {
                    Some(l) => l.push(k),
                    None => lines.push(vec![k]),
                }
            }
            for l in lines {
                if l.len() == 1 {
                    rest.push(l[0]);
                } else {
                    raw.push((l[0], Some(l[1]), l));
                }
            }
        } else {
            rest.extend_from_slice(members);
        }
        let lines_end = raw.len();
        for &k in &rest {
            let (a, b) = pts(k);
            let found = raw[lines_end..].iter_mut().rev().take(8).find(|(f, second, _)| {
                let (a0, b0) = pts(*f);
                (!is_edge || same_vector(a0, b0, a, b))
                    && match second {
                        None => true,
                        Some(s1) => crate::kernel::orient2d(a0, pts(*s1).0, a).is_zero(),
                    }
            });
            match found {
                Some((_, second, ms)) => {
                    if second.is_none() {
                        *second = Some(k);
                    }
                    ms.push(k);
                }
                None => raw.push((k, None, vec![k])),
            }
        }
        raw.into_iter()
            .map(|(first, second, mut ms)| {
                let a0 = pts(first).0;
                let w = match second {
                    Some(s1) => {
                        let a1 = pts(s1).0;
                        [a1[0] - a0[0], a1[1] - a0[1]]
                    }
                    None => [1.0, 0.0],
                };
                let pos = |k: usize| {
                    let a = pts(k).0;
                    (a[0] - a0[0]) * w[0] + (a[1] - a0[1]) * w[1]
                };
                ms.sort_by(|&x, &y| pos(x).total_cmp(&pos(y)).then(x.cmp(&y)));
                let wn = w[0].hypot(w[1]);
                let mut kmin = Vec::with_capacity(dirs.len());
                let mut kmax = Vec::with_capacity(dirs.len());
                let mut mono = Vec::with_capacity(dirs.len());
                for u in dirs {
                    let key = |p: [f64; 2]| p[0] * u[1] - p[1] * u[0];
                    kmin.push(ms.iter().map(|&k| key(pts(k).0).min(key(pts(k).1))).collect());
                    kmax.push(ms.iter().map(|&k| key(pts(k).0).max(key(pts(k).1))).collect());
                    let slope = w[0] * u[1] - w[1] * u[0];
                    mono.push(if ms.len() == 1 || slope.abs() > 1e-6 * wn {
                        Some(slope > 0.0 || ms.len() == 1)
                    } else {
                        None
                    });
                }
                Group { members: ms.into_iter().map(|k| k as u32).collect(), kmin, kmax, mono, prefix: Vec::new() }
            })
            .collect()
    }

    /// The members that might break the ray `s` along direction `d`, as a prefix length
    /// and a suffix length of the order (`None`: all of them).
    pub(crate) fn cut(&self, d: usize, s: [f64; 3], base: f64, slack: f64) -> Option<(usize, usize)> {
        let m = self.members.len();
        let inc = self.mono[d]?;
        if s[2] == 0.0 {
            return if base <= slack { None } else { Some((0, 0)) };
        }
        let thr = (slack - base) / s[2];
        Some(if s[2] > 0.0 {
            // Members with a corner key below thr.
            let k = &self.kmin[d];
            if inc {
                (k.partition_point(|&x| x < thr), 0)
            } else {
                (0, m - k.partition_point(|&x| x >= thr))
            }
        } else {
            // Members with a corner key above thr.
            let k = &self.kmax[d];
            if inc {
                (0, m - k.partition_point(|&x| x <= thr))
            } else {
                (k.partition_point(|&x| x > thr), 0)
            }
        })
    }
}

/// The corner wrenches, arcs and classes of a part for one `mu > 0`.
pub(crate) struct Table {
    pub(crate) features: Vec<Feature>,
    pub(crate) corners: Vec<Corner>,
    pub(crate) arcs: Vec<Arc>,
    pub(crate) classes: Vec<Class>,
    /// Bound on |p| over the part (torques of unit forces).
    pub(crate) radius: f64,
    /// The part's size (bounding-box diagonal), the length unit of the witnesses.
    pub(crate) size: f64,
    /// Groups carry prefix masks ([`Table::build_masks`]).
    pub(crate) masks: bool,
}

pub(crate) const PER: usize = 4;

fn angle(v: [f64; 2]) -> f64 {
    v[1].atan2(v[0])
}

pub(crate) fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r >= t {
        0.0
    } else {
        r
    }
}

/// Exactly: do `b1 - a1` and `b2 - a2` point the same way?
fn same_direction(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2]) -> bool {
    fn eval<R: Ring>(a1: [f64; 2], b1: [f64; 2], a2: [f64; 2], b2: [f64; 2]) -> (R, R) {
        let d = |a: [f64; 2], b: [f64; 2]| {
            (R::from_f64(b[0]).sub(&R::from_f64(a[0])), R::from_f64(b[1]).sub(&R::from_f64(a[1])))
        };
        let (ux, uy) = d(a1, b1);
        let (vx, vy) = d(a2, b2);
        (det2(&ux, &uy, &vx, &vy), ux.mul(&vx).add(&uy.mul(&vy)))
    }
    let (c, d) = eval::<Approx>(a1, b1, a2, b2);
    let (c, d) = match (c.sign(), d.sign()) {
        (Some(c), Some(d)) => (c, d),
        _ => {
            let (c, d) = eval::<Dyadic>(a1, b1, a2, b2);
            (c.sign(), d.sign())
        }
    };
    c.is_zero() && d == Sign::Positive
}

impl Table {
    pub(crate) fn new(part: &Polygon, mu: &ExactParam) -> Table {
        let n = part.len();
        let sigma = part.sigma();
        let bb = part.working_bbox();
        let centre = [0.5 * (bb[0] + bb[2]), 0.5 * (bb[1] + bb[3])];
        let radius = bb.iter().fold(0.0f64, |r, x| r.max(x.abs())) * std::f64::consts::SQRT_2;
        let mut features: Vec<Feature> = (0..n).map(Feature::Edge).collect();
        features.extend(part.concave_vertices().into_iter().map(Feature::Vertex));
        let corner = |a: [f64; 2], b: [f64; 2], p: [f64; 2], s: f64| {
            let source = GeneratorSource {
                a,
                b,
                sigma,
                point: PointOfApplication::At(p),
                friction: Some((mu.clone(), s)),
                finger: 0,
            };
            let approx = source.eval::<Approx>();
            let exact = source.eval::<Dyadic>();
            let l = source.about(centre).eval::<Approx>();
            let (fx, fy) = (approx[0].v, approx[1].v);
            let norm = fx.hypot(fy);
            let unit = [fx / norm, fy / norm];
            let wf = [unit[0], unit[1], p[0] * unit[1] - p[1] * unit[0]];
            Corner { approx, exact, local: [l[0].v, l[1].v, l[2].v], unit, point: p, wf }
        };
        let mut corners = Vec::with_capacity(features.len() * PER);
        for f in &features {
            match *f {
                Feature::Edge(e) => {
                    let (a, b) = part.working_edge(e);
                    for p in [a, b] {
                        corners.push(corner(a, b, p, 1.0));
                        corners.push(corner(a, b, p, -1.0));
                    }
                }
                Feature::Vertex(v) => {
                    let p = part.working_vertex(v);
                    for e in [(v + n - 1) % n, v] {
                        let (a, b) = part.working_edge(e);
                        corners.push(corner(a, b, p, 1.0));
                        corners.push(corner(a, b, p, -1.0));
                    }
                }
            }
        }
        // Arcs: directions relative to the feature's middle direction.
        let arcs: Vec<Arc> = (0..features.len())
            .map(|k| {
                let c = &corners[k * PER..k * PER + PER];
                let (mx, my) = c.iter().fold((0.0, 0.0), |(x, y), g| (x + g.unit[0], y + g.unit[1]));
                let mid = angle([mx, my]);
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for g in c {
                    let mut r = angle(g.unit) - mid;
                    while r > std::f64::consts::PI {
                        r -= std::f64::consts::TAU;
                    }
                    while r < -std::f64::consts::PI {
                        r += std::f64::consts::TAU;
                    }
                    lo = lo.min(r);
                    hi = hi.max(r);
                }
                Arc { start: wrap(mid + lo), width: hi - lo }
            })
            .collect();
        let classes = Self::classes(part, &features, &corners, &arcs);
        let size = part.working_diameter();
        let mut t = Table { features, corners, arcs, classes, radius, size, masks: false };
        t.build_masks();
        t
    }

    /// Groups features whose cone directions are exactly parallel (and same-sensed).
    fn classes(part: &Polygon, features: &[Feature], corners: &[Corner], arcs: &[Arc]) -> Vec<Class> {
        let n = part.len();
        // The edges whose direction decides a feature's cone directions.
        let dir_edges = |f: Feature| -> Vec<usize> {
            match f {
                Feature::Edge(e) => vec![e],
                Feature::Vertex(v) => vec![(v + n - 1) % n, v],
            }
        };
        let mut order: Vec<usize> = (0..features.len()).collect();
        let key = |k: usize| {
            let is_v = matches!(features[k], Feature::Vertex(_));
            (is_v, corners[k * PER].unit, corners[k * PER + PER - 1].unit)
        };
        order.sort_by(|&i, &j| {
            let (vi, ai, bi) = key(i);
            let (vj, aj, bj) = key(j);
            vi.cmp(&vj).then(angle(ai).total_cmp(&angle(aj))).then(angle(bi).total_cmp(&angle(bj))).then(i.cmp(&j))
        });
        let same = |i: usize, j: usize| -> bool {
            let (ei, ej) = (dir_edges(features[i]), dir_edges(features[j]));
            ei.len() == ej.len()
                && ei.iter().zip(&ej).all(|(&x, &y)| {
                    let (a1, b1) = part.working_edge(x);
                    let (a2, b2) = part.working_edge(y);
                    same_direction(a1, b1, a2, b2)
                })
        };
        // Float keys may interleave exactly parallel groups; group by exact tests
        // against the representatives of nearby groups.
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut start_of_run = 0usize;
        for (pos, &k) in order.iter().enumerate() {
            let mut placed = false;
            // Candidate groups: those opened within the current run of float-equal keys.
            let from = start_of_run.min(groups.len());
            for g in groups[from..].iter_mut() {
                if same(g[0], k) {
                    g.push(k);
                    placed = true;
                    break;
                }
            }
            if !placed {
                let close = pos > 0 && {
                    let (vi, ai, bi) = key(order[pos - 1]);
                    let (vk, ak, bk) = key(k);
                    vi == vk && (angle(ai) - angle(ak)).abs() < 1e-9 && (angle(bi) - angle(bk)).abs() < 1e-9
                };
                if !close {
                    start_of_run = groups.len();
                }
                groups.push(vec![k]);
            }
        }
        groups
            .into_iter()
            .map(|members| {
                let first = members[0];
                let nd = if matches!(features[first], Feature::Edge(_)) { 2 } else { 4 };
                let dirs: Vec<[f64; 2]> = (0..nd).map(|d| corners[first * PER + d].unit).collect();
                let groups = Group::build(&members, nd == 2, corners, &dirs);
                // The widest member arc (vertex arcs differ with their edges' lengths
                // only by rounding).
                let arc =
                    members.iter().map(|&k| arcs[k]).fold(arcs[first], |a, b| if b.width > a.width { b } else { a });
                let arc = Arc { start: wrap(arc.start - ANGLE_MARGIN), width: arc.width + 2.0 * ANGLE_MARGIN };
                Class { arc, dirs, groups }
            })
            .collect()
    }

    pub(crate) fn len(&self) -> usize {
        self.features.len()
    }
}
