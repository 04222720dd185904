//! Time of counting form-closure combinations of a comb (profiling aid):
//! `cargo run --release -p immobilize --example count_cost -- 400`
use immobilize::enumerate::{count_form_polygon, FormOptions};
use immobilize::part::Polygon;
use std::time::Instant;

fn comb(teeth: usize) -> Polygon {
    let w = (2 * teeth - 1) as f64;
    let mut v = vec![[0.0, 0.0], [w, 0.0], [w, 3.0]];
    for k in 0..teeth - 1 {
        let x = w - 2.0 * k as f64 - 1.0;
        v.extend([[x, 3.0], [x, 1.0], [x - 1.0, 1.0], [x - 1.0, 3.0]]);
    }
    v.push([0.0, 3.0]);
    Polygon::new(v).unwrap()
}

fn main() {
    let teeth: usize = std::env::args().nth(1).map_or(400, |a| a.parse().unwrap());
    let part = comb(teeth);
    let t0 = Instant::now();
    let counts = count_form_polygon(&part, FormOptions::default());
    println!("{} edges: {:?} in {:.3} s", part.len(), counts, t0.elapsed().as_secs_f64());
}
