//! Drawing tracking results onto frames and writing them as an animated GIF or a folder of PNGs.
//!
//! Boxes use the OTB convention of the benchmarks and results files (the external
//! ../shared/docs/evaluation-protocol.md §2): `[x, y, w, h]`, 1-based, so the pixel with 0-based
//! column `c` spans `x` in `[c + 1, c + 2)`. Text uses DejaVu Sans Bold embedded in the binary
//! (crate `dejavu`), rasterised with `ab_glyph`.

use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, ScaleFont};
use amcf::{PixelFormat, TrackState};

use crate::dataset::OwnedFrame;

/// An RGB colour.
pub type Colour = [u8; 3];

/// Colour of ground-truth boxes in [`draw_overlay`].
pub const TRUTH_COLOUR: Colour = [40, 220, 60];
/// Colour of the tracker's boxes in [`draw_overlay`].
pub const TRACK_COLOUR: Colour = [235, 40, 40];
/// Colour of the tracker's box when its state is `uncertain`.
pub const UNCERTAIN_COLOUR: Colour = [255, 160, 0];
/// Colour of the tracker's box when its state is `lost`.
pub const LOST_COLOUR: Colour = [128, 128, 128];

/// An owned RGB image, row-major, 3 interleaved bytes per pixel, no padding.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbFrame {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height * 3` bytes, R, G, B.
    pub data: Vec<u8>,
}

