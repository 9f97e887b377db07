//! `amcf._amcf`, the compiled part of the Python package `amcf`: the tracker over numpy frames
//! (without a copy where possible, GIL released while tracking) and the evaluation code of the
//! command line. `python/amcf/__init__.py` re-exports it and adds the OpenCV-style wrapper.

mod eval;
mod frame;
mod multi;
mod tracker;

use amcf_eval::EvalError;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;

/// A tracker error as a Python exception: every `amcf::Error` is bad input (frame, box,
/// parameter, or update before init), so a ValueError with the core's message.
pub(crate) fn tracker_err(e: amcf::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An evaluation error as a Python exception: missing files and folders are
/// FileNotFoundError, other I/O failures OSError, malformed data ValueError.
pub(crate) fn eval_err(e: EvalError) -> PyErr {
    let msg = e.to_string();
    match &e {
        EvalError::Io { source, .. } => match source.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(msg),
            std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(msg),
            _ => PyOSError::new_err(msg),
        },
        EvalError::MissingFile { .. } | EvalError::MissingFolder { .. } => {
            PyFileNotFoundError::new_err(msg)
        }
        _ => PyValueError::new_err(msg),
    }
}

/// AMCF visual tracker (compiled core). Use the `amcf` package, which re-exports everything.
#[pymodule(name = "_amcf")]
mod module {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::eval::{
        dataset_frames, dataset_sequences, evaluate, load_frame, read_results, score, score_all,
        score_sequence, stored_run, track_run, write_results, PyLongTermScore,
        PyLongTermSequenceScore, PyScore, PySequence, PySequenceScore,
    };
    #[pymodule_export]
    use crate::multi::{PyMultiTracker, PyTargetTrack};
    #[pymodule_export]
    use crate::tracker::{_frame_is_borrowed, PyTracker};

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
