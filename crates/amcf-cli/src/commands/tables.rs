//! The tables that `eval` and `score` print: long-term scores and the per-attribute rows.

use std::path::{Path, PathBuf};

use amcf_eval::attributes::{
    find_attribute_dir, AttributeTable, ATTRIBUTE_DIR, TOOLKIT_MIN_SEQUENCES,
};
use amcf_eval::evaluate::AttributeRows;
use amcf_eval::longterm::{LongTermReport, LongTermScore, LongTermSubset, CONFIDENCE_SUFFIX};
use amcf_eval::metrics::{BenchmarkScore, EvalError};

use super::CliResult;

/// What the `mean` row of a long-term table is.
pub(super) const LONG_TERM_MEAN_NOTE: &str =
    "mean: the maximum F of the sequence-averaged precision and \
     recall curves and Pr, Re there (VOT-LT), not the mean of the rows above";

/// `Pr Re F threshold` of a long-term score, each 7 wide.
pub(super) fn long_term_cells(s: &LongTermScore, decimals: usize) -> String {
    format!(
        "{:>7.d$} {:>7.d$} {:>7.d$} {:>7}",
        s.precision_at_best(),
        s.recall_at_best(),
        s.f_max(),
        threshold_text(s.threshold(), decimals),
        d = decimals
    )
}

fn threshold_text(t: f64, decimals: usize) -> String {
    if t == f64::INFINITY {
        "inf".into()
    } else if t == f64::NEG_INFINITY {
        "-inf".into()
    } else {
        format!("{t:.decimals$}")
    }
}

/// One note per tracker scored with confidence 1 (results without confidences).
pub(super) fn note_constant_confidence(reports: &[LongTermReport]) {
    for r in reports {
        let constant = r.constant_confidence();
        if constant.is_empty() {
            continue;
        }
        let which = if constant.len() == r.sequences.len() {
            "its results have".to_string()
        } else {
            format!(
                "{} of its {} results have",
                constant.len(),
                r.sequences.len()
            )
        };
        eprintln!(
            "note: {}: {which} no confidence (no 5th column, no <seq>{CONFIDENCE_SUFFIX}): \
             scored with confidence 1 in every frame, i.e. always predicting",
            r.name
        );
    }
}

pub(super) fn print_long_term_summary<'a>(
    reports: impl Iterator<Item = &'a LongTermReport>,
    decimals: usize,
) {
    println!(
        "{:<24} {:>6} {:>7} {:>7} {:>7} {:>7}",
        "tracker", "seqs", "Pr", "Re", "F", "thresh"
    );
    for r in reports {
        println!(
            "{:<24} {:>6} {}",
            r.name,
            r.sequences.len(),
            long_term_cells(&r.overall, decimals)
        );
    }
}

/// `Some(table)` with `--attributes`: the folder given, else the benchmark's `anno/att` (or
/// one beside the dataset). Sequences without a file get one note.
pub(super) fn attribute_table(
    arg: Option<&Option<PathBuf>>,
    dataset: &Path,
    names: &[String],
) -> CliResult<Option<AttributeTable>> {
    let Some(dir) = arg else { return Ok(None) };
    let dir = match dir {
        Some(d) => d.clone(),
        None => find_attribute_dir(dataset).ok_or_else(|| EvalError::MissingFolder {
            path: dataset.join(ATTRIBUTE_DIR),
            what: "no UAV123 attribute folder (anno/att) in or beside the dataset: give it \
                   with --attributes DIR",
        })?,
    };
    let table = AttributeTable::read(&dir, names)?;
    if !table.without_file.is_empty() {
        eprintln!(
            "note: {} of {} sequences have no attribute file in {} and are in no attribute \
             subset: {}",
            table.without_file.len(),
            names.len(),
            dir.display(),
            table.without_file.join(", ")
        );
    }
    Ok(Some(table))
}

/// Width of a tracker's column group in a per-attribute table: its columns, or its name when
/// longer.
fn group_width(name: &str, columns: usize) -> usize {
    (8 * columns - 1).max(name.chars().count())
}

/// The header of a per-attribute table: the tracker names over their column groups.
fn attribute_header<S>(rows: &AttributeRows<S>, columns: &[&str]) {
    println!(
        "per attribute ({}; * = fewer than {TOOLKIT_MIN_SEQUENCES} sequences, not ranked by the \
         UAV123 toolkit)",
        rows.table.dir.display()
    );
    let mut names = format!("{:<4} {:<22} {:>5}", "", "", "");
    let mut heads = format!("{:<4} {:<22} {:>5}", "attr", "name", "seqs");
    for t in &rows.trackers {
        let group = group_width(t, columns.len());
        names += &format!("  {t:>group$}");
        let cells: Vec<String> = columns.iter().map(|c| format!("{c:>7}")).collect();
        heads += &format!("  {:>group$}", cells.join(" "));
    }
    println!("{}", names.trim_end());
    println!("{heads}");
}

/// One line per attribute: code, name, number of sequences (`*`: not ranked by the toolkit)
/// and each tracker's `cells`, or `-` where it has none of the subset's sequences.
fn print_attribute_rows<S>(
    rows: &AttributeRows<S>,
    columns: usize,
    cells: impl Fn(&S) -> Vec<f64>,
    decimals: usize,
) {
    for (subset, scores) in &rows.rows {
        let n = subset.sequences.len();
        let count = if subset.ranked_by_toolkit() {
            format!("{n}")
        } else {
            format!("{n}*")
        };
        let mut line = format!("{:<4} {:<22} {:>5}", subset.code, subset.name, count);
        for (name, s) in rows.trackers.iter().zip(scores) {
            let values: Vec<String> = match s {
                Some(s) => cells(s)
                    .into_iter()
                    .map(|v| format!("{v:>7.decimals$}"))
                    .collect(),
                None => vec![format!("{:>7}", "-"); columns],
            };
            let group = group_width(name, columns);
            line += &format!("  {:>group$}", values.join(" "));
        }
        println!("{line}");
    }
}

pub(super) fn print_ope_attributes(rows: &AttributeRows<BenchmarkScore>, decimals: usize) {
    attribute_header(rows, &["P@20", "AUC"]);
    print_attribute_rows(rows, 2, |s| vec![s.precision_20, s.auc], decimals);
}

pub(super) fn print_long_term_attributes(rows: &AttributeRows<LongTermSubset>, decimals: usize) {
    attribute_header(rows, &["Pr", "Re", "F"]);
    print_attribute_rows(
        rows,
        3,
        |s| {
            vec![
                s.score.precision_at_best(),
                s.score.recall_at_best(),
                s.score.f_max(),
            ]
        },
        decimals,
    );
}