/// Why a frame could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// Sizes or options that cannot be used.
    #[error("invalid render input: {0}")]
    InvalidInput(String),
    /// Reading or writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// GIF encoding failed.
    #[error("GIF encoding failed: {0}")]
    Gif(String),
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RenderError + '_ {
    move |source| RenderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl RgbFrame {
    /// A black frame.
    pub fn new(width: usize, height: usize) -> Self {
        Self::filled(width, height, [0, 0, 0])
    }

    /// A frame filled with one colour.
    pub fn filled(width: usize, height: usize, colour: Colour) -> Self {
        let mut data = Vec::with_capacity(width * height * 3);
        for _ in 0..width * height {
            data.extend_from_slice(&colour);
        }
        Self {
            width,
            height,
            data,
        }
    }

    /// Wraps RGB bytes; fails when `data.len() != width * height * 3`.
    pub fn from_raw(width: usize, height: usize, data: Vec<u8>) -> Result<Self, RenderError> {
        match width.checked_mul(height).and_then(|n| n.checked_mul(3)) {
            Some(n) if n == data.len() => Ok(Self {
                width,
                height,
                data,
            }),
            _ => Err(RenderError::InvalidInput(format!(
                "{} bytes for a {width}x{height} RGB frame",
                data.len()
            ))),
        }
    }

    /// Copies any tracker frame (RGB, BGR, RGBA or gray) into an RGB frame.
    pub fn from_frame(frame: &amcf::Frame<'_>) -> Self {
        let (w, h) = (frame.width(), frame.height());
        let bpp = frame.format().bytes_per_pixel();
        let mut data = Vec::with_capacity(w * h * 3);
        for y in 0..h {
            let row = &frame.data()[y * frame.stride()..y * frame.stride() + w * bpp];
            for px in row.chunks_exact(bpp) {
                let rgb = match frame.format() {
                    amcf::PixelFormat::Rgb8 | amcf::PixelFormat::Rgba8 => [px[0], px[1], px[2]],
                    amcf::PixelFormat::Bgr8 => [px[2], px[1], px[0]],
                    amcf::PixelFormat::Gray8 => [px[0]; 3],
                };
                data.extend_from_slice(&rgb);
            }
        }
        Self {
            width: w,
            height: h,
            data,
        }
    }

    /// Borrows this frame as the tracker's input view (fails only for an empty frame).
    pub fn as_frame(&self) -> amcf::Result<amcf::Frame<'_>> {
        amcf::Frame::rgb(&self.data, self.width, self.height)
    }

    /// The pixel at 0-based `(x, y)`, or `None` outside the frame.
    pub fn pixel(&self, x: usize, y: usize) -> Option<Colour> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y * self.width + x) * 3;
        Some([self.data[i], self.data[i + 1], self.data[i + 2]])
    }

    /// Sets the pixel at 0-based `(x, y)`; outside the frame does nothing.
    pub fn put_pixel(&mut self, x: i64, y: i64, colour: Colour) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let i = (y as usize * self.width + x as usize) * 3;
        self.data[i..i + 3].copy_from_slice(&colour);
    }

    /// Mixes `colour` into the pixel at `(x, y)` with opacity `alpha` in [0, 1]; clipped.
    pub fn blend_pixel(&mut self, x: i64, y: i64, colour: Colour, alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let i = (y as usize * self.width + x as usize) * 3;
        for (d, &c) in self.data[i..i + 3].iter_mut().zip(&colour) {
            *d = (*d as f32 + (c as f32 - *d as f32) * a).round() as u8;
        }
    }

    /// Fills the half-open pixel rectangle `[x0, x1) x [y0, y1)` with `colour` at opacity
    /// `alpha`, clipped to the frame.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, colour: Colour, alpha: f32) {
        let (x0, x1) = (x0.max(0), x1.min(self.width as i64));
        let (y0, y1) = (y0.max(0), y1.min(self.height as i64));
        for y in y0..y1 {
            for x in x0..x1 {
                if alpha >= 1.0 {
                    self.put_pixel(x, y, colour);
                } else {
                    self.blend_pixel(x, y, colour, alpha);
                }
            }
        }
    }

    /// An integer-factor box-filtered copy (`factor` 1 copies); the remainder rows/columns are
    /// dropped. Reuses `out`'s allocation.
    pub fn downscale_into(&self, factor: usize, out: &mut RgbFrame) {
        let f = factor.max(1);
        let (w, h) = (self.width / f, self.height / f);
        out.width = w;
        out.height = h;
        out.data.clear();
        out.data.resize(w * h * 3, 0);
        let n = (f * f) as u32;
        for oy in 0..h {
            for ox in 0..w {
                let mut acc = [0u32; 3];
                for y in oy * f..oy * f + f {
                    let row = &self.data[(y * self.width + ox * f) * 3..];
                    for px in row[..f * 3].chunks_exact(3) {
                        acc[0] += px[0] as u32;
                        acc[1] += px[1] as u32;
                        acc[2] += px[2] as u32;
                    }
                }
                let o = (oy * w + ox) * 3;
                for (d, a) in out.data[o..o + 3].iter_mut().zip(acc) {
                    *d = ((a + n / 2) / n) as u8;
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Boxes

/// Pixel edges `[left, right)` of a 1-based OTB interval `(x, w)`, or `None` if not drawable.
fn pixel_span(x: f64, w: f64) -> Option<(i64, i64)> {
    if !x.is_finite() || !w.is_finite() || w <= 0.0 {
        return None;
    }
    // Far outside any frame either way; keeps the integer arithmetic below from overflowing.
    const FAR: f64 = (1u64 << 40) as f64;
    let lo = (x - 1.0).round().clamp(-FAR, FAR);
    let hi = (x - 1.0 + w).round().clamp(-FAR, FAR).max(lo + 1.0);
    Some((lo as i64, hi as i64))
}

/// Draws the outline of the OTB box `[x, y, w, h]` (1-based), `thickness` pixels wide and
/// centred on the box edge (1 px draws the box's own border pixels); clipped to the frame.
/// Boxes with NaN or non-positive sizes draw nothing.
pub fn draw_box(img: &mut RgbFrame, bbox: [f64; 4], colour: Colour, thickness: u32) {
    let (Some((x0, x1)), Some((y0, y1))) =
        (pixel_span(bbox[0], bbox[2]), pixel_span(bbox[1], bbox[3]))
    else {
        return;
    };
    let t = thickness.max(1) as i64;
    let (ox0, oy0, ox1, oy1) = (x0 - t / 2, y0 - t / 2, x1 + t / 2, y1 + t / 2);
    let (ix0, iy0, ix1, iy1) = (ox0 + t, oy0 + t, ox1 - t, oy1 - t);
    // Top and bottom bands span the full width; left and right bands fill the rows between.
    img.fill_rect(ox0, oy0, ox1, iy0.min(oy1), colour, 1.0);
    img.fill_rect(ox0, iy1.max(iy0), ox1, oy1, colour, 1.0);
    img.fill_rect(ox0, iy0, ix0.min(ox1), iy1, colour, 1.0);
    img.fill_rect(ix1.max(ix0), iy0, ox1, iy1, colour, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Text

/// The embedded label font, parsed once.
fn label_font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(dejavu::sans::bold()).ok())
        .as_ref()
}

/// Width and height in pixels of `text` drawn at `px` pixels per em by [`draw_text`].
pub fn text_size(text: &str, px: f32) -> (u32, u32) {
    let Some(font) = label_font() else {
        return (0, 0);
    };
    let font = font.as_scaled(px.max(1.0));
    let mut width = 0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            width += font.kern(p, id);
        }
        width += font.h_advance(id);
        prev = Some(id);
    }
    let height = font.ascent() - font.descent();
    (width.ceil().max(0.0) as u32, height.ceil().max(0.0) as u32)
}

/// Draws `text` with its top-left corner at pixel `(x, y)`, `px` pixels per em, anti-aliased;
/// clipped to the frame. Returns the drawn width in pixels.
pub fn draw_text(img: &mut RgbFrame, x: i64, y: i64, text: &str, px: f32, colour: Colour) -> u32 {
    let Some(font) = label_font() else {
        return 0;
    };
    let font = font.as_scaled(px.max(1.0));
    let baseline = y as f32 + font.ascent();
    let mut caret = x as f32;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            caret += font.kern(p, id);
        }
        let glyph = id.with_scale_and_position(font.scale(), ab_glyph::point(caret, baseline));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (bx, by) = (b.min.x as i64, b.min.y as i64);
            outline
                .draw(|gx, gy, cov| img.blend_pixel(bx + gx as i64, by + gy as i64, colour, cov));
        }
        caret += font.h_advance(id);
        prev = Some(id);
    }
    (caret - x as f32).ceil().max(0.0) as u32
}

