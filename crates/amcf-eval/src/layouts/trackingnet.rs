//! One split of TrackingNet as its authors ship it (`TRAIN_0` ... `TRAIN_11`, `TEST`):
//! `frames/<seq>/0.jpg, 1.jpg, ...` and `anno/<seq>.txt`. The test split's annotation holds only
//! the first box (its results go to the evaluation server).

use std::path::{Path, PathBuf};

use super::{choose_err, entry, frames_of, subdirs_where, txt_files};
use crate::dataset::read_groundtruth;
use crate::evaluate::Entry;
use crate::metrics::Result;

fn is_split(dir: &Path) -> bool {
    dir.join("frames").is_dir() && dir.join("anno").is_dir()
}

fn splits(root: &Path) -> Vec<PathBuf> {
    subdirs_where(root, is_split)
        .into_iter()
        .filter(|(n, _)| n == "TEST" || n.starts_with("TRAIN"))
        .map(|(_, p)| p)
        .collect()
}

pub(super) fn recognises(path: &Path) -> bool {
    is_split(path) || !splits(path).is_empty()
}

pub(super) fn open(path: &Path) -> Result<Vec<Entry>> {
    if !is_split(path) {
        let choices = splits(path);
        return match choices.as_slice() {
            [one] => open(one),
            _ => Err(choose_err(path, "TrackingNet splits", &choices)),
        };
    }
    let anno = path.join("anno");
    let files = txt_files(&anno, ".txt", "<seq>.txt annotation")?;
    let mut entries = Vec::with_capacity(files.len());
    for (name, anno_path) in files {
        let dir = path.join("frames").join(&name);
        let frames = frames_of(
            &dir,
            "TrackingNet keeps a sequence's frames in frames/<seq>/",
        )?;
        let annotation = read_groundtruth(&anno_path)?;
        entries.push(entry(&name, &dir, frames, annotation, &anno_path)?);
    }
    Ok(entries)
}
