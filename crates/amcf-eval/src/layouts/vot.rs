//! A VOT short-term dataset as its authors ship it: `list.txt` and `<seq>/` holding
//! `groundtruth.txt` and the frames, in `color/00000001.jpg` (VOT2019 on, named by the
//! `channels.color` line of `<seq>/sequence`) or directly in `<seq>/` (earlier editions).
//!
//! Ground-truth regions are turned into axis-aligned boxes as the VOT toolkit's conversion to a
//! rectangle does:
//! - `x,y,w,h`: the rectangle;
//! - a polygon `x1,y1,x2,y2,...`: the bounding box of its points (`w = max x - min x`);
//! - a mask `m<x0>,<y0>,<w>,<h>,<runs>` (runs of zeros and ones over the `w x h` box, row by row,
//!   zeros first): the bounds of its set pixels, `w = last column - first column` as the toolkit
//!   computes it;
//! - a special region (`0`, a NaN value, an empty mask): no target (all-NaN).
//!
//! VOT's coordinates are 0-based (the top-left pixel is `0,0`) where amcf's are 1-based (OTB), so
//! reading adds 1 to `x` and `y` and [`crate::toolkits`] subtracts it again.

use std::path::{Path, PathBuf};

use super::{entry, frames_of, has_frames, layout_err, subdirs_where};
use crate::evaluate::Entry;
use crate::metrics::{BBox, EvalError, Result};
use crate::text::read_text;

fn color_dir(dir: &Path) -> Option<PathBuf> {
    // `channels.color=color/%08d.jpg` names the folder; without it the toolkit uses color/.
    let from_meta = std::fs::read_to_string(dir.join("sequence"))
        .ok()
        .and_then(|meta| {
            meta.lines().find_map(|l| {
                let (k, v) = l.split_once('=')?;
                (k.trim() == "channels.color").then(|| {
                    let v = v.trim();
                    match v.rsplit_once('/') {
                        Some((folder, _)) => dir.join(folder),
                        None => dir.to_path_buf(),
                    }
                })
            })
        });
    let d = from_meta.unwrap_or_else(|| dir.join("color"));
    if has_frames(&d) {
        Some(d)
    } else if has_frames(dir) {
        Some(dir.to_path_buf())
    } else {
        None
    }
}

fn is_sequence(dir: &Path) -> bool {
    dir.join("groundtruth.txt").is_file()
        && !dir.join("absence.label").exists()
        && !dir.join("cover.label").exists()
        && !dir.join("full_occlusion.txt").exists()
        && color_dir(dir).is_some()
}

pub(super) fn recognises(path: &Path) -> bool {
    is_sequence(path) || !subdirs_where(path, is_sequence).is_empty()
}

pub(super) fn open(path: &Path) -> Result<Vec<Entry>> {
    let found: Vec<(String, PathBuf)> = if is_sequence(path) {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        vec![(name, path.to_path_buf())]
    } else {
        let list = path.join("list.txt");
        if list.is_file() {
            let mut out = Vec::new();
            for name in read_text(&list)?
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
            {
                let dir = path.join(name);
                if !is_sequence(&dir) {
                    return Err(layout_err(
                        &list,
                        format!("lists `{name}`, which is not a sequence folder with groundtruth.txt and frames"),
                    ));
                }
                out.push((name.to_string(), dir));
            }
            out
        } else {
            subdirs_where(path, is_sequence)
        }
    };
    let mut entries = Vec::with_capacity(found.len());
    for (name, dir) in found {
        let frames_dir = color_dir(&dir).unwrap_or_else(|| dir.join("color"));
        let frames = frames_of(&frames_dir, "VOT keeps a sequence's frames in color/")?;
        let anno_path = dir.join("groundtruth.txt");
        let annotation = read_regions(&anno_path)?;
        entries.push(entry(&name, &dir, frames, annotation, &anno_path)?);
    }
    Ok(entries)
}

