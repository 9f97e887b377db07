//! `amcf.evaluate` (what `amcf eval` does, with the same files and JSON) and `amcf.track_run`
//! (one sequence of it, the task of a worker of a distributed evaluation).

use std::path::PathBuf;

use amcf_eval::evaluate::{Entry, Suite};
use amcf_eval::pipeline::{
    self, report, scorable, select, track_entries, track_entry, write_runs, EvalConfig,
};
use amcf_eval::runner::{run_record_path, Run};
use amcf_eval::source::Decoding;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::attributes::{attribute_table, attributes_arg};
use super::scoring;
use crate::eval_err;
use crate::tracker::build_params;

/// The evaluation's configuration from the keyword arguments both functions take.
#[allow(clippy::too_many_arguments)]
fn config(
    caller: &str,
    preset: &str,
    variant: &str,
    name: &str,
    results_dir: PathBuf,
    protocol: &str,
    compare: Vec<String>,
    jobs: usize,
    resume: bool,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<EvalConfig> {
    let p = build_params(caller, preset, variant, params)?;
    Ok(EvalConfig {
        params: p,
        preset: preset
            .parse::<amcf::Preset>()
            .map_err(crate::tracker_err)?
            .to_string(),
        variant: variant
            .parse::<amcf::Variant>()
            .map_err(crate::tracker_err)?
            .to_string(),
        name: name.to_string(),
        results_dir,
        protocol: scoring(protocol)?,
        compare,
        jobs,
        decoding: Decoding::default(),
        resume,
    })
}

/// Tracks and scores the sequences of `dataset` as `amcf eval` does and returns its JSON report
/// as a dict: results in `results_dir/name/<seq>.txt` (with `<seq>_confidence.value`, the stored
/// runs in `.runs/` and `fps_len.json`), the report also written to `json` if given.
///
/// preset, variant and params choose the tracker as for Tracker; protocol is "otb-matlab",
/// "got10k", "lasot" or "vot-lt" (default: the benchmark toolkit's rules for a GOT-10k or LaSOT
/// layout, else "otb-matlab"); compare names trackers of the benchmark's results/ (or folders);
/// sequences and limit select (all, in natural order, by default); jobs tracks that many
/// sequences at once; resume reuses the stored runs made with the same parameters (a resumed or
/// a distributed evaluation reports exactly what one uninterrupted run would); attributes as
/// for score(). A split whose ground truth is withheld (GOT-10k or TrackingNet test) is tracked
/// and written, and the dict is {"tracker": name, "scored": False, "sequences": [...]}. The GIL
/// is released while it runs.
#[pyfunction]
#[pyo3(signature = (dataset, *, preset = "uav123", variant = "full", name = "AMCF", results_dir = PathBuf::from("amcf-results"), protocol = None, compare = Vec::new(), jobs = 1, sequences = Vec::new(), limit = None, resume = false, json = None, attributes = None, **params))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate(
    py: Python<'_>,
    dataset: PathBuf,
    preset: &str,
    variant: &str,
    name: &str,
    results_dir: PathBuf,
    protocol: Option<&str>,
    compare: Vec<String>,
    jobs: usize,
    sequences: Vec<String>,
    limit: Option<usize>,
    resume: bool,
    json: Option<PathBuf>,
    attributes: Option<&Bound<'_, PyAny>>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Py<PyAny>> {
    if limit == Some(0) {
        return Err(PyValueError::new_err("limit must be at least 1"));
    }
    let suite = py.detach(|| Suite::open(&dataset)).map_err(eval_err)?;
    let cfg = config(
        "evaluate",
        preset,
        variant,
        name,
        results_dir,
        protocol.unwrap_or(suite.default_scoring().name()),
        compare,
        jobs,
        resume,
        params,
    )?;
    let attributes = attributes_arg(attributes)?;
    let entries = select(&suite, &sequences, limit).map_err(eval_err)?;
    if entries.is_empty() {
        return Err(PyValueError::new_err(format!(
            "{} holds no sequence with frames to track",
            dataset.display()
        )));
    }
    let tracked: Vec<(&Entry, Run)> = py
        .detach(|| {
            let runs = track_entries(&cfg, &entries, &|_| {})?;
            let tracked: Vec<(&Entry, Run)> = entries.iter().copied().zip(runs).collect();
            write_runs(&cfg, &suite, &tracked)?;
            Ok(tracked)
        })
        .map_err(eval_err)?;
    if !scorable(&entries).map_err(eval_err)? {
        let d = PyDict::new(py);
        d.set_item("tracker", name)?;
        d.set_item("scored", false)?;
        d.set_item("sequences", names_of(&tracked))?;
        return Ok(d.into_any().unbind());
    }
    let names = names_of(&tracked);
    let table = attribute_table(py, &attributes, &dataset, &names)?;
    let report = py
        .detach(|| report(&cfg, &suite, &tracked, table))
        .map_err(eval_err)?;
    let text = report.to_json();
    if let Some(path) = &json {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!(
                    "cannot create {}: {e}",
                    dir.display()
                ))
            })?;
        }
        std::fs::write(path, &text).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("cannot write {}: {e}", path.display()))
        })?;
    }
    let loads = py.import("json")?.getattr("loads")?;
    Ok(loads.call1((text,))?.unbind())
}

