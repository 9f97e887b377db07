//! Long-term tracking measures of the VOT long-term challenge: tracking precision, recall and
//! F-score (Lukežič, Čehovin Zajc, Vojíř, Matas, Kristan, "Now you see me: evaluating
//! performance in long-term visual tracking", 2020; the VOT toolkit's `tpr` analysis).
//!
//! A long-term tracker reports, in every frame t, a box A_t and a confidence c_t that the
//! target is there. At a confidence threshold τ the prediction counts only if c_t ≥ τ. With
//! Ω(A, G) the overlap (IoU) of a prediction and the ground truth, 0 when either is absent:
//!
//! - tracking precision Pr(τ) = mean of Ω(A_t, G_t) over the frames with a prediction (c_t ≥ τ);
//!   a confident box where the target is absent adds 0 to the sum and 1 to the count;
//! - tracking recall Re(τ) = sum of Ω(A_t, G_t) over the frames with a prediction, divided by the
//!   number of frames where the target is present;
//! - F(τ) = 2·Pr(τ)·Re(τ) / (Pr(τ) + Re(τ)).
//!
//! How the toolkit (`vot/analysis/tpr.py`, `determine_thresholds` and `compute_tpr_curves`)
//! evaluates them, and how this module follows it:
//!
//! - **Thresholds** ([`thresholds`]): one set per tracker, from the confidences of all its frames
//!   on all the sequences evaluated, NaN dropped, sorted in decreasing order. With more than
//!   `resolution − 2` values (resolution 100 by default, [`DEFAULT_RESOLUTION`]), `resolution − 2`
//!   of them are taken at the indices `round(linspace(δ, n − δ, resolution − 2))` with
//!   δ = ⌊n / (resolution − 2)⌋ (numpy's `round`, ties to even); otherwise all of them. +∞ is put
//!   first and −∞ last, so the curves run from "no prediction counts" to "every one does".
//! - **Per sequence** ([`pr_curve`]): precision and recall at every threshold. Where no frame
//!   reaches the threshold, the toolkit sets Pr = 1 and Re = 0.
//! - **Over sequences** ([`evaluate`]): precision and recall curves are averaged with equal
//!   weight per sequence, threshold by threshold; F is computed from the averaged curves (it is
//!   not the mean of per-sequence F). The figures reported are the maximum of F and Pr, Re at
//!   its first arg-max, as the toolkit's `PrecisionRecall` analysis does.
//!
//! Where this module decides what the toolkit leaves to its data format:
//!
//! - **Frame 1** is the initialisation frame and takes no part: not in the thresholds, not in
//!   precision, not in the count of frames with the target. (The toolkit stores frame 1 as a
//!   special "initialisation" region of overlap 0 whose confidence is usually missing, i.e. 0;
//!   leaving it out is what the measures mean: nothing is predicted there.)
//! - **The target is present** where the ground-truth row has no NaN and a positive width and
//!   height. A prediction is a box without NaN and with a positive width and height; a frame
//!   without one predicts nothing at any threshold, whatever its confidence. A NaN confidence
//!   never reaches a threshold either.
//! - **Overlap** is the box IoU of the OTB/UAV toolkits ([`crate::metrics::iou`]), computed on
//!   the boxes as given: the toolkit rasterises regions and clips them to the image, which for
//!   boxes inside the image gives the same value up to the rounding of the box to pixels.
//! - F is 0 where Pr + Re = 0 (the toolkit would divide 0 by 0).
//!
//! Confidences come from the tracker's own output: a 5th result column, or a file
//! `<seq>_confidence.value` beside `<seq>.txt` (one value per line, the toolkit's own file
//! convention; an empty line is a frame without a value). Result sets without any, such as the
//! published OTB-style results, are scored with confidence 1 in every frame
//! ([`ConfidenceSource::Constant`]): the tracker always predicts, and the F-score then
//! measures its boxes alone.
//!
//! The JSON reports of these measures are in `json.rs`, the tests in `tests.rs`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::attributes::AttributeTable;
use crate::evaluate::{report_sequences, AttributeRows, AttributesJson, Suite};
use crate::metrics::{iou, BBox, EvalError, Result};
use crate::results::{parse_results_with_confidence, write_atomic};
use crate::text::read_text;

