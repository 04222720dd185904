//! Planar wrenches of point fingers on a polygon: the generators of a grasp, evaluated in
//! any [`Ring`](crate::kernel::Ring), and the set of them with filtered and exact values.

use std::cell::OnceCell;

use crate::kernel::{cross3, cross_nonzero_static, det3, det3_static, Approx, Dyadic, ExactParam, Ring, Sign};
use crate::part::{Finger, Polygon};

/// Where a generator's point of application lies.
#[derive(Clone, Debug)]
pub enum PointOfApplication {
    /// On the edge `a + t d` of its normal.
    OnEdge(ExactParam),
    /// At a fixed point (a concave vertex).
    At([f64; 2]),
}

/// The recipe of one generator wrench: the edge whose inward normal it pushes along,
/// where it is applied, and which friction-cone edge (if any) it is.
#[derive(Clone, Debug)]
pub struct GeneratorSource {
    pub a: [f64; 2],
    pub b: [f64; 2],
    /// +1 when the inward normal is the left normal of `b - a`, -1 otherwise.
    pub sigma: f64,
    pub point: PointOfApplication,
    /// `(mu, +1 | -1)`: the cone edge `n + s mu d`.
    pub friction: Option<(ExactParam, f64)>,
    /// Index of the finger (in the grasp) that produces it.
    pub finger: usize,
}

impl GeneratorSource {
    /// The (positively rescaled) wrench in the ring R.
    pub fn eval<R: Ring>(&self) -> [R; 3] {
        let ax = R::from_f64(self.a[0]);
        let ay = R::from_f64(self.a[1]);
        let dx = R::from_f64(self.b[0]).sub(&ax);
        let dy = R::from_f64(self.b[1]).sub(&ay);
        let (nx, ny) = if self.sigma > 0.0 { (dy.neg(), dx.clone()) } else { (dy.clone(), dx.neg()) };
        let (fx, fy) = match &self.friction {
            None => (nx, ny),
            Some((mu, s)) => {
                let (num, den) = R::from_param(mu);
                let (tx, ty) = (num.mul(&dx), num.mul(&dy));
                let (bx, by) = (den.mul(&nx), den.mul(&ny));
                if *s > 0.0 {
                    (bx.add(&tx), by.add(&ty))
                } else {
                    (bx.sub(&tx), by.sub(&ty))
                }
            }
        };
        match &self.point {
            PointOfApplication::OnEdge(t) => {
                // w * den_t = (den f, den (a x f) + num (d x f))
                let (num, den) = R::from_param(t);
                let axf = ax.mul(&fy).sub(&ay.mul(&fx));
                let dxf = dx.mul(&fy).sub(&dy.mul(&fx));
                [den.mul(&fx), den.mul(&fy), den.mul(&axf).add(&num.mul(&dxf))]
            }
            PointOfApplication::At(p) => {
                let px = R::from_f64(p[0]);
                let py = R::from_f64(p[1]);
                let pxf = px.mul(&fy).sub(&py.mul(&fx));
                [fx, fy, pxf]
            }
        }
    }
}

impl GeneratorSource {
    /// The same generator with torque about `origin` instead of the coordinate origin
    /// (a shear of wrench space with determinant 1: every sign and ratio of
    /// determinants is kept, and constructions far from the origin stay accurate).
    pub fn about(&self, origin: [f64; 2]) -> GeneratorSource {
        let sh = |p: [f64; 2]| [p[0] - origin[0], p[1] - origin[1]];
        let mut g = self.clone();
        g.a = sh(self.a);
        g.b = sh(self.b);
        if let PointOfApplication::At(p) = self.point {
            g.point = PointOfApplication::At(sh(p));
        }
        g
    }

    /// The positive factor `eval::<Dyadic>` multiplies this generator by (the
    /// denominator of its finger parameter), as a double.
    pub fn exact_scale(&self) -> f64 {
        match &self.point {
            PointOfApplication::OnEdge(t) => t.exact_pair().1.to_f64(),
            PointOfApplication::At(_) => 1.0,
        }
    }
}

/// One generator with its filtered value.
#[derive(Clone, Debug)]
pub struct Generator {
    pub source: GeneratorSource,
    pub approx: [Approx; 3],
}

/// The generator wrenches of a grasp, with exact values computed on first need.
#[derive(Debug)]
pub struct WrenchSet {
    gens: Vec<Generator>,
    exact: OnceCell<Vec<[Dyadic; 3]>>,
}

