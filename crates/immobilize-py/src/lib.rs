//! Python binding of the immobilize engine: newtypes and one-line delegations.
//! The documented API lives in the Python package (`python/immobilize`).

mod errors;

use std::sync::OnceLock;

use num_bigint::BigInt;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use immobilize::closure::{check_batch, check_grasp, BatchOptions, BatchResult, CheckOptions};

/// Grasps per GIL-free stretch of a batch check.
const BATCH_CHUNK: usize = 1 << 16;
use immobilize::enumerate::{
    count_force_polygon_progress, count_form_polygon_progress, count_second_order_polygon_progress,
    enumerate_force_polygon_batched, enumerate_form_polygon_batched, enumerate_second_order_polygon_batched,
    ForceOptions, FormGrasp, FormOptions, RankOptions, SecondOrderOptions,
};
use immobilize::io::{BackgroundWriter, PatchShape, RecordFormat, RecordKind, RecordWriter};
use immobilize::kernel::{Dyadic, ExactParam};
use immobilize::part::{Feature, Finger, FingerError, Orientation, Polygon as EnginePolygon};
use immobilize::wrench::WrenchSet;

use errors::{grasp_error, part_error, InvalidGraspError, InvalidPartError};

/// The process that first used rayon's global pool. A child forked after that (Python's
/// `multiprocessing` with the fork start method) inherits the pool's bookkeeping but
/// not its threads, and would wait on it forever; it gets a pool of its own instead.
static POOL_OWNER: OnceLock<u32> = OnceLock::new();

fn in_fork_safe_pool<R: Send>(work: impl FnOnce() -> R + Send) -> R {
    let me = std::process::id();
    if *POOL_OWNER.get_or_init(|| me) == me {
        return work();
    }
    match rayon::ThreadPoolBuilder::new().build() {
        Ok(pool) => pool.install(work),
        Err(_) => work(),
    }
}

/// A validated simple polygon (see `immobilize.Polygon`).
#[pyclass(module = "immobilize._core", frozen)]
struct Polygon {
    inner: EnginePolygon,
}

fn param(py: Python<'_>, num: BigInt, den: BigInt, finger: usize, edge: usize) -> PyResult<ExactParam> {
    let text = format!("{num}/{den}");
    ExactParam::from_ratio(num, den)
        .map_err(|_| grasp_error(py, &FingerError::TOutOfRange { finger, edge, t: text }, None))
}

fn parse_fingers(py: Python<'_>, fingers: &Bound<'_, PyAny>) -> PyResult<Vec<Finger>> {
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

fn parse_features(features: &Bound<'_, PyAny>) -> PyResult<Vec<immobilize::part::Feature>> {
    let mut out = Vec::new();
    for (k, item) in features.try_iter()?.enumerate() {
        let (tag, index): (String, i64) = item?.extract()?;
        let index = if index < 0 { usize::MAX } else { index as usize };
        out.push(match tag.as_str() {
            "e" => immobilize::part::Feature::Edge(index),
            "v" => immobilize::part::Feature::Vertex(index),
            _ => return Err(PyValueError::new_err(format!("feature {k}: unknown tag {tag:?}"))),
        });
    }
    Ok(out)
}

fn parse_mu(py: Python<'_>, mu: Option<(BigInt, BigInt)>) -> PyResult<Option<ExactParam>> {
    match mu {
        None => Ok(None),
        Some((n, d)) => ExactParam::from_ratio(n, d)
            .map(Some)
            .map_err(|_| grasp_error(py, &FingerError::BadMu { mu: "nan".into() }, None)),
    }
}

fn certificate<'py>(py: Python<'py>, c: &[Dyadic; 3]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let f: Vec<f64> = c.iter().map(|x| x.to_f64()).collect();
    let norm = f.iter().map(|x| x * x).sum::<f64>().sqrt();
    let unit: Vec<f64> = if norm > 0.0 && norm.is_finite() { f.iter().map(|x| x / norm).collect() } else { f };
    d.set_item("wrench", unit)?;
    d.set_item("exact", c.iter().map(|x| x.to_fraction_string()).collect::<Vec<_>>())?;
    Ok(d)
}

#[pymethods]
impl Polygon {
    #[new]
    fn new(py: Python<'_>, vertices: PyReadonlyArray2<'_, f64>) -> PyResult<Self> {
        let a = vertices.as_array();
        if a.ncols() != 2 {
            return Err(PyValueError::new_err(format!("vertices must have shape (n, 2), got (n, {})", a.ncols())));
        }
        let v: Vec<[f64; 2]> = a.rows().into_iter().map(|r| [r[0], r[1]]).collect();
        EnginePolygon::new(v).map(|inner| Polygon { inner }).map_err(|e| part_error(py, &e))
    }

