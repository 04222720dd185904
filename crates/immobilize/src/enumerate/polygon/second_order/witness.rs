//! Second-order witnesses: the fingers at the feet of a point where their lines of force
//! meet (the centre of the largest disc inside the slab region for three edges), with
//! where the normals meet and how much room there is ([`crate::grasp::Meet`]).

use num_bigint::BigInt;

use crate::enumerate::polygon::combination::witness::form_closure_witness;
use crate::grasp::{Grasp, Meet, Via};
use crate::kernel::{Approx, Dyadic, ExactParam, Ring, Sign};
use crate::part::{Feature, Finger, Polygon};
use super::candidate::{cf_of, Cand, Src};
use super::geometry::{cross, dot, meeting_point, pt, sub, Cf, Geometry, Seg};

/// `num / den` of two dyadics as an exact parameter.
fn ratio(num: &Dyadic, den: &Dyadic) -> ExactParam {
    let (mn, en) = num.parts();
    let (md, ed) = den.parts();
    let (n, d): (BigInt, BigInt) =
        if en >= ed { (mn.clone() << ((en - ed) as usize), md.clone()) } else { (mn.clone(), md.clone() << ((ed - en) as usize)) };
    // In lowest terms (the records print the fraction).
    let g = num_integer::Integer::gcd(&n, &d);
    let (n, d) = if g > BigInt::from(1) { (n / &g, d / &g) } else { (n, d) };
    ExactParam::from_ratio(n, d).expect("a nonzero finite ratio")
}

/// The finger on edge `e` (file orientation) at the foot of the rational point `(x/w, y/w)`.
fn foot(part: &Polygon, e: usize, x: &Dyadic, y: &Dyadic, w: &Dyadic) -> Finger {
    let (p, q) = part.working_edge(e);
    let px = Dyadic::from_f64(p[0]);
    let py = Dyadic::from_f64(p[1]);
    let dx = Dyadic::from_f64(q[0]).sub(&px);
    let dy = Dyadic::from_f64(q[1]).sub(&py);
    let num = dx.mul(&x.sub(&px.mul(w))).add(&dy.mul(&y.sub(&py.mul(w))));
    let den = dx.mul(&dx).add(&dy.mul(&dy)).mul(w);
    Finger::Edge { edge: e, t: ratio(&num, &den) }
}

/// Half-planes `u . p > c` of the three open slabs (floats, in coordinates relative to
/// `o`), the best-conditioned pair of slabs first.
fn slab_halfplanes(s: &[Seg; 3], o: [f64; 2]) -> Vec<([f64; 2], f64)> {
    let dirs: Vec<[f64; 2]> = s.iter().map(|g| [g.b[0] - g.a[0], g.b[1] - g.a[1]]).collect();
    let sin = |i: usize, j: usize| {
        let (a, b) = (dirs[i], dirs[j]);
        (a[0] * b[1] - a[1] * b[0]).abs() / (a[0].hypot(a[1]) * b[0].hypot(b[1]))
    };
    let order = [[0, 1, 2], [0, 2, 1], [1, 2, 0]]
        .into_iter()
        .max_by(|x, y| sin(x[0], x[1]).total_cmp(&sin(y[0], y[1])))
        .expect("three pairs");
    let mut hp = Vec::with_capacity(6);
    for &k in &order {
        let g = &s[k];
        let d = dirs[k];
        let (a, b) = ([g.a[0] - o[0], g.a[1] - o[1]], [g.b[0] - o[0], g.b[1] - o[1]]);
        hp.push((d, d[0] * a[0] + d[1] * a[1]));
        hp.push(([-d[0], -d[1]], -(d[0] * b[0] + d[1] * b[1])));
    }
    hp
}

/// Centre and radius of the largest disc inside the slab region (floats).
fn chebyshev(hp: &[([f64; 2], f64)]) -> Option<([f64; 2], f64)> {
    let mut best: Option<([f64; 2], f64)> = None;
    let m = hp.len();
    let norm: Vec<f64> = hp.iter().map(|h| h.0[0].hypot(h.0[1])).collect();
    for i in 0..m {
        for j in i + 1..m {
            for k in j + 1..m {
                // u . p - |u| r = c for the three constraints
                let row = |x: usize| [hp[x].0[0], hp[x].0[1], -norm[x], hp[x].1];
                let (a, b, c) = (row(i), row(j), row(k));
                let det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]);
                if det.abs() < 1e-300 {
                    continue;
                }
                let solve = |col: usize| {
                    let r = |v: [f64; 4]| {
                        let mut x = [v[0], v[1], v[2]];
                        x[col] = v[3];
                        x
                    };
                    let (a, b, c) = (r(a), r(b), r(c));
                    (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                        + a[2] * (b[0] * c[1] - b[1] * c[0]))
                        / det
                };
                let (x, y, r) = (solve(0), solve(1), solve(2));
                if !(x.is_finite() && y.is_finite() && r.is_finite()) || r <= 0.0 {
                    continue;
                }
                let ok = hp.iter().zip(&norm).all(|(h, &nu)| {
                    h.0[0] * x + h.0[1] * y - h.1 >= nu * r * (1.0 - 1e-9) - 1e-12 * (h.1.abs() + nu)
                });
                if ok && best.is_none_or(|b| r > b.1) {
                    best = Some(([x, y], r));
                }
            }
        }
    }
    best
}

