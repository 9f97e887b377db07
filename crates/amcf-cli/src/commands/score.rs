//! `amcf score`: score result folders against annotations without tracking.

use std::path::PathBuf;

use amcf_eval::attributes::AttributeTable;
use amcf_eval::evaluate::{
    attribute_scores, protocol_name, report_sequences, score_results_dir, tracker_dirs,
    AttributeRows, ScoreJson, Scoring, Suite, TrackerJson, TrackerReport,
};
use amcf_eval::longterm::{
    long_term_attribute_scores, long_term_results_dir, LongTermReport, LongTermScoreJson,
    LongTermTrackerJson, DEFAULT_RESOLUTION,
};
use amcf_eval::metrics::{BenchmarkScore, Protocol};
use amcf_eval::plots::PlotOptions;
use clap::Args;

use super::figures::{
    dataset_title, draw_long_term_plots, draw_ope_attribute_plots, ope_plot_pair,
};
use super::tables::{
    attribute_table, long_term_cells, note_constant_confidence, print_long_term_attributes,
    print_long_term_summary, print_ope_attributes, LONG_TERM_MEAN_NOTE,
};
use super::{create_dir, parse_scoring_arg, write_json, CliResult};

/// `amcf score`.
#[derive(Args, Debug)]
pub struct ScoreArgs {
    /// Annotations: a benchmark root, an anno/ folder, a folder of sequence folders, or a
    /// benchmark as shipped (UAV123, UAV20L, UAVDT, GOT-10k, LaSOT, VOT, TrackingNet).
    dataset: PathBuf,
    /// Result folders: one tracker's `<seq>.txt` files, or a folder of such tracker folders.
    #[arg(required = true)]
    results: Vec<PathBuf>,
    /// Scoring rules: otb-matlab, got10k, lasot (OPE precision and success) or vot-lt
    /// (long-term tracking precision, recall and F-score from each frame's confidence).
    /// Default: the benchmark toolkit's (got10k for GOT-10k, lasot for LaSOT), else otb-matlab.
    #[arg(long, value_parser = parse_scoring_arg)]
    protocol: Option<Scoring>,
    /// Score only these sequences (comma-separated names).
    #[arg(long, value_delimiter = ',')]
    sequences: Vec<String>,
    /// Also score each UAV123 attribute subset (`anno/att/<seq>.txt`); DIR gives the folder of
    /// attribute files (default: the benchmark's anno/att, or one beside the dataset). Put it
    /// after the result folders.
    #[arg(long, value_name = "DIR", num_args = 0..=1)]
    attributes: Option<Option<PathBuf>>,
    /// Write the report as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Draw the plots of the protocol (PNG and SVG) into this folder, per attribute too with
    /// --attributes.
    #[arg(long)]
    plots: Option<PathBuf>,
    /// No notes on standard error (about result folders skipped or incomplete); `score` has
    /// no progress bar.
    #[arg(long, short)]
    quiet: bool,
}

pub fn score(a: ScoreArgs) -> CliResult {
    let mut suite = Suite::open(&a.dataset)?;
    if !a.sequences.is_empty() {
        if let Some(missing) = a
            .sequences
            .iter()
            .find(|n| !suite.entries.iter().any(|e| &e.name == *n))
        {
            return Err(format!(
                "sequence `{missing}` is not annotated in {}",
                a.dataset.display()
            )
            .into());
        }
        suite.entries.retain(|e| a.sequences.contains(&e.name));
    }
    let mut trackers = Vec::new();
    for dir in &a.results {
        for (name, tdir) in tracker_dirs(dir)? {
            let have: Vec<String> = suite
                .entries
                .iter()
                .filter(|e| tdir.join(format!("{}.txt", e.name)).is_file())
                .map(|e| e.name.clone())
                .collect();
            if have.is_empty() {
                if !a.quiet {
                    eprintln!(
                        "note: {} has no result for any annotated sequence; skipped",
                        tdir.display()
                    );
                }
                continue;
            }
            if have.len() < suite.entries.len() && !a.quiet {
                eprintln!(
                    "note: {name}: results for {} of {} annotated sequences; scoring those",
                    have.len(),
                    suite.entries.len()
                );
            }
            trackers.push((name, tdir, have));
        }
    }
    if trackers.is_empty() {
        return Err("no result folder matched the annotations".into());
    }
    let names = report_sequences(
        trackers
            .iter()
            .flat_map(|(_, _, have)| have.iter().map(String::as_str)),
    );
    let table = attribute_table(a.attributes.as_ref(), &a.dataset, &names)?;
    match a.protocol.unwrap_or_else(|| suite.default_scoring()) {
        Scoring::Ope(protocol) => score_ope(&a, &suite, &trackers, protocol, table),
        Scoring::LongTerm => score_long_term(&a, &suite, &trackers, table),
    }
}

