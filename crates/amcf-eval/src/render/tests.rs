//! Tests of drawing and writing frames: boxes, text, labels, PNG and GIF.

use super::*;

fn test_dir(name: &str) -> amcf_testdata::TestDir {
    amcf_testdata::TestDir::new(&format!("render-{name}"))
}

const RED: Colour = [255, 0, 0];

fn is(img: &RgbFrame, x: usize, y: usize, c: Colour) -> bool {
    img.pixel(x, y) == Some(c)
}

#[test]
fn one_pixel_box_draws_the_boxes_own_border_pixels() {
    let mut img = RgbFrame::new(10, 10);
    // OTB [3, 3, 4, 4] covers 0-based pixels 2..=5 in x and y.
    draw_box(&mut img, [3.0, 3.0, 4.0, 4.0], RED, 1);
    for (x, y) in [(2, 2), (5, 2), (2, 5), (5, 5), (3, 2), (2, 4)] {
        assert!(is(&img, x, y, RED), "({x},{y}) on the border");
    }
    for (x, y) in [(3, 3), (4, 4), (1, 2), (6, 2), (2, 1), (2, 6)] {
        assert!(is(&img, x, y, [0, 0, 0]), "({x},{y}) off the border");
    }
    let count = img.data.chunks(3).filter(|p| p == &RED).count();
    assert_eq!(count, 12, "perimeter of a 4x4 square");
}

#[test]
fn thick_box_is_centred_on_the_edge_and_clipped() {
    let mut img = RgbFrame::new(20, 20);
    draw_box(&mut img, [6.0, 6.0, 8.0, 8.0], RED, 3); // pixels 5..=12
    assert!(is(&img, 4, 4, RED) && is(&img, 6, 6, RED) && is(&img, 13, 13, RED));
    assert!(is(&img, 7, 7, [0, 0, 0]) && is(&img, 3, 8, [0, 0, 0]) && is(&img, 14, 8, [0, 0, 0]));
    // Partly outside, huge, NaN: clipped or ignored, never a panic.
    draw_box(&mut img, [-5.0, 15.0, 30.0, 30.0], RED, 2);
    draw_box(&mut img, [f64::NAN, 1.0, 3.0, 3.0], RED, 2);
    draw_box(&mut img, [1.0, 1.0, -3.0, 3.0], RED, 2);
    draw_box(&mut img, [1e300, -1e300, 1e300, 1e300], RED, 2);
    assert!(is(&img, 0, 14, RED), "clipped top edge of the outside box");
}

#[test]
fn text_draws_ink_inside_its_measured_box() {
    let mut img = RgbFrame::new(200, 40);
    let (tw, th) = text_size("#123  conf 0.87", 20.0);
    assert!(tw > 100 && tw < 190 && th > 15 && th < 30, "{tw}x{th}");
    let drawn = draw_text(&mut img, 5, 5, "#123  conf 0.87", 20.0, [255, 255, 255]);
    assert_eq!(drawn, tw);
    let mut inside = 0;
    for y in 0..40 {
        for x in 0..200 {
            if img.pixel(x, y).is_some_and(|p| p[0] > 128) {
                assert!((5..5 + tw as usize + 1).contains(&x), "ink at x={x}");
                assert!((5..5 + th as usize + 1).contains(&y), "ink at y={y}");
                inside += 1;
            }
        }
    }
    assert!(inside > 200, "{inside} bright pixels");
    assert!(text_size("#1", 20.0).0 < tw);
}

#[test]
fn label_stays_inside_the_frame() {
    let mut img = RgbFrame::new(120, 40);
    let b = draw_label(
        &mut img,
        100,
        30,
        "#7  conf 0.50",
        14.0,
        [255; 3],
        [0, 0, 90],
    );
    assert!(b[0] >= 0 && b[1] >= 0 && b[2] <= 120 && b[3] <= 40, "{b:?}");
    draw_overlay(
        &mut img,
        &Overlay {
            frame: 7,
            truth: Some([10.0, 10.0, 20.0, 20.0]),
            track: None,
            confidence: Some(0.5),
            state: None,
        },
    );
}

