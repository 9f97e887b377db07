//! LaSOT as its authors ship it: `<class>/<class>-N/` (the full download) or `<class>-N/` (the
//! test-set download) holding `img/00000001.jpg...`, `groundtruth.txt`, and the frame flags
//! `full_occlusion.txt` and `out_of_view.txt` (one line of comma-separated 0/1). With a
//! `testing_set.txt` in the root, only the sequences it lists are read (protocol II).
//!
//! LaSOT's toolkit counts a frame whose target is fully occluded or out of view as a failure of
//! every tracker, in the denominator of the curves: those frames get all-NaN ground truth, which
//! the MATLAB protocol scores that way.

use std::path::{Path, PathBuf};

use super::{blank_absent, entry, frames_of, layout_err, read_flags, subdirs_where};
use crate::dataset::{natural_cmp, read_groundtruth};
use crate::evaluate::Entry;
use crate::metrics::Result;
use crate::text::read_text;

/// The list of the test sequences of protocol II.
pub const TESTING_SET: &str = "testing_set.txt";

fn is_sequence(dir: &Path) -> bool {
    dir.join("img").is_dir()
        && dir.join("groundtruth.txt").is_file()
        && dir.join("full_occlusion.txt").is_file()
}

/// The sequence folders one or two levels below `root`, by name.
fn sequences(root: &Path) -> Vec<(String, PathBuf)> {
    let mut out = subdirs_where(root, is_sequence);
    for (_, class) in subdirs_where(root, |p| !is_sequence(p)) {
        out.extend(subdirs_where(&class, is_sequence));
    }
    out.sort_by(|a, b| natural_cmp(&a.0, &b.0));
    out
}

pub(super) fn recognises(path: &Path) -> bool {
    is_sequence(path) || !sequences(path).is_empty()
}

pub(super) fn open(path: &Path) -> Result<Vec<Entry>> {
    let mut found = if is_sequence(path) {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        vec![(name, path.to_path_buf())]
    } else {
        sequences(path)
    };
    let list = path.join(TESTING_SET);
    if list.is_file() {
        let wanted: Vec<String> = read_text(&list)?
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(str::to_string)
            .collect();
        if let Some(missing) = wanted.iter().find(|w| !found.iter().any(|(n, _)| n == *w)) {
            return Err(layout_err(
                &list,
                format!("lists `{missing}`, which is not a sequence folder under the root"),
            ));
        }
        found.retain(|(n, _)| wanted.contains(n));
    }
    let mut entries = Vec::with_capacity(found.len());
    for (name, dir) in found {
        let frames = frames_of(&dir.join("img"), "LaSOT keeps a sequence's frames in img/")?;
        let anno_path = dir.join("groundtruth.txt");
        let mut annotation = read_groundtruth(&anno_path)?;
        for flags in ["full_occlusion.txt", "out_of_view.txt"] {
            let p = dir.join(flags);
            if p.is_file() {
                blank_absent(&mut annotation, &read_flags(&p)?, &p, |f| f != 0)?;
            }
        }
        entries.push(entry(&name, &dir, frames, annotation, &anno_path)?);
    }
    Ok(entries)
}
