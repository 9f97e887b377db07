//! `amcf.Tracker`: the core tracker behind an OpenCV-like `init` / `update`, parameters as
//! keyword arguments, and the GIL released while it computes.

use amcf::{BBox, MemoryNumerator, Params, Preset, Tracker, Variant};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

use crate::frame::{frame_from_array, is_borrowed, readonly_u8, Color};
use crate::tracker_err;

/// A value of one tracker parameter, as Python passes and reads it.
trait ParamValue: Sized {
    /// Converts a keyword argument; `name` is the parameter, for messages.
    fn from_py(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self>;
    /// The value in `Tracker.params`.
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
}

fn type_error(name: &str, expected: &str, v: &Bound<'_, PyAny>) -> PyErr {
    let ty = v
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    PyTypeError::new_err(format!("parameter {name} must be {expected}, got {ty}"))
}

fn number(name: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    if v.is_instance_of::<PyBool>() {
        return Err(type_error(name, "a number", v));
    }
    v.extract::<f64>()
        .map_err(|_| type_error(name, "a number", v))
}

impl ParamValue for f64 {
    fn from_py(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self> {
        number(name, v)
    }
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.into_any())
    }
}

impl ParamValue for f32 {
    fn from_py(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(number(name, v)? as f32)
    }
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        // The shortest decimal that reads back to this f32 (0.00801, not 0.008009999990463257),
        // so `Tracker(**t.params)` rebuilds the same value.
        let v: f64 = self.to_string().parse().unwrap_or(f64::from(*self));
        Ok(v.into_pyobject(py)?.into_any())
    }
}

impl ParamValue for usize {
    fn from_py(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self> {
        if v.is_instance_of::<PyBool>() {
            return Err(type_error(name, "an int", v));
        }
        let i = v
            .extract::<i64>()
            .map_err(|_| type_error(name, "an int", v))?;
        usize::try_from(i)
            .map_err(|_| PyValueError::new_err(format!("parameter {name} must be >= 0, got {i}")))
    }
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.into_any())
    }
}

impl ParamValue for bool {
    fn from_py(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self> {
        v.extract::<bool>()
            .map_err(|_| type_error(name, "True or False", v))
    }
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.into_pyobject(py)?.to_owned().into_any())
    }
}

impl ParamValue for MemoryNumerator {
    fn from_py(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s: String = v
            .extract()
            .map_err(|_| type_error(name, "\"newest_only\" or \"all_graded\"", v))?;
        match s.as_str() {
            "newest_only" => Ok(MemoryNumerator::NewestOnly),
            "all_graded" => Ok(MemoryNumerator::AllGraded),
            _ => Err(PyValueError::new_err(format!(
                "parameter {name} must be \"newest_only\" or \"all_graded\", got {s:?}"
            ))),
        }
    }
    fn to_py<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = match self {
            MemoryNumerator::NewestOnly => "newest_only",
            MemoryNumerator::AllGraded => "all_graded",
        };
        Ok(PyString::new(py, s).into_any())
    }
}

/// The keyword arguments of `Tracker`: every field of `amcf::Params` (docs/algorithm.md §12.1), by
/// its Rust name. One list, so that setting, reading and the error message cannot drift apart.
macro_rules! params_table {
    ($($field:ident),* $(,)?) => {
        /// Names of all parameters.
        const PARAM_NAMES: &[&str] = &[$(stringify!($field)),*];

        /// Sets parameter `name`; `Ok(false)` if there is no such parameter.
        fn set_param(p: &mut Params, name: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
            match name {
                $(stringify!($field) => p.$field = ParamValue::from_py(name, v)?,)*
                _ => return Ok(false),
            }
            Ok(true)
        }

        /// All parameters as a dict (the keyword arguments that rebuild them).
        fn params_dict<'py>(py: Python<'py>, p: &Params) -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            $(d.set_item(stringify!($field), p.$field.to_py(py)?)?;)*
            Ok(d)
        }
    };
}

params_table!(
    learning_rate_cf,
    weight_lr,
    learning_rate_pwp,
    lambda1,
    lambda2,
    lambda3,
    output_sigma_factor,
    gaussian_var_view,
    gaussian_peak_view,
    gaussian_var_first,
    gaussian_peak_first,
    max_num_view,
    view_threshold,
    hash_percent,
    merge_factor,
    num_scales,
    scale_step,
    scale_sigma_factor,
    learning_rate_scale,
    lambda_scale,
    scale_model_max_area,
    use_channel_weights,
    use_context,
    use_memory,
    memory_numerator,
    report_updated_size,
    keep_centre_in_frame,
    lost_below,
    uncertain_below,
    memory_min_confidence,
    update_min_confidence,
    search_padding,
    motion_smoothing,
    motion_max_step,
    redetect,
    redetect_below,
    reacquire_above,
    redetect_margin,
    redetect_refine,
    redetect_verify,
    confidence_mean_rate,
    redetect_growth,
    redetect_budget,
    redetect_step,
    support_iterations,
    support_penalty,
    support_margin,
);

