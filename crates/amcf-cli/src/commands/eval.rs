//! `amcf eval`: track every sequence of a dataset, score it, and write its results, JSON and plots.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use amcf::Params;
use amcf_eval::attributes::AttributeTable;
use amcf_eval::evaluate::{
    attribute_scores, protocol_name, score_result, score_results_dir, AttributeRows, Entry,
    EvalJson, EvalMeanJson, EvalSequenceJson, Scoring, Suite, TrackerJson, TrackerReport,
};
use amcf_eval::longterm::{
    confidence_path, long_term_attribute_scores, long_term_results_dir, write_confidence_values,
    ConfidenceSource, LongTermEvalJson, LongTermEvalMeanJson, LongTermEvalSequenceJson,
    LongTermInput, LongTermReport, LongTermSequenceJson, LongTermTrackerJson, DEFAULT_RESOLUTION,
};
use amcf_eval::metrics::{aggregate, Protocol, SequenceScore};
use amcf_eval::results::{write_tracker_results, FpsLen, FpsLenTable, FPS_LEN_FILE};
use amcf_eval::runner::{params_text, run_record_path, track_sequence, FrameTimes, Run, RunRecord};
use amcf_eval::source::{Decoding, Prefetch};
use clap::Args;

use super::figures::{dataset_title, draw_long_term_plots, draw_ope_attribute_plots, draw_plots};
use super::tables::{
    attribute_table, long_term_cells, note_constant_confidence, print_long_term_attributes,
    print_long_term_summary, print_ope_attributes, LONG_TERM_MEAN_NOTE,
};
use super::{parse_scoring_arg, progress, write_json, CliResult, TrackerOpts};

/// `amcf eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// A folder of sequence folders, a benchmark root (sequences/, anno/, results/) or one sequence.
    dataset: PathBuf,
    #[command(flatten)]
    tracker: TrackerOpts,
    /// Where to write `<name>/<seq>.txt` results.
    #[arg(long, default_value = "amcf-results")]
    results_dir: PathBuf,
    /// Tracker name in results, tables, JSON and plots.
    #[arg(long, default_value = "AMCF")]
    name: String,
    /// Write the report as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Draw precision, success and per-sequence timeline plots (PNG and SVG) into this folder.
    #[arg(long)]
    plots: Option<PathBuf>,
    /// Compare with a tracker of the benchmark's results/ (e.g. ECO_HC) or a folder of results.
    #[arg(long)]
    compare: Vec<String>,
    /// Sequences tracked in parallel (one thread each).
    #[arg(long, short, default_value_t = 1)]
    jobs: usize,
    /// Frames of each sequence decoded ahead on a second thread while its tracker works (0:
    /// decode in turn on the tracking thread, so that no decoder runs beside the tracker).
    #[arg(long, default_value_t = Prefetch::DEFAULT_CAPACITY)]
    prefetch: usize,
    /// Decode all frames of a sequence into memory before tracking it (about 2.7 MB per 720p
    /// frame), so that nothing else runs while it is tracked; overrides --prefetch.
    #[arg(long)]
    preload: bool,
    /// Scoring rules: otb-matlab, got10k (OPE precision and success) or vot-lt (long-term
    /// tracking precision, recall and F-score from the tracker's confidence).
    #[arg(long, default_value = "otb-matlab", value_parser = parse_scoring_arg)]
    protocol: Scoring,
    /// Also score each UAV123 attribute subset (`anno/att/<seq>.txt`); DIR gives the folder of
    /// attribute files (default: the benchmark's anno/att, or one beside the dataset).
    #[arg(long, value_name = "DIR", num_args = 0..=1)]
    attributes: Option<Option<PathBuf>>,
    /// Track only these sequences (names as in the dataset, comma-separated; repeatable).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    sequences: Vec<String>,
    /// Track only the first N sequences (natural order, after --sequences).
    #[arg(long, value_name = "N")]
    limit: Option<usize>,
    /// Reuse the runs of an earlier `eval` with the same name and parameters (kept in
    /// `<results-dir>/<name>/.runs/`): only the sequences without one are tracked.
    #[arg(long)]
    resume: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

