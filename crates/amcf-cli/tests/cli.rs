//! The `amcf` binary end to end: outputs, JSON keys, and one-line errors with a non-zero exit.

mod common;

use std::path::Path;

use common::{amcf, assert_clean_failure, stderr};

/// A small sequence folder of PNG frames with a bright square moving right.
fn synthetic_sequence(dir: &Path, frames: usize, gt: bool) {
    let img = dir.join("img");
    std::fs::create_dir_all(&img).unwrap();
    let (w, h) = amcf_testdata::SQUARE_SIZE;
    let mut lines = String::new();
    for k in 0..frames {
        let f =
            amcf_eval::render::RgbFrame::from_raw(w, h, amcf_testdata::square_frame(k)).unwrap();
        amcf_eval::render::write_png(&f, &img.join(format!("{:04}.png", k + 1))).unwrap();
        lines += &(amcf_testdata::square_box(k) + "\n");
    }
    if gt {
        std::fs::write(dir.join("groundtruth_rect.txt"), lines).unwrap();
    }
}

#[test]
fn track_prints_one_box_per_frame_from_the_ground_truth() {
    let t = tempfile::tempdir().unwrap();
    let seq = t.path().join("square");
    synthetic_sequence(&seq, 6, true);
    let o = amcf(&["track", seq.to_str().unwrap(), "--confidence"], t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    let rows: Vec<Vec<f64>> = out
        .lines()
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 6);
    assert!(rows.iter().all(|r| r.len() == 5));
    assert_eq!(&rows[0][..4], &[31.0, 27.0, 16.0, 16.0]);
    // The square moves 2 px per frame; the tracker follows within a few pixels.
    assert!((rows[5][0] - 41.0).abs() <= 3.0, "{out}");
    // --state appends the tracking state; the trace has the confidence and state too.
    let trace = t.path().join("trace.csv");
    let o = amcf(
        &[
            "track",
            seq.to_str().unwrap(),
            "--confidence",
            "--state",
            "--trace",
            trace.to_str().unwrap(),
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let with_state = String::from_utf8(o.stdout).unwrap();
    for (a, b) in with_state.lines().zip(out.lines()) {
        let (prefix, state) = a.rsplit_once(',').unwrap();
        assert_eq!(prefix, b);
        assert!(["tracking", "uncertain", "lost"].contains(&state), "{a}");
    }
    assert!(with_state.lines().next().unwrap().ends_with(",1,tracking"));
    let trace = std::fs::read_to_string(&trace).unwrap();
    assert!(trace.lines().next().unwrap().ends_with(",confidence,state"));
    assert_eq!(trace.lines().count(), 7);
}

#[test]
fn track_without_ground_truth_needs_init() {
    let t = tempfile::tempdir().unwrap();
    let seq = t.path().join("nogt");
    synthetic_sequence(&seq, 3, false);
    let o = amcf(&["track", seq.to_str().unwrap()], t.path());
    assert_clean_failure(&o, &["--init"]);
    let o = amcf(
        &[
            "track",
            seq.to_str().unwrap(),
            "--init",
            "31,27,16,16",
            "-o",
            "out.txt",
            "-q",
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(t.path().join("out.txt"))
            .unwrap()
            .lines()
            .count(),
        3
    );
}

#[test]
fn errors_are_one_line_and_a_non_zero_exit() {
    let t = tempfile::tempdir().unwrap();
    assert_clean_failure(
        &amcf(&["track", "no/such/folder"], t.path()),
        &["no/such/folder"],
    );
    std::fs::create_dir_all(t.path().join("empty/img")).unwrap();
    assert_clean_failure(&amcf(&["track", "empty"], t.path()), &["no .jpg"]);
    let seq = t.path().join("corrupt");
    synthetic_sequence(&seq, 3, true);
    std::fs::write(seq.join("img/0002.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    assert_clean_failure(&amcf(&["track", "corrupt"], t.path()), &["0002.png"]);
    let seq = t.path().join("badbox");
    synthetic_sequence(&seq, 2, false);
    assert_clean_failure(
        &amcf(&["track", "badbox", "--init", "500,500,10,10"], t.path()),
        &["outside"],
    );
    assert_clean_failure(
        &amcf(&["track", "badbox", "--init", "1,2,3"], t.path()),
        &["4 numbers"],
    );
    std::fs::write(seq.join("groundtruth_rect.txt"), "1,2,3\n").unwrap();
    assert_clean_failure(
        &amcf(&["track", "badbox"], t.path()),
        &["groundtruth_rect.txt:1"],
    );
}

#[test]
fn eval_writes_results_json_and_plots() {
    let t = tempfile::tempdir().unwrap();
    for name in ["a", "b"] {
        synthetic_sequence(&t.path().join("data").join(name), 5, true);
    }
    let o = amcf(
        &[
            "eval",
            "data",
            "--json",
            "out/eval.json",
            "--plots",
            "out/plots",
            "--results-dir",
            "res",
            "-j",
            "2",
            "-q",
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.path().join("out/eval.json")).unwrap())
            .unwrap();
    for key in [
        "protocol",
        "tracker",
        "preset",
        "variant",
        "sequences",
        "mean",
    ] {
        assert!(j.get(key).is_some(), "missing {key}");
    }
    assert_eq!(j["protocol"], "otb-matlab");
    let s = &j["sequences"][0];
    for key in [
        "name",
        "frames",
        "precision_20",
        "auc",
        "success_50",
        "fps",
        "fps_end_to_end",
    ] {
        assert!(s.get(key).is_some(), "missing sequences[].{key}");
    }
    for key in ["precision_20", "auc", "success_50", "fps", "fps_end_to_end"] {
        assert!(j["mean"].get(key).is_some(), "missing mean.{key}");
    }
    // The update times: every frame but each sequence's first, ordered quantiles.
    let frames: u64 = j["sequences"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["frames"].as_u64().unwrap() - 1)
        .sum();
    let ft = &j["mean"]["frame_time"];
    assert_eq!(ft["frames"].as_u64(), Some(frames));
    let ms = |k: &str| ft[k].as_f64().unwrap();
    assert!(0.0 < ms("median_ms") && ms("median_ms") <= ms("p99_ms"));
    assert!(ms("p99_ms") <= ms("max_ms"));
    assert_eq!(ft["redetection_frames"], 0, "uavdt does not re-detect");
    assert!(s["frame_time"]["max_ms"].as_f64().unwrap() <= ms("max_ms"));
    assert!(t.path().join("res/AMCF/a.txt").is_file());
    assert!(t.path().join("res/fps_len.json").is_file());
    for f in [
        "precision.png",
        "precision.svg",
        "success.png",
        "success.svg",
        "timeline_a.png",
    ] {
        assert!(t.path().join("out/plots").join(f).is_file(), "missing {f}");
    }
}

#[test]
fn eval_selects_sequences_by_name_and_count() {
    let t = tempfile::tempdir().unwrap();
    for name in ["a", "b", "c"] {
        synthetic_sequence(&t.path().join("data").join(name), 4, true);
    }
    let tracked = |extra: &[&str]| -> Vec<String> {
        let res = t.path().join("res").join(extra.join("_").replace(',', "+"));
        let mut args = vec!["eval", "data", "-q", "--results-dir", res.to_str().unwrap()];
        args.extend(extra);
        let o = amcf(&args, t.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let mut names: Vec<String> = std::fs::read_dir(res.join("AMCF"))
            .unwrap()
            .filter_map(|e| e.unwrap().file_name().into_string().ok())
            .filter_map(|n| n.strip_suffix(".txt").map(str::to_string))
            .filter(|n| !n.contains('_'))
            .collect();
        names.sort();
        names
    };
    assert_eq!(tracked(&[]), ["a", "b", "c"]);
    assert_eq!(tracked(&["--sequences", "c,a"]), ["a", "c"]);
    assert_eq!(
        tracked(&["--sequences", "b", "--sequences", "c"]),
        ["b", "c"]
    );
    assert_eq!(tracked(&["--limit", "2"]), ["a", "b"]);
    assert_eq!(tracked(&["--sequences", "b,c", "--limit", "1"]), ["b"]);
    assert_clean_failure(
        &amcf(&["eval", "data", "--sequences", "a,zz", "-q"], t.path()),
        &["no sequence \"zz\"", "it has: a, b, c"],
    );
    assert_clean_failure(
        &amcf(&["eval", "data", "--limit", "0", "-q"], t.path()),
        &["--limit"],
    );
}

#[test]
fn eval_resumes_from_the_runs_it_stored() {
    let t = tempfile::tempdir().unwrap();
    for name in ["a", "b"] {
        synthetic_sequence(&t.path().join("data").join(name), 5, true);
    }
    let eval = |json: &str, extra: &[&str]| {
        let mut args = vec!["eval", "data", "-q", "--results-dir", "res", "--json", json];
        args.extend(extra);
        let o = amcf(&args, t.path());
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(t.path().join(json)).unwrap()
    };
    let read = |p: &str| std::fs::read(t.path().join(p)).unwrap();
    let first = eval("1.json", &[]);
    let boxes = read("res/AMCF/a.txt");
    let record = t.path().join("res/AMCF/.runs/a.json");
    assert!(record.is_file() && t.path().join("res/AMCF/.runs/b.json").is_file());
    // Nothing is tracked again: the report, FPS and frame times included, is the same.
    let stamp = std::fs::metadata(&record).unwrap().modified().unwrap();
    assert_eq!(eval("2.json", &["--resume"]), first);
    assert_eq!(read("res/AMCF/a.txt"), boxes);
    assert_eq!(
        std::fs::metadata(&record).unwrap().modified().unwrap(),
        stamp
    );
    // A missing run is tracked; other parameters are never mixed with a stored run.
    std::fs::remove_file(t.path().join("res/AMCF/.runs/b.json")).unwrap();
    let third = eval("3.json", &["--resume"]);
    assert!(t.path().join("res/AMCF/.runs/b.json").is_file());
    let auc = |j: &str| -> Vec<f64> {
        let v: serde_json::Value = serde_json::from_str(j).unwrap();
        v["sequences"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["auc"].as_f64().unwrap())
            .collect()
    };
    assert_eq!(auc(&third), auc(&first));
    eval("4.json", &["--resume", "--preset", "robust"]);
    let robust = std::fs::read_to_string(&record).unwrap();
    assert!(
        robust.contains("redetect: true"),
        "the robust run replaced the stored one"
    );
    std::fs::write(&record, "{ not json").unwrap();
    assert_clean_failure(
        &amcf(
            &[
                "eval",
                "data",
                "-q",
                "--results-dir",
                "res",
                "--resume",
                "--preset",
                "robust",
            ],
            t.path(),
        ),
        &["a.json", "not a run record", "delete it"],
    );
}

#[test]
fn score_reproduces_a_published_figure() {
    let Some(shared) = amcf_testdata::shared_dir() else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let b = shared.join("benchmarks/UAV123_10fps");
    let o = amcf(
        &[
            "score",
            b.to_str().unwrap(),
            b.join("results/ECO_HC").to_str().unwrap(),
            "--json",
            "s.json",
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.path().join("s.json")).unwrap()).unwrap();
    let tr = &j["trackers"][0];
    assert_eq!(tr["name"], "ECO_HC");
    assert_eq!(tr["sequences"], 123);
    // published_scores.json: ECO_HC matlab_prec20 0.6403, matlab_auc 0.4676.
    assert!((tr["precision_20"].as_f64().unwrap() - 0.6403).abs() < 5e-4);
    assert!((tr["auc"].as_f64().unwrap() - 0.4676).abs() < 5e-4);
    let o = amcf(
        &[
            "score",
            b.to_str().unwrap(),
            b.join("results/ECO_HC").to_str().unwrap(),
            "--protocol",
            "got10k",
        ],
        t.path(),
    );
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("0.6231"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn every_subcommand_takes_quiet_and_score_keeps_its_notes_back() {
    let Some(shared) = amcf_testdata::shared_dir() else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let b = shared.join("benchmarks/hard");
    let arcf = b.join("results/ARCF");
    // ARCF's published results cover truck2 and car16_1, not Gull1: a note, unless --quiet.
    let args = ["score", b.to_str().unwrap(), arcf.to_str().unwrap()];
    let o = amcf(&args, t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("note: ARCF: results for 2 of 3"),
        "{}",
        stderr(&o)
    );
    let o = amcf(&[&args[..], &["--quiet"]].concat(), t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    assert!(String::from_utf8_lossy(&o.stdout).contains("ARCF"));
    for cmd in ["track", "eval", "score", "demo"] {
        let o = amcf(&[cmd, "--help"], t.path());
        assert!(
            String::from_utf8_lossy(&o.stdout).contains("--quiet"),
            "{cmd} --help"
        );
    }
}

#[test]
fn demo_writes_the_gif_and_plots() {
    let t = tempfile::tempdir().unwrap();
    let o = amcf(&["demo", "--quiet"], t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("P@20"), "{out}");
    let gif = std::fs::read(t.path().join("amcf-demo/demo.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    for f in ["precision.png", "success.png", "demo.txt"] {
        assert!(t.path().join("amcf-demo").join(f).is_file(), "missing {f}");
    }
}
