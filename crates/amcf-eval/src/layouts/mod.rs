//! Benchmarks in the layouts their authors ship, recognised by their files and read into the
//! annotated sequences an evaluation tracks and scores ([`crate::evaluate::Entry`]).
//!
//! | layout | recognised by | frames |
//! |---|---|---|
//! | UAV123, UAV20L, UAV123@10fps | `data_seq/` + `anno/<VERSION>/<seq>.txt` | ranges of `data_seq/<folder>/` from the kit's `configSeqs.m` |
//! | UAVDT | `UAV-benchmark-S/` + `anno/<seq>_gt.txt` | `UAV-benchmark-S/<seq>/img*.jpg` |
//! | GOT-10k | sequence folders holding `groundtruth.txt` and `absence.label` / `cover.label` | `<seq>/00000001.jpg` |
//! | LaSOT | `<class>/<class>-N/` (or `<class>-N/`) holding `img/`, `groundtruth.txt`, `full_occlusion.txt` | `img/00000001.jpg` |
//! | VOT | sequence folders holding `groundtruth.txt` and `sequence` or `color/` (or frames) | `color/00000001.jpg` |
//! | TrackingNet | `frames/` + `anno/<seq>.txt` | `frames/<seq>/0.jpg` |
//!
//! Frames without the target become all-NaN ground truth, which each protocol treats as it says
//! (docs/datasets.md): under the MATLAB protocol a failure counted in the curves' denominator (LaSOT's
//! rule for fully occluded and out-of-view frames), under the got10k protocol left out (GOT-10k's
//! rule for frames whose `cover.label` is 0). A split whose ground truth is withheld (GOT-10k and
//! TrackingNet test) holds only the first box: it is tracked and written, not scored.
//!
//! A folder holding several versions or splits (UAV123's `anno/UAV123` and `anno/UAV20L`,
//! GOT-10k's `train/ val/ test/`) is an error that names the paths to choose from.

pub mod got10k;
pub mod lasot;
pub mod trackingnet;
pub mod uav123;
pub mod uavdt;
pub mod vot;

use std::path::{Path, PathBuf};

pub(crate) use crate::dataset::subdirs;
use crate::dataset::{list_frames, natural_cmp, LengthRule, Sequence};
use crate::evaluate::{Entry, Scoring};
use crate::metrics::{BBox, EvalError, Protocol, Result};
use crate::text::io_err;

/// A benchmark layout other than amcf's own (sequence folders with `img/` and
/// `groundtruth_rect.txt`, or a root with `sequences/` and `anno/`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Layout {
    /// UAV123 (30 fps), UAV20L or UAV123@10fps as downloaded: `data_seq/` and `anno/<VERSION>/`.
    Uav123,
    /// UAVDT's single-object benchmark: `UAV-benchmark-S/` and `anno/<seq>_gt.txt`.
    Uavdt,
    /// One split of GOT-10k.
    Got10k,
    /// LaSOT.
    Lasot,
    /// A VOT short-term dataset.
    Vot,
    /// One split (chunk) of TrackingNet.
    TrackingNet,
}

impl Layout {
    /// All layouts, in the order [`detect`] tries them.
    pub const ALL: [Layout; 6] = [
        Layout::Uav123,
        Layout::Uavdt,
        Layout::TrackingNet,
        Layout::Lasot,
        Layout::Got10k,
        Layout::Vot,
    ];

    /// The layout's name in reports and messages.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Uav123 => "uav123",
            Layout::Uavdt => "uavdt",
            Layout::Got10k => "got10k",
            Layout::Lasot => "lasot",
            Layout::Vot => "vot",
            Layout::TrackingNet => "trackingnet",
        }
    }

    /// The scoring rules of the benchmark's toolkit, used when none is asked for: GOT-10k's
    /// leaves hidden frames out, LaSOT's fails them, the others follow the MATLAB toolkits.
    pub fn scoring(self) -> Scoring {
        Scoring::Ope(match self {
            Layout::Got10k => Protocol::Got10k,
            Layout::Lasot => Protocol::Lasot,
            _ => Protocol::OtbMatlab,
        })
    }

    /// How the benchmark's kit divides its curves.
    pub fn length_rule(self) -> LengthRule {
        match self {
            Layout::Uavdt => LengthRule::ResultLen,
            _ => LengthRule::AnnotationRows,
        }
    }

    fn recognises(self, path: &Path) -> bool {
        match self {
            Layout::Uav123 => uav123::recognises(path),
            Layout::Uavdt => uavdt::recognises(path),
            Layout::Got10k => got10k::recognises(path),
            Layout::Lasot => lasot::recognises(path),
            Layout::Vot => vot::recognises(path),
            Layout::TrackingNet => trackingnet::recognises(path),
        }
    }

    /// Reads the annotated sequences of a folder in this layout.
    pub fn open(self, path: &Path) -> Result<Vec<Entry>> {
        match self {
            Layout::Uav123 => uav123::open(path),
            Layout::Uavdt => uavdt::open(path),
            Layout::Got10k => got10k::open(path),
            Layout::Lasot => lasot::open(path),
            Layout::Vot => vot::open(path),
            Layout::TrackingNet => trackingnet::open(path),
        }
    }
}

/// The layout a folder is in, if it is one of [`Layout::ALL`].
pub fn detect(path: &Path) -> Option<Layout> {
    if !path.is_dir() {
        return None;
    }
    Layout::ALL.into_iter().find(|l| l.recognises(path))
}

