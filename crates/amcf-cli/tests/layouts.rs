//! `amcf eval` and `amcf score` on benchmarks in their authors' layouts: the toolkit's scoring
//! rules by default, its result files beside the OTB ones, and withheld splits tracked but not
//! scored.

mod common;

use std::path::Path;

use common::{amcf, stderr};

/// `n` PNG frames of a bright square moving right, named by `name(k)` (k from 1), and the
/// ground-truth rows (1-based OTB).
fn square(dir: &Path, n: usize, name: impl Fn(usize) -> String) -> Vec<String> {
    std::fs::create_dir_all(dir).unwrap();
    let (w, h) = amcf_testdata::SQUARE_SIZE;
    (0..n)
        .map(|k| {
            let f = amcf_eval::render::RgbFrame::from_raw(w, h, amcf_testdata::square_frame(k))
                .unwrap();
            amcf_eval::render::write_png(&f, &dir.join(name(k + 1))).unwrap();
            amcf_testdata::square_box(k)
        })
        .collect()
}

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(str::to_string)
        .collect()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn got10k_val_and_test_splits() {
    let t = tempfile::tempdir().unwrap();
    let root = t.path().join("GOT-10k");
    let seq = root.join("val/GOT-10k_Val_000001");
    let gt = square(&seq, 6, |k| format!("{k:08}.png"));
    std::fs::write(seq.join("groundtruth.txt"), gt.join("\n") + "\n").unwrap();
    std::fs::write(seq.join("cover.label"), "8\n8\n0\n8\n8\n8\n").unwrap();
    std::fs::write(seq.join("absence.label"), "0\n0\n1\n0\n0\n0\n").unwrap();
    let test = root.join("test/GOT-10k_Test_000001");
    let gt = square(&test, 5, |k| format!("{k:08}.png"));
    std::fs::write(test.join("groundtruth.txt"), format!("{}\n", gt[0])).unwrap();
    std::fs::write(test.join("meta_info.ini"), "[METAINFO]\n").unwrap();

    // The root holds two splits: the error names both.
    let o = amcf(&["eval", root.to_str().unwrap(), "-q"], t.path());
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("val") && e.contains("test"), "{e}");

    let val = root.join("val");
    let report = t.path().join("val.json");
    let o = amcf(
        &[
            "eval",
            val.to_str().unwrap(),
            "-q",
            "--json",
            report.to_str().unwrap(),
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json(&report);
    assert_eq!(j["protocol"], "got10k");
    // OTB file, and the got10k toolkit's files.
    let otb = lines(&t.path().join("amcf-results/AMCF/GOT-10k_Val_000001.txt"));
    assert_eq!(otb.len(), 6);
    let dir = t
        .path()
        .join("amcf-results/GOT-10k/AMCF/GOT-10k_Val_000001");
    assert_eq!(lines(&dir.join("GOT-10k_Val_000001_001.txt")), otb);
    let times = lines(&dir.join("GOT-10k_Val_000001_time.txt"));
    assert_eq!(times.len(), 6);
    assert!(times.iter().all(|t| t.parse::<f64>().unwrap() > 0.0));

    // The test split: tracked and written, nothing scored.
    let o = amcf(
        &["eval", root.join("test").to_str().unwrap(), "--name", "T"],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("withheld"), "{}", stderr(&o));
    let sub = t.path().join("amcf-results/GOT-10k/T/GOT-10k_Test_000001");
    assert_eq!(lines(&sub.join("GOT-10k_Test_000001_001.txt")).len(), 5);
    // Scoring the withheld split is a clear error.
    let o = amcf(
        &[
            "score",
            root.join("test").to_str().unwrap(),
            t.path().join("amcf-results/T").to_str().unwrap(),
        ],
        t.path(),
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("withheld"), "{}", stderr(&o));
}

#[test]
fn vot_results_in_the_toolkits_format_and_lasot_scoring() {
    let t = tempfile::tempdir().unwrap();
    let vot = t.path().join("vot2020");
    let seq = vot.join("square");
    let gt = square(&seq.join("color"), 5, |k| format!("{k:08}.png"));
    // VOT's regions are 0-based; the first as a polygon.
    let mut regions = vec!["30,26,46,26,46,42,30,42".to_string()];
    for r in &gt[1..] {
        let v: Vec<f64> = r.split(',').map(|x| x.parse().unwrap()).collect();
        regions.push(format!("{},{},{},{}", v[0] - 1.0, v[1] - 1.0, v[2], v[3]));
    }
    std::fs::write(seq.join("groundtruth.txt"), regions.join("\n") + "\n").unwrap();
    std::fs::write(seq.join("sequence"), "channels.color=color/%08d.png\n").unwrap();
    std::fs::write(vot.join("list.txt"), "square\n").unwrap();
    let o = amcf(&["eval", vot.to_str().unwrap(), "-q"], t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let otb = lines(&t.path().join("amcf-results/AMCF/square.txt"));
    assert_eq!(otb[0], "31,27,16,16");
    for exp in ["unsupervised", "longterm"] {
        let dir = t.path().join(format!("amcf-results/vot/AMCF/{exp}/square"));
        let traj = lines(&dir.join("square_001.txt"));
        assert_eq!(traj.len(), 5);
        assert_eq!(traj[0], "1");
        // Row k: the OTB box moved to 0-based coordinates.
        let a: Vec<f64> = traj[3].split(',').map(|x| x.parse().unwrap()).collect();
        let b: Vec<f64> = otb[3].split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(
            [a[0] + 1.0, a[1] + 1.0, a[2], a[3]],
            [b[0], b[1], b[2], b[3]]
        );
        assert_eq!(lines(&dir.join("square_001_time.value")).len(), 5);
    }
    let conf = lines(
        &t.path()
            .join("amcf-results/vot/AMCF/longterm/square/square_001_confidence.value"),
    );
    assert_eq!(conf.len(), 5);
    assert_eq!(conf[0], "");

    // LaSOT: scored under its own rules by default; an out-of-view frame fails both curves.
    let lasot = t.path().join("LaSOT");
    let seq = lasot.join("square/square-1");
    let gt = square(&seq.join("img"), 5, |k| format!("{k:08}.png"));
    std::fs::write(seq.join("groundtruth.txt"), gt.join("\n") + "\n").unwrap();
    std::fs::write(seq.join("full_occlusion.txt"), "0,0,0,0,0").unwrap();
    std::fs::write(seq.join("out_of_view.txt"), "0,0,0,0,1").unwrap();
    let report = t.path().join("lasot.json");
    let o = amcf(
        &[
            "eval",
            lasot.to_str().unwrap(),
            "-q",
            "--name",
            "L",
            "--json",
            report.to_str().unwrap(),
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j = json(&report);
    assert_eq!(j["protocol"], "lasot");
    let p20 = j["sequences"][0]["precision_20"].as_f64().unwrap();
    assert!(p20 <= 0.8 + 1e-12, "{j}");
}
