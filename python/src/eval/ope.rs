//! The OPE scores: one sequence's curves and per-frame errors, and one tracker's over a set.

use amcf_eval::attributes::AttributeTable;
use amcf_eval::evaluate::{attribute_scores, protocol_name, TrackerReport};
use amcf_eval::metrics::{
    frame_errors, BBox, BenchmarkScore, Denominator, FrameErrors, Protocol, SequenceScore,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::attributes::{attribute_entries, attributes_dict, AttributeEntry};
use super::files::boxes_one_based;
use super::protocol;
use crate::eval_err;

/// Scores of one sequence: precision and success curves and their headline figures.
///
/// precision_curve[t] is the fraction of frames with centre error <= t px (t = 0..50);
/// success_curve[k] the fraction with overlap > k/20 (k = 0..20); precision_20 is
/// precision_curve[20], auc the mean of success_curve, success_50 success_curve[10].
/// centre_error and iou are per frame (-1 where the ground truth is invalid, NaN where undefined).
#[pyclass(module = "amcf", name = "SequenceScore", frozen)]
pub(crate) struct PySequenceScore {
    name: String,
    frames: usize,
    score: SequenceScore,
    errors: FrameErrors,
}

#[pymethods]
impl PySequenceScore {
    /// Sequence name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// Frames scored.
    #[getter]
    fn frames(&self) -> usize {
        self.frames
    }
    /// Precision at 20 pixels.
    #[getter]
    fn precision_20(&self) -> f64 {
        self.score.precision_20
    }
    /// Success score: the mean of the 21 success values ("AUC").
    #[getter]
    fn auc(&self) -> f64 {
        self.score.auc
    }
    /// Success rate at overlap 0.5.
    #[getter]
    fn success_50(&self) -> f64 {
        self.score.success_50
    }
    /// Precision at 0, 1, ..., 50 pixels (51 values).
    #[getter]
    fn precision_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.score.precision_curve)
    }
    /// Success at overlap 0, 0.05, ..., 1 (21 values).
    #[getter]
    fn success_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.score.success_curve)
    }
    /// Centre error of each frame in pixels.
    #[getter]
    fn centre_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.errors.centre_error)
    }
    /// Overlap (IoU) of each frame.
    #[getter]
    fn iou<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.errors.iou)
    }
    fn __repr__(&self) -> String {
        format!(
            "SequenceScore(name={:?}, frames={}, precision_20={:.4}, auc={:.4}, success_50={:.4})",
            self.name, self.frames, self.score.precision_20, self.score.auc, self.score.success_50
        )
    }
}

/// One tracker's scores on a set of sequences: per sequence, and the benchmark figures (the
/// mean curves over the sequences, as the MATLAB toolkits and the `amcf score` command compute).
#[pyclass(module = "amcf", name = "Score", frozen)]
pub(crate) struct PyScore {
    name: String,
    protocol: Protocol,
    sequences: Vec<Py<PySequenceScore>>,
    overall: BenchmarkScore,
    attributes: Option<Vec<AttributeEntry>>,
}

#[pymethods]
impl PyScore {
    /// Tracker name (the result folder's name).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// "otb-matlab" or "got10k".
    #[getter]
    fn protocol(&self) -> &'static str {
        protocol_name(self.protocol)
    }
    /// Per-sequence scores, in natural order of the names.
    #[getter]
    fn sequences(&self, py: Python<'_>) -> Vec<Py<PySequenceScore>> {
        self.sequences.iter().map(|s| s.clone_ref(py)).collect()
    }
    /// Precision score: the mean precision curve at 20 pixels.
    #[getter]
    fn precision_20(&self) -> f64 {
        self.overall.precision_20
    }
    /// Success score ("AUC"): the mean of the 21 mean success values.
    #[getter]
    fn auc(&self) -> f64 {
        self.overall.auc
    }
    /// Mean success rate at overlap 0.5.
    #[getter]
    fn success_50(&self) -> f64 {
        self.overall.success_50
    }
    /// Mean precision curve (51 values, 0..50 px).
    #[getter]
    fn precision_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.overall.precision_curve)
    }
    /// Mean success curve (21 values, overlap 0..1).
    #[getter]
    fn success_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.overall.success_curve)
    }
    /// With attributes=...: {code: {"name", "sequences", "ranked_by_toolkit", "precision_20",
    /// "auc", "success_50"}} for the 12 UAV123 attributes (figures None where the tracker has
    /// none of the attribute's sequences; subsets of fewer than 2 sequences are not ranked by
    /// the UAV123 toolkit); else None.
    #[getter]
    fn attributes<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        attributes_dict(
            py,
            self.attributes.as_deref(),
            &["precision_20", "auc", "success_50"],
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "Score(name={:?}, protocol={:?}, sequences={}, precision_20={:.4}, auc={:.4}, success_50={:.4})",
            self.name,
            protocol_name(self.protocol),
            self.sequences.len(),
            self.overall.precision_20,
            self.overall.auc,
            self.overall.success_50
        )
    }
}

pub(super) fn sequence_score(
    py: Python<'_>,
    name: &str,
    results: &[BBox],
    anno: &[BBox],
    protocol: Protocol,
) -> PyResult<PySequenceScore> {
    let (errors, score) = py
        .detach(|| {
            let errors = frame_errors(results, anno, protocol)?;
            let score = SequenceScore::from_errors(&errors, protocol, Denominator::AnnotationRows)?;
            Ok((errors, score))
        })
        .map_err(eval_err)?;
    Ok(PySequenceScore {
        name: name.to_string(),
        frames: results.len(),
        score,
        errors,
    })
}

pub(super) fn into_score(
    py: Python<'_>,
    r: TrackerReport,
    protocol: Protocol,
    table: Option<AttributeTable>,
) -> PyResult<PyScore> {
    let attributes = match table {
        Some(t) => {
            let rows = attribute_scores(t, &[&r], protocol).map_err(eval_err)?;
            Some(attribute_entries(&rows, |s| {
                vec![
                    ("precision_20", s.precision_20),
                    ("auc", s.auc),
                    ("success_50", s.success_50),
                ]
            }))
        }
        None => None,
    };
    let sequences = r
        .sequences
        .into_iter()
        .map(|s| {
            Py::new(
                py,
                PySequenceScore {
                    name: s.name,
                    frames: s.frames,
                    score: s.score,
                    errors: s.errors,
                },
            )
        })
        .collect::<PyResult<_>>()?;
    Ok(PyScore {
        name: r.name,
        protocol,
        sequences,
        overall: r.overall,
        attributes,
    })
}

/// Scores 0-based boxes against 0-based ground truth of the same length (one sequence), with
/// the command line's metrics. Both are converted to the 1-based convention first (the MATLAB
/// protocol treats ground truth with x <= 0 or y <= 0 there as invalid).
#[pyfunction]
#[pyo3(signature = (boxes, groundtruth, *, protocol = "otb-matlab", name = ""))]
pub(crate) fn score_sequence(
    py: Python<'_>,
    boxes: &Bound<'_, PyAny>,
    groundtruth: &Bound<'_, PyAny>,
    protocol: &str,
    name: &str,
) -> PyResult<PySequenceScore> {
    let proto = self::protocol(protocol)?;
    let results = boxes_one_based(boxes, "boxes")?;
    let anno = boxes_one_based(groundtruth, "groundtruth")?;
    sequence_score(py, name, &results, &anno, proto)
}
