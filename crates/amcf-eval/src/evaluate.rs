//! Benchmark-level work shared by the command line and the Python bindings: which sequences a
//! path holds with their annotations, scoring result folders, and the JSON reports.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::attributes::{AttributeSubset, AttributeTable};
use crate::dataset::{
    discover, natural_cmp, read_groundtruth, Benchmark, Dataset, LengthRule, Sequence,
};
use crate::layouts::{detect as detect_layout, Layout};
use crate::metrics::{
    aggregate, frame_errors, BBox, BenchmarkScore, Denominator, EvalError, FrameErrors, Protocol,
    Result, SequenceScore,
};
use crate::results::{read_results, FpsLenTable, FPS_LEN_FILE};
use crate::runner::FrameTimes;

/// The name of a protocol in reports and on the command line.
pub fn protocol_name(p: Protocol) -> &'static str {
    match p {
        Protocol::OtbMatlab => "otb-matlab",
        Protocol::Got10k => "got10k",
        Protocol::Lasot => "lasot",
    }
}

/// Parses `otb-matlab` (also `matlab`, `otb`), `got10k` or `lasot`.
pub fn parse_protocol(s: &str) -> Option<Protocol> {
    match s.to_ascii_lowercase().as_str() {
        "otb-matlab" | "matlab" | "otb" => Some(Protocol::OtbMatlab),
        "got10k" => Some(Protocol::Got10k),
        "lasot" => Some(Protocol::Lasot),
        _ => None,
    }
}

/// What `--protocol` selects: an OPE protocol (precision and success curves) or the VOT
/// long-term measures (tracking precision, recall and F-score, [`crate::longterm`]), which
/// need each frame's confidence and give other figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scoring {
    /// One-pass evaluation under the given protocol.
    Ope(Protocol),
    /// The VOT long-term measures.
    LongTerm,
}

impl Default for Scoring {
    fn default() -> Self {
        Scoring::Ope(Protocol::default())
    }
}

impl Scoring {
    /// `otb-matlab`, `got10k` or `vot-lt`.
    pub fn name(self) -> &'static str {
        match self {
            Scoring::Ope(p) => protocol_name(p),
            Scoring::LongTerm => "vot-lt",
        }
    }
}

/// Parses what [`parse_protocol`] accepts, or `vot-lt` (also `votlt`, `lt`).
pub fn parse_scoring(s: &str) -> Option<Scoring> {
    match s.to_ascii_lowercase().as_str() {
        "vot-lt" | "votlt" | "lt" => Some(Scoring::LongTerm),
        other => parse_protocol(other).map(Scoring::Ope),
    }
}

/// One annotated sequence of a suite; `sequence` is there when its frames are.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Sequence name.
    pub name: String,
    /// Ground truth, one box per frame (1-based OTB convention), all-NaN where the target is
    /// absent; only the first box for a split whose ground truth is withheld.
    pub annotation: Vec<BBox>,
    /// The frames, if the suite has them.
    pub sequence: Option<Sequence>,
}

impl Entry {
    /// Whether the ground truth covers the frames, so a result can be scored (false for the
    /// sequences of GOT-10k's and TrackingNet's test splits, which hold only the first box).
    pub fn is_scored(&self) -> bool {
        self.annotation.len() > 1 || self.sequence.as_ref().map_or(true, |s| s.frames.len() <= 1)
    }
}

/// What a dataset path holds: annotated sequences, with or without frames.
#[derive(Debug, Clone)]
pub struct Suite {
    /// The path it was opened from.
    pub root: PathBuf,
    /// Annotated sequences, natural order.
    pub entries: Vec<Entry>,
    /// The benchmark's denominator rule (UAVDT: the result's length).
    pub length_rule: LengthRule,
    /// The benchmark root, when the path is one (for `results/<NAME>` and `fps_len.json`).
    pub benchmark: Option<Benchmark>,
    /// The benchmark's own layout, when the path is in one (not amcf's `img/` folders).
    pub layout: Option<Layout>,
}