/// Sub-directories of `dir` for which `keep` holds; an unreadable `dir` gives none.
pub(crate) fn subdirs_where(dir: &Path, keep: impl Fn(&Path) -> bool) -> Vec<(String, PathBuf)> {
    subdirs(dir)
        .unwrap_or_default()
        .into_iter()
        .filter(|(_, p)| keep(p))
        .collect()
}

/// The `.txt` files of `dir` whose names end in `suffix` (`.txt`, `_gt.txt`), by the rest of
/// their name, natural-sorted; none is an error naming `what`.
pub(crate) fn txt_files(dir: &Path, suffix: &str, what: &str) -> Result<Vec<(String, PathBuf)>> {
    let mut files = Vec::new();
    for e in std::fs::read_dir(dir).map_err(io_err(dir))? {
        let p = e.map_err(io_err(dir))?.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if let Some(stem) = name.strip_suffix(suffix).filter(|s| !s.is_empty()) {
            if p.is_file() {
                files.push((stem.to_string(), p.clone()));
            }
        }
    }
    if files.is_empty() {
        return Err(layout_err(dir, format!("holds no {what}")));
    }
    files.sort_by(|a, b| natural_cmp(&a.0, &b.0));
    Ok(files)
}

/// Whether `dir` directly holds at least one `.jpg`, `.jpeg` or `.png` file.
pub(crate) fn has_frames(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .map(|mut it| {
            it.any(|e| {
                e.map(|e| {
                    let p = e.path();
                    p.is_file()
                        && p.extension()
                            .and_then(|x| x.to_str())
                            .map(|x| {
                                let x = x.to_ascii_lowercase();
                                x == "jpg" || x == "jpeg" || x == "png"
                            })
                            .unwrap_or(false)
                })
                .unwrap_or(false)
            })
        })
        .unwrap_or(false)
}

/// The error of a folder that is laid out wrongly, or holds several benchmarks to choose from.
pub(crate) fn layout_err(path: &Path, reason: impl Into<String>) -> EvalError {
    EvalError::Layout {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// An error for a folder holding several versions or splits: names the paths to give instead.
pub(crate) fn choose_err(path: &Path, what: &str, choices: &[PathBuf]) -> EvalError {
    let list: Vec<String> = choices.iter().map(|p| p.display().to_string()).collect();
    layout_err(
        path,
        format!(
            "holds several {what}; give one of them: {}",
            list.join(", ")
        ),
    )
}

/// Reads a label file of one integer per frame (GOT-10k's `absence.label`, `cover.label`) or of
/// one line of comma-separated integers (LaSOT's `full_occlusion.txt`, `out_of_view.txt`).
pub(crate) fn read_flags(path: &Path) -> Result<Vec<i64>> {
    let text = crate::text::read_text(path)?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        for token in line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
        {
            // Some files write the flags as floats (`1.0`).
            let v: f64 = token.parse().map_err(|_| EvalError::Parse {
                path: path.to_path_buf(),
                line: i + 1,
                reason: format!("`{token}` is not a frame label (an integer)"),
            })?;
            if v.fract() != 0.0 || !v.is_finite() {
                return Err(EvalError::Parse {
                    path: path.to_path_buf(),
                    line: i + 1,
                    reason: format!("`{token}` is not a frame label (an integer)"),
                });
            }
            out.push(v as i64);
        }
    }
    Ok(out)
}

/// Makes the ground truth of the frames where `absent` holds all-NaN; `labels` must have one value
/// per frame.
pub(crate) fn blank_absent(
    annotation: &mut [BBox],
    labels: &[i64],
    path: &Path,
    absent: impl Fn(i64) -> bool,
) -> Result<()> {
    if labels.len() != annotation.len() {
        return Err(layout_err(
            path,
            format!(
                "holds {} frame labels for {} annotated frames",
                labels.len(),
                annotation.len()
            ),
        ));
    }
    for (b, &l) in annotation.iter_mut().zip(labels) {
        if absent(l) {
            *b = BBox::NAN;
        }
    }
    Ok(())
}

/// An entry from a sequence's frames and ground truth. The ground truth holds one box per frame,
/// or only the first (a split whose ground truth is withheld); anything else is an error naming
/// the annotation file.
pub(crate) fn entry(
    name: &str,
    dir: &Path,
    frames: Vec<PathBuf>,
    annotation: Vec<BBox>,
    anno_path: &Path,
) -> Result<Entry> {
    if annotation.len() != frames.len() && annotation.len() != 1 {
        return Err(layout_err(
            anno_path,
            format!(
                "holds {} boxes but sequence `{name}` has {} frames: give one box per frame, or \
                 only the first",
                annotation.len(),
                frames.len()
            ),
        ));
    }
    Ok(Entry {
        name: name.to_string(),
        sequence: Some(Sequence {
            name: name.to_string(),
            dir: dir.to_path_buf(),
            frames,
            groundtruth: Some(annotation.clone()),
        }),
        annotation,
    })
}

/// The frames of `dir` in natural order (see [`list_frames`]); `what` says where the layout keeps
/// them, for the error of a missing folder.
pub(crate) fn frames_of(dir: &Path, what: &'static str) -> Result<Vec<PathBuf>> {
    if !dir.is_dir() {
        return Err(EvalError::MissingFolder {
            path: dir.to_path_buf(),
            what,
        });
    }
    list_frames(dir)
}