    #[getter]
    fn n(&self) -> usize {
        self.inner.len()
    }

    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.vertices().iter().flat_map(|v| [v[0], v[1]]).collect();
        flat.into_pyarray(py).reshape([self.inner.len(), 2]).expect("reshape")
    }

    #[getter]
    fn orientation(&self) -> &'static str {
        match self.inner.orientation() {
            Orientation::CounterClockwise => "ccw",
            Orientation::Clockwise => "cw",
        }
    }

    #[getter]
    fn is_rectilinear(&self) -> bool {
        self.inner.is_rectilinear()
    }

    #[getter]
    fn bbox(&self) -> (f64, f64, f64, f64) {
        let b = self.inner.bbox();
        (b[0], b[1], b[2], b[3])
    }

    fn concave_vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.inner.concave_vertices().into_iter().map(|i| i as i64).collect::<Vec<_>>().into_pyarray(py)
    }

    fn straight_vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        (0..self.inner.len())
            .filter(|&i| self.inner.is_straight(i))
            .map(|i| i as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    fn edge_lengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        (0..self.inner.len()).map(|i| self.inner.edge_length(i)).collect::<Vec<_>>().into_pyarray(py)
    }

    #[pyo3(signature = (fingers, mu=None, second_order=true, margin=true))]
    fn check<'py>(
        &self,
        py: Python<'py>,
        fingers: &Bound<'py, PyAny>,
        mu: Option<(BigInt, BigInt)>,
        second_order: bool,
        margin: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let fs = parse_fingers(py, fingers)?;
        let mu = parse_mu(py, mu)?;
        let opts = CheckOptions { second_order, margin, certificates: true };
        let v =
            py.detach(|| check_grasp(&self.inner, &fs, mu.as_ref(), opts)).map_err(|e| grasp_error(py, &e, None))?;
        let d = PyDict::new(py);
        d.set_item("form_closure", v.form_closure)?;
        if let Some(fc) = v.force_closure {
            d.set_item("force_closure", fc)?;
        }
        d.set_item("second_order", v.second_order)?;
        d.set_item("margin", v.margin)?;
        match &v.form_certificate {
            Some(c) => d.set_item("form_certificate", certificate(py, c)?)?,
            None => d.set_item("form_certificate", py.None())?,
        }
        match &v.force_certificate {
            Some(c) => d.set_item("force_certificate", certificate(py, c)?)?,
            None => d.set_item("force_certificate", py.None())?,
        }
        d.set_item("second_order_method", v.second_order_method.map(|m| m.name()))?;
        Ok(d)
    }

    #[pyo3(signature = (features, t, is_vertex=None, mu=None, second_order=false, margin=false))]
    #[allow(clippy::too_many_arguments)]
    fn check_batch<'py>(
        &self,
        py: Python<'py>,
        features: PyReadonlyArray2<'py, i64>,
        t: PyReadonlyArray2<'py, f64>,
        is_vertex: Option<PyReadonlyArray2<'py, bool>>,
        mu: Option<f64>,
        second_order: bool,
        margin: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        let fa = features.as_array();
        let ta = t.as_array();
        if fa.shape() != ta.shape() {
            return Err(PyValueError::new_err(format!(
                "features and t must have the same shape, got {:?} and {:?}",
                fa.shape(),
                ta.shape()
            )));
        }
        let k = fa.ncols();
        let fvec: Vec<i64> = fa.iter().copied().collect();
        let tvec: Vec<f64> = ta.iter().copied().collect();
        let vvec: Option<Vec<bool>> = match &is_vertex {
            None => None,
            Some(v) => {
                let va = v.as_array();
                if va.shape() != fa.shape() {
                    return Err(PyValueError::new_err(format!(
                        "is_vertex must have the shape of features, got {:?} and {:?}",
                        va.shape(),
                        fa.shape()
                    )));
                }
                Some(va.iter().copied().collect())
            }
        };
        let opts = BatchOptions { second_order, margin };
        // Chunks, so that Ctrl-C interrupts a long batch between them.
        let grasps = if k == 0 { 0 } else { fvec.len() / k };
        let mut r = BatchResult::default();
        let mut start = 0;
        while start < grasps || (start == 0 && grasps == 0) {
            let end = (start + BATCH_CHUNK).min(grasps);
            let (lo, hi) = (start * k, end * k);
            let vslice = vvec.as_deref().map(|v| &v[lo..hi]);
            let part = py
                .detach(|| {
                    in_fork_safe_pool(|| check_batch(&self.inner, k, &fvec[lo..hi], &tvec[lo..hi], vslice, mu, opts))
                })
                .map_err(|(g, e)| grasp_error(py, &e, Some(start + g)))?;
            r.append(part);
            py.check_signals()?;
            if grasps == 0 {
                break;
            }
            start = end;
        }
        let d = PyDict::new(py);
        d.set_item("form_closure", r.form_closure.into_pyarray(py))?;
        if let Some(x) = r.force_closure {
            d.set_item("force_closure", x.into_pyarray(py))?;
        }
        if let Some(x) = r.second_order {
            d.set_item("second_order", x.into_pyarray(py))?;
        }
        if let Some(x) = r.margin {
            d.set_item("margin", x.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// `features`: list of `("e", i)` / `("v", i)`. Returns `(admits, witness)` where the
    /// witness is a list of fingers `("e", i, num, den)` / `("v", i)` or None.
    #[pyo3(signature = (features, mu=None, second_order=false))]
    fn form_closure_witness<'py>(
        &self,
        py: Python<'py>,
        features: &Bound<'py, PyAny>,
        mu: Option<(BigInt, BigInt)>,
        second_order: bool,
    ) -> PyResult<(bool, Py<PyAny>)> {
        let fs = parse_features(features)?;
        immobilize::enumerate::validate_features(&self.inner, &fs).map_err(|e| grasp_error(py, &e, None))?;
        if second_order {
            if mu.is_some() {
                return Err(PyValueError::new_err("second-order immobility is frictionless: no mu"));
            }
            let Some(admits) = immobilize::enumerate::admits_second_order(&self.inner, &fs) else {
                return Err(PyValueError::new_err(
                    "second-order witnesses are built for three distinct edges or a concave vertex and an edge",
                ));
            };
            if !admits {
                return Ok((false, py.None()));
            }
            let g = immobilize::enumerate::second_order_witness(&self.inner, &fs)
                .ok_or_else(|| PyValueError::new_err("internal error: no witness for an admitted combination"))?;
            return Ok((true, finger_list(py, &g.witness)?.into_any().unbind()));
        }
        let mu = parse_mu(py, mu)?;
        if let Some(m) = &mu {
            immobilize::closure::validate_mu(m).map_err(|e| grasp_error(py, &e, None))?;
        }
        let w = py.detach(|| match &mu {
            None if immobilize::enumerate::admits_form_closure(&self.inner, &fs) => {
                Some(immobilize::enumerate::form_closure_witness(&self.inner, &fs))
            }
            Some(m) if immobilize::enumerate::admits_force_closure(&self.inner, &fs, m) => {
                Some(immobilize::enumerate::force_closure_witness(&self.inner, &fs, m))
            }
            _ => None,
        });
        let Some(w) = w else { return Ok((false, py.None())) };
        let Some(w) = w else {
            return Err(PyValueError::new_err("internal error: no witness for an admitted combination"));
        };
        Ok((true, finger_list(py, &w)?.into_any().unbind()))
    }

    /// Every minimal (or, with `include_redundant`, every) form-closure combination of at
    /// most `max_fingers` fingers (force closure with friction `mu = (num, den)` when
    /// given), as flat arrays (see docs/binding-contract.md).
    #[pyo3(signature = (include_redundant, max_fingers, batch_size, mu=None, second_order=false, rank=false, top=None, min_margin=None, sample=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn iter_form(
        &self,
        py: Python<'_>,
        include_redundant: bool,
        max_fingers: usize,
        batch_size: usize,
        mu: Option<(BigInt, BigInt)>,
        second_order: bool,
        rank: bool,
        top: Option<usize>,
        min_margin: Option<f64>,
        sample: Option<u64>,
        seed: u64,
    ) -> PyResult<FormBatches> {
        let ranked = rank_options(rank, top, min_margin)?;
        let job = Job::new(py, mu, second_order, max_fingers, include_redundant, true, true, ranked)?.sampled(sample, seed)?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<Result<Vec<FormGrasp>, String>>(2);
        let part = self.inner.clone();
        let batch_size = batch_size.max(1);
        std::thread::spawn(move || {
            let mut pending: Vec<FormGrasp> = Vec::new();
            let gone = || std::io::Error::new(std::io::ErrorKind::BrokenPipe, "iterator dropped");
            // A panic must not end the iteration as if it were complete.
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                in_fork_safe_pool(|| {
                    job.run(
                        &part,
                        |gs| {
                            pending.extend_from_slice(gs);
                            while pending.len() >= batch_size {
                                let rest = pending.split_off(batch_size);
                                tx.send(Ok(std::mem::replace(&mut pending, rest))).map_err(|_| gone())?;
                            }
                            Ok(())
                        },
                        |_, _| true,
                    )
                })
            }))
            .unwrap_or_else(|_| {
                Err(std::io::Error::other("internal error in the enumeration (a bug: please report it)"))
            });
            match r {
                Ok(()) if !pending.is_empty() => {
                    let _ = tx.send(Ok(pending));
                }
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                Err(e) => {
                    let _ = tx.send(Err(e.to_string()));
                }
            }
        });
        Ok(FormBatches { rx: std::sync::Mutex::new(rx) })
    }

    #[pyo3(signature = (include_redundant=false, max_fingers=4, witnesses=true, fast_routines=true, mu=None, second_order=false, rank=false, top=None, min_margin=None, sample=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn enumerate_form<'py>(
        &self,
        py: Python<'py>,
        include_redundant: bool,
        max_fingers: usize,
        witnesses: bool,
        fast_routines: bool,
        mu: Option<(BigInt, BigInt)>,
        second_order: bool,
        rank: bool,
        top: Option<usize>,
        min_margin: Option<f64>,
        sample: Option<u64>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let ranked = rank_options(rank, top, min_margin)?;
        let job = Job::new(py, mu, second_order, max_fingers, include_redundant, witnesses, fast_routines, ranked)?.sampled(sample, seed)?;
        let mut rows: Vec<FormGrasp> = Vec::new();
        py.detach(|| {
            in_fork_safe_pool(|| {
                job.run(
                    &self.inner,
                    |gs| {
                        rows.extend_from_slice(gs);
                        Ok(())
                    },
                    |_, _| true,
                )
            })
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        grasp_columns(py, &rows)
    }

    /// Counts of form-closure (with `mu`: force-closure) combinations per combination
    /// type (no witnesses built).
    #[pyo3(signature = (include_redundant=false, max_fingers=4, fast_routines=true, progress=None, mu=None, second_order=false, rank=false, top=None, min_margin=None, sample=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn count_form<'py>(
        &self,
        py: Python<'py>,
        include_redundant: bool,
        max_fingers: usize,
        fast_routines: bool,
        progress: Option<Py<PyAny>>,
        mu: Option<(BigInt, BigInt)>,
        second_order: bool,
        rank: bool,
        top: Option<usize>,
        min_margin: Option<f64>,
        sample: Option<u64>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let ranked = rank_options(rank, top, min_margin)?;
        let job = Job::new(py, mu, second_order, max_fingers, include_redundant, false, fast_routines, ranked)?.sampled(sample, seed)?;
        let counts = py
            .detach(|| in_fork_safe_pool(|| job.count(&self.inner, |done, total| report(&progress, done, total))))
            .map_err(|_| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"))?;
        let d = PyDict::new(py);
        for (k, v) in counts {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Per combination type, how many form-closure combinations use each feature:
    /// `{type: [count of e0, ..., e(n-1), v0, ..., v(n-1)]}`.
    #[pyo3(signature = (include_redundant=false, max_fingers=4, progress=None))]
    fn feature_counts_form<'py>(
        &self,
        py: Python<'py>,
        include_redundant: bool,
        max_fingers: usize,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        check_max_fingers(max_fingers)?;
        let opts = FormOptions { max_fingers, include_redundant, witnesses: false, ..Default::default() };
        let counts = py
            .detach(|| {
                in_fork_safe_pool(|| {
                    immobilize::enumerate::feature_counts_form_polygon(&self.inner, opts, |done, total| {
                        report(&progress, done, total)
                    })
                })
            })
            .map_err(|_| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"))?;
        let d = PyDict::new(py);
        for (k, v) in counts {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Streams form-closure records to `path` (standard output when None) in `format`
    /// (`"jsonl"` or `"csv"`). `progress(done, total)` is called between chunks with the
    /// number of candidates decided; Ctrl-C stops the run. Returns the records written.
    #[pyo3(signature = (path, format="jsonl", include_redundant=false, max_fingers=4, progress=None, mu=None, append=false, second_order=false, rank=false, top=None, min_margin=None, sample=None, seed=0))]
    #[allow(clippy::too_many_arguments)]
    fn write_form(
        &self,
        py: Python<'_>,
        path: Option<std::path::PathBuf>,
        format: &str,
        include_redundant: bool,
        max_fingers: usize,
        progress: Option<Py<PyAny>>,
        mu: Option<(BigInt, BigInt)>,
        append: bool,
        second_order: bool,
        rank: bool,
        top: Option<usize>,
        min_margin: Option<f64>,
        sample: Option<u64>,
        seed: u64,
    ) -> PyResult<u64> {
        let ranked = rank_options(rank, top, min_margin)?;
        let job = Job::new(py, mu, second_order, max_fingers, include_redundant, true, true, ranked)?.sampled(sample, seed)?;
        let fmt = RecordFormat::parse(format)
            .ok_or_else(|| PyValueError::new_err(format!("format {format:?}: expected \"jsonl\" or \"csv\"")))?;
        let mut sink = open_sink(path.as_deref(), append)?;
        let result = py.detach(|| -> std::io::Result<u64> {
            let mut w = RecordWriter::of_kind(&mut sink, fmt, &job.kind())?;
            in_fork_safe_pool(|| job.write(&self.inner, &mut w, |done, total| report(&progress, done, total)))?;
            let n = w.finish()?;
            sink.finish()?;
            Ok(n)
        });
        written(result)
    }

    /// The most robust region of a combination: `(margin, intervals, witness)` with one
    /// `(t_min, t_max)` or None per feature (in the given order) and the region's centre
    /// (finger tuples), `intervals` None when no box of doubles holds (then `witness` is
    /// exact and `margin` 0), or None when the combination does not admit form closure.
    fn region<'py>(&self, py: Python<'py>, features: &Bound<'py, PyAny>) -> PyResult<Py<PyAny>> {
        let fs = parse_features(features)?;
        immobilize::enumerate::validate_features(&self.inner, &fs).map_err(|e| grasp_error(py, &e, None))?;
        if fs.len() > 8 {
            return Err(PyValueError::new_err(format!("{} features: at most 8", fs.len())));
        }
        let r = py.detach(|| immobilize::enumerate::best_region(&self.inner, &fs, 0.0));
        match r {
            None => Ok(py.None()),
            Some(r) => {
                let witness = finger_list(py, &r.centre(&fs))?;
                if r.exact.is_some() {
                    return Ok((r.margin, py.None(), witness).into_pyobject(py)?.into_any().unbind());
                }
                let iv = PyList::empty(py);
                for x in &r.intervals {
                    match x {
                        Some((a, b)) => iv.append((*a, *b))?,
                        None => iv.append(py.None())?,
                    }
                }
                Ok((r.margin, iv, witness).into_pyobject(py)?.into_any().unbind())
            }
        }
    }

    /// Exactly: does every placement with each edge finger in its closed interval hold the
    /// part? `intervals`: one `(t_min, t_max)` (0 <= t_min <= t_max <= 1) or None per feature.
    fn region_holds<'py>(
        &self,
        py: Python<'py>,
        features: &Bound<'py, PyAny>,
        intervals: Vec<Option<(f64, f64)>>,
    ) -> PyResult<bool> {
        let fs = parse_features(features)?;
        immobilize::enumerate::validate_features(&self.inner, &fs).map_err(|e| grasp_error(py, &e, None))?;
        if fs.len() != intervals.len() {
            return Err(PyValueError::new_err(format!(
                "{} features but {} intervals",
                fs.len(),
                intervals.len()
            )));
        }
        if fs.len() > 8 {
            return Err(PyValueError::new_err(format!("{} features: at most 8", fs.len())));
        }
        for (k, (f, iv)) in fs.iter().zip(&intervals).enumerate() {
            match (f, iv) {
                (Feature::Edge(e), Some((a, b))) => {
                    if !(a.is_finite() && b.is_finite() && 0.0 <= *a && a <= b && *b <= 1.0) {
                        return Err(PyValueError::new_err(format!(
                            "interval {k} (edge e{e}): expected 0 <= t_min <= t_max <= 1, got ({a}, {b})"
                        )));
                    }
                }
                (Feature::Edge(e), None) => {
                    return Err(PyValueError::new_err(format!("interval {k}: edge e{e} needs (t_min, t_max)")))
                }
                (Feature::Vertex(v), Some(_)) => {
                    return Err(PyValueError::new_err(format!("interval {k}: vertex v{v} takes None")))
                }
                (Feature::Vertex(_), None) => {}
            }
        }
        Ok(py.detach(|| immobilize::enumerate::region_holds(&self.inner, &fs, &intervals)))
    }

    /// The patch grid of edge `edge` for patch length `epsilon` (t values).
    fn patch_grid<'py>(&self, py: Python<'py>, edge: usize, epsilon: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        check_epsilon(epsilon)?;
        if edge >= self.inner.len() {
            return Err(PyValueError::new_err(format!("edge e{edge}: the part has {} edges", self.inner.len())));
        }
        Ok(immobilize::enumerate::patch_grid(&self.inner, edge, epsilon).into_pyarray(py))
    }

    /// Every holding patch combination for patch length `epsilon` as flat arrays:
    /// `features`, `is_vertex`, `patch` (-1 for vertices and unused slots), `t_min`,
    /// `t_max` (NaN there), `fingers`.
    #[pyo3(signature = (epsilon, max_fingers=4))]
    fn patch_regions<'py>(&self, py: Python<'py>, epsilon: f64, max_fingers: usize) -> PyResult<Bound<'py, PyDict>> {
        check_epsilon(epsilon)?;
        check_max_fingers(max_fingers)?;
        let mut rows: Vec<immobilize::enumerate::PatchRegion> = Vec::new();
        let opts = immobilize::enumerate::PatchOptions { epsilon, max_fingers };
        py.detach(|| {
            in_fork_safe_pool(|| {
                immobilize::enumerate::enumerate_patch_regions(
                    &self.inner,
                    opts,
                    false,
                    |rs| {
                        rows.extend_from_slice(rs);
                        Ok(())
                    },
                    |_, _| {},
                    |_, _| true,
                )
            })
        })
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        patch_columns(py, &rows)
    }

    /// Counts of holding patch combinations per combination type.
    #[pyo3(signature = (epsilon, max_fingers=4, progress=None))]
    fn count_patch_regions<'py>(
        &self,
        py: Python<'py>,
        epsilon: f64,
        max_fingers: usize,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        check_epsilon(epsilon)?;
        check_max_fingers(max_fingers)?;
        let mut counts = std::collections::BTreeMap::<String, u64>::new();
        let opts = immobilize::enumerate::PatchOptions { epsilon, max_fingers };
        py.detach(|| {
            in_fork_safe_pool(|| {
                immobilize::enumerate::enumerate_patch_regions(
                    &self.inner,
                    opts,
                    true,
                    |_| Ok(()),
                    |k, n| *counts.entry(k.to_string()).or_default() += n,
                    |done, total| report(&progress, done, total),
                )
            })
        })
        .map_err(|_| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"))?;
        let d = PyDict::new(py);
        for (k, v) in counts {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    /// Streams holding patch combinations to `path` (standard output when None).
    #[pyo3(signature = (path, epsilon, format="jsonl", max_fingers=4, progress=None))]
    fn write_patch_regions(
        &self,
        py: Python<'_>,
        path: Option<std::path::PathBuf>,
        epsilon: f64,
        format: &str,
        max_fingers: usize,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<u64> {
        use std::io::Write;
        check_epsilon(epsilon)?;
        check_max_fingers(max_fingers)?;
        let fmt = RecordFormat::parse(format)
            .ok_or_else(|| PyValueError::new_err(format!("format {format:?}: expected \"jsonl\" or \"csv\"")))?;
        let mut sink = open_sink(path.as_deref(), false)?;
        let shape = PatchShape::new(fmt, epsilon);
        let opts = immobilize::enumerate::PatchOptions { epsilon, max_fingers };
        let result = py.detach(|| -> std::io::Result<u64> {
            let out = &mut sink;
            out.write_all(shape.header())?;
            let mut buf = Vec::with_capacity(1 << 16);
            let n = in_fork_safe_pool(|| {
                immobilize::enumerate::enumerate_patch_regions(
                    &self.inner,
                    opts,
                    false,
                    |rs| {
                        buf.clear();
                        for r in rs {
                            shape.render(&r.features, &r.patches, &r.intervals, &mut buf);
                        }
                        out.write_all(&buf)
                    },
                    |_, _| {},
                    |done, total| report(&progress, done, total),
                )
            })?;
            sink.finish()?;
            Ok(n)
        });
        written(result)
    }

    #[pyo3(signature = (fingers, mu=None))]
    fn finger_wrenches<'py>(
        &self,
        py: Python<'py>,
        fingers: &Bound<'py, PyAny>,
        mu: Option<(BigInt, BigInt)>,
    ) -> PyResult<Bound<'py, PyList>> {
        let fs = parse_fingers(py, fingers)?;
        let mu = parse_mu(py, mu)?;
        immobilize::closure::validate_fingers(&self.inner, &fs).map_err(|e| grasp_error(py, &e, None))?;
        let ws = WrenchSet::new(&self.inner, &fs, mu.as_ref());
        let rows: Vec<Vec<String>> =
            ws.exact().iter().map(|w| w.iter().map(|x| x.to_fraction_string()).collect()).collect();
        PyList::new(py, rows)
    }
}

