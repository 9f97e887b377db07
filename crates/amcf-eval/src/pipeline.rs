//! `amcf eval` as a library: choose the sequences of a dataset, track them (or take the runs
//! stored by an earlier or a distributed evaluation), write the result files, score them and build
//! the report. The command line prints and plots the [`Report`]; the Python package returns it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use amcf::Params;

use crate::attributes::AttributeTable;
use crate::evaluate::{
    attribute_scores, protocol_name, score_result, score_results_dir, AttributeRows, Entry,
    EvalJson, EvalMeanJson, EvalSequenceJson, Scoring, Suite, TrackerJson, TrackerReport,
};
use crate::longterm::{
    confidence_path, long_term_attribute_scores, long_term_results_dir, write_confidence_values,
    ConfidenceSource, LongTermEvalJson, LongTermEvalMeanJson, LongTermEvalSequenceJson,
    LongTermInput, LongTermReport, LongTermSequenceJson, LongTermSubset, LongTermTrackerJson,
    DEFAULT_RESOLUTION,
};
use crate::metrics::{aggregate, BenchmarkScore, EvalError, Result, SequenceScore};
use crate::results::{write_tracker_results, FpsLen, FpsLenTable, FPS_LEN_FILE};
use crate::runner::{params_text, run_record_path, track_sequence, FrameTimes, Run, RunRecord};
use crate::source::Decoding;
use crate::toolkits::{write_toolkit_results, RunView};

/// What an evaluation runs and where it writes.
#[derive(Debug, Clone)]
pub struct EvalConfig {
    /// The tracker's parameters.
    pub params: Params,
    /// The preset and variant names, for the report.
    pub preset: String,
    /// See `preset`.
    pub variant: String,
    /// The tracker's name in results, tables and the report.
    pub name: String,
    /// Results go to `<results_dir>/<name>/<seq>.txt`.
    pub results_dir: PathBuf,
    /// Scoring rules.
    pub protocol: Scoring,
    /// Trackers to compare with (names under the benchmark's `results/`, or folders).
    pub compare: Vec<String>,
    /// Sequences tracked at once (one thread each).
    pub jobs: usize,
    /// How frames are decoded.
    pub decoding: Decoding,
    /// Reuse the stored runs made with the same parameters.
    pub resume: bool,
}

/// The sequences of `suite` to track: those named in `sequences` (all when empty), then the
/// first `limit`.
pub fn select<'a>(
    suite: &'a Suite,
    sequences: &[String],
    limit: Option<usize>,
) -> Result<Vec<&'a Entry>> {
    let mut entries = suite.trackable();
    if let Some(unknown) = sequences
        .iter()
        .find(|n| !entries.iter().any(|e| &e.name == *n))
    {
        return Err(EvalError::NotSelectable {
            root: suite.root.clone(),
            name: unknown.clone(),
            known: entries.iter().map(|e| e.name.clone()).collect(),
        });
    }
    if !sequences.is_empty() {
        entries.retain(|e| sequences.contains(&e.name));
    }
    if let Some(n) = limit {
        entries.truncate(n);
    }
    Ok(entries)
}

/// The run stored at `record` if there is one made with `params`.
pub fn stored_run(record: &Path, params: &Params) -> Result<Option<Run>> {
    if !record.is_file() {
        return Ok(None);
    }
    let r = RunRecord::read(record)?;
    if r.params != params_text(params) {
        return Ok(None);
    }
    r.to_run(record).map(Some)
}

/// Tracks one sequence as an evaluation does and stores its run (what a worker of a
/// distributed evaluation does); the stored run is returned as it is with `resume`.
pub fn track_entry(
    cfg: &EvalConfig,
    entry: &Entry,
    on_frame: &(dyn Fn(u64) + Sync),
) -> Result<Run> {
    let record = run_record_path(&cfg.results_dir, &cfg.name, &entry.name);
    let stored = if cfg.resume {
        stored_run(&record, &cfg.params)?
    } else {
        None
    };
    if let Some(run) = stored {
        on_frame(run.boxes.len() as u64);
        return Ok(run);
    }
    let Some(seq) = entry.sequence.as_ref() else {
        return Err(EvalError::MissingFolder {
            path: cfg.results_dir.clone(),
            what: "the sequence has no frames to track",
        });
    };
    let init = entry.annotation.first().copied();
    let run = track_sequence(seq, &cfg.params, init, cfg.decoding, |_| on_frame(1))?;
    RunRecord::of(&entry.name, &cfg.params, &run).write(&record)?;
    Ok(run)
}

