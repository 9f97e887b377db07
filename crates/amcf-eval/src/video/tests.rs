//! Tests of the render outputs: GIF and PNG sinks, the render thread and the video writer.

use super::*;

use amcf::PixelFormat;

use crate::render::Overlay;

use amcf_testdata::TestDir;

/// A 64x48 frame with a moving bright square.
fn frame(k: usize) -> RgbFrame {
    let mut f = RgbFrame::filled(64, 48, [30, 60, 90]);
    f.fill_rect(
        4 + 3 * k as i64,
        10,
        20 + 3 * k as i64,
        26,
        [250, 250, 250],
        1.0,
    );
    f
}

#[test]
fn render_kind_by_extension() {
    assert_eq!(RenderKind::of(Path::new("a.MP4")), RenderKind::Video);
    assert_eq!(RenderKind::of(Path::new("a.mkv")), RenderKind::Video);
    assert_eq!(RenderKind::of(Path::new("a.avi")), RenderKind::Video);
    assert_eq!(RenderKind::of(Path::new("a.gif")), RenderKind::Gif);
    assert_eq!(RenderKind::of(Path::new("frames")), RenderKind::PngFolder);
    assert_eq!(RenderKind::of(Path::new("out.d")), RenderKind::PngFolder);
}

#[test]
fn gif_sink_writes_a_decodable_animation() {
    let tmp = TestDir::new("video-gif");
    let path = tmp.join("out.gif");
    let mut sink = FrameSink::create(&path, 64, 48, 10.0).unwrap();
    for k in 0..5 {
        sink.push(k + 1, &frame(k)).unwrap();
    }
    sink.finish().unwrap();
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&path).unwrap()).unwrap();
    assert_eq!((dec.width(), dec.height()), (64, 48));
    let mut n = 0;
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!(f.delay, 10, "10 fps is 10 hundredths of a second");
        // The square is where frame n drew it: white at its centre, background outside.
        let px = |x: usize, y: usize| &f.buffer[(y * 64 + x) * 4..][..3];
        let cx = 12 + 3 * n;
        assert!(px(cx, 18).iter().all(|&v| v > 230), "{:?}", px(cx, 18));
        assert!(px(60, 40)[2] > 70 && px(60, 40)[0] < 50, "{:?}", px(60, 40));
        n += 1;
    }
    assert_eq!(n, 5);
}

#[test]
fn png_sink_names_frames_by_number() {
    let tmp = TestDir::new("video-png");
    let dir = tmp.join("frames");
    let mut sink = FrameSink::create(&dir, 64, 48, 25.0).unwrap();
    for (k, number) in [1usize, 4, 7].iter().enumerate() {
        sink.push(*number, &frame(k)).unwrap();
    }
    sink.finish().unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["000001.png", "000004.png", "000007.png"]);
    let back = crate::dataset::load_frame(&dir.join("000004.png")).unwrap();
    assert_eq!(back.format(), PixelFormat::Rgb8);
    assert_eq!(back.data(), frame(1).data.as_slice());
}

#[test]
fn render_thread_writes_what_was_pushed_and_reports_errors() {
    let tmp = TestDir::new("video-thread");
    let dir = tmp.join("frames");
    let mut r = RenderThread::spawn(&dir, 10.0, 1).unwrap();
    let blank = |v: u8| OwnedFrame::new(64, 48, PixelFormat::Gray8, vec![v; 64 * 48]).unwrap();
    for n in [2, 3, 5] {
        let ov = Overlay {
            frame: n,
            ..Overlay::default()
        };
        r.push(n, blank(10 * n as u8), ov).unwrap();
    }
    r.finish().unwrap();
    for n in [2, 3, 5] {
        let f = crate::dataset::load_frame(&dir.join(format!("{n:06}.png"))).unwrap();
        // Away from the label, the frame's own gray.
        assert_eq!(&f.data()[(47 * 64 + 63) * 3..][..3], &[10 * n as u8; 3]);
    }
    assert!(!dir.join("000001.png").exists());
    // A sink that cannot be created: the error comes back from `push` or `finish`.
    std::fs::write(tmp.join("file"), b"").unwrap();
    let mut r = RenderThread::spawn(&tmp.join("file"), 10.0, 1).unwrap();
    let mut result = Ok(());
    for n in 1..=4 {
        result = r.push(n, blank(0), Overlay::default());
        if result.is_err() {
            break;
        }
    }
    let e = result.and_then(|()| r.finish()).unwrap_err();
    assert!(matches!(e, EvalError::Io { .. }), "{e}");
}

#[test]
fn annotate_draws_on_rgb_and_gray() {
    let ov = Overlay {
        frame: 3,
        truth: None,
        track: Some([101.0, 101.0, 40.0, 40.0]),
        confidence: Some(0.5),
        state: None,
    };
    let rgb = OwnedFrame::new(320, 240, PixelFormat::Rgb8, vec![0; 320 * 240 * 3]).unwrap();
    let gray = OwnedFrame::new(320, 240, PixelFormat::Gray8, vec![0; 320 * 240]).unwrap();
    let a = annotate(rgb, &ov);
    let b = annotate(gray, &ov);
    assert_eq!(a, b);
    // The box's top-left pixel (1-based 101 -> 0-based 100) is the tracker's red, its
    // inside untouched; the label is drawn somewhere.
    assert_eq!(a.pixel(100, 100), Some(crate::render::TRACK_COLOUR));
    assert_eq!(a.pixel(120, 120), Some([0, 0, 0]));
    assert!(a.data.contains(&255));
}

