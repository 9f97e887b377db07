//! A session: one source (a sequence folder or an uploaded video) opened by one browser tab, the
//! boxes tracked in it so far, and the job tracking it.
//!
//! A job tracks from a frame with a box to the end of the source, on a blocking thread, as
//! `amcf track --start N --init BOX` does. Starting another job (a re-initialisation) cancels
//! the running one and replaces the results from its first frame on; every change bumps a
//! version, which the event stream follows.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use amcf::{Params, Preset, TrackState};
use amcf_eval::frames::FrameSelection;
use amcf_eval::metrics::{centre_error, iou, BBox};
use amcf_eval::render::Overlay;
use amcf_eval::runner::Session as RunSession;
use amcf_eval::source::Input;
use amcf_eval::video::{annotate, FrameSink, RenderKind};
use serde::Serialize;
use tokio::sync::watch;

use crate::ServeError;

/// Frames decoded ahead of the tracker (as `amcf track`'s default).
const PREFETCH: usize = 3;

/// One frame's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameResult {
    /// 1-based frame number.
    pub frame: usize,
    /// The box, `x, y, w, h`, 1-based (OTB).
    pub bbox: [f64; 4],
    /// The tracker's confidence.
    pub confidence: f64,
    /// `tracking`, `uncertain` or `lost`.
    pub state: &'static str,
    /// Overlap with the ground truth, when the frame has one.
    pub iou: Option<f64>,
    /// Centre distance to the ground truth in pixels, when the frame has one.
    pub centre_error: Option<f64>,
}

/// What a session's results look like now (the event stream's and the page's view).
#[derive(Debug, Clone, Serialize)]
pub struct Status {
    /// A job is tracking.
    pub running: bool,
    /// Frames with a result.
    pub tracked: usize,
    /// Frames per second of the current or last job (tracking time only).
    pub fps: f64,
    /// The last job's error, if it failed.
    pub error: Option<String>,
    /// The preset of the current or last job.
    pub preset: Option<String>,
}

#[derive(Debug, Default)]
struct Results {
    frames: Vec<Option<FrameResult>>,
    /// The version at which each frame was last written or cleared.
    versions: Vec<u64>,
    version: u64,
    running: bool,
    fps: f64,
    error: Option<String>,
    preset: Option<String>,
    job: u64,
    cancel: Option<Arc<AtomicBool>>,
}

/// An opened source and its results.
pub struct Session {
    /// The session's id.
    pub id: u64,
    /// Sequence folder name or video file name.
    pub name: String,
    /// The source's path (under the root, or in the upload folder).
    pub path: PathBuf,
    /// Number of frames (a video's container estimate until it has been tracked to its end).
    pub frame_count: usize,
    /// Frame size in pixels.
    pub size: (usize, usize),
    /// Ground truth, one box per frame, when the source has one.
    pub groundtruth: Option<Vec<BBox>>,
    input: Input,
    results: Mutex<Results>,
    changed: watch::Sender<u64>,
}

impl Session {
    /// Opens `path` as `amcf track` would (a sequence folder, a folder of frames or a video).
    pub fn open(id: u64, path: &Path, name: Option<&str>) -> Result<Self, ServeError> {
        let input = Input::open(path)?;
        let (frame_count, size) = match input.sequence() {
            Some(seq) => {
                let first = seq.load_frame(0)?;
                (seq.len(), (first.width(), first.height()))
            }
            None => {
                let size = input.frame_size.unwrap_or((0, 0));
                let first = input
                    .frames(FrameSelection::ALL, 0)?
                    .next()
                    .ok_or_else(|| {
                        ServeError::Unsupported(format!("{} holds no frame", path.display()))
                    })??;
                (
                    input.frame_count.unwrap_or(1).max(1),
                    if size.0 > 0 {
                        size
                    } else {
                        (first.frame.width(), first.frame.height())
                    },
                )
            }
        };
        let (changed, _) = watch::channel(0);
        Ok(Session {
            id,
            name: name
                .map(str::to_string)
                .unwrap_or_else(|| input.name.clone()),
            path: path.to_path_buf(),
            frame_count,
            size,
            groundtruth: input.groundtruth.clone(),
            input,
            results: Mutex::new(Results::default()),
            changed,
        })
    }

    fn results(&self) -> MutexGuard<'_, Results> {
        // A panic while holding the lock leaves plain data behind; keep serving it.
        self.results.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The frame file of a folder source (`None` for a video).
    pub fn frame_file(&self, number: usize) -> Option<&Path> {
        self.input
            .sequence()
            .and_then(|s| s.frames.get(number.checked_sub(1)?))
            .map(PathBuf::as_path)
    }

