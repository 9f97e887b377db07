//! Where the frames come from: an image folder or a video file, with a start/end/stride
//! selection, optionally decoded ahead on a background thread so that decoding overlaps tracking
//! (the external ../shared/docs/evaluation-protocol.md §8: `fps_end_to_end` then approaches the
//! slower of the two).
//!
//! Every source is an iterator of [`SourceFrame`]s in increasing frame number; after yielding an
//! error it yields nothing more.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::JoinHandle;

use crate::dataset::{list_frames, load_frame, read_groundtruth, Sequence};
use crate::dataset::{GROUNDTRUTH_FILE, IMAGE_DIR};
use crate::frames::{FrameSelection, SourceFrame};
use crate::metrics::{BBox, EvalError, Result};

/// A boxed frame source that can be moved to another thread.
pub type FrameStream = Box<dyn Iterator<Item = Result<SourceFrame>> + Send>;

/// When the frames of a folder are decoded relative to the tracker's steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decoding {
    /// On the tracking thread, each frame just before its step: no decoder runs beside the
    /// tracker, but decoding between steps evicts the tracker's data from the caches.
    InTurn,
    /// Ahead on a second thread holding up to this many decoded frames ([`Prefetch`]).
    Ahead(usize),
    /// All frames before the first step, held in memory (about 2.7 MB per 720p frame), as the
    /// side-by-side script times OpenCV's trackers: nothing else runs during tracking.
    First,
}

impl Default for Decoding {
    /// Ahead, [`Prefetch::DEFAULT_CAPACITY`] frames (the CLI's default).
    fn default() -> Self {
        Decoding::Ahead(Prefetch::DEFAULT_CAPACITY)
    }
}

impl Decoding {
    /// `Ahead(prefetch)`, or `InTurn` for 0 (the CLI's `--prefetch`).
    pub fn from_prefetch(prefetch: usize) -> Self {
        if prefetch == 0 {
            Decoding::InTurn
        } else {
            Decoding::Ahead(prefetch)
        }
    }
}

/// The selected frames of an image folder, decoded on the calling thread.
#[derive(Debug, Clone)]
pub struct FolderSource {
    frames: Vec<(usize, PathBuf)>,
    next: usize,
}

impl FolderSource {
    /// The frames of `seq` that `sel` selects; fails when it selects none.
    pub fn new(seq: &Sequence, sel: FrameSelection) -> Result<Self> {
        let frames: Vec<(usize, PathBuf)> = sel
            .numbers(seq.len())
            .map(|n| (n, seq.frames[n - 1].clone()))
            .collect();
        if frames.is_empty() {
            return Err(sel.past_end_error(seq.len(), &seq.dir.join(IMAGE_DIR)));
        }
        Ok(Self { frames, next: 0 })
    }

    /// Number of selected frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Always false: an opened source selects at least one frame.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// These frames as [`Decoding`] says: on the calling thread as they are taken, ahead on a
    /// background thread ([`Prefetch`]; `label` names the source in its errors), or all of
    /// them now (a frame that fails to decode ends the stream with its error, in its place).
    pub fn into_stream(self, label: &Path, decoding: Decoding) -> Result<FrameStream> {
        match decoding {
            Decoding::InTurn | Decoding::Ahead(0) => Ok(Box::new(self)),
            Decoding::Ahead(n) => Ok(Box::new(Prefetch::new(label, n, self)?)),
            Decoding::First => {
                // The source is fused after an error, so this stops at the first one.
                let mut frames = Vec::with_capacity(self.len());
                frames.extend(self);
                Ok(Box::new(frames.into_iter()))
            }
        }
    }
}

impl Iterator for FolderSource {
    type Item = Result<SourceFrame>;

    fn next(&mut self) -> Option<Self::Item> {
        let (number, path) = self.frames.get(self.next)?;
        let item = load_frame(path).map(|frame| SourceFrame {
            number: *number,
            frame,
        });
        // Fused after an error.
        self.next = if item.is_ok() {
            self.next + 1
        } else {
            self.frames.len()
        };
        Some(item)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.frames.len() - self.next;
        (0, Some(n))
    }
}

/// Decodes a source on a background thread into a bounded channel, so the consumer's work
/// (tracking) overlaps decoding. Yields the source's items unchanged and in order; dropping it
/// stops the thread after the frame it is decoding.
pub struct Prefetch {
    rx: Option<Receiver<Result<SourceFrame>>>,
    worker: Option<JoinHandle<()>>,
    label: PathBuf,
}

