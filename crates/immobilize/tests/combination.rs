//! The exact combination decision on hand-checked parts (the Python suite compares it
//! with the brute-force LP reference on every multiset of the test population).

use immobilize::closure::{check_grasp, CheckOptions};
use immobilize::enumerate::{Enumerate, Kind};
use immobilize::part::{Feature, Polygon};
use Feature::{Edge as E, Vertex as V};

fn confirmed(p: &Polygon, f: &[Feature]) -> bool {
    let admits = p.admits(&Kind::Form, f).unwrap();
    let witness = p.witness(&Kind::Form, f).unwrap();
    assert_eq!(admits, witness.is_some(), "{f:?}");
    if let Some(w) = witness {
        assert!(check_grasp(p, &w, None, CheckOptions::default()).unwrap().form_closure, "{f:?}: {w:?}");
    }
    admits
}

#[test]
fn a_triangle_needs_two_fingers_on_one_edge() {
    let p = Polygon::new(vec![[0., 0.], [4., 0.], [1., 3.]]).unwrap();
    assert!(!confirmed(&p, &[E(0), E(1), E(2)]));
    assert!(confirmed(&p, &[E(0), E(0), E(1), E(2)]));
    assert!(confirmed(&p, &[E(0), E(1), E(1), E(2)]));
    assert!(!confirmed(&p, &[E(0), E(0), E(1), E(1)]));
}

#[test]
fn l_shape_concave_vertex_and_two_edges() {
    let p = Polygon::new(vec![[0., 0.], [3., 0.], [3., 1.], [1., 1.], [1., 3.], [0., 3.]]).unwrap();
    assert!(confirmed(&p, &[E(0), E(5), V(3)]));
    assert!(!confirmed(&p, &[E(0), E(1), V(3)]));
    assert!(confirmed(&p, &[E(0), E(1), E(2), E(5)]));
    // Reversed vertex order: the same combination under the renaming e_i -> e_{n-2-i}.
    let mut r = p.vertices().to_vec();
    r.reverse();
    let q = Polygon::new(r).unwrap();
    assert!(confirmed(&q, &[E(4), E(5), V(2)]));
}

#[test]
fn a_square_passes_the_rank_trap() {
    // Symmetric: the obvious balanced placement has all normals through the centre.
    let p = Polygon::new(vec![[0., 0.], [2., 0.], [2., 2.], [0., 2.]]).unwrap();
    assert!(confirmed(&p, &[E(0), E(1), E(2), E(3)]));
    assert!(!confirmed(&p, &[E(0), E(0), E(2), E(2)]));
}
