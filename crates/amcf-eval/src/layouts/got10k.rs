//! One split of GOT-10k as its authors ship it: `<split>/list.txt` and `<split>/<seq>/` holding
//! `00000001.jpg...`, `groundtruth.txt`, `absence.label` and `cover.label` (one integer per
//! frame) and `meta_info.ini`.
//!
//! GOT-10k scores only the frames where the target is visible (`cover.label` above 0, or
//! `absence.label` 0 when there is no cover file): the others get all-NaN ground truth, which the
//! got10k protocol leaves out. The test split's `groundtruth.txt` holds only the first box.

use std::path::{Path, PathBuf};

use super::{blank_absent, choose_err, entry, frames_of, has_frames, layout_err, read_flags};
use super::{subdirs, subdirs_where};
use crate::dataset::read_groundtruth;
use crate::evaluate::Entry;
use crate::metrics::Result;
use crate::text::read_text;

/// The splits of a GOT-10k root.
pub const SPLITS: [&str; 3] = ["train", "val", "test"];

fn is_sequence(dir: &Path) -> bool {
    dir.join("groundtruth.txt").is_file()
        && (dir.join("absence.label").is_file()
            || dir.join("cover.label").is_file()
            || dir.join("meta_info.ini").is_file())
        && has_frames(dir)
}

fn is_split(dir: &Path) -> bool {
    !subdirs_where(dir, is_sequence).is_empty()
}

pub(super) fn recognises(path: &Path) -> bool {
    is_split(path) || SPLITS.iter().any(|s| is_split(&path.join(s)))
}

pub(super) fn open(path: &Path) -> Result<Vec<Entry>> {
    if !is_split(path) {
        let choices: Vec<PathBuf> = SPLITS
            .iter()
            .map(|s| path.join(s))
            .filter(|p| is_split(p))
            .collect();
        return match choices.as_slice() {
            [one] => open(one),
            _ => Err(choose_err(path, "GOT-10k splits", &choices)),
        };
    }
    let list = path.join("list.txt");
    let names: Vec<String> = if list.is_file() {
        read_text(&list)?
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(str::to_string)
            .collect()
    } else {
        subdirs(path)?
            .into_iter()
            .filter(|(_, p)| is_sequence(p))
            .map(|(n, _)| n)
            .collect()
    };
    let mut entries = Vec::with_capacity(names.len());
    for name in names {
        let dir = path.join(&name);
        if !is_sequence(&dir) {
            return Err(layout_err(
                &list,
                format!("lists `{name}`, which is not a sequence folder with frames and groundtruth.txt"),
            ));
        }
        let frames = frames_of(&dir, "GOT-10k keeps a sequence's frames in <seq>/")?;
        let anno_path = dir.join("groundtruth.txt");
        let mut annotation = read_groundtruth(&anno_path)?;
        if annotation.len() > 1 {
            let cover = dir.join("cover.label");
            let absence = dir.join("absence.label");
            if cover.is_file() {
                blank_absent(&mut annotation, &read_flags(&cover)?, &cover, |c| c == 0)?;
            } else if absence.is_file() {
                blank_absent(&mut annotation, &read_flags(&absence)?, &absence, |a| {
                    a != 0
                })?;
            }
        }
        entries.push(entry(&name, &dir, frames, annotation, &anno_path)?);
    }
    Ok(entries)
}
