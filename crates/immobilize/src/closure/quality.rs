//! A wrench-space quality of a placement: Ferrari and Canny's epsilon (the "L1" grasp
//! wrench space of GraspIt!, Dex-Net and Klampt).
//!
//! Every contact presses with a force of length at most 1; the set of wrenches the fingers
//! can resist together is then the convex hull `W` of the unit contact wrenches. A
//! frictionless finger on an edge has one, `(n, (p - c) x n / rho)` with `n` the inward unit
//! normal and `p` the contact; a finger at a concave vertex has the two of its edges'
//! normals. With friction `mu` each of those normals becomes the two edges of its friction
//! cone, `(n +- mu t) / sqrt(1 + mu^2)` (the planar cone is exactly its two edges). `c` is
//! the part's area centroid and `rho` the largest distance from it to a vertex (the torque
//! length), so the quality does not change when the part is moved, rotated or scaled and
//! lies in `[0, 1]`.
//!
//! **The quality** is the radius of the largest ball about the origin inside `W`: the
//! smallest disturbance (a force and a torque over `rho`, Euclidean) that the grasp cannot
//! resist with unit contact forces, up to scale. It is positive exactly when the wrenches
//! positively span (form or force closure), and tiny for grasps that exist only through
//! the rounding of the part's coordinates: such a grasp needs contact forces about
//! `1 / quality` times the load. Second-order grasps that are not in form closure have 0.
//!
//! It is computed in doubles (a construction, like the margin): `W` has at most a few
//! dozen vertices, and its facets are found by trying every triple of them (a plane
//! through three wrenches that has every other on one side). Its error is a few units of
//! `1e-15`; a quality below about `1e-13` means "zero up to rounding".

use crate::part::{Finger, Polygon};

/// The unit contact wrenches of a placement (friction-cone edges when `mu > 0`).
pub fn contact_wrenches(part: &Polygon, fingers: &[Finger], mu: f64) -> Vec<[f64; 3]> {
    let (c, rho) = part.torque_frame();
    let up = part.sigma() > 0.0;
    let n = part.len();
    let k = 1.0 / (1.0 + mu * mu).sqrt();
    let mut out = Vec::with_capacity(fingers.len() * 4);
    let mut push = |p: [f64; 2], e: usize| {
        let (a, b) = part.working_edge(e);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        let t = [dx / len, dy / len];
        let nn = if up { [-t[1], t[0]] } else { [t[1], -t[0]] };
        let (rx, ry) = ((p[0] - c[0]) / rho, (p[1] - c[1]) / rho);
        let mut add = |f: [f64; 2]| out.push([f[0], f[1], rx * f[1] - ry * f[0]]);
        if mu > 0.0 {
            add([k * (nn[0] + mu * t[0]), k * (nn[1] + mu * t[1])]);
            add([k * (nn[0] - mu * t[0]), k * (nn[1] - mu * t[1])]);
        } else {
            add(nn);
        }
    };
    for f in fingers {
        match f {
            Finger::Edge { edge, t } => {
                let (a, b) = part.working_edge(*edge);
                let s = t.value();
                push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])], *edge);
            }
            Finger::Vertex { vertex } => {
                let p = part.working_vertex(*vertex);
                push(p, (vertex + n - 1) % n);
                push(p, *vertex);
            }
        }
    }
    out
}

/// The quality of a placement (see the module): the radius of the largest ball about the
/// origin inside the convex hull of its unit contact wrenches, 0 when the origin is not
/// inside. `mu = 0` for frictionless fingers.
pub fn quality(part: &Polygon, fingers: &[Finger], mu: f64) -> f64 {
    hull_epsilon(&contact_wrenches(part, fingers, mu))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The distance from the origin to the boundary of the convex hull of `w` (points of
/// length about 1), 0 when the origin is outside, on the boundary, or the hull is flat.
pub fn hull_epsilon(w: &[[f64; 3]]) -> f64 {
    const TOL: f64 = 1e-13;
    let m = w.len();
    let mut eps = f64::INFINITY;
    let mut facets = 0;
    for i in 0..m {
        for j in i + 1..m {
            let a = sub(w[j], w[i]);
            for k in j + 1..m {
                let b = sub(w[k], w[i]);
                let u = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
                let nu = dot(u, u).sqrt();
                if !(nu > TOL) {
                    continue; // three (nearly) collinear wrenches span no plane
                }
                let u = [u[0] / nu, u[1] / nu, u[2] / nu];
                let d = dot(u, w[i]);
                let (mut above, mut below) = (false, false);
                for (l, x) in w.iter().enumerate() {
                    if l == i || l == j || l == k {
                        continue;
                    }
                    let s = dot(u, *x) - d;
                    above |= s > TOL;
                    below |= s < -TOL;
                    if above && below {
                        break;
                    }
                }
                match (above, below) {
                    (true, true) => continue,
                    // Every wrench on one plane: the hull is flat, no ball fits.
                    (false, false) => return 0.0,
                    // The hull lies below the plane u . x = d (or above: flip), and the
                    // origin is inside by d (outside when d <= 0).
                    (false, true) => eps = eps.min(d),
                    (true, false) => eps = eps.min(-d),
                }
                facets += 1;
            }
        }
    }
    if facets == 0 || !(eps > 0.0) {
        0.0
    } else {
        eps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regular_simplex_about_the_origin() {
        // The regular tetrahedron with vertices at distance 1: its inradius is 1/3.
        let s = 1.0 / 3f64.sqrt();
        let w = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]];
        assert!((hull_epsilon(&w) - 1.0 / 3.0).abs() < 1e-15);
        // Moved off the origin by more than the inradius: outside.
        let off: Vec<[f64; 3]> = w.iter().map(|p| [p[0] + 0.4, p[1] + 0.4, p[2] + 0.4]).collect();
        assert_eq!(hull_epsilon(&off), 0.0);
        // Flat, and with the origin on the boundary.
        assert_eq!(hull_epsilon(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, -1.0, 0.0], [1.0, 1.0, 0.0]]), 0.0);
        assert_eq!(hull_epsilon(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]), 0.0);
    }

    #[test]
    fn the_octahedron_and_repeated_points() {
        let mut w = vec![[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
        let r = hull_epsilon(&w);
        assert!((r - 1.0 / 3f64.sqrt()).abs() < 1e-15, "{r}");
        w.push([1.0, 0.0, 0.0]);
        w.push([0.0, 0.0, 0.0]);
        assert!((hull_epsilon(&w) - r).abs() < 1e-15);
    }
}