/// One enumeration: form closure, or force closure with a friction coefficient.
#[derive(Clone)]
enum Job {
    Form(FormOptions),
    Force(ForceOptions),
    SecondOrder(SecondOrderOptions),
    /// Form closure ranked by margin, best first.
    Ranked(FormOptions, RankOptions),
    /// A uniform sample of `k` form-closure combinations (seeded), in output order.
    Sampled(FormOptions, u64, u64),
}

/// `(rank, top, min_margin)` of the Python signatures, checked.
fn rank_options(rank: bool, top: Option<usize>, min_margin: Option<f64>) -> PyResult<Option<RankOptions>> {
    if let Some(m) = min_margin {
        if !m.is_finite() || m < 0.0 {
            return Err(PyValueError::new_err(format!("min_margin = {m}: expected a finite number >= 0")));
        }
    }
    if !rank && top.is_none() && min_margin.is_none() {
        return Ok(None);
    }
    Ok(Some(RankOptions { top, min_margin: min_margin.unwrap_or(0.0) }))
}

impl Job {
    /// Force closure when `mu` is given (validated: `mu >= 0`), else form closure.
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        mu: Option<(BigInt, BigInt)>,
        second_order: bool,
        max_fingers: usize,
        include_redundant: bool,
        witnesses: bool,
        fast_routines: bool,
        ranked: Option<RankOptions>,
    ) -> PyResult<Job> {
        if let Some(r) = ranked {
            if second_order || mu.is_some() {
                return Err(PyValueError::new_err(
                    "ranking by margin (rank, top, min_margin) is for form closure: no mu, no second order",
                ));
            }
            if include_redundant {
                return Err(PyValueError::new_err("ranking by margin reports minimal combinations only"));
            }
            if !(2..=4).contains(&max_fingers) {
                return Err(PyValueError::new_err(format!("max_fingers = {max_fingers}: expected 2 to 4")));
            }
            let o = FormOptions { max_fingers, include_redundant: false, witnesses, fast_routines, ..Default::default() };
            return Ok(Job::Ranked(o, r));
        }
        if second_order {
            if mu.is_some() {
                return Err(PyValueError::new_err("second-order immobility is frictionless: no mu"));
            }
            if !(2..=3).contains(&max_fingers) {
                return Err(PyValueError::new_err(format!(
                    "max_fingers = {max_fingers}: expected 2 or 3 for second-order immobility"
                )));
            }
            if include_redundant {
                return Err(PyValueError::new_err(
                    "include_redundant is not available for second-order enumeration",
                ));
            }
            return Ok(Job::SecondOrder(SecondOrderOptions { max_fingers, witnesses, fast_routines }));
        }
        Ok(match parse_mu(py, mu)? {
            None => {
                Job::Form(FormOptions { max_fingers, include_redundant, witnesses, fast_routines, ..Default::default() })
            }
            Some(m) => {
                immobilize::closure::validate_mu(&m).map_err(|e| grasp_error(py, &e, None))?;
                Job::Force(ForceOptions { mu: m, max_fingers, include_redundant, witnesses, fast_routines })
            }
        })
    }

    /// The job with `sample = Some(k)`: `k` combinations drawn uniformly (form closure).
    fn sampled(self, sample: Option<u64>, seed: u64) -> PyResult<Job> {
        match (sample, self) {
            (None, job) => Ok(job),
            (Some(k), Job::Form(o)) => Ok(Job::Sampled(o, k, seed)),
            (Some(_), _) => Err(PyValueError::new_err(
                "sampling (sample=K) is for form closure: no mu, no second order, no ranking",
            )),
        }
    }

    fn kind(&self) -> RecordKind {
        match self {
            Job::Form(_) | Job::Sampled(..) => RecordKind::Form,
            Job::Force(o) => RecordKind::Force { mu: o.mu.clone() },
            Job::SecondOrder(_) => RecordKind::SecondOrder,
            Job::Ranked(..) => RecordKind::FormRanked,
        }
    }

    /// Runs the job, writing its records with `w`. Form-closure records are rendered on
    /// the worker threads, as their witnesses are, while the enumeration goes on.
    fn write<W: std::io::Write>(
        &self,
        part: &EnginePolygon,
        w: &mut RecordWriter<W>,
        progress: impl FnMut(u64, u64) -> bool,
    ) -> std::io::Result<()> {
        match self {
            Job::Form(o) => w.form_polygon(part, *o, progress),
            _ => self.run(part, |gs| w.form_batch(gs), progress),
        }
    }

    fn run(
        &self,
        part: &EnginePolygon,
        mut emit_batch: impl FnMut(&[FormGrasp]) -> std::io::Result<()>,
        progress: impl FnMut(u64, u64) -> bool,
    ) -> std::io::Result<()> {
        match self {
            Job::Ranked(o, r) => {
                let rows = immobilize::enumerate::rank_form_polygon(part, *o, *r, progress)?;
                for c in rows.chunks(4096) {
                    emit_batch(c)?;
                }
                Ok(())
            }
            Job::Sampled(o, k, seed) => {
                let rows = immobilize::enumerate::sample_form_polygon(part, *o, *k, *seed, progress)?;
                for c in rows.chunks(4096) {
                    emit_batch(c)?;
                }
                Ok(())
            }
            Job::Form(o) => enumerate_form_polygon_batched(part, *o, emit_batch, progress),
            Job::Force(o) => enumerate_force_polygon_batched(part, o, emit_batch, progress),
            Job::SecondOrder(o) => enumerate_second_order_polygon_batched(part, *o, emit_batch, progress),
        }
    }

    fn count(
        &self,
        part: &EnginePolygon,
        progress: impl FnMut(u64, u64) -> bool,
    ) -> std::io::Result<std::collections::BTreeMap<String, u64>> {
        match self {
            Job::Form(o) => count_form_polygon_progress(part, *o, progress),
            Job::Force(o) => count_force_polygon_progress(part, o, progress),
            Job::SecondOrder(o) => count_second_order_polygon_progress(part, *o, progress),
            Job::Sampled(o, k, seed) => {
                let o = FormOptions { witnesses: false, ..*o };
                let rows = immobilize::enumerate::sample_form_polygon(part, o, *k, *seed, progress)?;
                let mut counts = std::collections::BTreeMap::new();
                for g in &rows {
                    *counts.entry(immobilize::enumerate::combination_type(&g.features)).or_default() += 1;
                }
                Ok(counts)
            }
            Job::Ranked(o, r) => {
                let rows = immobilize::enumerate::rank_form_polygon(part, *o, *r, progress)?;
                let mut counts = std::collections::BTreeMap::new();
                for g in &rows {
                    *counts.entry(immobilize::enumerate::combination_type(&g.features)).or_default() += 1;
                }
                Ok(counts)
            }
        }
    }
}

