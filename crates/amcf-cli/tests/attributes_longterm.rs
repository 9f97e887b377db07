//! `--attributes` and `--protocol vot-lt` of `amcf score` and `amcf eval`, on small hand-made
//! trees whose figures are worked out by hand, and on the shared UAV123@10fps results.

mod common;

use std::path::Path;

use common::{amcf, assert_clean_failure, assert_success, stderr};
use serde_json::Value;

const GT: &str = "1,1,10,10";

/// A benchmark root with two annotated sequences, UAV123 attribute files and two trackers.
///
/// Sequence `a`, six frames, target absent in frames 4 and 5; tracker T's boxes and
/// confidences give, frame by frame: (frame 1 left out), IoU 1 at 0.9, IoU 1/3 at 0.8, a box
/// where the target is absent at 0.3 and at 0.7, IoU 1/2 at 0.2.
/// Sequence `b`, three frames, target present: T is exact in frame 2 at 0.5 and has no box in
/// frame 3 (its confidence 0.95 in b_confidence.value does not count).
/// Tracker Plain has no confidences: the same boxes on `a`, exact boxes on `b`.
/// Attributes: `a` is SV, FM and OV; `b` is SV only.
fn tree(root: &Path) {
    let anno = root.join("bench/anno");
    std::fs::create_dir_all(anno.join("att")).unwrap();
    std::fs::write(
        anno.join("a.txt"),
        format!("{GT}\n{GT}\n{GT}\nNaN,NaN,NaN,NaN\nNaN,NaN,NaN,NaN\n{GT}\n"),
    )
    .unwrap();
    std::fs::write(anno.join("b.txt"), format!("{GT}\n{GT}\n{GT}\n")).unwrap();
    std::fs::write(anno.join("att/a.txt"), "1,0,0,1,0,0,1,0,0,0,0,0\n").unwrap();
    std::fs::write(anno.join("att/b.txt"), "1,0,0,0,0,0,0,0,0,0,0,0\n").unwrap();
    let t = root.join("res/T");
    std::fs::create_dir_all(&t).unwrap();
    std::fs::write(
        t.join("a.txt"),
        "200,200,5,5,1\n1,1,10,10,0.9\n6,1,10,10,0.8\n1,1,10,10,0.3\n1,1,10,10,0.7\n1,1,10,20,0.2\n",
    )
    .unwrap();
    std::fs::write(t.join("b.txt"), format!("{GT}\n{GT}\nNaN,NaN,NaN,NaN\n")).unwrap();
    std::fs::write(t.join("b_confidence.value"), "1\n0.5\n0.95\n").unwrap();
    let p = root.join("res/Plain");
    std::fs::create_dir_all(&p).unwrap();
    std::fs::write(
        p.join("a.txt"),
        "200,200,5,5\n1,1,10,10\n6,1,10,10\n1,1,10,10\n1,1,10,10\n1,1,10,20\n",
    )
    .unwrap();
    std::fs::write(p.join("b.txt"), format!("{GT}\n{GT}\n{GT}\n")).unwrap();
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[track_caller]
fn assert_close(v: &Value, want: f64) {
    let got = v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"));
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
}

fn tracker<'a>(j: &'a Value, name: &str) -> &'a Value {
    j["trackers"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == name)
        .unwrap_or_else(|| panic!("no tracker {name} in {j}"))
}

fn subset<'a>(j: &'a Value, code: &str) -> &'a Value {
    j["attributes"]["subsets"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["code"] == code)
        .unwrap_or_else(|| panic!("no attribute {code}"))
}

