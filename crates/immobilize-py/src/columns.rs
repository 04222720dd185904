//! Grasps as numpy columns (no per-record Python objects), and the iterator of batches.

use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use immobilize::grasp::{Grasp, PatchRegion, Via};
use immobilize::part::{Feature, Finger};

/// The numpy columns of patch combinations (see `Polygon.regions`).
pub fn patch_columns<'py>(py: Python<'py>, rows: &[PatchRegion]) -> PyResult<Bound<'py, PyDict>> {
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
pub fn grasp_columns<'py>(py: Python<'py>, rows: &[Grasp]) -> PyResult<Bound<'py, PyDict>> {
    let g = rows.len();
    let mut feat = vec![-1i64; g * 4];
    let mut isv = vec![false; g * 4];
    let mut t = vec![f64::NAN; g * 4];
    let mut fingers = vec![0u8; g];
    let mut redundant = vec![false; g];
    let mut rounded = vec![false; g];
    let quality: Vec<f64> = rows.iter().map(|r| r.quality).collect();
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
                Via::Concurrent => 0,
                Via::Pinch => 1,
                Via::FormClosure => 2,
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
    d.set_item("quality", quality.into_pyarray(py))?;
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
pub struct GraspBatches {
    rx: std::sync::Mutex<std::sync::mpsc::Receiver<Result<Vec<Grasp>, String>>>,
}

impl GraspBatches {
    pub fn new(rx: std::sync::mpsc::Receiver<Result<Vec<Grasp>, String>>) -> GraspBatches {
        GraspBatches { rx: std::sync::Mutex::new(rx) }
    }
}

#[pymethods]
impl GraspBatches {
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