/// Fingers as `("v", i)` / `("e", i, num, den)` tuples.
fn finger_list<'py>(py: Python<'py>, w: &[Finger]) -> PyResult<Bound<'py, PyList>> {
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

/// A progress report from the engine: `false` (stop) on Ctrl-C or when the callback
/// raises.
fn report(progress: &Option<Py<PyAny>>, done: u64, total: u64) -> bool {
    Python::attach(|py| {
        if py.check_signals().is_err() {
            return false;
        }
        match progress {
            Some(cb) => cb.call1(py, (done, total)).is_ok(),
            None => true,
        }
    })
}

/// The file at `path` (created, truncated unless `append`), or standard output, written
/// on a thread of its own.
fn open_sink(path: Option<&std::path::Path>, append: bool) -> PyResult<BackgroundWriter> {
    Ok(match path {
        Some(p) => BackgroundWriter::new(
            std::fs::File::options()
                .write(true)
                .create(true)
                .append(append)
                .truncate(!append)
                .open(p)
                .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: cannot write: {e}", p.display())))?,
        ),
        None => BackgroundWriter::new(std::io::stdout()),
    })
}

/// The number of records a writer wrote, or its error as Python sees it: Ctrl-C as
/// `KeyboardInterrupt`, a closed pipe as `BrokenPipeError`, the rest as `OSError`.
fn written(result: std::io::Result<u64>) -> PyResult<u64> {
    match result {
        Ok(n) => Ok(n),
        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {
            Err(pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"))
        }
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            Err(pyo3::exceptions::PyBrokenPipeError::new_err(e.to_string()))
        }
        Err(e) => Err(pyo3::exceptions::PyOSError::new_err(e.to_string())),
    }
}

