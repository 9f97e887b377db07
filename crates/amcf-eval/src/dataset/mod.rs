//! Datasets on disk: ground-truth files, sequence folders, benchmark roots and frame decoding
//! (the external ../shared/docs/evaluation-protocol.md §9).
//!
//! Layouts understood:
//! - a **sequence folder**: `img/` with `.jpg`/`.jpeg`/`.png` frames (natural order) and an
//!   optional `groundtruth_rect.txt`;
//! - a **folder of sequence folders**;
//! - a **benchmark root**: `sequences/<seq>/`, `anno/<seq>.txt` (UAV123) or `anno/<seq>_gt.txt`
//!   (UAVDT), `results/<Tracker>/<seq>.txt` and `results/fps_len.json`.

use std::cmp::Ordering;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use amcf::PixelFormat;

use crate::metrics::{
    aggregate, frame_errors, BBox, BenchmarkScore, Denominator, EvalError, FrameErrors, Protocol,
    Result, SequenceScore,
};
use crate::results::{read_results, result_path, FpsLenTable};
use crate::text::{io_err, parse_rows, read_text};

/// Name of a sequence folder's ground-truth file.
pub const GROUNDTRUTH_FILE: &str = "groundtruth_rect.txt";

/// Name of a sequence folder's image folder.
pub const IMAGE_DIR: &str = "img";

/// Parses a ground-truth text: one `x,y,w,h` row per frame, values separated by commas,
/// spaces, tabs or a mix, `NaN` allowed (a frame without a box), blank trailing lines
/// tolerated. `path` only names the source in errors; a text without boxes is an error.
pub fn parse_groundtruth(text: &str, path: &Path) -> Result<Vec<BBox>> {
    let (boxes, _) = parse_rows(text, path, false)?;
    if boxes.is_empty() {
        return Err(EvalError::Parse {
            path: path.to_path_buf(),
            line: 1,
            reason: "the file holds no boxes".into(),
        });
    }
    Ok(boxes)
}

/// Reads a ground-truth file (`groundtruth_rect.txt`, `anno/<seq>.txt`, `anno/<seq>_gt.txt`).
pub fn read_groundtruth(path: &Path) -> Result<Vec<BBox>> {
    parse_groundtruth(&read_text(path)?, path)
}

/// Natural order of file names: digit runs compare by value, so `2.jpg < 10.jpg`; ties (e.g.
/// `2` and `02`) fall back to plain byte order, so the order is total.
pub fn natural_cmp(a: &str, b: &str) -> Ordering {
    let (x, y) = (a.as_bytes(), b.as_bytes());
    let (mut i, mut j) = (0, 0);
    while i < x.len() && j < y.len() {
        if x[i].is_ascii_digit() && y[j].is_ascii_digit() {
            let si = i;
            while i < x.len() && x[i].is_ascii_digit() {
                i += 1;
            }
            let sj = j;
            while j < y.len() && y[j].is_ascii_digit() {
                j += 1;
            }
            let da = trim_zeros(&x[si..i]);
            let db = trim_zeros(&y[sj..j]);
            let ord = da.len().cmp(&db.len()).then_with(|| da.cmp(db));
            if ord != Ordering::Equal {
                return ord;
            }
        } else {
            let ord = x[i].cmp(&y[j]);
            if ord != Ordering::Equal {
                return ord;
            }
            i += 1;
            j += 1;
        }
    }
    (x.len() - i).cmp(&(y.len() - j)).then_with(|| a.cmp(b))
}

fn trim_zeros(d: &[u8]) -> &[u8] {
    let n = d.iter().take_while(|&&c| c == b'0').count();
    &d[n..]
}

fn is_image_name(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| {
            let e = e.to_ascii_lowercase();
            e == "jpg" || e == "jpeg" || e == "png"
        })
        .unwrap_or(false)
}