#[test]
fn score_vot_lt_worked_by_hand() {
    let t = tempfile::tempdir().unwrap();
    tree(t.path());
    let o = amcf(
        &[
            "score",
            "bench",
            "res",
            "--protocol",
            "vot-lt",
            "--json",
            "lt.json",
            "--plots",
            "plots",
            "--attributes",
        ],
        t.path(),
    );
    let out = assert_success(&o);
    let j = json(&t.path().join("lt.json"));
    assert_eq!(j["protocol"], "vot-lt");
    assert_eq!(j["resolution"], 100);

    // T: thresholds +∞, 0.9, 0.8, 0.7, 0.5, 0.3, 0.2, −∞ (both sequences' confidences, frame 1
    // left out). At 0.2, a: Pr (1 + 1/3 + 0 + 0 + 1/2)/5 = 11/30, Re (11/6)/3 = 11/18;
    // b: Pr 1, Re 1/2. Mean Pr 41/60, Re 5/9, F = 2·(41/60)(5/9)/(41/60 + 5/9) = 410/669, the
    // maximum over the thresholds (0.571 at 0.5, 0.553 at 0.3, 0.351 at 0.8, ...).
    let tr = tracker(&j, "T");
    assert_eq!(tr["sequences"], 2);
    assert_close(&tr["f"], 410.0 / 669.0);
    assert_close(&tr["precision"], 41.0 / 60.0);
    assert_close(&tr["recall"], 5.0 / 9.0);
    assert_close(&tr["threshold"], 0.2);
    assert_eq!(tr["constant_confidence"], serde_json::json!([]));
    // Per sequence, at T's thresholds: a peaks at 0.8 (Pr 2/3, Re 4/9, F 8/15), b at 0.5
    // (Pr 1, Re 1/2, F 2/3).
    let a = &tr["per_sequence"][0];
    assert_eq!(
        (a["name"].as_str(), a["frames"].as_u64()),
        (Some("a"), Some(6))
    );
    assert_close(&a["f"], 8.0 / 15.0);
    assert_close(&a["precision"], 2.0 / 3.0);
    assert_close(&a["recall"], 4.0 / 9.0);
    assert_close(&a["threshold"], 0.8);
    assert_eq!(a["confidence"], "column");
    let b = &tr["per_sequence"][1];
    assert_close(&b["f"], 2.0 / 3.0);
    assert_close(&b["threshold"], 0.5);
    assert_eq!(b["confidence"], "file");

    // Plain: confidence 1 everywhere, every box counts. a as T at 0.2 (11/30, 11/18); b exact
    // in both frames (Pr 1, Re 1). Mean Pr 41/60, Re 29/36, F = 1189/1608.
    let pl = tracker(&j, "Plain");
    assert_close(&pl["f"], 1189.0 / 1608.0);
    assert_close(&pl["recall"], 29.0 / 36.0);
    assert_close(&pl["threshold"], 1.0);
    assert_eq!(pl["constant_confidence"], serde_json::json!(["a", "b"]));
    let err = stderr(&o);
    assert_eq!(err.matches("note: Plain").count(), 1, "{err}");
    assert!(err.contains("confidence 1 in every frame"), "{err}");

    // Per attribute: SV holds both sequences, so T's figures are the overall ones; FM holds a
    // alone, whose thresholds come from a alone: F 8/15 at 0.8.
    let sv = subset(&j, "SV");
    assert_eq!(sv["sequences"], serde_json::json!(["a", "b"]));
    assert_eq!(sv["ranked_by_toolkit"], true);
    assert_close(&tracker(sv, "T")["f"], 410.0 / 669.0);
    assert_close(&tracker(sv, "Plain")["f"], 1189.0 / 1608.0);
    let fm = subset(&j, "FM");
    assert_eq!(fm["ranked_by_toolkit"], false);
    let t_fm = tracker(fm, "T");
    assert_close(&t_fm["f"], 8.0 / 15.0);
    assert_eq!(t_fm["sequences"], 1);
    assert_eq!(subset(&j, "LR")["trackers"], serde_json::json!([]));

    // The tables: T's mean row, a's row, the F-score summary, the n=1 mark.
    assert!(out.contains("0.6129"), "{out}");
    assert!(
        out.lines()
            .any(|l| l.starts_with("a ") && l.contains("0.5333") && l.contains("0.8000")),
        "{out}"
    );
    assert!(
        out.lines()
            .any(|l| l.starts_with("FM ") && l.contains("1*") && l.contains("0.5333")),
        "{out}"
    );
    for f in [
        "precision_recall.png",
        "precision_recall.svg",
        "f_score.png",
        "precision_recall_SV.png",
        "f_score_FM.png",
    ] {
        assert!(t.path().join("plots").join(f).is_file(), "missing {f}");
    }
    // No attribute plot for an attribute without sequences.
    assert!(!t.path().join("plots/f_score_LR.png").exists());
}

