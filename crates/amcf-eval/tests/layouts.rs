//! Benchmarks in their authors' layouts: small trees written to a temp folder in each layout are
//! recognised, read with the right frames and ground truth (absent frames, withheld splits,
//! sub-sequence ranges, VOT regions), scored under each protocol's rule, and tracked to the same
//! boxes as the same frames in amcf's own layout.

mod common;

use std::path::{Path, PathBuf};

use amcf::{Params, Preset};
use amcf_eval::dataset::{LengthRule, Sequence};
use amcf_eval::evaluate::{score_result, Suite};
use amcf_eval::layouts::{detect, vot::parse_region, Layout};
use amcf_eval::metrics::{BBox, EvalError, Protocol};
use amcf_eval::runner::track_sequence;
use amcf_eval::source::Decoding;
use amcf_eval::synthetic::SyntheticSequence;

/// Writes `n` small JPEG frames named by `name(i)` (i from `first`) into `dir`.
fn frames(dir: &Path, first: usize, n: usize, name: impl Fn(usize) -> String) -> Vec<PathBuf> {
    std::fs::create_dir_all(dir).unwrap();
    (first..first + n)
        .map(|i| {
            let img = image::RgbImage::from_fn(32, 24, |x, y| {
                image::Rgb([(x * 7 + i as u32) as u8, (y * 9) as u8, 128])
            });
            let p = dir.join(name(i));
            img.save_with_format(&p, image::ImageFormat::Jpeg).unwrap();
            p
        })
        .collect()
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

fn boxes(n: usize) -> String {
    (0..n).map(|i| format!("{},5,10,8\n", 3 + i)).collect()
}

fn entry_frames(suite: &Suite, name: &str) -> Vec<String> {
    let e = suite.entries.iter().find(|e| e.name == name).unwrap();
    e.sequence
        .as_ref()
        .unwrap()
        .frames
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

fn names(suite: &Suite) -> Vec<&str> {
    suite.entries.iter().map(|e| e.name.as_str()).collect()
}

fn layout_reason(e: EvalError) -> String {
    match e {
        EvalError::Layout { reason, .. } => reason,
        other => panic!("expected a layout error, got {other}"),
    }
}

#[test]
fn uav123_versions_and_sub_sequence_ranges() {
    let root = common::temp_dir("layout-uav123");
    let seqs = root.join("data_seq/UAV123");
    frames(&seqs.join("car1"), 1, 10, |i| format!("{i:06}.jpg"));
    frames(&seqs.join("bike1"), 1, 4, |i| format!("{i:06}.jpg"));
    write(&root.join("anno/UAV123/car1_1.txt"), &boxes(5));
    write(&root.join("anno/UAV123/car1_2.txt"), &boxes(6));
    write(&root.join("anno/UAV123/bike1.txt"), &boxes(4));
    write(
        &root.join("anno/UAV123/att/car1_1.txt"),
        "0,0,0,0,0,0,0,0,0,0,0,0\n",
    );
    write(&root.join("anno/UAV20L/car1.txt"), &boxes(10));
    // The kit's syntax: the path is an expression ending in the folder's literal.
    write(
        &root.join("configSeqs.m"),
        "function seqs=configSeqs(dataset_path)\n\
         seqUAV123={struct('name','car1_1','path',fullfile(dataset_path, 'car1\\'),'startFrame',1,'endFrame',5,'nz',6,'ext','jpg','init_rect', [0,0,0,0]),...\n\
         struct('name','car1_2','path','D:\\data_seq\\UAV123\\car1\\','startFrame',5,'endFrame',10,'nz',6,'ext','jpg','init_rect',[0,0,0,0])};\n",
    );
    assert_eq!(detect(&root), Some(Layout::Uav123));
    // Two versions: the root alone is ambiguous.
    let reason = layout_reason(Suite::open(&root).unwrap_err());
    assert!(
        reason.contains("anno/UAV123") && reason.contains("anno/UAV20L"),
        "{reason}"
    );

    let s = Suite::open(&root.join("anno/UAV123")).unwrap();
    assert_eq!(s.layout, Some(Layout::Uav123));
    assert_eq!(names(&s), ["bike1", "car1_1", "car1_2"]);
    assert_eq!(entry_frames(&s, "car1_1").first().unwrap(), "000001.jpg");
    let car2 = entry_frames(&s, "car1_2");
    assert_eq!((car2.len(), car2[0].as_str()), (6, "000005.jpg"));
    assert_eq!(entry_frames(&s, "bike1").len(), 4);
    assert_eq!(s.entries[1].annotation[0], BBox::new(3.0, 5.0, 10.0, 8.0));

    // UAV20L: whole folders of data_seq/UAV123.
    let l = Suite::open(&root.join("anno/UAV20L")).unwrap();
    assert_eq!(names(&l), ["car1"]);
    assert_eq!(entry_frames(&l, "car1").len(), 10);

    // The got10k toolkit's table does the same.
    std::fs::remove_file(root.join("configSeqs.m")).unwrap();
    let e = Suite::open(&root.join("anno/UAV123")).unwrap_err();
    assert!(layout_reason(e).contains("configSeqs.m"));
    write(
        &root.join("uav123.json"),
        r#"{"UAV123": {"car1_1": {"folder_name": "car1", "start_frame": 1, "end_frame": 5},
                       "car1_2": {"folder_name": "car1", "start_frame": 5, "end_frame": 10}}}"#,
    );
    let s = Suite::open(&root.join("anno/UAV123")).unwrap();
    assert_eq!(entry_frames(&s, "car1_2")[5], "000010.jpg");

    // A range past the folder's frames.
    write(
        &root.join("uav123.json"),
        r#"{"UAV123": {"car1_1": {"folder_name": "car1", "start_frame": 8, "end_frame": 12},
                       "car1_2": {"folder_name": "car1", "start_frame": 5, "end_frame": 10}}}"#,
    );
    let reason = layout_reason(Suite::open(&root.join("anno/UAV123")).unwrap_err());
    assert!(reason.contains("3 of the 5 frames 8..=12"), "{reason}");
}