impl Suite {
    /// Opens a benchmark in its own layout ([`crate::layouts`]), a sequence folder, a folder of
    /// sequence folders, a benchmark root, or a folder of annotation files (`<seq>.txt` or
    /// `<seq>_gt.txt`).
    pub fn open(path: &Path) -> Result<Suite> {
        if let Some(layout) = detect_layout(path) {
            return Ok(Suite {
                root: path.to_path_buf(),
                entries: layout.open(path)?,
                length_rule: layout.length_rule(),
                benchmark: None,
                layout: Some(layout),
            });
        }
        let from_sequences = |seqs: Vec<Sequence>| -> Result<Suite> {
            let mut entries = Vec::new();
            for s in seqs {
                let gt = s
                    .groundtruth
                    .clone()
                    .ok_or_else(|| EvalError::MissingFile {
                        path: s.dir.join(crate::dataset::GROUNDTRUTH_FILE),
                        what: "evaluation needs the ground truth of every sequence",
                    })?;
                entries.push(Entry {
                    name: s.name.clone(),
                    annotation: gt,
                    sequence: Some(s),
                });
            }
            Ok(Suite {
                root: path.to_path_buf(),
                entries,
                length_rule: LengthRule::AnnotationRows,
                benchmark: None,
                layout: None,
            })
        };
        match discover(path) {
            Ok(Dataset::Sequence(s)) => from_sequences(vec![s]),
            Ok(Dataset::Sequences(v)) => from_sequences(v),
            Ok(Dataset::Benchmark(b)) => {
                let with_frames = b.sequences_with_frames();
                let mut entries = Vec::new();
                for name in &b.sequences {
                    let annotation = b.annotation(name)?;
                    let sequence = if with_frames.contains(name) {
                        Some(b.sequence(name)?)
                    } else {
                        None
                    };
                    entries.push(Entry {
                        name: name.clone(),
                        annotation,
                        sequence,
                    });
                }
                Ok(Suite {
                    root: path.to_path_buf(),
                    entries,
                    length_rule: b.length_rule,
                    benchmark: Some(b),
                    layout: None,
                })
            }
            Err(EvalError::NotADataset { .. }) => Self::open_annotations(path),
            Err(e) => Err(e),
        }
    }

    /// A folder of `<seq>.txt` / `<seq>_gt.txt` files (an `anno/` folder).
    fn open_annotations(dir: &Path) -> Result<Suite> {
        let mut files: Vec<(String, PathBuf)> = Vec::new();
        let mut uavdt = false;
        let listing = std::fs::read_dir(dir).map_err(|e| EvalError::Io {
            path: dir.to_path_buf(),
            source: e,
        })?;
        for entry in listing {
            let p = entry
                .map_err(|e| EvalError::Io {
                    path: dir.to_path_buf(),
                    source: e,
                })?
                .path();
            if p.extension().and_then(|e| e.to_str()) != Some("txt") || !p.is_file() {
                continue;
            }
            let stem = p
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let name = match stem.strip_suffix("_gt") {
                Some(n) => {
                    uavdt = true;
                    n.to_string()
                }
                None => stem,
            };
            files.push((name, p));
        }
        if files.is_empty() {
            return Err(EvalError::NotADataset {
                path: dir.to_path_buf(),
            });
        }
        files.sort_by(|a, b| natural_cmp(&a.0, &b.0));
        let mut entries = Vec::new();
        for (name, p) in files {
            entries.push(Entry {
                name,
                annotation: read_groundtruth(&p)?,
                sequence: None,
            });
        }
        let length_rule = if uavdt {
            LengthRule::ResultLen
        } else {
            LengthRule::AnnotationRows
        };
        Ok(Suite {
            root: dir.to_path_buf(),
            entries,
            length_rule,
            benchmark: None,
            layout: None,
        })
    }

    /// The scoring rules when none is asked for: the layout's toolkit's, else the MATLAB
    /// toolkits'.
    pub fn default_scoring(&self) -> Scoring {
        self.layout.map(Layout::scoring).unwrap_or_default()
    }

    /// The entries whose frames are present (what `eval` can track).
    pub fn trackable(&self) -> Vec<&Entry> {
        self.entries
            .iter()
            .filter(|e| e.sequence.is_some())
            .collect()
    }

    /// The curve denominator of a result with `rows` rows (`len` from fps_len.json when known).
    pub fn denominator(&self, rows: usize, len: Option<usize>) -> Denominator {
        match self.length_rule {
            LengthRule::AnnotationRows => Denominator::AnnotationRows,
            LengthRule::ResultLen => Denominator::ResultLen(len.unwrap_or(rows)),
        }
    }