impl Prefetch {
    /// Frames decoded ahead by default: enough to absorb the jitter of JPEG decoding without
    /// holding many full-HD frames in memory.
    pub const DEFAULT_CAPACITY: usize = 3;

    /// Runs `open` and then the source it returns on a new thread, keeping up to `capacity`
    /// (at least 1) decoded frames ready. An error of `open` is the first and only item.
    /// `label` names the source in the error reported if the thread dies.
    pub fn spawn<S, F>(label: &Path, capacity: usize, open: F) -> Result<Self>
    where
        F: FnOnce() -> Result<S> + Send + 'static,
        S: Iterator<Item = Result<SourceFrame>>,
    {
        let (tx, rx) = std::sync::mpsc::sync_channel(capacity.max(1));
        let worker = std::thread::Builder::new()
            .name("amcf-decode".into())
            .spawn(move || decode_into(open, &tx))
            .map_err(|source| EvalError::Io {
                path: label.to_path_buf(),
                source,
            })?;
        Ok(Self {
            rx: Some(rx),
            worker: Some(worker),
            label: label.to_path_buf(),
        })
    }

    /// Prefetches an already opened source.
    pub fn new<S>(label: &Path, capacity: usize, source: S) -> Result<Self>
    where
        S: Iterator<Item = Result<SourceFrame>> + Send + 'static,
    {
        Self::spawn(label, capacity, move || Ok(source))
    }
}

fn decode_into<S, F>(open: F, tx: &SyncSender<Result<SourceFrame>>)
where
    F: FnOnce() -> Result<S>,
    S: Iterator<Item = Result<SourceFrame>>,
{
    let source = match open() {
        Ok(s) => s,
        Err(e) => {
            let _ = tx.send(Err(e));
            return;
        }
    };
    for item in source {
        let failed = item.is_err();
        // A closed channel means the consumer stopped: so do we.
        if tx.send(item).is_err() || failed {
            return;
        }
    }
}

impl Iterator for Prefetch {
    type Item = Result<SourceFrame>;

    fn next(&mut self) -> Option<Self::Item> {
        let rx = self.rx.as_ref()?;
        match rx.recv() {
            Ok(item) => {
                if item.is_err() {
                    self.rx = None;
                }
                Some(item)
            }
            Err(_) => {
                // The worker finished (or died): report a death instead of a short sequence.
                self.rx = None;
                let died = self.worker.take().map(|w| w.join().is_err())?;
                died.then(|| EvalError::Decode {
                    path: self.label.clone(),
                    reason: "the decoding thread stopped unexpectedly".into(),
                })
                .map(Err)
            }
        }
    }
}

impl Drop for Prefetch {
    fn drop(&mut self) {
        // Closing the channel first makes a blocked worker's `send` fail, so it returns.
        self.rx = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

/// Extensions recognised as video files.
pub const VIDEO_EXTENSIONS: [&str; 12] = [
    "mp4", "m4v", "mov", "mkv", "webm", "avi", "mpg", "mpeg", "ts", "mts", "wmv", "flv",
];

/// Whether `path` names a video file by its extension (any case).
pub fn is_video_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| VIDEO_EXTENSIONS.iter().any(|v| v.eq_ignore_ascii_case(e)))
}

/// What `amcf track` reads: a sequence folder (`img/` + optional `groundtruth_rect.txt`), a
/// plain folder of frames, or a video file (feature `video`).
#[derive(Debug, Clone)]
pub struct Input {
    /// Folder name or video file stem.
    pub name: String,
    /// The path given.
    pub path: PathBuf,
    /// Ground truth, one box per source frame, when the input has one.
    pub groundtruth: Option<Vec<BBox>>,
    /// Number of frames: exact for folders, the container's estimate for videos (`None` when
    /// it does not say).
    pub frame_count: Option<usize>,
    /// Frames per second of a video, when the container says.
    pub frame_rate: Option<f64>,
    /// Frame size `(width, height)` when known without decoding (videos).
    pub frame_size: Option<(usize, usize)>,
    kind: InputKind,
}

#[derive(Debug, Clone)]
enum InputKind {
    Folder(Sequence),
    #[cfg(feature = "video")]
    Video,
}

impl Input {
    /// Opens a folder or a video file. A video without the `video` feature gives
    /// [`EvalError::VideoUnsupported`].
    pub fn open(path: &Path) -> Result<Self> {
        if path.is_dir() {
            return Self::open_folder(path);
        }
        if !path.exists() {
            return Err(EvalError::MissingFile {
                path: path.to_path_buf(),
                what: "expected a sequence folder, a folder of frames or a video file",
            });
        }
        Self::open_video(path)
    }