/// Area of the slab region (floats): the parallelogram of the first two slabs clipped by
/// the third.
fn region_area(hp: &[([f64; 2], f64)]) -> f64 {
    // Start from a box around the parallelogram vertices, clip by all six half-planes.
    let mut poly: Vec<[f64; 2]> = Vec::new();
    for &(i, j) in &[(0usize, 2usize), (0, 3), (1, 3), (1, 2)] {
        let (u, c) = hp[i];
        let (w, e) = hp[j];
        let det = u[0] * w[1] - u[1] * w[0];
        if det == 0.0 {
            return 0.0;
        }
        poly.push([(c * w[1] - u[1] * e) / det, (u[0] * e - w[0] * c) / det]);
    }
    for &(u, c) in &hp[4..] {
        let mut next = Vec::new();
        for k in 0..poly.len() {
            let p = poly[k];
            let q = poly[(k + 1) % poly.len()];
            let fp = u[0] * p[0] + u[1] * p[1] - c;
            let fq = u[0] * q[0] + u[1] * q[1] - c;
            if fp >= 0.0 {
                next.push(p);
            }
            if (fp >= 0.0) != (fq >= 0.0) {
                let s = fp / (fp - fq);
                next.push([p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]);
            }
        }
        poly = next;
        if poly.is_empty() {
            return 0.0;
        }
    }
    let mut a = 0.0;
    for k in 0..poly.len() {
        let p = poly[k];
        let q = poly[(k + 1) % poly.len()];
        a += p[0] * q[1] - p[1] * q[0];
    }
    0.5 * a.abs()
}

/// Exactly: is the rational point `(x/w, y/w)`, `w > 0`, inside the open slab of `s`?
fn in_slab(s: Seg, x: &Dyadic, y: &Dyadic, w: &Dyadic) -> bool {
    let ax = Dyadic::from_f64(s.a[0]);
    let ay = Dyadic::from_f64(s.a[1]);
    let bx = Dyadic::from_f64(s.b[0]);
    let by = Dyadic::from_f64(s.b[1]);
    let dx = bx.sub(&ax);
    let dy = by.sub(&ay);
    let along = |px: &Dyadic, py: &Dyadic| dx.mul(&x.sub(&px.mul(w))).add(&dy.mul(&y.sub(&py.mul(w))));
    along(&ax, &ay).sign() == Sign::Positive && along(&bx, &by).sign() == Sign::Negative
}

/// Exactly: is the double point `c` inside the open slab of `s`?
fn in_slab_point(s: Seg, c: [f64; 2]) -> bool {
    fn eval<R: Ring>(s: Seg, c: [f64; 2]) -> Option<bool> {
        let a = pt::<R>(s.a);
        let b = pt::<R>(s.b);
        let d = sub(&b, &a);
        let p = pt::<R>(c);
        Some(
            dot(&d, &sub(&p, &a)).certain_sign()? == Sign::Positive
                && dot(&d, &sub(&p, &b)).certain_sign()? == Sign::Negative,
        )
    }
    eval::<Approx>(s, c).unwrap_or_else(|| {
        in_slab(s, &Dyadic::from_f64(c[0]), &Dyadic::from_f64(c[1]), &Dyadic::one())
    })
}

