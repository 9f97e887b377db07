//! What the fuzz targets assert, as plain functions of the input bytes: they panic exactly
//! when the library misbehaves (a panic inside the library, an error of the wrong kind, an
//! `Ok` box that is not finite, not of positive size or far from the frame, a confidence
//! outside `[0, 1]`, a parse that does not read back). Both the cargo-fuzz targets
//! (`fuzz/fuzz_targets/`) and the corpus replay test (`crates/amcf-eval/tests/fuzz_corpus.rs`)
//! call them.

use std::path::Path;

use amcf::{BBox, Error, Frame, MemoryNumerator, Params, PixelFormat, Preset, Tracker, Variant};
use amcf_eval::metrics::{self, Denominator, Protocol};

/// Reads the input a byte at a time; past the end it yields zeros, so every input is usable.
struct Bytes<'a> {
    data: &'a [u8],
    at: usize,
}

impl<'a> Bytes<'a> {
    fn new(data: &'a [u8]) -> Self {
        Bytes { data, at: 0 }
    }

    fn u8(&mut self) -> u8 {
        let v = self.data.get(self.at).copied().unwrap_or(0);
        self.at += 1;
        v
    }

    fn pick<T: Copy>(&mut self, options: &[T]) -> T {
        options[self.u8() as usize % options.len()]
    }

    /// Mostly plausible values, often the nasty ones, sometimes an arbitrary bit pattern.
    fn f64(&mut self) -> f64 {
        match self.u8() % 8 {
            0 => {
                let mut b = [0u8; 8];
                b.iter_mut().for_each(|v| *v = self.u8());
                f64::from_le_bytes(b)
            }
            1 => self.pick(&[
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                0.0,
                -0.0,
                f64::MAX,
                f64::MIN,
                f64::MIN_POSITIVE,
                f64::EPSILON,
                1e18,
                -1e18,
                0.49,
                0.5,
                1.5,
                -0.5,
                4.4e9,
            ]),
            // Quarter-pixel steps around the frame, -64 .. 191.75.
            2..=5 => (self.u8() as f64 - 64.0) + (self.u8() % 4) as f64 / 4.0,
            _ => self.u8() as f64,
        }
    }

    /// The rest of the input.
    fn rest(&self) -> &'a [u8] {
        self.data.get(self.at..).unwrap_or(&[])
    }
}

const FORMATS: [PixelFormat; 4] = [
    PixelFormat::Rgb8,
    PixelFormat::Bgr8,
    PixelFormat::Rgba8,
    PixelFormat::Gray8,
];

/// Parameters from the input: a preset, a Table I variant, the switches, a few structural
/// values, and sometimes one arbitrary learning rate (so that `validate` is exercised too).
fn params(r: &mut Bytes) -> Params {
    let preset = r.pick(&[Preset::Uavdt, Preset::Uav123]);
    let variant = r.pick(&Variant::ALL);
    let mut p = Params::preset(preset).with_variant(variant);
    let flags = r.u8();
    p.report_updated_size = flags & 1 != 0;
    p.keep_centre_in_frame = flags & 2 == 0;
    if flags & 4 != 0 {
        p.memory_numerator = MemoryNumerator::AllGraded;
    }
    if flags & 8 != 0 {
        p.num_scales = r.pick(&[1, 2, 3, 5, 33, 0, 256]);
    }
    if flags & 16 != 0 {
        p.max_num_view = r.pick(&[1, 2, 64, 0, 65]);
    }
    if flags & 32 != 0 {
        p.scale_model_max_area = r.pick(&[1.0, 16.0, 4096.0, 0.0, -1.0, f64::NAN]);
    }
    if flags & 64 != 0 {
        let v = r.f64() as f32;
        match r.u8() % 3 {
            0 => p.learning_rate_cf = v,
            1 => p.merge_factor = v,
            _ => p.lambda1 = v,
        }
    }
    p
}

/// An owned frame buffer described by the input; `Frame::new` decides whether it is valid.
struct FrameSpec {
    width: usize,
    height: usize,
    stride: usize,
    format: PixelFormat,
    data: Vec<u8>,
}