    fn open_folder(path: &Path) -> Result<Self> {
        let seq = if path.join(IMAGE_DIR).is_dir() {
            Sequence::open(path)?
        } else {
            // A plain folder of frames, with its ground truth beside them if any.
            let frames = list_frames(path).map_err(|e| match e {
                EvalError::NoImages { .. } => EvalError::MissingFolder {
                    path: path.join(IMAGE_DIR),
                    what: "expected a sequence folder holding img/, or a folder of frames",
                },
                other => other,
            })?;
            let gt = path.join(GROUNDTRUTH_FILE);
            Sequence {
                name: folder_name(path),
                dir: path.to_path_buf(),
                frames,
                groundtruth: if gt.is_file() {
                    Some(read_groundtruth(&gt)?)
                } else {
                    None
                },
            }
        };
        Ok(Self::from_sequence(seq))
    }

    /// An input over an opened sequence.
    pub fn from_sequence(seq: Sequence) -> Self {
        Self {
            name: seq.name.clone(),
            path: seq.dir.clone(),
            groundtruth: seq.groundtruth.clone(),
            frame_count: Some(seq.len()),
            frame_rate: None,
            frame_size: None,
            kind: InputKind::Folder(seq),
        }
    }

    #[cfg(feature = "video")]
    fn open_video(path: &Path) -> Result<Self> {
        let info = crate::video::probe(path)?;
        Ok(Self {
            name: display_name(path),
            path: path.to_path_buf(),
            groundtruth: None,
            frame_count: info.frame_count,
            frame_rate: info.frame_rate,
            frame_size: Some((info.width, info.height)),
            kind: InputKind::Video,
        })
    }

    #[cfg(not(feature = "video"))]
    fn open_video(path: &Path) -> Result<Self> {
        if is_video_path(path) {
            return Err(EvalError::VideoUnsupported {
                path: path.to_path_buf(),
            });
        }
        Err(EvalError::NotADataset {
            path: path.to_path_buf(),
        })
    }

    /// The sequence of a folder input (its frame files and ground truth); `None` for a video.
    pub fn sequence(&self) -> Option<&Sequence> {
        match &self.kind {
            InputKind::Folder(seq) => Some(seq),
            #[cfg(feature = "video")]
            InputKind::Video => None,
        }
    }

    /// Whether this is a video file.
    pub fn is_video(&self) -> bool {
        !matches!(self.kind, InputKind::Folder(_))
    }

    /// Fails early when `sel` selects no frame of a folder (a video's frame count is only an
    /// estimate; its source reports the same error when it reaches the end).
    pub fn check_selection(&self, sel: FrameSelection) -> Result<()> {
        match (&self.kind, self.frame_count) {
            (InputKind::Folder(seq), Some(n)) if sel.count(n) == 0 => {
                Err(sel.past_end_error(n, &seq.dir.join(IMAGE_DIR)))
            }
            _ => Ok(()),
        }
    }

    /// How many frames `sel` selects, when the frame count is known.
    pub fn selected_count(&self, sel: FrameSelection) -> Option<usize> {
        self.frame_count.map(|n| sel.count(n))
    }

    /// The selected frames; with `prefetch > 0` decoded ahead on a background thread holding up
    /// to `prefetch` frames, else decoded on the calling thread (videos: on their own thread,
    /// one frame ahead, as FFmpeg's decoder state cannot move between threads).
    pub fn frames(&self, sel: FrameSelection, prefetch: usize) -> Result<FrameStream> {
        match &self.kind {
            InputKind::Folder(seq) => FolderSource::new(seq, sel)?
                .into_stream(&self.path, Decoding::from_prefetch(prefetch)),
            #[cfg(feature = "video")]
            InputKind::Video => {
                // The decoder is not `Send`, so it lives on its own thread even without
                // prefetching (then one frame at a time).
                let path = self.path.clone();
                Ok(Box::new(Prefetch::spawn(
                    &self.path,
                    prefetch.max(1),
                    move || crate::video::VideoSource::open(&path, sel),
                )?))
            }
        }
    }
}

