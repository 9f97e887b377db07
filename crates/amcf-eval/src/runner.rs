//! Running the tracker over a sequence and timing it the way the papers do
//! (the external ../shared/docs/evaluation-protocol.md §8): `fps` counts only `init` + `update`,
//! `fps_end_to_end` is the wall time of the whole run, decoding included. Frames are decoded ahead
//! on a second thread ([`crate::source::Prefetch`]), so end to end approaches the slower of
//! decoding and tracking; with a prefetch depth of 0 they are decoded in turn on the tracking
//! thread.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use amcf::{FrameInfo, Params, TrackState, Tracker};

use crate::dataset::Sequence;
use crate::frames::{FrameSelection, SourceFrame};
use crate::metrics::{BBox, EvalError, Result};
use crate::source::{Decoding, FolderSource};

/// A box of the core library (0-based) in the 1-based OTB convention of benchmark files.
pub fn to_otb(b: amcf::BBox) -> BBox {
    let [x, y, w, h] = b.to_one_based();
    BBox::new(x, y, w, h)
}

/// A 1-based OTB box as the core library's 0-based box.
pub fn from_otb(b: BBox) -> amcf::BBox {
    amcf::BBox::from_one_based(b.x, b.y, b.w, b.h)
}

/// What one run over a sequence produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// 1-based source frame number of each row (`1, 2, ...` without a frame selection).
    pub frames: Vec<usize>,
    /// One box per tracked frame, 1-based OTB convention; row 1 is the tracker's box after
    /// `init`.
    pub boxes: Vec<BBox>,
    /// One confidence per frame (1 for the initial frame).
    pub confidence: Vec<f64>,
    /// One tracking state per frame (`Tracking` for the initial frame).
    pub state: Vec<TrackState>,
    /// The tracker's internals after every frame (for traces and debugging).
    pub info: Vec<FrameInfo>,
    /// Time spent in `init` and `update`.
    pub tracking_time: Duration,
    /// Time of each frame's `init` (row 1) or `update` call.
    pub frame_times: Vec<Duration>,
    /// Wall time from the start of the run to its end, decoding included (overlapping tracking
    /// when the frames are prefetched).
    pub total_time: Duration,
}

impl Run {
    /// Frames per second of tracking alone (the paper's FPS).
    pub fn fps(&self) -> f64 {
        self.boxes.len() as f64 / self.tracking_time.as_secs_f64().max(1e-12)
    }

    /// Frames per second including decoding.
    pub fn fps_end_to_end(&self) -> f64 {
        self.boxes.len() as f64 / self.total_time.as_secs_f64().max(1e-12)
    }
}

/// The distribution of `update` times over the frames of one or more runs (the `init` frames
/// left out), in milliseconds, and the share of it spent on re-detection frames (the frames on
/// which a lost tracker searched beyond its window).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct FrameTimes {
    /// `update` calls counted.
    pub frames: usize,
    /// Median time of an `update`.
    pub median_ms: f64,
    /// 99th percentile (nearest rank).
    pub p99_ms: f64,
    /// The slowest `update`.
    pub max_ms: f64,
    /// Frames with a re-detection.
    pub redetection_frames: usize,
    /// Their mean time (0 without any).
    pub redetection_mean_ms: f64,
}

impl FrameTimes {
    /// The figures over the `update` frames of `runs`.
    pub fn of<'a>(runs: impl IntoIterator<Item = &'a Run>) -> Self {
        let mut all = Vec::new();
        let (mut redetections, mut redetection_sum) = (0usize, 0.0f64);
        for run in runs {
            for (t, info) in run.frame_times.iter().zip(&run.info).skip(1) {
                let ms = t.as_secs_f64() * 1e3;
                all.push(ms);
                if info.redetection.is_some() {
                    redetections += 1;
                    redetection_sum += ms;
                }
            }
        }
        if all.is_empty() {
            return Self::default();
        }
        all.sort_by(f64::total_cmp);
        // Nearest rank: the smallest time that at least q of the frames do not exceed.
        let rank = |q: f64| all[((q * all.len() as f64).ceil() as usize).clamp(1, all.len()) - 1];
        Self {
            frames: all.len(),
            median_ms: rank(0.5),
            p99_ms: rank(0.99),
            max_ms: all[all.len() - 1],
            redetection_frames: redetections,
            redetection_mean_ms: if redetections > 0 {
                redetection_sum / redetections as f64
            } else {
                0.0
            },
        }
    }
}