/// Draws `text` on a filled background box with its top-left corner near `(x, y)`, moved as
/// needed to stay inside the frame; returns the background box `[x0, y0, x1, y1)` in pixels.
pub fn draw_label(
    img: &mut RgbFrame,
    x: i64,
    y: i64,
    text: &str,
    px: f32,
    fg: Colour,
    bg: Colour,
) -> [i64; 4] {
    let pad = (px * 0.25).ceil() as i64;
    let (tw, th) = text_size(text, px);
    let (bw, bh) = (tw as i64 + 2 * pad, th as i64 + 2 * pad);
    let x0 = x.min(img.width as i64 - bw).max(0);
    let y0 = y.min(img.height as i64 - bh).max(0);
    img.fill_rect(x0, y0, x0 + bw, y0 + bh, bg, 0.8);
    draw_text(img, x0 + pad, y0 + pad, text, px, fg);
    [x0, y0, x0 + bw, y0 + bh]
}

/// What [`draw_overlay`] puts on one frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Overlay {
    /// 1-based frame number shown as `#N`.
    pub frame: usize,
    /// Ground-truth box (OTB, 1-based), drawn green.
    pub truth: Option<[f64; 4]>,
    /// Tracker box (OTB, 1-based), drawn red.
    pub track: Option<[f64; 4]>,
    /// Tracker confidence shown as `conf 0.87`.
    pub confidence: Option<f64>,
    /// Tracker state: shown after the confidence unless `tracking`; an uncertain box is drawn
    /// orange, a lost one gray.
    pub state: Option<TrackState>,
}