pub fn eval(a: EvalArgs) -> CliResult {
    let suite = Suite::open(&a.dataset)?;
    let mut entries = suite.trackable();
    if !a.sequences.is_empty() {
        if let Some(unknown) = a
            .sequences
            .iter()
            .find(|n| !entries.iter().any(|e| &e.name == *n))
        {
            let known: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
            return Err(format!(
                "--sequences: {} has no sequence {unknown:?} with frames (it has: {})",
                a.dataset.display(),
                known.join(", ")
            )
            .into());
        }
        entries.retain(|e| a.sequences.contains(&e.name));
    }
    if let Some(n) = a.limit {
        if n == 0 {
            return Err("--limit must be at least 1".into());
        }
        entries.truncate(n);
    }
    if entries.is_empty() {
        return Err(format!(
            "{} holds no sequence with frames to track",
            a.dataset.display()
        )
        .into());
    }
    let params = a.tracker.params()?;
    let total: u64 = entries
        .iter()
        .filter_map(|e| e.sequence.as_ref())
        .map(|s| s.len() as u64)
        .sum();
    let bar = progress(Some(total), a.quiet);
    let jobs = a.jobs.clamp(1, entries.len());
    let next = AtomicUsize::new(0);
    let runs: Mutex<Vec<Option<Result<Run, String>>>> = Mutex::new(vec![None; entries.len()]);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(entry) = entries.get(i) else { break };
                let Some(seq) = entry.sequence.as_ref() else {
                    continue;
                };
                let record = run_record_path(&a.results_dir, &a.name, &entry.name);
                let r = match resumed(a.resume, &record, &params) {
                    Ok(Some(run)) => {
                        bar.inc(run.boxes.len() as u64);
                        Ok(run)
                    }
                    Ok(None) => {
                        let init = entry.annotation.first().copied();
                        let decoding = if a.preload {
                            Decoding::First
                        } else {
                            Decoding::from_prefetch(a.prefetch)
                        };
                        track_sequence(seq, &params, init, decoding, |_| bar.inc(1)).and_then(
                            |run| {
                                RunRecord::of(&entry.name, &params, &run).write(&record)?;
                                Ok(run)
                            },
                        )
                    }
                    Err(e) => Err(e),
                }
                .map_err(|e| e.to_string());
                if let Ok(mut v) = runs.lock() {
                    v[i] = Some(r);
                }
            });
        }
    });
    bar.finish_and_clear();
    let runs = runs.into_inner().map_err(|_| "a tracking thread failed")?;
    let out_dir = a.results_dir.join(&a.name);
    let mut tracked = Vec::new();
    for (entry, run) in entries.iter().zip(runs) {
        let run = run.ok_or("a sequence was not tracked")??;
        write_tracker_results(&a.results_dir, &a.name, &entry.name, &run.boxes, None)?;
        // Beside the 4-column OTB file, the confidences in the VOT toolkit's file convention,
        // which `amcf score --protocol vot-lt` reads.
        write_confidence_values(&confidence_path(&out_dir, &entry.name), &run.confidence)?;
        tracked.push((*entry, run));
    }
    let fps_path = a.results_dir.join(FPS_LEN_FILE);
    let mut merged = if fps_path.is_file() {
        FpsLenTable::read(&fps_path)?
    } else {
        FpsLenTable::default()
    };
    for (entry, run) in &tracked {
        merged.insert(
            &a.name,
            &entry.name,
            FpsLen {
                fps: run.fps(),
                len: run.boxes.len(),
            },
        );
    }
    merged.write(&fps_path)?;
    let names: Vec<String> = tracked.iter().map(|(e, _)| e.name.clone()).collect();
    let table = attribute_table(a.attributes.as_ref(), &a.dataset, &names)?;
    let n = tracked.len() as f64;
    let fps = tracked.iter().map(|(_, r)| r.fps()).sum::<f64>() / n;
    let fps_end_to_end = tracked.iter().map(|(_, r)| r.fps_end_to_end()).sum::<f64>() / n;
    match a.protocol {
        Scoring::Ope(protocol) => eval_ope(
            &a,
            &suite,
            &tracked,
            protocol,
            table,
            (fps, fps_end_to_end),
            jobs,
        )?,
        Scoring::LongTerm => eval_long_term(
            &a,
            &suite,
            &tracked,
            &out_dir,
            table,
            (fps, fps_end_to_end),
            jobs,
        )?,
    }
    if !a.quiet {
        eprintln!("results written to {}", out_dir.display());
    }
    Ok(())
}

/// With `--resume`, the run stored at `record` if it was made with `params`.
fn resumed(
    resume: bool,
    record: &Path,
    params: &Params,
) -> amcf_eval::metrics::Result<Option<Run>> {
    if !resume || !record.is_file() {
        return Ok(None);
    }
    let r = RunRecord::read(record)?;
    if r.params != params_text(params) {
        return Ok(None);
    }
    r.to_run(record).map(Some)
}

