//! Soak run: one tracker over a long procedural sequence, with the process's resident memory
//! (VmRSS from /proc/self/status) sampled along the way.
//!
//! ```text
//! cargo run --release -p amcf --example soak -- [FRAMES] [WIDTH] [HEIGHT]
//! ```
//!
//! Defaults: 100000 frames of 160x120. The scene is a textured background under a slowly
//! panning camera; the target, a patterned 24x20 block, moves on a Lissajous path (period 997
//! frames) and is re-drawn every frame into one reused buffer, so the only memory that could
//! grow is the tracker's. Prints one line per sample point and a summary: errors, frames with a
//! centre error over 20 px, frames with confidence under 0.3, RSS growth from frame 1000 to the
//! end, and the tracking speed. Exits non-zero on any `Err` or on RSS growth over 1 MiB after
//! warm-up.

use std::time::Instant;

use amcf::{BBox, Frame, Params, Tracker};

/// Resident set size and its peak, in KiB, from /proc/self/status (`None` off Linux).
fn rss_kib() -> Option<(u64, u64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        line.split_whitespace().nth(1)?.parse().ok()
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}

/// SplitMix64: the texture's random numbers.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A background texture twice the frame size (wrapped), blocky value noise in colour.
struct Scene {
    tex: Vec<[u8; 3]>,
    tw: usize,
    th: usize,
    w: usize,
    h: usize,
    target: Vec<[u8; 3]>,
}

const TW: usize = 24;
const TH: usize = 20;

impl Scene {
    fn new(w: usize, h: usize) -> Self {
        let (tw, th) = (2 * w, 2 * h);
        let tex = (0..tw * th)
            .map(|i| {
                let (x, y) = (i % tw, i / tw);
                let coarse = mix(((x / 8) + 1000 * (y / 8)) as u64);
                let fine = mix(i as u64 ^ 0xABCD);
                let base = 60 + (coarse % 80) as u8;
                let n = (fine % 24) as u8;
                [base + n, base / 2 + 30 + n, 90 - base / 3 + n]
            })
            .collect();
        let target = (0..TW * TH)
            .map(|i| {
                let (x, y) = (i % TW, i / TW);
                if x < 2 || y < 2 || x >= TW - 2 || y >= TH - 2 {
                    [20, 40, 230]
                } else if (x / 3 + y / 3) % 2 == 0 {
                    [240, 40, 200]
                } else {
                    [250, 230, 30]
                }
            })
            .collect();
        Scene {
            tex,
            tw,
            th,
            w,
            h,
            target,
        }
    }

    /// The target's top-left corner (0-based) in frame `t`.
    fn target_at(&self, t: usize) -> (f64, f64) {
        let a = t as f64 * std::f64::consts::TAU / 997.0;
        let mx = (self.w - TW) as f64 / 2.0 - 4.0;
        let my = (self.h - TH) as f64 / 2.0 - 4.0;
        (
            ((self.w - TW) as f64 / 2.0 + mx * (2.0 * a).sin()).round(),
            ((self.h - TH) as f64 / 2.0 + my * (3.0 * a).sin()).round(),
        )
    }

    /// Renders frame `t` into `out` (RGB, tightly packed).
    fn render(&self, t: usize, out: &mut [u8]) {
        let (ox, oy) = ((t / 3) % self.tw, (t / 5) % self.th);
        let (tx, ty) = self.target_at(t);
        let (tx, ty) = (tx as usize, ty as usize);
        for y in 0..self.h {
            for x in 0..self.w {
                let inside = (tx..tx + TW).contains(&x) && (ty..ty + TH).contains(&y);
                let px = if inside {
                    self.target[(y - ty) * TW + (x - tx)]
                } else {
                    self.tex[((y + oy) % self.th) * self.tw + (x + ox) % self.tw]
                };
                out[3 * (y * self.w + x)..][..3].copy_from_slice(&px);
            }
        }
    }
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("FRAMES WIDTH HEIGHT as integers"))
        .collect();
    let frames = args.first().copied().unwrap_or(100_000);
    let w = args.get(1).copied().unwrap_or(160);
    let h = args.get(2).copied().unwrap_or(120);
    assert!(
        w >= 2 * TW && h >= 2 * TH,
        "the frame must be at least 48x40"
    );
    let scene = Scene::new(w, h);
    let mut buf = vec![0u8; w * h * 3];
    let mut tracker = Tracker::new(Params::default()).expect("default parameters");
    scene.render(0, &mut buf);
    let (x0, y0) = scene.target_at(0);
    tracker
        .init(
            &Frame::rgb(&buf, w, h).expect("frame"),
            BBox::new(x0, y0, TW as f64, TH as f64),
        )
        .expect("init");
    let samples = [1_000, 2_000, 5_000, 10_000, 25_000, 50_000, 75_000, 100_000];
    let (mut errors, mut off, mut low) = (0usize, 0usize, 0usize);
    let mut rss_warm = None;
    let start = Instant::now();
    let mut tracking = std::time::Duration::ZERO;
    println!("frame,rss_kib,peak_rss_kib,errors,off_target,low_confidence,elapsed_s");
    for t in 1..frames {
        scene.render(t, &mut buf);
        let frame = Frame::rgb(&buf, w, h).expect("frame");
        let t0 = Instant::now();
        let r = tracker.update(&frame);
        tracking += t0.elapsed();
        match r {
            Ok(track) => {
                let (gx, gy) = scene.target_at(t);
                let (cx, cy) = track.bbox.centre();
                let d = (cx - gx - TW as f64 / 2.0).hypot(cy - gy - TH as f64 / 2.0);
                off += usize::from(d > 20.0);
                low += usize::from(track.confidence < 0.3);
            }
            Err(e) => {
                errors += 1;
                eprintln!("frame {t}: {e}");
            }
        }
        let n = t + 1;
        if samples.contains(&n) || n == frames {
            let (rss, hwm) = rss_kib().unwrap_or((0, 0));
            if n == 1_000 {
                rss_warm = Some(rss);
            }
            println!(
                "{n},{rss},{hwm},{errors},{off},{low},{:.1}",
                start.elapsed().as_secs_f64()
            );
        }
    }
    let (rss_end, hwm) = rss_kib().unwrap_or((0, 0));
    let growth = rss_warm.map(|r| rss_end as i64 - r as i64);
    println!(
        "summary: {frames} frames of {w}x{h}, {errors} errors, {off} frames off target (>20 px), \
         {low} with confidence < 0.3, RSS {} KiB at frame 1000 -> {rss_end} KiB at the end \
         (growth {} KiB, peak {hwm} KiB), {:.0} FPS tracking, {:.1} s in all",
        rss_warm.map_or("-".into(), |r| r.to_string()),
        growth.map_or("-".into(), |g| g.to_string()),
        (frames - 1) as f64 / tracking.as_secs_f64(),
        start.elapsed().as_secs_f64()
    );
    if errors > 0 || growth.is_some_and(|g| g > 1024) {
        std::process::exit(1);
    }
}
