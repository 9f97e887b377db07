//! Steady-state tracking allocates nothing: a counting global allocator watches `update` on a
//! synthetic sequence after a few warm-up frames, and reports the memory one tracker holds.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicIsize, Ordering};
use std::sync::Mutex;

use amcf::{BBox, Frame, Params, Preset, Tracker};

/// Counts the allocations made by the thread that switched counting on, and the live bytes of
/// every thread.
struct Counting;

static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);

/// Held by each test for its whole run: the live-byte figures are only one tracker's when the
/// tests do not run side by side.
static SERIAL: Mutex<()> = Mutex::new(());

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    // Per thread, so that tests running in parallel do not count each other's allocations.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn note_allocation() {
    if COUNTING.with(Cell::get) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        LIVE_BYTES.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        LIVE_BYTES.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BYTES.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        LIVE_BYTES.fetch_add(
            new_size as isize - layout.size() as isize,
            Ordering::Relaxed,
        );
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made by this thread while `f` runs.
fn allocations_in<T>(f: impl FnOnce() -> T) -> (T, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    COUNTING.with(|c| c.set(true));
    let out = f();
    COUNTING.with(|c| c.set(false));
    (out, ALLOCATIONS.with(Cell::get) - before)
}

/// Frame `t` of a 320×240 RGB sequence: a textured background and a textured 48×40 target that
/// drifts right and down and slowly grows, so that translation and scale both move.
fn frame(t: usize) -> (Vec<u8>, BBox) {
    frame_with(t, true)
}

/// [`frame`] with the target drawn or not.
fn frame_with(t: usize, present: bool) -> (Vec<u8>, BBox) {
    let (w, h) = (320usize, 240usize);
    let (x0, y0) = (100.0 + 2.5 * t as f64, 90.0 + 1.5 * t as f64);
    let s = 1.0 + 0.004 * t as f64;
    let (bw, bh) = (48.0 * s, 40.0 * s);
    let mut img = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            let p = 3 * (y * w + x);
            let (fx, fy) = (x as f64, y as f64);
            let inside = present && fx >= x0 && fx < x0 + bw && fy >= y0 && fy < y0 + bh;
            let px = if inside {
                let (u, v) = ((fx - x0) / s, (fy - y0) / s);
                [
                    (200.0 + 40.0 * (u * 0.4).sin()) as u8,
                    (60.0 + 50.0 * (v * 0.3).cos()) as u8,
                    (90.0 + 30.0 * ((u + v) * 0.2).sin()) as u8,
                ]
            } else {
                let n = (x * 7 + y * 13 + (x * y) % 17) % 64;
                [40 + n as u8, 70 + (n / 2) as u8, 50 + (n / 3) as u8]
            };
            img[p..p + 3].copy_from_slice(&px);
        }
    }
    (img, BBox::new(x0, y0, bw, bh))
}

#[test]
fn update_allocates_nothing_after_warm_up() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    const WARM_UP: usize = 5;
    const FRAMES: usize = 40;
    let frames: Vec<(Vec<u8>, BBox)> = (0..FRAMES).map(frame).collect();
    // The two faithful presets, and `uav123` with the filter kept to the target's support.
    let supported = Params {
        support_iterations: 4,
        ..Params::preset(Preset::Uav123)
    };
    let configs = [
        ("uav123", Params::preset(Preset::Uav123)),
        ("uavdt", Params::preset(Preset::Uavdt)),
        ("uav123+support", supported),
    ];
    for (preset, params) in configs {
        let live_before = LIVE_BYTES.load(Ordering::Relaxed);
        let mut tracker = Tracker::new(params).expect("params");
        let (img, b) = &frames[0];
        let f = Frame::rgb(img, 320, 240).expect("frame");
        tracker.init(&f, *b).expect("init");
        let held_after_init = LIVE_BYTES.load(Ordering::Relaxed) - live_before;
        let mut steady = 0;
        let mut last = None;
        for (t, (img, _)) in frames.iter().enumerate().skip(1) {
            let f = Frame::rgb(img, 320, 240).expect("frame");
            let (track, n) = allocations_in(|| tracker.update(&f).expect("update"));
            if t > WARM_UP {
                steady += n;
            }
            last = Some(track);
        }
        let held = LIVE_BYTES.load(Ordering::Relaxed) - live_before;
        eprintln!(
            "{preset}: {held_after_init} bytes held after init, {held} after {FRAMES} frames; \
             {steady} allocations in update after {WARM_UP} warm-up frames"
        );
        assert_eq!(steady, 0, "{preset}: update allocated in steady state");
        // The tracker followed the target (so the test exercised the real pipeline).
        let (_, truth) = frames[FRAMES - 1];
        let got = last.expect("tracked").bbox;
        assert!(
            (got.centre().0 - truth.centre().0).abs() < 10.0
                && (got.centre().1 - truth.centre().1).abs() < 10.0,
            "{preset}: lost the target: {got:?} vs {truth:?}"
        );
        assert!(held > 0 && held < 64 << 20, "{preset}: holds {held} bytes");
    }
}

#[test]
fn lost_frames_and_redetection_allocate_nothing() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // The robust preset on two cycles of 30 frames with the target and 15 without it (lost:
    // re-detection probes search windows every frame). The first cycle is the warm-up: buffers
    // reach the sizes of the windows and scales seen; the second allocates nothing.
    let absent = |t: usize| (30..45).contains(&(t % 45));
    let frames: Vec<(Vec<u8>, BBox)> = (0..90).map(|t| frame_with(t % 45, !absent(t))).collect();
    let mut tracker = Tracker::new(Params::preset(Preset::Robust)).expect("params");
    let (img, b) = &frames[0];
    tracker
        .init(&Frame::rgb(img, 320, 240).expect("frame"), *b)
        .expect("init");
    let (mut steady, mut redetections) = (0, 0);
    for (t, (img, _)) in frames.iter().enumerate().skip(1) {
        let f = Frame::rgb(img, 320, 240).expect("frame");
        let (_, n) = allocations_in(|| tracker.update(&f).expect("update"));
        let lost = tracker.frame_info().and_then(|i| i.redetection).is_some();
        if t >= 45 {
            steady += n;
            redetections += lost as usize;
        }
    }
    eprintln!("robust: {steady} allocations in update in the second cycle, {redetections} re-detection frames");
    assert!(
        redetections >= 10,
        "only {redetections} re-detection frames"
    );
    assert_eq!(steady, 0, "robust: update allocated");
}