/// Sub-directories of `dir`, natural-sorted by name.
pub(crate) fn subdirs(dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_err(dir))? {
        let entry = entry.map_err(io_err(dir))?;
        let path = entry.path();
        if path.is_dir() {
            out.push((entry.file_name().to_string_lossy().into_owned(), path));
        }
    }
    out.sort_by(|a, b| natural_cmp(&a.0, &b.0));
    Ok(out)
}

/// The frames (`.jpg`, `.jpeg`, `.png`, any case) of an image folder in natural order.
pub fn list_frames(img_dir: &Path) -> Result<Vec<PathBuf>> {
    if !img_dir.is_dir() {
        return Err(EvalError::MissingFolder {
            path: img_dir.to_path_buf(),
            what: "a sequence folder holds its frames in img/ (img/000001.jpg, ...)",
        });
    }
    let mut names = Vec::new();
    for entry in std::fs::read_dir(img_dir).map_err(io_err(img_dir))? {
        let path = entry.map_err(io_err(img_dir))?.path();
        if path.is_file() && is_image_name(&path) {
            names.push(path);
        }
    }
    if names.is_empty() {
        return Err(EvalError::NoImages {
            path: img_dir.to_path_buf(),
        });
    }
    names.sort_by(|a, b| {
        natural_cmp(
            &a.file_name().unwrap_or_default().to_string_lossy(),
            &b.file_name().unwrap_or_default().to_string_lossy(),
        )
    });
    Ok(names)
}

/// A decoded frame that owns its pixels: RGB u8, or gray u8 kept as gray.
#[derive(Debug, Clone, PartialEq)]
pub struct OwnedFrame {
    width: usize,
    height: usize,
    format: PixelFormat,
    data: Vec<u8>,
}

