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