/// An exact rational point inside the open slab region: the average of the region's
/// vertices (each the crossing of two boundary lines, kept when it lies in every closed
/// slab).
fn exact_interior(s: &[Seg; 3]) -> (Dyadic, Dyadic, Dyadic) {
    // Boundary lines d . p = c of the slabs, with the slab's bounds (lo, hi).
    let mut lines: Vec<([Dyadic; 2], Dyadic, Dyadic, Dyadic)> = Vec::new();
    for g in s {
        let d = sub(&pt::<Dyadic>(g.b), &pt::<Dyadic>(g.a));
        let ca = dot(&d, &pt::<Dyadic>(g.a));
        let cb = dot(&d, &pt::<Dyadic>(g.b));
        lines.push((d.clone(), ca.clone(), ca.clone(), cb.clone()));
        lines.push((d, cb.clone(), ca, cb));
    }
    let (mut sx, mut sy, mut sw) = (Dyadic::zero(), Dyadic::zero(), Dyadic::one());
    let mut count = 0;
    for i in 0..6 {
        for j in i + 1..6 {
            if i / 2 == j / 2 {
                continue;
            }
            let (u, c, _, _) = &lines[i];
            let (v, e, _, _) = &lines[j];
            let mut det = cross(u, v);
            if det.sign().is_zero() {
                continue;
            }
            let mut x = c.mul(&v[1]).sub(&u[1].mul(e));
            let mut y = u[0].mul(e).sub(&v[0].mul(c));
            if det.sign() == Sign::Negative {
                det = det.neg();
                x = x.neg();
                y = y.neg();
            }
            let inside = lines.iter().all(|(d, _, lo, hi)| {
                let proj = d[0].mul(&x).add(&d[1].mul(&y));
                proj.sub(&lo.mul(&det)).sign() != Sign::Negative && proj.sub(&hi.mul(&det)).sign() != Sign::Positive
            });
            if inside {
                // sx/sw + x/det
                sx = sx.mul(&det).add(&x.mul(&sw));
                sy = sy.mul(&det).add(&y.mul(&sw));
                sw = sw.mul(&det);
                count += 1;
            }
        }
    }
    assert!(count >= 3, "an open slab region with a nonempty interior has at least three vertices");
    let k = Dyadic::from_f64(count as f64);
    (sx, sy, sw.mul(&k))
}

fn clearance(part: &Polygon, witness: &[Finger]) -> f64 {
    let mut c = f64::INFINITY;
    for f in witness {
        if let Finger::Edge { edge, t } = f {
            let t = t.value();
            c = c.min(t.min(1.0 - t) * part.working_edge_length(*edge));
        }
    }
    c
}

pub(crate) fn triple_grasp(g: &Geometry<'_>, tr: [usize; 3], witnesses: bool) -> Grasp {
    let features = tr.iter().map(|&e| Feature::Edge(e)).collect();
    if !witnesses {
        return Grasp::combination(features, false);
    }
    let s = [g.segs[tr[0]], g.segs[tr[1]], g.segs[tr[2]]];
    let o = s[0].a;
    let hp = slab_halfplanes(&s, o);
    // The centre of the largest disc, rounded to the coarsest power-of-two grid that keeps
    // it within half the radius (shorter exact fractions for the fingers).
    let centre = chebyshev(&hp).map(|(c, r)| {
        let step = 2f64.powi((r / 4.0).log2().floor() as i32);
        let snap = |x: f64, o: f64| {
            let y = x + o;
            if step.is_finite() && step > 0.0 { (y / step).round() * step } else { y }
        };
        let s = [snap(c[0], o[0]), snap(c[1], o[1])];
        (if s[0].is_finite() && s[1].is_finite() { s } else { [c[0] + o[0], c[1] + o[1]] }, r)
    });
    let (x, y, w, point) = match centre {
        Some((c, _)) if s.iter().all(|&sg| in_slab_point(sg, c)) =>
        {
            (Dyadic::from_f64(c[0]), Dyadic::from_f64(c[1]), Dyadic::one(), c)
        }
        _ => {
            let (x, y, w) = exact_interior(&s);
            let p = [x.to_f64() / w.to_f64(), y.to_f64() / w.to_f64()];
            (x, y, w, p)
        }
    };
    let witness: Vec<Finger> = tr.iter().map(|&e| foot(g.part, e, &x, &y, &w)).collect();
    let clear = clearance(g.part, &witness);
    let local = [point[0] - o[0], point[1] - o[1]];
    let radius = hp
        .iter()
        .map(|(u, c)| (u[0] * local[0] + u[1] * local[1] - c) / u[0].hypot(u[1]))
        .fold(f64::INFINITY, f64::min)
        .max(0.0);
    let meet = in_part_units(g.part, Meet { via: Via::Concurrent, point, area: region_area(&hp), radius, clearance: clear });
    Grasp { features, redundant: false, witness, meet: Some(Box::new(meet)), region: None, quality: f64::NAN }
}