impl OwnedFrame {
    /// Wraps tightly packed pixels; `format` must be `Rgb8` or `Gray8`, sizes non-zero and
    /// `data.len() == width * height * bpp`, else `None`.
    pub fn new(width: usize, height: usize, format: PixelFormat, data: Vec<u8>) -> Option<Self> {
        let bpp = match format {
            PixelFormat::Rgb8 | PixelFormat::Gray8 => format.bytes_per_pixel(),
            PixelFormat::Bgr8 | PixelFormat::Rgba8 => return None,
        };
        let ok = width > 0
            && height > 0
            && width
                .checked_mul(height)
                .and_then(|n| n.checked_mul(bpp))
                .is_some_and(|n| n == data.len());
        ok.then_some(OwnedFrame {
            width,
            height,
            format,
            data,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// `Rgb8` or `Gray8`.
    pub fn format(&self) -> PixelFormat {
        self.format
    }

    /// Tightly packed pixels, row-major.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The pixels, giving up ownership.
    pub fn into_data(self) -> Vec<u8> {
        self.data
    }

    /// A borrowed view for the tracker.
    pub fn as_frame(&self) -> amcf::Frame<'_> {
        let stride = self.width * self.format.bytes_per_pixel();
        // Invariant of `new`/decoding: non-empty, packed, Rgb8 or Gray8, so this cannot fail.
        amcf::Frame::new(&self.data, self.width, self.height, stride, self.format)
            .expect("OwnedFrame always holds a valid packed frame")
    }
}

/// Decodes an encoded image (JPEG or PNG, recognised by content, else by `path`'s extension)
/// into RGB u8, or gray u8 for gray images. Alpha is dropped and 16-bit samples are scaled to
/// 8 bits. `path` names the source in errors.
pub fn decode_frame(bytes: &[u8], path: &Path) -> Result<OwnedFrame> {
    let fail = |reason: String| EvalError::Decode {
        path: path.to_path_buf(),
        reason,
    };
    let mut reader = image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| fail(e.to_string()))?;
    if reader.format().is_none() {
        match image::ImageFormat::from_path(path) {
            Ok(f) => reader.set_format(f),
            Err(_) => return Err(fail("not a JPEG or PNG image".into())),
        }
    }
    if reader.format() == Some(image::ImageFormat::Jpeg) && !jpeg_is_complete(bytes) {
        // The JPEG decoder fills a cut-off scan with gray instead of failing.
        return Err(fail(
            "truncated JPEG (no end-of-image marker after the last scan)".into(),
        ));
    }
    #[cfg(feature = "libjpeg")]
    if reader.format() == Some(image::ImageFormat::Jpeg) {
        return decode_jpeg_libjpeg(bytes).map_err(|e| fail(e.to_string()));
    }
    let img = reader.decode().map_err(|e| fail(e.to_string()))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (format, data) = match img {
        image::DynamicImage::ImageLuma8(g) => (PixelFormat::Gray8, g.into_raw()),
        image::DynamicImage::ImageRgb8(c) => (PixelFormat::Rgb8, c.into_raw()),
        image::DynamicImage::ImageLumaA8(_)
        | image::DynamicImage::ImageLuma16(_)
        | image::DynamicImage::ImageLumaA16(_) => (PixelFormat::Gray8, img.to_luma8().into_raw()),
        other => (PixelFormat::Rgb8, other.to_rgb8().into_raw()),
    };
    OwnedFrame::new(w, h, format, data).ok_or_else(|| fail(format!("image is {w}x{h} pixels")))
}

/// Decodes a JPEG with libjpeg-turbo's algorithms (the mozjpeg build of its decoder: ISLOW
/// integer IDCT, fancy upsampling), which is what the reference run's frames were decoded
/// with; the pure-Rust decoder differs by up to 3 levels, enough to move a correlation filter's
/// decisions. Gray JPEGs stay gray.
#[cfg(feature = "libjpeg")]
fn decode_jpeg_libjpeg(bytes: &[u8]) -> std::io::Result<OwnedFrame> {
    let d = mozjpeg::Decompress::with_markers(&[]).from_mem(bytes)?;
    let gray = d.color_space() == mozjpeg::ColorSpace::JCS_GRAYSCALE;
    let (w, h, format, data) = if gray {
        let mut img = d.grayscale()?;
        let (w, h) = (img.width(), img.height());
        let data: Vec<u8> = img.read_scanlines()?;
        img.finish()?;
        (w, h, PixelFormat::Gray8, data)
    } else {
        let mut img = d.rgb()?;
        let (w, h) = (img.width(), img.height());
        // Interleaved bytes straight from the decoder (no copy of the frame afterwards).
        let data: Vec<u8> = img.read_scanlines()?;
        img.finish()?;
        (w, h, PixelFormat::Rgb8, data)
    };
    OwnedFrame::new(w, h, format, data).ok_or_else(|| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("image is {w}x{h} pixels"),
        )
    })
}

/// Whether a JPEG stream has an end-of-image marker (FF D9) after its last start-of-scan
/// (FF DA). Neither byte pair can occur inside entropy-coded data (0xFF is stuffed there), and
/// an EXIF thumbnail's markers come before the main scan.
fn jpeg_is_complete(bytes: &[u8]) -> bool {
    let last = |m: u8| bytes.windows(2).rposition(|w| w[0] == 0xFF && w[1] == m);
    matches!((last(0xDA), last(0xD9)), (Some(sos), Some(eoi)) if eoi > sos)
}

/// Reads and decodes one frame file (see [`decode_frame`]).
pub fn load_frame(path: &Path) -> Result<OwnedFrame> {
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    decode_frame(&bytes, path)
}

/// A sequence folder: its frames and, if present, its ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    /// Folder name.
    pub name: String,
    /// The sequence folder.
    pub dir: PathBuf,
    /// Frame files in natural order.
    pub frames: Vec<PathBuf>,
    /// Ground truth (`groundtruth_rect.txt`, or the benchmark's `anno/` file), one box per frame.
    pub groundtruth: Option<Vec<BBox>>,
}