    /// A `--compare` argument: a tracker name under the benchmark's `results/`, or a folder of
    /// `<seq>.txt` files. Returns `(name, folder)`.
    pub fn resolve_tracker(&self, name_or_dir: &str) -> Result<(String, PathBuf)> {
        let p = Path::new(name_or_dir);
        if p.is_dir() {
            let name = p
                .canonicalize()
                .ok()
                .and_then(|c| c.file_name().map(|n| n.to_string_lossy().into_owned()))
                .unwrap_or_else(|| name_or_dir.to_string());
            return Ok((name, p.to_path_buf()));
        }
        if let Some(b) = &self.benchmark {
            let dir = b.results_dir().join(name_or_dir);
            if dir.is_dir() {
                return Ok((name_or_dir.to_string(), dir));
            }
        }
        Err(EvalError::MissingFolder {
            path: p.to_path_buf(),
            what: "--compare takes a tracker name under the benchmark's results/ folder or a folder of <seq>.txt result files",
        })
    }
}

/// One tracker's scores on a set of sequences.
#[derive(Debug, Clone)]
pub struct TrackerReport {
    /// The tracker.
    pub name: String,
    /// Per sequence: name, frames, score and the per-frame errors.
    pub sequences: Vec<SequenceReport>,
    /// The aggregate.
    pub overall: BenchmarkScore,
}

/// One sequence of a [`TrackerReport`].
#[derive(Debug, Clone)]
pub struct SequenceReport {
    /// Sequence name.
    pub name: String,
    /// Frames scored.
    pub frames: usize,
    /// Curves and figures.
    pub score: SequenceScore,
    /// Per-frame centre errors and overlaps.
    pub errors: FrameErrors,
}

/// Scores one result (boxes of one sequence) against an entry.
pub fn score_result(
    suite: &Suite,
    entry: &Entry,
    boxes: &[BBox],
    len: Option<usize>,
    protocol: Protocol,
) -> Result<SequenceReport> {
    if !entry.is_scored() {
        return Err(EvalError::Unscored {
            sequence: entry.name.clone(),
        });
    }
    let errors = frame_errors(boxes, &entry.annotation, protocol)?;
    let score = SequenceScore::from_errors(&errors, protocol, suite.denominator(boxes.len(), len))?;
    Ok(SequenceReport {
        name: entry.name.clone(),
        frames: boxes.len(),
        score,
        errors,
    })
}

/// Scores the result folder `dir` (files `<seq>.txt`) on the suite's sequences; `only` limits
/// the sequences. Every sequence asked for must have a result.
pub fn score_results_dir(
    suite: &Suite,
    name: &str,
    dir: &Path,
    only: Option<&[String]>,
    protocol: Protocol,
) -> Result<TrackerReport> {
    let fps_len = dir
        .parent()
        .map(|p| p.join(FPS_LEN_FILE))
        .filter(|p| p.is_file())
        .map(|p| FpsLenTable::read(&p))
        .transpose()?;
    let mut sequences = Vec::new();
    for entry in &suite.entries {
        if let Some(only) = only {
            if !only.contains(&entry.name) {
                continue;
            }
        }
        let path = dir.join(format!("{}.txt", entry.name));
        let boxes = read_results(&path)?;
        let len = fps_len
            .as_ref()
            .and_then(|t| t.get(name, &entry.name))
            .map(|e| e.len);
        let rep = score_result(suite, entry, &boxes, len, protocol).map_err(|e| match e {
            EvalError::LengthMismatch {
                results,
                annotation,
            } => EvalError::SequenceLengthMismatch {
                results_path: path.clone(),
                annotation_path: suite.root.clone(),
                results,
                annotation,
            },
            other => other,
        })?;
        sequences.push(rep);
    }
    let scores: Vec<SequenceScore> = sequences.iter().map(|s| s.score).collect();
    let overall = aggregate(&scores, protocol)?;
    Ok(TrackerReport {
        name: name.to_string(),
        sequences,
        overall,
    })
}