/// A [`Run`] as stored on disk (`<results>/<name>/.runs/<seq>.json`, [`run_record_path`]), so
/// that an evaluation can be resumed or assembled from runs made elsewhere (one per machine of
/// a cluster): boxes, confidences and states exactly (JSON numbers read back to the same `f64`),
/// and the times that the FPS and frame-time figures are computed from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    /// The sequence.
    pub sequence: String,
    /// The tracker's parameters (their `Debug` text): a record is reused only for the same.
    pub params: String,
    /// 1-based source frame number of each row.
    pub frames: Vec<usize>,
    /// One `[x, y, w, h]` per frame, 1-based OTB convention.
    pub boxes: Vec<[f64; 4]>,
    /// One confidence per frame.
    pub confidence: Vec<f64>,
    /// One state per frame (`tracking`, `uncertain`, `lost`).
    pub state: Vec<String>,
    /// Whether each frame searched beyond the window (re-detection).
    pub redetection: Vec<bool>,
    /// Each frame's `init` / `update` time, nanoseconds.
    pub frame_times_ns: Vec<u64>,
    /// Time in `init` and `update`, nanoseconds.
    pub tracking_time_ns: u64,
    /// Wall time of the run, decoding included, nanoseconds.
    pub total_time_ns: u64,
}

/// Where [`RunRecord`]s of tracker `name` are kept under a results folder.
pub fn run_record_path(results_dir: &Path, name: &str, sequence: &str) -> PathBuf {
    results_dir
        .join(name)
        .join(".runs")
        .join(format!("{sequence}.json"))
}

/// The text a [`RunRecord`] keeps of the parameters.
pub fn params_text(params: &Params) -> String {
    format!("{params:?}")
}

fn nanos(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

impl RunRecord {
    /// The record of `run` over `sequence` with `params`.
    pub fn of(sequence: &str, params: &Params, run: &Run) -> Self {
        RunRecord {
            sequence: sequence.to_string(),
            params: params_text(params),
            frames: run.frames.clone(),
            boxes: run.boxes.iter().map(BBox::to_array).collect(),
            confidence: run.confidence.clone(),
            state: run.state.iter().map(|s| s.as_str().to_string()).collect(),
            redetection: run.info.iter().map(|i| i.redetection.is_some()).collect(),
            frame_times_ns: run.frame_times.iter().copied().map(nanos).collect(),
            tracking_time_ns: nanos(run.tracking_time),
            total_time_ns: nanos(run.total_time),
        }
    }

    /// The run again. Its `info` holds only what the evaluation reads back (which frames
    /// re-detected; a placeholder [`amcf::Redetection`] marks them), not the full traces.
    pub fn to_run(&self, path: &Path) -> Result<Run> {
        let n = self.boxes.len();
        let bad = |reason: String| EvalError::MalformedRecord {
            path: path.to_path_buf(),
            reason,
        };
        for (what, len) in [
            ("frames", self.frames.len()),
            ("confidence", self.confidence.len()),
            ("state", self.state.len()),
            ("redetection", self.redetection.len()),
            ("frame_times_ns", self.frame_times_ns.len()),
        ] {
            if len != n {
                return Err(bad(format!("{len} {what} values for {n} boxes")));
            }
        }
        let state = self
            .state
            .iter()
            .map(|s| match s.as_str() {
                "tracking" => Ok(TrackState::Tracking),
                "uncertain" => Ok(TrackState::Uncertain),
                "lost" => Ok(TrackState::Lost),
                other => Err(bad(format!("unknown state `{other}`"))),
            })
            .collect::<Result<Vec<_>>>()?;
        let marker = amcf::Redetection {
            windows: 0,
            centre: [f64::NAN; 2],
            score: f32::NAN,
            first_frame_score: f32::NAN,
            colour_score: f32::NAN,
            accepted: false,
        };
        Ok(Run {
            frames: self.frames.clone(),
            boxes: self
                .boxes
                .iter()
                .map(|b| BBox::new(b[0], b[1], b[2], b[3]))
                .collect(),
            confidence: self.confidence.clone(),
            state,
            info: self
                .redetection
                .iter()
                .map(|&r| FrameInfo {
                    redetection: r.then_some(marker),
                    ..FrameInfo::default()
                })
                .collect(),
            tracking_time: Duration::from_nanos(self.tracking_time_ns),
            frame_times: self
                .frame_times_ns
                .iter()
                .copied()
                .map(Duration::from_nanos)
                .collect(),
            total_time: Duration::from_nanos(self.total_time_ns),
        })
    }

    /// Writes the record (atomically: beside it, then renamed), creating its folder.
    pub fn write(&self, path: &Path) -> Result<()> {
        let io = |source| EvalError::Io {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let text = serde_json::to_string(self).map_err(|e| io(std::io::Error::other(e)))?;
        let tmp = path.with_extension(format!("json.tmp{}", std::process::id()));
        std::fs::write(&tmp, text).map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    }

    /// Reads a record written by [`RunRecord::write`].
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| EvalError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| EvalError::MalformedRecord {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })
    }
}