mod json;

pub use json::{
    LongTermAttributeJson, LongTermEvalJson, LongTermEvalMeanJson, LongTermEvalSequenceJson,
    LongTermScoreJson, LongTermSequenceJson, LongTermTrackerJson,
};

/// The toolkit's default number of thresholds (`resolution = 100`).
pub const DEFAULT_RESOLUTION: usize = 100;

/// The smallest resolution: +∞, −∞ and at least one confidence between them.
pub const MIN_RESOLUTION: usize = 3;

/// Suffix of the per-frame confidence file beside a result file `<seq>.txt`.
pub const CONFIDENCE_SUFFIX: &str = "_confidence.value";

/// Whether a box is there: no NaN, positive width and height.
fn present(b: &BBox) -> bool {
    !b.has_nan() && b.w > 0.0 && b.h > 0.0
}

/// The per-frame inputs of the measures for one sequence, frame 1 left out.
#[derive(Debug, Clone, PartialEq)]
pub struct LongTermFrames {
    /// Overlap of each frame 2..n: the IoU of prediction and ground truth, 0 when either is
    /// absent.
    pub overlap: Vec<f64>,
    /// Confidence of each frame 2..n's prediction; NaN when the tracker gave no box (it never
    /// reaches a threshold).
    pub confidence: Vec<f64>,
    /// Frames 2..n where the target is present (the recall's denominator).
    pub visible: usize,
}

impl LongTermFrames {
    /// From one box and one confidence per frame and the ground truth, all of the same length
    /// (frame 1 included; it is dropped here).
    pub fn new(results: &[BBox], confidence: &[f64], anno: &[BBox]) -> Result<Self> {
        if results.len() != anno.len() {
            return Err(EvalError::LengthMismatch {
                results: results.len(),
                annotation: anno.len(),
            });
        }
        if confidence.len() != results.len() {
            return Err(EvalError::ColumnLength {
                column: "confidence",
                boxes: results.len(),
                values: confidence.len(),
            });
        }
        if anno.is_empty() {
            return Err(EvalError::EmptySequence);
        }
        let mut frames = LongTermFrames {
            overlap: Vec::with_capacity(anno.len() - 1),
            confidence: Vec::with_capacity(anno.len() - 1),
            visible: 0,
        };
        for ((r, g), &c) in results.iter().zip(anno).zip(confidence).skip(1) {
            let (predicted, visible) = (present(r), present(g));
            frames.visible += usize::from(visible);
            frames
                .overlap
                .push(if predicted && visible { iou(r, g) } else { 0.0 });
            frames.confidence.push(if predicted { c } else { f64::NAN });
        }
        if frames.visible == 0 {
            return Err(EvalError::NoVisibleTarget {
                frames: anno.len() - 1,
            });
        }
        Ok(frames)
    }

    /// Frames evaluated (all but the first).
    pub fn len(&self) -> usize {
        self.overlap.len()
    }

    /// Whether no frame is evaluated (never true for frames built by [`LongTermFrames::new`]).
    pub fn is_empty(&self) -> bool {
        self.overlap.is_empty()
    }
}

/// The toolkit's thresholds from a pool of confidences (see the module documentation):
/// +∞, up to `resolution − 2` confidences in decreasing order, −∞. `resolution` below
/// [`MIN_RESOLUTION`] is taken as [`MIN_RESOLUTION`].
pub fn thresholds(confidences: impl IntoIterator<Item = f64>, resolution: usize) -> Vec<f64> {
    let inner = resolution.max(MIN_RESOLUTION) - 2;
    let mut scores: Vec<f64> = confidences.into_iter().filter(|c| !c.is_nan()).collect();
    scores.sort_by(|a, b| b.total_cmp(a));
    let mut out = Vec::with_capacity(inner.min(scores.len()) + 2);
    out.push(f64::INFINITY);
    let n = scores.len();
    if n > inner {
        // numpy's linspace(δ, n − δ, inner): k·step + start, the last value exactly n − δ.
        let delta = n / inner;
        let (start, stop) = (delta as f64, (n - delta) as f64);
        let step = if inner > 1 {
            (stop - start) / (inner - 1) as f64
        } else {
            0.0
        };
        for k in 0..inner {
            let x = if k + 1 == inner && inner > 1 {
                stop
            } else {
                k as f64 * step + start
            };
            // 1 ≤ δ ≤ x ≤ n − δ < n.
            out.push(scores[x.round_ties_even() as usize]);
        }
    } else {
        out.extend(scores);
    }
    out.push(f64::NEG_INFINITY);
    out
}

