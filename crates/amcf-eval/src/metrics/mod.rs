//! One-pass evaluation (OPE) metrics: per-frame centre error and overlap, per-sequence precision
//! and success curves, and their aggregation over a benchmark, exactly as the UAV123/UAVDT MATLAB
//! toolkits and got10k compute them (the external ../shared/docs/evaluation-protocol.md §2-§7).
//!
//! Also home of the crate's error type [`EvalError`], which every module of this crate returns.

use std::path::PathBuf;

/// MATLAB's `eps` (2^-52), added to the denominators of the MATLAB curves (§3 step 6).
pub const MATLAB_EPS: f64 = f64::EPSILON;

/// Number of centre-error thresholds, 0..=50 px (§3 step 6).
pub const PRECISION_THRESHOLDS: usize = 51;

/// Number of overlap thresholds, 0, 0.05, ..., 1 (§3 step 6).
pub const SUCCESS_THRESHOLDS: usize = 21;

/// Index of the 20 px threshold in a precision curve (§4: "element 21" in MATLAB).
pub const PRECISION_20_INDEX: usize = 20;

/// Index of the IoU 0.5 threshold in a success curve (§4: "element 11" in MATLAB).
pub const SUCCESS_50_INDEX: usize = 10;

/// Everything that can go wrong while reading datasets and results or scoring them.
///
/// Messages name the file (and line) involved and say what to do.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A file or folder could not be read or written.
    #[error("cannot access {}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A line of a box file (ground truth or results) is malformed.
    #[error("{}:{line}: {reason}; expected one `x,y,w,h` box per line (comma, space or tab separated, `NaN` for an absent target)", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A line of a box file has the wrong number of values.
    #[error("{}:{line}: found {found} values where {expected} were expected; each line must hold one `x,y,w,h` box", path.display())]
    ColumnCount {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Values found on the line.
        found: usize,
        /// What the file kind allows, e.g. "4" or "4 or 5".
        expected: &'static str,
    },
    /// Results and annotation of a sequence have different lengths (§3, interpretation).
    #[error("results have {results} rows but the annotation has {annotation}: the result must hold one box per annotated frame (re-run the tracker on the whole sequence)")]
    LengthMismatch {
        /// Rows in the results.
        results: usize,
        /// Rows in the annotation.
        annotation: usize,
    },
    /// Same as [`EvalError::LengthMismatch`], with the files involved.
    #[error("{} has {results} rows but its annotation {} has {annotation}: the result must hold one box per annotated frame (re-run the tracker on the whole sequence)", results_path.display(), annotation_path.display())]
    SequenceLengthMismatch {
        /// The result file.
        results_path: PathBuf,
        /// The annotation file.
        annotation_path: PathBuf,
        /// Rows in the results.
        results: usize,
        /// Rows in the annotation.
        annotation: usize,
    },
    /// An extra column (confidence or state) given on write does not match the boxes.
    #[error("{values} {column} values for {boxes} boxes: give one {column} per box, or none")]
    ColumnLength {
        /// Which column: `confidence` or `state`.
        column: &'static str,
        /// Boxes to write.
        boxes: usize,
        /// Values given.
        values: usize,
    },
    /// A sequence has no frames (empty annotation), so it cannot be scored.
    #[error(
        "the sequence has no annotated frames: an annotation needs at least the first frame's box"
    )]
    EmptySequence,
    /// The UAVDT denominator `len` is zero while the sequence has frames.
    #[error(
        "the result length `len` is 0 for a sequence of {frames} frames: fix `len` in fps_len.json"
    )]
    ZeroLength {
        /// Frames in the sequence.
        frames: usize,
    },
    /// Under the got10k protocol, no frame has ground truth without NaN.
    #[error("no frame of the sequence has a valid (non-NaN) ground-truth box, so the got10k protocol cannot score it")]
    NoValidFrames,
    /// Nothing to aggregate.
    #[error("no sequences to aggregate: score at least one sequence first")]
    NoSequences,
    /// The tracker rejected a frame or the initial box.
    #[error("{sequence}, frame {frame}: {source}")]
    Tracker {
        /// The sequence.
        sequence: String,
        /// 1-based frame number.
        frame: usize,
        /// The tracker's error.
        source: amcf::Error,
    },
    /// A sequence asked for is not among a dataset's sequences with frames.
    #[error("--sequences: {} has no sequence {name:?} with frames (it has: {})", root.display(), known.join(", "))]
    NotSelectable {
        /// The dataset.
        root: PathBuf,
        /// The name asked for.
        name: String,
        /// The sequences it has.
        known: Vec<String>,
    },
    /// A stored run (`.runs/<seq>.json`) cannot be read back.
    #[error("{}: not a run record ({reason}); delete it to track the sequence again", path.display())]
    MalformedRecord {
        /// The record.
        path: std::path::PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A sequence has neither ground truth nor an initial box.
    #[error("sequence `{sequence}` has no ground truth, so there is no initial box: give one with --init X,Y,W,H")]
    NoInitialBox {
        /// The sequence.
        sequence: String,
    },
    /// A folder that should exist does not.
    #[error("{} not found: {what}", path.display())]
    MissingFolder {
        /// The folder.
        path: PathBuf,
        /// What was expected there.
        what: &'static str,
    },
    /// A file that should exist does not.
    #[error("{} not found: {what}", path.display())]
    MissingFile {
        /// The file.
        path: PathBuf,
        /// What it should hold.
        what: &'static str,
    },
    /// A sequence's image folder holds no .jpg, .jpeg or .png file.
    #[error("no .jpg, .jpeg or .png frames in {}: put the frames of the sequence there", path.display())]
    NoImages {
        /// The image folder.
        path: PathBuf,
    },
    /// A sequence whose ground truth is withheld (only its first box is given).
    #[error("sequence `{sequence}` has only its first box (the split's ground truth is withheld): its results can be written and submitted to the benchmark's server, not scored here")]
    Unscored {
        /// The sequence.
        sequence: String,
    },
    /// An evaluation of sequences with ground truth and of sequences with only their first box.
    #[error("`{scored}` has ground truth but `{withheld}` has only its first box: evaluate the scored and the withheld sequences separately (--sequences)")]
    MixedGroundTruth {
        /// A sequence with ground truth.
        scored: String,
        /// A sequence without.
        withheld: String,
    },
    /// A folder in a known benchmark layout that is laid out wrongly, or holds several versions
    /// or splits to choose from.
    #[error("{}: {reason}", path.display())]
    Layout {
        /// The folder or file.
        path: PathBuf,
        /// What is wrong, and what to give instead.
        reason: String,
    },
    /// A path is neither a sequence folder, a folder of sequence folders nor a benchmark root.
    #[error("{} is not a dataset: expected a sequence folder (with img/), a folder of sequence folders, a benchmark root (with sequences/ or anno/), or a benchmark in its own layout (UAV123, UAV20L, UAVDT, GOT-10k, LaSOT, VOT, TrackingNet)", path.display())]
    NotADataset {
        /// The path.
        path: PathBuf,
    },
    /// A sequence name is not part of a benchmark.
    #[error("sequence `{name}` is not in the benchmark at {}: check the name against its anno/ or sequences/ folder", root.display())]
    UnknownSequence {
        /// The benchmark root.
        root: PathBuf,
        /// The sequence asked for.
        name: String,
    },
    /// An image file could not be decoded.
    #[error("cannot decode image {}: {reason}; the file may be corrupt or truncated, replace it", path.display())]
    Decode {
        /// The image.
        path: PathBuf,
        /// The decoder's message.
        reason: String,
    },
    /// A JSON file is malformed.
    #[error("malformed JSON in {}: {reason}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The parser's message.
        reason: String,
    },
    /// A video file could not be opened, decoded or written.
    #[error("video {}{}: {reason}", path.display(), frame.map(|n| format!(", frame {n}")).unwrap_or_default())]
    Video {
        /// The video file.
        path: PathBuf,
        /// 1-based frame number, when the failure concerns one frame.
        frame: Option<usize>,
        /// What went wrong, with FFmpeg's message.
        reason: String,
    },
    /// A video file was given to a build without the `video` feature.
    #[error("{} is a video file, but this amcf was built without video support: rebuild with `--features video` (needs the FFmpeg development packages), or give a folder of frames", path.display())]
    VideoUnsupported {
        /// The video file.
        path: PathBuf,
    },
    /// A UAV123 attribute file (`anno/att/<seq>.txt`) is malformed.
    #[error("{}: {reason}; an attribute file holds one line of 12 comma-separated 0/1 flags (SV, ARC, LR, FM, FOC, POC, OV, BC, IV, VC, CM, SOB)", path.display())]
    AttributeFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// An attribute folder holds a file for none of the sequences scored.
    #[error("{} holds no attribute file <seq>.txt for any of the {sequences} sequences scored: give the benchmark's anno/att folder with --attributes DIR", dir.display())]
    NoAttributeFiles {
        /// The attribute folder.
        dir: PathBuf,
        /// Sequences scored.
        sequences: usize,
    },
    /// A confidence file or column does not give one number per result row.
    #[error("{}: {reason}", path.display())]
    ConfidenceFile {
        /// The result or `<seq>_confidence.value` file.
        path: PathBuf,
        /// What is wrong, with the line where it applies.
        reason: String,
    },
    /// The long-term measures need frames with the target after the first frame.
    #[error("none of the {frames} frames after the first has the target (NaN ground truth), so the long-term tracking recall is undefined: leave this sequence out")]
    NoVisibleTarget {
        /// Frames after the first.
        frames: usize,
    },
    /// An error in one named sequence.
    #[error("sequence `{sequence}`: {source}")]
    InSequence {
        /// The sequence.
        sequence: String,
        /// The error.
        source: Box<EvalError>,
    },
    /// A start/end/stride frame selection that selects nothing or is malformed.
    #[error("invalid frame selection: {0}")]
    Selection(String),
    /// Drawing or writing rendered frames failed.
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, EvalError>;

