//! The VOT long-term scores: one sequence's and one tracker's precision, recall and F.

use amcf_eval::attributes::AttributeTable;
use amcf_eval::evaluate::Scoring;
use amcf_eval::longterm::{long_term_attribute_scores, LongTermReport, LongTermScore};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::attributes::{attribute_entries, attributes_dict, AttributeEntry};
use crate::eval_err;

/// A curve as a float64 array (thresholds keep their infinities).
fn curve<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// The VOT long-term measures of one sequence (see LongTermScore), at the tracker's thresholds.
#[pyclass(module = "amcf", name = "LongTermSequenceScore", frozen)]
pub(crate) struct PyLongTermSequenceScore {
    name: String,
    frames: usize,
    score: LongTermScore,
    confidence: &'static str,
}

#[pymethods]
impl PyLongTermSequenceScore {
    /// Sequence name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// Result rows (frame 1, which the measures leave out, included).
    #[getter]
    fn frames(&self) -> usize {
        self.frames
    }
    /// Tracking precision at the sequence's threshold of maximum F.
    #[getter]
    fn precision(&self) -> f64 {
        self.score.precision_at_best()
    }
    /// Tracking recall there.
    #[getter]
    fn recall(&self) -> f64 {
        self.score.recall_at_best()
    }
    /// The maximum of F over the thresholds.
    #[getter]
    fn f(&self) -> f64 {
        self.score.f_max()
    }
    /// The threshold of maximum F (inf or -inf possible).
    #[getter]
    fn threshold(&self) -> f64 {
        self.score.threshold()
    }
    /// Where the confidences came from: "column", "file" or "constant" (none: 1 everywhere).
    #[getter]
    fn confidence(&self) -> &'static str {
        self.confidence
    }
    /// Tracking precision at each of the tracker's thresholds.
    #[getter]
    fn precision_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        curve(py, &self.score.precision)
    }
    /// Tracking recall at each threshold.
    #[getter]
    fn recall_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        curve(py, &self.score.recall)
    }
    /// F at each threshold.
    #[getter]
    fn f_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        curve(py, &self.score.f)
    }
    fn __repr__(&self) -> String {
        format!(
            "LongTermSequenceScore(name={:?}, frames={}, precision={:.4}, recall={:.4}, f={:.4}, threshold={})",
            self.name,
            self.frames,
            self.precision(),
            self.recall(),
            self.f(),
            self.threshold()
        )
    }
}

/// One tracker's VOT long-term measures (Lukezic et al., "Now you see me", 2020), as
/// `amcf score --protocol vot-lt` computes them: tracking precision (mean overlap over the
/// frames whose confidence reaches a threshold, a confident box where the target is absent
/// counting 0), tracking recall (the same overlaps over the frames with the target) and F, at
/// up to 100 thresholds taken from all the tracker's confidences (+inf first, -inf last);
/// per-sequence curves averaged with equal weight, F of the mean curves, and precision,
/// recall and threshold at its maximum. Frame 1 is left out.
#[pyclass(module = "amcf", name = "LongTermScore", frozen)]
pub(crate) struct PyLongTermScore {
    name: String,
    sequences: Vec<Py<PyLongTermSequenceScore>>,
    overall: LongTermScore,
    attributes: Option<Vec<AttributeEntry>>,
}

#[pymethods]
impl PyLongTermScore {
    /// Tracker name (the result folder's name).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// "vot-lt".
    #[getter]
    fn protocol(&self) -> &'static str {
        Scoring::LongTerm.name()
    }
    /// Per-sequence figures, in natural order of the names.
    #[getter]
    fn sequences(&self, py: Python<'_>) -> Vec<Py<PyLongTermSequenceScore>> {
        self.sequences.iter().map(|s| s.clone_ref(py)).collect()
    }
    /// Tracking precision at the threshold of maximum F of the mean curves.
    #[getter]
    fn precision(&self) -> f64 {
        self.overall.precision_at_best()
    }
    /// Tracking recall there.
    #[getter]
    fn recall(&self) -> f64 {
        self.overall.recall_at_best()
    }
    /// The F-score: the maximum of F of the mean curves.
    #[getter]
    fn f(&self) -> f64 {
        self.overall.f_max()
    }
    /// The threshold of maximum F (inf or -inf possible).
    #[getter]
    fn threshold(&self) -> f64 {
        self.overall.threshold()
    }
    /// The thresholds, decreasing, +inf first and -inf last.
    #[getter]
    fn thresholds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        curve(py, &self.overall.thresholds)
    }
    /// Mean tracking precision at each threshold.
    #[getter]
    fn precision_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        curve(py, &self.overall.precision)
    }
    /// Mean tracking recall at each threshold.
    #[getter]
    fn recall_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        curve(py, &self.overall.recall)
    }
    /// F of the mean curves at each threshold.
    #[getter]
    fn f_curve<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        curve(py, &self.overall.f)
    }
    /// With attributes=...: {code: {"name", "sequences", "ranked_by_toolkit", "precision",
    /// "recall", "f"}} for the 12 UAV123 attributes (figures None where the tracker has none
    /// of the attribute's sequences; thresholds from the subset's own confidences); else None.
    #[getter]
    fn attributes<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        attributes_dict(
            py,
            self.attributes.as_deref(),
            &["precision", "recall", "f"],
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "LongTermScore(name={:?}, protocol=\"vot-lt\", sequences={}, precision={:.4}, recall={:.4}, f={:.4}, threshold={})",
            self.name,
            self.sequences.len(),
            self.precision(),
            self.recall(),
            self.f(),
            self.threshold()
        )
    }
}

pub(super) fn into_long_term(
    py: Python<'_>,
    r: LongTermReport,
    table: Option<AttributeTable>,
) -> PyResult<PyLongTermScore> {
    let attributes = match table {
        Some(t) => {
            let rows = long_term_attribute_scores(t, &[&r]).map_err(eval_err)?;
            Some(attribute_entries(&rows, |s| {
                vec![
                    ("precision", s.score.precision_at_best()),
                    ("recall", s.score.recall_at_best()),
                    ("f", s.score.f_max()),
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
                PyLongTermSequenceScore {
                    name: s.name,
                    frames: s.frames,
                    score: s.score,
                    confidence: s.confidence.kind(),
                },
            )
        })
        .collect::<PyResult<_>>()?;
    Ok(PyLongTermScore {
        name: r.name,
        sequences,
        overall: r.overall,
        attributes,
    })
}