/// Tracking precision and recall of one sequence at each threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct PrCurve {
    /// Pr(τ) per threshold (1 where no frame reaches τ).
    pub precision: Vec<f64>,
    /// Re(τ) per threshold (0 where no frame reaches τ).
    pub recall: Vec<f64>,
}

/// Precision and recall of one sequence at the given thresholds.
pub fn pr_curve(frames: &LongTermFrames, thresholds: &[f64]) -> PrCurve {
    let mut curve = PrCurve {
        precision: Vec::with_capacity(thresholds.len()),
        recall: Vec::with_capacity(thresholds.len()),
    };
    for &t in thresholds {
        let (mut count, mut sum) = (0usize, 0.0f64);
        for (&o, &c) in frames.overlap.iter().zip(&frames.confidence) {
            if c >= t {
                count += 1;
                sum += o;
            }
        }
        if count == 0 {
            curve.precision.push(1.0);
            curve.recall.push(0.0);
        } else {
            curve.precision.push(sum / count as f64);
            curve.recall.push(sum / frames.visible as f64);
        }
    }
    curve
}

/// F = 2·Pr·Re / (Pr + Re), 0 where Pr + Re = 0.
pub fn f_score(precision: f64, recall: f64) -> f64 {
    let s = precision + recall;
    if s > 0.0 {
        2.0 * precision * recall / s
    } else {
        0.0
    }
}

/// Precision, recall and F curves over thresholds, with the figures at the maximum of F.
#[derive(Debug, Clone, PartialEq)]
pub struct LongTermScore {
    /// The thresholds, +∞ first, −∞ last.
    pub thresholds: Vec<f64>,
    /// Pr(τ).
    pub precision: Vec<f64>,
    /// Re(τ).
    pub recall: Vec<f64>,
    /// F(τ).
    pub f: Vec<f64>,
    /// Index of the first maximum of F.
    pub best: usize,
}

impl LongTermScore {
    /// F from the curves and its first arg-max. `thresholds`, `precision` and `recall` must
    /// have the same, non-zero, length (as [`pr_curve`] and [`evaluate`] give them).
    fn from_curves(thresholds: Vec<f64>, precision: Vec<f64>, recall: Vec<f64>) -> Self {
        let f: Vec<f64> = precision
            .iter()
            .zip(&recall)
            .map(|(&p, &r)| f_score(p, r))
            .collect();
        let mut best = 0;
        for (i, &v) in f.iter().enumerate() {
            if v > f[best] {
                best = i;
            }
        }
        LongTermScore {
            thresholds,
            precision,
            recall,
            f,
            best,
        }
    }

    /// The F-score: the maximum of F over the thresholds.
    pub fn f_max(&self) -> f64 {
        self.f[self.best]
    }

    /// Tracking precision at the threshold of maximum F.
    pub fn precision_at_best(&self) -> f64 {
        self.precision[self.best]
    }

    /// Tracking recall at the threshold of maximum F.
    pub fn recall_at_best(&self) -> f64 {
        self.recall[self.best]
    }

    /// The threshold of maximum F (±∞ possible: +∞ when nothing should be predicted, −∞ when
    /// every prediction should count).
    pub fn threshold(&self) -> f64 {
        self.thresholds[self.best]
    }
}