    /// Frame `number` (1-based) of a video, encoded as PNG.
    pub fn frame_png(&self, number: usize) -> Result<Vec<u8>, ServeError> {
        let sel = FrameSelection::new(number, Some(number), 1)?;
        let f =
            self.input.frames(sel, 0)?.next().ok_or_else(|| {
                ServeError::NotFound(format!("the video has no frame {number}"))
            })??;
        let (w, h) = (f.frame.width() as u32, f.frame.height() as u32);
        let color = match f.frame.format() {
            amcf::PixelFormat::Gray8 => image::ExtendedColorType::L8,
            _ => image::ExtendedColorType::Rgb8,
        };
        let mut out = Vec::new();
        image::ImageEncoder::write_image(
            image::codecs::png::PngEncoder::new(&mut out),
            f.frame.data(),
            w,
            h,
            color,
        )
        .map_err(|e| ServeError::Internal(e.to_string()))?;
        Ok(out)
    }

    /// Renders the frames from the first to the last tracked one, with the boxes, the ground
    /// truth, the frame number, the confidence and the state drawn as `amcf track --render`
    /// draws them, into `out` (`.gif`, or `.mp4` with the video feature).
    pub fn render(&self, out: &Path) -> Result<(), ServeError> {
        let results = self.results_now();
        let first = results.iter().position(Option::is_some);
        let last = results.iter().rposition(Option::is_some);
        let (Some(first), Some(last)) = (first, last) else {
            return Err(ServeError::NotFound(
                "nothing tracked yet: draw a box and track first".into(),
            ));
        };
        RenderKind::supported(out)?;
        let sel = FrameSelection::new(first + 1, Some(last + 1), 1)?;
        let mut sink: Option<FrameSink> = None;
        for frame in self.input.frames(sel, PREFETCH)? {
            let frame = frame?;
            let number = frame.number;
            let r = results.get(number - 1).copied().flatten();
            let overlay = Overlay {
                frame: number,
                truth: self
                    .groundtruth
                    .as_ref()
                    .and_then(|g| g.get(number - 1))
                    .filter(|b| !b.has_nan())
                    .map(BBox::to_array),
                track: r.map(|r| r.bbox),
                confidence: r.map(|r| r.confidence),
                state: r.map(|r| state_of(r.state)),
            };
            let img = annotate(frame.frame, &overlay);
            if sink.is_none() {
                let fps = self.input.frame_rate.unwrap_or(25.0);
                sink = Some(FrameSink::create(out, img.width, img.height, fps)?);
            }
            if let Some(s) = sink.as_mut() {
                s.push(number, &img)?;
            }
        }
        match sink {
            Some(s) => Ok(s.finish()?),
            None => Err(ServeError::NotFound("no frame to render".into())),
        }
    }

    /// A receiver that wakes up on every change of the results.
    pub fn subscribe(&self) -> watch::Receiver<u64> {
        self.changed.subscribe()
    }

    /// The results written or cleared after `version` (`None` for a cleared frame), the version
    /// now, and the status.
    pub fn changes_since(&self, version: u64) -> (Vec<(usize, Option<FrameResult>)>, u64, Status) {
        let r = self.results();
        let changed = r
            .versions
            .iter()
            .enumerate()
            .filter(|(_, &v)| v > version)
            .map(|(i, _)| (i + 1, r.frames[i]))
            .collect();
        (changed, r.version, status(&r))
    }

    /// The status.
    pub fn status(&self) -> Status {
        status(&self.results())
    }

    /// Every frame's result so far (`None` where none).
    pub fn results_now(&self) -> Vec<Option<FrameResult>> {
        self.results().frames.clone()
    }

    /// Starts tracking from frame `start` (1-based) with `init`, replacing the results from
    /// `start` on; a running job is cancelled first.
    pub fn start(
        self: &Arc<Self>,
        start: usize,
        init: BBox,
        preset: Preset,
    ) -> Result<(), ServeError> {
        if start == 0 || start > self.frame_count {
            return Err(ServeError::BadRequest(format!(
                "frame {start} is not a frame of the source (1 to {})",
                self.frame_count
            )));
        }
        if !(init.w > 0.0 && init.h > 0.0) || init.has_nan() {
            return Err(ServeError::BadRequest(
                "the box needs a positive width and height".into(),
            ));
        }
        let params = Params::preset(preset);
        let sel = FrameSelection::new(start, None, 1)?;
        let frames = self.input.frames(sel, PREFETCH)?;
        let cancel = Arc::new(AtomicBool::new(false));
        let job = {
            let mut r = self.results();
            if let Some(c) = r.cancel.take() {
                c.store(true, Ordering::Relaxed);
            }
            r.job += 1;
            r.version += 1;
            let v = r.version;
            let n = r.frames.len().max(self.frame_count);
            r.frames.resize(n, None);
            r.versions.resize(n, 0);
            for i in start - 1..n {
                if r.frames[i].is_some() {
                    r.frames[i] = None;
                    r.versions[i] = v;
                }
            }
            r.running = true;
            r.error = None;
            r.fps = 0.0;
            r.preset = Some(preset.to_string());
            r.cancel = Some(cancel.clone());
            r.job
        };
        self.changed.send_modify(|v| *v += 1);
        let me = Arc::clone(self);
        std::thread::Builder::new()
            .name(format!("amcf-serve-{}", self.id))
            .spawn(move || me.run(job, frames, &params, init, &cancel))
            .map_err(|e| ServeError::Internal(format!("cannot start a tracking thread: {e}")))?;
        Ok(())
    }

