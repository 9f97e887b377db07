//! `amcf track` end to end on a small synthetic sequence folder: frame selection, rendering to a
//! GIF, a PNG folder and (feature `video`) an MP4 that is then tracked in turn.

mod common;

use std::path::{Path, PathBuf};

use common::stderr;

use amcf_eval::synthetic::SyntheticSequence;

/// A 24-frame 160x120 sequence folder (img/ + groundtruth_rect.txt) in a fresh temp folder.
fn sequence_folder(tmp: &Path) -> PathBuf {
    let seq = SyntheticSequence::generate(5, 24, 160, 120);
    let dir = tmp.join("synthetic");
    let img = dir.join("img");
    std::fs::create_dir_all(&img).unwrap();
    for (i, f) in seq.frames.iter().enumerate() {
        amcf_eval::render::write_png(f, &img.join(format!("{:06}.png", i + 1))).unwrap();
    }
    let gt: String = seq
        .ground_truth
        .iter()
        .map(|g| format!("{},{},{},{}\n", g[0], g[1], g[2], g[3]))
        .collect();
    std::fs::write(dir.join("groundtruth_rect.txt"), gt).unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn gif_frames(path: &Path) -> (u16, u16, usize) {
    let mut dec = gif::DecodeOptions::new()
        .read_info(std::fs::File::open(path).unwrap())
        .unwrap();
    let (w, h) = (dec.width(), dec.height());
    let mut n = 0;
    while dec.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    (w, h, n)
}

#[test]
fn selection_and_rendering_to_gif_and_png_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = sequence_folder(tmp.path());
    let boxes = tmp.path().join("boxes.txt");
    let gif = tmp.path().join("out.gif");
    let o = common::amcf(
        &[
            "track",
            s(&seq),
            "--start",
            "2",
            "--stride",
            "3",
            "-o",
            s(&boxes),
            "--render",
            s(&gif),
            "--confidence",
        ],
        ".",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // Frames 2, 5, ..., 23.
    let text = std::fs::read_to_string(&boxes).unwrap();
    assert_eq!(text.lines().count(), 8, "{text}");
    assert!(text.lines().all(|l| l.split(',').count() == 5), "{text}");
    assert_eq!(gif_frames(&gif), (160, 120, 8));
    let summary = stderr(&o);
    assert!(
        summary.contains("8 frames") && summary.contains("FPS end to end"),
        "{summary}"
    );

    let pngs = tmp.path().join("frames");
    let o = common::amcf(
        &[
            "track",
            s(&seq),
            "--end",
            "6",
            "--render",
            s(&pngs),
            "-q",
            "--prefetch",
            "0",
        ],
        ".",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 6);
    let mut names: Vec<String> = std::fs::read_dir(&pngs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let want: Vec<String> = (1..=6).map(|n| format!("{n:06}.png")).collect();
    assert_eq!(names, want);
    let f = image::open(pngs.join("000003.png")).unwrap();
    assert_eq!((f.width(), f.height()), (160, 120));
}

#[test]
fn bad_selections_and_missing_boxes_are_one_line_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = sequence_folder(tmp.path());
    for (args, needle) in [
        (vec!["--start", "30"], "past the last frame (24)"),
        (vec!["--start", "0"], "start at 1"),
        (vec!["--stride", "0"], "stride"),
        (vec!["--start", "9", "--end", "3"], "before the start"),
    ] {
        let mut a = vec!["track", s(&seq)];
        a.extend(args);
        let o = common::amcf(&a, ".");
        assert!(!o.status.success());
        let e = stderr(&o);
        assert!(e.contains(needle) && e.lines().count() == 1, "{a:?}: {e}");
    }
    std::fs::remove_file(seq.join("groundtruth_rect.txt")).unwrap();
    let o = common::amcf(&["track", s(&seq)], ".");
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--init"), "{}", stderr(&o));
}

#[cfg(not(feature = "video"))]
#[test]
fn video_without_the_feature_says_how_to_rebuild() {
    let tmp = tempfile::tempdir().unwrap();
    let clip = tmp.path().join("clip.mp4");
    std::fs::write(&clip, b"not decoded anyway").unwrap();
    for args in [
        vec!["track", s(&clip), "--init", "1,1,10,10"],
        vec![
            "track",
            s(&sequence_folder(tmp.path())),
            "--render",
            "out.mkv",
        ],
    ] {
        let o = common::amcf(&args, ".");
        assert!(!o.status.success());
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("--features video"), "{e}");
    }
}