/// An axis-aligned box `x, y, w, h` in 1-based pixel coordinates covering the inclusive pixel
/// range `x ..= x+w-1`, `y ..= y+h-1` (§2). All-NaN means "target absent".
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BBox {
    /// Left column (1-based).
    pub x: f64,
    /// Top row (1-based).
    pub y: f64,
    /// Width in pixels.
    pub w: f64,
    /// Height in pixels.
    pub h: f64,
}

impl BBox {
    /// A box from its four values.
    pub const fn new(x: f64, y: f64, w: f64, h: f64) -> Self {
        BBox { x, y, w, h }
    }

    /// The all-NaN box of an absent target.
    pub const NAN: BBox = BBox::new(f64::NAN, f64::NAN, f64::NAN, f64::NAN);

    /// The toolkit centre `(x + (w-1)/2, y + (h-1)/2)` (§2).
    pub fn centre(&self) -> (f64, f64) {
        (self.x + (self.w - 1.0) / 2.0, self.y + (self.h - 1.0) / 2.0)
    }

    /// Whether any of the four values is NaN.
    pub fn has_nan(&self) -> bool {
        self.x.is_nan() || self.y.is_nan() || self.w.is_nan() || self.h.is_nan()
    }

    /// Whether all four values are NaN.
    pub fn all_nan(&self) -> bool {
        self.x.is_nan() && self.y.is_nan() && self.w.is_nan() && self.h.is_nan()
    }