    fn run(
        &self,
        job: u64,
        frames: amcf_eval::source::FrameStream,
        params: &Params,
        init: BBox,
        cancel: &AtomicBool,
    ) {
        let outcome = (|| -> Result<(), ServeError> {
            let mut run = RunSession::new(&self.name, params, init)?;
            let mut tracking = 0.0f64;
            let mut count = 0usize;
            for frame in frames {
                if cancel.load(Ordering::Relaxed) {
                    return Ok(());
                }
                let frame = frame?;
                let t0 = Instant::now();
                let step = run.track(&frame)?;
                tracking += t0.elapsed().as_secs_f64();
                count += 1;
                let gt = self
                    .groundtruth
                    .as_ref()
                    .and_then(|g| g.get(step.number - 1))
                    .filter(|b| !b.has_nan());
                let result = FrameResult {
                    frame: step.number,
                    bbox: step.bbox.to_array(),
                    confidence: step.confidence,
                    state: state_name(step.state),
                    iou: gt.map(|g| iou(&step.bbox, g)),
                    centre_error: gt.map(|g| centre_error(&step.bbox, g)),
                };
                {
                    let mut r = self.results();
                    if r.job != job {
                        return Ok(());
                    }
                    let i = step.number - 1;
                    if i >= r.frames.len() {
                        r.frames.resize(i + 1, None);
                        r.versions.resize(i + 1, 0);
                    }
                    r.version += 1;
                    r.frames[i] = Some(result);
                    r.versions[i] = r.version;
                    r.fps = count as f64 / tracking.max(1e-9);
                }
                self.changed.send_modify(|v| *v += 1);
            }
            Ok(())
        })();
        let mut r = self.results();
        if r.job == job {
            r.running = false;
            r.cancel = None;
            r.version += 1;
            if let Err(e) = outcome {
                r.error = Some(e.to_string());
            }
        }
        drop(r);
        self.changed.send_modify(|v| *v += 1);
    }

    /// Stops the running job, if any.
    pub fn cancel(&self) {
        let mut r = self.results();
        if let Some(c) = r.cancel.take() {
            c.store(true, Ordering::Relaxed);
        }
        r.job += 1;
        r.running = false;
        r.version += 1;
        drop(r);
        self.changed.send_modify(|v| *v += 1);
    }
}

fn status(r: &Results) -> Status {
    Status {
        running: r.running,
        tracked: r.frames.iter().filter(|f| f.is_some()).count(),
        fps: r.fps,
        error: r.error.clone(),
        preset: r.preset.clone(),
    }
}

/// The state's name in results and exports (as `amcf track --state` writes it).
pub fn state_name(s: TrackState) -> &'static str {
    match s {
        TrackState::Tracking => "tracking",
        TrackState::Uncertain => "uncertain",
        TrackState::Lost => "lost",
    }
}

fn state_of(name: &str) -> TrackState {
    match name {
        "lost" => TrackState::Lost,
        "uncertain" => TrackState::Uncertain,
        _ => TrackState::Tracking,
    }
}

/// The open sessions.
#[derive(Default)]
pub struct Sessions {
    map: Mutex<HashMap<u64, Arc<Session>>>,
    next: AtomicU64,
}

impl Sessions {
    fn map(&self) -> MutexGuard<'_, HashMap<u64, Arc<Session>>> {
        self.map.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// A new session id.
    pub fn next_id(&self) -> u64 {
        self.next.fetch_add(1, Ordering::Relaxed) + 1
    }

    /// Keeps a session.
    pub fn insert(&self, s: Session) -> Arc<Session> {
        let s = Arc::new(s);
        self.map().insert(s.id, s.clone());
        s
    }

    /// The session `id`.
    pub fn get(&self, id: u64) -> Result<Arc<Session>, ServeError> {
        self.map().get(&id).cloned().ok_or_else(|| {
            ServeError::NotFound(format!("no session {id} (closed, or the server restarted)"))
        })
    }

    /// Closes a session: its job stops and its tracker is freed.
    pub fn remove(&self, id: u64) -> Result<(), ServeError> {
        let s = self
            .map()
            .remove(&id)
            .ok_or_else(|| ServeError::NotFound(format!("no session {id}")))?;
        s.cancel();
        Ok(())
    }

    /// Closes every session.
    pub fn clear(&self) {
        for (_, s) in self.map().drain() {
            s.cancel();
        }
    }

    /// Number of open sessions.
    pub fn len(&self) -> usize {
        self.map().len()
    }

    /// Whether no session is open.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