#[test]
fn uavdt_in_its_own_layout_uses_the_result_length() {
    let root = common::temp_dir("layout-uavdt");
    frames(&root.join("UAV-benchmark-S/S0101"), 1, 3, |i| {
        format!("img{i:06}.jpg")
    });
    write(
        &root.join("UAV-benchmark-SOT_v1.0/anno/S0101_gt.txt"),
        &boxes(3),
    );
    write(
        &root.join("UAV-benchmark-SOT_v1.0/anno/S0101_att.txt"),
        "1,0,0,0,0,0,0,0,0\n",
    );
    assert_eq!(detect(&root), Some(Layout::Uavdt));
    let s = Suite::open(&root).unwrap();
    assert_eq!(names(&s), ["S0101"]);
    assert_eq!(s.length_rule, LengthRule::ResultLen);
    assert_eq!(entry_frames(&s, "S0101")[2], "img000003.jpg");
}

#[test]
fn got10k_leaves_out_hidden_frames_and_withheld_splits_are_not_scored() {
    let root = common::temp_dir("layout-got10k");
    let val = root.join("val");
    let seq = val.join("GOT-10k_Val_000001");
    frames(&seq, 1, 4, |i| format!("{i:08}.jpg"));
    write(&seq.join("groundtruth.txt"), &boxes(4));
    write(&seq.join("absence.label"), "0\n0\n0\n1\n");
    write(&seq.join("cover.label"), "8\n0\n3\n0\n");
    write(&val.join("list.txt"), "GOT-10k_Val_000001\n");
    let test = root.join("test/GOT-10k_Test_000001");
    frames(&test, 1, 3, |i| format!("{i:08}.jpg"));
    write(&test.join("groundtruth.txt"), "3,5,10,8\n");
    write(
        &test.join("meta_info.ini"),
        "[METAINFO]\nresolution: (32, 24)\n",
    );

    assert_eq!(detect(&root), Some(Layout::Got10k));
    let reason = layout_reason(Suite::open(&root).unwrap_err());
    assert!(
        reason.contains("val") && reason.contains("test"),
        "{reason}"
    );

    let s = Suite::open(&val).unwrap();
    let e = &s.entries[0];
    assert!(e.is_scored());
    let hidden: Vec<bool> = e.annotation.iter().map(BBox::all_nan).collect();
    assert_eq!(hidden, [false, true, false, true]);
    // A box far off in the hidden frames changes nothing under the got10k protocol...
    let mut res: Vec<BBox> = (0..4)
        .map(|i| BBox::new(3.0 + i as f64, 5.0, 10.0, 8.0))
        .collect();
    res[1] = BBox::new(20.0, 15.0, 5.0, 5.0);
    res[3] = res[1];
    let got = score_result(&s, e, &res, None, Protocol::Got10k).unwrap();
    assert_eq!(got.score.success_50, 1.0);
    // ... and the MATLAB protocol counts those frames as failures.
    let matlab = score_result(&s, e, &res, None, Protocol::OtbMatlab).unwrap();
    assert_eq!(matlab.score.success_50, 0.5);

    let t = Suite::open(&root.join("test")).unwrap();
    let e = &t.entries[0];
    assert!(!e.is_scored());
    assert_eq!(e.sequence.as_ref().unwrap().len(), 3);
    assert!(matches!(
        score_result(&t, e, &res[..3], None, Protocol::Got10k),
        Err(EvalError::Unscored { .. })
    ));

    // Labels that do not match the frames.
    write(&seq.join("cover.label"), "8\n0\n3\n");
    let reason = layout_reason(Suite::open(&val).unwrap_err());
    assert!(reason.contains("3 frame labels for 4"), "{reason}");
}