/// The measures of one tracker on a set of sequences: per sequence and overall, all at the
/// same thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct LongTermEvaluation {
    /// Per sequence, in the order given (each with its own maximum of F).
    pub per_sequence: Vec<LongTermScore>,
    /// The averaged curves and their maximum of F: the toolkit's figures.
    pub overall: LongTermScore,
}

/// Evaluates a tracker on sequences as the toolkit does (see the module documentation):
/// thresholds from all their confidences, per-sequence curves, equal-weight mean curves.
pub fn evaluate(sequences: &[&LongTermFrames], resolution: usize) -> Result<LongTermEvaluation> {
    if sequences.is_empty() {
        return Err(EvalError::NoSequences);
    }
    let thresholds = thresholds(
        sequences.iter().flat_map(|s| s.confidence.iter().copied()),
        resolution,
    );
    let curves: Vec<PrCurve> = sequences.iter().map(|s| pr_curve(s, &thresholds)).collect();
    let n = curves.len() as f64;
    let mean = |pick: fn(&PrCurve) -> &[f64]| -> Vec<f64> {
        (0..thresholds.len())
            .map(|i| curves.iter().map(|c| pick(c)[i]).sum::<f64>() / n)
            .collect()
    };
    let precision = mean(|c| &c.precision);
    let recall = mean(|c| &c.recall);
    let per_sequence = curves
        .into_iter()
        .map(|c| LongTermScore::from_curves(thresholds.clone(), c.precision, c.recall))
        .collect();
    Ok(LongTermEvaluation {
        per_sequence,
        overall: LongTermScore::from_curves(thresholds, precision, recall),
    })
}

// ---------------------------------------------------------------------------------------------
// Confidence files and result folders

/// `<dir>/<sequence>_confidence.value`.
pub fn confidence_path(dir: &Path, sequence: &str) -> PathBuf {
    dir.join(format!("{sequence}{CONFIDENCE_SUFFIX}"))
}

/// One value per line, in the shortest form that reads back to the same `f64`.
pub fn format_confidence_values(values: &[f64]) -> String {
    let mut out = String::with_capacity(values.len() * 8);
    for v in values {
        // Writing into a String cannot fail.
        let _ = writeln!(out, "{v}");
    }
    out
}

/// Writes a `<seq>_confidence.value` file (atomically).
pub fn write_confidence_values(path: &Path, values: &[f64]) -> Result<()> {
    write_atomic(path, format_confidence_values(values).as_bytes())
}

/// Parses a confidence file: one number per line, one line per result row (`rows`); an empty
/// line is a frame without a value (NaN), as the toolkit writes the initialisation frame.
/// `path` names the file in errors.
pub fn parse_confidence_values(text: &str, path: &Path, rows: usize) -> Result<Vec<f64>> {
    let fail = |reason: String| EvalError::ConfidenceFile {
        path: path.to_path_buf(),
        reason,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut values = Vec::with_capacity(rows);
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        let v = if line.is_empty() {
            f64::NAN
        } else {
            line.parse::<f64>()
                .ok()
                .filter(|v| !v.is_infinite())
                .ok_or_else(|| {
                    fail(format!(
                        "line {}: `{line}` is not a finite number; write one confidence per line",
                        i + 1
                    ))
                })?
        };
        values.push(v);
    }
    // Blank lines after the last frame's value are tolerated.
    while values.len() > rows && values.last().is_some_and(|v| v.is_nan()) {
        values.pop();
    }
    if values.len() != rows {
        return Err(fail(format!(
            "{} confidence values for {rows} result rows: write one value per frame, one per line",
            values.len()
        )));
    }
    Ok(values)
}

/// Where a result's confidences came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ConfidenceSource {
    /// The 5th column of the result file (`amcf track --confidence`).
    Column,
    /// A `<seq>_confidence.value` file.
    File(PathBuf),
    /// Neither: confidence 1 in every frame (the tracker always predicts).
    Constant,
}

impl ConfidenceSource {
    /// `column`, `file` or `constant`, for reports.
    pub fn kind(&self) -> &'static str {
        match self {
            ConfidenceSource::Column => "column",
            ConfidenceSource::File(_) => "file",
            ConfidenceSource::Constant => "constant",
        }
    }
}

