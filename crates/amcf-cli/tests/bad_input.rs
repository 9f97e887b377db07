//! Bad input through `amcf track`: every case is either tracked correctly or ends with one
//! `error:` line and a non-zero exit, never a panic or a wrong box (docs/reliability.md,
//! "Bad input checklist").

mod common;

use std::path::Path;

use common::{amcf, assert_clean_failure, assert_success, stderr};

use image::{DynamicImage, ImageBuffer, Luma, LumaA, Rgb, Rgba};

/// Frame `k` of a textured scene with a bright patterned block moving 2 px right per frame,
/// as 8-bit RGB. With `gray` every pixel has r = g = b.
fn scene(k: usize, w: u32, h: u32, gray: bool) -> image::RgbImage {
    let x0 = 30 + 2 * k as u32;
    ImageBuffer::from_fn(w, h, |x, y| {
        let inside = (x0..x0 + 16).contains(&x) && (26..42).contains(&y);
        let v = if inside {
            [230, 60 + (x % 7) as u8 * 20, 40]
        } else {
            let t = (40 + (x * 13 + y * 29) % 37) as u8;
            [t, t.wrapping_add(11), t.wrapping_add(23)]
        };
        if gray {
            let g = ((v[0] as u32 * 3 + v[1] as u32 * 5 + v[2] as u32 * 2) / 10) as u8;
            Rgb([g, g, g])
        } else {
            Rgb(v)
        }
    })
}

/// The ground truth of [`scene`] (1-based OTB rows).
fn scene_gt(n: usize) -> String {
    (0..n)
        .map(|k| format!("{},27,16,16\n", 31 + 2 * k))
        .collect()
}

/// A sequence folder `dir` (img/ with PNG frames, and groundtruth_rect.txt when `gt` is set).
fn write_sequence(dir: &Path, frames: &[DynamicImage], gt: Option<&str>) {
    let img = dir.join("img");
    std::fs::create_dir_all(&img).unwrap();
    for (k, f) in frames.iter().enumerate() {
        f.save_with_format(
            img.join(format!("{:04}.png", k + 1)),
            image::ImageFormat::Png,
        )
        .unwrap();
    }
    if let Some(gt) = gt {
        std::fs::write(dir.join("groundtruth_rect.txt"), gt).unwrap();
    }
}

fn rgb_frames(n: usize, gray: bool) -> Vec<DynamicImage> {
    (0..n)
        .map(|k| DynamicImage::ImageRgb8(scene(k, 96, 72, gray)))
        .collect()
}

#[test]
fn frame_size_changing_mid_sequence_is_a_one_line_error() {
    let t = tempfile::tempdir().unwrap();
    let mut frames = rgb_frames(5, false);
    frames[2] = DynamicImage::ImageRgb8(scene(2, 88, 72, false));
    write_sequence(&t.path().join("resized"), &frames, Some(&scene_gt(5)));
    for prefetch in ["0", "4"] {
        let o = amcf(&["track", "resized", "--prefetch", prefetch], t.path());
        assert_clean_failure(&o, &["frame 3", "frame size changed from 96x72 to 88x72"]);
    }
    // Tracking up to the frame before the change works.
    let out = assert_success(&amcf(&["track", "resized", "--end", "2"], t.path()));
    assert_eq!(out.lines().count(), 2);
}

