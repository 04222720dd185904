//! Second-order immobility: the Rimon-Burdick test against hand-derived cases and
//! against the CSU condition (thesis Lemma 2.3) on exactly concurrent random triples.

use immobilize::closure::{check_grasp, csu_condition, CheckOptions, SecondOrderMethod};
use immobilize::kernel::ExactParam;
use immobilize::part::{Finger, Polygon};
use immobilize::wrench::WrenchSet;
use num_bigint::BigInt;
use rand::{Rng, SeedableRng};

fn poly(v: &[[f64; 2]]) -> Polygon {
    Polygon::new(v.to_vec()).unwrap()
}

fn second_order(p: &Polygon, f: &[Finger]) -> (bool, bool, SecondOrderMethod) {
    let v = check_grasp(p, f, None, CheckOptions::default()).unwrap();
    (v.form_closure, v.second_order.unwrap(), v.second_order_method.unwrap())
}

#[test]
fn triangle_held_at_feet_of_one_point_is_immobile() {
    // Right triangle; the normals at (1,0), (2,2), (0,1) all pass through (1,1).
    let p = poly(&[[0., 0.], [4., 0.], [0., 4.]]);
    let f = [Finger::edge(0, 0.25), Finger::edge(1, 0.5), Finger::edge(2, 0.75)];
    let (fc, so, how) = second_order(&p, &f);
    assert!(!fc);
    assert!(so, "CSU: concurrent normals on a triangular triple immobilize");
    assert_eq!(how, SecondOrderMethod::RimonBurdickLine);
    let ws = WrenchSet::new(&p, &f, None);
    assert_eq!(csu_condition(&p, &f, &ws), Some(true));
}

#[test]
fn moving_one_finger_breaks_concurrency() {
    let p = poly(&[[0., 0.], [4., 0.], [0., 4.]]);
    let f = [Finger::edge(0, 0.25), Finger::edge(1, 0.5), Finger::edge(2, 0.7)];
    let (_, so, how) = second_order(&p, &f);
    assert!(!so);
    assert_eq!(how, SecondOrderMethod::FirstOrderEscape);
}

#[test]
fn squeezing_a_rectangle_lets_it_slide() {
    let p = poly(&[[0., 0.], [4., 0.], [4., 2.], [0., 2.]]);
    // bottom at x = 1, top at x = 1: collinear opposite normals.
    let f = [Finger::edge(0, 0.25), Finger::edge(2, 0.75)];
    let (_, so, how) = second_order(&p, &f);
    assert!(!so);
    assert_eq!(how, SecondOrderMethod::RimonBurdickPlane);
    // A third finger on the left side: still free to slide right (no triangular triple).
    let f3 = [Finger::edge(0, 0.25), Finger::edge(2, 0.75), Finger::edge(3, 0.5)];
    let (_, so3, _) = second_order(&p, &f3);
    assert!(!so3);
}

#[test]
fn concave_vertex_and_an_edge_aimed_at_it_immobilize() {
    // Concave vertex at the origin, and a finger at (-1,-1) on the edge x + y = -2,
    // whose normal passes through the vertex (thesis Lemma 6.5 situation).
    let p = poly(&[[2., 0.], [0., 0.], [0., 2.], [-4., 2.], [2., -4.]]);
    assert_eq!(p.concave_vertices(), vec![1]);
    let f = [Finger::vertex(1), Finger::edge(3, 0.5)];
    let (fc, so, how) = second_order(&p, &f);
    assert!(!fc);
    assert!(so);
    assert_eq!(how, SecondOrderMethod::RimonBurdickLine);
    // Off the line through the vertex there is no equilibrium.
    let g = [Finger::vertex(1), Finger::edge(3, 0.25)];
    assert!(!second_order(&p, &g).1);
}

