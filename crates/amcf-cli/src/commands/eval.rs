//! `amcf eval`: track every sequence of a dataset, score it, and write its results, JSON and plots.

use std::path::PathBuf;

use amcf_eval::evaluate::{AttributeRows, Entry, EvalJson, Scoring, Suite, TrackerReport};
use amcf_eval::layouts::Layout;
use amcf_eval::longterm::{LongTermEvalJson, LongTermReport, LongTermSubset};
use amcf_eval::pipeline::{
    report, scorable, select, track_entries, write_runs, EvalConfig, Report,
};
use amcf_eval::runner::{FrameTimes, Run};
use amcf_eval::source::{Decoding, Prefetch};
use amcf_eval::toolkits::{GOT10K_DIR, VOT_DIR};
use clap::Args;

use super::figures::{dataset_title, draw_long_term_plots, draw_ope_attribute_plots, draw_plots};
use super::tables::{
    attribute_table, long_term_cells, note_constant_confidence, print_long_term_attributes,
    print_long_term_summary, print_ope_attributes, LONG_TERM_MEAN_NOTE,
};
use super::{parse_scoring_arg, progress, write_text, CliResult, TrackerOpts};

/// `amcf eval`.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// A folder of sequence folders, a benchmark root (sequences/, anno/, results/), one
    /// sequence, or a benchmark as shipped (UAV123, UAV20L, UAVDT, GOT-10k, LaSOT, VOT,
    /// TrackingNet; docs/datasets.md).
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
    /// Scoring rules: otb-matlab, got10k, lasot (OPE precision and success) or vot-lt
    /// (long-term tracking precision, recall and F-score from the tracker's confidence).
    /// Default: the benchmark toolkit's (got10k for GOT-10k, lasot for LaSOT), else otb-matlab.
    #[arg(long, value_parser = parse_scoring_arg)]
    protocol: Option<Scoring>,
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
    if a.limit == Some(0) {
        return Err("--limit must be at least 1".into());
    }
    let entries = select(&suite, &a.sequences, a.limit)?;
    if entries.is_empty() {
        return Err(format!(
            "{} holds no sequence with frames to track",
            a.dataset.display()
        )
        .into());
    }
    let cfg = EvalConfig {
        params: a.tracker.params()?,
        preset: a.tracker.preset.to_string(),
        variant: a.tracker.variant.to_string(),
        name: a.name.clone(),
        results_dir: a.results_dir.clone(),
        protocol: a.protocol.unwrap_or_else(|| suite.default_scoring()),
        compare: a.compare.clone(),
        jobs: a.jobs,
        decoding: if a.preload {
            Decoding::First
        } else {
            Decoding::from_prefetch(a.prefetch)
        },
        resume: a.resume,
    };
    let total: u64 = entries
        .iter()
        .filter_map(|e| e.sequence.as_ref())
        .map(|s| s.len() as u64)
        .sum();
    let bar = progress(Some(total), a.quiet);
    let runs = track_entries(&cfg, &entries, &|n| bar.inc(n));
    bar.finish_and_clear();
    let tracked: Vec<(&Entry, Run)> = entries.iter().copied().zip(runs?).collect();
    write_runs(&cfg, &suite, &tracked)?;
    if !scorable(&entries)? {
        if !a.quiet {
            eprintln!(
                "{} sequences tracked; their ground truth is withheld, so there is nothing to \
                 score: submit the results to the benchmark's server",
                tracked.len()
            );
        }
        print_written(&a, &suite);
        return Ok(());
    }
    let names: Vec<String> = tracked.iter().map(|(e, _)| e.name.clone()).collect();
    let table = attribute_table(a.attributes.as_ref(), &a.dataset, &names)?;
    let report = report(&cfg, &suite, &tracked, table)?;
    match &report {
        Report::Ope {
            json,
            trackers,
            attributes,
        } => {
            print_eval_table(&a, json, &trackers[1..]);
            if let Some(rows) = attributes {
                println!();
                print_ope_attributes(rows, 3);
            }
        }
        Report::LongTerm {
            json,
            trackers,
            attributes,
        } => print_long_term(&a, json, trackers, attributes.as_ref()),
    }
    if let Some(path) = &a.json {
        write_text(path, &report.to_json())?;
    }
    if let Some(dir) = &a.plots {
        let title = dataset_title(&a.dataset);
        match &report {
            Report::Ope {
                trackers,
                attributes,
                ..
            } => {
                draw_plots(dir, &title, &trackers.iter().collect::<Vec<_>>(), &a.name)?;
                if let Some(rows) = attributes {
                    draw_ope_attribute_plots(dir, &title, rows, &a.name)?;
                }
            }
            Report::LongTerm {
                trackers,
                attributes,
                ..
            } => draw_long_term_plots(
                dir,
                &title,
                &trackers.iter().collect::<Vec<_>>(),
                attributes.as_ref(),
                &a.name,
            )?,
        }
        if !a.quiet {
            eprintln!("plots written to {}", dir.display());
        }
    }
    print_written(&a, &suite);
    Ok(())
}

fn print_written(a: &EvalArgs, suite: &Suite) {
    if a.quiet {
        return;
    }
    eprintln!(
        "results written to {}",
        a.results_dir.join(&a.name).display()
    );
    let toolkit = match suite.layout {
        Some(Layout::Got10k) => Some(a.results_dir.join(GOT10K_DIR).join(&a.name)),
        Some(Layout::Vot) => Some(a.results_dir.join(VOT_DIR).join(&a.name)),
        _ => None,
    };
    if let Some(dir) = toolkit {
        eprintln!("in the benchmark toolkit's format: {}", dir.display());
    }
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

/// The long-term table of `eval`: per sequence and overall Pr, Re, F, the threshold and FPS.
fn print_long_term(
    a: &EvalArgs,
    json: &LongTermEvalJson,
    trackers: &[LongTermReport],
    attributes: Option<&AttributeRows<LongTermSubset>>,
) {
    let ours = &trackers[0];
    println!(
        "{} ({} preset, {} variant), vot-lt protocol",
        a.name, a.tracker.preset, a.tracker.variant
    );
    println!(
        "{:<16} {:>6} {:>7} {:>7} {:>7} {:>7} {:>9} {:>9}",
        "sequence", "frames", "Pr", "Re", "F", "thresh", "FPS", "FPS(e2e)"
    );
    for (j, s) in json.sequences.iter().zip(&ours.sequences) {
        println!(
            "{:<16} {:>6} {} {:>9.1} {:>9.1}",
            s.name,
            s.frames,
            long_term_cells(&s.score, 3),
            j.fps,
            j.fps_end_to_end
        );
    }
    let frames: usize = ours.sequences.iter().map(|s| s.frames).sum();
    println!(
        "{:<16} {:>6} {} {:>9.1} {:>9.1}",
        "mean",
        frames,
        long_term_cells(&ours.overall, 3),
        json.mean.fps,
        json.mean.fps_end_to_end
    );
    println!("{LONG_TERM_MEAN_NOTE}");
    print_frame_times(&json.mean.frame_time);
    let compared = &trackers[1..];
    note_constant_confidence(compared);
    if !compared.is_empty() {
        println!();
        print_long_term_summary(trackers.iter(), 3);
    }
    if let Some(rows) = attributes {
        println!();
        print_long_term_attributes(rows, 3);
    }
}

fn print_eval_table(a: &EvalArgs, json: &EvalJson, compared: &[TrackerReport]) {
    let (seqs, mean) = (&json.sequences, &json.mean);
    println!(
        "{} ({} preset, {} variant), {} protocol",
        a.name, a.tracker.preset, a.tracker.variant, json.protocol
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