/// Gray, gray+alpha, RGBA and 16-bit PNG sequences are converted on load and tracked exactly as
/// the 8-bit RGB sequence of the same picture.
#[test]
fn gray_rgba_and_16_bit_png_sequences_track_like_8_bit_rgb() {
    let t = tempfile::tempdir().unwrap();
    let n = 6;
    let gt = scene_gt(n);
    let track = |name: &str, frames: Vec<DynamicImage>| -> String {
        write_sequence(&t.path().join(name), &frames, Some(&gt));
        assert_success(&amcf(&["track", name, "--confidence"], t.path()))
    };
    // Colour pictures.
    let rgb = track("rgb8", rgb_frames(n, false));
    assert_eq!(rgb.lines().count(), n);
    // The tracker follows the block: the last box is within 3 px of the truth.
    let last: Vec<f64> = rgb
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((last[0] - (31 + 2 * (n - 1)) as f64).abs() <= 3.0, "{rgb}");
    let widen = |v: u8| v as u16 * 257;
    let rgb16: Vec<DynamicImage> = (0..n)
        .map(|k| {
            let s = scene(k, 96, 72, false);
            DynamicImage::ImageRgb16(ImageBuffer::from_fn(96, 72, |x, y| {
                Rgb(s.get_pixel(x, y).0.map(widen))
            }))
        })
        .collect();
    assert_eq!(track("rgb16", rgb16), rgb, "16-bit RGB");
    let rgba8: Vec<DynamicImage> = (0..n)
        .map(|k| {
            let s = scene(k, 96, 72, false);
            DynamicImage::ImageRgba8(ImageBuffer::from_fn(96, 72, |x, y| {
                let [r, g, b] = s.get_pixel(x, y).0;
                Rgba([r, g, b, (x * 3) as u8])
            }))
        })
        .collect();
    assert_eq!(track("rgba8", rgba8), rgb, "RGBA");
    let rgba16: Vec<DynamicImage> = (0..n)
        .map(|k| {
            let s = scene(k, 96, 72, false);
            DynamicImage::ImageRgba16(ImageBuffer::from_fn(96, 72, |x, y| {
                let [r, g, b] = s.get_pixel(x, y).0.map(widen);
                Rgba([r, g, b, 65535])
            }))
        })
        .collect();
    assert_eq!(track("rgba16", rgba16), rgb, "16-bit RGBA");

    // Gray pictures: stored as RGB with r = g = b, as 8-bit gray, gray+alpha and 16-bit gray.
    let gray_rgb = track("gray_as_rgb", rgb_frames(n, true));
    let luma = |k: usize| {
        let s = scene(k, 96, 72, true);
        move |x: u32, y: u32| s.get_pixel(x, y).0[0]
    };
    let g8: Vec<DynamicImage> = (0..n)
        .map(|k| {
            let l = luma(k);
            DynamicImage::ImageLuma8(ImageBuffer::from_fn(96, 72, |x, y| Luma([l(x, y)])))
        })
        .collect();
    assert_eq!(track("gray8", g8), gray_rgb, "8-bit gray");
    let ga8: Vec<DynamicImage> = (0..n)
        .map(|k| {
            let l = luma(k);
            DynamicImage::ImageLumaA8(ImageBuffer::from_fn(96, 72, |x, y| LumaA([l(x, y), 128])))
        })
        .collect();
    assert_eq!(track("graya8", ga8), gray_rgb, "gray + alpha");
    let g16: Vec<DynamicImage> = (0..n)
        .map(|k| {
            let l = luma(k);
            DynamicImage::ImageLuma16(ImageBuffer::from_fn(96, 72, |x, y| Luma([widen(l(x, y))])))
        })
        .collect();
    assert_eq!(track("gray16", g16), gray_rgb, "16-bit gray");
}