fn check_epsilon(epsilon: f64) -> PyResult<()> {
    if epsilon.is_finite() && epsilon > 0.0 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("epsilon = {epsilon}: expected a finite patch length > 0")))
    }
}

fn check_max_fingers(max_fingers: usize) -> PyResult<()> {
    if (2..=4).contains(&max_fingers) {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("max_fingers = {max_fingers}: expected 2 to 4")))
    }
}

/// The numpy columns of patch combinations (see `Polygon.regions`).
fn patch_columns<'py>(py: Python<'py>, rows: &[immobilize::enumerate::PatchRegion]) -> PyResult<Bound<'py, PyDict>> {
    let g = rows.len();
    let mut feat = vec![-1i64; g * 4];
    let mut isv = vec![false; g * 4];
    let mut patch = vec![-1i64; g * 4];
    let mut t_min = vec![f64::NAN; g * 4];
    let mut t_max = vec![f64::NAN; g * 4];
    let mut fingers = vec![0u8; g];
    for (r, row) in rows.iter().enumerate() {
        fingers[r] = row.features.len() as u8;
        for (j, f) in row.features.iter().enumerate() {
            match *f {
                Feature::Edge(e) => {
                    feat[r * 4 + j] = e as i64;
                    patch[r * 4 + j] = row.patches[j] as i64;
                    if let Some((a, b)) = row.intervals[j] {
                        t_min[r * 4 + j] = a;
                        t_max[r * 4 + j] = b;
                    }
                }
                Feature::Vertex(v) => {
                    feat[r * 4 + j] = v as i64;
                    isv[r * 4 + j] = true;
                }
            }
        }
    }
    let d = PyDict::new(py);
    d.set_item("features", feat.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("is_vertex", isv.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("patch", patch.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("t_min", t_min.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("t_max", t_max.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("fingers", fingers.into_pyarray(py))?;
    Ok(d)
}

/// The numpy columns of a list of grasps (see `Polygon.enumerate`).
fn grasp_columns<'py>(py: Python<'py>, rows: &[FormGrasp]) -> PyResult<Bound<'py, PyDict>> {
    let g = rows.len();
    let mut feat = vec![-1i64; g * 4];
    let mut isv = vec![false; g * 4];
    let mut t = vec![f64::NAN; g * 4];
    let mut fingers = vec![0u8; g];
    let mut redundant = vec![false; g];
    let mut rounded = vec![false; g];
    let second = rows.first().is_some_and(|r| r.meet.is_some());
    let (mut meet, mut area, mut radius, mut clearance) = if second {
        (vec![f64::NAN; g * 2], vec![f64::NAN; g], vec![f64::NAN; g], vec![f64::NAN; g])
    } else {
        (Vec::new(), Vec::new(), Vec::new(), Vec::new())
    };
    let mut via = if second { vec![0u8; g] } else { Vec::new() };
    let ranked = rows.first().is_some_and(|r| r.region.is_some());
    let (mut margin, mut t_min, mut t_max) = if ranked {
        (vec![f64::NAN; g], vec![f64::NAN; g * 4], vec![f64::NAN; g * 4])
    } else {
        (Vec::new(), Vec::new(), Vec::new())
    };
    for (r, row) in rows.iter().enumerate() {
        if let (true, Some(reg)) = (ranked, &row.region) {
            margin[r] = reg.margin;
            for (j, iv) in reg.intervals.iter().enumerate() {
                if let Some((a, b)) = iv {
                    t_min[r * 4 + j] = *a;
                    t_max[r * 4 + j] = *b;
                }
            }
        }
        if let (true, Some(m)) = (second, &row.meet) {
            meet[2 * r] = m.point[0];
            meet[2 * r + 1] = m.point[1];
            area[r] = m.area;
            radius[r] = m.radius;
            clearance[r] = if m.clearance.is_finite() { m.clearance } else { f64::NAN };
            via[r] = match m.via {
                immobilize::enumerate::Via::Concurrent => 0,
                immobilize::enumerate::Via::Pinch => 1,
                immobilize::enumerate::Via::FormClosure => 2,
            };
        }
        fingers[r] = row.features.len() as u8;
        redundant[r] = row.redundant;
        for (j, f) in row.features.iter().enumerate() {
            match *f {
                Feature::Edge(e) => feat[r * 4 + j] = e as i64,
                Feature::Vertex(v) => {
                    feat[r * 4 + j] = v as i64;
                    isv[r * 4 + j] = true;
                }
            }
        }
        for (j, f) in row.witness.iter().enumerate() {
            if let Finger::Edge { t: tp, .. } = f {
                t[r * 4 + j] = tp.value();
                if !tp.is_double() {
                    rounded[r] = true;
                }
            }
        }
    }
    let d = PyDict::new(py);
    d.set_item("features", feat.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("is_vertex", isv.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("t", t.into_pyarray(py).reshape([g, 4])?)?;
    d.set_item("fingers", fingers.into_pyarray(py))?;
    d.set_item("redundant", redundant.into_pyarray(py))?;
    d.set_item("t_rounded", rounded.into_pyarray(py))?;
    if ranked {
        d.set_item("margin", margin.into_pyarray(py))?;
        d.set_item("t_min", t_min.into_pyarray(py).reshape([g, 4])?)?;
        d.set_item("t_max", t_max.into_pyarray(py).reshape([g, 4])?)?;
    }
    if second {
        d.set_item("meet", meet.into_pyarray(py).reshape([g, 2])?)?;
        d.set_item("region_area", area.into_pyarray(py))?;
        d.set_item("region_radius", radius.into_pyarray(py))?;
        d.set_item("clearance", clearance.into_pyarray(py))?;
        d.set_item("via", via.into_pyarray(py))?;
    }
    Ok(d)
}

/// Batches of grasps from an enumeration running on its own thread: at most two batches
/// wait in the channel, so memory stays flat however many grasps there are; dropping the
/// iterator stops the enumeration.
#[pyclass(module = "immobilize._core")]
struct FormBatches {
    rx: std::sync::Mutex<std::sync::mpsc::Receiver<Result<Vec<FormGrasp>, String>>>,
}

#[pymethods]
impl FormBatches {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        use std::sync::mpsc::RecvTimeoutError;
        loop {
            let got = py.detach(|| {
                let rx = self.rx.lock().expect("not poisoned");
                rx.recv_timeout(std::time::Duration::from_millis(100))
            });
            match got {
                Ok(Ok(rows)) => return grasp_columns(py, &rows).map(Some),
                Ok(Err(msg)) => return Err(PyValueError::new_err(msg)),
                Err(RecvTimeoutError::Timeout) => py.check_signals()?,
                Err(RecvTimeoutError::Disconnected) => return Ok(None),
            }
        }
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Polygon>()?;
    m.add_class::<FormBatches>()?;
    m.add("InvalidPartError", m.py().get_type::<InvalidPartError>())?;
    m.add("InvalidGraspError", m.py().get_type::<InvalidGraspError>())?;
    m.add("MAX_FINGERS", immobilize::closure::MAX_FINGERS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
