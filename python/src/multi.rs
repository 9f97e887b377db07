//! `amcf.MultiTracker`: several targets in one video, each with its own tracker, updated in
//! parallel with the GIL released; the frame is read (or converted) once for all of them.

use amcf::{BBox, MultiTracker, TargetId};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::frame::{frame_from_array, readonly_u8, Color};
use crate::tracker::{build_params, extract_quad, frame_options, is_ok};
use crate::tracker_err;

/// One target's result of a frame: id, ok, bbox (x, y, w, h), confidence and state. It unpacks
/// as `id, ok, bbox = t` like the tuple of `Tracker.update` with the id in front.
#[pyclass(module = "amcf", name = "TargetTrack", frozen)]
pub(crate) struct PyTargetTrack {
    /// The target's identifier (the value `MultiTracker.add` returned).
    #[pyo3(get)]
    id: u64,
    /// False when the state is "lost" or the confidence is below min_confidence.
    #[pyo3(get)]
    ok: bool,
    /// The box (x, y, w, h), 0-based top-left corner.
    #[pyo3(get)]
    bbox: (f64, f64, f64, f64),
    /// Confidence in [0, 1].
    #[pyo3(get)]
    confidence: f64,
    /// "tracking", "uncertain" or "lost".
    #[pyo3(get)]
    state: &'static str,
}

#[pymethods]
impl PyTargetTrack {
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let t = (self.id, self.ok, self.bbox).into_pyobject(py)?;
        Ok(t.into_any().try_iter()?.into_any())
    }

    fn __repr__(&self) -> String {
        let (x, y, w, h) = self.bbox;
        format!(
            "amcf.TargetTrack(id={}, ok={}, bbox=({x}, {y}, {w}, {h}), confidence={}, state={:?})",
            self.id,
            if self.ok { "True" } else { "False" },
            self.confidence,
            self.state
        )
    }
}

/// Several targets in one video, each followed by its own AMCF tracker.
///
/// preset, color, variant, min_confidence and params are those of `Tracker` and apply to every
/// target. threads: 0 uses one thread per core, 1 tracks in the calling thread, n > 1 a pool
/// of n threads. The boxes do not depend on it: each target's are those of a `Tracker` of its own.
///
/// add(frame, bbox) returns a new target's id (ids count up from 1 and are never reused);
/// update(frame) returns one TargetTrack per target, in the order they were added.
#[pyclass(module = "amcf", name = "MultiTracker")]
pub(crate) struct PyMultiTracker {
    multi: MultiTracker,
    color: Color,
    min_confidence: f64,
    /// Packed copy of frames that cannot be read in place.
    scratch: Vec<u8>,
    /// The last update's tracks (reused from frame to frame).
    tracks: Vec<amcf::TargetTrack>,
}

/// The tracker for one call, or a RuntimeError while another thread's call is using it.
fn borrow<'py>(slf: &Bound<'py, PyMultiTracker>) -> PyResult<PyRefMut<'py, PyMultiTracker>> {
    slf.try_borrow_mut().map_err(|_| {
        PyRuntimeError::new_err(
            "this MultiTracker is busy in another thread's call: use it from one thread",
        )
    })
}

/// `f(multi, frame, box)` with the GIL released, on the frame and box as Python passes them.
fn with_frame_and_box<T: Send>(
    slf: &Bound<'_, PyMultiTracker>,
    frame: &Bound<'_, PyAny>,
    bbox: &Bound<'_, PyAny>,
    f: impl FnOnce(&mut MultiTracker, &amcf::Frame, BBox) -> amcf::Result<T> + Send,
) -> PyResult<T> {
    let py = slf.py();
    let [x, y, w, h] = extract_quad(bbox, "box")?;
    let arr = readonly_u8(frame)?;
    let mut guard = borrow(slf)?;
    let this = &mut *guard;
    let view = frame_from_array(&arr, this.color, &mut this.scratch)?;
    let multi = &mut this.multi;
    py.detach(|| f(multi, &view, BBox::new(x, y, w, h)))
        .map_err(tracker_err)
}

