//! Python binding of the immobilize engine: newtypes and one-line delegations.
//! The documented API lives in the Python package (`python/immobilize`); the questions
//! themselves are answered once, generically over the part kind, in [`questions`].

mod columns;
mod convert;
mod errors;
mod pool;
mod questions;

use num_bigint::BigInt;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use immobilize::closure::{check_batch, BatchOptions, BatchResult, Check, CheckOptions};
use immobilize::enumerate::Regions;
use immobilize::part::{Feature, Orientation, Polygon as EnginePolygon};
use immobilize::query::PatchQuery;
use immobilize::wrench::WrenchSet;

use columns::GraspBatches;
use convert::{certificate, parse_fingers, parse_kind, parse_mu, Query};
use errors::{grasp_error, part_error, query_error, InvalidGraspError, InvalidPartError};
use pool::in_fork_safe_pool;

/// Grasps per GIL-free stretch of a batch check.
const BATCH_CHUNK: usize = 1 << 16;

/// A validated simple polygon (see `immobilize.Polygon`).
#[pyclass(module = "immobilize._core", frozen)]
struct Polygon {
    inner: EnginePolygon,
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

    /// A part read from decimals: `scaled` (the decimals times `10^decimals`, exact
    /// doubles) decides, `given` (the nearest doubles of the decimals) is reported.
    #[staticmethod]
    fn with_decimals(
        py: Python<'_>,
        scaled: PyReadonlyArray2<'_, f64>,
        given: PyReadonlyArray2<'_, f64>,
        decimals: u32,
    ) -> PyResult<Self> {
        let rows = |a: &PyReadonlyArray2<'_, f64>| -> PyResult<Vec<[f64; 2]>> {
            let a = a.as_array();
            if a.ncols() != 2 {
                return Err(PyValueError::new_err(format!("vertices must have shape (n, 2), got (n, {})", a.ncols())));
            }
            Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
        };
        let (s, g) = (rows(&scaled)?, rows(&given)?);
        if s.len() != g.len() {
            return Err(PyValueError::new_err("scaled and given vertices differ in number"));
        }
        EnginePolygon::with_decimals(s, g, decimals).map(|inner| Polygon { inner }).map_err(|e| part_error(py, &e))
    }

    /// The decimal exponent of the part's unit (0 unless read from decimals).
    #[getter]
    fn decimals(&self) -> u32 {
        self.inner.decimals()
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
            py.detach(|| self.inner.check(&fs, mu.as_ref(), opts)).map_err(|e| grasp_error(py, &e, None))?;
        let d = PyDict::new(py);
        d.set_item("form_closure", v.form_closure)?;
        if let Some(fc) = v.force_closure {
            d.set_item("force_closure", fc)?;
        }
        d.set_item("second_order", v.second_order)?;
        d.set_item("margin", v.margin)?;
        if mu.is_some() {
            d.set_item("force_margin", v.force_margin)?;
        }
        d.set_item("quality", v.quality)?;
        if let Some(q) = v.force_quality {
            d.set_item("force_quality", q)?;
        }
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

    /// `(admits, witness)` of one combination (`features`: `("e", i)` / `("v", i)`
    /// tuples, an edge may appear twice) for `kind` (`"form"`, `"force"` with `mu`,
    /// `"second-order"`): the exact decision, and then a placement as finger tuples
    /// (`t` exact), or `(False, None)`.
    #[pyo3(signature = (features, kind="form", mu=None))]
    fn witness<'py>(
        &self,
        py: Python<'py>,
        features: &Bound<'py, PyAny>,
        kind: &str,
        mu: Option<(BigInt, BigInt)>,
    ) -> PyResult<(bool, Py<PyAny>)> {
        // The features are checked before the kind, as they always were.
        use immobilize::part::Part;
        let fs = convert::parse_features(features)?;
        self.inner.validate_features(&fs).map_err(|e| grasp_error(py, &e, None))?;
        let kind = parse_kind(py, kind, mu)?;
        questions::witness(py, &self.inner, features, kind)
    }

    /// Counts per combination type of the query (no witnesses built).
    #[pyo3(signature = (query, progress=None))]
    fn count<'py>(&self, py: Python<'py>, query: &Query, progress: Option<Py<PyAny>>) -> PyResult<Bound<'py, PyDict>> {
        questions::count(py, &self.inner, &query.inner, progress)
    }

    /// Per combination type, how many combinations use each feature:
    /// `{type: [count of e0, ..., e(n-1), v0, ..., v(n-1)]}`.
    #[pyo3(signature = (query, progress=None))]
    fn feature_counts<'py>(&self, py: Python<'py>, query: &Query, progress: Option<Py<PyAny>>) -> PyResult<Bound<'py, PyDict>> {
        questions::feature_counts(py, &self.inner, &query.inner, progress)
    }

    /// Every combination the query asks for, as flat numpy columns
    /// (docs/binding-contract.md).
    fn enumerate<'py>(&self, py: Python<'py>, query: &Query) -> PyResult<Bound<'py, PyDict>> {
        questions::enumerate(py, &self.inner, &query.inner)
    }

    /// [`Polygon::enumerate`] as an iterator of column batches of `batch_size` rows.
    fn iter(&self, query: &Query, batch_size: usize) -> GraspBatches {
        questions::iter(&self.inner, &query.inner, batch_size)
    }

    /// Streams the query's records to `path` (standard output when None) in `format`
    /// (`"jsonl"` or `"csv"`); returns the records written.
    #[pyo3(signature = (query, path, format="jsonl", progress=None, append=false))]
    fn write(
        &self,
        py: Python<'_>,
        query: &Query,
        path: Option<std::path::PathBuf>,
        format: &str,
        progress: Option<Py<PyAny>>,
        append: bool,
    ) -> PyResult<u64> {
        questions::write(py, &self.inner, &query.inner, path, format, progress, append)
    }

    /// The most robust region of a combination: `(margin, intervals, witness)`, or None;
    /// under force closure with `mu = (num, den)`.
    #[pyo3(signature = (features, mu=None))]
    fn region<'py>(&self, py: Python<'py>, features: &Bound<'py, PyAny>, mu: Option<(BigInt, BigInt)>) -> PyResult<Py<PyAny>> {
        let mu = parse_mu(py, mu)?;
        questions::region(py, &self.inner, features, mu.as_ref())
    }

    /// Exactly: does every placement with each edge finger in its closed interval hold the
    /// part? `intervals`: one `(t_min, t_max)` (0 <= t_min <= t_max <= 1) or None per feature.
    #[pyo3(signature = (features, intervals, mu=None))]
    fn region_holds<'py>(
        &self,
        py: Python<'py>,
        features: &Bound<'py, PyAny>,
        intervals: Vec<Option<(f64, f64)>>,
        mu: Option<(BigInt, BigInt)>,
    ) -> PyResult<bool> {
        let mu = parse_mu(py, mu)?;
        questions::region_holds(py, &self.inner, features, intervals, mu.as_ref())
    }

    /// The patch grid of edge `edge` for patch length `epsilon` (t values).
    fn patch_grid<'py>(&self, py: Python<'py>, edge: usize, epsilon: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let grid = self.inner.patch_grid(Feature::Edge(edge), epsilon).map_err(|e| query_error(py, &e))?;
        Ok(grid.into_pyarray(py))
    }

    /// Every holding patch combination for patch length `epsilon` as flat arrays.
    #[pyo3(signature = (epsilon, max_fingers=4, max_patches=PatchQuery::MAX_PATCHES))]
    fn patches<'py>(&self, py: Python<'py>, epsilon: f64, max_fingers: usize, max_patches: u64) -> PyResult<Bound<'py, PyDict>> {
        questions::patches(py, &self.inner, PatchQuery { epsilon, max_fingers, max_patches })
    }

    /// Counts of holding patch combinations per combination type.
    #[pyo3(signature = (epsilon, max_fingers=4, progress=None, max_patches=PatchQuery::MAX_PATCHES))]
    fn patch_counts<'py>(
        &self,
        py: Python<'py>,
        epsilon: f64,
        max_fingers: usize,
        progress: Option<Py<PyAny>>,
        max_patches: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        questions::patch_counts(py, &self.inner, PatchQuery { epsilon, max_fingers, max_patches }, progress)
    }

    /// Streams holding patch combinations to `path` (standard output when None).
    #[pyo3(signature = (path, epsilon, format="jsonl", max_fingers=4, progress=None, max_patches=PatchQuery::MAX_PATCHES))]
    #[allow(clippy::too_many_arguments)]
    fn write_patches(
        &self,
        py: Python<'_>,
        path: Option<std::path::PathBuf>,
        epsilon: f64,
        format: &str,
        max_fingers: usize,
        progress: Option<Py<PyAny>>,
        max_patches: u64,
    ) -> PyResult<u64> {
        questions::write_patches(py, &self.inner, PatchQuery { epsilon, max_fingers, max_patches }, path, format, progress)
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
            ws.exact_fractions_in_part_units(&self.inner).iter().map(|w| w.to_vec()).collect();
        PyList::new(py, rows)
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Polygon>()?;
    m.add_class::<Query>()?;
    m.add_class::<GraspBatches>()?;
    m.add("InvalidPartError", m.py().get_type::<InvalidPartError>())?;
    m.add("InvalidGraspError", m.py().get_type::<InvalidGraspError>())?;
    m.add("MAX_FINGERS", immobilize::closure::MAX_FINGERS)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