impl Sequence {
    /// Opens `<dir>/img/` and `<dir>/groundtruth_rect.txt` (optional).
    pub fn open(dir: &Path) -> Result<Self> {
        if !dir.is_dir() {
            return Err(EvalError::MissingFolder {
                path: dir.to_path_buf(),
                what: "expected a sequence folder holding img/",
            });
        }
        let frames = list_frames(&dir.join(IMAGE_DIR))?;
        let gt = dir.join(GROUNDTRUTH_FILE);
        let groundtruth = if gt.is_file() {
            Some(read_groundtruth(&gt)?)
        } else {
            None
        };
        Ok(Sequence {
            name: folder_name(dir),
            dir: dir.to_path_buf(),
            frames,
            groundtruth,
        })
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether the sequence has no frames (never true for an opened sequence).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Decodes frame `index` (0-based).
    pub fn load_frame(&self, index: usize) -> Result<OwnedFrame> {
        match self.frames.get(index) {
            Some(p) => load_frame(p),
            None => Err(EvalError::MissingFile {
                path: self.dir.join(IMAGE_DIR),
                what: "the frame index is past the last frame of the sequence",
            }),
        }
    }
}

fn folder_name(dir: &Path) -> String {
    // A path like "." has no file name; canonicalising gives the real one when possible.
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .or_else(|| {
            dir.canonicalize()
                .ok()
                .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        })
        .unwrap_or_default()
}

/// How a benchmark's MATLAB kit divides its curves (§5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LengthRule {
    /// UAV123 kit: the number of annotation rows.
    #[default]
    AnnotationRows,
    /// UAVDT kit: the result's `len` (from `results/fps_len.json`, else its row count).
    ResultLen,
}

/// A benchmark root (§9).
#[derive(Debug, Clone, PartialEq)]
pub struct Benchmark {
    /// The root folder.
    pub root: PathBuf,
    /// Sequence names (from `anno/` and `sequences/`), natural-sorted.
    pub sequences: Vec<String>,
    /// The denominator rule: `ResultLen` when the annotations are UAVDT's `<seq>_gt.txt`.
    pub length_rule: LengthRule,
    /// `results/fps_len.json`, when present.
    pub fps_len: Option<FpsLenTable>,
}

/// Per-sequence and whole-benchmark scores of one tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerScores {
    /// The tracker (results folder name).
    pub tracker: String,
    /// `(sequence, score)` in the order asked for.
    pub per_sequence: Vec<(String, SequenceScore)>,
    /// The aggregate.
    pub overall: BenchmarkScore,
}

impl Benchmark {
    /// Folder of annotations.
    pub fn anno_dir(&self) -> PathBuf {
        self.root.join("anno")
    }

    /// Folder of sequence folders.
    pub fn sequences_dir(&self) -> PathBuf {
        self.root.join("sequences")
    }

    /// Folder of result folders, one per tracker.
    pub fn results_dir(&self) -> PathBuf {
        self.root.join("results")
    }

    /// Opens a root holding `anno/` and/or `sequences/` (plus optional `results/`).
    pub fn open(root: &Path) -> Result<Self> {
        if !root.is_dir() {
            return Err(EvalError::MissingFolder {
                path: root.to_path_buf(),
                what: "expected a benchmark root holding sequences/ or anno/",
            });
        }
        let anno = root.join("anno");
        let seqs = root.join("sequences");
        if !anno.is_dir() && !seqs.is_dir() {
            return Err(EvalError::NotADataset {
                path: root.to_path_buf(),
            });
        }
        let mut names: Vec<String> = Vec::new();
        let mut plain = 0usize;
        let mut suffixed = 0usize;
        if anno.is_dir() {
            for entry in std::fs::read_dir(&anno).map_err(io_err(&anno))? {
                let path = entry.map_err(io_err(&anno))?.path();
                if !path.is_file() || path.extension().and_then(|e| e.to_str()) != Some("txt") {
                    continue;
                }
                let stem = path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                match stem.strip_suffix("_gt") {
                    Some(s) => {
                        suffixed += 1;
                        names.push(s.to_string());
                    }
                    None => {
                        plain += 1;
                        names.push(stem);
                    }
                }
            }
        }
        if seqs.is_dir() {
            for (name, _) in subdirs(&seqs)? {
                names.push(name);
            }
        }
        names.sort_by(|a, b| natural_cmp(a, b));
        names.dedup();
        let fps_path = root.join("results").join("fps_len.json");
        let fps_len = if fps_path.is_file() {
            Some(FpsLenTable::read(&fps_path)?)
        } else {
            None
        };
        Ok(Benchmark {
            root: root.to_path_buf(),
            sequences: names,
            length_rule: if suffixed > plain {
                LengthRule::ResultLen
            } else {
                LengthRule::AnnotationRows
            },
            fps_len,
        })
    }