/// Reads `<dir>/<sequence>.txt` with its confidences: the 5th column when every row has one,
/// else `<sequence>_confidence.value`, else 1 in every frame. A 5th column on some rows only
/// is an error.
pub fn read_long_term_result(
    dir: &Path,
    sequence: &str,
) -> Result<(Vec<BBox>, Vec<f64>, ConfidenceSource)> {
    let path = dir.join(format!("{sequence}.txt"));
    if !path.is_file() {
        return Err(EvalError::MissingFile {
            path,
            what: "no result for this sequence: run the tracker on it first",
        });
    }
    let (boxes, column) = parse_results_with_confidence(&read_text(&path)?, &path)?;
    let with = column.iter().filter(|c| c.is_some()).count();
    if with == boxes.len() && with > 0 {
        let values = column.into_iter().map(|c| c.unwrap_or(f64::NAN)).collect();
        return Ok((boxes, values, ConfidenceSource::Column));
    }
    if with > 0 {
        let first = column.iter().position(Option::is_none).unwrap_or(0) + 1;
        return Err(EvalError::ConfidenceFile {
            path,
            reason: format!(
                "line {first} has no confidence (5th value) while {with} other rows have one: \
                 give every row a confidence, or none"
            ),
        });
    }
    let file = confidence_path(dir, sequence);
    if file.is_file() {
        let values = parse_confidence_values(&read_text(&file)?, &file, boxes.len())?;
        return Ok((boxes, values, ConfidenceSource::File(file)));
    }
    let ones = vec![1.0; boxes.len()];
    Ok((boxes, ones, ConfidenceSource::Constant))
}

/// One sequence of a [`LongTermReport`].
#[derive(Debug, Clone, PartialEq)]
pub struct LongTermSequenceReport {
    /// Sequence name.
    pub name: String,
    /// Result rows (frame 1 included).
    pub frames: usize,
    /// The per-frame inputs.
    pub data: LongTermFrames,
    /// Its curves at the tracker's thresholds and their maximum of F.
    pub score: LongTermScore,
    /// Where the confidences came from.
    pub confidence: ConfidenceSource,
}

/// One tracker's long-term measures on a set of sequences.
#[derive(Debug, Clone, PartialEq)]
pub struct LongTermReport {
    /// The tracker.
    pub name: String,
    /// Per sequence.
    pub sequences: Vec<LongTermSequenceReport>,
    /// The toolkit's figures over all of them.
    pub overall: LongTermScore,
    /// The number of thresholds asked for.
    pub resolution: usize,
}

/// One sequence's inputs to [`LongTermReport::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct LongTermInput {
    /// Sequence name.
    pub name: String,
    /// Result rows (frame 1 included).
    pub frames: usize,
    /// The per-frame inputs.
    pub data: LongTermFrames,
    /// Where the confidences came from.
    pub confidence: ConfidenceSource,
}

impl LongTermInput {
    /// Builds the inputs of one sequence from its boxes, confidences and ground truth; errors
    /// name the sequence.
    pub fn new(
        name: &str,
        boxes: &[BBox],
        confidence: Vec<f64>,
        source: ConfidenceSource,
        anno: &[BBox],
    ) -> Result<Self> {
        let data =
            LongTermFrames::new(boxes, &confidence, anno).map_err(|e| EvalError::InSequence {
                sequence: name.to_string(),
                source: Box::new(e),
            })?;
        Ok(LongTermInput {
            name: name.to_string(),
            frames: boxes.len(),
            data,
            confidence: source,
        })
    }
}

impl LongTermReport {
    /// Evaluates `inputs` (see [`evaluate`]).
    pub fn new(name: &str, inputs: Vec<LongTermInput>, resolution: usize) -> Result<Self> {
        let data: Vec<&LongTermFrames> = inputs.iter().map(|i| &i.data).collect();
        let eval = evaluate(&data, resolution)?;
        let sequences = inputs
            .into_iter()
            .zip(eval.per_sequence)
            .map(|(i, score)| LongTermSequenceReport {
                name: i.name,
                frames: i.frames,
                data: i.data,
                score,
                confidence: i.confidence,
            })
            .collect();
        Ok(LongTermReport {
            name: name.to_string(),
            sequences,
            overall: eval.overall,
            resolution,
        })
    }

