//! Evaluation from Python with the command line's code: frame decoding, sequences, result
//! files and OPE scores (the external ../shared/docs/evaluation-protocol.md). Every box here is
//! 0-based (x, y, w, h) like the tracker's; files on disk hold the 1-based OTB convention and are
//! converted on read/write.
//!
//! `files.rs` holds frames, sequence folders and result files, `ope.rs` and `long_term.rs` the
//! scores of the two kinds of protocol, `attributes.rs` their per-attribute figures, `run.rs`
//! the evaluation that tracks; this file scores result folders.

mod attributes;
mod files;
mod long_term;
mod ope;
mod run;

use std::path::{Path, PathBuf};

use amcf_eval::evaluate::{
    parse_scoring, report_sequences, score_results_dir, tracker_dirs, Scoring, Suite, TrackerReport,
};
use amcf_eval::longterm::{long_term_results_dir, LongTermReport, DEFAULT_RESOLUTION};
use amcf_eval::metrics::Protocol;
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::eval_err;
use attributes::{attribute_table, attributes_arg};
pub(crate) use files::{load_frame, read_results, write_results, PySequence};
use long_term::into_long_term;
pub(crate) use long_term::{PyLongTermScore, PyLongTermSequenceScore};
use ope::into_score;
pub(crate) use ope::{score_sequence, PyScore, PySequenceScore};
pub(crate) use run::{dataset_frames, dataset_sequences, evaluate, stored_run, track_run};

fn scoring(s: &str) -> PyResult<Scoring> {
    parse_scoring(s).ok_or_else(|| {
        PyValueError::new_err(format!(
            "protocol must be \"otb-matlab\", \"got10k\" or \"vot-lt\", got {s:?}"
        ))
    })
}

/// An OPE protocol: the long-term measures need each frame's confidence, which boxes alone
/// do not carry.
fn protocol(s: &str) -> PyResult<Protocol> {
    match scoring(s)? {
        Scoring::Ope(p) => Ok(p),
        Scoring::LongTerm => Err(PyValueError::new_err(
            "protocol \"vot-lt\" needs each frame's confidence: score result files that have \
             them with amcf.score(annotations, results, protocol=\"vot-lt\")",
        )),
    }
}

/// A Python warning (the command line's `note:` lines).
fn warn(py: Python<'_>, msg: &str) -> PyResult<()> {
    let msg = std::ffi::CString::new(msg.replace('\0', " "))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    PyErr::warn(py, &py.get_type::<PyUserWarning>(), &msg, 1)
}

/// The sequences of the suite with a result in `dir` (all of `only` when given).
fn scored_names(suite: &Suite, dir: &Path, only: Option<&[String]>) -> Vec<String> {
    match only {
        Some(names) => names.to_vec(),
        None => suite
            .entries
            .iter()
            .filter(|e| dir.join(format!("{}.txt", e.name)).is_file())
            .map(|e| e.name.clone())
            .collect(),
    }
}

/// Scores one tracker folder on the suite's sequences that have a result there (all of
/// `only` when given), as `amcf score` does.
fn score_dir(
    suite: &Suite,
    name: &str,
    dir: &Path,
    only: Option<&[String]>,
    protocol: Protocol,
) -> amcf_eval::Result<Option<TrackerReport>> {
    let have = scored_names(suite, dir, only);
    if have.is_empty() {
        return Ok(None);
    }
    score_results_dir(suite, name, dir, Some(&have), protocol).map(Some)
}

/// [`score_dir`] with the long-term measures.
fn long_term_dir(
    suite: &Suite,
    name: &str,
    dir: &Path,
    only: Option<&[String]>,
) -> amcf_eval::Result<Option<LongTermReport>> {
    let have = scored_names(suite, dir, only);
    if have.is_empty() {
        return Ok(None);
    }
    long_term_results_dir(suite, name, dir, Some(&have), DEFAULT_RESOLUTION).map(Some)
}

/// Either kind of report, for [`score`] and [`score_all`].
enum Report {
    Ope(Box<TrackerReport>, Protocol),
    LongTerm(LongTermReport),
}

impl Report {
    fn open(
        suite: &Suite,
        name: &str,
        dir: &Path,
        only: Option<&[String]>,
        scoring: Scoring,
    ) -> amcf_eval::Result<Option<Report>> {
        Ok(match scoring {
            Scoring::Ope(p) => {
                score_dir(suite, name, dir, only, p)?.map(|r| Report::Ope(Box::new(r), p))
            }
            Scoring::LongTerm => long_term_dir(suite, name, dir, only)?.map(Report::LongTerm),
        })
    }

    fn name(&self) -> &str {
        match self {
            Report::Ope(r, _) => &r.name,
            Report::LongTerm(r) => &r.name,
        }
    }