    /// The MATLAB validity test of a ground-truth row: all four values > 0 (§3 step 4).
    pub fn is_valid_gt(&self) -> bool {
        self.x > 0.0 && self.y > 0.0 && self.w > 0.0 && self.h > 0.0
    }

    /// The values as `[x, y, w, h]`.
    pub fn to_array(&self) -> [f64; 4] {
        [self.x, self.y, self.w, self.h]
    }
}

impl From<[f64; 4]> for BBox {
    fn from(v: [f64; 4]) -> Self {
        BBox::new(v[0], v[1], v[2], v[3])
    }
}

/// Which toolkit's rules to apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Protocol {
    /// The UAV123/UAVDT/OTB MATLAB toolkits (§3, §4): invalid-prediction replacement, −1 for
    /// invalid ground truth, denominator per [`Denominator`]. Use this to compare with papers.
    #[default]
    OtbMatlab,
    /// got10k 0.1.3 `ExperimentUAV123` (§7): frames whose ground truth has a NaN are removed, no
    /// replacement, clipped IoU, no dropping of all-zero sequences.
    Got10k,
    /// LaSOT's toolkit, as pytracking's analysis reproduces it: the MATLAB rules, except that a
    /// frame without a valid ground-truth box (LaSOT's fully occluded and out-of-view frames)
    /// fails the precision curve too (infinite centre error), every frame is in the denominator
    /// (no eps), and no sequence is dropped from the mean.
    Lasot,
}