/// One line on the time of an `update` over all tracked frames, and of the re-detection frames.
fn print_frame_times(t: &FrameTimes) {
    let mut line = format!(
        "update time over {} frames: median {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        t.frames, t.median_ms, t.p99_ms, t.max_ms
    );
    if t.redetection_frames > 0 {
        line += &format!(
            "; {} re-detection frames, mean {:.2} ms",
            t.redetection_frames, t.redetection_mean_ms
        );
    }
    println!("{line}");
}

/// The OPE part of `eval`: scores, tables, JSON and plots.
fn eval_ope(
    a: &EvalArgs,
    suite: &Suite,
    tracked: &[(&Entry, Run)],
    protocol: Protocol,
    table: Option<AttributeTable>,
    (fps, fps_end_to_end): (f64, f64),
    jobs: usize,
) -> CliResult {
    let mut ours = Vec::new();
    let mut seq_json = Vec::new();
    for (entry, run) in tracked {
        let rep = score_result(suite, entry, &run.boxes, None, protocol)?;
        seq_json.push(EvalSequenceJson {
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
        name: a.name.clone(),
        overall: aggregate(&scores, protocol)?,
        sequences: ours,
    };
    let names: Vec<String> = ours.sequences.iter().map(|s| s.name.clone()).collect();
    let mut compared = Vec::new();
    for c in &a.compare {
        let (name, dir) = suite.resolve_tracker(c)?;
        compared.push(score_results_dir(
            suite,
            &name,
            &dir,
            Some(&names),
            protocol,
        )?);
    }
    let mean = EvalMeanJson {
        precision_20: ours.overall.precision_20,
        auc: ours.overall.auc,
        success_50: ours.overall.success_50,
        fps,
        fps_end_to_end,
        frame_time: FrameTimes::of(tracked.iter().map(|(_, r)| r)),
    };
    print_eval_table(a, protocol, &seq_json, &mean, &compared);
    let mut all = vec![&ours];
    all.extend(compared.iter());
    let attributes = match table {
        Some(t) => Some(attribute_scores(t, &all, protocol)?),
        None => None,
    };
    if let Some(rows) = &attributes {
        println!();
        print_ope_attributes(rows, 3);
    }
    let report = EvalJson {
        protocol: protocol_name(protocol).to_string(),
        tracker: a.name.clone(),
        preset: a.tracker.preset.to_string(),
        variant: a.tracker.variant.to_string(),
        sequences: seq_json,
        mean,
        compare: compared.iter().map(TrackerJson::from).collect(),
        jobs,
        attributes: attributes.as_ref().map(AttributeRows::ope_json),
    };
    if let Some(path) = &a.json {
        write_json(path, &report)?;
    }
    if let Some(dir) = &a.plots {
        let title = dataset_title(&a.dataset);
        draw_plots(dir, &title, &all, &a.name)?;
        if let Some(rows) = &attributes {
            draw_ope_attribute_plots(dir, &title, rows, &a.name)?;
        }
        if !a.quiet {
            eprintln!("plots written to {}", dir.display());
        }
    }
    Ok(())
}

/// The long-term part of `eval`: the VOT-LT measures from the tracker's confidences.
fn eval_long_term(
    a: &EvalArgs,
    suite: &Suite,
    tracked: &[(&Entry, Run)],
    out_dir: &Path,
    table: Option<AttributeTable>,
    (fps, fps_end_to_end): (f64, f64),
    jobs: usize,
) -> CliResult {
    let mut inputs = Vec::new();
    for (entry, run) in tracked {
        inputs.push(LongTermInput::new(
            &entry.name,
            &run.boxes,
            run.confidence.clone(),
            ConfidenceSource::File(confidence_path(out_dir, &entry.name)),
            &entry.annotation,
        )?);
    }
    let ours = LongTermReport::new(&a.name, inputs, DEFAULT_RESOLUTION)?;
    let names: Vec<String> = ours.sequences.iter().map(|s| s.name.clone()).collect();
    let mut compared = Vec::new();
    for c in &a.compare {
        let (name, dir) = suite.resolve_tracker(c)?;
        compared.push(long_term_results_dir(
            suite,
            &name,
            &dir,
            Some(&names),
            DEFAULT_RESOLUTION,
        )?);
    }
    println!(
        "{} ({} preset, {} variant), vot-lt protocol",
        a.name, a.tracker.preset, a.tracker.variant
    );
    println!(
        "{:<16} {:>6} {:>7} {:>7} {:>7} {:>7} {:>9} {:>9}",
        "sequence", "frames", "Pr", "Re", "F", "thresh", "FPS", "FPS(e2e)"
    );
    for ((_, run), s) in tracked.iter().zip(&ours.sequences) {
        println!(
            "{:<16} {:>6} {} {:>9.1} {:>9.1}",
            s.name,
            s.frames,
            long_term_cells(&s.score, 3),
            run.fps(),
            run.fps_end_to_end()
        );
    }
    let frames: usize = ours.sequences.iter().map(|s| s.frames).sum();
    println!(
        "{:<16} {:>6} {} {:>9.1} {:>9.1}",
        "mean",
        frames,
        long_term_cells(&ours.overall, 3),
        fps,
        fps_end_to_end
    );
    println!("{LONG_TERM_MEAN_NOTE}");
    print_frame_times(&FrameTimes::of(tracked.iter().map(|(_, r)| r)));
    note_constant_confidence(&compared);
    if !compared.is_empty() {
        println!();
        print_long_term_summary(std::iter::once(&ours).chain(&compared), 3);
    }
    let mut all = vec![&ours];
    all.extend(compared.iter());
    let attributes = match table {
        Some(t) => Some(long_term_attribute_scores(t, &all)?),
        None => None,
    };
    if let Some(rows) = &attributes {
        println!();
        print_long_term_attributes(rows, 3);
    }
    let report = LongTermEvalJson {
        protocol: Scoring::LongTerm.name().to_string(),
        tracker: a.name.clone(),
        preset: a.tracker.preset.to_string(),
        variant: a.tracker.variant.to_string(),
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
            frame_time: FrameTimes::of(tracked.iter().map(|(_, r)| r)),
        },
        compare: compared.iter().map(LongTermTrackerJson::from).collect(),
        jobs,
        attributes: attributes.as_ref().map(AttributeRows::long_term_json),
    };
    if let Some(path) = &a.json {
        write_json(path, &report)?;
    }
    if let Some(dir) = &a.plots {
        let title = dataset_title(&a.dataset);
        draw_long_term_plots(dir, &title, &all, attributes.as_ref(), &a.name)?;
        if !a.quiet {
            eprintln!("plots written to {}", dir.display());
        }
    }
    Ok(())
}

fn print_eval_table(
    a: &EvalArgs,
    protocol: Protocol,
    seqs: &[EvalSequenceJson],
    mean: &EvalMeanJson,
    compared: &[TrackerReport],
) {
    println!(
        "{} ({} preset, {} variant), {} protocol",
        a.name,
        a.tracker.preset,
        a.tracker.variant,
        protocol_name(protocol)
    );

    println!(
        "{:<16} {:>6} {:>7} {:>7} {:>7} {:>9} {:>9}",
        "sequence", "frames", "P@20", "AUC", "S@0.5", "FPS", "FPS(e2e)"
    );
    for s in seqs {
        println!(
            "{:<16} {:>6} {:>7.3} {:>7.3} {:>7.3} {:>9.1} {:>9.1}",
            s.name, s.frames, s.precision_20, s.auc, s.success_50, s.fps, s.fps_end_to_end
        );
    }
    let frames: usize = seqs.iter().map(|s| s.frames).sum();
    println!(
        "{:<16} {:>6} {:>7.3} {:>7.3} {:>7.3} {:>9.1} {:>9.1}",
        "mean", frames, mean.precision_20, mean.auc, mean.success_50, mean.fps, mean.fps_end_to_end
    );
    print_frame_times(&mean.frame_time);
    if !compared.is_empty() {
        println!();
        println!(
            "{:<24} {:>6} {:>7} {:>7} {:>7}",
            "tracker", "seqs", "P@20", "AUC", "S@0.5"
        );
        println!(
            "{:<24} {:>6} {:>7.3} {:>7.3} {:>7.3}",
            a.name,
            seqs.len(),
            mean.precision_20,
            mean.auc,
            mean.success_50
        );
        for c in compared {
            println!(
                "{:<24} {:>6} {:>7.3} {:>7.3} {:>7.3}",
                c.name,
                c.sequences.len(),
                c.overall.precision_20,
                c.overall.auc,
                c.overall.success_50
            );
        }
    }
}