/// Parameters from a preset, a Table I variant and keyword overrides, validated; `caller`
/// names the function for the message about an unknown keyword.
pub(crate) fn build_params(
    caller: &str,
    preset: &str,
    variant: &str,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Params> {
    let preset: Preset = preset.parse().map_err(tracker_err)?;
    let variant: Variant = variant.parse().map_err(tracker_err)?;
    let mut p = Params::preset(preset).with_variant(variant);
    if let Some(kwargs) = kwargs {
        for (k, v) in kwargs.iter() {
            let name: String = k.extract()?;
            if !set_param(&mut p, &name, &v)? {
                return Err(PyTypeError::new_err(format!(
                    "{caller}() got an unexpected keyword argument {name:?}; the tracker \
                     parameters are: {}",
                    PARAM_NAMES.join(", ")
                )));
            }
        }
    }
    p.validate().map_err(tracker_err)?;
    Ok(p)
}

/// The `color` and `min_confidence` arguments of the tracker classes, checked.
pub(crate) fn frame_options(color: &str, min_confidence: f64) -> PyResult<Color> {
    if !min_confidence.is_finite() {
        return Err(PyValueError::new_err(
            "min_confidence must be a finite number",
        ));
    }
    Color::parse(color)
}

/// The `ok` of an update: not lost, and at least `min_confidence`.
pub(crate) fn is_ok(track: &amcf::Track, min_confidence: f64) -> bool {
    track.state != amcf::TrackState::Lost && f64::from(track.confidence) >= min_confidence
}

/// The four numbers of a box-like object (tuple, list or array of 4 numbers); `what` names it.
pub(crate) fn extract_quad(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 4]> {
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "{what} must be 4 numbers (x, y, w, h), got a str"
        )));
    }
    let items = obj.try_iter().map_err(|_| {
        let ty = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!("{what} must be 4 numbers (x, y, w, h), got {ty}"))
    })?;
    let mut v = Vec::with_capacity(4);
    for item in items {
        let item = item?;
        let x = item.extract::<f64>().map_err(|_| {
            PyTypeError::new_err(format!(
                "{what} must be 4 numbers (x, y, w, h), got an element {}",
                item.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        v.push(x);
        if v.len() > 4 {
            break;
        }
    }
    match v[..] {
        [x, y, w, h] => Ok([x, y, w, h]),
        _ => Err(PyValueError::new_err(format!(
            "{what} must have 4 values (x, y, w, h), got {}{}",
            v.len().min(4),
            if v.len() > 4 { " or more" } else { "" }
        ))),
    }
}

/// The AMCF tracker (augmented-memory correlation filter, Li et al., IROS 2020).
///
/// preset: "uav123" or "uavdt", the reference code's two parameter sets (the command line's
/// default is "uavdt"), or "robust" (AMCF with re-detection after a loss, motion prediction and
/// a larger search area; README "The robust preset"). color: channel order of 3-channel frames, "bgr" (OpenCV) or "rgb"; gray
/// HxW frames need no order. variant: a module combination of the paper's Table I ("full",
/// "baseline", "baseline+cw", "baseline+cc+am", "baseline+cw+cc"). min_confidence: update()
/// also reports ok=False when the confidence is below it (0: only lost frames are not ok). params:
/// any field of `Tracker.params`, e.g. learning_rate_cf=0.01, overriding the preset.
///
/// Boxes are (x, y, w, h) floats in pixels with a 0-based top-left corner, as in OpenCV.
/// init and update release the GIL: one tracker per thread tracks several targets at once.
#[pyclass(module = "amcf", name = "Tracker")]
pub(crate) struct PyTracker {
    tracker: Tracker,
    color: Color,
    min_confidence: f64,
    confidence: Option<f32>,
    state: Option<amcf::TrackState>,
    /// Packed copy of frames that cannot be read in place.
    scratch: Vec<u8>,
}

/// The tracker for one call, or a RuntimeError while another thread's call is using it.
fn borrow<'py>(slf: &Bound<'py, PyTracker>) -> PyResult<PyRefMut<'py, PyTracker>> {
    slf.try_borrow_mut().map_err(|_| {
        PyRuntimeError::new_err(
            "this Tracker is busy in another thread's init() or update(): use one tracker per \
             thread",
        )
    })
}

#[pymethods]
impl PyTracker {
    #[new]
    #[pyo3(signature = (preset = "uav123", color = "bgr", *, variant = "full", min_confidence = 0.0, **params))]
    fn new(
        preset: &str,
        color: &str,
        variant: &str,
        min_confidence: f64,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let color = frame_options(color, min_confidence)?;
        let params = build_params("Tracker", preset, variant, params)?;
        let tracker = Tracker::new(params).map_err(tracker_err)?;
        Ok(PyTracker {
            tracker,
            color,
            min_confidence,
            confidence: None,
            state: None,
            scratch: Vec::new(),
        })
    }

    /// Starts tracking the object in `bbox` = (x, y, w, h) on `frame`; calling it again
    /// restarts. Raises ValueError for a box outside the frame or a frame too small (the
    /// tracker is then left uninitialised).
    fn init(
        slf: &Bound<'_, Self>,
        frame: &Bound<'_, PyAny>,
        bbox: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let py = slf.py();
        let [x, y, w, h] = extract_quad(bbox, "box")?;
        let arr = readonly_u8(frame)?;
        let mut guard = borrow(slf)?;
        let this = &mut *guard;
        this.confidence = None;
        this.state = None;
        let view = frame_from_array(&arr, this.color, &mut this.scratch)?;
        let tracker = &mut this.tracker;
        py.detach(|| tracker.init(&view, BBox::new(x, y, w, h)))
            .map_err(tracker_err)?;
        this.confidence = Some(1.0);
        this.state = Some(amcf::TrackState::Tracking);
        Ok(())
    }

    /// Tracks the object into `frame`: returns (ok, (x, y, w, h)). ok is False when the state
    /// is "lost" or the confidence is below min_confidence. Raises ValueError before init() or when the frame
    /// size differs from init's.
    fn update(
        slf: &Bound<'_, Self>,
        frame: &Bound<'_, PyAny>,
    ) -> PyResult<(bool, (f64, f64, f64, f64))> {
        let py = slf.py();
        let arr = readonly_u8(frame)?;
        let mut guard = borrow(slf)?;
        let this = &mut *guard;
        if !this.tracker.is_initialised() {
            return Err(tracker_err(amcf::Error::NotInitialised));
        }
        let view = frame_from_array(&arr, this.color, &mut this.scratch)?;
        let tracker = &mut this.tracker;
        let track = py.detach(|| tracker.update(&view)).map_err(tracker_err)?;
        this.confidence = Some(track.confidence);
        this.state = Some(track.state);
        let b = track.bbox;
        Ok((
            is_ok(&track, this.min_confidence),
            (b.x, b.y, b.width, b.height),
        ))
    }

    /// Confidence of the last frame in [0, 1] (1.0 right after init, None before it): the peak
    /// of the merged response; correctly tracked frames have a median of about 0.4, frames
    /// without the target about 0.2 (docs/reliability.md).
    #[getter]
    fn confidence(&self) -> Option<f64> {
        self.confidence.map(f64::from)
    }

    /// The tracker's verdict on the last box: "tracking", "uncertain" or "lost" ("tracking"
    /// right after init, None before it); thresholds `lost_below` and `uncertain_below`.
    #[getter]
    fn state(&self) -> Option<&'static str> {
        self.state.map(amcf::TrackState::as_str)
    }

    /// The current box (x, y, w, h): after init the tracker's initial box, then the last
    /// update's; None before init.
    #[getter]
    fn bbox(&self) -> Option<(f64, f64, f64, f64)> {
        self.tracker.bbox().map(|b| (b.x, b.y, b.width, b.height))
    }

    /// All tracker parameters as a dict; `Tracker(**t.params)` builds the same tracker.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, self.tracker.params())
    }

    /// Channel order of 3-channel frames: "bgr" or "rgb".
    #[getter]
    fn color(&self) -> &'static str {
        self.color.name()
    }

    /// update() reports ok=False below this confidence.
    #[getter]
    fn min_confidence(&self) -> f64 {
        self.min_confidence
    }

    /// Whether init() has succeeded.
    #[getter]
    fn initialized(&self) -> bool {
        self.tracker.is_initialised()
    }

    fn __repr__(&self) -> String {
        format!(
            "amcf.Tracker(color={:?}, initialized={})",
            self.color.name(),
            if self.tracker.is_initialised() {
                "True"
            } else {
                "False"
            }
        )
    }
}

/// Whether a frame is read in place (True) or copied (False) by a tracker with this `color`.
#[pyfunction]
#[pyo3(signature = (frame, color = "bgr"))]
pub(crate) fn _frame_is_borrowed(frame: &Bound<'_, PyAny>, color: &str) -> PyResult<bool> {
    let arr = readonly_u8(frame)?;
    is_borrowed(&arr, Color::parse(color)?)
}