/// The denominator `L` of a MATLAB-protocol curve (§5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Denominator {
    /// The UAV123 kit: `size(anno, 1)`, the number of annotation rows.
    #[default]
    AnnotationRows,
    /// The UAVDT kit: `res.len`, the length stored with the result (`len` in fps_len.json).
    ResultLen(usize),
}

/// Per-frame values of one sequence, one entry per frame (for curves and for plots over time).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FrameErrors {
    /// Centre distance in pixels (§3 steps 3 and 5). `-1` where the ground truth is invalid
    /// (MATLAB protocol), NaN where undefined (partly NaN prediction, or a frame got10k removes).
    pub centre_error: Vec<f64>,
    /// Overlap (IoU). `-1` where the ground truth is invalid (MATLAB protocol), NaN where
    /// undefined (NaN prediction values, or a frame got10k removes).
    pub iou: Vec<f64>,
    /// Frames that the got10k protocol counts (ground truth without NaN); its denominator.
    pub counted_frames: usize,
}

/// Precision and success curves of one sequence with their headline figures (§3 step 6, §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequenceScore {
    /// Fraction of frames with centre error ≤ θ, θ = 0, 1, ..., 50 px.
    pub precision_curve: [f64; PRECISION_THRESHOLDS],
    /// Fraction of frames with IoU > θ, θ = 0, 0.05, ..., 1.
    pub success_curve: [f64; SUCCESS_THRESHOLDS],
    /// Precision at 20 px (`precision_curve[20]`).
    pub precision_20: f64,
    /// Success score: the mean of the 21 success values (not a trapezoid integral).
    pub auc: f64,
    /// Success rate at IoU 0.5 (`success_curve[10]`).
    pub success_50: f64,
}

/// Curves averaged over the sequences of a benchmark, with their headline figures (§4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BenchmarkScore {
    /// Mean precision curve over the sequences kept.
    pub precision_curve: [f64; PRECISION_THRESHOLDS],
    /// Mean success curve over the sequences kept.
    pub success_curve: [f64; SUCCESS_THRESHOLDS],
    /// Precision score: the mean curve at 20 px.
    pub precision_20: f64,
    /// Success score ("AUC"): the mean of the 21 mean success values.
    pub auc: f64,
    /// Mean success rate at IoU 0.5 (the MATLAB kit's default ranking value).
    pub success_50: f64,
    /// Number of sequences aggregated (before the MATLAB kit's all-zero row dropping).
    pub sequences: usize,
}

/// The 21 overlap thresholds `θ_k = k · 0.05` in f64, k = 0..=20 (§6). This is also exactly
/// numpy's `linspace(0, 1, 21)` as got10k uses it (§7).
///
/// (interpretation) MATLAB's colon operator may build the upper half of `0:0.05:1` as
/// `1 − (20−k)·0.05`, one ulp lower at k = 12, 13, 14, 17, 19; that only changes a count when an
/// IoU equals such a threshold exactly. The published per-sequence tables (§10.5, §9) are
/// reproduced with `k · 0.05`, so that is what is used here.
pub fn success_thresholds() -> [f64; SUCCESS_THRESHOLDS] {
    std::array::from_fn(|k| k as f64 * 0.05)
}

/// Overlap of a prediction `a` with a ground truth `b` by the MATLAB kit's `calcRectInt` (§2):
/// inclusive-pixel intersection over `w1·h1 + w2·h2 − inter`.
///
/// Like MATLAB's `min`/`max` (and Rust's `f64::min`/`max`), NaN operands of the intersection
/// are ignored, so a NaN `x` or `y` alone does not make the IoU NaN; a NaN `w` or `h` does.
pub fn iou(a: &BBox, b: &BBox) -> f64 {
    let (right_a, top_a) = (a.x + a.w - 1.0, a.y + a.h - 1.0);
    let (right_b, top_b) = (b.x + b.w - 1.0, b.y + b.h - 1.0);
    let iw = 0f64.max(right_a.min(right_b) - a.x.max(b.x) + 1.0);
    let ih = 0f64.max(top_a.min(top_b) - a.y.max(b.y) + 1.0);
    let inter = iw * ih;
    inter / (a.w * a.h + b.w * b.h - inter)
}

