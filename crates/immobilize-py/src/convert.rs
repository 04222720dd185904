//! Python values to engine values and back: fingers, features, exact numbers, the query.

use num_bigint::BigInt;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use immobilize::kernel::{Dyadic, ExactParam};
use immobilize::part::{Feature, Finger, FingerError};
use immobilize::query::{Algorithm, Kind, Query as EngineQuery, Rank};

use crate::errors::{grasp_error, query_error};

fn param(py: Python<'_>, num: BigInt, den: BigInt, finger: usize, edge: usize) -> PyResult<ExactParam> {
    let text = format!("{num}/{den}");
    ExactParam::from_ratio(num, den)
        .map_err(|_| grasp_error(py, &FingerError::TOutOfRange { finger, edge, t: text }, None))
}

/// Fingers given as `("e", i, num, den)` / `("v", i)` tuples.
pub fn parse_fingers(py: Python<'_>, fingers: &Bound<'_, PyAny>) -> PyResult<Vec<Finger>> {
    let mut out = Vec::new();
    for (k, item) in fingers.try_iter()?.enumerate() {
        let item = item?;
        let tup = item.cast::<PyTuple>().map_err(|_| PyValueError::new_err(format!("finger {k}: expected a tuple")))?;
        let tag: String = tup.get_item(0)?.extract()?;
        let index: i64 = tup.get_item(1)?.extract()?;
        let index = if index < 0 { usize::MAX } else { index as usize };
        match tag.as_str() {
            "e" => {
                let num: BigInt = tup.get_item(2)?.extract()?;
                let den: BigInt = tup.get_item(3)?.extract()?;
                out.push(Finger::Edge { edge: index, t: param(py, num, den, k, index)? });
            }
            "v" => out.push(Finger::Vertex { vertex: index }),
            _ => return Err(PyValueError::new_err(format!("finger {k}: unknown feature tag {tag:?}"))),
        }
    }
    Ok(out)
}

/// Features given as `("e", i)` / `("v", i)` tuples.
pub fn parse_features(features: &Bound<'_, PyAny>) -> PyResult<Vec<Feature>> {
    let mut out = Vec::new();
    for (k, item) in features.try_iter()?.enumerate() {
        let (tag, index): (String, i64) = item?.extract()?;
        let index = if index < 0 { usize::MAX } else { index as usize };
        out.push(match tag.as_str() {
            "e" => Feature::Edge(index),
            "v" => Feature::Vertex(index),
            _ => return Err(PyValueError::new_err(format!("feature {k}: unknown tag {tag:?}"))),
        });
    }
    Ok(out)
}

/// An exact `mu = num/den`.
pub fn parse_mu(py: Python<'_>, mu: Option<(BigInt, BigInt)>) -> PyResult<Option<ExactParam>> {
    match mu {
        None => Ok(None),
        Some((n, d)) => ExactParam::from_ratio(n, d)
            .map(Some)
            .map_err(|_| grasp_error(py, &FingerError::BadMu { mu: "nan".into() }, None)),
    }
}

/// The kind of immobility named `kind`, with its friction coefficient.
pub fn parse_kind(py: Python<'_>, kind: &str, mu: Option<(BigInt, BigInt)>) -> PyResult<Kind> {
    let mu = parse_mu(py, mu)?;
    match (kind, mu) {
        ("form", None) => Ok(Kind::Form),
        ("form", Some(_)) => Err(PyValueError::new_err("form closure is frictionless: no mu")),
        ("force", Some(m)) => Ok(Kind::Force(m)),
        ("force", None) => Err(PyValueError::new_err("force closure needs a friction coefficient mu")),
        ("second-order", None) => Ok(Kind::SecondOrder),
        ("second-order", Some(_)) => Err(PyValueError::new_err("second-order immobility is frictionless: no mu")),
        (k, _) => Err(PyValueError::new_err(format!("kind {k:?}: expected \"form\", \"force\" or \"second-order\""))),
    }
}

/// One question about a part's grasps (see `immobilize.Query`, docs/binding-contract.md):
/// validated when made, so that every method that takes it runs.
#[pyclass(module = "immobilize._core", frozen)]
pub struct Query {
    pub inner: EngineQuery,
}

#[pymethods]
impl Query {
    #[new]
    #[pyo3(signature = (kind="form", mu=None, max_fingers=None, include_redundant=false, rank=false, top=None, min_margin=None, sample=None, seed=0, algorithm="auto", witnesses=true, min_quality=None, by_quality=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        kind: &str,
        mu: Option<(BigInt, BigInt)>,
        max_fingers: Option<usize>,
        include_redundant: bool,
        rank: bool,
        top: Option<usize>,
        min_margin: Option<f64>,
        sample: Option<u64>,
        seed: u64,
        algorithm: &str,
        witnesses: bool,
        min_quality: Option<f64>,
        by_quality: bool,
    ) -> PyResult<Query> {
        let algorithm = match algorithm {
            "auto" => Algorithm::Fast,
            "loop" => Algorithm::CandidateLoop,
            a => return Err(PyValueError::new_err(format!("algorithm {a:?}: expected \"auto\" or \"loop\""))),
        };
        let kind = parse_kind(py, kind, mu)?;
        let mut q = EngineQuery::new(kind).include_redundant(include_redundant).algorithm(algorithm).witnesses(witnesses);
        if let Some(k) = max_fingers {
            q = q.max_fingers(k);
        }
        if by_quality {
            q = q.by_quality(top);
        } else if rank || top.is_some() || min_margin.is_some() {
            q = q.ranked(Rank { top, min_margin: min_margin.unwrap_or(0.0) });
        }
        if let Some(m) = min_quality {
            q = q.min_quality(m);
        }
        if let Some(k) = sample {
            q = q.sampled(k, seed);
        }
        q.validate().map_err(|e| query_error(py, &e))?;
        Ok(Query { inner: q })
    }

    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind.name()
    }

    #[getter]
    fn max_fingers(&self) -> usize {
        self.inner.max_fingers
    }

    #[getter]
    fn ranked(&self) -> bool {
        self.inner.rank.is_some()
    }

    fn __repr__(&self) -> String {
        format!("Query({:?})", self.inner)
    }
}

/// Fingers as `("v", i)` / `("e", i, num, den)` tuples.
pub fn finger_list<'py>(py: Python<'py>, w: &[Finger]) -> PyResult<Bound<'py, PyList>> {
    let items = PyList::empty(py);
    for f in w {
        match f {
            Finger::Vertex { vertex } => items.append(("v", *vertex))?,
            Finger::Edge { edge, t } => {
                let s = t.to_fraction_string();
                let (num, den) = s.split_once('/').unwrap_or((s.as_str(), "1"));
                let num: BigInt = num.parse().expect("integer");
                let den: BigInt = den.parse().expect("integer");
                items.append(("e", *edge, num, den))?
            }
        }
    }
    Ok(items)
}

/// A certificate wrench as `{"wrench": unit floats, "exact": ["p/q", ...]}`.
pub fn certificate<'py>(py: Python<'py>, c: &[Dyadic; 3]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let f: Vec<f64> = c.iter().map(|x| x.to_f64()).collect();
    let norm = f.iter().map(|x| x * x).sum::<f64>().sqrt();
    let unit: Vec<f64> = if norm > 0.0 && norm.is_finite() { f.iter().map(|x| x / norm).collect() } else { f };
    d.set_item("wrench", unit)?;
    d.set_item("exact", c.iter().map(|x| x.to_fraction_string()).collect::<Vec<_>>())?;
    Ok(d)
}