/// A tracker folder of `score` with the sequences it has results for.
type TrackerDir = (String, PathBuf, Vec<String>);

fn score_ope(
    a: &ScoreArgs,
    suite: &Suite,
    trackers: &[TrackerDir],
    protocol: Protocol,
    table: Option<AttributeTable>,
) -> CliResult {
    let mut reports = Vec::new();
    for (name, tdir, have) in trackers {
        reports.push(score_results_dir(suite, name, tdir, Some(have), protocol)?);
    }
    println!("{} protocol", protocol_name(protocol));
    println!(
        "{:<24} {:>6} {:>7} {:>7} {:>7}",
        "tracker", "seqs", "P@20", "AUC", "S@0.5"
    );
    for r in &reports {
        println!(
            "{:<24} {:>6} {:>7.4} {:>7.4} {:>7.4}",
            r.name,
            r.sequences.len(),
            r.overall.precision_20,
            r.overall.auc,
            r.overall.success_50
        );
    }
    let all: Vec<&TrackerReport> = reports.iter().collect();
    let attributes = match table {
        Some(t) => Some(attribute_scores(t, &all, protocol)?),
        None => None,
    };
    if let Some(rows) = &attributes {
        println!();
        print_ope_attributes(rows, 4);
    }
    if let Some(path) = &a.json {
        let j = ScoreJson {
            protocol: protocol_name(protocol).to_string(),
            trackers: reports.iter().map(TrackerJson::from).collect(),
            attributes: attributes.as_ref().map(AttributeRows::ope_json),
        };
        write_json(path, &j)?;
    }
    if let Some(dir) = &a.plots {
        let title = dataset_title(&a.dataset);
        create_dir(dir)?;
        let scores: Vec<(&str, &BenchmarkScore)> = reports
            .iter()
            .map(|r| (r.name.as_str(), &r.overall))
            .collect();
        ope_plot_pair(
            dir,
            "",
            &format!("on {title}"),
            &scores,
            &PlotOptions::default(),
        )?;
        if let Some(rows) = &attributes {
            draw_ope_attribute_plots(dir, &title, rows, "AMCF")?;
        }
    }
    Ok(())
}

fn score_long_term(
    a: &ScoreArgs,
    suite: &Suite,
    trackers: &[TrackerDir],
    table: Option<AttributeTable>,
) -> CliResult {
    let mut reports = Vec::new();
    for (name, tdir, have) in trackers {
        reports.push(long_term_results_dir(
            suite,
            name,
            tdir,
            Some(have),
            DEFAULT_RESOLUTION,
        )?);
    }
    note_constant_confidence(&reports);
    println!(
        "vot-lt protocol: tracking precision Pr, recall Re and F-score at the threshold of \
         maximum F ({DEFAULT_RESOLUTION} confidence thresholds)"
    );
    for r in &reports {
        println!();
        println!("{}", r.name);
        println!(
            "{:<24} {:>6} {:>7} {:>7} {:>7} {:>7}",
            "sequence", "frames", "Pr", "Re", "F", "thresh"
        );
        for s in &r.sequences {
            println!(
                "{:<24} {:>6} {}",
                s.name,
                s.frames,
                long_term_cells(&s.score, 4)
            );
        }
        let frames: usize = r.sequences.iter().map(|s| s.frames).sum();
        println!(
            "{:<24} {:>6} {}",
            "mean",
            frames,
            long_term_cells(&r.overall, 4)
        );
    }
    println!("{LONG_TERM_MEAN_NOTE}");
    println!();
    print_long_term_summary(reports.iter(), 4);
    let all: Vec<&LongTermReport> = reports.iter().collect();
    let attributes = match table {
        Some(t) => Some(long_term_attribute_scores(t, &all)?),
        None => None,
    };
    if let Some(rows) = &attributes {
        println!();
        print_long_term_attributes(rows, 4);
    }
    if let Some(path) = &a.json {
        let j = LongTermScoreJson {
            protocol: Scoring::LongTerm.name().to_string(),
            resolution: DEFAULT_RESOLUTION,
            trackers: reports.iter().map(LongTermTrackerJson::from).collect(),
            attributes: attributes.as_ref().map(AttributeRows::long_term_json),
        };
        write_json(path, &j)?;
    }
    if let Some(dir) = &a.plots {
        let title = dataset_title(&a.dataset);
        draw_long_term_plots(dir, &title, &all, attributes.as_ref(), "AMCF")?;
    }
    Ok(())
}
