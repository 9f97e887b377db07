//! Throughput of [`amcf::MultiTracker`]: targets × frames per second for 1, 2, 4, 8 and 16
//! targets on 1 and 2 threads, on one shared sequence decoded into memory beforehand (so only
//! tracking is timed).
//!
//! ```sh
//! cargo run --release -p amcf-eval --example multi_throughput -- [--shared DIR] \
//!     [--sequence UAV123_10fps/sequences/boat1] [--frames 100] [--rounds 3] [--preset uav123]
//! ```
//! Target k starts from the first ground-truth box moved by a fixed offset (inside the frame),
//! so every target is a real patch of the video of the target's size. Each configuration runs
//! `--rounds` times and the fastest round is kept. The cost of a target-frame with N targets is
//! compared with that of the same N targets tracked one at a time (targets differ in cost).

use std::path::PathBuf;
use std::time::Instant;

use amcf::{BBox, MultiTracker, Params, Preset};
use amcf_eval::dataset::{OwnedFrame, Sequence};
use amcf_eval::runner::from_otb;

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

/// Target `k`'s first box: the ground truth moved on a 4×4 grid of offsets, kept in the frame.
fn target_box(first: BBox, k: usize, w: usize, h: usize) -> BBox {
    let (dx, dy) = ((k % 4) as f64 * 0.2, (k / 4) as f64 * 0.2);
    let x = (first.x + dx * w as f64) % (w as f64 - first.width - 1.0).max(1.0);
    let y = (first.y + dy * h as f64) % (h as f64 - first.height - 1.0).max(1.0);
    BBox::new(x.max(0.0), y.max(0.0), first.width, first.height)
}

/// Seconds to track the targets `ks` over `frames` on `threads` threads (fastest of `rounds`).
fn time(
    frames: &[OwnedFrame],
    first: BBox,
    params: &Params,
    ks: std::ops::Range<usize>,
    threads: usize,
    rounds: usize,
) -> f64 {
    let (w, h) = (frames[0].width(), frames[0].height());
    let mut best = f64::INFINITY;
    let mut out = Vec::with_capacity(ks.len());
    for _ in 0..rounds {
        let mut multi = MultiTracker::new(params.clone())
            .and_then(|m| m.with_threads(threads))
            .expect("multi-tracker");
        for k in ks.clone() {
            multi
                .add(&frames[0].as_frame(), target_box(first, k, w, h))
                .expect("target");
        }
        let start = Instant::now();
        for f in &frames[1..] {
            multi.update_into(&f.as_frame(), &mut out).expect("update");
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let shared = arg(&args, "--shared")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("AMCF_SHARED").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("../shared"));
    let sequence = arg(&args, "--sequence").unwrap_or("UAV123_10fps/sequences/boat1".into());
    let frames_wanted: usize = arg(&args, "--frames").map_or(100, |v| v.parse().expect("--frames"));
    let rounds: usize = arg(&args, "--rounds").map_or(3, |v| v.parse().expect("--rounds"));
    let preset: Preset = arg(&args, "--preset")
        .unwrap_or("uav123".into())
        .parse()
        .expect("--preset");
    let params = Params::preset(preset);
    let seq = Sequence::open(&shared.join("benchmarks").join(&sequence)).expect("sequence");
    let n = seq.len().min(frames_wanted + 1);
    let frames: Vec<OwnedFrame> = (0..n).map(|i| seq.load_frame(i).expect("frame")).collect();
    let first = from_otb(seq.groundtruth.as_ref().expect("groundtruth")[0]);
    let updates = (n - 1) as f64;
    println!(
        "{sequence}: {} tracked frames of {}x{}, target {}x{}, preset {}, fastest of {rounds} rounds",
        n - 1,
        frames[0].width(),
        frames[0].height(),
        first.width,
        first.height,
        preset
    );
    // Each target alone: the targets differ (another patch of the video, another size of
    // search area after the scale changes), so N targets are compared with the same N alone.
    let alone: Vec<f64> = (0..16)
        .map(|k| time(&frames, first, &params, k..k + 1, 1, rounds))
        .collect();
    println!("| targets | 1 thread (target-frames/s) | 2 threads (target-frames/s) | 2 threads / 1 | ms per target-frame, 1 thread | the same targets alone | vs alone |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for targets in [1, 2, 4, 8, 16] {
        let t1 = time(&frames, first, &params, 0..targets, 1, rounds);
        let t2 = time(&frames, first, &params, 0..targets, 2, rounds);
        let work = targets as f64 * updates;
        let ms = 1e3 * t1 / work;
        let alone_ms = 1e3 * alone[..targets].iter().sum::<f64>() / work;
        println!(
            "| {targets} | {:.0} | {:.0} | {:.2}× | {ms:.2} | {alone_ms:.2} | {:+.1}% |",
            work / t1,
            work / t2,
            t1 / t2,
            100.0 * (ms / alone_ms - 1.0)
        );
    }
}