fn folder_name(path: &Path) -> String {
    path.canonicalize()
        .ok()
        .as_deref()
        .unwrap_or(path)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

#[cfg(feature = "video")]
fn display_name(path: &Path) -> String {
    path.file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::OwnedFrame;
    use amcf::PixelFormat;

    use amcf_testdata::TestDir;

    /// Writes `n` gray 4x3 PNG frames whose pixels all equal the frame number, as `img/N.png`.
    fn numbered_sequence(dir: &Path, n: usize) -> Sequence {
        let img = dir.join(IMAGE_DIR);
        std::fs::create_dir_all(&img).unwrap();
        for k in 1..=n {
            let g = image::GrayImage::from_pixel(4, 3, image::Luma([k as u8]));
            g.save(img.join(format!("{k}.png"))).unwrap();
        }
        Sequence::open(dir).unwrap()
    }

    fn numbers(src: impl Iterator<Item = Result<SourceFrame>>) -> Vec<usize> {
        src.map(|f| {
            let f = f.unwrap();
            // Each frame's pixels hold its number: the right file was decoded.
            assert!(f.frame.data().iter().all(|&v| v as usize == f.number));
            f.number
        })
        .collect()
    }

    #[test]
    fn selection_arithmetic() {
        let s = FrameSelection::new(3, Some(10), 3).unwrap();
        assert_eq!(s.numbers(100).collect::<Vec<_>>(), [3, 6, 9]);
        assert_eq!(s.count(100), 3);
        assert_eq!(s.count(8), 2);
        assert_eq!(s.count(2), 0);
        assert!(s.contains(3) && s.contains(9) && !s.contains(4) && !s.contains(12));
        assert!(!s.is_past_end(10) && s.is_past_end(11));
        assert_eq!(FrameSelection::ALL.count(7), 7);
        assert!(FrameSelection::ALL.contains(1) && !FrameSelection::ALL.is_past_end(usize::MAX));
        assert!(matches!(
            FrameSelection::new(0, None, 1),
            Err(EvalError::Selection(_))
        ));
        assert!(matches!(
            FrameSelection::new(1, None, 0),
            Err(EvalError::Selection(_))
        ));
        assert!(matches!(
            FrameSelection::new(5, Some(4), 1),
            Err(EvalError::Selection(_))
        ));
    }

    #[test]
    fn folder_start_end_stride_pick_the_right_frames() {
        let tmp = TestDir::new("source-select");
        let seq = numbered_sequence(&tmp, 12);
        let all = FolderSource::new(&seq, FrameSelection::ALL).unwrap();
        assert_eq!(all.len(), 12);
        assert_eq!(numbers(all), (1..=12).collect::<Vec<_>>());
        let sel = FrameSelection::new(2, Some(11), 4).unwrap();
        assert_eq!(numbers(FolderSource::new(&seq, sel).unwrap()), [2, 6, 10]);
        let sel = FrameSelection::new(10, None, 1).unwrap();
        assert_eq!(numbers(FolderSource::new(&seq, sel).unwrap()), [10, 11, 12]);
        // The end may lie past the last frame.
        let sel = FrameSelection::new(12, Some(99), 5).unwrap();
        assert_eq!(numbers(FolderSource::new(&seq, sel).unwrap()), [12]);
        let sel = FrameSelection::new(13, None, 1).unwrap();
        let input = Input::from_sequence(seq.clone());
        assert!(matches!(
            input.check_selection(sel),
            Err(EvalError::Selection(_))
        ));
        assert!(input
            .check_selection(FrameSelection::new(12, None, 1).unwrap())
            .is_ok());
        let e = FolderSource::new(&seq, sel).unwrap_err();
        assert!(matches!(e, EvalError::Selection(_)), "{e}");
        assert!(
            e.to_string().contains("13") && e.to_string().contains("(12)"),
            "{e}"
        );
        // Through `Input`, with and without prefetching.
        let input = Input::open(&tmp).unwrap();
        assert!(!input.is_video());
        let sel = FrameSelection::new(1, None, 5).unwrap();
        assert_eq!(input.selected_count(sel), Some(3));
        for prefetch in [0, 2] {
            assert_eq!(numbers(input.frames(sel, prefetch).unwrap()), [1, 6, 11]);
        }
    }

    #[test]
    fn plain_folder_of_frames_is_an_input() {
        let tmp = TestDir::new("source-plain");
        numbered_sequence(&tmp, 3);
        let img = tmp.join(IMAGE_DIR);
        std::fs::write(img.join(GROUNDTRUTH_FILE), "1,1,2,2\n1,1,2,2\n2,1,2,2\n").unwrap();
        let input = Input::open(&img).unwrap();
        assert_eq!(input.frame_count, Some(3));
        assert_eq!(input.groundtruth.as_ref().map(|g| g[2].x), Some(2.0));
        let got = numbers(input.frames(FrameSelection::ALL, 0).unwrap());
        assert_eq!(got, [1, 2, 3]);
        let empty = TestDir::new("source-empty");
        let e = Input::open(&empty).unwrap_err();
        assert!(matches!(e, EvalError::MissingFolder { .. }), "{e}");
        let e = Input::open(&empty.join("nothing.mp4")).unwrap_err();
        assert!(matches!(e, EvalError::MissingFile { .. }), "{e}");
    }

    #[test]
    fn prefetch_yields_the_same_frames_in_order() {
        let tmp = TestDir::new("source-prefetch");
        let seq = numbered_sequence(&tmp, 9);
        let plain: Vec<SourceFrame> = FolderSource::new(&seq, FrameSelection::ALL)
            .unwrap()
            .map(|f| f.unwrap())
            .collect();
        for capacity in [1, 3, 100] {
            let src = FolderSource::new(&seq, FrameSelection::ALL).unwrap();
            let pre: Vec<SourceFrame> = Prefetch::new(&tmp, capacity, src)
                .unwrap()
                .map(|f| f.unwrap())
                .collect();
            assert_eq!(pre, plain);
        }
        // Stopping early (dropping a prefetcher blocked on a full channel) ends its thread.
        let src = FolderSource::new(&seq, FrameSelection::ALL).unwrap();
        let mut pre = Prefetch::new(&tmp, 1, src).unwrap();
        assert_eq!(pre.next().map(|f| f.unwrap().number), Some(1));
        drop(pre);
    }

    #[test]
    fn prefetch_propagates_decode_errors_and_stops() {
        let tmp = TestDir::new("source-corrupt");
        let seq = numbered_sequence(&tmp, 6);
        std::fs::write(&seq.frames[3], b"\x89PNG\r\n\x1a\nnot really").unwrap();
        for decoding in [Decoding::InTurn, Decoding::Ahead(2), Decoding::First] {
            let src = FolderSource::new(&seq, FrameSelection::ALL).unwrap();
            let items: Vec<Result<SourceFrame>> =
                src.into_stream(&tmp, decoding).unwrap().collect();
            assert_eq!(
                items.len(),
                4,
                "{decoding:?}: three frames, the error, then nothing"
            );
            assert!(items[..3].iter().all(|f| f.is_ok()));
            match &items[3] {
                Err(EvalError::Decode { path, .. }) => assert_eq!(path, &seq.frames[3]),
                other => panic!("{other:?}"),
            }
        }
        // An error while opening is the only item.
        let label = Path::new("x");
        let mut p = Prefetch::spawn(label, 2, || -> Result<FolderSource> {
            Err(EvalError::Selection("nope".into()))
        })
        .unwrap();
        assert!(matches!(p.next(), Some(Err(EvalError::Selection(_)))));
        assert!(p.next().is_none());
    }

    #[test]
    fn prefetch_reports_a_dead_worker() {
        let label = Path::new("clip.mp4");
        let source = (1..=3).map(|n| {
            if n == 3 {
                panic!("decoder bug");
            }
            Ok(SourceFrame {
                number: n,
                frame: OwnedFrame::new(1, 1, PixelFormat::Gray8, vec![n as u8]).unwrap(),
            })
        });
        // (The worker's panic message below is expected.)
        let items: Vec<_> = Prefetch::new(label, 1, source).unwrap().collect();
        assert_eq!(items.len(), 3);
        assert!(items[0].is_ok() && items[1].is_ok());
        assert!(
            matches!(&items[2], Err(EvalError::Decode { path, .. }) if path == label),
            "{:?}",
            items[2]
        );
    }

    #[test]
    fn video_paths() {
        assert!(is_video_path(Path::new("a/b.MP4")));
        assert!(is_video_path(Path::new("x.mkv")) && is_video_path(Path::new("x.avi")));
        assert!(!is_video_path(Path::new("x.jpg")) && !is_video_path(Path::new("mp4")));
    }

    #[cfg(not(feature = "video"))]
    #[test]
    fn video_without_the_feature_says_how_to_get_it() {
        let tmp = TestDir::new("source-nofeature");
        let clip = tmp.join("clip.mp4");
        std::fs::write(&clip, b"anything").unwrap();
        let e = Input::open(&clip).unwrap_err();
        assert!(matches!(e, EvalError::VideoUnsupported { .. }), "{e}");
        let msg = e.to_string();
        assert!(
            msg.contains("--features video") && msg.contains("clip.mp4"),
            "{msg}"
        );
        assert!(!msg.contains('\n'));
    }
}
