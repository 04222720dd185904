//! The questions a part answers, each once, generic over the part kind: every pyclass of a
//! part kind delegates to these in one line per method.

use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use immobilize::enumerate::{Enumerate, Regions};
use immobilize::grasp::{Grasp, PatchRegion};
use immobilize::io::{BackgroundWriter, PatchShape, RecordFormat, RecordKind, RecordWriter};
use immobilize::part::{Feature, Finger};
use immobilize::kernel::ExactParam;
use immobilize::query::{Kind, PatchQuery, Query};

use crate::columns::{grasp_columns, patch_columns, GraspBatches};
use crate::convert::{finger_list, parse_features};
use crate::errors::query_error;
use crate::pool::in_fork_safe_pool;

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

/// An error of a count: a question refused before any work (an epsilon that cuts too many
/// patches) as `ValueError`, anything else is the interruption that stopped it.
fn interrupted(e: std::io::Error) -> PyErr {
    if e.kind() == std::io::ErrorKind::InvalidInput {
        return PyValueError::new_err(e.to_string());
    }
    PyKeyboardInterrupt::new_err("interrupted")
}

fn dict_of<'py, V: IntoPyObject<'py> + Clone>(
    py: Python<'py>,
    items: &std::collections::BTreeMap<String, V>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(k, v.clone())?;
    }
    Ok(d)
}

/// A count of the engine's, run without the GIL and with progress reports, as a dict; an
/// error is an interruption (the query was validated when made).
fn counted<'py, V, F>(py: Python<'py>, progress: Option<Py<PyAny>>, count: F) -> PyResult<Bound<'py, PyDict>>
where
    V: IntoPyObject<'py> + Clone + Send,
    F: FnOnce(immobilize::query::Progress<'_>) -> std::io::Result<std::collections::BTreeMap<String, V>> + Send,
{
    let counts = py
        .detach(|| in_fork_safe_pool(|| count(&mut |done, total| report(&progress, done, total))))
        .map_err(interrupted)?;
    dict_of(py, &counts)
}

/// Counts per combination type.
pub fn count<'py, P: Enumerate>(
    py: Python<'py>,
    part: &P,
    q: &Query,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    counted(py, progress, |p| part.count(q, p))
}

/// Per combination type, how many combinations use each feature.
pub fn feature_counts<'py, P: Enumerate>(
    py: Python<'py>,
    part: &P,
    q: &Query,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    counted(py, progress, |p| part.feature_counts(q, p))
}

/// Every grasp of `q` as numpy columns.
pub fn enumerate<'py, P: Enumerate<Grasp = Grasp>>(py: Python<'py>, part: &P, q: &Query) -> PyResult<Bound<'py, PyDict>> {
    let mut rows: Vec<Grasp> = Vec::new();
    py.detach(|| {
        in_fork_safe_pool(|| {
            part.grasps(
                q,
                &mut |gs| {
                    rows.extend_from_slice(gs);
                    Ok(())
                },
                &mut |_, _| true,
            )
        })
    })
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    grasp_columns(py, &rows)
}

/// Every grasp of `q`, a batch of `batch_size` rows at a time, from an enumeration on its
/// own thread.
pub fn iter<P: Enumerate<Grasp = Grasp> + Clone + Send + 'static>(part: &P, q: &Query, batch_size: usize) -> GraspBatches {
    let (tx, rx) = std::sync::mpsc::sync_channel::<Result<Vec<Grasp>, String>>(2);
    let (part, q) = (part.clone(), q.clone());
    let batch_size = batch_size.max(1);
    std::thread::spawn(move || {
        let mut pending: Vec<Grasp> = Vec::new();
        let gone = || std::io::Error::new(std::io::ErrorKind::BrokenPipe, "iterator dropped");
        // A panic must not end the iteration as if it were complete.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            in_fork_safe_pool(|| {
                part.grasps(
                    &q,
                    &mut |gs| {
                        pending.extend_from_slice(gs);
                        while pending.len() >= batch_size {
                            let rest = pending.split_off(batch_size);
                            tx.send(Ok(std::mem::replace(&mut pending, rest))).map_err(|_| gone())?;
                        }
                        Ok(())
                    },
                    &mut |_, _| true,
                )
            })
        }))
        .unwrap_or_else(|_| Err(std::io::Error::other("internal error in the enumeration (a bug: please report it)")));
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
    GraspBatches::new(rx)
}