impl FrameSpec {
    fn new(width: usize, height: usize, format: PixelFormat, r: &mut Bytes, pixels: &[u8]) -> Self {
        let row = width * format.bytes_per_pixel();
        let (stride, short) = match r.u8() % 8 {
            0 => (row + 1 + r.u8() as usize % 16, false),
            // A huge stride: rows far apart in a big buffer.
            1 => (row + 4096 + r.u8() as usize * 64, false),
            // Invalid: a stride shorter than a row, or a buffer one byte short.
            2 if row > 0 => (row - 1, false),
            3 => (row, true),
            _ => (row, false),
        };
        let need = if width == 0 || height == 0 {
            0
        } else {
            (height - 1) * stride + row
        };
        let len = if short { need.saturating_sub(1) } else { need };
        let data = (0..len)
            .map(|i| match pixels.len() {
                0 => (i % 251) as u8,
                n => pixels[i % n],
            })
            .collect();
        FrameSpec {
            width,
            height,
            stride,
            format,
            data,
        }
    }

    fn valid(&self) -> bool {
        let row = self.width * self.format.bytes_per_pixel();
        self.width > 0
            && self.height > 0
            && self.stride >= row
            && self.data.len() >= (self.height - 1) * self.stride + row
    }

    fn frame(&self) -> Option<Frame<'_>> {
        let f = Frame::new(
            &self.data,
            self.width,
            self.height,
            self.stride,
            self.format,
        );
        match (&f, self.valid()) {
            (Ok(_), true) => {}
            (Err(Error::InvalidFrame(_)), false) => {}
            _ => panic!(
                "Frame::new({} bytes, {}x{}, stride {}, {:?}) = {f:?}",
                self.data.len(),
                self.width,
                self.height,
                self.stride,
                self.format
            ),
        }
        f.ok()
    }

    /// The same geometry with the pixels moved by `shift` bytes (the scene moves).
    fn shifted(&self, shift: usize) -> FrameSpec {
        let n = self.data.len().max(1);
        FrameSpec {
            data: (0..self.data.len())
                .map(|i| self.data[(i + shift) % n])
                .collect(),
            ..*self
        }
    }
}

/// Checks an `init` result against what the inputs allow, returning whether it succeeded.
fn check_init(t: &mut Tracker, frame: &Frame, b: BBox) -> bool {
    let small = frame.width() < amcf::tracker::MIN_FRAME_SIDE
        || frame.height() < amcf::tracker::MIN_FRAME_SIDE;
    let finite = b.x.is_finite() && b.y.is_finite() && b.width.is_finite() && b.height.is_finite();
    match t.init(frame, b) {
        Ok(()) => {
            assert!(
                !small && finite,
                "init accepted {b:?} on a {}x{} frame",
                frame.width(),
                frame.height()
            );
            assert!(t.is_initialised());
            true
        }
        Err(e) => {
            match &e {
                Error::FrameTooSmall { .. } => assert!(small, "{e}"),
                Error::InvalidBox(_) => assert!(!small, "{e}"),
                other => panic!(
                    "init({b:?}) on a {}x{} frame: unexpected {other:?}",
                    frame.width(),
                    frame.height()
                ),
            }
            assert!(!e.to_string().is_empty());
            assert!(
                !t.is_initialised(),
                "a failed init left the tracker initialised"
            );
            false
        }
    }
}

/// Checks an `Ok` track.
fn check_box(track: &amcf::Track, p: &Params, w: usize, h: usize) {
    let b = track.bbox;
    assert!(
        b.x.is_finite() && b.y.is_finite() && b.width.is_finite() && b.height.is_finite(),
        "non-finite box {b:?}"
    );
    assert!(b.width > 0.0 && b.height > 0.0, "box of no size {b:?}");
    assert!(
        track.confidence.is_finite() && (0.0..=1.0).contains(&track.confidence),
        "confidence {}",
        track.confidence
    );
    let (fw, fh) = (w as f64, h as f64);
    // The initial box may be up to twice the frame and the scale filter grows it by a
    // bounded factor; a box larger than this is wrong.
    assert!(
        b.width <= 4.0 * fw && b.height <= 4.0 * fh,
        "{b:?} on {w}x{h}"
    );
    let (cx, cy) = b.centre();
    if p.keep_centre_in_frame {
        assert!(
            (0.0..=fw).contains(&cx) && (0.0..=fh).contains(&cy),
            "centre ({cx}, {cy}) outside the {w}x{h} frame"
        );
    }
}