#[test]
fn verdict_is_invariant_under_translation_and_mirror() {
    let base = [[0., 0.], [4., 0.], [0., 4.]];
    let f = [Finger::edge(0, 0.25), Finger::edge(1, 0.5), Finger::edge(2, 0.75)];
    // Dyadic offsets keep every coordinate exact, so concurrency survives.
    for (dx, dy) in [(1e9 + 0.5, -3.25), (-1024.0, 2048.0), (0.125, 1.0 / 1024.0)] {
        let moved: Vec<[f64; 2]> = base.iter().map(|v| [v[0] + dx, v[1] + dy]).collect();
        let p = Polygon::new(moved).unwrap();
        assert!(second_order(&p, &f).1, "translation by ({dx}, {dy})");
    }
    // Mirror x -> -x reverses the orientation; file order (and so the fingers) stays.
    let mirrored: Vec<[f64; 2]> = base.iter().map(|v| [-v[0], v[1]]).collect();
    let p = Polygon::new(mirrored).unwrap();
    assert!(second_order(&p, &f).1);
    // Scaling by 2^-30 (a part at 1e-9 scale).
    let tiny: Vec<[f64; 2]> = base.iter().map(|v| [v[0] * 2f64.powi(-30), v[1] * 2f64.powi(-30)]).collect();
    assert!(second_order(&Polygon::new(tiny).unwrap(), &f).1);
}

/// The foot of the perpendicular from m onto edge i, as an exact rational parameter.
fn foot(p: &Polygon, i: usize, m: [i64; 2]) -> Option<ExactParam> {
    let (a, b) = p.edge(i);
    let (ax, ay, bx, by) = (a[0] as i64, a[1] as i64, b[0] as i64, b[1] as i64);
    let (dx, dy) = (bx - ax, by - ay);
    let num = (m[0] - ax) * dx + (m[1] - ay) * dy;
    let den = dx * dx + dy * dy;
    if num <= 0 || num >= den {
        return None;
    }
    Some(ExactParam::from_ratio(BigInt::from(num), BigInt::from(den)).unwrap())
}

#[test]
fn rimon_burdick_agrees_with_csu_on_concurrent_triples() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let (mut yes, mut no) = (0, 0);
    for _ in 0..400 {
        // Random integer star-shaped polygon around the origin.
        let n = rng.gen_range(3..9);
        let mut angles: Vec<f64> = (0..n).map(|_| rng.gen_range(0.0..std::f64::consts::TAU)).collect();
        angles.sort_by(|a, b| a.partial_cmp(b).unwrap());
        let verts: Vec<[f64; 2]> = angles
            .iter()
            .map(|a| {
                let r = rng.gen_range(20.0..60.0);
                [(r * a.cos()).round(), (r * a.sin()).round()]
            })
            .collect();
        let p = match Polygon::new(verts) {
            Ok(p) => p,
            Err(_) => continue,
        };
        for _ in 0..20 {
            let m = [rng.gen_range(-40..40), rng.gen_range(-40..40)];
            let mut edges: Vec<usize> = (0..p.len()).collect();
            for k in 0..3.min(edges.len()) {
                let j = rng.gen_range(k..edges.len());
                edges.swap(k, j);
            }
            let trip = &edges[..3];
            let ts: Option<Vec<ExactParam>> = trip.iter().map(|&e| foot(&p, e, m)).collect();
            let Some(ts) = ts else { continue };
            let f: Vec<Finger> = trip.iter().zip(ts).map(|(&e, t)| Finger::Edge { edge: e, t }).collect();
            let ws = WrenchSet::new(&p, &f, None);
            let csu = csu_condition(&p, &f, &ws).unwrap();
            let (fc, so, _) = second_order(&p, &f);
            assert!(!fc);
            assert_eq!(so, csu, "part {:?} fingers {:?}", p.vertices(), f);
            if so {
                yes += 1
            } else {
                no += 1
            }
        }
    }
    assert!(yes > 20 && no > 20, "mix: {yes} immobile, {no} not");
}