/// numpy's `maximum`/`minimum` propagate NaN, unlike `f64::max`/`min`.
fn np_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

fn np_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// Overlap by got10k's `rect_iou` (§7): continuous intersection, `inter / (union + eps)`,
/// clipped to [0, 1]; any NaN value gives NaN.
pub fn iou_got10k(a: &BBox, b: &BBox) -> f64 {
    let x1 = np_max(a.x, b.x);
    let y1 = np_max(a.y, b.y);
    let x2 = np_min(a.x + a.w, b.x + b.w);
    let y2 = np_min(a.y + a.h, b.y + b.h);
    let inter = np_max(x2 - x1, 0.0) * np_max(y2 - y1, 0.0);
    let union = a.w * a.h + b.w * b.h - inter;
    let v = inter / (union + f64::EPSILON);
    if v.is_nan() {
        v
    } else {
        v.clamp(0.0, 1.0)
    }
}

/// Euclidean distance between the toolkit centres of two boxes (§2, §3 step 3).
pub fn centre_error(a: &BBox, b: &BBox) -> f64 {
    let (ax, ay) = a.centre();
    let (bx, by) = b.centre();
    let (dx, dy) = (ax - bx, ay - by);
    (dx * dx + dy * dy).sqrt()
}

fn check_lengths(results: &[BBox], anno: &[BBox]) -> Result<()> {
    if results.len() != anno.len() {
        return Err(EvalError::LengthMismatch {
            results: results.len(),
            annotation: anno.len(),
        });
    }
    if anno.is_empty() {
        return Err(EvalError::EmptySequence);
    }
    Ok(())
}

/// Per-frame centre errors and overlaps of one sequence under `protocol` (§3 steps 1-5, §6;
/// §7 for got10k). `results` and `anno` must have the same, non-zero, length.
pub fn frame_errors(results: &[BBox], anno: &[BBox], protocol: Protocol) -> Result<FrameErrors> {
    check_lengths(results, anno)?;
    let n = anno.len();
    let mut out = FrameErrors {
        centre_error: Vec::with_capacity(n),
        iou: Vec::with_capacity(n),
        counted_frames: anno.iter().filter(|a| !a.has_nan()).count(),
    };
    match protocol {
        Protocol::OtbMatlab | Protocol::Lasot => {
            // Step 1: sequential replacement; row 2 may copy the original row 1.
            let mut res = results.to_vec();
            for i in 1..n {
                let r = res[i];
                if !anno[i].has_nan() && (r.w <= 0.0 || r.h <= 0.0 || r.all_nan()) {
                    res[i] = res[i - 1];
                }
            }
            // Step 2: frame-1 forcing.
            res[0] = anno[0];
            // Steps 3-5.
            for (r, a) in res.iter().zip(anno) {
                if a.is_valid_gt() {
                    out.centre_error.push(centre_error(r, a));
                    out.iou.push(iou(r, a));
                } else if protocol == Protocol::Lasot {
                    out.centre_error.push(f64::INFINITY);
                    out.iou.push(-1.0);
                } else {
                    out.centre_error.push(-1.0);
                    out.iou.push(-1.0);
                }
            }
        }
        Protocol::Got10k => {
            for (i, (r, a)) in results.iter().zip(anno).enumerate() {
                let r = if i == 0 { a } else { r };
                if a.has_nan() {
                    out.centre_error.push(f64::NAN);
                    out.iou.push(f64::NAN);
                } else {
                    out.centre_error.push(centre_error(r, a));
                    out.iou.push(iou_got10k(r, a));
                }
            }
        }
    }
    Ok(out)
}