/// The track target: see the module doc. Returns the number of frames tracked (`Ok` updates).
pub fn check_track(data: &[u8]) -> usize {
    let mut tracked = 0;
    let mut r = Bytes::new(data);
    let p = params(&mut r);
    let width = r.u8() as usize % 130;
    let height = r.u8() as usize % 130;
    let format = r.pick(&FORMATS);
    let bbox = BBox::new(r.f64(), r.f64(), r.f64(), r.f64());
    let updates = 1 + r.u8() as usize % 4;
    let ops: Vec<(u8, u8)> = (0..updates).map(|_| (r.u8(), r.u8())).collect();
    let spec_bytes = r.u8();
    let pixels = r.rest();
    let mut spec_reader = Bytes::new(std::slice::from_ref(&spec_bytes));
    let spec = FrameSpec::new(width, height, format, &mut spec_reader, pixels);

    let tracker = Tracker::new(p.clone());
    let mut t = match (tracker, p.validate()) {
        (Ok(t), Ok(())) => t,
        (Err(Error::InvalidParams { .. }), Err(_)) => return 0,
        (t, v) => panic!("Tracker::new = {t:?} but validate = {v:?}"),
    };
    // Geometry whose byte count overflows `usize`, on the same small buffer: an error, never an
    // overflow or an out-of-bounds read.
    let bpp = format.bytes_per_pixel();
    for (w, h, s) in [
        (usize::MAX, 1, usize::MAX),
        (1 << 62, 4, 1 << 62),
        (width.max(1), usize::MAX, width.max(1) * bpp),
        (usize::MAX / bpp, 1, 0),
        (width.max(1), 1 << 40, usize::MAX / 2),
    ] {
        let f = Frame::new(&spec.data, w, h, s, format);
        assert!(
            matches!(f, Err(Error::InvalidFrame(_))),
            "{w}x{h} stride {s}: {f:?}"
        );
    }
    let Some(frame) = spec.frame() else {
        return 0;
    };
    let fresh = t.update(&frame);
    assert_eq!(fresh, Err(Error::NotInitialised), "update before init");
    if !check_init(&mut t, &frame, bbox) {
        assert_eq!(t.update(&frame), Err(Error::NotInitialised));
        return 0;
    }
    for (k, &(op, arg)) in ops.iter().enumerate() {
        match op % 8 {
            // A frame of another size (or format): a typed error, and the tracker goes on.
            0 => {
                let (w2, h2) = if arg % 2 == 0 {
                    (width + 1 + arg as usize % 7, height)
                } else {
                    (width, height.saturating_sub(1 + arg as usize % 7).max(1))
                };
                let other = FrameSpec::new(
                    w2,
                    h2,
                    FORMATS[arg as usize % 4],
                    &mut Bytes::new(&[4]),
                    pixels,
                );
                let f2 = other.frame().expect("a tightly packed frame is valid");
                match t.update(&f2) {
                    Err(Error::FrameSizeChanged {
                        expected_width,
                        expected_height,
                        width: gw,
                        height: gh,
                    }) => assert_eq!(
                        (expected_width, expected_height, gw, gh),
                        (width, height, w2, h2)
                    ),
                    other => {
                        panic!("update on a {w2}x{h2} frame after {width}x{height}: {other:?}")
                    }
                }
                assert!(t.is_initialised());
            }
            // Re-initialisation with a new box on the same frame.
            1 => {
                let mut rb = Bytes::new(&data[data.len().saturating_sub(k + 9)..]);
                let b = BBox::new(rb.f64(), rb.f64(), arg as f64 - 8.0, rb.f64());
                if !check_init(&mut t, &frame, b) {
                    return tracked;
                }
            }
            // The same geometry in another pixel format: fine, the size is what matters.
            2 => {
                let other = FrameSpec::new(
                    width,
                    height,
                    FORMATS[arg as usize % 4],
                    &mut Bytes::new(&[4]),
                    pixels,
                );
                let f2 = other.frame().expect("a tightly packed frame is valid");
                let track = t.update(&f2).expect("same-size frame after init");
                check_box(&track, &p, width, height);
                tracked += 1;
            }
            // The scene moves.
            _ => {
                let moved = spec.shifted(arg as usize * (k + 1));
                let f2 = moved.frame().expect("same geometry as a valid frame");
                let track = t.update(&f2).expect("same-size frame after init");
                check_box(&track, &p, width, height);
                assert_eq!(t.bbox(), Some(track.bbox));
                tracked += 1;
            }
        }
    }
    tracked
}