/// What the tracker reported for one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// 1-based source frame number.
    pub number: usize,
    /// The box, 1-based OTB convention.
    pub bbox: BBox,
    /// The tracker's confidence (1 for the initial frame).
    pub confidence: f64,
    /// The tracker's verdict on the box (`Tracking` for the initial frame).
    pub state: TrackState,
}

/// A run in progress, fed one frame at a time by a caller that owns the frame loop (to draw
/// or show each frame as it is tracked). The first frame initialises the tracker.
pub struct Session {
    name: String,
    tracker: Tracker,
    init: BBox,
    run: Run,
    started: Instant,
}

impl Session {
    /// Starts the clock of a run named `name` (for errors) from `init` (1-based OTB box).
    pub fn new(name: &str, params: &Params, init: BBox) -> Result<Self> {
        let tracker = Tracker::new(params.clone()).map_err(|source| EvalError::Tracker {
            sequence: name.to_string(),
            frame: 1,
            source,
        })?;
        Ok(Self {
            name: name.to_string(),
            tracker,
            init,
            run: Run {
                frames: Vec::new(),
                boxes: Vec::new(),
                confidence: Vec::new(),
                state: Vec::new(),
                info: Vec::new(),
                tracking_time: Duration::ZERO,
                frame_times: Vec::new(),
                total_time: Duration::ZERO,
            },
            started: Instant::now(),
        })
    }

    /// Tracks one frame: `init` on the first call, `update` afterwards.
    pub fn track(&mut self, frame: &SourceFrame) -> Result<Step> {
        let view = frame.frame.as_frame();
        let err = |source| EvalError::Tracker {
            sequence: self.name.clone(),
            frame: frame.number,
            source,
        };
        let t0 = Instant::now();
        let (bbox, confidence, state) = if self.run.boxes.is_empty() {
            self.tracker.init(&view, from_otb(self.init)).map_err(err)?;
            let b = self.tracker.bbox().map(to_otb).unwrap_or(self.init);
            (b, 1.0, TrackState::Tracking)
        } else {
            let t = self.tracker.update(&view).map_err(err)?;
            (to_otb(t.bbox), t.confidence as f64, t.state)
        };
        let took = t0.elapsed();
        self.run.tracking_time += took;
        self.run.frame_times.push(took);
        self.run.frames.push(frame.number);
        self.run.boxes.push(bbox);
        self.run.confidence.push(confidence);
        self.run.state.push(state);
        self.run
            .info
            .push(self.tracker.frame_info().copied().unwrap_or_default());
        Ok(Step {
            number: frame.number,
            bbox,
            confidence,
            state,
        })
    }

    /// Frames tracked so far.
    pub fn frames_done(&self) -> usize {
        self.run.boxes.len()
    }

    /// Stops the clock and returns the run.
    pub fn finish(mut self) -> Run {
        self.run.total_time = self.started.elapsed();
        self.run
    }
}