/// The witness of a candidate.
pub(crate) fn cand_grasp(g: &Geometry<'_>, c: &Cand, form: &[(Vec<Feature>, Vec<Finger>)], witnesses: bool) -> Grasp {
    let features = c.features().to_vec();
    if !witnesses {
        return Grasp::combination(features, false);
    }
    let nan = f64::NAN;
    let (witness, via, point, area, radius) = match c.src {
        Src::Form(u32::MAX) => (
            form_closure_witness(g.part, &features).expect("admitted"),
            Via::FormClosure,
            [nan, nan],
            nan,
            nan,
        ),
        Src::Form(i) => (form[i as usize].1.clone(), Via::FormClosure, [nan, nan], nan, nan),
        Src::Csu(k) => {
            let cs = k.map(cf_of);
            let (q, half) = meeting_point(g, cs).expect("an admitted concurrent triple has a meeting point");
            let mut w = Vec::new();
            for &f in &features {
                w.push(match f {
                    Feature::Edge(e) => foot(g.part, e, &q[0], &q[1], &q[2]),
                    Feature::Vertex(v) => Finger::Vertex { vertex: v },
                });
            }
            // Both contacts of one vertex: their lines meet at the vertex itself.
            let shared = (0..3).find_map(|i| match (cs[i], cs[(i + 1) % 3]) {
                (Cf::Vc(a, _), Cf::Vc(b, _)) if a == b => Some(g.vpoint(a)),
                _ => None,
            });
            let p = shared.unwrap_or_else(|| [q[0].to_f64() / q[2].to_f64(), q[1].to_f64() / q[2].to_f64()]);
            (w, Via::Concurrent, p, 0.0, half)
        }
        Src::Pinch(k1, k2) => {
            let (c1, c2) = (cf_of(k1), cf_of(k2));
            // The pinching fingers on one normal line; any other edge finger at its middle.
            let line_point: Option<[Dyadic; 3]> = match (c1, c2) {
                (Cf::Edge(e1), Cf::Edge(e2)) => {
                    let (s1, s2) = (g.segs[e1], g.segs[e2]);
                    let a1 = pt::<Dyadic>(s1.a);
                    let d1 = sub(&pt::<Dyadic>(s1.b), &a1);
                    let lo = {
                        let x = dot(&d1, &a1);
                        let y = dot(&d1, &pt::<Dyadic>(s2.b));
                        if x.cmp_exact(&y) == std::cmp::Ordering::Greater { x } else { y }
                    };
                    let hi = {
                        let x = dot(&d1, &pt::<Dyadic>(s1.b));
                        let y = dot(&d1, &pt::<Dyadic>(s2.a));
                        if x.cmp_exact(&y) == std::cmp::Ordering::Less { x } else { y }
                    };
                    // sigma = (lo + hi) / 2; the point a1 + (sigma - d1.a1) / |d1|^2 d1
                    let two = Dyadic::from_f64(2.0);
                    let len2 = dot(&d1, &d1);
                    let num = lo.add(&hi).sub(&two.mul(&dot(&d1, &a1)));
                    let w = two.mul(&len2);
                    Some([a1[0].mul(&w).add(&num.mul(&d1[0])), a1[1].mul(&w).add(&num.mul(&d1[1])), w])
                }
                (Cf::Vc(cv, _), Cf::Edge(_)) | (Cf::Edge(_), Cf::Vc(cv, _)) => {
                    let p = g.vpoint(cv);
                    Some([Dyadic::from_f64(p[0]), Dyadic::from_f64(p[1]), Dyadic::one()])
                }
                _ => None,
            };
            let pinched: Vec<usize> = [c1, c2].iter().filter_map(|c| if let Cf::Edge(e) = c { Some(*e) } else { None }).collect();
            let mut w = Vec::new();
            for &f in &features {
                w.push(match f {
                    Feature::Edge(e) if pinched.contains(&e) => {
                        let q = line_point.as_ref().expect("a pinch with an edge has a line point");
                        foot(g.part, e, &q[0], &q[1], &q[2])
                    }
                    Feature::Edge(e) => Finger::Edge { edge: e, t: ExactParam::from_f64(0.5).expect("finite") },
                    Feature::Vertex(v) => Finger::Vertex { vertex: v },
                });
            }
            (w, Via::Pinch, [nan, nan], nan, nan)
        }
    };
    let clear = clearance(g.part, &witness);
    Grasp {
        features,
        redundant: false,
        witness,
        meet: Some(Box::new(in_part_units(g.part, Meet { via, point, area, radius, clearance: clear }))),
        region: None,
        quality: f64::NAN,
    }
}

/// A meet built in the working frame, in the part's unit (lengths times `2^scale`,
/// the area times `4^scale`).
fn in_part_units(part: &Polygon, m: Meet) -> Meet {
    let len = |x: f64| part.to_part_length(x);
    Meet {
        via: m.via,
        point: [len(m.point[0]), len(m.point[1])],
        area: len(len(m.area)),
        radius: len(m.radius),
        clearance: len(m.clearance),
    }
}