/// Reads a VOT region file into 1-based axis-aligned boxes (see the module's description).
pub fn read_regions(path: &Path) -> Result<Vec<BBox>> {
    let text = read_text(path)?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        out.push(parse_region(line).map_err(|reason| EvalError::Parse {
            path: path.to_path_buf(),
            line: i + 1,
            reason,
        })?);
    }
    if out.is_empty() {
        return Err(layout_err(path, "holds no regions"));
    }
    Ok(out)
}

/// One VOT region line as a 1-based axis-aligned box; all-NaN for a special region.
pub fn parse_region(line: &str) -> std::result::Result<BBox, String> {
    let numbers = |s: &str| -> std::result::Result<Vec<f64>, String> {
        s.split(',')
            .map(|t| {
                let t = t.trim();
                t.parse::<f64>()
                    .map_err(|_| format!("`{t}` is not a number in a VOT region"))
            })
            .collect()
    };
    if let Some(mask) = line.strip_prefix('m') {
        return mask_box(&numbers(mask)?);
    }
    let v = numbers(line)?;
    if v.iter().any(|x| x.is_nan()) || v.len() == 1 {
        return Ok(BBox::NAN);
    }
    if v.iter().any(|x| x.is_infinite()) {
        return Err("infinite value in a region".into());
    }
    let (x, y, w, h) = match v.len() {
        4 => (v[0], v[1], v[2], v[3]),
        n if n >= 6 && n % 2 == 0 => {
            let xs = v.iter().step_by(2);
            let ys = v.iter().skip(1).step_by(2);
            let (x0, x1) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
            let (y0, y1) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| {
                (a.min(y), b.max(y))
            });
            (x0, y0, x1 - x0, y1 - y0)
        }
        n => {
            return Err(format!(
                "{n} values: a VOT region is 4 (x,y,w,h), an even number of 6 or more (a \
                 polygon), one (a special region) or a mask starting with `m`"
            ))
        }
    };
    Ok(BBox::new(x + 1.0, y + 1.0, w, h))
}

/// The toolkit's rectangle of a mask region: offset, size, then alternating runs of zeros and
/// ones over the `w x h` box in row-major order.
fn mask_box(v: &[f64]) -> std::result::Result<BBox, String> {
    if v.len() < 4 {
        return Err("a mask region starts with its offset and size `m<x>,<y>,<w>,<h>`".into());
    }
    let whole = |x: f64| x >= 0.0 && x.fract() == 0.0 && x.is_finite();
    if !v.iter().all(|&x| whole(x)) {
        return Err("a mask region holds whole non-negative numbers".into());
    }
    let (ox, oy, w) = (v[0] as u64, v[1] as u64, v[2] as u64);
    let area = w * v[3] as u64;
    let (mut pos, mut bounds): (u64, Option<(u64, u64, u64, u64)>) = (0, None);
    for (k, &run) in v[4..].iter().enumerate() {
        let run = run as u64;
        if k % 2 == 1 && run > 0 {
            // Ones from `pos` to `pos + run - 1`: the rows they touch, and their columns.
            let (first, last) = (pos, pos + run - 1);
            let (r0, r1) = (first / w.max(1), last / w.max(1));
            let (c0, c1) = if r0 == r1 {
                (first % w, last % w)
            } else {
                (0, w - 1)
            };
            bounds = Some(match bounds {
                None => (c0, r0, c1, r1),
                Some((a, b, c, d)) => (a.min(c0), b.min(r0), c.max(c1), d.max(r1)),
            });
        }
        pos += run;
    }
    if pos > area {
        return Err(format!(
            "the mask's runs cover {pos} pixels, more than its {area}-pixel box"
        ));
    }
    Ok(match bounds {
        None => BBox::NAN,
        Some((c0, r0, c1, r1)) => BBox::new(
            (c0 + ox) as f64 + 1.0,
            (r0 + oy) as f64 + 1.0,
            (c1 - c0) as f64,
            (r1 - r0) as f64,
        ),
    })
}