/// Tracks every frame of `frames` from `init` (1-based OTB box), calling `progress` with the
/// number of frames done after each.
pub fn track_frames(
    name: &str,
    frames: impl Iterator<Item = Result<SourceFrame>>,
    params: &Params,
    init: BBox,
    mut progress: impl FnMut(usize),
) -> Result<Run> {
    let session = Session::new(name, params, init)?;
    run_session(session, frames, &mut progress)
}

fn run_session(
    mut session: Session,
    frames: impl Iterator<Item = Result<SourceFrame>>,
    progress: &mut impl FnMut(usize),
) -> Result<Run> {
    for frame in frames {
        session.track(&frame?)?;
        progress(session.frames_done());
    }
    Ok(session.finish())
}

/// Tracks `seq` from `init` (1-based OTB box; by default the first ground-truth row), its frames
/// decoded as `decoding` says (the CLI's default, [`Decoding::default`]: ahead on a background
/// thread). `progress` is called after every frame with the number of frames done.
pub fn track_sequence(
    seq: &Sequence,
    params: &Params,
    init: Option<BBox>,
    decoding: Decoding,
    mut progress: impl FnMut(usize),
) -> Result<Run> {
    let init = match init {
        Some(b) => b,
        None => seq
            .groundtruth
            .as_ref()
            .and_then(|g| g.first().copied())
            .ok_or_else(|| EvalError::NoInitialBox {
                sequence: seq.name.clone(),
            })?,
    };
    // The clock starts before the first frame is decoded (with `Decoding::First`, before all).
    let session = Session::new(&seq.name, params, init)?;
    let frames = FolderSource::new(seq, FrameSelection::ALL)?.into_stream(&seq.dir, decoding)?;
    run_session(session, frames, &mut progress)
}