#[test]
fn score_vot_lt_rejects_bad_confidences() {
    let t = tempfile::tempdir().unwrap();
    tree(t.path());
    // A 5th column on some rows only.
    std::fs::write(
        t.path().join("res/T/b.txt"),
        format!("{GT},1\n{GT}\nNaN,NaN,NaN,NaN\n"),
    )
    .unwrap();
    assert_clean_failure(
        &amcf(
            &["score", "bench", "res/T", "--protocol", "vot-lt"],
            t.path(),
        ),
        &["b.txt", "line 2 has no confidence"],
    );
    // A confidence file that is one value short.
    std::fs::write(t.path().join("res/T/b.txt"), format!("{GT}\n{GT}\n{GT}\n")).unwrap();
    std::fs::write(t.path().join("res/T/b_confidence.value"), "1\n0.5\n").unwrap();
    assert_clean_failure(
        &amcf(
            &["score", "bench", "res/T", "--protocol", "vot-lt"],
            t.path(),
        ),
        &[
            "b_confidence.value",
            "2 confidence values for 3 result rows",
        ],
    );
    assert_clean_failure(
        &amcf(&["score", "bench", "res/T", "--protocol", "vot"], t.path()),
        &["unknown protocol `vot`", "vot-lt"],
    );
}

#[test]
fn score_attributes_notes_missing_files_and_rejects_malformed_ones() {
    let t = tempfile::tempdir().unwrap();
    tree(t.path());
    std::fs::remove_file(t.path().join("bench/anno/att/b.txt")).unwrap();
    let o = amcf(
        &[
            "score",
            "bench",
            "res/Plain",
            "--attributes",
            "--json",
            "s.json",
            "--plots",
            "p",
        ],
        t.path(),
    );
    assert_success(&o);
    let err = stderr(&o);
    assert_eq!(err.matches("no attribute file").count(), 1, "{err}");
    assert!(err.contains(": b"), "{err}");
    let j = json(&t.path().join("s.json"));
    assert_eq!(j["attributes"]["without_file"], serde_json::json!(["b"]));
    // SV now holds a alone: its figures are a's, the overall ones are the mean with b's.
    let sv = &subset(&j, "SV")["trackers"][0];
    assert_eq!(sv["sequences"], 1);
    assert!(sv["auc"].as_f64().unwrap() < j["trackers"][0]["auc"].as_f64().unwrap());
    for f in [
        "precision.png",
        "success.png",
        "success_SV.png",
        "precision_OV.png",
    ] {
        assert!(t.path().join("p").join(f).is_file(), "missing {f}");
    }
    assert!(!t.path().join("p/success_LR.png").exists());

    std::fs::write(t.path().join("bench/anno/att/b.txt"), "1,0,0\n").unwrap();
    assert_clean_failure(
        &amcf(&["score", "bench", "res/Plain", "--attributes"], t.path()),
        &["att/b.txt", "3 values where 12 were expected"],
    );
    // An explicit folder, and a dataset without attributes anywhere near it.
    std::fs::create_dir_all(t.path().join("elsewhere")).unwrap();
    std::fs::write(
        t.path().join("elsewhere/a.txt"),
        "0,0,0,0,0,0,0,0,0,0,0,1\n",
    )
    .unwrap();
    let o = amcf(
        &[
            "score",
            "bench",
            "res/Plain",
            "--attributes",
            "elsewhere",
            "--json",
            "e.json",
        ],
        t.path(),
    );
    assert_success(&o);
    let j = json(&t.path().join("e.json"));
    assert_eq!(subset(&j, "SOB")["sequences"], serde_json::json!(["a"]));
    std::fs::remove_dir_all(t.path().join("bench/anno/att")).unwrap();
    assert_clean_failure(
        &amcf(&["score", "bench", "res/Plain", "--attributes"], t.path()),
        &["anno/att", "--attributes DIR"],
    );
}