#[test]
fn lasot_counts_occluded_and_out_of_view_frames_as_failures() {
    let root = common::temp_dir("layout-lasot");
    for (class, n) in [("airplane", 1), ("airplane", 2), ("bear", 1)] {
        let seq = root.join(class).join(format!("{class}-{n}"));
        frames(&seq.join("img"), 1, 4, |i| format!("{i:08}.jpg"));
        write(&seq.join("groundtruth.txt"), &boxes(4));
        write(&seq.join("full_occlusion.txt"), "0,0,1,0");
        write(&seq.join("out_of_view.txt"), "0,0,0,1\n");
        write(&seq.join("nlp.txt"), "a thing\n");
    }
    assert_eq!(detect(&root), Some(Layout::Lasot));
    let s = Suite::open(&root).unwrap();
    assert_eq!(names(&s), ["airplane-1", "airplane-2", "bear-1"]);
    let e = &s.entries[0];
    let absent: Vec<bool> = e.annotation.iter().map(BBox::all_nan).collect();
    assert_eq!(absent, [false, false, true, true]);
    let perfect: Vec<BBox> = (0..4)
        .map(|i| BBox::new(3.0 + i as f64, 5.0, 10.0, 8.0))
        .collect();
    // LaSOT's rules fail both curves there; the MATLAB toolkits count a frame without ground
    // truth as a precision success.
    let rep = score_result(&s, e, &perfect, None, Protocol::Lasot).unwrap();
    assert_eq!((rep.score.precision_20, rep.score.success_50), (0.5, 0.5));
    let rep = score_result(&s, e, &perfect, None, Protocol::OtbMatlab).unwrap();
    assert!(rep.score.precision_20 > 0.99 && rep.score.success_50 < 0.51);
    assert_eq!(s.default_scoring().name(), "lasot");

    // Protocol II: testing_set.txt limits the sequences.
    write(&root.join("testing_set.txt"), "bear-1\nairplane-2\n");
    assert_eq!(
        names(&Suite::open(&root).unwrap()),
        ["airplane-2", "bear-1"]
    );
    write(&root.join("testing_set.txt"), "cat-3\n");
    assert!(layout_reason(Suite::open(&root).unwrap_err()).contains("cat-3"));
    // One class folder, or one sequence.
    std::fs::remove_file(root.join("testing_set.txt")).unwrap();
    assert_eq!(
        names(&Suite::open(&root.join("airplane")).unwrap()).len(),
        2
    );
    assert_eq!(
        names(&Suite::open(&root.join("bear/bear-1")).unwrap()),
        ["bear-1"]
    );
}

#[test]
fn vot_regions_become_axis_aligned_boxes_as_the_toolkit_converts_them() {
    // 0-based rectangle -> 1-based.
    assert_eq!(
        parse_region("10,20,30,40").unwrap(),
        BBox::new(11.0, 21.0, 30.0, 40.0)
    );
    // A rotated square: the bounding box of its corners.
    let b = parse_region("5,0,10,5,5,10,0,5").unwrap();
    assert_eq!(b, BBox::new(1.0, 1.0, 10.0, 10.0));
    assert!(parse_region("0").unwrap().all_nan());
    assert!(parse_region("nan,nan,nan,nan").unwrap().all_nan());
    // A 4x3 mask at (2, 1): rows 0110 / 0111 / 0000 -> columns 1..=3, rows 0..=1.
    let m = parse_region("m2,1,4,3,1,2,2,3,4").unwrap();
    assert_eq!(m, BBox::new(2.0 + 1.0 + 1.0, 1.0 + 1.0, 2.0, 1.0));
    assert!(parse_region("m0,0,2,2,4").unwrap().all_nan());
    assert!(parse_region("m0,0,2,2,3,3")
        .unwrap_err()
        .contains("more than"));
    assert!(parse_region("1,2,3").unwrap_err().contains("3 values"));
    assert!(parse_region("1,2,x,4").is_err());

    let root = common::temp_dir("layout-vot");
    let a = root.join("ants");
    frames(&a.join("color"), 1, 3, |i| format!("{i:08}.jpg"));
    write(
        &a.join("sequence"),
        "channels.color=color/%08d.jpg\nfps=30\n",
    );
    write(
        &a.join("groundtruth.txt"),
        "2,4,10,8\n3,4,13,4,13,12,3,12\nm2,3,4,2,0,8\n",
    );
    // An older edition: frames in the sequence folder itself.
    let b = root.join("ball");
    frames(&b, 1, 2, |i| format!("{i:08}.jpg"));
    write(&b.join("groundtruth.txt"), "1,1,5,5\n2,2,5,5\n");
    write(&root.join("list.txt"), "ants\nball\n");
    assert_eq!(detect(&root), Some(Layout::Vot));
    let s = Suite::open(&root).unwrap();
    assert_eq!(names(&s), ["ants", "ball"]);
    let ants = &s.entries[0].annotation;
    assert_eq!(ants[0], BBox::new(3.0, 5.0, 10.0, 8.0));
    assert_eq!(ants[1], BBox::new(4.0, 5.0, 10.0, 8.0));
    assert_eq!(ants[2], BBox::new(3.0, 4.0, 3.0, 1.0));
    assert_eq!(entry_frames(&s, "ball").len(), 2);
    write(&root.join("list.txt"), "ants\ncrab\n");
    assert!(layout_reason(Suite::open(&root).unwrap_err()).contains("crab"));
}

