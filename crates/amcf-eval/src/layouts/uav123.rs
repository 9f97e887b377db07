//! UAV123 as its authors ship it: frames in `data_seq/UAV123/<folder>/000001.jpg`, ground truth
//! in `anno/UAV123/<seq>.txt`; UAV20L (`anno/UAV20L/`) uses the same frame folders, and
//! UAV123@10fps has `data_seq/UAV123_10fps/` and `anno/UAV123_10fps/`.
//!
//! Many sequences are a range of one folder (`car1_1`, `car1_2`, `car1_3` of `car1/`). The ranges
//! come from the evaluation kit's `configSeqs.m` (`struct('name','car1_1','path','...\car1\',
//! 'startFrame',1,'endFrame',751,...)`) or the got10k toolkit's `uav123.json`, either placed in
//! the root; a sequence without a range must have a folder of its own with one frame per
//! annotation row.
//!
//! The root is the folder holding `data_seq/` and `anno/`; when `anno/` holds several versions,
//! give `<root>/anno/<VERSION>` to choose one.

use std::path::{Path, PathBuf};

use super::{choose_err, entry, frames_of, layout_err, txt_files};
use crate::dataset::read_groundtruth;
use crate::evaluate::Entry;
use crate::metrics::{EvalError, Result};
use crate::text::read_text;

/// The versions of the benchmark, by their `anno/` folder.
pub const VERSIONS: [&str; 3] = ["UAV123", "UAV20L", "UAV123_10fps"];

/// The frames of one sequence: `start ..= end` (1-based frame numbers) of a folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Range {
    /// Sequence name.
    pub name: String,
    /// The frame folder's name under `data_seq/<VERSION>/`.
    pub folder: String,
    /// First frame number.
    pub start: u64,
    /// Last frame number (inclusive).
    pub end: u64,
}

impl Range {
    /// Number of frames.
    pub fn len(&self) -> usize {
        (self.end + 1).saturating_sub(self.start) as usize
    }