/// A small sequence folder of PNG frames with a bright square moving right.
fn synthetic_sequence(dir: &Path, frames: usize) {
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
    std::fs::write(dir.join("groundtruth_rect.txt"), lines).unwrap();
}

#[test]
fn eval_writes_confidence_files_and_scores_vot_lt_and_attributes() {
    let t = tempfile::tempdir().unwrap();
    for name in ["a", "b"] {
        synthetic_sequence(&t.path().join("data").join(name), 5);
    }
    std::fs::create_dir_all(t.path().join("att")).unwrap();
    std::fs::write(t.path().join("att/a.txt"), "1,0,0,1,0,0,0,0,0,0,0,0\n").unwrap();
    std::fs::write(t.path().join("att/b.txt"), "1,0,0,0,0,0,0,0,0,0,0,0\n").unwrap();
    let o = amcf(
        &[
            "eval",
            "data",
            "--results-dir",
            "res",
            "--protocol",
            "vot-lt",
            "--attributes",
            "att",
            "--json",
            "lt.json",
            "--plots",
            "plots",
            "-q",
        ],
        t.path(),
    );
    let out = assert_success(&o);
    // The result files stay 4-column OTB files; the confidences are beside them.
    let boxes = std::fs::read_to_string(t.path().join("res/AMCF/a.txt")).unwrap();
    assert!(boxes.lines().all(|l| l.split(',').count() == 4), "{boxes}");
    let conf = std::fs::read_to_string(t.path().join("res/AMCF/a_confidence.value")).unwrap();
    let conf: Vec<f64> = conf.lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(conf.len(), 5);
    assert_eq!(conf[0], 1.0);
    let j = json(&t.path().join("lt.json"));
    assert_eq!(j["protocol"], "vot-lt");
    for key in [
        "precision",
        "recall",
        "f",
        "threshold",
        "fps",
        "fps_end_to_end",
    ] {
        assert!(j["mean"].get(key).is_some(), "missing mean.{key}");
    }
    let s = &j["sequences"][0];
    for key in [
        "name",
        "frames",
        "precision",
        "recall",
        "f",
        "threshold",
        "fps",
    ] {
        assert!(s.get(key).is_some(), "missing sequences[].{key}");
    }
    let f = j["mean"]["f"].as_f64().unwrap();
    assert!(f > 0.5 && f <= 1.0, "the square is tracked: {f}");
    assert_eq!(subset(&j, "SV")["sequences"], serde_json::json!(["a", "b"]));
    assert!(out.contains("vot-lt protocol"), "{out}");
    for p in ["precision_recall.png", "f_score.png", "f_score_FM.png"] {
        assert!(t.path().join("plots").join(p).is_file(), "missing {p}");
    }
    // `score --protocol vot-lt` of those results reads the confidence files and agrees.
    let o = amcf(
        &[
            "score",
            "data",
            "res/AMCF",
            "--protocol",
            "vot-lt",
            "--json",
            "s.json",
        ],
        t.path(),
    );
    assert_success(&o);
    assert!(!stderr(&o).contains("confidence 1"), "{}", stderr(&o));
    let s = json(&t.path().join("s.json"));
    assert_eq!(s["trackers"][0]["f"], j["mean"]["f"]);

    // OPE with attributes: the attribute section and the per-attribute plots.
    let o = amcf(
        &[
            "eval",
            "data",
            "--results-dir",
            "res",
            "--attributes",
            "att",
            "--json",
            "ope.json",
            "--plots",
            "ope",
            "-q",
        ],
        t.path(),
    );
    let out = assert_success(&o);
    let j = json(&t.path().join("ope.json"));
    let sv = &subset(&j, "SV")["trackers"][0];
    assert_eq!(sv["auc"], j["mean"]["auc"]);
    assert!(out.contains("Scale variation"), "{out}");
    for p in ["success_SV.png", "precision_FM.png", "success.png"] {
        assert!(t.path().join("ope").join(p).is_file(), "missing {p}");
    }
}

