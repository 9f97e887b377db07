//! `amcf track` with several targets (`--init` given more than once, or `--init-file`): one
//! [`amcf::MultiTracker`], one result file per target.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use amcf::{MultiTracker, Params, TargetId, TrackState};
use amcf_eval::frames::FrameSelection;
use amcf_eval::metrics::BBox;
use amcf_eval::render::{TargetMark, TargetsOverlay};
use amcf_eval::results::write_results_with_state;
use amcf_eval::runner::{from_otb, to_otb};
use amcf_eval::source::Input;
use amcf_eval::video::RenderThread;

use super::{parse_box, progress, CliResult};

/// One target to follow: its box in the 1-based OTB convention in its first frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct TargetSpec {
    pub bbox: BBox,
    /// 1-based frame number of the target's first frame (`None`: the first tracked frame).
    pub start: Option<usize>,
}

/// Reads an `--init-file`: one target per line, `X,Y,W,H` or `X,Y,W,H,FRAME` (1-based OTB box
/// and first frame), blank lines and lines starting with `#` skipped.
pub(super) fn read_init_file(path: &Path) -> CliResult<Vec<TargetSpec>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut targets = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |why: String| format!("{} line {}: {why}", path.display(), i + 1);
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let (bbox, start) = match fields.len() {
            4 => (line, None),
            5 => {
                let frame: usize = fields[4].parse().map_err(|_| {
                    bad(format!("`{}` is not a frame number (1, 2, ...)", fields[4]))
                })?;
                if frame == 0 {
                    return Err(bad("frame numbers start at 1".into()).into());
                }
                let end = line.rfind(',').unwrap_or(line.len());
                (&line[..end], Some(frame))
            }
            n => {
                return Err(
                    bad(format!("expected X,Y,W,H or X,Y,W,H,FRAME, got {n} fields")).into(),
                )
            }
        };
        let bbox = parse_box(bbox).map_err(bad)?;
        targets.push(TargetSpec { bbox, start });
    }
    if targets.is_empty() {
        return Err(format!("{} holds no target", path.display()).into());
    }
    Ok(targets)
}

/// What `track` needs to run several targets.
pub(super) struct MultiRun<'a> {
    pub input: &'a Input,
    pub sel: FrameSelection,
    pub params: Params,
    pub targets: Vec<TargetSpec>,
    pub threads: usize,
    pub output: &'a Path,
    pub confidence: bool,
    pub state: bool,
    pub render: Option<RenderThread>,
    pub prefetch: usize,
    pub quiet: bool,
}

/// One target's rows.
struct Rows {
    id: TargetId,
    start: usize,
    init: BBox,
    boxes: Vec<BBox>,
    confidence: Vec<f64>,
    state: Vec<TrackState>,
}