/// Tracks one sequence of `dataset` as evaluate() does and stores its run in
/// `results_dir/name/.runs/<sequence>.json` (the task of a worker of a distributed evaluation;
/// evaluate(..., resume=True) then gathers the runs). With resume, a stored run made with the
/// same parameters is kept. Returns the number of frames. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (dataset, sequence, *, preset = "uav123", variant = "full", name = "AMCF", results_dir = PathBuf::from("amcf-results"), resume = false, **params))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn track_run(
    py: Python<'_>,
    dataset: PathBuf,
    sequence: String,
    preset: &str,
    variant: &str,
    name: &str,
    results_dir: PathBuf,
    resume: bool,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<usize> {
    let cfg = config(
        "track_run",
        preset,
        variant,
        name,
        results_dir,
        "otb-matlab",
        Vec::new(),
        1,
        resume,
        params,
    )?;
    py.detach(|| {
        let suite = Suite::open(&dataset)?;
        let entries = select(&suite, std::slice::from_ref(&sequence), None)?;
        let run = track_entry(&cfg, entries[0], &|_| {})?;
        Ok(run.boxes.len())
    })
    .map_err(eval_err)
}

/// The frames of the run of `sequence` stored by track_run() or evaluate() with these
/// parameters, or None when there is none (a distributed evaluation skips such tasks).
#[pyfunction]
#[pyo3(signature = (sequence, *, preset = "uav123", variant = "full", name = "AMCF", results_dir = PathBuf::from("amcf-results"), **params))]
pub(crate) fn stored_run(
    sequence: &str,
    preset: &str,
    variant: &str,
    name: &str,
    results_dir: PathBuf,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Option<usize>> {
    let p = build_params("stored_run", preset, variant, params)?;
    let run = pipeline::stored_run(&run_record_path(&results_dir, name, sequence), &p)
        .map_err(eval_err)?;
    Ok(run.map(|r| r.boxes.len()))
}

/// The names of the sequences evaluate() would track in `dataset` (those with frames, natural
/// order), selected by `sequences` and `limit` as it selects them.
#[pyfunction]
#[pyo3(signature = (dataset, *, sequences = Vec::new(), limit = None))]
pub(crate) fn dataset_sequences(
    py: Python<'_>,
    dataset: PathBuf,
    sequences: Vec<String>,
    limit: Option<usize>,
) -> PyResult<Vec<String>> {
    if limit == Some(0) {
        return Err(PyValueError::new_err("limit must be at least 1"));
    }
    py.detach(|| {
        let suite = Suite::open(&dataset)?;
        Ok(select(&suite, &sequences, limit)?
            .into_iter()
            .map(|e| e.name.clone())
            .collect())
    })
    .map_err(eval_err)
}

/// The frame files of `sequence` in `dataset`, in the order they are tracked (what a worker
/// of a distributed evaluation fetches from an object store before tracking it).
#[pyfunction]
#[pyo3(signature = (dataset, sequence))]
pub(crate) fn dataset_frames(
    py: Python<'_>,
    dataset: PathBuf,
    sequence: String,
) -> PyResult<Vec<PathBuf>> {
    py.detach(|| {
        let suite = Suite::open(&dataset)?;
        let entries = select(&suite, std::slice::from_ref(&sequence), None)?;
        Ok(entries[0]
            .sequence
            .as_ref()
            .map(|s| s.frames.clone())
            .unwrap_or_default())
    })
    .map_err(eval_err)
}

fn names_of(tracked: &[(&Entry, Run)]) -> Vec<String> {
    tracked.iter().map(|(e, _)| e.name.clone()).collect()
}