    fn check_name(&self, name: &str) -> Result<()> {
        if self.sequences.iter().any(|s| s == name) {
            Ok(())
        } else {
            Err(EvalError::UnknownSequence {
                root: self.root.clone(),
                name: name.to_string(),
            })
        }
    }

    /// The annotation file of a sequence: `anno/<seq>.txt`, `anno/<seq>_gt.txt` or
    /// `sequences/<seq>/groundtruth_rect.txt`, the first that exists.
    pub fn annotation_path(&self, name: &str) -> Result<PathBuf> {
        self.check_name(name)?;
        let candidates = [
            self.anno_dir().join(format!("{name}.txt")),
            self.anno_dir().join(format!("{name}_gt.txt")),
            self.sequences_dir().join(name).join(GROUNDTRUTH_FILE),
        ];
        let fallback = candidates[2].clone();
        candidates
            .into_iter()
            .find(|p| p.is_file())
            .ok_or(EvalError::MissingFile {
                path: fallback,
                what: "no annotation for this sequence in anno/ or its sequence folder",
            })
    }

    /// The ground truth of a sequence.
    pub fn annotation(&self, name: &str) -> Result<Vec<BBox>> {
        read_groundtruth(&self.annotation_path(name)?)
    }

    /// Opens `sequences/<name>/`; its ground truth falls back to the `anno/` file.
    pub fn sequence(&self, name: &str) -> Result<Sequence> {
        self.check_name(name)?;
        let mut seq = Sequence::open(&self.sequences_dir().join(name))?;
        if seq.groundtruth.is_none() {
            seq.groundtruth = Some(self.annotation(name)?);
        }
        Ok(seq)
    }

    /// Names of the sequences whose frames are present (`sequences/<seq>/img/`).
    pub fn sequences_with_frames(&self) -> Vec<String> {
        self.sequences
            .iter()
            .filter(|s| self.sequences_dir().join(s).join(IMAGE_DIR).is_dir())
            .cloned()
            .collect()
    }

    /// Tracker names: the folders under `results/`, natural-sorted (empty without `results/`).
    pub fn trackers(&self) -> Result<Vec<String>> {
        let dir = self.results_dir();
        if !dir.is_dir() {
            return Ok(Vec::new());
        }
        Ok(subdirs(&dir)?.into_iter().map(|(n, _)| n).collect())
    }

    /// The denominator of one result under this benchmark's [`LengthRule`].
    fn denominator(&self, tracker: &str, name: &str, rows: usize) -> Denominator {
        match self.length_rule {
            LengthRule::AnnotationRows => Denominator::AnnotationRows,
            LengthRule::ResultLen => Denominator::ResultLen(
                self.fps_len
                    .as_ref()
                    .and_then(|t| t.get(tracker, name))
                    .map(|e| e.len)
                    .unwrap_or(rows),
            ),
        }
    }

