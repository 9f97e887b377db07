//! The per-attribute figures of a score: the UAV123 attribute files and their subsets.

use std::path::{Path, PathBuf};

use amcf_eval::attributes::{find_attribute_dir, AttributeTable, ATTRIBUTE_DIR};
use amcf_eval::evaluate::AttributeRows;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};

use super::warn;
use crate::eval_err;

/// One attribute of a score's `attributes`: its subset and the tracker's figures on it.
#[derive(Debug, Clone)]
pub(super) struct AttributeEntry {
    code: &'static str,
    name: &'static str,
    sequences: Vec<String>,
    ranked_by_toolkit: bool,
    /// Named figures, `None` when the tracker has none of the subset's sequences.
    figures: Option<Vec<(&'static str, f64)>>,
}

/// The attribute entries of the first (only) tracker of `rows`.
pub(super) fn attribute_entries<S>(
    rows: &AttributeRows<S>,
    figures: impl Fn(&S) -> Vec<(&'static str, f64)>,
) -> Vec<AttributeEntry> {
    rows.rows
        .iter()
        .map(|(subset, scores)| AttributeEntry {
            code: subset.code,
            name: subset.name,
            sequences: subset.sequences.clone(),
            ranked_by_toolkit: subset.ranked_by_toolkit(),
            figures: scores.first().and_then(Option::as_ref).map(&figures),
        })
        .collect()
}

/// `{code: {"name", "sequences", "ranked_by_toolkit", figures...}}`, figures None where the
/// tracker has none of the sequences; None without attributes.
pub(super) fn attributes_dict<'py>(
    py: Python<'py>,
    entries: Option<&[AttributeEntry]>,
    labels: &[&str],
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(entries) = entries else {
        return Ok(None);
    };
    let out = PyDict::new(py);
    for e in entries {
        let d = PyDict::new(py);
        d.set_item("name", e.name)?;
        d.set_item("sequences", e.sequences.clone())?;
        d.set_item("ranked_by_toolkit", e.ranked_by_toolkit)?;
        for label in labels {
            let v = e
                .figures
                .as_ref()
                .and_then(|f| f.iter().find(|(l, _)| l == label).map(|(_, v)| *v));
            d.set_item(*label, v)?;
        }
        out.set_item(e.code, d)?;
    }
    Ok(Some(out))
}

/// The `attributes` argument: None or False (no attributes), True (the benchmark's anno/att,
/// or one beside the annotations) or a folder.
pub(super) fn attributes_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Option<PathBuf>>> {
    match obj {
        None => Ok(None),
        Some(o) if o.is_none() => Ok(None),
        Some(o) if o.is_instance_of::<PyBool>() => Ok(o.extract::<bool>()?.then_some(None)),
        Some(o) => o.extract::<PathBuf>().map(|p| Some(Some(p))).map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "attributes must be True, False, None or the path of a folder of attribute files",
            )
        }),
    }
}

/// Reads the attribute files of `names`, warning once about sequences without one.
pub(super) fn attribute_table(
    py: Python<'_>,
    arg: &Option<Option<PathBuf>>,
    annotations: &Path,
    names: &[String],
) -> PyResult<Option<AttributeTable>> {
    let Some(dir) = arg else { return Ok(None) };
    let dir = match dir {
        Some(d) => d.clone(),
        None => find_attribute_dir(annotations).ok_or_else(|| {
            eval_err(amcf_eval::EvalError::MissingFolder {
                path: annotations.join(ATTRIBUTE_DIR),
                what: "no UAV123 attribute folder (anno/att) in or beside the annotations: \
                       give it with attributes=DIR",
            })
        })?,
    };
    let table = py
        .detach(|| AttributeTable::read(&dir, names))
        .map_err(eval_err)?;
    if !table.without_file.is_empty() {
        warn(
            py,
            &format!(
                "{} of {} sequences have no attribute file in {} and are in no attribute \
                 subset: {}",
                table.without_file.len(),
                names.len(),
                dir.display(),
                table.without_file.join(", ")
            ),
        )?;
    }
    Ok(Some(table))
}