#[cfg(not(feature = "video"))]
#[test]
fn video_output_without_the_feature_is_a_clean_error() {
    assert!(matches!(
        RenderKind::supported(Path::new("x.mkv")),
        Err(EvalError::VideoUnsupported { .. })
    ));
    assert_eq!(
        RenderKind::supported(Path::new("x.gif")).unwrap(),
        RenderKind::Gif
    );
    let tmp = TestDir::new("video-nofeature");
    let e = FrameSink::create(&tmp.join("out.mp4"), 64, 48, 25.0)
        .err()
        .unwrap();
    assert!(matches!(e, EvalError::VideoUnsupported { .. }), "{e}");
}

#[cfg(feature = "video")]
#[test]
fn video_writer_output_reads_back() {
    use crate::frames::FrameSelection;
    let tmp = TestDir::new("video-mp4");
    for ext in ["mp4", "mkv", "avi"] {
        let path = tmp.join(format!("out.{ext}"));
        // Odd width: the last column is dropped.
        let mut sink = FrameSink::create(&path, 65, 48, 10.0).unwrap();
        let frames: Vec<RgbFrame> = (0..12)
            .map(|k| {
                let f = frame(k);
                let mut wide = RgbFrame::filled(65, 48, [0, 0, 0]);
                for y in 0..48 {
                    wide.data[y * 65 * 3..][..64 * 3]
                        .copy_from_slice(&f.data[y * 64 * 3..][..64 * 3]);
                }
                wide
            })
            .collect();
        for (k, f) in frames.iter().enumerate() {
            sink.push(k + 1, f).unwrap();
        }
        sink.finish().unwrap();
        let info = probe(&path).unwrap();
        assert_eq!((info.width, info.height), (64, 48), "{ext}");
        let r = info.frame_rate.unwrap();
        assert!((r - 10.0).abs() < 1e-6, "{ext}: {r}");
        let back: Vec<SourceFrameData> = VideoSource::open(&path, FrameSelection::ALL)
            .unwrap()
            .map(|f| {
                let f = f.unwrap();
                (f.number, f.frame.data().to_vec())
            })
            .collect();
        assert_eq!(back.len(), 12, "{ext}");
        for (k, (n, data)) in back.iter().enumerate() {
            assert_eq!(*n, k + 1);
            let want = frame(k);
            let mad = data
                .iter()
                .zip(&want.data)
                .map(|(&a, &b)| a.abs_diff(b) as f64)
                .sum::<f64>()
                / data.len() as f64;
            assert!(mad < 4.0, "{ext} frame {n}: mean abs diff {mad}");
        }
        // start/end/stride on a video.
        let sel = FrameSelection::new(3, Some(10), 3).unwrap();
        let picked: Vec<usize> = VideoSource::open(&path, sel)
            .unwrap()
            .map(|f| f.unwrap().number)
            .collect();
        assert_eq!(picked, [3, 6, 9]);
        let sel = FrameSelection::new(13, None, 1).unwrap();
        let items: Vec<_> = VideoSource::open(&path, sel).unwrap().collect();
        assert!(
            matches!(items.as_slice(), [Err(EvalError::Selection(_))]),
            "{items:?}"
        );
    }
}

#[cfg(feature = "video")]
type SourceFrameData = (usize, Vec<u8>);

#[cfg(feature = "video")]
#[test]
fn garbage_and_truncated_videos_are_clean_errors() {
    use crate::frames::FrameSelection;
    let tmp = TestDir::new("video-corrupt");
    let junk = tmp.join("junk.mp4");
    std::fs::write(&junk, vec![0x5a; 10_000]).unwrap();
    let e = probe(&junk).unwrap_err();
    assert!(matches!(e, EvalError::Video { .. }), "{e}");
    assert!(e.to_string().contains("junk.mp4"), "{e}");
    let empty = tmp.join("empty.mkv");
    std::fs::write(&empty, b"").unwrap();
    assert!(matches!(probe(&empty), Err(EvalError::Video { .. })));
    // A real clip cut in half (the MP4 index is at the end, so it cannot even be opened),
    // and an MKV cut in half (opens, decodes what is there).
    for ext in ["mp4", "mkv"] {
        let path = tmp.join(format!("whole.{ext}"));
        let mut sink = FrameSink::create(&path, 64, 48, 10.0).unwrap();
        for k in 0..12 {
            sink.push(k + 1, &frame(k)).unwrap();
        }
        sink.finish().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let cut = tmp.join(format!("cut.{ext}"));
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        match VideoSource::open(&cut, FrameSelection::ALL) {
            Err(e) => assert!(matches!(e, EvalError::Video { .. }), "{e}"),
            Ok(src) => {
                let items: Vec<_> = src.collect();
                assert!(
                    items.len() < 12,
                    "{ext}: {} frames from half a file",
                    items.len()
                );
                for it in &items {
                    if let Err(e) = it {
                        assert!(matches!(e, EvalError::Video { .. }), "{e}");
                    }
                }
            }
        }
    }
}