#[test]
fn overlay_label_avoids_the_boxes() {
    let mut img = RgbFrame::new(200, 150);
    // A box in the top-left corner pushes the label to the top-right.
    let o = Overlay {
        frame: 12,
        truth: Some([3.0, 3.0, 40.0, 30.0]),
        track: None,
        confidence: None,
        state: None,
    };
    draw_overlay(&mut img, &o);
    let white_right = (100..200).any(|x| (0..30).any(|y| img.pixel(x, y) == Some([255; 3])));
    let black_left = (45..60).all(|x| img.pixel(x, 10) == Some([0; 3]));
    assert!(white_right && black_left, "label text drawn top-right only");
    assert!(img.pixel(2, 2) == Some(TRUTH_COLOUR), "box drawn");
}

#[test]
fn targets_are_drawn_in_their_state_colours_with_their_ids() {
    let mut img = RgbFrame::new(200, 150);
    let mark = |id, x: f64, state| TargetMark {
        id,
        track: [x, 60.0, 30.0, 40.0],
        confidence: 0.5,
        state,
    };
    let o = TargetsOverlay {
        frame: 7,
        // The first target sits in the top-left corner: the frame label moves away from it.
        targets: vec![
            TargetMark {
                track: [3.0, 3.0, 40.0, 30.0],
                ..mark(1, 0.0, TrackState::Tracking)
            },
            mark(2, 80.0, TrackState::Uncertain),
            mark(3, 150.0, TrackState::Lost),
        ],
    };
    draw_targets(&mut img, &o);
    assert!(is(&img, 2, 20, TRACK_COLOUR), "tracking box");
    assert!(is(&img, 79, 80, UNCERTAIN_COLOUR), "uncertain box");
    assert!(is(&img, 149, 80, LOST_COLOUR), "lost box");
    // Each label sits on its box's top edge: its background is the box's colour at 80 % over the
    // black frame, its text white.
    let near = |p: Option<Colour>, c: Colour| {
        p.is_some_and(|p| (0..3).all(|k| (p[k] as f32 - 0.8 * c[k] as f32).abs() <= 1.0))
    };
    for (x0, colour) in [(79, UNCERTAIN_COLOUR), (149, LOST_COLOUR)] {
        let region = || (x0..x0 + 25).flat_map(|x| (40..59).map(move |y| (x, y)));
        assert!(
            region().any(|(x, y)| near(img.pixel(x, y), colour)),
            "label of box at {x0}"
        );
        assert!(
            region().any(|(x, y)| is(&img, x, y, [255; 3])),
            "text of box at {x0}"
        );
    }
    // "#7" is drawn top-right, not over the first box.
    let white_top_right = (150..200).any(|x| (0..30).any(|y| is(&img, x, y, [255; 3])));
    assert!(white_top_right, "frame label in the top-right corner");
    assert!(
        (10..40).all(|x| !is(&img, x, 15, [255; 3])),
        "nothing over the first box"
    );
}

fn decode_png(path: &Path) -> RgbFrame {
    let bytes = std::fs::read(path).expect("PNG written");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("frame");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    RgbFrame::from_raw(info.width as usize, info.height as usize, buf).expect("size")
}

fn gradient(w: usize, h: usize, k: usize) -> RgbFrame {
    let mut f = RgbFrame::new(w, h);
    for y in 0..h {
        for x in 0..w {
            f.put_pixel(
                x as i64,
                y as i64,
                [(x * 4) as u8, (y * 4) as u8, (k * 40) as u8],
            );
        }
    }
    f
}