#[test]
fn trackingnet_splits_and_withheld_test_annotations() {
    let root = common::temp_dir("layout-trackingnet");
    for split in ["TRAIN_0", "TEST"] {
        let dir = root.join(split);
        frames(&dir.join("frames/abc"), 0, 3, |i| format!("{i}.jpg"));
        let anno = if split == "TEST" { boxes(1) } else { boxes(3) };
        write(&dir.join("anno/abc.txt"), &anno);
    }
    assert_eq!(detect(&root), Some(Layout::TrackingNet));
    let reason = layout_reason(Suite::open(&root).unwrap_err());
    assert!(
        reason.contains("TEST") && reason.contains("TRAIN_0"),
        "{reason}"
    );
    let train = Suite::open(&root.join("TRAIN_0")).unwrap();
    assert!(train.entries[0].is_scored());
    assert_eq!(entry_frames(&train, "abc"), ["0.jpg", "1.jpg", "2.jpg"]);
    let test = Suite::open(&root.join("TEST")).unwrap();
    assert!(!test.entries[0].is_scored());
}

#[test]
fn amcf_layouts_are_not_taken_for_another() {
    // Shared data missing: failed under CI by `shared_path`, skipped elsewhere.
    for d in ["UAV123_10fps", "OTB", "hard", "UAVDT", "OTB/sequences/Dog1"] {
        if let Some(p) = common::benchmark_dir(d) {
            assert_eq!(detect(&p), None, "{d}");
        }
    }
    // A folder that is only partly in a layout is not recognised.
    let root = common::temp_dir("layout-partial");
    write(&root.join("seq/groundtruth.txt"), &boxes(2));
    assert_eq!(detect(&root), None);
}

/// The frames a layout names are the ones tracked: a LaSOT copy of a synthetic sequence tracks to
/// the same boxes as the sequence in amcf's own layout.
#[test]
fn a_sequence_in_a_layout_tracks_like_the_same_frames_in_amcfs() {
    let syn = SyntheticSequence::generate(7, 12, 96, 72);
    let root = common::temp_dir("layout-track");
    let own = root.join("own/clip");
    let lasot = root.join("lasot/thing/thing-1");
    let mut gt = String::new();
    for (i, f) in syn.frames.iter().enumerate() {
        let img =
            image::RgbImage::from_raw(f.width as u32, f.height as u32, f.data.clone()).unwrap();
        for dir in [own.join("img"), lasot.join("img")] {
            std::fs::create_dir_all(&dir).unwrap();
            img.save_with_format(
                dir.join(format!("{:08}.png", i + 1)),
                image::ImageFormat::Png,
            )
            .unwrap();
        }
        let [x, y, w, h] = syn.ground_truth[i];
        gt += &format!("{x},{y},{w},{h}\n");
    }
    write(&own.join("groundtruth_rect.txt"), &gt);
    write(&lasot.join("groundtruth.txt"), &gt);
    let flags = vec!["0"; syn.frames.len()].join(",");
    write(&lasot.join("full_occlusion.txt"), &flags);
    write(&lasot.join("out_of_view.txt"), &flags);

    let params = Params::preset(Preset::Uavdt);
    let mine = Sequence::open(&own).unwrap();
    let suite = Suite::open(&root.join("lasot")).unwrap();
    assert_eq!(suite.layout, Some(Layout::Lasot));
    let theirs = suite.entries[0].sequence.as_ref().unwrap();
    let init = Some(suite.entries[0].annotation[0]);
    let a = track_sequence(&mine, &params, init, Decoding::InTurn, |_| {}).unwrap();
    let b = track_sequence(theirs, &params, init, Decoding::InTurn, |_| {}).unwrap();
    assert_eq!(a.boxes.len(), 12);
    assert_eq!(a.boxes, b.boxes);
}