/// Tracks every target and writes `target<ID>.txt` per target and `targets.csv` (id, first
/// frame, rows, initial box) into the output folder.
pub(super) fn track_targets(mut r: MultiRun) -> CliResult {
    let sel = r.sel;
    let first = sel.start;
    let mut pending: Vec<TargetSpec> = r.targets.clone();
    for t in &mut pending {
        let s = *t.start.get_or_insert(first);
        let on_grid =
            s >= first && (s - first) % sel.stride == 0 && sel.end.map_or(true, |e| s <= e);
        if !on_grid {
            return Err(format!(
                "a target starts at frame {s}, which is not tracked (--start {first}{}, --stride {})",
                sel.end.map(|e| format!(", --end {e}")).unwrap_or_default(),
                sel.stride
            )
            .into());
        }
    }
    std::fs::create_dir_all(r.output)
        .map_err(|e| format!("cannot create {}: {e}", r.output.display()))?;
    let mut multi = MultiTracker::new(r.params.clone())
        .and_then(|m| m.with_threads(r.threads))
        .map_err(|e| format!("{}: {e}", r.input.name))?;
    let bar = progress(r.input.selected_count(sel).map(|n| n as u64), r.quiet);
    let mut rows: Vec<Rows> = Vec::new();
    let mut out = Vec::new();
    let mut tracking = Duration::ZERO;
    let mut frames = 0usize;
    let started = Instant::now();
    for frame in r.input.frames(sel, r.prefetch)? {
        let frame = frame?;
        let view = frame.frame.as_frame();
        let err = |e: amcf::Error| format!("{} frame {}: {e}", r.input.name, frame.number);
        let t0 = Instant::now();
        multi.update_into(&view, &mut out).map_err(err)?;
        // Targets are added (and never removed) in the order of `rows`, and `update_into`
        // reports them in that order.
        for (row, t) in rows.iter_mut().zip(&out) {
            debug_assert_eq!(row.id, t.id);
            row.boxes.push(to_otb(t.track.bbox));
            row.confidence.push(f64::from(t.track.confidence));
            row.state.push(t.track.state);
        }
        for spec in pending.iter().filter(|s| s.start == Some(frame.number)) {
            let id = multi.add(&view, from_otb(spec.bbox)).map_err(err)?;
            let init = multi
                .tracker(id)
                .and_then(amcf::Tracker::bbox)
                .map(to_otb)
                .unwrap_or(spec.bbox);
            rows.push(Rows {
                id,
                start: frame.number,
                init: spec.bbox,
                boxes: vec![init],
                confidence: vec![1.0],
                state: vec![TrackState::Tracking],
            });
        }
        tracking += t0.elapsed();
        frames += 1;
        if let Some(render) = &mut r.render {
            let targets = rows
                .iter()
                .filter_map(|row| {
                    let last = row.boxes.len() - 1;
                    // Only the targets that have a row in this frame.
                    (row.start + last * sel.stride == frame.number).then(|| TargetMark {
                        id: row.id.0,
                        track: row.boxes[last].to_array(),
                        confidence: row.confidence[last],
                        state: row.state[last],
                    })
                })
                .collect();
            let overlay = TargetsOverlay {
                frame: frame.number,
                targets,
            };
            render.push(frame.number, frame.frame, overlay)?;
        }
        bar.inc(1);
    }
    if let Some(render) = r.render.take() {
        render.finish()?;
    }
    bar.finish_and_clear();
    let missing: Vec<String> = pending
        .iter()
        .filter(|s| {
            !rows
                .iter()
                .any(|row| Some(row.start) == s.start && row.init == s.bbox)
        })
        .map(|s| s.start.unwrap_or(first).to_string())
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "{} has no frame {} to start a target at",
            r.input.name,
            missing.join(", ")
        )
        .into());
    }
    let mut index = String::from("id,first_frame,rows,x,y,w,h\n");
    for row in &rows {
        let path = target_file(r.output, row.id);
        let conf = r.confidence.then_some(row.confidence.as_slice());
        let state = r.state.then_some(row.state.as_slice());
        write_results_with_state(&path, &row.boxes, conf, state)?;
        let b = row.init;
        let _ = writeln!(
            index,
            "{},{},{},{},{},{},{}",
            row.id,
            row.start,
            row.boxes.len(),
            b.x,
            b.y,
            b.w,
            b.h
        );
    }
    let index_path = r.output.join("targets.csv");
    std::fs::write(&index_path, index)
        .map_err(|e| format!("cannot write {}: {e}", index_path.display()))?;
    if !r.quiet {
        let work: usize = rows.iter().map(|row| row.boxes.len()).sum();
        eprintln!(
            "{} targets, {frames} frames, {:.1} target-frames/s tracking, {:.1} frames/s end to end -> {}",
            rows.len(),
            work as f64 / tracking.as_secs_f64().max(1e-9),
            frames as f64 / started.elapsed().as_secs_f64().max(1e-9),
            r.output.display()
        );
    }
    Ok(())
}

/// The result file of target `id`.
pub(super) fn target_file(dir: &Path, id: TargetId) -> PathBuf {
    dir.join(format!("target{id}.txt"))
}