/// Draws the ground truth, the tracker's box and a label like `#123  conf 0.87` in the first
/// corner (top-left, top-right, bottom-left, bottom-right) that hides neither box; line width and
/// text size follow the frame size.
pub fn draw_overlay(img: &mut RgbFrame, overlay: &Overlay) {
    let short = img.width.min(img.height) as f32;
    let thickness = (short / 180.0).round().max(1.0) as u32;
    let px = (short / 18.0).clamp(10.0, 40.0);
    if let Some(b) = overlay.truth {
        draw_box(img, b, TRUTH_COLOUR, thickness);
    }
    if let Some(b) = overlay.track {
        let colour = match overlay.state {
            Some(TrackState::Uncertain) => UNCERTAIN_COLOUR,
            Some(TrackState::Lost) => LOST_COLOUR,
            _ => TRACK_COLOUR,
        };
        draw_box(img, b, colour, thickness);
    }
    let mut text = match overlay.confidence {
        Some(c) if c.is_finite() => format!("#{}  conf {:.2}", overlay.frame, c),
        _ => format!("#{}", overlay.frame),
    };
    if let Some(s) = overlay.state.filter(|s| *s != TrackState::Tracking) {
        text.push_str("  ");
        text.push_str(s.as_str());
    }
    let boxes: Vec<[f64; 4]> = [overlay.truth, overlay.track]
        .into_iter()
        .flatten()
        .collect();
    let (x, y) = free_corner(img, &text, px, &boxes, thickness);
    draw_label(img, x, y, &text, px, [255, 255, 255], [0, 0, 0]);
}

/// The top-left point of the first frame corner (top-left, top-right, bottom-left,
/// bottom-right) where a label of `text` at `px` hides none of the OTB `boxes` drawn
/// `thickness` wide; the top-left corner when every one does.
fn free_corner(
    img: &RgbFrame,
    text: &str,
    px: f32,
    boxes: &[[f64; 4]],
    thickness: u32,
) -> (i64, i64) {
    let pad = (px * 0.25).ceil() as i64;
    let (tw, th) = text_size(text, px);
    let (bw, bh) = (tw as i64 + 2 * pad, th as i64 + 2 * pad);
    let (w, h) = (img.width as i64, img.height as i64);
    let m = 4;
    let corners = [
        (m, m),
        (w - bw - m, m),
        (m, h - bh - m),
        (w - bw - m, h - bh - m),
    ];
    let t = thickness as f64;
    let hides = |&(x, y): &(i64, i64)| {
        boxes.iter().any(|b| {
            let (bx0, by0) = (b[0] - 1.0 - t, b[1] - 1.0 - t);
            let (bx1, by1) = (bx0 + b[2] + 2.0 * t, by0 + b[3] + 2.0 * t);
            (x as f64) < bx1 && bx0 < (x + bw) as f64 && (y as f64) < by1 && by0 < (y + bh) as f64
        })
    };
    corners
        .iter()
        .copied()
        .find(|c| !hides(c))
        .unwrap_or(corners[0])
}

/// One target of a multi-target frame (module `amcf::multi`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetMark {
    /// The target's identifier, drawn above its box.
    pub id: u64,
    /// Its box (OTB, 1-based).
    pub track: [f64; 4],
    /// Its confidence.
    pub confidence: f64,
    /// Its state: an uncertain box is drawn orange, a lost one gray (as in [`Overlay`]).
    pub state: TrackState,
}

/// What is drawn on a frame with several targets: each box with its id (and its state when not
/// tracking) in a label on the box's top-left corner, and `#N` in the first corner of the frame
/// that hides no box.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TargetsOverlay {
    /// 1-based frame number shown as `#N`.
    pub frame: usize,
    /// The targets of this frame.
    pub targets: Vec<TargetMark>,
}