/// The tracker folders of a `score` argument: the folder itself when it holds `.txt` results,
/// else each sub-folder that does.
pub fn tracker_dirs(dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    let has_txt = |d: &Path| {
        std::fs::read_dir(d)
            .map(|it| {
                it.flatten()
                    .any(|e| e.path().extension().and_then(|x| x.to_str()) == Some("txt"))
            })
            .unwrap_or(false)
    };
    if !dir.is_dir() {
        return Err(EvalError::MissingFolder {
            path: dir.to_path_buf(),
            what: "expected a folder of result files",
        });
    }
    let name = |p: &Path| {
        p.canonicalize()
            .ok()
            .and_then(|c| c.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| p.display().to_string())
    };
    if has_txt(dir) {
        return Ok(vec![(name(dir), dir.to_path_buf())]);
    }
    let mut out = Vec::new();
    let listing = std::fs::read_dir(dir).map_err(|e| EvalError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    for e in listing.flatten() {
        let p = e.path();
        if p.is_dir() && has_txt(&p) {
            out.push((e.file_name().to_string_lossy().into_owned(), p));
        }
    }
    if out.is_empty() {
        return Err(EvalError::MissingFile {
            path: dir.to_path_buf(),
            what: "no <seq>.txt result files here or in its sub-folders",
        });
    }
    out.sort_by(|a, b| natural_cmp(&a.0, &b.0));
    Ok(out)
}

/// Figures of one sequence in the `eval` JSON.
#[derive(Debug, Clone, Serialize)]
pub struct EvalSequenceJson {
    /// Sequence.
    pub name: String,
    /// Frames tracked.
    pub frames: usize,
    /// Precision at 20 px.
    pub precision_20: f64,
    /// Success AUC.
    pub auc: f64,
    /// Success rate at IoU 0.5.
    pub success_50: f64,
    /// Tracking FPS (init + update only).
    pub fps: f64,
    /// FPS including decoding.
    pub fps_end_to_end: f64,
    /// The distribution of the `update` times.
    pub frame_time: FrameTimes,
}

/// Means in the `eval` JSON.
#[derive(Debug, Clone, Serialize)]
pub struct EvalMeanJson {
    /// Benchmark precision score.
    pub precision_20: f64,
    /// Benchmark success score.
    pub auc: f64,
    /// Benchmark success rate at 0.5.
    pub success_50: f64,
    /// Mean of the per-sequence FPS.
    pub fps: f64,
    /// Mean of the per-sequence end-to-end FPS.
    pub fps_end_to_end: f64,
    /// The distribution of the `update` times over all sequences' frames.
    pub frame_time: FrameTimes,
}

/// A tracker's figures in the `score` JSON (and the `eval` JSON's comparisons).
#[derive(Debug, Clone, Serialize)]
pub struct TrackerJson {
    /// Tracker.
    pub name: String,
    /// Sequences scored.
    pub sequences: usize,
    /// Benchmark precision score.
    pub precision_20: f64,
    /// Benchmark success score.
    pub auc: f64,
    /// Benchmark success rate at 0.5.
    pub success_50: f64,
}

impl From<&TrackerReport> for TrackerJson {
    fn from(r: &TrackerReport) -> Self {
        TrackerJson {
            name: r.name.clone(),
            sequences: r.sequences.len(),
            precision_20: r.overall.precision_20,
            auc: r.overall.auc,
            success_50: r.overall.success_50,
        }
    }
}

/// The `eval` report.
#[derive(Debug, Clone, Serialize)]
pub struct EvalJson {
    /// `otb-matlab` or `got10k`.
    pub protocol: String,
    /// Tracker name.
    pub tracker: String,
    /// Parameter preset.
    pub preset: String,
    /// Table I variant.
    pub variant: String,
    /// Per sequence.
    pub sequences: Vec<EvalSequenceJson>,
    /// Means.
    pub mean: EvalMeanJson,
    /// Compared trackers on the same sequences.
    pub compare: Vec<TrackerJson>,
    /// Worker threads used.
    pub jobs: usize,
    /// Per attribute, with `--attributes`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attributes: Option<AttributesJson<AttributeTrackerJson>>,
}

/// The `score` report.
#[derive(Debug, Clone, Serialize)]
pub struct ScoreJson {
    /// `otb-matlab` or `got10k`.
    pub protocol: String,
    /// One entry per tracker.
    pub trackers: Vec<TrackerJson>,
    /// Per attribute, with `--attributes`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attributes: Option<AttributesJson<AttributeTrackerJson>>,
}

/// One tracker's OPE figures on one attribute subset.
#[derive(Debug, Clone, Serialize)]
pub struct AttributeTrackerJson {
    /// Tracker.
    pub name: String,
    /// Sequences of the subset the tracker was scored on.
    pub sequences: usize,
    /// Precision score of the subset.
    pub precision_20: f64,
    /// Success score of the subset.
    pub auc: f64,
    /// Success rate at 0.5 of the subset.
    pub success_50: f64,
}

/// One attribute in a report.
#[derive(Debug, Clone, Serialize)]
pub struct AttributeSubsetJson<T> {
    /// Short code, e.g. `FM`.
    pub code: &'static str,
    /// Full name.
    pub name: &'static str,
    /// The sequences with the attribute.
    pub sequences: Vec<String>,
    /// Whether the UAV123 toolkit scores the subset (at least 2 sequences).
    pub ranked_by_toolkit: bool,
    /// Per tracker with at least one of the sequences.
    pub trackers: Vec<T>,
}

/// The `attributes` section of a report.
#[derive(Debug, Clone, Serialize)]
pub struct AttributesJson<T> {
    /// The attribute folder read.
    pub dir: String,
    /// Sequences scored without an attribute file.
    pub without_file: Vec<String>,
    /// All 12 attributes, in file order.
    pub subsets: Vec<AttributeSubsetJson<T>>,
}

/// Scores per attribute: one row per subset, one entry per tracker (`None` where the tracker
/// has none of the subset's sequences).
#[derive(Debug, Clone)]
pub struct AttributeRows<S> {
    /// Where the flags came from and which sequences had none.
    pub table: AttributeTable,
    /// Per attribute, in file order: the subset and one score per tracker.
    pub rows: Vec<(AttributeSubset, Vec<Option<S>>)>,
    /// The trackers, in column order.
    pub trackers: Vec<String>,
}

impl<S> AttributeRows<S> {
    /// The JSON section, with `entry` making one tracker's entry from its name, the number of
    /// sequences and its score.
    pub fn to_json<T>(&self, entry: impl Fn(&str, &S) -> T) -> AttributesJson<T> {
        AttributesJson {
            dir: self.table.dir.display().to_string(),
            without_file: self.table.without_file.clone(),
            subsets: self
                .rows
                .iter()
                .map(|(subset, scores)| AttributeSubsetJson {
                    code: subset.code,
                    name: subset.name,
                    sequences: subset.sequences.clone(),
                    ranked_by_toolkit: subset.ranked_by_toolkit(),
                    trackers: self
                        .trackers
                        .iter()
                        .zip(scores)
                        .filter_map(|(name, s)| s.as_ref().map(|s| entry(name, s)))
                        .collect(),
                })
                .collect(),
        }
    }
}

/// The sequence names of the reports, in first-seen order (the union over trackers).
pub fn report_sequences<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        if !out.iter().any(|o| o == n) {
            out.push(n.to_string());
        }
    }
    out
}

