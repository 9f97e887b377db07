//! Determinism: the same input gives byte-identical result files across runs, across
//! `amcf eval --jobs` values and across `amcf track --prefetch` values (docs/reliability.md,
//! "Determinism"), on real shared sequences.
//!
//! Not repeated in the `--features video` test run of CI: the feature adds video files and
//! leaves image sequences, threads and prefetching as they are, and this test is the costliest
//! of the CLI's.
#![cfg(not(feature = "video"))]

mod common;

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Output;

/// Runs `amcf` in `cwd` and requires success.
fn amcf(args: &[&str], cwd: &Path) -> Output {
    let o = common::amcf(args, cwd);
    common::assert_success(&o);
    o
}

/// The sequences: colour and gray JPEGs, 320x240 to 1280x720, 67 to 307 frames.
const SEQUENCES: [(&str, &str); 3] = [
    ("OTB", "Couple"),
    ("OTB", "Jogging-1"),
    ("UAV123_10fps", "wakeboard7"),
];

/// The files of `<results>/AMCF/` (`<seq>.txt` and `<seq>_confidence.value`), by name; the
/// stored runs in `.runs/` hold times and are left out.
fn result_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut m = BTreeMap::new();
    for entry in std::fs::read_dir(dir.join("AMCF")).expect("results folder") {
        let p = entry.unwrap().path();
        if p.is_dir() {
            continue;
        }
        m.insert(
            p.file_name().unwrap().to_string_lossy().into_owned(),
            std::fs::read(&p).unwrap(),
        );
    }
    m
}

#[test]
fn eval_results_are_identical_across_runs_jobs_and_prefetch() {
    let Some(shared) = amcf_testdata::shared_dir() else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let data = t.path().join("data");
    std::fs::create_dir_all(&data).unwrap();
    for (bench, name) in SEQUENCES {
        let src = shared
            .join("benchmarks")
            .join(bench)
            .join("sequences")
            .join(name);
        std::os::unix::fs::symlink(&src, data.join(name)).unwrap();
    }
    let mut runs = Vec::new();
    // Run c decodes in turn on the tracking thread, run d every frame before tracking.
    let decodings: [(&str, &str, &[&str]); 4] = [
        ("a", "1", &["--prefetch", "3"]),
        ("b", "2", &["--prefetch", "3"]),
        ("c", "1", &["--prefetch", "0"]),
        ("d", "1", &["--preload"]),
    ];
    for (run, jobs, decoding) in decodings {
        let dir = format!("res-{run}");
        let args = ["eval", "data", "--results-dir", &dir, "-j", jobs, "-q"];
        amcf(&[&args[..], decoding].concat(), t.path());
        let files = result_files(&t.path().join(&dir));
        // A result file and a confidence file per sequence.
        assert_eq!(files.len(), 2 * SEQUENCES.len(), "run {run}");
        runs.push((run, format!("--jobs {jobs} {}", decoding.join(" ")), files));
    }
    let (_, _, first) = &runs[0];
    for (name, bytes) in first {
        // Every frame has a box.
        assert!(
            bytes
                .split(|&b| b == b'\n')
                .filter(|l| !l.is_empty())
                .count()
                >= 67
        );
        for (run, opts, files) in &runs[1..] {
            assert!(
                files[name] == *bytes,
                "{name}: run {run} ({opts}) differs from run a (--jobs 1 --prefetch 3)"
            );
        }
    }
}

#[test]
fn track_boxes_are_identical_across_runs_and_prefetch() {
    let Some(shared) = amcf_testdata::shared_dir() else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let seq = shared.join("benchmarks/OTB/sequences/Couple");
    let seq = seq.to_str().unwrap();
    let outputs: Vec<Vec<u8>> = ["0", "4", "4", "1"]
        .into_iter()
        .map(|prefetch| {
            amcf(
                &["track", seq, "--confidence", "--prefetch", prefetch],
                t.path(),
            )
            .stdout
        })
        .collect();
    assert_eq!(
        String::from_utf8_lossy(&outputs[0]).lines().count(),
        140,
        "one row per frame"
    );
    for (k, o) in outputs.iter().enumerate().skip(1) {
        assert!(*o == outputs[0], "run {k} differs from run 0");
    }
}
