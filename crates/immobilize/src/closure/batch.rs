//! Many grasps at once: flat arrays in, flat arrays out, all cores.

use rayon::prelude::*;

use super::check::{check_valid_grasp, validate_mu, CheckOptions};
use crate::part::validate_fingers;
use crate::kernel::ExactParam;
use crate::part::{Finger, FingerError, Polygon};

/// What the batch computes besides form closure.
#[derive(Clone, Copy, Debug, Default)]
pub struct BatchOptions {
    pub second_order: bool,
    pub margin: bool,
}

/// Column-wise verdicts, one entry per grasp.
#[derive(Clone, Debug, Default)]
pub struct BatchResult {
    pub form_closure: Vec<bool>,
    pub force_closure: Option<Vec<bool>>,
    pub second_order: Option<Vec<bool>>,
    /// NaN where the grasp is not in form closure.
    pub margin: Option<Vec<f64>>,
}

impl BatchResult {
    /// Appends the columns of a later chunk.
    pub fn append(&mut self, mut o: BatchResult) {
        fn join<T>(a: &mut Option<Vec<T>>, b: Option<Vec<T>>) {
            if let Some(mut b) = b {
                a.get_or_insert_with(Vec::new).append(&mut b);
            }
        }
        self.form_closure.append(&mut o.form_closure);
        join(&mut self.force_closure, o.force_closure);
        join(&mut self.second_order, o.second_order);
        join(&mut self.margin, o.margin);
    }
}

/// Grasp `g` has fingers `features[g*k .. g*k+k]` (edge or vertex indices, as flagged by
/// `is_vertex`) at parameters `t` (ignored for vertex fingers). Validation runs first
/// over every grasp, so an error names the first bad grasp and finger.
pub fn check_batch(
    part: &Polygon,
    k: usize,
    features: &[i64],
    t: &[f64],
    is_vertex: Option<&[bool]>,
    mu: Option<f64>,
    opts: BatchOptions,
) -> Result<BatchResult, (usize, FingerError)> {
    assert_eq!(features.len(), t.len());
    let g = if k == 0 { 0 } else { features.len() / k };
    let mu = match mu {
        None => None,
        Some(m) => {
            let p = ExactParam::from_f64(m).map_err(|_| (0, FingerError::BadMu { mu: format!("{m}") }))?;
            validate_mu(&p).map_err(|e| (0, e))?;
            Some(p)
        }
    };
    let build = |gi: usize| -> Result<Vec<Finger>, FingerError> {
        let mut fs = Vec::with_capacity(k);
        for j in 0..k {
            let idx = gi * k + j;
            let feat = features[idx];
            let vertex = is_vertex.map_or(false, |v| v[idx]);
            let index = if feat < 0 { usize::MAX } else { feat as usize };
            if vertex {
                fs.push(Finger::Vertex { vertex: index });
            } else {
                let tp = ExactParam::from_f64(t[idx]).map_err(|_| FingerError::TOutOfRange {
                    finger: j,
                    edge: index,
                    t: format!("{}", t[idx]),
                })?;
                fs.push(Finger::Edge { edge: index, t: tp });
            }
        }
        Ok(fs)
    };
    // Validate everything first (cheap), then decide in parallel.
    (0..g)
        .into_par_iter()
        .map(|gi| build(gi).and_then(|fs| validate_fingers(part, &fs)).map_err(|e| (gi, e)))
        .collect::<Result<Vec<()>, _>>()?;
    let copts = CheckOptions { second_order: opts.second_order, margin: opts.margin, certificates: false };
    let verdicts: Vec<_> = (0..g)
        .into_par_iter()
        .with_min_len(256)
        .map(|gi| {
            let fs = build(gi).expect("validated");
            check_valid_grasp(part, &fs, mu.as_ref(), copts)
        })
        .collect();
    Ok(BatchResult {
        form_closure: verdicts.iter().map(|v| v.form_closure).collect(),
        force_closure: mu.as_ref().map(|_| verdicts.iter().map(|v| v.force_closure.unwrap_or(false)).collect()),
        second_order: if opts.second_order {
            Some(verdicts.iter().map(|v| v.second_order.unwrap_or(false)).collect())
        } else {
            None
        },
        margin: if opts.margin { Some(verdicts.iter().map(|v| v.margin.unwrap_or(f64::NAN)).collect()) } else { None },
    })
}
