//! `amcf track`: one sequence, its boxes to standard output or a file, and its rendering.

use std::path::{Path, PathBuf};

use amcf_eval::dataset::read_groundtruth;
use amcf_eval::frames::FrameSelection;
use amcf_eval::metrics::{BBox, EvalError};
use amcf_eval::render::Overlay;
use amcf_eval::results::{format_results_with_state, write_results_with_state};
use amcf_eval::runner::Session;
use amcf_eval::source::{Input, Prefetch};
use amcf_eval::video::RenderThread;
use clap::Args;

use super::targets::{read_init_file, track_targets, MultiRun, TargetSpec};
use super::{parse_box, progress, CliResult, TrackerOpts};

/// `amcf track`.
#[derive(Args, Debug)]
pub struct TrackArgs {
    /// A sequence folder (img/ and optionally groundtruth_rect.txt), a folder of frames, or a
    /// video file (MP4, MKV, AVI, ...; needs a build with `--features video`).
    input: PathBuf,
    /// Initial box X,Y,W,H in the 1-based OTB convention; default: the ground-truth box of the
    /// first tracked frame. Given more than once, each box is a target of its own (all tracked
    /// from the first tracked frame; one result file each in --output DIR).
    #[arg(long, value_parser = parse_box, allow_hyphen_values = true)]
    init: Vec<BBox>,
    /// Several targets from a file: one per line, X,Y,W,H or X,Y,W,H,FRAME (1-based OTB box and
    /// the frame it starts at; default the first tracked frame); `#` starts a comment line.
    /// Writes DIR/targetN.txt for target N (ids 1, 2, ... in file order, after any --init
    /// boxes), rows from the target's first frame, and DIR/targets.csv.
    #[arg(long, value_name = "FILE", conflicts_with = "trace")]
    init_file: Option<PathBuf>,
    /// Threads updating the targets in parallel when there are several (0: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Ground truth, one X,Y,W,H row per frame of the input (default: the sequence folder's
    /// groundtruth_rect.txt); drawn by --render and used for the initial box.
    #[arg(long)]
    groundtruth: Option<PathBuf>,
    /// First frame to track (1-based).
    #[arg(long, default_value_t = 1)]
    start: usize,
    /// Last frame to track (1-based, inclusive; default: the last frame).
    #[arg(long)]
    end: Option<usize>,
    /// Track every N-th frame from --start; the output has one row per tracked frame.
    #[arg(long, default_value_t = 1)]
    stride: usize,
    #[command(flatten)]
    tracker: TrackerOpts,
    /// Write the boxes to this file instead of standard output (with several targets: the
    /// folder of their files, required).
    #[arg(long, short)]
    output: Option<PathBuf>,
    /// Add the confidence as a fifth column.
    #[arg(long)]
    confidence: bool,
    /// Add the tracker's state (tracking, uncertain or lost) as the last column.
    #[arg(long)]
    state: bool,
    /// Write the tracker's per-frame internals (position, response peak, scale, pHash score,
    /// memory size, gray channel weight) as CSV, in the columns of the reference traces.
    #[arg(long)]
    trace: Option<PathBuf>,
    /// Draw the box, the ground truth (if any), the frame number and the confidence on every
    /// tracked frame and write them to OUT: a video for .mp4/.mkv/.avi (needs `--features
    /// video`), an animated GIF for .gif, else a folder of PNG frames.
    #[arg(long, value_name = "OUT")]
    render: Option<PathBuf>,
    /// Frames decoded ahead on a second thread while the tracker works (0: decode in turn).
    #[arg(long, default_value_t = Prefetch::DEFAULT_CAPACITY)]
    prefetch: usize,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Playback rate of rendered image sequences, whose frame rate is unknown.
const RENDER_FPS: f64 = 25.0;

pub fn track(a: TrackArgs) -> CliResult {
    let input = Input::open(&a.input)?;
    let sel = FrameSelection::new(a.start, a.end, a.stride)?;
    input.check_selection(sel)?;
    let groundtruth = match &a.groundtruth {
        Some(path) => Some(read_groundtruth(path)?),
        None => input.groundtruth.clone(),
    };
    let render_fps = input.frame_rate.unwrap_or(RENDER_FPS) / a.stride as f64;
    let mut targets: Vec<TargetSpec> = a
        .init
        .iter()
        .map(|&bbox| TargetSpec { bbox, start: None })
        .collect();
    if let Some(path) = &a.init_file {
        targets.extend(read_init_file(path)?);
    }
    if targets.len() > 1 || a.init_file.is_some() {
        if a.trace.is_some() {
            return Err("--trace follows one target: give one --init".into());
        }
        let Some(output) = &a.output else {
            return Err(
                "several targets write one file each: give the folder with --output DIR".into(),
            );
        };
        let render = spawn_render(a.render.as_deref(), render_fps)?;
        return track_targets(MultiRun {
            input: &input,
            sel,
            params: a.tracker.params()?,
            targets,
            threads: a.threads,
            output,
            confidence: a.confidence,
            state: a.state,
            render,
            prefetch: a.prefetch,
            quiet: a.quiet,
        });
    }
    let init = match targets.first() {
        Some(t) => t.bbox,
        None => initial_box(&input, groundtruth.as_deref(), sel.start)?,
    };
    let hidden = a.quiet || (a.output.is_none() && a.render.is_none());
    let bar = progress(input.selected_count(sel).map(|n| n as u64), hidden);
    let mut render = spawn_render(a.render.as_deref(), render_fps)?;
    let mut session = Session::new(&input.name, &a.tracker.params()?, init)?;
    for frame in input.frames(sel, a.prefetch)? {
        let frame = frame?;
        let step = session.track(&frame)?;
        if let Some(r) = &mut render {
            let overlay = Overlay {
                frame: step.number,
                truth: groundtruth
                    .as_ref()
                    .and_then(|g| g.get(step.number - 1))
                    .map(BBox::to_array),
                track: Some(step.bbox.to_array()),
                confidence: Some(step.confidence),
                state: Some(step.state),
            };
            r.push(step.number, frame.frame, overlay)?;
        }
        bar.inc(1);
    }
    if let Some(r) = render {
        r.finish()?;
    }
    let run = session.finish();
    bar.finish_and_clear();
    let conf = a.confidence.then_some(run.confidence.as_slice());
    let state = a.state.then_some(run.state.as_slice());
    if let Some(path) = &a.trace {
        std::fs::write(path, amcf_eval::runner::trace_csv(&run))
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    match &a.output {
        Some(path) => write_results_with_state(path, &run.boxes, conf, state)?,
        None => print!("{}", format_results_with_state(&run.boxes, conf, state)?),
    }
    if !a.quiet && (a.output.is_some() || a.render.is_some()) {
        let dest: Vec<String> = [&a.output, &a.render]
            .into_iter()
            .flatten()
            .map(|p| p.display().to_string())
            .collect();
        eprintln!(
            "{} frames, {:.1} FPS tracking, {:.1} FPS end to end -> {}",
            run.boxes.len(),
            run.fps(),
            run.fps_end_to_end(),
            dest.join(", ")
        );
    }
    Ok(())
}

/// The rendering thread of `--render OUT`, if given.
fn spawn_render(out: Option<&Path>, fps: f64) -> CliResult<Option<RenderThread>> {
    Ok(match out {
        Some(out) => Some(RenderThread::spawn(
            out,
            fps,
            RenderThread::DEFAULT_CAPACITY,
        )?),
        None => None,
    })
}

/// The ground-truth box of frame `number` (1-based), when it exists and is not NaN.
fn initial_box(input: &Input, groundtruth: Option<&[BBox]>, number: usize) -> CliResult<BBox> {
    let Some(gt) = groundtruth else {
        return Err(EvalError::NoInitialBox {
            sequence: input.name.clone(),
        }
        .into());
    };
    match gt.get(number - 1) {
        Some(b) if !b.has_nan() => Ok(*b),
        Some(_) => Err(format!(
            "the ground truth of frame {number} is NaN (target absent): give the initial box \
             with --init X,Y,W,H or start at another frame"
        )
        .into()),
        None => Err(format!(
            "the ground truth has {} rows, none for frame {number}: give the initial box with \
             --init X,Y,W,H",
            gt.len()
        )
        .into()),
    }
}