    fn sequence_names(&self) -> Vec<String> {
        match self {
            Report::Ope(r, _) => r.sequences.iter().map(|s| s.name.clone()).collect(),
            Report::LongTerm(r) => r.sequences.iter().map(|s| s.name.clone()).collect(),
        }
    }

    /// The Python object, with attributes when `attributes` asks for them.
    fn into_py(
        self,
        py: Python<'_>,
        annotations: &Path,
        attributes: &Option<Option<PathBuf>>,
    ) -> PyResult<Py<PyAny>> {
        let names = report_sequences(self.sequence_names().iter().map(String::as_str));
        let table = attribute_table(py, attributes, annotations, &names)?;
        match self {
            Report::Ope(r, p) => Ok(Py::new(py, into_score(py, *r, p, table)?)?.into_any()),
            Report::LongTerm(r) => {
                let constant = r.constant_confidence().len();
                if constant > 0 {
                    warn(
                        py,
                        &format!(
                            "{}: {constant} of {} results have no confidence (no 5th column, \
                             no <seq>_confidence.value): scored with confidence 1 in every \
                             frame, i.e. always predicting",
                            r.name,
                            r.sequences.len()
                        ),
                    )?;
                }
                Ok(Py::new(py, into_long_term(py, r, table)?)?.into_any())
            }
        }
    }
}

fn check_names(suite: &Suite, names: &[String]) -> PyResult<()> {
    for n in names {
        if !suite.entries.iter().any(|e| &e.name == n) {
            return Err(PyValueError::new_err(format!(
                "sequence {n:?} has no annotation in {}",
                suite.root.display()
            )));
        }
    }
    Ok(())
}

/// Scores one tracker's result folder (`<seq>.txt` files) against annotations, like
/// `amcf score ANNOTATIONS RESULTS`.
///
/// annotations: a benchmark root, an anno/ folder of `<seq>.txt` files, a folder of sequence
/// folders or one sequence folder. Every annotated sequence with a result file is scored, or
/// exactly `sequences` when given. protocol: "otb-matlab" (the papers' toolkits) or "got10k",
/// giving a Score, or "vot-lt" (the VOT long-term measures), giving a LongTermScore.
/// attributes: True for the per-attribute figures of the UAV123 attribute files
/// (anno/att/<seq>.txt of the benchmark, or one beside the annotations), or their folder.
#[pyfunction]
#[pyo3(signature = (annotations, results, *, protocol = "otb-matlab", sequences = None, attributes = None))]
pub(crate) fn score(
    py: Python<'_>,
    annotations: PathBuf,
    results: PathBuf,
    protocol: &str,
    sequences: Option<Vec<String>>,
    attributes: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let kind = self::scoring(protocol)?;
    let attributes = attributes_arg(attributes)?;
    let suite = py.detach(|| Suite::open(&annotations)).map_err(eval_err)?;
    if let Some(names) = &sequences {
        check_names(&suite, names)?;
    }
    let dirs = tracker_dirs(&results).map_err(eval_err)?;
    let (name, dir) = match &dirs[..] {
        [(name, dir)] if dir == &results => (name.clone(), dir.clone()),
        _ => {
            return Err(PyValueError::new_err(format!(
                "{} holds no <seq>.txt result files but tracker folders ({}): score one of \
                 them, or all with amcf.score_all()",
                results.display(),
                dirs.iter()
                    .map(|d| d.0.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )))
        }
    };
    let report = py
        .detach(|| Report::open(&suite, &name, &dir, sequences.as_deref(), kind))
        .map_err(eval_err)?
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "{} has no result for any sequence annotated in {}",
                dir.display(),
                annotations.display()
            ))
        })?;
    report.into_py(py, &annotations, &attributes)
}

/// Scores every tracker folder under `results` (or `results` itself when it holds `<seq>.txt`
/// files), like `amcf score ANNOTATIONS RESULTS`: a dict from tracker name to Score (or
/// LongTermScore with protocol="vot-lt"), in natural order. Folders with no result for an
/// annotated sequence are left out. attributes: as for score().
#[pyfunction]
#[pyo3(signature = (annotations, results, *, protocol = "otb-matlab", attributes = None))]
pub(crate) fn score_all<'py>(
    py: Python<'py>,
    annotations: PathBuf,
    results: PathBuf,
    protocol: &str,
    attributes: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = self::scoring(protocol)?;
    let attributes = attributes_arg(attributes)?;
    let reports = py
        .detach(|| -> amcf_eval::Result<Vec<Report>> {
            let suite = Suite::open(&annotations)?;
            let mut out = Vec::new();
            for (name, dir) in tracker_dirs(&results)? {
                if let Some(r) = Report::open(&suite, &name, &dir, None, kind)? {
                    out.push(r);
                }
            }
            Ok(out)
        })
        .map_err(eval_err)?;
    let d = PyDict::new(py);
    for r in reports {
        let name = r.name().to_string();
        d.set_item(name, r.into_py(py, &annotations, &attributes)?)?;
    }
    Ok(d)
}