#[cfg(feature = "video")]
#[test]
fn rendered_mp4_can_be_tracked_again() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = sequence_folder(tmp.path());
    let mp4 = tmp.path().join("out.mp4");
    let o = common::amcf(&["track", s(&seq), "--render", s(&mp4), "-q"], ".");
    assert!(o.status.success(), "{}", stderr(&o));
    let first = String::from_utf8_lossy(&o.stdout)
        .lines()
        .next()
        .unwrap()
        .to_string();
    // The rendered video, boxes drawn in, tracked from the same initial box, stride 2.
    let o = common::amcf(
        &["track", s(&mp4), "--init", &first, "--stride", "2", "-q"],
        ".",
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 12);
    // A corrupt video is a one-line error naming the file.
    let bad = tmp.path().join("bad.mkv");
    std::fs::write(&bad, vec![0x1a; 4096]).unwrap();
    let o = common::amcf(&["track", s(&bad), "--init", "1,1,10,10"], ".");
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("bad.mkv") && e.lines().count() == 1, "{e}");
}

/// The rows of a result file.
fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn several_targets_give_the_files_of_separate_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = sequence_folder(tmp.path());
    let gt = read(&seq.join("groundtruth_rect.txt"));
    let rows: Vec<&str> = gt.lines().collect();
    // The target from the first tracked frame, a background patch, and the target again from
    // frame 6 (on the --start 2 --stride 2 grid).
    let (a, b, c) = (rows[1], "5,5,30,24", rows[5]);
    let init = tmp.path().join("init.txt");
    std::fs::write(&init, format!("# x,y,w,h[,frame]\n\n{b}\n{c},6\n")).unwrap();
    let out = tmp.path().join("targets");
    let gif = tmp.path().join("targets.gif");
    let common = [
        "--start",
        "2",
        "--stride",
        "2",
        "--preset",
        "robust",
        "--confidence",
        "--state",
    ];
    let mut args = vec![
        "track",
        s(&seq),
        "--init",
        a,
        "--init-file",
        s(&init),
        "-o",
        s(&out),
    ];
    args.extend(["--render", s(&gif), "--threads", "2", "-q"]);
    args.extend(common);
    common::assert_success(&common::amcf(&args, tmp.path()));
    for (id, init, start) in [(1, a, "2"), (2, b, "2"), (3, c, "6")] {
        let mut one = vec!["track", s(&seq), "--init", init, "-q"];
        one.extend(common);
        one[3..7].copy_from_slice(&[init, "-q", "--start", start]);
        let want = common::assert_success(&common::amcf(&one, tmp.path()));
        assert_eq!(
            read(&out.join(format!("target{id}.txt"))),
            want,
            "target {id}"
        );
    }
    assert_eq!(
        read(&out.join("targets.csv")),
        format!("id,first_frame,rows,x,y,w,h\n1,2,12,{a}\n2,2,12,{b}\n3,6,10,{c}\n")
    );
    // Every tracked frame is rendered.
    assert_eq!(gif_frames(&gif).2, 12);
}

#[test]
fn several_targets_reject_what_they_cannot_do() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = sequence_folder(tmp.path());
    let run = |extra: &[&str]| {
        let mut args = vec![
            "track",
            s(&seq),
            "--init",
            "5,5,20,20",
            "--init",
            "40,40,20,20",
        ];
        args.extend(extra);
        common::amcf(&args, tmp.path())
    };
    common::assert_clean_failure(&run(&[]), &["--output DIR"]);
    let out = tmp.path().join("o");
    common::assert_clean_failure(
        &run(&["-o", s(&out), "--stride", "2", "--init-file", "nope.txt"]),
        &["nope.txt"],
    );
    let bad = tmp.path().join("bad.txt");
    for (text, needle) in [
        (
            "1,2,3\n",
            "line 1: expected X,Y,W,H or X,Y,W,H,FRAME, got 3 fields",
        ),
        ("# only a comment\n", "holds no target"),
        ("5,5,20,20,x\n", "not a frame number"),
        ("5,5,20,20,0\n", "frame numbers start at 1"),
        ("5,5,20,20,4\n", "frame 4, which is not tracked"),
        ("5,5,20,20,99\n", "frame 99, which is not tracked"),
    ] {
        std::fs::write(&bad, text).unwrap();
        let mut args = vec!["-o", s(&out), "--init-file", s(&bad), "-q"];
        if text.ends_with(",4\n") {
            args.extend(["--stride", "2"]);
        }
        if text.ends_with(",99\n") {
            args.extend(["--end", "20"]);
        }
        common::assert_clean_failure(&run(&args), &[needle]);
    }
    // A start frame past the end of an open-ended selection.
    std::fs::write(&bad, "5,5,20,20,30\n").unwrap();
    common::assert_clean_failure(
        &run(&["-o", s(&out), "--init-file", s(&bad), "-q"]),
        &["no frame 30"],
    );
    common::assert_clean_failure(
        &run(&["-o", s(&out), "--trace", "t.csv"]),
        &["--trace follows one target"],
    );
}
