//! The plots of `eval`, `score` and `demo`: OPE, long-term, and the same per attribute.

use std::path::Path;

use amcf_eval::evaluate::{AttributeRows, TrackerReport};
use amcf_eval::longterm::{LongTermReport, LongTermScore, LongTermSubset};
use amcf_eval::metrics::BenchmarkScore;
use amcf_eval::plots::{
    f_score_plot_with, precision_plot_with, precision_recall_plot_with, success_plot_with,
    timeline_plot, Curve, PlotOptions, XyCurve,
};

use super::{create_dir, CliResult};

/// Precision and success plots of `scores` (name, aggregate) as `precision{suffix}` and
/// `success{suffix}` in `dir`, with `what` after "plots of OPE" in the titles.
pub(super) fn ope_plot_pair(
    dir: &Path,
    suffix: &str,
    what: &str,
    scores: &[(&str, &BenchmarkScore)],
    opts: &PlotOptions,
) -> CliResult {
    let precision: Vec<Curve> = scores
        .iter()
        .map(|(name, s)| Curve {
            name: name.to_string(),
            values: s.precision_curve.to_vec(),
            score: s.precision_20,
        })
        .collect();
    let success: Vec<Curve> = scores
        .iter()
        .map(|(name, s)| Curve {
            name: name.to_string(),
            values: s.success_curve.to_vec(),
            score: s.auc,
        })
        .collect();
    precision_plot_with(
        &precision,
        &format!("Precision plots of OPE {what}"),
        &dir.join(format!("precision{suffix}.png")),
        opts,
    )?;
    success_plot_with(
        &success,
        &format!("Success plots of OPE {what}"),
        &dir.join(format!("success{suffix}.png")),
        opts,
    )?;
    Ok(())
}

fn highlight(ours: &str) -> PlotOptions {
    PlotOptions {
        highlight: vec![ours.to_string()],
        ..PlotOptions::default()
    }
}

pub(super) fn draw_plots(
    dir: &Path,
    title: &str,
    reports: &[&TrackerReport],
    ours: &str,
) -> CliResult {
    create_dir(dir)?;
    let scores: Vec<(&str, &BenchmarkScore)> = reports
        .iter()
        .map(|r| (r.name.as_str(), &r.overall))
        .collect();
    ope_plot_pair(dir, "", &format!("on {title}"), &scores, &highlight(ours))?;
    if let Some(r) = reports.first() {
        for s in &r.sequences {
            timeline_plot(
                &format!("{} on {}", r.name, s.name),
                &s.errors.centre_error,
                &s.errors.iou,
                &dir.join(format!("timeline_{}.png", s.name)),
            )?;
        }
    }
    Ok(())
}

/// One precision and one success plot per attribute with at least one sequence
/// (`precision_FM.png`, `success_FM.png`, ...), as the UAV123 toolkit draws them.
pub(super) fn draw_ope_attribute_plots(
    dir: &Path,
    title: &str,
    rows: &AttributeRows<BenchmarkScore>,
    ours: &str,
) -> CliResult {
    create_dir(dir)?;
    for (subset, scores) in &rows.rows {
        let present: Vec<(&str, &BenchmarkScore)> = rows
            .trackers
            .iter()
            .zip(scores)
            .filter_map(|(name, s)| s.as_ref().map(|s| (name.as_str(), s)))
            .collect();
        if present.is_empty() {
            continue;
        }
        let what = format!("- {} ({}) on {title}", subset.name, subset.sequences.len());
        ope_plot_pair(
            dir,
            &format!("_{}", subset.code),
            &what,
            &present,
            &highlight(ours),
        )?;
    }
    Ok(())
}

/// The precision-recall curve (recall, precision) and the F curve against the normalised
/// threshold (1 for +∞, 0 for −∞) of a long-term score, each with its maximum of F marked.
fn long_term_curves(name: &str, s: &LongTermScore) -> (XyCurve, XyCurve) {
    let last = s.thresholds.len().saturating_sub(1).max(1) as f64;
    let x = |i: usize| 1.0 - i as f64 / last;
    let pr = XyCurve {
        name: name.to_string(),
        points: s
            .recall
            .iter()
            .copied()
            .zip(s.precision.iter().copied())
            .collect(),
        score: s.f_max(),
        marker: Some((s.recall_at_best(), s.precision_at_best())),
    };
    let f = XyCurve {
        name: name.to_string(),
        points: s.f.iter().enumerate().map(|(i, &v)| (x(i), v)).collect(),
        score: s.f_max(),
        marker: Some((x(s.best), s.f_max())),
    };
    (pr, f)
}

fn long_term_plot_pair(
    dir: &Path,
    suffix: &str,
    what: &str,
    scores: &[(&str, &LongTermScore)],
    opts: &PlotOptions,
) -> CliResult {
    let (pr, f): (Vec<XyCurve>, Vec<XyCurve>) = scores
        .iter()
        .map(|(name, s)| long_term_curves(name, s))
        .unzip();
    precision_recall_plot_with(
        &pr,
        &format!("Tracking precision-recall {what}"),
        &dir.join(format!("precision_recall{suffix}.png")),
        opts,
    )?;
    f_score_plot_with(
        &f,
        &format!("Tracking F-score {what}"),
        &dir.join(format!("f_score{suffix}.png")),
        opts,
    )?;
    Ok(())
}

/// `precision_recall.png` and `f_score.png`, and the same per attribute with at least one
/// sequence (`precision_recall_FM.png`, ...).
pub(super) fn draw_long_term_plots(
    dir: &Path,
    title: &str,
    reports: &[&LongTermReport],
    attributes: Option<&AttributeRows<LongTermSubset>>,
    ours: &str,
) -> CliResult {
    create_dir(dir)?;
    let opts = highlight(ours);
    let scores: Vec<(&str, &LongTermScore)> = reports
        .iter()
        .map(|r| (r.name.as_str(), &r.overall))
        .collect();
    long_term_plot_pair(dir, "", &format!("on {title}"), &scores, &opts)?;
    for (subset, scores) in attributes.map(|a| a.rows.as_slice()).unwrap_or_default() {
        let present: Vec<(&str, &LongTermScore)> = attributes
            .map(|a| a.trackers.as_slice())
            .unwrap_or_default()
            .iter()
            .zip(scores)
            .filter_map(|(name, s)| s.as_ref().map(|s| (name.as_str(), &s.score)))
            .collect();
        if present.is_empty() {
            continue;
        }
        let what = format!("- {} ({}) on {title}", subset.name, subset.sequences.len());
        long_term_plot_pair(dir, &format!("_{}", subset.code), &what, &present, &opts)?;
    }
    Ok(())
}

pub(super) fn dataset_title(p: &Path) -> String {
    p.canonicalize()
        .ok()
        .and_then(|c| c.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| p.display().to_string())
}