    /// The measures on the sequences named in `names` (thresholds from those sequences alone,
    /// as the toolkit computes a subset); `None` when the tracker has none of them.
    pub fn subset(&self, names: &[String]) -> Result<Option<LongTermScore>> {
        let data: Vec<&LongTermFrames> = self
            .sequences
            .iter()
            .filter(|s| names.contains(&s.name))
            .map(|s| &s.data)
            .collect();
        if data.is_empty() {
            return Ok(None);
        }
        Ok(Some(evaluate(&data, self.resolution)?.overall))
    }

    /// The sequences scored with confidence 1 everywhere (no confidence in the results).
    pub fn constant_confidence(&self) -> Vec<&str> {
        self.sequences
            .iter()
            .filter(|s| s.confidence == ConfidenceSource::Constant)
            .map(|s| s.name.as_str())
            .collect()
    }
}

/// Evaluates the result folder `dir` (`<seq>.txt`, confidences per [`read_long_term_result`])
/// on the suite's sequences; `only` limits them. Every sequence asked for must have a result.
pub fn long_term_results_dir(
    suite: &Suite,
    name: &str,
    dir: &Path,
    only: Option<&[String]>,
    resolution: usize,
) -> Result<LongTermReport> {
    let mut inputs = Vec::new();
    for entry in &suite.entries {
        if only.is_some_and(|o| !o.contains(&entry.name)) {
            continue;
        }
        let (boxes, confidence, source) = read_long_term_result(dir, &entry.name)?;
        if boxes.len() != entry.annotation.len() {
            return Err(EvalError::SequenceLengthMismatch {
                results_path: dir.join(format!("{}.txt", entry.name)),
                annotation_path: suite.root.clone(),
                results: boxes.len(),
                annotation: entry.annotation.len(),
            });
        }
        let input = LongTermInput::new(&entry.name, &boxes, confidence, source, &entry.annotation)?;
        inputs.push(input);
    }
    LongTermReport::new(name, inputs, resolution)
}

/// A tracker's long-term figures on one attribute subset.
#[derive(Debug, Clone, PartialEq)]
pub struct LongTermSubset {
    /// Sequences of the subset the tracker was evaluated on.
    pub sequences: usize,
    /// The figures (thresholds from the subset's sequences).
    pub score: LongTermScore,
}

/// Long-term figures per attribute: each tracker's sequences of the subset, evaluated as the
/// whole set is ([`LongTermReport::subset`]).
pub fn long_term_attribute_scores(
    table: AttributeTable,
    reports: &[&LongTermReport],
) -> Result<AttributeRows<LongTermSubset>> {
    let names = report_sequences(
        reports
            .iter()
            .flat_map(|r| r.sequences.iter().map(|s| s.name.as_str())),
    );
    let mut rows = Vec::new();
    for subset in table.subsets(&names) {
        let mut scores = Vec::with_capacity(reports.len());
        for r in reports {
            let n = r
                .sequences
                .iter()
                .filter(|s| subset.sequences.contains(&s.name))
                .count();
            scores.push(r.subset(&subset.sequences)?.map(|score| LongTermSubset {
                sequences: n,
                score,
            }));
        }
        rows.push((subset, scores));
    }
    Ok(AttributeRows {
        table,
        rows,
        trackers: reports.iter().map(|r| r.name.clone()).collect(),
    })
}

impl AttributeRows<LongTermSubset> {
    /// The JSON section of long-term figures.
    pub fn long_term_json(&self) -> AttributesJson<LongTermAttributeJson> {
        self.to_json(|name, s| LongTermAttributeJson {
            name: name.to_string(),
            sequences: s.sequences,
            precision: s.score.precision_at_best(),
            recall: s.score.recall_at_best(),
            f: s.score.f_max(),
        })
    }
}

#[cfg(test)]
mod tests;
