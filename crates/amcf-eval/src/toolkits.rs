//! Results in the formats of the benchmarks' own toolkits, written beside the OTB files
//! (`<results>/<name>/<seq>.txt`) so that each toolkit reads them as they are:
//!
//! - **GOT-10k** (the got10k toolkit's `ExperimentGOT10k(result_dir=<results>)`, and the
//!   evaluation server, which takes a zip of `<results>/GOT-10k/<name>/`):
//!   `<results>/GOT-10k/<name>/<seq>/<seq>_001.txt` (comma-separated `x,y,w,h`) and
//!   `<seq>_time.txt` (seconds per frame).
//! - **VOT** (vot-toolkit's workspace `results/<name>/`, and pysot's VOT-LT reader):
//!   `<results>/vot/<name>/unsupervised/<seq>/<seq>_001.txt` and `longterm/...`, each with
//!   `<seq>_001_time.value`; `longterm` also has `<seq>_001_confidence.value`. The trajectory's
//!   first line is `1` (the initialisation), then the boxes in VOT's 0-based coordinates; the
//!   confidence file's first line is empty, as the toolkit writes the initialisation frame.
//! - LaSOT, TrackingNet, UAV123, UAV20L, UAVDT and OTB read the OTB file itself (`<seq>.txt`,
//!   one comma-separated box per frame): pytracking, pysot and the got10k toolkit take a folder
//!   of them, and TrackingNet's server a zip of one.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::layouts::Layout;
use crate::metrics::{BBox, Result};
use crate::results::write_atomic;

/// The folder of the got10k toolkit's results under a results folder.
pub const GOT10K_DIR: &str = "GOT-10k";
/// The folder of the vot-toolkit's results under a results folder.
pub const VOT_DIR: &str = "vot";

/// What a toolkit needs of one run.
#[derive(Debug, Clone, Copy)]
pub struct RunView<'a> {
    /// One box per frame (1-based, OTB).
    pub boxes: &'a [BBox],
    /// One confidence per frame.
    pub confidence: &'a [f64],
    /// Time of each frame's `init` or `update`.
    pub frame_times: &'a [Duration],
}

/// Writes the toolkit files of `layout` for one sequence's run, returning their paths (none for
/// the layouts whose toolkit reads the OTB file).
pub fn write_toolkit_results(
    layout: Layout,
    results_dir: &Path,
    name: &str,
    sequence: &str,
    run: RunView<'_>,
) -> Result<Vec<PathBuf>> {
    match layout {
        Layout::Got10k => write_got10k(results_dir, name, sequence, run),
        Layout::Vot => write_vot(results_dir, name, sequence, run),
        Layout::Uav123 | Layout::Uavdt | Layout::Lasot | Layout::TrackingNet => Ok(Vec::new()),
    }
}

fn write_got10k(dir: &Path, name: &str, seq: &str, run: RunView<'_>) -> Result<Vec<PathBuf>> {
    let folder = dir.join(GOT10K_DIR).join(name).join(seq);
    let boxes = folder.join(format!("{seq}_001.txt"));
    let mut text = String::with_capacity(run.boxes.len() * 24);
    for b in run.boxes {
        // Writing into a String cannot fail.
        let _ = writeln!(text, "{},{},{},{}", b.x, b.y, b.w, b.h);
    }
    write_atomic(&boxes, text.as_bytes())?;
    let times = folder.join(format!("{seq}_time.txt"));
    write_atomic(&times, seconds(run.frame_times).as_bytes())?;
    Ok(vec![boxes, times])
}

fn write_vot(dir: &Path, name: &str, seq: &str, run: RunView<'_>) -> Result<Vec<PathBuf>> {
    let mut trajectory = String::from("1\n");
    for b in run.boxes.iter().skip(1) {
        let _ = writeln!(trajectory, "{},{},{},{}", b.x - 1.0, b.y - 1.0, b.w, b.h);
    }
    let times = seconds(run.frame_times);
    let mut confidence = String::from("\n");
    for c in run.confidence.iter().skip(1) {
        let _ = writeln!(confidence, "{c}");
    }
    let mut out = Vec::new();
    for experiment in ["unsupervised", "longterm"] {
        let folder = dir.join(VOT_DIR).join(name).join(experiment).join(seq);
        let mut files = vec![
            (folder.join(format!("{seq}_001.txt")), &trajectory),
            (folder.join(format!("{seq}_001_time.value")), &times),
        ];
        if experiment == "longterm" {
            files.push((
                folder.join(format!("{seq}_001_confidence.value")),
                &confidence,
            ));
        }
        for (path, text) in files {
            write_atomic(&path, text.as_bytes())?;
            out.push(path);
        }
    }
    Ok(out)
}

/// One line per frame: its time in seconds.
fn seconds(times: &[Duration]) -> String {
    let mut out = String::with_capacity(times.len() * 12);
    for t in times {
        let _ = writeln!(out, "{:.8}", t.as_secs_f64());
    }
    out
}
