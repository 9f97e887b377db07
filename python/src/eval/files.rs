//! Frames, sequence folders and result files, with 0-based boxes on the Python side.

use std::path::PathBuf;

use amcf_eval::dataset::{load_frame as decode_file, OwnedFrame, Sequence};
use amcf_eval::metrics::BBox;
use amcf_eval::results::{read_results as read_file, write_results as write_file};
use amcf_eval::runner::to_otb;
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;

use super::ope::{sequence_score, PySequenceScore};
use super::protocol;
use crate::eval_err;
use crate::frame::Color;
use crate::tracker::extract_quad;

/// A decoded frame as an HxWx3 (`color` order) or HxW uint8 array, without copying the pixels.
fn frame_array<'py>(py: Python<'py>, f: OwnedFrame, color: Color) -> PyResult<Bound<'py, PyAny>> {
    let (w, h, gray) = (
        f.width(),
        f.height(),
        f.format() == amcf::PixelFormat::Gray8,
    );
    let mut data = f.into_data();
    let shape_err = |e: numpy::ndarray::ShapeError| PyValueError::new_err(e.to_string());
    if gray {
        return Ok(Array2::from_shape_vec((h, w), data)
            .map_err(shape_err)?
            .into_pyarray(py)
            .into_any());
    }
    if color == Color::Bgr {
        data.chunks_exact_mut(3).for_each(|px| px.swap(0, 2));
    }
    Ok(Array3::from_shape_vec((h, w, 3), data)
        .map_err(shape_err)?
        .into_pyarray(py)
        .into_any())
}

/// Decodes a JPEG or PNG file exactly as the `amcf` command line does (libjpeg-turbo's
/// decoder for JPEG): an HxWx3 uint8 array in `color` order ("rgb" or "bgr"), or HxW for gray
/// images.
#[pyfunction]
#[pyo3(signature = (path, color = "rgb"))]
pub(crate) fn load_frame<'py>(
    py: Python<'py>,
    path: PathBuf,
    color: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let color = Color::parse(color)?;
    let f = py.detach(|| decode_file(&path)).map_err(eval_err)?;
    frame_array(py, f, color)
}

/// Boxes of an (N, 4) array-like, 0-based, as 1-based OTB boxes (x + 1, y + 1, w, h).
pub(super) fn boxes_one_based(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<BBox>> {
    let rows = obj.try_iter().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{what} must be a sequence of (x, y, w, h) boxes or an (N, 4) array"
        ))
    })?;
    let mut out = Vec::new();
    for row in rows {
        let [x, y, w, h] = extract_quad(&row?, &format!("each box of {what}"))?;
        out.push(to_otb(amcf::BBox::new(x, y, w, h)));
    }
    Ok(out)
}

/// 1-based OTB boxes as an (N, 4) float64 array of 0-based boxes.
fn boxes_array<'py>(py: Python<'py>, boxes: &[BBox]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = boxes
        .iter()
        .flat_map(|b| [b.x - 1.0, b.y - 1.0, b.w, b.h])
        .collect();
    // `flat` holds exactly 4 values per box.
    Array2::from_shape_vec((boxes.len(), 4), flat)
        .unwrap_or_else(|_| Array2::zeros((0, 4)))
        .into_pyarray(py)
}

/// Reads a result or ground-truth file (`x,y,w,h` lines, 1-based; a 5th confidence column is
/// dropped) as an (N, 4) float64 array of 0-based boxes. NaN marks an absent target.
#[pyfunction]
pub(crate) fn read_results(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let boxes = py.detach(|| read_file(&path)).map_err(eval_err)?;
    Ok(boxes_array(py, &boxes))
}

/// Writes 0-based boxes as a result file of 1-based `x,y,w,h` lines, exactly as
/// `amcf track -o` does (with `confidence`, one value per box, as a 5th column).
#[pyfunction]
#[pyo3(signature = (path, boxes, confidence = None))]
pub(crate) fn write_results(
    py: Python<'_>,
    path: PathBuf,
    boxes: &Bound<'_, PyAny>,
    confidence: Option<Vec<f64>>,
) -> PyResult<()> {
    let boxes = boxes_one_based(boxes, "boxes")?;
    py.detach(|| write_file(&path, &boxes, confidence.as_deref()))
        .map_err(eval_err)
}

/// A sequence folder: `img/` frames (natural order, as the command line lists them) and the
/// optional `groundtruth_rect.txt`.
#[pyclass(module = "amcf", name = "Sequence", frozen)]
pub(crate) struct PySequence {
    seq: Sequence,
}

#[pymethods]
impl PySequence {
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let seq = py.detach(|| Sequence::open(&path)).map_err(eval_err)?;
        Ok(PySequence { seq })
    }

    /// Folder name.
    #[getter]
    fn name(&self) -> &str {
        &self.seq.name
    }

    /// The sequence folder.
    #[getter]
    fn path(&self) -> PathBuf {
        self.seq.dir.clone()
    }

    /// Frame files in tracking order.
    #[getter]
    fn frames(&self) -> Vec<PathBuf> {
        self.seq.frames.clone()
    }

    /// Ground truth as an (N, 4) float64 array of 0-based boxes, or None without a file.
    #[getter]
    fn groundtruth<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.seq.groundtruth.as_ref().map(|g| boxes_array(py, g))
    }

    fn __len__(&self) -> usize {
        self.seq.len()
    }

    /// Frame `index` (negative counts from the end) decoded as `amcf.load_frame` does.
    #[pyo3(signature = (index, color = "rgb"))]
    fn frame<'py>(
        &self,
        py: Python<'py>,
        index: isize,
        color: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let color = Color::parse(color)?;
        let n = self.seq.len() as isize;
        let i = if index < 0 { index + n } else { index };
        if !(0..n).contains(&i) {
            return Err(PyIndexError::new_err(format!(
                "frame index {index} out of range for a sequence of {n} frames"
            )));
        }
        let f = py
            .detach(|| self.seq.load_frame(i as usize))
            .map_err(eval_err)?;
        frame_array(py, f, color)
    }

    /// Scores 0-based `boxes` (one per frame, as Tracker.update returns them; row 0 is the
    /// initial box) against this sequence's ground truth file.
    #[pyo3(signature = (boxes, *, protocol = "otb-matlab"))]
    fn score(
        &self,
        py: Python<'_>,
        boxes: &Bound<'_, PyAny>,
        protocol: &str,
    ) -> PyResult<PySequenceScore> {
        let proto = self::protocol(protocol)?;
        let Some(gt) = &self.seq.groundtruth else {
            return Err(PyValueError::new_err(format!(
                "sequence {} has no groundtruth_rect.txt to score against",
                self.seq.dir.display()
            )));
        };
        let results = boxes_one_based(boxes, "boxes")?;
        sequence_score(py, &self.seq.name, &results, gt, proto)
    }

    fn __repr__(&self) -> String {
        format!(
            "amcf.Sequence({:?}, frames={})",
            self.seq.dir.display().to_string(),
            self.seq.len()
        )
    }
}