/// OPE scores per attribute (§4): each tracker's sequences of the subset, aggregated as the
/// whole benchmark is.
pub fn attribute_scores(
    table: AttributeTable,
    reports: &[&TrackerReport],
    protocol: Protocol,
) -> Result<AttributeRows<BenchmarkScore>> {
    let names = report_sequences(
        reports
            .iter()
            .flat_map(|r| r.sequences.iter().map(|s| s.name.as_str())),
    );
    let mut rows = Vec::new();
    for subset in table.subsets(&names) {
        let mut scores = Vec::with_capacity(reports.len());
        for r in reports {
            let seqs: Vec<SequenceScore> = r
                .sequences
                .iter()
                .filter(|s| subset.sequences.contains(&s.name))
                .map(|s| s.score)
                .collect();
            scores.push(if seqs.is_empty() {
                None
            } else {
                Some(aggregate(&seqs, protocol)?)
            });
        }
        rows.push((subset, scores));
    }
    Ok(AttributeRows {
        table,
        rows,
        trackers: reports.iter().map(|r| r.name.clone()).collect(),
    })
}

impl AttributeRows<BenchmarkScore> {
    /// The JSON section of OPE scores.
    pub fn ope_json(&self) -> AttributesJson<AttributeTrackerJson> {
        self.to_json(|name, s| AttributeTrackerJson {
            name: name.to_string(),
            sequences: s.sequences,
            precision_20: s.precision_20,
            auc: s.auc,
            success_50: s.success_50,
        })
    }
}