fn record_format(format: &str) -> PyResult<RecordFormat> {
    RecordFormat::parse(format)
        .ok_or_else(|| PyValueError::new_err(format!("format {format:?}: expected \"jsonl\" or \"csv\"")))
}

/// Where records go: standard output, or a file. A new regular file is written under a
/// temporary name beside it and renamed when complete, so that an interrupted or failed
/// run leaves no partial file under the name asked for (and an existing file untouched);
/// appending, and files that are not regular (a pipe, a device), are written in place.
struct Output {
    path: Option<std::path::PathBuf>,
    temp: Option<std::path::PathBuf>,
}

impl Output {
    fn open(path: Option<&std::path::Path>, append: bool) -> PyResult<(BackgroundWriter, Output)> {
        let Some(p) = path else {
            return Ok((BackgroundWriter::new(std::io::stdout()), Output { path: None, temp: None }));
        };
        let special = std::fs::metadata(p).is_ok_and(|m| !m.is_file());
        let temp = (!append && !special).then(|| {
            let mut name = p.file_name().unwrap_or_default().to_os_string();
            name.push(format!(".partial-{}", std::process::id()));
            p.with_file_name(name)
        });
        let target = temp.as_deref().unwrap_or(p);
        let file = std::fs::File::options()
            .write(true)
            .create(true)
            .append(append)
            .truncate(!append)
            .open(target)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: cannot write: {e}", p.display())))?;
        Ok((BackgroundWriter::new(file), Output { path: Some(p.to_path_buf()), temp }))
    }

    /// After the writing: the complete file renamed into place, or the partial one removed;
    /// an error of the writing names where it went.
    fn close(self, result: std::io::Result<u64>) -> std::io::Result<u64> {
        use std::io::ErrorKind::{BrokenPipe, Interrupted};
        let result = result.map_err(|e| match e.kind() {
            Interrupted | BrokenPipe => e,
            kind => {
                let place = self.path.as_ref().map_or("standard output".to_string(), |p| p.display().to_string());
                std::io::Error::new(kind, format!("{place}: cannot write: {e}"))
            }
        });
        let (Some(path), Some(temp)) = (&self.path, &self.temp) else { return result };
        match result {
            Ok(n) => std::fs::rename(temp, path).map(|_| n).map_err(|e| {
                let _ = std::fs::remove_file(temp);
                std::io::Error::new(e.kind(), format!("{}: cannot write: {e}", path.display()))
            }),
            Err(e) => {
                let _ = std::fs::remove_file(temp);
                Err(e)
            }
        }
    }
}

/// The number of records a writer wrote, or its error as Python sees it: Ctrl-C as
/// `KeyboardInterrupt`, a closed pipe as `BrokenPipeError`, the rest as `OSError`.
fn written(result: std::io::Result<u64>) -> PyResult<u64> {
    match result {
        Ok(n) => Ok(n),
        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Err(PyKeyboardInterrupt::new_err("interrupted")),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => Err(PyValueError::new_err(e.to_string())),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            Err(pyo3::exceptions::PyBrokenPipeError::new_err(e.to_string()))
        }
        Err(e) => Err(pyo3::exceptions::PyOSError::new_err(e.to_string())),
    }
}

/// Streams the records of `q` to `path` (standard output when None); returns how many.
pub fn write<P: Enumerate<Grasp = Grasp>>(
    py: Python<'_>,
    part: &P,
    q: &Query,
    path: Option<std::path::PathBuf>,
    format: &str,
    progress: Option<Py<PyAny>>,
    append: bool,
) -> PyResult<u64> {
    let fmt = record_format(format)?;
    let (mut sink, output) = Output::open(path.as_deref(), append)?;
    let result = py.detach(|| {
        let records = (|| -> std::io::Result<u64> {
            let mut w = RecordWriter::of_kind(&mut sink, fmt, &RecordKind::of(q))?;
            in_fork_safe_pool(|| w.write(part, q, &mut |done, total| report(&progress, done, total)))?;
            w.finish()
        })();
        // The writing thread is finished either way, so that the file is closed.
        let flushed = sink.finish();
        output.close(records.and_then(|n| flushed.map(|_| n)))
    });
    written(result)
}

