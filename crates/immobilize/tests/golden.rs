//! Golden fixture of near-degenerate wrench determinants (tests/golden/predicates.txt,
//! written with exact rational arithmetic by tests/golden/make_predicates.py). Each
//! line: nine doubles in `float.hex()` form, then the exact sign.

use immobilize::kernel::{orient3, Sign};

fn parse_hex_float(s: &str) -> f64 {
    // Python's float.hex(): [-]0x1.<hex>p<exp>, or inf/nan spellings we never write.
    let (neg, body) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s),
    };
    let body = body.strip_prefix("0x").unwrap_or_else(|| panic!("not a hex float: {s}"));
    let (mant, exp) = body.split_once('p').unwrap_or_else(|| panic!("no exponent: {s}"));
    let exp: i32 = exp.parse().unwrap();
    let (int_part, frac_part) = mant.split_once('.').unwrap_or((mant, ""));
    let mut m: u128 = u128::from_str_radix(int_part, 16).unwrap();
    for ch in frac_part.chars() {
        m = m * 16 + ch.to_digit(16).unwrap() as u128;
    }
    let shift = exp - 4 * frac_part.len() as i32;
    // m < 2^57 here, so m as f64 is exact; scale in steps to stay exact.
    let mut v = m as f64;
    let mut e = shift;
    while e > 0 {
        let s = e.min(1000);
        v *= 2f64.powi(s);
        e -= s;
    }
    while e < 0 {
        let s = (-e).min(1000);
        v *= 2f64.powi(-s);
        e += s;
    }
    if neg {
        -v
    } else {
        v
    }
}

#[test]
fn golden_wrench_determinants() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/golden/predicates.txt");
    let text = std::fs::read_to_string(path).expect("golden fixture file");
    let mut cases = 0;
    for (no, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f.len(), 10, "line {}: expected 10 fields", no + 1);
        let x: Vec<f64> = f[..9].iter().map(|s| parse_hex_float(s)).collect();
        let want = match f[9] {
            "-1" => Sign::Negative,
            "0" => Sign::Zero,
            "1" => Sign::Positive,
            other => panic!("line {}: bad sign {other}", no + 1),
        };
        let got = orient3([x[0], x[1], x[2]], [x[3], x[4], x[5]], [x[6], x[7], x[8]]);
        assert_eq!(got, want, "line {}: {line}", no + 1);
        cases += 1;
    }
    assert!(cases >= 100, "only {cases} golden cases");
}

#[test]
fn hex_parser_reads_python_spellings() {
    assert_eq!(parse_hex_float("0x1.8000000000000p+1"), 3.0);
    assert_eq!(parse_hex_float("-0x1.0000000000000p-1074"), -5e-324);
    assert_eq!(parse_hex_float("0x0.0p+0"), 0.0);
    assert_eq!(parse_hex_float("0x1.fffffffffffffp+1023"), f64::MAX);
}
