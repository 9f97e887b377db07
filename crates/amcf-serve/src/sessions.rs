//! A session: one source (a sequence folder or an uploaded video) opened by one browser tab, its
//! targets, the boxes tracked for each so far, and the jobs tracking them.
//!
//! A job tracks one target from a frame with a box to the end of the source, on a thread of its
//! own, as `amcf track --start N --init BOX` does; targets are independent trackers, as in
//! [`amcf::MultiTracker`], so several track at once. Starting another job for a target (a
//! re-initialisation) cancels its running one and replaces its results from the job's first frame
//! on; every change bumps the session's version, which the event stream follows.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use amcf::{Params, Preset, TrackState};
use amcf_eval::frames::FrameSelection;
use amcf_eval::metrics::{centre_error, iou, BBox};
use amcf_eval::render::{Overlay, TargetMark, TargetsOverlay};
use amcf_eval::runner::Session as RunSession;
use amcf_eval::source::Input;
use amcf_eval::video::{annotate_with, Drawing, FrameSink, RenderKind};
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
    #[serde(serialize_with = "state_name")]
    pub state: TrackState,
    /// Overlap with the ground truth, when the frame has one (target 1 only).
    pub iou: Option<f64>,
    /// Centre distance to the ground truth in pixels, when the frame has one (target 1 only).
    pub centre_error: Option<f64>,
}

/// What a target's results look like now (the event stream's and the page's view).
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

/// Largest number of targets in one session.
pub const MAX_TARGETS: u32 = 64;

#[derive(Debug, Default)]
struct Target {
    frames: Vec<Option<FrameResult>>,
    /// The session version at which each frame was last written or cleared.
    versions: Vec<u64>,
    running: bool,
    fps: f64,
    error: Option<String>,
    preset: Option<String>,
    job: u64,
    cancel: Option<Arc<AtomicBool>>,
}

impl Target {
    fn stop(&mut self) {
        if let Some(c) = self.cancel.take() {
            c.store(true, Ordering::Relaxed);
        }
        self.job += 1;
        self.running = false;
    }

    fn status(&self) -> Status {
        Status {
            running: self.running,
            tracked: self.frames.iter().filter(|f| f.is_some()).count(),
            fps: self.fps,
            error: self.error.clone(),
            preset: self.preset.clone(),
        }
    }
}

#[derive(Debug, Default)]
struct Results {
    version: u64,
    targets: BTreeMap<u32, Target>,
    /// Targets removed, and the version at which they were.
    removed: Vec<(u32, u64)>,
}

