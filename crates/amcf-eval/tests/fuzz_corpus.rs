//! Replays the committed fuzz corpus (`fuzz/corpus/<target>/`, minimised with `cargo fuzz
//! cmin`) and any crash reproductions (`fuzz/regressions/<target>/`) through the very checks the
//! cargo-fuzz targets run, on stable Rust and without libFuzzer (docs/reliability.md,
//! "Fuzzing").

#[path = "../../../fuzz/src/checks.rs"]
mod checks;

use std::path::{Path, PathBuf};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// The files of `dir`, sorted; none if it does not exist.
fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries
        .map(|e| e.expect("read corpus entry").path())
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

/// Runs `check` on every corpus and regression file of `target`; fails naming the files whose
/// check panicked, or when fewer than `min_through` inputs got through to the end (`check`
/// returns how far an input went: frames tracked, rows parsed).
fn replay(target: &str, check: fn(&[u8]) -> usize, min_through: usize) {
    let corpus = files(&fuzz_dir().join("corpus").join(target));
    assert!(
        corpus.len() >= 10,
        "fuzz/corpus/{target} holds {} files; the committed corpus is missing",
        corpus.len()
    );
    let all: Vec<PathBuf> = corpus
        .into_iter()
        .chain(files(&fuzz_dir().join("regressions").join(target)))
        .collect();
    let mut failed = Vec::new();
    let (mut reached, mut total) = (0usize, 0usize);
    for path in &all {
        let bytes = std::fs::read(path).expect("read corpus file");
        match std::panic::catch_unwind(|| check(&bytes)) {
            Ok(n) => {
                reached += usize::from(n > 0);
                total += n;
            }
            Err(_) => failed.push(path.display().to_string()),
        }
    }
    assert!(
        failed.is_empty(),
        "{} of {} inputs failed the {target} checks:\n{}",
        failed.len(),
        all.len(),
        failed.join("\n")
    );
    assert!(
        reached >= min_through,
        "only {reached} of {} inputs got through the checks (at least {min_through} expected)",
        all.len()
    );
    eprintln!(
        "{target}: {} inputs replayed, {reached} went through ({total} frames or rows)",
        all.len()
    );
}

#[test]
fn track_corpus_replays_cleanly() {
    replay("track", checks::check_track, 10);
}

#[test]
fn groundtruth_corpus_replays_cleanly() {
    replay("groundtruth", checks::check_text, 5);
}

/// The checks let valid input through to the end (they are not vacuous).
#[test]
fn the_checks_run_valid_input_to_the_end() {
    // A valid ground truth with NaN rows and trailing blank lines: 3 rows.
    assert_eq!(
        checks::check_text(b"1,2,3,4\nNaN,NaN,NaN,NaN\n5 6 7 8\n\n"),
        3
    );
    assert_eq!(checks::check_text(b"1,2,3\n"), 0);
    // An all-zero track input: a 0x0 frame, rejected by Frame::new as it must be.
    assert_eq!(checks::check_track(&[0; 64]), 0);
    // A 64x64 frame of structured pixels with a box in the middle tracks through the checks.
    let mut input = vec![
        0, 0, 0, // preset, variant, no flags
        64, 64, 0, // 64x64 RGB
        2, 84, 0, 2, 84, 0, 2, 88, 0, 2, 88, 0, // box 20,20,24,24 (value - 64, quarter steps)
        3, // 4 updates
        3, 1, 3, 2, 2, 0, 0, 1, // moves, a format change, a size change
        4, // tight stride
    ];
    input.extend((0..2000u32).map(|i| (i * 31 % 256) as u8));
    // Two moves and a format change are tracked; the size change is a typed error.
    assert_eq!(checks::check_track(&input), 3);
}