#[test]
fn ground_truth_blank_lines_nan_rows_and_bad_rows() {
    let t = tempfile::tempdir().unwrap();
    let n = 5;
    let seq = t.path().join("seq");
    write_sequence(&seq, &rgb_frames(n, false), Some(&scene_gt(n)));
    let gt_path = seq.join("groundtruth_rect.txt");
    let set_gt = |text: &str| std::fs::write(&gt_path, text).unwrap();
    let reference = assert_success(&amcf(&["track", "seq"], t.path()));
    assert_eq!(reference.lines().count(), n);

    // Trailing blank lines (and a final line without newline) are fine and change nothing.
    set_gt(&format!("{}\n\n  \n", scene_gt(n)));
    assert_eq!(
        assert_success(&amcf(&["track", "seq"], t.path())),
        reference
    );
    // A blank line between rows is an error at that line.
    let rows: Vec<String> = scene_gt(n).lines().map(str::to_string).collect();
    set_gt(&format!(
        "{}\n{}\n\n{}\n",
        rows[0],
        rows[1],
        rows[2..].join("\n")
    ));
    assert_clean_failure(
        &amcf(&["track", "seq"], t.path()),
        &["groundtruth_rect.txt:3", "blank line"],
    );
    // NaN rows (target absent) after the first frame: tracked, the boxes are the tracker's.
    set_gt(&format!(
        "{}\nNaN,NaN,NaN,NaN\nnan nan nan nan\n{}\n{}\n",
        rows[0], rows[3], rows[4]
    ));
    assert_eq!(
        assert_success(&amcf(&["track", "seq"], t.path())),
        reference
    );
    // A NaN first row gives no initial box: say so; --start on a valid row or --init work.
    set_gt(&format!("NaN,NaN,NaN,NaN\n{}\n", rows[1..].join("\n")));
    assert_clean_failure(
        &amcf(&["track", "seq"], t.path()),
        &["ground truth of frame 1 is NaN", "--init"],
    );
    let from2 = assert_success(&amcf(&["track", "seq", "--start", "2"], t.path()));
    assert_eq!(from2.lines().count(), n - 1);
    assert_eq!(
        assert_success(&amcf(&["track", "seq", "--init", &rows[0]], t.path())),
        reference
    );
    // A partly NaN row, an infinite value, a word, a wrong column count: file and line.
    for (bad, needle) in [
        ("31,NaN,16,16", "NaN"),
        ("31,27,inf,16", "not a finite number"),
        ("31,27,sixteen,16", "`sixteen` is not a number"),
        ("31,27,16", "groundtruth_rect.txt:2"),
        ("31,27,16,16,1", "groundtruth_rect.txt:2"),
        ("31,,16,16", "empty value"),
    ] {
        let first = if bad.contains("NaN") { bad } else { &rows[0] };
        let second = if bad.contains("NaN") { &rows[1] } else { bad };
        set_gt(&format!("{first}\n{second}\n{}\n", rows[2..].join("\n")));
        assert_clean_failure(&amcf(&["track", "seq"], t.path()), &[needle]);
    }
    // An empty ground-truth file, and a --groundtruth that does not exist.
    set_gt("");
    assert_clean_failure(&amcf(&["track", "seq"], t.path()), &["no boxes"]);
    set_gt(&scene_gt(n));
    assert_clean_failure(
        &amcf(&["track", "seq", "--groundtruth", "nothere.txt"], t.path()),
        &["nothere.txt"],
    );
}

/// Real JPEG frames (OTB Couple) with frame 3 damaged in different ways.
#[test]
fn truncated_and_corrupt_jpeg_mid_sequence() {
    let Some(shared) = amcf_testdata::shared_dir() else {
        return;
    };
    let src = shared.join("benchmarks/OTB/sequences/Couple");
    let t = tempfile::tempdir().unwrap();
    let seq = t.path().join("couple");
    std::fs::create_dir_all(seq.join("img")).unwrap();
    let gt: String = std::fs::read_to_string(src.join("groundtruth_rect.txt"))
        .unwrap()
        .lines()
        .take(5)
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(seq.join("groundtruth_rect.txt"), gt).unwrap();
    let jpeg = |k: usize| std::fs::read(src.join(format!("img/{k:06}.jpg"))).unwrap();
    for k in 1..=5 {
        std::fs::write(seq.join(format!("img/{k:06}.jpg")), jpeg(k)).unwrap();
    }
    let good = assert_success(&amcf(&["track", "couple"], t.path()));
    assert_eq!(good.lines().count(), 5);
    let third = jpeg(3);
    let damaged = seq.join("img/000003.jpg");
    for (what, bytes) in [
        ("cut to half", third[..third.len() / 2].to_vec()),
        (
            "cut after the headers",
            third[..700.min(third.len())].to_vec(),
        ),
        ("empty file", Vec::new()),
        ("garbage after the SOI marker", {
            let mut v = b"\xff\xd8\xff\xe0".to_vec();
            v.extend((0..5000u32).map(|i| (i * 7919 % 253) as u8));
            v
        }),
        ("not an image", b"hello".to_vec()),
    ] {
        std::fs::write(&damaged, &bytes).unwrap();
        for prefetch in ["0", "4"] {
            let o = amcf(&["track", "couple", "--prefetch", prefetch], t.path());
            let e = stderr(&o);
            assert!(!o.status.success(), "{what}: accepted");
            assert_clean_failure(&o, &["000003.jpg"]);
            assert!(e.len() < 400, "{what}: {e}");
        }
    }
    // The frames before the damage still track.
    let out = assert_success(&amcf(&["track", "couple", "--end", "2"], t.path()));
    assert_eq!(
        out.lines().collect::<Vec<_>>(),
        good.lines().take(2).collect::<Vec<_>>()
    );
}