/// Tracks `entries` on [`EvalConfig::jobs`] threads; `on_frame(n)` counts frames done.
pub fn track_entries(
    cfg: &EvalConfig,
    entries: &[&Entry],
    on_frame: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Run>> {
    let jobs = cfg.jobs.clamp(1, entries.len().max(1));
    let next = AtomicUsize::new(0);
    let runs: Mutex<Vec<Option<Result<Run>>>> =
        Mutex::new((0..entries.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(entry) = entries.get(i) else { break };
                let r = track_entry(cfg, entry, on_frame);
                if let Ok(mut v) = runs.lock() {
                    v[i] = Some(r);
                }
            });
        }
    });
    let runs = runs.into_inner().map_err(|_| EvalError::Io {
        path: cfg.results_dir.clone(),
        source: std::io::Error::other("a tracking thread failed"),
    })?;
    runs.into_iter()
        .map(|r| {
            r.unwrap_or_else(|| {
                Err(EvalError::Io {
                    path: cfg.results_dir.clone(),
                    source: std::io::Error::other("a sequence was not tracked"),
                })
            })
        })
        .collect()
}

/// Writes each run's `<seq>.txt` and `<seq>_confidence.value`, the files of the benchmark's own
/// toolkit when `suite` is in its layout ([`crate::toolkits`]), and merges the runs' FPS and
/// length into `fps_len.json`.
pub fn write_runs(cfg: &EvalConfig, suite: &Suite, tracked: &[(&Entry, Run)]) -> Result<()> {
    let out_dir = cfg.results_dir.join(&cfg.name);
    for (entry, run) in tracked {
        write_tracker_results(&cfg.results_dir, &cfg.name, &entry.name, &run.boxes, None)?;
        // Beside the 4-column OTB file, the confidences in the VOT toolkit's file convention,
        // which `amcf score --protocol vot-lt` reads.
        write_confidence_values(&confidence_path(&out_dir, &entry.name), &run.confidence)?;
        if let Some(layout) = suite.layout {
            let view = RunView {
                boxes: &run.boxes,
                confidence: &run.confidence,
                frame_times: &run.frame_times,
            };
            write_toolkit_results(layout, &cfg.results_dir, &cfg.name, &entry.name, view)?;
        }
    }
    let fps_path = cfg.results_dir.join(FPS_LEN_FILE);
    let mut merged = if fps_path.is_file() {
        FpsLenTable::read(&fps_path)?
    } else {
        FpsLenTable::default()
    };
    for (entry, run) in tracked {
        merged.insert(
            &cfg.name,
            &entry.name,
            FpsLen {
                fps: run.fps(),
                len: run.boxes.len(),
            },
        );
    }
    merged.write(&fps_path)
}

/// An evaluation's figures: the report as JSON, and what the tables and plots are drawn from.
#[derive(Debug, Clone)]
pub enum Report {
    /// One-pass evaluation.
    Ope {
        /// The report.
        json: EvalJson,
        /// This tracker's scores first, then the compared trackers'.
        trackers: Vec<TrackerReport>,
        /// Per attribute.
        attributes: Option<AttributeRows<BenchmarkScore>>,
    },
    /// The VOT long-term measures.
    LongTerm {
        /// The report.
        json: LongTermEvalJson,
        /// This tracker's scores first, then the compared trackers'.
        trackers: Vec<LongTermReport>,
        /// Per attribute.
        attributes: Option<AttributeRows<LongTermSubset>>,
    },
}

impl Report {
    /// The JSON text `amcf eval --json` writes (ending with a newline).
    pub fn to_json(&self) -> String {
        let text = match self {
            Report::Ope { json, .. } => serde_json::to_string_pretty(json),
            Report::LongTerm { json, .. } => serde_json::to_string_pretty(json),
        };
        // Serialising these plain structs cannot fail.
        text.unwrap_or_default() + "\n"
    }
}

/// Whether a report can be made of `tracked`: true when every sequence has its ground truth,
/// false when none has (a split whose ground truth is withheld: the results are for the
/// benchmark's server), and an error naming one of each when they are mixed.
pub fn scorable(tracked: &[&Entry]) -> Result<bool> {
    let scored = tracked.iter().find(|e| e.is_scored());
    match (scored, tracked.iter().find(|e| !e.is_scored())) {
        (Some(a), Some(b)) => Err(EvalError::MixedGroundTruth {
            scored: a.name.clone(),
            withheld: b.name.clone(),
        }),
        (_, None) => Ok(true),
        (None, Some(_)) => Ok(false),
    }
}