#[test]
fn attributes_on_the_shared_benchmark_match_the_published_per_sequence_scores() {
    let Some(shared) = amcf_testdata::shared_dir() else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let b = shared.join("benchmarks/UAV123_10fps");
    let o = amcf(
        &[
            "score",
            b.to_str().unwrap(),
            b.join("results/ARCF").to_str().unwrap(),
            "--sequences",
            "boat1,building4,person12_1,truck4_1,wakeboard7,wakeboard10",
            "--attributes",
            "--json",
            "s.json",
        ],
        t.path(),
    );
    assert_success(&o);
    let j = json(&t.path().join("s.json"));
    // The external ../shared/docs/evaluation-protocol.md §10.5, ARCF: boat1 1.000/0.779, truck4_1
    // 1.000/0.625, wakeboard7 1.000/0.608, wakeboard10 1.000/0.434, the four scale-variation
    // sequences of the six (anno/att): mean AUC (0.779 + 0.625 + 0.608 + 0.434)/4 = 0.6115, to the
    // rounding of the published values.
    let sv = subset(&j, "SV");
    assert_eq!(
        sv["sequences"],
        serde_json::json!(["boat1", "truck4_1", "wakeboard7", "wakeboard10"])
    );
    let arcf = &sv["trackers"][0];
    assert!(
        (arcf["auc"].as_f64().unwrap() - 0.6115).abs() < 5e-4,
        "{arcf}"
    );
    assert!((arcf["precision_20"].as_f64().unwrap() - 1.0).abs() < 5e-4);
    // person12_1 alone has background clutter: KCF's 0.055/0.065 there.
    let o = amcf(
        &[
            "score",
            b.to_str().unwrap(),
            b.join("results/KCF").to_str().unwrap(),
            "--sequences",
            "boat1,person12_1",
            "--attributes",
            "--json",
            "k.json",
        ],
        t.path(),
    );
    assert_success(&o);
    let bc = subset(&json(&t.path().join("k.json")), "BC").clone();
    assert_eq!(bc["sequences"], serde_json::json!(["person12_1"]));
    assert_eq!(bc["ranked_by_toolkit"], false);
    assert!((bc["trackers"][0]["auc"].as_f64().unwrap() - 0.065).abs() < 5e-4);
}

#[test]
fn vot_lt_counts_confident_boxes_where_the_target_is_absent() {
    let Some(shared) = amcf_testdata::shared_dir() else {
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let b = shared.join("benchmarks/UAV123_10fps");
    // bird1_1 has NaN ground-truth rows. ECO_HC has no confidences, so it predicts in every
    // frame after the first: precision and recall share the sum of overlaps and differ in the
    // denominator, frames − 1 against the frames after the first with the target.
    let o = amcf(
        &[
            "score",
            b.to_str().unwrap(),
            b.join("results/ECO_HC").to_str().unwrap(),
            "--sequences",
            "bird1_1,boat1",
            "--protocol",
            "vot-lt",
            "--json",
            "lt.json",
        ],
        t.path(),
    );
    assert_success(&o);
    let j = json(&t.path().join("lt.json"));
    let anno = std::fs::read_to_string(b.join("anno/bird1_1.txt")).unwrap();
    let rows: Vec<&str> = anno.lines().filter(|l| !l.trim().is_empty()).collect();
    let visible = rows[1..].iter().filter(|l| !l.contains("NaN")).count() as f64;
    assert!(
        visible < (rows.len() - 1) as f64,
        "bird1_1 has absent frames"
    );
    let seqs = j["trackers"][0]["per_sequence"].as_array().unwrap();
    let bird = seqs.iter().find(|s| s["name"] == "bird1_1").unwrap();
    let (pr, re) = (
        bird["precision"].as_f64().unwrap(),
        bird["recall"].as_f64().unwrap(),
    );
    assert!(pr > 0.0);
    assert!(
        (pr / re - visible / (rows.len() - 1) as f64).abs() < 1e-12,
        "{pr} {re} {visible}"
    );
    // boat1 has the target in every frame: precision = recall.
    let boat = seqs.iter().find(|s| s["name"] == "boat1").unwrap();
    assert_eq!(boat["precision"], boat["recall"]);
}