#[test]
fn tiny_frames_are_one_line_errors() {
    let t = tempfile::tempdir().unwrap();
    for (w, h) in [(1u32, 1u32), (2, 2), (7, 64), (64, 7)] {
        let name = format!("tiny{w}x{h}");
        let frames: Vec<DynamicImage> = (0..3)
            .map(|k| DynamicImage::ImageRgb8(ImageBuffer::from_pixel(w, h, Rgb([k * 50, 9, 200]))))
            .collect();
        write_sequence(
            &t.path().join(&name),
            &frames,
            Some("1,1,1,1\n1,1,1,1\n1,1,1,1\n"),
        );
        assert_clean_failure(
            &amcf(&["track", &name], t.path()),
            &[&format!("{w}x{h} pixels is too small")],
        );
    }
}

#[test]
fn bad_initial_boxes_are_one_line_errors_and_partly_outside_boxes_track() {
    let t = tempfile::tempdir().unwrap();
    write_sequence(&t.path().join("seq"), &rgb_frames(4, false), None);
    for (init, needle) in [
        ("31,27,0,16", "smaller than one pixel"),
        ("31,27,16,-4", "smaller than one pixel"),
        ("31,27,0.4,16", "smaller than one pixel"),
        ("NaN,27,16,16", "non-finite"),
        ("31,27,inf,16", "non-finite"),
        ("31,27,1e9,1e9", "more than twice"),
        ("1e300,27,16,16", "outside"),
        ("200,27,16,16", "wholly outside"),
        ("-40,27,16,16", "wholly outside"),
        ("31,27,16", "4 numbers"),
        ("31,27,16,16,16", "4 numbers"),
        ("31,27,x,16", "`x` is not a number"),
    ] {
        assert_clean_failure(
            &amcf(&["track", "seq", "--init", init], t.path()),
            &[needle],
        );
    }
    // Partly outside (the centre inside): tracked, every box finite and of positive size.
    for init in ["-5,-5,20,20", "85,60,20,20", "1,1,96,72", "-20,-20,150,110"] {
        let out = assert_success(&amcf(&["track", "seq", "--init", init], t.path()));
        assert_eq!(out.lines().count(), 4, "{init}");
        for line in out.lines() {
            let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
            assert!(v.iter().all(|x| x.is_finite()), "{init}: {line}");
            assert!(v[2] > 0.0 && v[3] > 0.0, "{init}: {line}");
            let (cx, cy) = (v[0] + v[2] / 2.0, v[1] + v[3] / 2.0);
            assert!(
                (0.0..=97.0).contains(&cx) && (0.0..=73.0).contains(&cy),
                "{init}: {line}"
            );
        }
    }
}

#[test]
fn missing_empty_and_imageless_folders_are_one_line_errors() {
    let t = tempfile::tempdir().unwrap();
    assert_clean_failure(&amcf(&["track", "absent"], t.path()), &["absent"]);
    // An empty folder (no img/, no frames).
    std::fs::create_dir_all(t.path().join("bare")).unwrap();
    assert_clean_failure(&amcf(&["track", "bare"], t.path()), &["bare", "img"]);
    // img/ holding no image, only other files.
    std::fs::create_dir_all(t.path().join("noimages/img/sub")).unwrap();
    std::fs::write(t.path().join("noimages/img/readme.txt"), "x").unwrap();
    std::fs::write(t.path().join("noimages/img/frame.bmp"), "x").unwrap();
    assert_clean_failure(&amcf(&["track", "noimages"], t.path()), &["no .jpg"]);
    // The same through eval.
    assert_clean_failure(
        &amcf(&["eval", "noimages", "-q", "--results-dir", "r"], t.path()),
        &["noimages"],
    );
    assert_clean_failure(
        &amcf(&["eval", "bare", "-q", "--results-dir", "r"], t.path()),
        &["bare"],
    );
}