/// Per-frame internals as CSV, with the columns of the reference traces that the tracker
/// reports (1-based peak and scale indices, as in MATLAB); `frame` is the source frame number.
pub fn trace_csv(run: &Run) -> String {
    use std::fmt::Write as _;
    let mut out = String::from(
        "frame,x,y,w,h,pos_y,pos_x,peak_row,peak_col,peak_value,scale_idx,scale_factor,dif_score,view_selected,num_view,chann_w_gray,psr,apce,confidence,state\n",
    );
    let rows = run
        .boxes
        .iter()
        .zip(&run.info)
        .zip(&run.frames)
        .zip(run.confidence.iter().zip(&run.state));
    for (((b, i), n), (c, st)) in rows {
        let (pr, pc) = i
            .peak
            .map(|(r, c)| ((r + 1).to_string(), (c + 1).to_string()))
            .unwrap_or(("NaN".into(), "NaN".into()));
        let pv = if i.peak.is_some() {
            i.peak_value.to_string()
        } else {
            "NaN".into()
        };
        let si = i
            .scale_index
            .map(|s| (s + 1).to_string())
            .unwrap_or("NaN".into());
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            n,
            b.x,
            b.y,
            b.w,
            b.h,
            i.pos[0],
            i.pos[1],
            pr,
            pc,
            pv,
            si,
            i.scale_factor,
            i.dif_score,
            u8::from(i.view_selected),
            i.num_view,
            i.gray_weight,
            i.response.psr,
            i.response.apce,
            c,
            st
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::OwnedFrame;
    use crate::source::Input;
    use crate::synthetic::SyntheticSequence;
    use amcf::{PixelFormat, Preset};

    #[test]
    fn a_stored_run_reads_back_bit_for_bit() {
        // Values whose shortest decimal text a fast float parser can get one ulp wrong.
        let hard = [
            0.1 + 0.2,
            1.0 / 3.0,
            2.225_073_858_507_201e-308,
            0.752_675_331_644_754_6,
        ];
        let mut info = vec![FrameInfo::default(); 4];
        info[2].redetection = Some(amcf::Redetection {
            windows: 9,
            centre: [1.0, 2.0],
            score: 0.3,
            first_frame_score: 0.2,
            colour_score: 0.1,
            accepted: false,
        });
        let run = Run {
            frames: vec![1, 2, 3, 4],
            boxes: hard
                .iter()
                .map(|&v| BBox::new(v, 2.0 * v, 10.0 + v, 5.5))
                .collect(),
            confidence: hard.to_vec(),
            state: vec![
                TrackState::Tracking,
                TrackState::Uncertain,
                TrackState::Lost,
                TrackState::Tracking,
            ],
            info,
            tracking_time: Duration::from_nanos(123_456_789),
            frame_times: [5, 6, 7, 8].map(Duration::from_micros).to_vec(),
            total_time: Duration::from_nanos(987_654_321),
        };
        let params = Params::preset(Preset::Robust);
        let dir = amcf_testdata::TestDir::new("run-record");
        let path = run_record_path(&dir, "AMCF", "seq");
        RunRecord::of("seq", &params, &run).write(&path).unwrap();
        let back = RunRecord::read(&path).unwrap().to_run(&path).unwrap();
        assert_eq!(back.boxes, run.boxes);
        for (a, b) in back.confidence.iter().zip(&run.confidence) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(back.state, run.state);
        assert_eq!(
            (back.frames.clone(), back.frame_times.clone()),
            (run.frames.clone(), run.frame_times.clone())
        );
        assert_eq!(
            (back.tracking_time, back.total_time),
            (run.tracking_time, run.total_time)
        );
        assert_eq!(FrameTimes::of([&back]), FrameTimes::of([&run]));
        assert_eq!(RunRecord::read(&path).unwrap().params, params_text(&params));
        // A damaged record is a clear error.
        std::fs::write(&path, r#"{"sequence":"seq"}"#).unwrap();
        let e = RunRecord::read(&path).unwrap_err().to_string();
        assert!(e.contains("not a run record"), "{e}");
    }

    /// The synthetic sequence written as a sequence folder of PNGs.
    fn synthetic_folder(tag: &str) -> (std::path::PathBuf, SyntheticSequence) {
        let seq = SyntheticSequence::generate(3, 24, 160, 120);
        let dir = std::env::temp_dir().join(format!("amcf-runner-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let img = dir.join(crate::dataset::IMAGE_DIR);
        std::fs::create_dir_all(&img).unwrap();
        for (i, f) in seq.frames.iter().enumerate() {
            crate::render::write_png(f, &img.join(format!("{:06}.png", i + 1))).unwrap();
        }
        let gt: String = seq
            .ground_truth
            .iter()
            .map(|g| format!("{},{},{},{}\n", g[0], g[1], g[2], g[3]))
            .collect();
        std::fs::write(dir.join(crate::dataset::GROUNDTRUTH_FILE), gt).unwrap();
        (dir, seq)
    }

    #[test]
    fn prefetched_plain_and_in_memory_runs_agree() {
        let (dir, synth) = synthetic_folder("agree");
        let params = Params::preset(Preset::Uavdt);
        let seq = Sequence::open(&dir).unwrap();
        let mut calls = Vec::new();
        let a = track_sequence(&seq, &params, None, Decoding::Ahead(2), |n| calls.push(n)).unwrap();
        assert_eq!(calls, (1..=24).collect::<Vec<_>>());
        assert_eq!(a.frames, (1..=24).collect::<Vec<_>>());
        // Decoding in turn, on the tracking thread, or all frames first: the same run.
        for decoding in [Decoding::InTurn, Decoding::First] {
            let other = track_sequence(&seq, &params, None, decoding, |_| {}).unwrap();
            assert_eq!(other.frames, a.frames, "{decoding:?}");
            assert_eq!(other.boxes, a.boxes, "{decoding:?}");
            assert_eq!(other.confidence, a.confidence, "{decoding:?}");
        }
        let input = Input::open(&dir).unwrap();
        let init = seq.groundtruth.as_ref().unwrap()[0];
        let b = track_frames(
            "s",
            input.frames(FrameSelection::ALL, 0).unwrap(),
            &params,
            init,
            |_| {},
        )
        .unwrap();
        let c = track_frames(
            "s",
            synth.frames.iter().enumerate().map(|(i, f)| {
                Ok(SourceFrame {
                    number: i + 1,
                    frame: OwnedFrame::new(f.width, f.height, PixelFormat::Rgb8, f.data.clone())
                        .unwrap(),
                })
            }),
            &params,
            init,
            |_| {},
        )
        .unwrap();
        assert_eq!(a.boxes, b.boxes);
        assert_eq!(a.boxes, c.boxes);
        assert_eq!(a.confidence, c.confidence);
        assert_eq!(a.confidence[0], 1.0);
        assert!(a.tracking_time <= a.total_time);
        assert!(a.fps() >= a.fps_end_to_end());
        assert_eq!(a.frame_times.len(), 24);
        assert_eq!(a.frame_times.iter().sum::<Duration>(), a.tracking_time);
        let t = FrameTimes::of([&a]);
        assert_eq!(t.frames, 23);
        assert!(t.median_ms <= t.p99_ms && t.p99_ms <= t.max_ms && t.max_ms > 0.0);
        assert_eq!(t.redetection_frames, 0);
        // The tracker follows the synthetic target.
        let last = a.boxes[23];
        let g = synth.ground_truth[23];
        let err = ((last.x + last.w / 2.0) - (g[0] + g[2] / 2.0))
            .hypot((last.y + last.h / 2.0) - (g[1] + g[3] / 2.0));
        assert!(err < 10.0, "centre error {err} px on the last frame");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn frame_times_rank_the_update_frames_and_count_redetections() {
        let ms = |v: u64| Duration::from_millis(v);
        let lost = FrameInfo {
            redetection: Some(amcf::Redetection {
                windows: 9,
                centre: [1.0, 1.0],
                score: 0.1,
                first_frame_score: 0.1,
                colour_score: 0.1,
                accepted: false,
            }),
            ..FrameInfo::default()
        };
        // 101 frames: the init frame (left out) and updates of 1..=100 ms, the last two lost.
        let mut info = vec![FrameInfo::default(); 99];
        info.extend([lost, lost]);
        let run = Run {
            frames: (1..=101).collect(),
            boxes: vec![BBox::new(1.0, 1.0, 2.0, 2.0); 101],
            confidence: vec![1.0; 101],
            state: vec![TrackState::Tracking; 101],
            info,
            tracking_time: ms(5050 + 1000),
            frame_times: std::iter::once(ms(1000)).chain((1..=100).map(ms)).collect(),
            total_time: ms(7000),
        };
        let t = FrameTimes::of([&run]);
        assert_eq!(t.frames, 100);
        assert_eq!(t.median_ms, 50.0);
        assert_eq!(t.p99_ms, 99.0);
        assert_eq!(t.max_ms, 100.0);
        assert_eq!(t.redetection_frames, 2);
        assert_eq!(t.redetection_mean_ms, 99.5);
        assert_eq!(FrameTimes::of([]), FrameTimes::default());
    }

    #[test]
    fn a_selection_tracks_only_its_frames_and_errors_name_them() {
        let (dir, _) = synthetic_folder("select");
        let params = Params::preset(Preset::Uavdt);
        let input = Input::open(&dir).unwrap();
        let gt = input.groundtruth.clone().unwrap();
        let sel = FrameSelection::new(4, Some(20), 4).unwrap();
        let mut session = Session::new("s", &params, gt[3]).unwrap();
        let mut numbers = Vec::new();
        for f in input.frames(sel, 2).unwrap() {
            numbers.push(session.track(&f.unwrap()).unwrap().number);
        }
        assert_eq!(session.frames_done(), 5);
        let run = session.finish();
        assert_eq!(numbers, [4, 8, 12, 16, 20]);
        assert_eq!(run.frames, numbers);
        let trace = trace_csv(&run);
        let first_col: Vec<&str> = trace
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(first_col, ["4", "8", "12", "16", "20"]);
        // A frame of another size is the tracker's error, at that frame's number.
        let mut session = Session::new("s", &params, gt[0]).unwrap();
        let big = |n| SourceFrame {
            number: n,
            frame: OwnedFrame::new(160, 120, PixelFormat::Gray8, vec![0; 160 * 120]).unwrap(),
        };
        session.track(&big(1)).unwrap();
        let small = SourceFrame {
            number: 7,
            frame: OwnedFrame::new(16, 12, PixelFormat::Gray8, vec![0; 16 * 12]).unwrap(),
        };
        match session.track(&small) {
            Err(EvalError::Tracker {
                frame: 7,
                source: amcf::Error::FrameSizeChanged { .. },
                ..
            }) => {}
            other => panic!("{other:?}"),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
