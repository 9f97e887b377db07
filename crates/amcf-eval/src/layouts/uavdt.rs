//! UAVDT's single-object benchmark as its authors ship it: frames in
//! `UAV-benchmark-S/<seq>/img000001.jpg`, ground truth in `anno/<seq>_gt.txt` (beside
//! `UAV-benchmark-S/`, or in `UAV-benchmark-SOT_v1.0/anno/`). Its kit divides the curves by the
//! result's length ([`crate::dataset::LengthRule::ResultLen`]).

use std::path::{Path, PathBuf};

use super::{entry, frames_of, layout_err, txt_files};
use crate::dataset::read_groundtruth;
use crate::evaluate::Entry;
use crate::metrics::Result;

/// The frames folder.
pub const FRAMES_DIR: &str = "UAV-benchmark-S";

pub(super) fn recognises(path: &Path) -> bool {
    path.join(FRAMES_DIR).is_dir() && anno_dir(path).is_some()
}

/// `anno/` beside the frames, or `<child>/anno/` (the SOT annotation download).
fn anno_dir(root: &Path) -> Option<PathBuf> {
    let own = root.join("anno");
    if own.is_dir() {
        return Some(own);
    }
    let mut children: Vec<PathBuf> = std::fs::read_dir(root)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path().join("anno")))
        .filter(|p| p.is_dir())
        .collect();
    children.sort();
    children.into_iter().next()
}

pub(super) fn open(root: &Path) -> Result<Vec<Entry>> {
    let Some(anno) = anno_dir(root) else {
        return Err(layout_err(root, "no anno/ folder with <seq>_gt.txt files"));
    };
    let files = txt_files(&anno, "_gt.txt", "<seq>_gt.txt annotation")?;
    let frames_root = root.join(FRAMES_DIR);
    let mut entries = Vec::new();
    for (name, anno_path) in files {
        let dir = frames_root.join(&name);
        let frames = frames_of(
            &dir,
            "UAVDT keeps a sequence's frames in UAV-benchmark-S/<seq>/",
        )?;
        let annotation = read_groundtruth(&anno_path)?;
        entries.push(entry(&name, &dir, frames, annotation, &anno_path)?);
    }
    Ok(entries)
}