    /// Whether the range holds no frame.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

pub(super) fn recognises(path: &Path) -> bool {
    let versions = |anno: &Path| VERSIONS.iter().any(|v| anno.join(v).is_dir());
    if path.join("data_seq").is_dir() && versions(&path.join("anno")) {
        return true;
    }
    version_folder(path).is_some()
}

/// `<root>/anno/<VERSION>` given directly: `(root, version)`.
fn version_folder(path: &Path) -> Option<(PathBuf, String)> {
    let name = path.file_name()?.to_str()?;
    let version = VERSIONS.iter().find(|v| **v == name)?;
    let anno = path.parent()?;
    if anno.file_name()? != "anno" {
        return None;
    }
    let root = anno.parent()?;
    root.join("data_seq")
        .is_dir()
        .then(|| (root.to_path_buf(), version.to_string()))
}

pub(super) fn open(path: &Path) -> Result<Vec<Entry>> {
    let (root, version) = match version_folder(path) {
        Some(rv) => rv,
        None => {
            let present: Vec<&str> = VERSIONS
                .iter()
                .copied()
                .filter(|v| path.join("anno").join(v).is_dir())
                .collect();
            match present.as_slice() {
                [one] => (path.to_path_buf(), one.to_string()),
                _ => {
                    let choices: Vec<PathBuf> =
                        present.iter().map(|v| path.join("anno").join(v)).collect();
                    return Err(choose_err(path, "UAV123 versions", &choices));
                }
            }
        }
    };
    let frames_root = {
        let own = root.join("data_seq").join(&version);
        if own.is_dir() {
            own
        } else {
            root.join("data_seq").join("UAV123")
        }
    };
    let table = read_table(&root)?;
    let anno_dir = root.join("anno").join(&version);
    let files = txt_files(&anno_dir, ".txt", "<seq>.txt annotation")?;
    let mut entries = Vec::with_capacity(files.len());
    for (name, anno_path) in files {
        let annotation = read_groundtruth(&anno_path)?;
        let ranges: Vec<&Range> = table.iter().filter(|r| r.name == name).collect();
        let frames = match ranges.iter().find(|r| r.len() == annotation.len()) {
            Some(r) => range_frames(&frames_root, r)?,
            None if frames_root.join(&name).is_dir() => frames_of(
                &frames_root.join(&name),
                "the sequence's frame folder under data_seq/",
            )?,
            None => {
                let why = if ranges.is_empty() {
                    "has no frame folder of its own and no range in a configSeqs.m or \
                     uav123.json in the root: put the evaluation kit's configSeqs.m there"
                        .to_string()
                } else {
                    format!(
                        "has {} annotated frames but its range in the table holds {}",
                        annotation.len(),
                        ranges[0].len()
                    )
                };
                return Err(layout_err(&anno_path, format!("sequence `{name}` {why}")));
            }
        };
        entries.push(entry(&name, &frames_root, frames, annotation, &anno_path)?);
    }
    Ok(entries)
}

/// The frames numbered `start ..= end` of a range's folder; every one must be there.
fn range_frames(frames_root: &Path, r: &Range) -> Result<Vec<PathBuf>> {
    let dir = frames_root.join(&r.folder);
    let all = frames_of(&dir, "the frame folder a sequence's range names")?;
    let frames: Vec<PathBuf> = all
        .into_iter()
        .filter(|p| frame_number(p).is_some_and(|n| (r.start..=r.end).contains(&n)))
        .collect();
    if frames.len() != r.len() {
        return Err(layout_err(
            &dir,
            format!(
                "holds {} of the {} frames {}..={} of sequence `{}`",
                frames.len(),
                r.len(),
                r.start,
                r.end,
                r.name
            ),
        ));
    }
    Ok(frames)
}

/// The number a frame file is named by (`000123.jpg` → 123).
fn frame_number(p: &Path) -> Option<u64> {
    p.file_stem()?.to_str()?.parse().ok()
}

/// The sub-sequence table of a root: every `configSeqs*.m` and `uav123.json` in it.
fn read_table(root: &Path) -> Result<Vec<Range>> {
    let mut out = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(root)
        .map_err(crate::text::io_err(root))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    for p in files {
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        if name.starts_with("configseqs") && name.ends_with(".m") {
            out.extend(parse_config_seqs(&read_text(&p)?, &p)?);
        } else if name == "uav123.json" {
            out.extend(parse_meta_json(&read_text(&p)?, &p)?);
        }
    }
    Ok(out)
}

/// Parses the `struct('name',..,'path',..,'startFrame',..,'endFrame',..)` entries of a MATLAB
/// `configSeqs.m`. Other fields (`nz`, `ext`, `init_rect`) and text outside the structs are
/// ignored; an entry without the four fields is an error.
pub fn parse_config_seqs(text: &str, path: &Path) -> Result<Vec<Range>> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("struct(") {
        let line = 1 + text[..text.len() - rest.len() + at].matches('\n').count();
        let body = &rest[at + "struct(".len()..];
        let (args, used) = struct_args(body).ok_or_else(|| EvalError::Parse {
            path: path.to_path_buf(),
            line,
            reason: "unterminated struct(...)".into(),
        })?;
        rest = &body[used..];
        let field = |key: &str| -> Option<&str> {
            args.chunks(2)
                .find(|kv| kv.len() == 2 && unquote(&kv[0]).as_deref() == Some(key))
                .map(|kv| kv[1].as_str())
        };
        let fail = |reason: String| EvalError::Parse {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let name = field("name")
            .and_then(unquote)
            .ok_or_else(|| fail("a struct without a 'name'".into()))?;
        // A literal (`'D:\data_seq\UAV123\car1\'`) or an expression ending in one
        // (`fullfile(dataset_path, 'car1\')`): the folder is the last literal's last component.
        let seq_path = field("path")
            .and_then(last_literal)
            .ok_or_else(|| fail(format!("struct `{name}` has no 'path' naming its folder")))?;
        let number = |key: &str| -> Result<u64> {
            field(key)
                .and_then(|v| v.trim().parse::<u64>().ok())
                .ok_or_else(|| fail(format!("struct `{name}` has no whole-number '{key}'")))
        };
        let (start, end) = (number("startFrame")?, number("endFrame")?);
        if start == 0 || end < start {
            return Err(fail(format!(
                "struct `{name}`: frames {start}..={end} are not a range of 1-based frame numbers"
            )));
        }
        let folder = seq_path
            .split(['\\', '/'])
            .rfind(|c| !c.is_empty() && *c != ".")
            .ok_or_else(|| fail(format!("struct `{name}` has an empty 'path'")))?
            .to_string();
        out.push(Range {
            name,
            folder,
            start,
            end,
        });
    }
    Ok(out)
}

/// The comma-separated arguments of a `struct(` call up to its closing parenthesis, and the
/// bytes used. Commas inside quotes or brackets do not separate.
fn struct_args(body: &str) -> Option<(Vec<String>, usize)> {
    let mut args = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut depth = 0usize;
    let mut chars = body.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if quoted {
            cur.push(c);
            if c == '\'' {
                // MATLAB writes a quote inside a string as two quotes.
                if chars.peek().map(|&(_, n)| n) == Some('\'') {
                    cur.push('\'');
                    chars.next();
                } else {
                    quoted = false;
                }
            }
            continue;
        }
        match c {
            '\'' => {
                quoted = true;
                cur.push(c);
            }
            '[' | '{' | '(' => {
                depth += 1;
                cur.push(c);
            }
            ']' | '}' => {
                depth = depth.saturating_sub(1);
                cur.push(c);
            }
            ')' if depth == 0 => {
                args.push(cur.trim().to_string());
                return Some((args, i + 1));
            }
            ')' => {
                depth -= 1;
                cur.push(c);
            }
            ',' if depth == 0 => args.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    None
}

/// The text of the last string literal in a MATLAB expression.
fn last_literal(expr: &str) -> Option<String> {
    let end = expr.rfind('\'')?;
    let start = expr[..end].rfind('\'')?;
    unquote(&expr[start..=end])
}

/// A MATLAB string literal's text (`'a''b'` → `a'b`).
fn unquote(s: &str) -> Option<String> {
    let s = s.trim();
    let inner = s.strip_prefix('\'')?.strip_suffix('\'')?;
    Some(inner.replace("''", "'"))
}

/// Parses the got10k toolkit's `uav123.json`: `{"UAV123": {"<seq>": {"folder_name": ..,
/// "start_frame": .., "end_frame": ..}}, "UAV20L": {...}}`.
pub fn parse_meta_json(text: &str, path: &Path) -> Result<Vec<Range>> {
    #[derive(serde::Deserialize)]
    struct Meta {
        folder_name: String,
        start_frame: u64,
        end_frame: u64,
    }
    let versions: std::collections::BTreeMap<String, std::collections::BTreeMap<String, Meta>> =
        serde_json::from_str(text).map_err(|e| EvalError::Json {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
    Ok(versions
        .into_values()
        .flat_map(|seqs| {
            seqs.into_iter().map(|(name, m)| Range {
                name,
                folder: m.folder_name,
                start: m.start_frame,
                end: m.end_frame,
            })
        })
        .collect())
}
