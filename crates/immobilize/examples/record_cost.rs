//! Where the time of writing form-closure records goes: enumeration alone, with
//! witnesses, with rendering, with writing to /dev/null.
//!
//! `cargo run --release -p immobilize --example record_cost -- comb 100` (or `star N`, or
//! `file PATH` with one vertex `x y` per line). With `ONLY=k` in the environment, ten
//! runs of one stage only (0: enumerate, 3: with witnesses, 1: rendered on one thread,
//! 2: rendered and written to /dev/null, 4: rendered on the workers of the pipeline and
//! written to /dev/null), for profiling; `RUNS=k` for k runs instead
//! (one under `valgrind --tool=cachegrind`, whose instruction counts are steadier than
//! times on a shared machine).
use immobilize::enumerate::polygon::combination::NormalTable;
use immobilize::enumerate::{Enumerate, Kind, Query};
use immobilize::grasp::Grasp;
use immobilize::io::{BackgroundWriter, RecordFormat, RecordKind, RecordShape, RecordWriter};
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

fn star(n: usize) -> Polygon {
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut r = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut a: Vec<f64> = (0..n).map(|_| r() * std::f64::consts::TAU).collect();
    a.sort_by(f64::total_cmp);
    Polygon::new(a.iter().map(|&t| { let q = 1.0 + 2.0 * r(); [q * t.cos(), q * t.sin()] }).collect()).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args[2].parse().unwrap_or(0);
    let part = match args[1].as_str() {
        "comb" => comb(n),
        "star" => star(n),
        // `file PATH`: one vertex `x y` per line (e.g. a staircase written by benchmarks/parts.py)
        _ => Polygon::new(
            std::fs::read_to_string(&args[2])
                .unwrap()
                .lines()
                .map(|l| {
                    let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                    [v[0], v[1]]
                })
                .collect(),
        )
        .unwrap(),
    };
    let time = |label: &str, witnesses: bool, sink: u8| {
        let t0 = Instant::now();
        let mut count = 0u64;
        let shape = RecordShape::new(RecordFormat::Jsonl, &RecordKind::Form);
        let mut buf = Vec::new();
        let mut bg = BackgroundWriter::new(std::fs::File::create("/dev/null").unwrap());
        {
            let mut w = RecordWriter::of_kind(&mut bg, RecordFormat::Jsonl, &RecordKind::Form).unwrap();
            let q = Query::new(Kind::Form).witnesses(witnesses);
            if sink == 4 {
                // As `write_grasps`: rendered on the workers, written in order.
                w.write(&part, &q, &mut |_, _| true).unwrap();
                count = w.written();
            } else {
            part.grasps(&q, &mut |gs| {
                count += gs.len() as u64;
                match sink {
                    1 => {
                        for g in gs {
                            buf.clear();
                            shape.render(g, &mut buf);
                        }
                        Ok(())
                    }
                    2 => w.write_batch(gs),
                    _ => Ok(()),
                }
            }, &mut |_, _| true).unwrap();
            }
            w.finish().unwrap();
        }
        bg.finish().unwrap();
        let s = t0.elapsed().as_secs_f64();
        println!("{label:32} {count:>10} {:>8.3} us/record", 1e6 * s / count as f64);
    };
    if let Ok(m) = std::env::var("ONLY") {
        let runs = std::env::var("RUNS").map_or(10, |r| r.parse().expect("RUNS is a number"));
        for _ in 0..runs {
            time("only", m != "0", m.parse().expect("ONLY is 0 to 4"));
        }
        return;
    }
    time("enumerate", false, 0);
    time("enumerate + witnesses", true, 0);
    time("+ render (one thread)", true, 1);
    time("+ render, write /dev/null", true, 2);
    time("pipelined, write /dev/null", true, 4);
    // One thread: the witness alone, per combination.
    let mut sample = Vec::new();
    part.grasps(&Query::new(Kind::Form).witnesses(false), &mut |gs| {
        sample.extend(gs.iter().step_by(10).map(|g| g.features.clone()));
        Ok(())
    }, &mut |_, _| true).unwrap();
    let table = NormalTable::new(&part);
    let t0 = Instant::now();
    let mut k = 0;
    for f in &sample {
        k += table.witness(f).len();
    }
    println!("witness alone (one thread) {:.3} us ({k})", 1e6 * t0.elapsed().as_secs_f64() / sample.len() as f64);
    // Split: four distinct edges (most records of general parts), and the rest.
    for four in [true, false] {
        let is_four = |f: &&Vec<immobilize::part::Feature>| {
            f.len() == 4 && f.iter().all(|x| matches!(x, immobilize::part::Feature::Edge(_)))
        };
        let sub: Vec<_> = sample.iter().filter(|f| is_four(f) == four).collect();
        let t0 = Instant::now();
        let mut k = 0;
        for f in &sub {
            k += table.witness(f).len();
        }
        let label = if four { "four distinct edges" } else { "other combinations" };
        println!("  {label}: {} of them, {:.3} us ({k})", sub.len(), 1e6 * t0.elapsed().as_secs_f64() / sub.len().max(1) as f64);
    }
    let gs: Vec<Grasp> = sample.iter().map(|f| Grasp {
        features: f.clone(), redundant: false, witness: table.witness(f), meet: None, region: None, quality: f64::NAN }).collect();
    let shape = RecordShape::new(RecordFormat::Jsonl, &RecordKind::Form);
    let mut buf = Vec::with_capacity(1 << 20);
    let t1 = Instant::now();
    let mut bytes = 0;
    for g in &gs {
        shape.render(g, &mut buf);
        if buf.len() > 1 << 19 { bytes += buf.len(); buf.clear(); }
    }
    println!("render alone (one thread) {:.3} us ({bytes})", 1e6 * t1.elapsed().as_secs_f64() / gs.len() as f64);
}
