//! The JSON reports of the long-term measures: per sequence, per tracker and per attribute, and
//! those of `score` and `eval`.

use serde::{Serialize, Serializer};

use super::{LongTermReport, LongTermSequenceReport};
use crate::evaluate::AttributesJson;
use crate::runner::FrameTimes;

/// Serialises a threshold: a number, or the string `"inf"` / `"-inf"` (JSON has no infinity).
fn threshold_json<S: Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if v.is_infinite() {
        s.serialize_str(if *v > 0.0 { "inf" } else { "-inf" })
    } else {
        s.serialize_f64(*v)
    }
}

/// Figures of one sequence.
#[derive(Debug, Clone, Serialize)]
pub struct LongTermSequenceJson {
    /// Sequence.
    pub name: String,
    /// Result rows (frame 1 included).
    pub frames: usize,
    /// Tracking precision at the sequence's threshold of maximum F.
    pub precision: f64,
    /// Tracking recall there.
    pub recall: f64,
    /// The maximum of F.
    pub f: f64,
    /// The threshold (a number, or `"inf"` / `"-inf"`).
    #[serde(serialize_with = "threshold_json")]
    pub threshold: f64,
    /// `column`, `file` or `constant` (confidence 1, none in the results).
    pub confidence: &'static str,
}

impl From<&LongTermSequenceReport> for LongTermSequenceJson {
    fn from(s: &LongTermSequenceReport) -> Self {
        LongTermSequenceJson {
            name: s.name.clone(),
            frames: s.frames,
            precision: s.score.precision_at_best(),
            recall: s.score.recall_at_best(),
            f: s.score.f_max(),
            threshold: s.score.threshold(),
            confidence: s.confidence.kind(),
        }
    }
}

/// One tracker's figures.
#[derive(Debug, Clone, Serialize)]
pub struct LongTermTrackerJson {
    /// Tracker.
    pub name: String,
    /// Sequences evaluated.
    pub sequences: usize,
    /// Tracking precision at the threshold of maximum F of the mean curves.
    pub precision: f64,
    /// Tracking recall there.
    pub recall: f64,
    /// The F-score: the maximum of F of the mean curves.
    pub f: f64,
    /// The threshold (a number, or `"inf"` / `"-inf"`).
    #[serde(serialize_with = "threshold_json")]
    pub threshold: f64,
    /// Sequences scored with confidence 1 (no confidence in the results).
    pub constant_confidence: Vec<String>,
    /// Per sequence.
    pub per_sequence: Vec<LongTermSequenceJson>,
}

impl From<&LongTermReport> for LongTermTrackerJson {
    fn from(r: &LongTermReport) -> Self {
        LongTermTrackerJson {
            name: r.name.clone(),
            sequences: r.sequences.len(),
            precision: r.overall.precision_at_best(),
            recall: r.overall.recall_at_best(),
            f: r.overall.f_max(),
            threshold: r.overall.threshold(),
            constant_confidence: r
                .constant_confidence()
                .into_iter()
                .map(str::to_string)
                .collect(),
            per_sequence: r.sequences.iter().map(LongTermSequenceJson::from).collect(),
        }
    }
}

/// One tracker on one attribute subset.
#[derive(Debug, Clone, Serialize)]
pub struct LongTermAttributeJson {
    /// Tracker.
    pub name: String,
    /// Sequences of the subset the tracker was evaluated on.
    pub sequences: usize,
    /// Tracking precision at the maximum of F.
    pub precision: f64,
    /// Tracking recall there.
    pub recall: f64,
    /// The maximum of F.
    pub f: f64,
}

/// The `score --protocol vot-lt` report.
#[derive(Debug, Clone, Serialize)]
pub struct LongTermScoreJson {
    /// `vot-lt`.
    pub protocol: String,
    /// Number of thresholds asked for.
    pub resolution: usize,
    /// One entry per tracker.
    pub trackers: Vec<LongTermTrackerJson>,
    /// Per attribute, with `--attributes`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attributes: Option<AttributesJson<LongTermAttributeJson>>,
}

/// One sequence in the `eval --protocol vot-lt` report.
#[derive(Debug, Clone, Serialize)]
pub struct LongTermEvalSequenceJson {
    /// The long-term figures.
    #[serde(flatten)]
    pub scores: LongTermSequenceJson,
    /// Tracking FPS (init + update only).
    pub fps: f64,
    /// FPS including decoding.
    pub fps_end_to_end: f64,
    /// The distribution of the `update` times.
    pub frame_time: FrameTimes,
}

/// The overall figures in the `eval --protocol vot-lt` report.
#[derive(Debug, Clone, Serialize)]
pub struct LongTermEvalMeanJson {
    /// Tracking precision at the threshold of maximum F of the mean curves.
    pub precision: f64,
    /// Tracking recall there.
    pub recall: f64,
    /// The F-score.
    pub f: f64,
    /// The threshold (a number, or `"inf"` / `"-inf"`).
    #[serde(serialize_with = "threshold_json")]
    pub threshold: f64,
    /// Mean of the per-sequence FPS.
    pub fps: f64,
    /// Mean of the per-sequence end-to-end FPS.
    pub fps_end_to_end: f64,
    /// The distribution of the `update` times over all sequences' frames.
    pub frame_time: FrameTimes,
}

/// The `eval --protocol vot-lt` report.
#[derive(Debug, Clone, Serialize)]
pub struct LongTermEvalJson {
    /// `vot-lt`.
    pub protocol: String,
    /// Tracker name.
    pub tracker: String,
    /// Parameter preset.
    pub preset: String,
    /// Table I variant.
    pub variant: String,
    /// Number of thresholds asked for.
    pub resolution: usize,
    /// Per sequence.
    pub sequences: Vec<LongTermEvalSequenceJson>,
    /// Overall.
    pub mean: LongTermEvalMeanJson,
    /// Compared trackers on the same sequences.
    pub compare: Vec<LongTermTrackerJson>,
    /// Worker threads used.
    pub jobs: usize,
    /// Per attribute, with `--attributes`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attributes: Option<AttributesJson<LongTermAttributeJson>>,
}