impl SequenceScore {
    /// The headline figures of a pair of curves (§4 step 4).
    pub fn from_curves(
        precision_curve: [f64; PRECISION_THRESHOLDS],
        success_curve: [f64; SUCCESS_THRESHOLDS],
    ) -> Self {
        SequenceScore {
            precision_curve,
            success_curve,
            precision_20: precision_curve[PRECISION_20_INDEX],
            auc: mean(&success_curve),
            success_50: success_curve[SUCCESS_50_INDEX],
        }
    }

    /// Curves from per-frame values (§3 step 6): strict `>` for success, `≤` for precision.
    ///
    /// Under [`Protocol::OtbMatlab`] the denominator is `L + eps` with `L` from `denominator`;
    /// under [`Protocol::Got10k`] it is `errors.counted_frames` and `denominator` is ignored.
    pub fn from_errors(
        errors: &FrameErrors,
        protocol: Protocol,
        denominator: Denominator,
    ) -> Result<Self> {
        let frames = errors.iou.len();
        if frames == 0 {
            return Err(EvalError::EmptySequence);
        }
        let l = match protocol {
            Protocol::OtbMatlab => {
                let l = match denominator {
                    Denominator::AnnotationRows => frames,
                    Denominator::ResultLen(0) => return Err(EvalError::ZeroLength { frames }),
                    Denominator::ResultLen(len) => len,
                };
                l as f64 + MATLAB_EPS
            }
            Protocol::Lasot => frames as f64,
            Protocol::Got10k => {
                if errors.counted_frames == 0 {
                    return Err(EvalError::NoValidFrames);
                }
                errors.counted_frames as f64
            }
        };
        let mut success = [0.0; SUCCESS_THRESHOLDS];
        for (s, t) in success.iter_mut().zip(success_thresholds()) {
            let count = errors.iou.iter().filter(|&&v| v > t).count();
            *s = count as f64 / l;
        }
        let mut precision = [0.0; PRECISION_THRESHOLDS];
        for (k, p) in precision.iter_mut().enumerate() {
            let t = k as f64;
            let count = errors.centre_error.iter().filter(|&&v| v <= t).count();
            *p = count as f64 / l;
        }
        Ok(SequenceScore::from_curves(precision, success))
    }
}

/// Scores one sequence: [`frame_errors`] followed by [`SequenceScore::from_errors`].
pub fn score_sequence(
    results: &[BBox],
    anno: &[BBox],
    protocol: Protocol,
    denominator: Denominator,
) -> Result<SequenceScore> {
    let errors = frame_errors(results, anno, protocol)?;
    SequenceScore::from_errors(&errors, protocol, denominator)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Mean of the rows of `rows` (all of length N); under the MATLAB rule rows whose sum is
/// ≤ eps are dropped first (§4 step 2). All rows dropped gives zeros: they were all zero.
fn mean_rows<const N: usize>(rows: impl Iterator<Item = [f64; N]>, drop_zero: bool) -> [f64; N] {
    let mut acc = [0.0; N];
    let mut kept = 0usize;
    for row in rows {
        if drop_zero && row.iter().sum::<f64>() <= MATLAB_EPS {
            continue;
        }
        for (a, v) in acc.iter_mut().zip(row) {
            *a += v;
        }
        kept += 1;
    }
    if kept > 0 {
        for a in &mut acc {
            *a /= kept as f64;
        }
    }
    acc
}

/// Aggregates sequence scores with equal weights (§4; §7 for got10k, which drops nothing).
pub fn aggregate(scores: &[SequenceScore], protocol: Protocol) -> Result<BenchmarkScore> {
    if scores.is_empty() {
        return Err(EvalError::NoSequences);
    }
    let drop_zero = protocol == Protocol::OtbMatlab;
    let precision_curve = mean_rows(scores.iter().map(|s| s.precision_curve), drop_zero);
    let success_curve = mean_rows(scores.iter().map(|s| s.success_curve), drop_zero);
    Ok(BenchmarkScore {
        precision_curve,
        success_curve,
        precision_20: precision_curve[PRECISION_20_INDEX],
        auc: mean(&success_curve),
        success_50: success_curve[SUCCESS_50_INDEX],
        sequences: scores.len(),
    })
}

#[cfg(test)]
mod tests;