impl WrenchSet {
    /// The generators of already validated fingers: one per frictionless edge finger,
    /// two per concave vertex; friction doubles each.
    pub fn new(part: &Polygon, fingers: &[Finger], mu: Option<&ExactParam>) -> WrenchSet {
        let sigma = part.sigma();
        let mut gens = Vec::with_capacity(fingers.len() * 4);
        let mut push = |a: [f64; 2], b: [f64; 2], point: PointOfApplication, finger: usize| {
            let mut add = |friction: Option<(ExactParam, f64)>| {
                let source = GeneratorSource { a, b, sigma, point: point.clone(), friction, finger };
                let approx = source.eval::<Approx>();
                gens.push(Generator { source, approx });
            };
            match mu {
                None => add(None),
                Some(m) => {
                    add(Some((m.clone(), 1.0)));
                    add(Some((m.clone(), -1.0)));
                }
            }
        };
        for (k, f) in fingers.iter().enumerate() {
            match f {
                Finger::Edge { edge, t } => {
                    let (a, b) = part.working_edge(*edge);
                    push(a, b, PointOfApplication::OnEdge(t.clone()), k);
                }
                Finger::Vertex { vertex } => {
                    let n = part.len();
                    let v = part.working_vertex(*vertex);
                    let (pa, pb) = part.working_edge((*vertex + n - 1) % n);
                    push(pa, pb, PointOfApplication::At(v), k);
                    let (na, nb) = part.working_edge(*vertex);
                    push(na, nb, PointOfApplication::At(v), k);
                }
            }
        }
        WrenchSet { gens, exact: OnceCell::new() }
    }

    /// A set from generators whose filtered values the caller has computed (rigorous
    /// `Approx` bounds of the values `source.eval` gives).
    pub fn from_generators(gens: Vec<Generator>) -> WrenchSet {
        WrenchSet { gens, exact: OnceCell::new() }
    }

    pub fn len(&self) -> usize {
        self.gens.len()
    }
    pub fn is_empty(&self) -> bool {
        self.gens.is_empty()
    }
    pub fn generators(&self) -> &[Generator] {
        &self.gens
    }

    /// Exact generator values (rescaled by positive factors), in the part's working
    /// frame ([`Polygon::scale`]: forces times `2^-scale`, torques times `4^-scale`).
    pub fn exact(&self) -> &[[Dyadic; 3]] {
        self.exact.get_or_init(|| self.gens.iter().map(|g| g.source.eval::<Dyadic>()).collect())
    }

    /// [`WrenchSet::exact`] in the part's own coordinates (forces times `2^scale`, torques
    /// times `4^scale`), for users who read the wrenches.
    pub fn exact_in_part_units(&self, part: &Polygon) -> Vec<[Dyadic; 3]> {
        let s = i64::from(part.scale());
        self.exact().iter().map(|[x, y, z]| [x.mul_pow2(s), y.mul_pow2(s), z.mul_pow2(2 * s)]).collect()
    }

    /// [`WrenchSet::exact_in_part_units`] as exact fractions `"p/q"` (or `"p"`), also for
    /// parts read from decimals ([`Polygon::with_decimals`]: forces then divided by
    /// `10^decimals`, torques by `100^decimals`, which doubles cannot hold exactly).
    pub fn exact_fractions_in_part_units(&self, part: &Polygon) -> Vec<[String; 3]> {
        let k = part.decimals();
        let text = |d: &Dyadic, power: u32| -> String {
            if k == 0 {
                return d.to_fraction_string();
            }
            let (m, e) = d.parts();
            let mut num = m.clone();
            let mut den = num_bigint::BigInt::from(10u32).pow(k * power);
            if e >= 0 {
                num <<= e as usize;
            } else {
                den <<= (-e) as usize;
            }
            let r = num_rational::BigRational::new(num, den);
            if r.denom() == &num_bigint::BigInt::from(1) {
                format!("{}", r.numer())
            } else {
                format!("{}/{}", r.numer(), r.denom())
            }
        };
        self.exact_in_part_units(part).iter().map(|[x, y, z]| [text(x, 1), text(y, 1), text(z, 2)]).collect()
    }

    /// Exact sign of `det(w_i, w_j, w_k)`: a static error bound first, then the
    /// operation-by-operation filter (which also decides exact zeros of exactly
    /// computable data), then the exact kernel.
    pub fn orient(&self, i: usize, j: usize, k: usize) -> Sign {
        let g = &self.gens;
        if g[i].source.finger == g[j].source.finger && g[j].source.finger == g[k].source.finger {
            // One finger pushes from one point, and forces through one point span a
            // plane of wrenches: an exact zero that no filter can certify on inexact data.
            return Sign::Zero;
        }
        if let Some(s) = det3_static(&g[i].approx, &g[j].approx, &g[k].approx) {
            return s;
        }
        if let Some(s) = det3(&g[i].approx, &g[j].approx, &g[k].approx).sign() {
            return s;
        }
        let e = self.exact();
        det3(&e[i], &e[j], &e[k]).sign()
    }

    /// Exactly: is `w_i x w_j == 0` (parallel or antiparallel)?
    pub fn parallel(&self, i: usize, j: usize) -> bool {
        if cross_nonzero_static(&self.gens[i].approx, &self.gens[j].approx) {
            return false;
        }
        let c = cross3(&self.gens[i].approx, &self.gens[j].approx);
        let mut unknown = false;
        for x in &c {
            match x.sign() {
                Some(Sign::Zero) => {}
                Some(_) => return false,
                None => unknown = true,
            }
        }
        if !unknown {
            return true;
        }
        let e = self.exact();
        cross3(&e[i], &e[j]).iter().all(|x| x.sign().is_zero())
    }

    /// Exact sign of the dot product `w_i . c` with an exact vector c.
    pub fn dot_exact(&self, i: usize, c: &[Dyadic; 3]) -> Sign {
        crate::kernel::dot3(&self.exact()[i], c).sign()
    }
}