    /// Per-frame values of one result with the denominator its curves use.
    fn errors_and_denominator(
        &self,
        tracker: &str,
        name: &str,
        protocol: Protocol,
    ) -> Result<(FrameErrors, Denominator)> {
        let anno_path = self.annotation_path(name)?;
        let anno = read_groundtruth(&anno_path)?;
        let res_path = result_path(&self.results_dir(), tracker, name);
        let res = read_results(&res_path)?;
        let errors = frame_errors(&res, &anno, protocol).map_err(|e| match e {
            EvalError::LengthMismatch {
                results,
                annotation,
            } => EvalError::SequenceLengthMismatch {
                results_path: res_path.clone(),
                annotation_path: anno_path.clone(),
                results,
                annotation,
            },
            other => other,
        })?;
        Ok((errors, self.denominator(tracker, name, res.len())))
    }

    /// Per-frame centre errors and overlaps of `results/<tracker>/<seq>.txt` (for plots).
    pub fn frame_errors(
        &self,
        tracker: &str,
        name: &str,
        protocol: Protocol,
    ) -> Result<FrameErrors> {
        Ok(self.errors_and_denominator(tracker, name, protocol)?.0)
    }

    /// Scores one tracker's `results/<tracker>/<seq>.txt` on one sequence.
    pub fn score_sequence(
        &self,
        tracker: &str,
        name: &str,
        protocol: Protocol,
    ) -> Result<SequenceScore> {
        let (errors, denominator) = self.errors_and_denominator(tracker, name, protocol)?;
        SequenceScore::from_errors(&errors, protocol, denominator)
    }

    /// Scores a tracker on the given sequences and aggregates them (§4, §6).
    pub fn score_tracker_on<S: AsRef<str>>(
        &self,
        tracker: &str,
        names: &[S],
        protocol: Protocol,
    ) -> Result<TrackerScores> {
        let mut per_sequence = Vec::with_capacity(names.len());
        for name in names {
            let name = name.as_ref();
            per_sequence.push((
                name.to_string(),
                self.score_sequence(tracker, name, protocol)?,
            ));
        }
        let scores: Vec<SequenceScore> = per_sequence.iter().map(|(_, s)| *s).collect();
        Ok(TrackerScores {
            tracker: tracker.to_string(),
            overall: aggregate(&scores, protocol)?,
            per_sequence,
        })
    }

    /// Scores a tracker on every sequence of the benchmark.
    pub fn score_tracker(&self, tracker: &str, protocol: Protocol) -> Result<TrackerScores> {
        self.score_tracker_on(tracker, &self.sequences, protocol)
    }
}

/// What a path holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Dataset {
    /// One sequence folder.
    Sequence(Sequence),
    /// A folder of sequence folders (natural order).
    Sequences(Vec<Sequence>),
    /// A benchmark root.
    Benchmark(Benchmark),
}

/// Recognises a sequence folder (has `img/`), a benchmark root (has `sequences/` or `anno/`) or
/// a folder of sequence folders (sub-folders with `img/`; others are ignored).
pub fn discover(path: &Path) -> Result<Dataset> {
    if !path.is_dir() {
        return Err(EvalError::MissingFolder {
            path: path.to_path_buf(),
            what: "expected a sequence folder, a folder of sequences or a benchmark root",
        });
    }
    if path.join(IMAGE_DIR).is_dir() {
        return Sequence::open(path).map(Dataset::Sequence);
    }
    if path.join("sequences").is_dir() || path.join("anno").is_dir() {
        return Benchmark::open(path).map(Dataset::Benchmark);
    }
    let mut seqs = Vec::new();
    for (_, dir) in subdirs(path)? {
        if dir.join(IMAGE_DIR).is_dir() {
            seqs.push(Sequence::open(&dir)?);
        }
    }
    if seqs.is_empty() {
        return Err(EvalError::NotADataset {
            path: path.to_path_buf(),
        });
    }
    Ok(Dataset::Sequences(seqs))
}

#[cfg(test)]
mod tests;