/// Draws a [`TargetsOverlay`]; sizes follow the frame size as in [`draw_overlay`].
pub fn draw_targets(img: &mut RgbFrame, overlay: &TargetsOverlay) {
    let short = img.width.min(img.height) as f32;
    let thickness = (short / 180.0).round().max(1.0) as u32;
    let px = (short / 18.0).clamp(10.0, 40.0);
    let small = (px * 0.7).max(10.0);
    for t in &overlay.targets {
        let colour = match t.state {
            TrackState::Uncertain => UNCERTAIN_COLOUR,
            TrackState::Lost => LOST_COLOUR,
            TrackState::Tracking => TRACK_COLOUR,
        };
        draw_box(img, t.track, colour, thickness);
        let mut text = t.id.to_string();
        if t.state != TrackState::Tracking {
            text.push(' ');
            text.push_str(t.state.as_str());
        }
        let (_, th) = text_size(&text, small);
        let pad = (small * 0.25).ceil() as i64;
        let x = (t.track[0] - 1.0).round().max(0.0) as i64;
        let above = (t.track[1] - 1.0).round() as i64 - th as i64 - 2 * pad;
        let y = if above >= 0 {
            above
        } else {
            (t.track[1] - 1.0).round().max(0.0) as i64
        };
        draw_label(img, x, y, &text, small, [255, 255, 255], colour);
    }
    let text = format!("#{}", overlay.frame);
    let boxes: Vec<[f64; 4]> = overlay.targets.iter().map(|t| t.track).collect();
    let (x, y) = free_corner(img, &text, px, &boxes, thickness);
    draw_label(img, x, y, &text, px, [255, 255, 255], [0, 0, 0]);
}

/// What [`RenderThread`](crate::video::RenderThread) draws on a frame: one tracker's overlay or several targets'.
#[derive(Debug, Clone, PartialEq)]
pub enum Drawing {
    /// One target with the ground truth ([`draw_overlay`]).
    One(Overlay),
    /// Several targets with their ids ([`draw_targets`]).
    Targets(TargetsOverlay),
}

impl From<Overlay> for Drawing {
    fn from(o: Overlay) -> Self {
        Drawing::One(o)
    }
}

impl From<TargetsOverlay> for Drawing {
    fn from(o: TargetsOverlay) -> Self {
        Drawing::Targets(o)
    }
}

/// The frame as RGB (gray replicated) with the overlay drawn on it; RGB frames are drawn on in
/// place without copying.
pub fn annotate(frame: OwnedFrame, overlay: &Overlay) -> RgbFrame {
    let mut img = rgb_of(frame);
    draw_overlay(&mut img, overlay);
    img
}

/// [`annotate`] with either kind of [`Drawing`].
pub fn annotate_with(frame: OwnedFrame, drawing: &Drawing) -> RgbFrame {
    let mut img = rgb_of(frame);
    match drawing {
        Drawing::One(o) => draw_overlay(&mut img, o),
        Drawing::Targets(t) => draw_targets(&mut img, t),
    }
    img
}

/// The frame as RGB, RGB frames without a copy.
fn rgb_of(frame: OwnedFrame) -> RgbFrame {
    let (w, h) = (frame.width(), frame.height());
    match frame.format() {
        PixelFormat::Rgb8 => RgbFrame {
            width: w,
            height: h,
            data: frame.into_data(),
        },
        _ => RgbFrame::from_frame(&frame.as_frame()),
    }
}

// ---------------------------------------------------------------------------------------------
// Writers

/// Writes one frame as an 8-bit RGB PNG.
pub fn write_png(frame: &RgbFrame, path: &Path) -> Result<(), RenderError> {
    check_frame(frame)?;
    let file = std::fs::File::create(path).map_err(io_err(path))?;
    let mut enc = png::Encoder::new(
        BufWriter::new(file),
        frame.width as u32,
        frame.height as u32,
    );
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let png_err = |e: png::EncodingError| RenderError::Png(e.to_string());
    let mut writer = enc.write_header().map_err(png_err)?;
    writer.write_image_data(&frame.data).map_err(png_err)?;
    writer.finish().map_err(png_err)
}

/// Writes frames as `dir/0001.png`, `dir/0002.png`, ... (1-based like OTB's `img/` folders),
/// creating `dir`; returns the paths written.
pub fn write_png_frames<'a>(
    frames: impl IntoIterator<Item = &'a RgbFrame>,
    dir: &Path,
) -> Result<Vec<PathBuf>, RenderError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut paths = Vec::new();
    for (i, frame) in frames.into_iter().enumerate() {
        let path = dir.join(format!("{:04}.png", i + 1));
        write_png(frame, &path)?;
        paths.push(path);
    }
    Ok(paths)
}