/// A change since a version: a frame of a target written (`Some`) or cleared (`None`).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Change {
    /// The target.
    pub target: u32,
    /// 1-based frame number.
    pub frame: usize,
    /// The result, or `None` when it was cleared.
    pub result: Option<FrameResult>,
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

    /// Renders the frames from the first to the last tracked one as `amcf track --render`
    /// draws them (one target: its box, the ground truth, the confidence and the state; several:
    /// each box with its target's number), into `out` (`.gif`, or `.mp4` with the video feature).
    pub fn render(&self, out: &Path) -> Result<(), ServeError> {
        let results = self.results_now();
        let first = results
            .values()
            .filter_map(|r| r.iter().position(Option::is_some))
            .min();
        let last = results
            .values()
            .filter_map(|r| r.iter().rposition(Option::is_some))
            .max();
        let (Some(first), Some(last)) = (first, last) else {
            return Err(ServeError::NotFound(
                "nothing tracked yet: draw a box and track first".into(),
            ));
        };
        RenderKind::supported(out)?;
        let sel = FrameSelection::new(first + 1, Some(last + 1), 1)?;
        let at = |r: &Vec<Option<FrameResult>>, n: usize| r.get(n - 1).copied().flatten();
        let mut sink: Option<FrameSink> = None;
        for frame in self.input.frames(sel, PREFETCH)? {
            let frame = frame?;
            let number = frame.number;
            let drawing = if results.len() == 1 {
                let r = results.values().next().and_then(|r| at(r, number));
                Drawing::One(Overlay {
                    frame: number,
                    truth: self
                        .groundtruth
                        .as_ref()
                        .and_then(|g| g.get(number - 1))
                        .filter(|b| !b.has_nan())
                        .map(BBox::to_array),
                    track: r.map(|r| r.bbox),
                    confidence: r.map(|r| r.confidence),
                    state: r.map(|r| r.state),
                })
            } else {
                Drawing::Targets(TargetsOverlay {
                    frame: number,
                    targets: results
                        .iter()
                        .filter_map(|(&id, r)| {
                            at(r, number).map(|r| TargetMark {
                                id: u64::from(id),
                                track: r.bbox,
                                confidence: r.confidence,
                                state: r.state,
                            })
                        })
                        .collect(),
                })
            };
            let img = annotate_with(frame.frame, &drawing);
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

    /// What changed after `version`, the version now, every target's status, and the targets
    /// removed after `version`.
    pub fn changes_since(
        &self,
        version: u64,
    ) -> (Vec<Change>, u64, BTreeMap<u32, Status>, Vec<u32>) {
        let r = self.results();
        let mut changes = Vec::new();
        for (&id, t) in &r.targets {
            for (i, &v) in t.versions.iter().enumerate() {
                if v > version {
                    changes.push(Change {
                        target: id,
                        frame: i + 1,
                        result: t.frames[i],
                    });
                }
            }
        }
        let removed = r
            .removed
            .iter()
            .filter(|(_, v)| *v > version)
            .map(|(id, _)| *id)
            .collect();
        (changes, r.version, statuses(&r), removed)
    }

    /// Every target's status.
    pub fn statuses(&self) -> BTreeMap<u32, Status> {
        statuses(&self.results())
    }

    /// Every target's results so far (`None` where none), by target.
    pub fn results_now(&self) -> BTreeMap<u32, Vec<Option<FrameResult>>> {
        self.results()
            .targets
            .iter()
            .map(|(&id, t)| (id, t.frames.clone()))
            .collect()
    }

    /// Target `target`'s results so far.
    pub fn target_results(&self, target: u32) -> Result<Vec<Option<FrameResult>>, ServeError> {
        self.results()
            .targets
            .get(&target)
            .map(|t| t.frames.clone())
            .ok_or_else(|| ServeError::NotFound(format!("no target {target} in this session")))
    }

    /// Starts tracking `target` (created if new, `1..=MAX_TARGETS`) from frame `start`
    /// (1-based) with `init`, replacing its results from `start` on; its running job is
    /// cancelled first.
    pub fn start(
        self: &Arc<Self>,
        target: u32,
        start: usize,
        init: BBox,
        preset: Preset,
    ) -> Result<(), ServeError> {
        if !(1..=MAX_TARGETS).contains(&target) {
            return Err(ServeError::BadRequest(format!(
                "target {target}: targets are numbered 1 to {MAX_TARGETS}"
            )));
        }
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
            r.version += 1;
            let v = r.version;
            let t = r.targets.entry(target).or_default();
            t.stop();
            let n = t.frames.len().max(self.frame_count);
            t.frames.resize(n, None);
            t.versions.resize(n, 0);
            for i in start - 1..n {
                if t.frames[i].is_some() {
                    t.frames[i] = None;
                    t.versions[i] = v;
                }
            }
            t.running = true;
            t.error = None;
            t.fps = 0.0;
            t.preset = Some(preset.to_string());
            t.cancel = Some(cancel.clone());
            t.job
        };
        self.changed.send_modify(|v| *v += 1);
        let me = Arc::clone(self);
        std::thread::Builder::new()
            .name(format!("amcf-serve-{}-{target}", self.id))
            .spawn(move || me.run(target, job, frames, &params, init, &cancel))
            .map_err(|e| ServeError::Internal(format!("cannot start a tracking thread: {e}")))?;
        Ok(())
    }

    fn run(
        &self,
        target: u32,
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
                // The ground truth is target 1's (a benchmark sequence annotates one target).
                let gt = self
                    .groundtruth
                    .as_ref()
                    .filter(|_| target == 1)
                    .and_then(|g| g.get(step.number - 1))
                    .filter(|b| !b.has_nan());
                let result = FrameResult {
                    frame: step.number,
                    bbox: step.bbox.to_array(),
                    confidence: step.confidence,
                    state: step.state,
                    iou: gt.map(|g| iou(&step.bbox, g)),
                    centre_error: gt.map(|g| centre_error(&step.bbox, g)),
                };
                {
                    let mut r = self.results();
                    r.version += 1;
                    let v = r.version;
                    let Some(t) = r.targets.get_mut(&target).filter(|t| t.job == job) else {
                        return Ok(());
                    };
                    let i = step.number - 1;
                    if i >= t.frames.len() {
                        t.frames.resize(i + 1, None);
                        t.versions.resize(i + 1, 0);
                    }
                    t.frames[i] = Some(result);
                    t.versions[i] = v;
                    t.fps = count as f64 / tracking.max(1e-9);
                }
                self.changed.send_modify(|v| *v += 1);
            }
            Ok(())
        })();
        let mut r = self.results();
        r.version += 1;
        if let Some(t) = r.targets.get_mut(&target).filter(|t| t.job == job) {
            t.running = false;
            t.cancel = None;
            if let Err(e) = outcome {
                t.error = Some(e.to_string());
            }
        }
        drop(r);
        self.changed.send_modify(|v| *v += 1);
    }

    /// Stops the running job of `target`, or of every target.
    pub fn cancel(&self, target: Option<u32>) {
        let mut r = self.results();
        r.version += 1;
        for (id, t) in r.targets.iter_mut() {
            if target.map_or(true, |t| t == *id) {
                t.stop();
            }
        }
        drop(r);
        self.changed.send_modify(|v| *v += 1);
    }

    /// Removes a target: its job stops and its results go.
    pub fn remove_target(&self, target: u32) -> Result<(), ServeError> {
        let mut r = self.results();
        let mut t = r
            .targets
            .remove(&target)
            .ok_or_else(|| ServeError::NotFound(format!("no target {target} in this session")))?;
        t.stop();
        r.version += 1;
        let v = r.version;
        r.removed.push((target, v));
        drop(r);
        self.changed.send_modify(|v| *v += 1);
        Ok(())
    }
}

fn statuses(r: &Results) -> BTreeMap<u32, Status> {
    r.targets.iter().map(|(&id, t)| (id, t.status())).collect()
}

/// A state as its name (`tracking`, `uncertain`, `lost`), as `amcf track --state` writes it.
fn state_name<S: serde::Serializer>(state: &TrackState, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(state.as_str())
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
        s.cancel(None);
        Ok(())
    }

    /// Closes every session.
    pub fn clear(&self) {
        for (_, s) in self.map().drain() {
            s.cancel(None);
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
