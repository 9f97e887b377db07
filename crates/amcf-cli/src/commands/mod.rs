//! The sub-commands. Each parses its arguments, calls the libraries and prints.
//!
//! One file per sub-command; `tables` prints the tables and `figures` draws the plots that
//! `eval` and `score` share. This file holds the options and helpers all of them use.

mod demo;
mod eval;
mod figures;
mod score;
mod serve;
mod tables;
mod targets;
mod track;

use std::error::Error;
use std::path::Path;

use amcf::{Params, Preset, Variant};
use amcf_eval::evaluate::{parse_scoring, Scoring};
use amcf_eval::metrics::BBox;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

pub use demo::{demo, DemoArgs};
pub use eval::{eval, EvalArgs};
pub use score::{score, ScoreArgs};
pub use serve::{serve, ServeArgs};
pub use track::{track, TrackArgs};

type CliResult<T = ()> = Result<T, Box<dyn Error>>;

/// Options shared by the commands that run the tracker.
#[derive(Args, Debug, Clone)]
pub struct TrackerOpts {
    /// Parameter preset: uavdt or uav123, the reference code's two (uavdt is its shipped
    /// default), or robust (AMCF with re-detection, motion prediction and a larger search area).
    #[arg(long, default_value = "uavdt", value_parser = parse_preset)]
    preset: Preset,
    /// Module combination of the paper's Table I.
    #[arg(long, default_value = "full", value_parser = parse_variant)]
    variant: Variant,
    /// Report each box with the size estimated in its own frame (the reference lags one frame).
    #[arg(long)]
    no_size_lag: bool,
    /// Confidence-gated memory: a frame's view enters the memory only if the frame's confidence
    /// is at least CONF (0 = the reference's behaviour; see docs/reliability.md).
    #[arg(long, value_name = "CONF")]
    gate_memory: Option<f32>,
    /// Frames whose confidence is below CONF do not update the models (0 = always update).
    #[arg(long, value_name = "CONF")]
    gate_update: Option<f32>,
    /// Sets one tracker parameter by its name in `amcf::Params` (e.g. `--set redetect=false`),
    /// after the preset and the other options; repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_setting)]
    set: Vec<(String, String)>,
}

impl TrackerOpts {
    fn params(&self) -> Result<Params, amcf::Error> {
        let mut p = Params::preset(self.preset).with_variant(self.variant);
        if self.no_size_lag {
            p.report_updated_size = true;
        }
        if let Some(c) = self.gate_memory {
            p.memory_min_confidence = c;
        }
        if let Some(c) = self.gate_update {
            p.update_min_confidence = c;
        }
        for (name, value) in &self.set {
            p.set(name, value)?;
        }
        Ok(p)
    }
}

fn parse_setting(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.to_string())),
        _ => Err(format!("expected NAME=VALUE, got `{s}`")),
    }
}

fn parse_preset(s: &str) -> Result<Preset, String> {
    s.parse().map_err(|e: amcf::Error| e.to_string())
}

fn parse_variant(s: &str) -> Result<Variant, String> {
    s.parse().map_err(|e: amcf::Error| e.to_string())
}

fn parse_scoring_arg(s: &str) -> Result<Scoring, String> {
    parse_scoring(s).ok_or_else(|| {
        format!("unknown protocol `{s}` (expected otb-matlab, got10k, lasot or vot-lt)")
    })
}

fn parse_box(s: &str) -> Result<BBox, String> {
    let v: Vec<f64> = s
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("`{t}` is not a number"))
        })
        .collect::<Result<_, _>>()?;
    if v.len() != 4 {
        return Err(format!("expected X,Y,W,H (4 numbers), got {}", v.len()));
    }
    Ok(BBox::new(v[0], v[1], v[2], v[3]))
}

fn create_dir(dir: &Path) -> CliResult {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(())
}

fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> CliResult {
    write_text(path, &(serde_json::to_string_pretty(value)? + "\n"))
}

/// Writes `text` to `path`, creating its folder.
fn write_text(path: &Path, text: &str) -> CliResult {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(())
}

/// A progress bar over `total` frames, or a frame counter when the total is unknown.
fn progress(total: Option<u64>, hidden: bool) -> ProgressBar {
    if hidden {
        return ProgressBar::hidden();
    }
    let Some(total) = total else {
        let bar = ProgressBar::new_spinner();
        if let Ok(style) = ProgressStyle::with_template("{spinner} {pos} frames  {per_sec}") {
            bar.set_style(style);
        }
        return bar;
    };
    let bar = ProgressBar::new(total);
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames  {per_sec}  eta {eta}")
    {
        bar.set_style(style);
    }
    bar
}