fn check_frame(frame: &RgbFrame) -> Result<(), RenderError> {
    if frame.width == 0 || frame.height == 0 || frame.data.len() != frame.width * frame.height * 3 {
        return Err(RenderError::InvalidInput(format!(
            "frame of {}x{} with {} bytes",
            frame.width,
            frame.height,
            frame.data.len()
        )));
    }
    Ok(())
}

/// Options of the animated GIF writer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GifOptions {
    /// Delay between frames in milliseconds (GIF stores hundredths of a second).
    pub frame_delay_ms: u32,
    /// Integer downscale factor applied before colour quantisation (1 = full size).
    pub downscale: usize,
    /// NeuQuant sampling factor, 1 (best) ..= 30 (fastest); 10 is a good compromise.
    pub quantizer_speed: i32,
    /// Retrain the palette every this many frames (0: only on the first frame).
    pub palette_refresh: usize,
    /// Loop forever (true) or play once.
    pub repeat: bool,
}

impl Default for GifOptions {
    fn default() -> Self {
        Self {
            frame_delay_ms: 40,
            downscale: 1,
            quantizer_speed: 10,
            palette_refresh: 30,
            repeat: true,
        }
    }
}

/// Colours always in the palette so boxes and labels keep their exact colours.
const FIXED_COLOURS: [Colour; 8] = [
    [0, 0, 0],
    [255, 255, 255],
    TRUTH_COLOUR,
    TRACK_COLOUR,
    LOST_COLOUR,
    UNCERTAIN_COLOUR,
    [0, 0, 255],
    [0, 255, 255],
];

/// A 256-colour palette (NeuQuant-trained plus [`FIXED_COLOURS`]) and a lazily filled lookup
/// table from 6-bit-per-channel RGB to the nearest palette index.
struct Palette {
    rgb: Vec<u8>,
    lut: Vec<u16>,
}

impl Palette {
    const EMPTY: u16 = u16::MAX;

    fn new() -> Self {
        Self {
            rgb: Vec::new(),
            lut: vec![Self::EMPTY; 1 << 18],
        }
    }

    /// Trains the palette on `frame` and forgets all cached lookups.
    fn train(&mut self, frame: &RgbFrame, speed: i32, scratch: &mut Vec<u8>) {
        scratch.clear();
        for px in frame.data.chunks_exact(3) {
            scratch.extend_from_slice(&[px[0], px[1], px[2], 255]);
        }
        let nq = color_quant::NeuQuant::new(speed, 256 - FIXED_COLOURS.len(), scratch);
        self.rgb = nq.color_map_rgb();
        for c in FIXED_COLOURS {
            self.rgb.extend_from_slice(&c);
        }
        self.lut.fill(Self::EMPTY);
    }

    /// Index of the palette colour nearest to `px` (by squared RGB distance, from the centre of
    /// `px`'s 6-bit cell).
    fn index(&mut self, px: &[u8]) -> u8 {
        let key =
            ((px[0] as usize >> 2) << 12) | ((px[1] as usize >> 2) << 6) | (px[2] as usize >> 2);
        let hit = self.lut[key];
        if hit != Self::EMPTY {
            return hit as u8;
        }
        let q = [px[0], px[1], px[2]].map(|c| (c & !3) as i32 + 2);
        let mut best = (i32::MAX, 0usize);
        for (i, c) in self.rgb.chunks_exact(3).enumerate() {
            let d: i32 = (0..3).map(|k| (c[k] as i32 - q[k]).pow(2)).sum();
            if d < best.0 {
                best = (d, i);
            }
        }
        self.lut[key] = best.1 as u16;
        best.1 as u8
    }
}

/// Streams frames into an animated GIF with a NeuQuant palette trained on the first frame and
/// refreshed every [`GifOptions::palette_refresh`] frames (stored as each frame's local palette).
pub struct GifWriter {
    encoder: gif::Encoder<BufWriter<std::fs::File>>,
    opts: GifOptions,
    /// Size of the input frames.
    in_size: (usize, usize),
    frames: usize,
    palette: Palette,
    scaled: RgbFrame,
    rgba: Vec<u8>,
    indices: Vec<u8>,
    path: PathBuf,
}