/// `(admits, witness)` of one combination: the exact decision, and then a placement.
pub fn witness<P: Enumerate<Feature = Feature, Finger = Finger>>(
    py: Python<'_>,
    part: &P,
    features: &Bound<'_, PyAny>,
    kind: Kind,
) -> PyResult<(bool, Py<PyAny>)> {
    let fs = parse_features(features)?;
    let w = py.detach(|| part.witness(&kind, &fs)).map_err(|e| query_error(py, &e))?;
    match w {
        None => Ok((false, py.None())),
        Some(w) => Ok((true, finger_list(py, &w)?.into_any().unbind())),
    }
}

/// The most robust region of a combination: `(margin, intervals, witness)` (see
/// docs/binding-contract.md), or None.
pub fn region<P: Regions<Feature = Feature, Finger = Finger>>(
    py: Python<'_>,
    part: &P,
    features: &Bound<'_, PyAny>,
    mu: Option<&ExactParam>,
) -> PyResult<Py<PyAny>> {
    let fs = parse_features(features)?;
    let r = py.detach(|| part.region(&fs, mu)).map_err(|e| query_error(py, &e))?;
    let Some(r) = r else { return Ok(py.None()) };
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

/// Exactly: does every placement inside the intervals hold the part?
pub fn region_holds<P: Regions<Feature = Feature>>(
    py: Python<'_>,
    part: &P,
    features: &Bound<'_, PyAny>,
    intervals: Vec<Option<(f64, f64)>>,
    mu: Option<&ExactParam>,
) -> PyResult<bool> {
    let fs = parse_features(features)?;
    py.detach(|| part.region_holds(&fs, &intervals, mu)).map_err(|e| query_error(py, &e))
}

/// Every holding patch combination as numpy columns.
pub fn patches<'py, P: Regions>(py: Python<'py>, part: &P, q: PatchQuery) -> PyResult<Bound<'py, PyDict>> {
    part.validate_patches(&q).map_err(|e| query_error(py, &e))?;
    let mut rows: Vec<PatchRegion> = Vec::new();
    py.detach(|| {
        in_fork_safe_pool(|| {
            part.patches(
                &q,
                &mut |rs| {
                    rows.extend_from_slice(rs);
                    Ok(())
                },
                &mut |_, _| true,
            )
        })
    })
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    patch_columns(py, &rows)
}

/// Counts of the holding patch combinations per combination type.
pub fn patch_counts<'py, P: Regions>(
    py: Python<'py>,
    part: &P,
    q: PatchQuery,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    part.validate_patches(&q).map_err(|e| query_error(py, &e))?;
    counted(py, progress, |p| part.patch_counts(&q, p))
}

/// Streams the holding patch combinations to `path` (standard output when None).
pub fn write_patches<P: Regions>(
    py: Python<'_>,
    part: &P,
    q: PatchQuery,
    path: Option<std::path::PathBuf>,
    format: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<u64> {
    use std::io::Write;
    // Refused before the file is made: no empty file for a question never answered.
    part.validate_patches(&q).map_err(|e| query_error(py, &e))?;
    let fmt = record_format(format)?;
    let (mut sink, output) = Output::open(path.as_deref(), false)?;
    let shape = PatchShape::new(fmt, q.epsilon);
    let result = py.detach(|| {
        let records = (|| -> std::io::Result<u64> {
            let out = &mut sink;
            out.write_all(shape.header())?;
            let mut buf = Vec::with_capacity(1 << 16);
            in_fork_safe_pool(|| {
                part.patches(
                    &q,
                    &mut |rs| {
                        buf.clear();
                        for r in rs {
                            shape.render(&r.features, &r.patches, &r.intervals, &mut buf);
                        }
                        out.write_all(&buf)
                    },
                    &mut |done, total| report(&progress, done, total),
                )
            })
        })();
        let flushed = sink.finish();
        output.close(records.and_then(|n| flushed.map(|_| n)))
    });
    written(result)
}
