//! `amcf demo`: track a synthetic sequence and write an annotated GIF, its boxes and plots.

use std::path::PathBuf;

use amcf_eval::dataset::OwnedFrame;
use amcf_eval::evaluate::{score_result, Suite, TrackerReport};
use amcf_eval::frames::SourceFrame;
use amcf_eval::metrics::{aggregate, BBox, Protocol};
use amcf_eval::render::{draw_overlay, GifOptions, GifWriter, Overlay};
use amcf_eval::results::write_results;
use amcf_eval::runner::Session;
use amcf_eval::synthetic::SyntheticSequence;
use clap::Args;

use super::figures::draw_plots;
use super::{CliResult, TrackerOpts};

/// `amcf demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "amcf-demo")]
    out: PathBuf,
    /// Seed of the synthetic sequence.
    #[arg(long, default_value_t = 7)]
    seed: u64,
    #[command(flatten)]
    tracker: TrackerOpts,
    /// Print only the scores.
    #[arg(long, short)]
    quiet: bool,
}

pub fn demo(a: DemoArgs) -> CliResult {
    let seq = SyntheticSequence::demo(a.seed);
    std::fs::create_dir_all(&a.out)
        .map_err(|e| format!("cannot create {}: {e}", a.out.display()))?;
    let gt: Vec<BBox> = seq
        .ground_truth
        .iter()
        .map(|g| BBox::new(g[0], g[1], g[2], g[3]))
        .collect();
    // The synthetic frames go through the same runner as a folder's, so the timing and the
    // rows are those of `amcf track`.
    let mut session = Session::new("synthetic", &a.tracker.params()?, gt[0])?;
    for (i, f) in seq.frames.iter().enumerate() {
        let frame = OwnedFrame::new(f.width, f.height, amcf::PixelFormat::Rgb8, f.data.clone())
            .ok_or("the synthetic frame has an inconsistent size")?;
        session.track(&SourceFrame {
            number: i + 1,
            frame,
        })?;
    }
    let run = session.finish();
    let (boxes, confidence, states) = (&run.boxes, &run.confidence, &run.state);
    let suite = Suite {
        root: a.out.clone(),
        entries: vec![amcf_eval::evaluate::Entry {
            name: "synthetic".into(),
            annotation: gt.clone(),
            sequence: None,
        }],
        length_rule: amcf_eval::dataset::LengthRule::AnnotationRows,
        benchmark: None,
        layout: None,
    };
    let rep = score_result(&suite, &suite.entries[0], boxes, None, Protocol::OtbMatlab)?;
    let report = TrackerReport {
        name: "AMCF".into(),
        overall: aggregate(&[rep.score], Protocol::OtbMatlab)?,
        sequences: vec![rep],
    };
    let gif = a.out.join("demo.gif");
    let first = &seq.frames[0];
    let opts = GifOptions {
        downscale: 1,
        ..GifOptions::default()
    };
    let mut writer = GifWriter::create(&gif, first.width, first.height, opts)?;
    for (i, f) in seq.frames.iter().enumerate() {
        let mut img = f.clone();
        let g = gt[i];
        let b = boxes[i];
        draw_overlay(
            &mut img,
            &Overlay {
                frame: i + 1,
                truth: Some([g.x, g.y, g.w, g.h]),
                track: Some([b.x, b.y, b.w, b.h]),
                confidence: Some(confidence[i]),
                state: Some(states[i]),
            },
        );
        writer.push(&img)?;
    }
    writer.finish()?;
    write_results(&a.out.join("demo.txt"), boxes, Some(confidence))?;
    draw_plots(&a.out, "the synthetic demo sequence", &[&report], "AMCF")?;
    let fps = run.fps();
    println!(
        "synthetic sequence: {} frames {}x{}, P@20 {:.3}, AUC {:.3}, {:.0} FPS",
        boxes.len(),
        first.width,
        first.height,
        report.overall.precision_20,
        report.overall.auc,
        fps
    );
    if !a.quiet {
        println!(
            "wrote {} (green: ground truth, red: AMCF), plots and demo.txt in {}",
            gif.display(),
            a.out.display()
        );
    }
    Ok(())
}