impl GifWriter {
    /// Creates `path` for frames of `width` x `height` (before downscaling).
    pub fn create(
        path: &Path,
        width: usize,
        height: usize,
        opts: GifOptions,
    ) -> Result<Self, RenderError> {
        if !(1..=30).contains(&opts.quantizer_speed) {
            return Err(RenderError::InvalidInput(format!(
                "quantizer speed {} is outside 1..=30",
                opts.quantizer_speed
            )));
        }
        let f = opts.downscale.max(1);
        let (w, h) = (width / f, height / f);
        if w == 0 || h == 0 || w > u16::MAX as usize || h > u16::MAX as usize {
            return Err(RenderError::InvalidInput(format!(
                "GIF size {w}x{h} (from {width}x{height} / {f}) is not in 1..=65535"
            )));
        }
        let file = std::fs::File::create(path).map_err(io_err(path))?;
        let gif_err = |e: gif::EncodingError| RenderError::Gif(e.to_string());
        let mut encoder =
            gif::Encoder::new(BufWriter::new(file), w as u16, h as u16, &[]).map_err(gif_err)?;
        let repeat = if opts.repeat {
            gif::Repeat::Infinite
        } else {
            gif::Repeat::Finite(0)
        };
        encoder.set_repeat(repeat).map_err(gif_err)?;
        Ok(Self {
            encoder,
            opts,
            in_size: (width, height),
            frames: 0,
            palette: Palette::new(),
            scaled: RgbFrame::new(0, 0),
            rgba: Vec::new(),
            indices: Vec::new(),
            path: path.to_path_buf(),
        })
    }

    /// Appends one frame; it must have the size given to [`GifWriter::create`].
    pub fn push(&mut self, frame: &RgbFrame) -> Result<(), RenderError> {
        check_frame(frame)?;
        if (frame.width, frame.height) != self.in_size {
            return Err(RenderError::InvalidInput(format!(
                "frame of {}x{} in a GIF of {}x{} frames",
                frame.width, frame.height, self.in_size.0, self.in_size.1
            )));
        }
        let src = if self.opts.downscale > 1 {
            frame.downscale_into(self.opts.downscale, &mut self.scaled);
            &self.scaled
        } else {
            frame
        };
        let refresh = self.opts.palette_refresh;
        if self.frames == 0 || (refresh > 0 && self.frames % refresh == 0) {
            self.palette
                .train(src, self.opts.quantizer_speed, &mut self.rgba);
        }
        self.indices.clear();
        for px in src.data.chunks_exact(3) {
            let i = self.palette.index(px);
            self.indices.push(i);
        }
        let gif_frame = gif::Frame {
            width: src.width as u16,
            height: src.height as u16,
            delay: ((self.opts.frame_delay_ms + 5) / 10).min(u16::MAX as u32) as u16,
            palette: Some(self.palette.rgb.clone()),
            buffer: std::borrow::Cow::Borrowed(&self.indices),
            ..gif::Frame::default()
        };
        self.frames += 1;
        self.encoder
            .write_frame(&gif_frame)
            .map_err(|e| RenderError::Gif(e.to_string()))
    }

    /// Writes the trailer and flushes the file.
    pub fn finish(self) -> Result<(), RenderError> {
        let path = self.path;
        let mut w = self
            .encoder
            .into_inner()
            .map_err(|e| RenderError::Gif(e.to_string()))?;
        std::io::Write::flush(&mut w).map_err(io_err(&path))
    }
}

/// Writes all `frames` (same size, at least one) as an animated GIF.
pub fn write_gif(frames: &[RgbFrame], path: &Path, opts: GifOptions) -> Result<(), RenderError> {
    let first = frames
        .first()
        .ok_or_else(|| RenderError::InvalidInput("no frames for the GIF".into()))?;
    let mut writer = GifWriter::create(path, first.width, first.height, opts)?;
    for f in frames {
        writer.push(f)?;
    }
    writer.finish()
}

#[cfg(test)]
mod tests;