#[test]
fn png_round_trips_exactly_and_frames_are_numbered_from_one() {
    let dir = test_dir("png");
    let f = gradient(33, 17, 1);
    write_png(&f, &dir.join("one.png")).expect("write");
    assert_eq!(decode_png(&dir.join("one.png")), f);

    let frames: Vec<RgbFrame> = (0..3).map(|k| gradient(16, 8, k)).collect();
    let paths = write_png_frames(&frames, &dir.join("seq")).expect("write");
    assert_eq!(paths.len(), 3);
    assert!(paths[0].ends_with("seq/0001.png") && paths[2].ends_with("seq/0003.png"));
    assert_eq!(decode_png(&paths[2]), frames[2]);
    assert!(write_png(&RgbFrame::new(0, 4), &dir.join("empty.png")).is_err());
}

#[test]
fn gif_has_every_frame_with_delay_size_and_colours() {
    let dir = test_dir("gif");
    let mut frames: Vec<RgbFrame> = (0..6).map(|k| gradient(40, 30, k)).collect();
    frames[0] = RgbFrame::filled(40, 30, [200, 30, 30]);
    let opts = GifOptions {
        frame_delay_ms: 50,
        downscale: 2,
        ..GifOptions::default()
    };
    let path = dir.join("a.gif");
    write_gif(&frames, &path, opts).expect("write");

    let file = std::fs::File::open(&path).expect("GIF written");
    let mut o = gif::DecodeOptions::new();
    o.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = o.read_info(file).expect("GIF header");
    assert_eq!((dec.width(), dec.height()), (20, 15));
    let mut count = 0;
    while let Some(fr) = dec.read_next_frame().expect("frame") {
        assert_eq!(fr.delay, 5);
        if count == 0 {
            let p = &fr.buffer[..4];
            assert!(
                p[0].abs_diff(200) < 8 && p[1].abs_diff(30) < 8 && p[2].abs_diff(30) < 8,
                "{p:?}"
            );
        }
        count += 1;
    }
    assert_eq!(count, 6);

    let mut w =
        GifWriter::create(&dir.join("b.gif"), 40, 30, GifOptions::default()).expect("create");
    assert!(
        w.push(&RgbFrame::new(41, 30)).is_err(),
        "size mismatch is an error"
    );
    let bad = GifOptions {
        quantizer_speed: 0,
        ..GifOptions::default()
    };
    assert!(GifWriter::create(&dir.join("c.gif"), 40, 30, bad).is_err());
    assert!(write_gif(&[], &dir.join("d.gif"), GifOptions::default()).is_err());
}

#[test]
fn downscale_averages_blocks_and_drops_the_remainder() {
    let mut f = RgbFrame::new(5, 3);
    f.put_pixel(0, 0, [10, 0, 0]);
    f.put_pixel(1, 0, [20, 0, 0]);
    f.put_pixel(0, 1, [30, 0, 0]);
    f.put_pixel(1, 1, [41, 0, 8]);
    let mut out = RgbFrame::new(0, 0);
    f.downscale_into(2, &mut out);
    assert_eq!((out.width, out.height), (2, 1));
    assert_eq!(out.pixel(0, 0), Some([25, 0, 2])); // (10+20+30+41)/4 = 25.25; 8/4 = 2
}

#[test]
fn from_frame_converts_bgr_and_gray() {
    let bgr = [1u8, 2, 3, 4, 5, 6];
    let f = amcf::Frame::new(&bgr, 2, 1, 6, amcf::PixelFormat::Bgr8).expect("frame");
    assert_eq!(RgbFrame::from_frame(&f).data, [3, 2, 1, 6, 5, 4]);
    let g = [9u8, 7, 0, 5, 6, 0]; // stride 3, 2 rows
    let f = amcf::Frame::new(&g, 2, 2, 3, amcf::PixelFormat::Gray8).expect("frame");
    assert_eq!(
        RgbFrame::from_frame(&f).data,
        [9, 9, 9, 7, 7, 7, 5, 5, 5, 6, 6, 6]
    );
    let rgb = RgbFrame::from_raw(2, 1, vec![1, 2, 3, 4, 5, 6]).expect("size");
    assert_eq!(rgb.as_frame().expect("view").width(), 2);
    assert!(RgbFrame::from_raw(2, 2, vec![0; 5]).is_err());
}