/// Two `f64` that read the same after a write-and-read (NaN is any NaN).
fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// The text target: see the module doc. Returns the number of result rows parsed.
pub fn check_text(data: &[u8]) -> usize {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz/groundtruth_rect.txt");
    let gt = amcf_eval::dataset::parse_groundtruth(&text, path);
    let res = amcf_eval::results::parse_results_with_confidence(&text, path);
    let plain = amcf_eval::results::parse_results(&text, path);
    for e in [gt.as_ref().err(), res.as_ref().err(), plain.as_ref().err()]
        .into_iter()
        .flatten()
    {
        let msg = e.to_string();
        assert!(
            msg.contains("groundtruth_rect.txt"),
            "the error does not name the file: {msg}"
        );
        assert!(!msg.contains('\n'), "a multi-line error: {msg}");
    }
    let _ = amcf_eval::results::FpsLenTable::parse(&text, Path::new("fps_len.json"));

    // Ground truth: exactly the 4-column result rows, and at least one of them.
    match (&gt, &res) {
        (Ok(g), Ok((b, c))) => {
            assert_eq!(g.len(), b.len());
            assert!(!g.is_empty());
            assert!(
                c.iter().all(Option::is_none),
                "a ground truth with 5 columns"
            );
        }
        (Ok(_), Err(e)) => panic!("ground truth parsed but results did not: {e}"),
        (Err(_), _) => {}
    }
    let Ok((boxes, conf)) = res else { return 0 };
    assert_eq!(plain.as_ref().map(Vec::len).ok(), Some(boxes.len()));
    for b in &boxes {
        for v in b.to_array() {
            assert!(!v.is_infinite(), "an infinite value was accepted: {b:?}");
        }
    }

    // Write and read back: the same values.
    let all_conf = conf.iter().all(Option::is_some) && !conf.is_empty();
    let c: Vec<f64> = conf.iter().map(|c| c.unwrap_or(0.0)).collect();
    let written = amcf_eval::results::format_results(&boxes, all_conf.then_some(c.as_slice()))
        .expect("as many confidences as boxes");
    let (back, back_conf) = amcf_eval::results::parse_results_with_confidence(&written, path)
        .unwrap_or_else(|e| panic!("written results do not read back: {e}\n{written}"));
    assert_eq!(back.len(), boxes.len());
    for (a, b) in boxes.iter().zip(&back) {
        let same_box = a
            .to_array()
            .iter()
            .zip(b.to_array())
            .all(|(&x, y)| same(x, y));
        assert!(same_box, "{a:?} was read back as {b:?}");
    }
    if all_conf {
        for (a, b) in c.iter().zip(&back_conf) {
            assert!(same(*a, b.expect("a written confidence")), "{a} -> {b:?}");
        }
    }

    // Scoring the boxes against themselves (and against a shifted copy): no panic, and the
    // figures are fractions.
    if boxes.len() <= 4096 {
        let shifted: Vec<metrics::BBox> = boxes
            .iter()
            .map(|b| metrics::BBox::new(b.x + 3.0, b.y - 2.0, b.w, b.h))
            .collect();
        for protocol in [Protocol::OtbMatlab, Protocol::Got10k] {
            for denominator in [
                Denominator::AnnotationRows,
                Denominator::ResultLen(boxes.len() + 1),
            ] {
                for results in [&boxes, &shifted] {
                    if let Ok(s) = metrics::score_sequence(results, &boxes, protocol, denominator) {
                        for v in [s.precision_20, s.auc, s.success_50]
                            .iter()
                            .chain(&s.precision_curve)
                            .chain(&s.success_curve)
                        {
                            assert!(
                                v.is_finite() && (0.0..=1.0).contains(v),
                                "score {v} of {protocol:?} {denominator:?}"
                            );
                        }
                    }
                }
            }
        }
    }
    boxes.len()
}