#[pymethods]
impl PyMultiTracker {
    #[new]
    #[pyo3(signature = (preset = "uav123", color = "bgr", *, threads = 0, variant = "full", min_confidence = 0.0, **params))]
    fn new(
        preset: &str,
        color: &str,
        threads: usize,
        variant: &str,
        min_confidence: f64,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let color = frame_options(color, min_confidence)?;
        let params = build_params("MultiTracker", preset, variant, params)?;
        let multi = MultiTracker::new(params)
            .and_then(|m| m.with_threads(threads))
            .map_err(tracker_err)?;
        Ok(PyMultiTracker {
            multi,
            color,
            min_confidence,
            scratch: Vec::new(),
            tracks: Vec::new(),
        })
    }

    /// Adds a target with `bbox` = (x, y, w, h) on `frame` and returns its id. Every target is
    /// added on frames of one size. Raises ValueError for a box outside the frame.
    fn add(
        slf: &Bound<'_, Self>,
        frame: &Bound<'_, PyAny>,
        bbox: &Bound<'_, PyAny>,
    ) -> PyResult<u64> {
        with_frame_and_box(slf, frame, bbox, |multi, view, b| multi.add(view, b)).map(|id| id.0)
    }

    /// Starts target `id` again from `bbox` on `frame` (a correction). Raises ValueError for an
    /// unknown id.
    fn reinit(
        slf: &Bound<'_, Self>,
        id: u64,
        frame: &Bound<'_, PyAny>,
        bbox: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        with_frame_and_box(slf, frame, bbox, |multi, view, b| {
            multi.reinit(TargetId(id), view, b)
        })
    }

    /// Removes target `id`; whether it was there.
    fn remove(slf: &Bound<'_, Self>, id: u64) -> PyResult<bool> {
        Ok(borrow(slf)?.multi.remove(TargetId(id)))
    }

    /// Tracks every target into `frame`: a list of TargetTrack, in the order the targets were
    /// added. Raises ValueError when the frame size differs from the targets' (no target moves).
    fn update(slf: &Bound<'_, Self>, frame: &Bound<'_, PyAny>) -> PyResult<Vec<PyTargetTrack>> {
        let py = slf.py();
        let arr = readonly_u8(frame)?;
        let mut guard = borrow(slf)?;
        let this = &mut *guard;
        let view = frame_from_array(&arr, this.color, &mut this.scratch)?;
        let (multi, tracks) = (&mut this.multi, &mut this.tracks);
        py.detach(|| multi.update_into(&view, tracks))
            .map_err(tracker_err)?;
        Ok(this
            .tracks
            .iter()
            .map(|t| {
                let b = t.track.bbox;
                PyTargetTrack {
                    id: t.id.0,
                    ok: is_ok(&t.track, this.min_confidence),
                    bbox: (b.x, b.y, b.width, b.height),
                    confidence: f64::from(t.track.confidence),
                    state: t.track.state.as_str(),
                }
            })
            .collect())
    }

    /// The targets' ids, in the order they were added.
    #[getter]
    fn ids(&self) -> Vec<u64> {
        self.multi.ids().map(|id| id.0).collect()
    }

    /// Target `id`'s current box (x, y, w, h), or None for an unknown id.
    fn bbox(&self, id: u64) -> Option<(f64, f64, f64, f64)> {
        let b = self.multi.tracker(TargetId(id))?.bbox()?;
        Some((b.x, b.y, b.width, b.height))
    }

    /// Channel order of 3-channel frames: "bgr" or "rgb".
    #[getter]
    fn color(&self) -> &'static str {
        self.color.name()
    }

    fn __len__(&self) -> usize {
        self.multi.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "amcf.MultiTracker(color={:?}, targets={})",
            self.color.name(),
            self.multi.len()
        )
    }
}