/// Scores the tracked runs (and the compared trackers on the same sequences) into a report.
pub fn report(
    cfg: &EvalConfig,
    suite: &Suite,
    tracked: &[(&Entry, Run)],
    table: Option<AttributeTable>,
) -> Result<Report> {
    let n = tracked.len().max(1) as f64;
    let fps = tracked.iter().map(|(_, r)| r.fps()).sum::<f64>() / n;
    let fps_end_to_end = tracked.iter().map(|(_, r)| r.fps_end_to_end()).sum::<f64>() / n;
    let all_times = FrameTimes::of(tracked.iter().map(|(_, r)| r));
    let jobs = cfg.jobs.clamp(1, tracked.len().max(1));
    match cfg.protocol {
        Scoring::Ope(protocol) => {
            let mut ours = Vec::new();
            let mut sequences = Vec::new();
            for (entry, run) in tracked {
                let rep = score_result(suite, entry, &run.boxes, None, protocol)?;
                sequences.push(EvalSequenceJson {
                    name: entry.name.clone(),
                    frames: run.boxes.len(),
                    precision_20: rep.score.precision_20,
                    auc: rep.score.auc,
                    success_50: rep.score.success_50,
                    fps: run.fps(),
                    fps_end_to_end: run.fps_end_to_end(),
                    frame_time: FrameTimes::of([run]),
                });
                ours.push(rep);
            }
            let scores: Vec<SequenceScore> = ours.iter().map(|r| r.score).collect();
            let ours = TrackerReport {
                name: cfg.name.clone(),
                overall: aggregate(&scores, protocol)?,
                sequences: ours,
            };
            let names: Vec<String> = ours.sequences.iter().map(|s| s.name.clone()).collect();
            let mut trackers = vec![ours];
            for c in &cfg.compare {
                let (name, dir) = suite.resolve_tracker(c)?;
                trackers.push(score_results_dir(
                    suite,
                    &name,
                    &dir,
                    Some(&names),
                    protocol,
                )?);
            }
            let attributes = match table {
                Some(t) => Some(attribute_scores(
                    t,
                    &trackers.iter().collect::<Vec<_>>(),
                    protocol,
                )?),
                None => None,
            };
            let overall = trackers[0].overall;
            let json = EvalJson {
                protocol: protocol_name(protocol).to_string(),
                tracker: cfg.name.clone(),
                preset: cfg.preset.clone(),
                variant: cfg.variant.clone(),
                sequences,
                mean: EvalMeanJson {
                    precision_20: overall.precision_20,
                    auc: overall.auc,
                    success_50: overall.success_50,
                    fps,
                    fps_end_to_end,
                    frame_time: all_times,
                },
                compare: trackers[1..].iter().map(TrackerJson::from).collect(),
                jobs,
                attributes: attributes.as_ref().map(AttributeRows::ope_json),
            };
            Ok(Report::Ope {
                json,
                trackers,
                attributes,
            })
        }
        Scoring::LongTerm => {
            let out_dir = cfg.results_dir.join(&cfg.name);
            let mut inputs = Vec::new();
            for (entry, run) in tracked {
                inputs.push(LongTermInput::new(
                    &entry.name,
                    &run.boxes,
                    run.confidence.clone(),
                    ConfidenceSource::File(confidence_path(&out_dir, &entry.name)),
                    &entry.annotation,
                )?);
            }
            let ours = LongTermReport::new(&cfg.name, inputs, DEFAULT_RESOLUTION)?;
            let names: Vec<String> = ours.sequences.iter().map(|s| s.name.clone()).collect();
            let mut trackers = vec![ours];
            for c in &cfg.compare {
                let (name, dir) = suite.resolve_tracker(c)?;
                trackers.push(long_term_results_dir(
                    suite,
                    &name,
                    &dir,
                    Some(&names),
                    DEFAULT_RESOLUTION,
                )?);
            }
            let attributes = match table {
                Some(t) => Some(long_term_attribute_scores(
                    t,
                    &trackers.iter().collect::<Vec<_>>(),
                )?),
                None => None,
            };
            let ours = &trackers[0];
            let json = LongTermEvalJson {
                protocol: Scoring::LongTerm.name().to_string(),
                tracker: cfg.name.clone(),
                preset: cfg.preset.clone(),
                variant: cfg.variant.clone(),
                resolution: DEFAULT_RESOLUTION,
                sequences: tracked
                    .iter()
                    .zip(&ours.sequences)
                    .map(|((_, run), s)| LongTermEvalSequenceJson {
                        scores: LongTermSequenceJson::from(s),
                        fps: run.fps(),
                        fps_end_to_end: run.fps_end_to_end(),
                        frame_time: FrameTimes::of([run]),
                    })
                    .collect(),
                mean: LongTermEvalMeanJson {
                    precision: ours.overall.precision_at_best(),
                    recall: ours.overall.recall_at_best(),
                    f: ours.overall.f_max(),
                    threshold: ours.overall.threshold(),
                    fps,
                    fps_end_to_end,
                    frame_time: all_times,
                },
                compare: trackers[1..]
                    .iter()
                    .map(LongTermTrackerJson::from)
                    .collect(),
                jobs,
                attributes: attributes.as_ref().map(AttributeRows::long_term_json),
            };
            Ok(Report::LongTerm {
                json,
                trackers,
                attributes,
            })
        }
    }
}
