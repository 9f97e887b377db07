//! One-pass-evaluation (OPE) plots as in the AMCF paper's Fig. 3 and the OTB / UAV123 toolkits
//! (the external ../shared/docs/evaluation-protocol.md §3-§4): precision and success curves of many
//! trackers, and a per-frame timeline of one tracker on one sequence.
//!
//! Every plot is written twice with the same stem: a PNG (drawn with plotters' bitmap backend and
//! encoded with `png`) and an SVG. Text uses DejaVu Sans embedded in the binary (crate `dejavu`,
//! Bitstream Vera licence) through plotters' `ab_glyph` feature, so no system font, fontconfig or
//! apt package is needed.
//!
//! The timeline's painter is in `timeline.rs`, the tests in `tests.rs`.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

mod timeline;

use timeline::Timeline;

/// One tracker's curve: its name, the curve's values and the score printed in the legend (§4).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Tracker name shown in the legend.
    pub name: String,
    /// Curve values: 51 for precision (0..=50 px), 21 for success (IoU 0, 0.05, ..., 1).
    pub values: Vec<f64>,
    /// Legend score: precision at 20 px, or success AUC (§4 item 4).
    pub score: f64,
}

/// How a legend prints a score (§4 item 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScoreFormat {
    /// `NAME [0.xxx]`, the UAV123 kit's `%.3f`.
    #[default]
    Fraction3,
    /// `NAME [xx.x]`, the UAVDT kit's `%.1f` of score x 100.
    Percent1,
}

/// Options of the curve plots; `PlotOptions::default()` is what [`precision_plot`] uses.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Names (compared case-insensitively) drawn thicker, in red, on top of the others.
    pub highlight: Vec<String>,
    /// Legend score format.
    pub score_format: ScoreFormat,
    /// Image width in pixels (PNG and SVG).
    pub width: u32,
    /// Image height in pixels (PNG and SVG).
    pub height: u32,
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self {
            highlight: vec!["AMCF".to_string()],
            score_format: ScoreFormat::Fraction3,
            width: 1100,
            height: 680,
        }
    }
}

/// What a plot call wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSummary {
    /// The PNG file.
    pub png: PathBuf,
    /// The SVG file.
    pub svg: PathBuf,
    /// Number of data series drawn (curves, or panels' lines for the timeline).
    pub series: usize,
    /// Legend entries, top to bottom.
    pub legend: Vec<String>,
}

/// Why a plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The input cannot be plotted (wrong curve length, mismatched slices, empty data).
    #[error("invalid plot input: {0}")]
    InvalidInput(String),
    /// Drawing failed inside plotters.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Number of precision thresholds: 0..=50 px (§3).
pub const PRECISION_POINTS: usize = 51;
/// Number of success thresholds: IoU 0..=1 step 0.05 (§3).
pub const SUCCESS_POINTS: usize = 21;
/// Timeline failure rule: IoU below this is a failure.
pub const FAIL_IOU: f64 = 0.1;
/// Timeline failure rule: a centre error above this (px) is a failure.
pub const FAIL_ERROR_PX: f64 = 20.0;

/// Draws the OPE precision plot (x: 0..=50 px, legend `NAME [P@20]`) to `path` as PNG and SVG
/// (the external ../shared/docs/evaluation-protocol.md §3-§4).
pub fn precision_plot(
    curves: &[Curve],
    title: &str,
    path: &Path,
) -> Result<PlotSummary, PlotError> {
    precision_plot_with(curves, title, path, &PlotOptions::default())
}

/// [`precision_plot`] with explicit options.
pub fn precision_plot_with(
    curves: &[Curve],
    title: &str,
    path: &Path,
    opts: &PlotOptions,
) -> Result<PlotSummary, PlotError> {
    let spec = CurvePlot {
        title,
        x_label: "Location error threshold (pixels)",
        y_label: "Precision",
        x_max: 50.0,
    };
    let series = sampled_series(curves, 1.0, PRECISION_POINTS)?;
    curve_plot(&spec, &series, path, opts)
}

/// Draws the OPE success plot (x: IoU 0..1, legend `NAME [AUC]`) to `path` as PNG and SVG
/// (the external ../shared/docs/evaluation-protocol.md §3-§4).
pub fn success_plot(curves: &[Curve], title: &str, path: &Path) -> Result<PlotSummary, PlotError> {
    success_plot_with(curves, title, path, &PlotOptions::default())
}

/// [`success_plot`] with explicit options.
pub fn success_plot_with(
    curves: &[Curve],
    title: &str,
    path: &Path,
    opts: &PlotOptions,
) -> Result<PlotSummary, PlotError> {
    let spec = CurvePlot {
        title,
        x_label: "Overlap threshold",
        y_label: "Success rate",
        x_max: 1.0,
    };
    let series = sampled_series(curves, 0.05, SUCCESS_POINTS)?;
    curve_plot(&spec, &series, path, opts)
}

/// One tracker's curve given by its points, for the long-term plots: x and y in [0, 1], the
/// score printed in the legend, and an optional point drawn as a dot (the maximum of F).
#[derive(Debug, Clone, PartialEq)]
pub struct XyCurve {
    /// Tracker name shown in the legend.
    pub name: String,
    /// The curve's points, in drawing order; non-finite points are gaps.
    pub points: Vec<(f64, f64)>,
    /// Legend score (the F-score).
    pub score: f64,
    /// A point to mark, e.g. the operating point of maximum F.
    pub marker: Option<(f64, f64)>,
}

fn xy_plot(
    spec: &CurvePlot,
    curves: &[XyCurve],
    path: &Path,
    opts: &PlotOptions,
) -> Result<PlotSummary, PlotError> {
    if let Some(c) = curves.iter().find(|c| c.points.is_empty()) {
        return Err(PlotError::InvalidInput(format!(
            "curve `{}` has no points",
            c.name
        )));
    }
    let series: Vec<Series> = curves
        .iter()
        .map(|c| Series {
            name: &c.name,
            score: c.score,
            points: c.points.clone(),
            marker: c.marker,
        })
        .collect();
    curve_plot(spec, &series, path, opts)
}

/// Draws the long-term tracking precision-recall plot (x: recall, y: precision, one curve per
/// tracker over the confidence thresholds, the maximum of F marked, legend `NAME [F]`) to
/// `path` as PNG and SVG.
pub fn precision_recall_plot_with(
    curves: &[XyCurve],
    title: &str,
    path: &Path,
    opts: &PlotOptions,
) -> Result<PlotSummary, PlotError> {
    let spec = CurvePlot {
        title,
        x_label: "Tracking recall",
        y_label: "Tracking precision",
        x_max: 1.0,
    };
    xy_plot(&spec, curves, path, opts)
}

/// Draws the long-term F-score against the normalised threshold (0 = the lowest confidence
/// threshold, every prediction counts; 1 = the highest, none does), as the VOT toolkit plots
/// it, to `path` as PNG and SVG.
pub fn f_score_plot_with(
    curves: &[XyCurve],
    title: &str,
    path: &Path,
    opts: &PlotOptions,
) -> Result<PlotSummary, PlotError> {
    let spec = CurvePlot {
        title,
        x_label: "Normalised confidence threshold",
        y_label: "Tracking F-score",
        x_max: 1.0,
    };
    xy_plot(&spec, curves, path, opts)
}

/// Draws one tracker's per-frame centre error and IoU on one sequence as two stacked panels,
/// with failure frames (IoU < 0.1 or error > 20 px) shaded red and frames without ground truth
/// (NaN or negative values) shown as grey gaps; writes PNG and SVG with `path`'s stem.
pub fn timeline_plot(
    name: &str,
    centre_errors: &[f64],
    ious: &[f64],
    path: &Path,
) -> Result<PlotSummary, PlotError> {
    if centre_errors.len() != ious.len() {
        return Err(PlotError::InvalidInput(format!(
            "{} centre errors but {} IoUs",
            centre_errors.len(),
            ious.len()
        )));
    }
    if ious.is_empty() {
        return Err(PlotError::InvalidInput("no frames".into()));
    }
    let data = Timeline::new(name, centre_errors, ious);
    write_both(path, 1100, 640, &data)?;
    Ok(PlotSummary {
        png: path.with_extension("png"),
        svg: path.with_extension("svg"),
        series: 2,
        legend: Timeline::LEGEND.iter().map(|s| s.to_string()).collect(),
    })
}

// ---------------------------------------------------------------------------------------------
// Shared machinery

/// Font family name every text style uses; registered to the embedded DejaVu Sans.
const FONT: &str = "sans-serif";

/// Registers the embedded DejaVu Sans (regular and bold) with plotters once per process.
fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // Both files ship inside the `dejavu` crate; a failure here would be a broken build.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

/// Something that can paint itself on any plotters backend (bitmap and SVG).
trait Painter {
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// Paints `painter` on a bitmap (saved as `path.png`) and on an SVG (saved as `path.svg`).
fn write_both<P: Painter>(path: &Path, w: u32, h: u32, painter: &P) -> Result<(), PlotError> {
    register_fonts();
    let png_path = path.with_extension("png");
    let svg_path = path.with_extension("svg");

    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        painter.paint(&root)?;
        root.present().map_err(draw_err)?;
    }
    write_png_rgb(&png_path, w, h, &rgb)?;

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        painter.paint(&root)?;
        root.present().map_err(draw_err)?;
    }
    std::fs::write(&svg_path, svg).map_err(|source| PlotError::Io {
        path: svg_path.clone(),
        source,
    })?;
    Ok(())
}

/// Encodes an RGB8 buffer as a PNG file.
fn write_png_rgb(path: &Path, w: u32, h: u32, rgb: &[u8]) -> Result<(), PlotError> {
    let io = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(io)?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc
        .write_header()
        .map_err(|e| PlotError::Png(e.to_string()))?;
    writer
        .write_image_data(rgb)
        .map_err(|e| PlotError::Png(e.to_string()))?;
    writer.finish().map_err(|e| PlotError::Png(e.to_string()))
}

/// Splits `(x, y)` points into runs of finite values, so NaN draws as a gap.
fn finite_runs(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur = Vec::new();
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

// ---------------------------------------------------------------------------------------------
// Precision and success plots

/// Highlight colour and width of the tracker(s) named in [`PlotOptions::highlight`].
const HIGHLIGHT: RGBColor = RGBColor(214, 39, 40);
/// Distinct colours for the other trackers (no red, which marks the highlighted one).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(96, 96, 96),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 110),
];

/// The fixed part of a curve plot: precision, success, precision-recall or F-score.
struct CurvePlot<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    x_max: f64,
}

/// One curve in plot coordinates, with the score of its legend and an optional marked point.
struct Series<'a> {
    name: &'a str,
    score: f64,
    points: Vec<(f64, f64)>,
    marker: Option<(f64, f64)>,
}

/// Curves sampled at `0, x_step, 2·x_step, ...`, each of exactly `points` values.
fn sampled_series<'a>(
    curves: &'a [Curve],
    x_step: f64,
    points: usize,
) -> Result<Vec<Series<'a>>, PlotError> {
    curves
        .iter()
        .map(|c| {
            if c.values.len() != points {
                return Err(PlotError::InvalidInput(format!(
                    "curve `{}` has {} values, expected {points}",
                    c.name,
                    c.values.len()
                )));
            }
            Ok(Series {
                name: &c.name,
                score: c.score,
                points: c
                    .values
                    .iter()
                    .enumerate()
                    .map(|(i, &v)| (i as f64 * x_step, v))
                    .collect(),
                marker: None,
            })
        })
        .collect()
}

/// How one curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stroke {
    colour: RGBColor,
    width: u32,
    dashed: bool,
}

/// A curve ready to paint: its stroke, its legend text and its rank.
struct Styled<'a> {
    series: &'a Series<'a>,
    stroke: Stroke,
    label: String,
    highlighted: bool,
}

struct CurvePainter<'a> {
    spec: &'a CurvePlot<'a>,
    /// Sorted by score, best first.
    ranked: Vec<Styled<'a>>,
}

fn legend_label(name: &str, score: f64, format: ScoreFormat) -> String {
    if !score.is_finite() {
        return format!("{name} [n/a]");
    }
    match format {
        ScoreFormat::Fraction3 => format!("{name} [{score:.3}]"),
        ScoreFormat::Percent1 => format!("{name} [{:.1}]", score * 100.0),
    }
}

/// Styles curves by their input order (so a tracker keeps its look across plots) and ranks them
/// by score, best first; NaN scores go last, ties keep input order.
fn style_curves<'a>(curves: &'a [Series<'a>], opts: &PlotOptions) -> Vec<Styled<'a>> {
    let mut other = 0usize;
    let mut styled: Vec<Styled<'a>> = curves
        .iter()
        .map(|series| {
            let highlighted = opts
                .highlight
                .iter()
                .any(|h| h.eq_ignore_ascii_case(series.name));
            let stroke = if highlighted {
                Stroke {
                    colour: HIGHLIGHT,
                    width: 4,
                    dashed: false,
                }
            } else {
                let i = other;
                other += 1;
                Stroke {
                    colour: PALETTE[i % PALETTE.len()],
                    width: 2,
                    dashed: (i / PALETTE.len()) % 2 == 1,
                }
            };
            Styled {
                series,
                stroke,
                label: legend_label(series.name, series.score, opts.score_format),
                highlighted,
            }
        })
        .collect();
    let key = |s: &Styled| {
        if s.series.score.is_finite() {
            s.series.score
        } else {
            f64::NEG_INFINITY
        }
    };
    styled.sort_by(|a, b| key(b).total_cmp(&key(a)));
    styled
}

fn curve_plot(
    spec: &CurvePlot,
    curves: &[Series],
    path: &Path,
    opts: &PlotOptions,
) -> Result<PlotSummary, PlotError> {
    if opts.width < 400 || opts.height < 300 {
        return Err(PlotError::InvalidInput(format!(
            "plot size {}x{} is below 400x300",
            opts.width, opts.height
        )));
    }
    let painter = CurvePainter {
        spec,
        ranked: style_curves(curves, opts),
    };
    write_both(path, opts.width, opts.height, &painter)?;
    Ok(PlotSummary {
        png: path.with_extension("png"),
        svg: path.with_extension("svg"),
        series: painter.ranked.len(),
        legend: painter.ranked.iter().map(|s| s.label.clone()).collect(),
    })
}

/// Draws a polyline, solid or dashed, in chart coordinates.
fn draw_line<DB: DrawingBackend, CT: CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'_, DB, CT>,
    pts: Vec<(f64, f64)>,
    stroke: Stroke,
) -> Result<(), PlotError> {
    let style = stroke.colour.stroke_width(stroke.width);
    if stroke.dashed {
        chart
            .draw_series(DashedLineSeries::new(pts, 9, 6, style))
            .map_err(draw_err)?;
    } else {
        chart
            .draw_series(LineSeries::new(pts, style))
            .map_err(draw_err)?;
    }
    Ok(())
}

impl Painter for CurvePainter<'_> {
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let spec = self.spec;
        let (w, _h) = root.dim_in_pixel();
        let body = root
            .margin(8, 0, 0, 0)
            .titled(spec.title, (FONT, 28).into_font().style(FontStyle::Bold))
            .map_err(draw_err)?;
        let legend_w = (w as f64 * 0.30).round() as u32;
        let (plot_area, legend_area) = body.split_horizontally(w - legend_w);

        let mut chart = ChartBuilder::on(&plot_area)
            .margin_left(10)
            .margin_right(20)
            .margin_top(10)
            .margin_bottom(10)
            .x_label_area_size(60)
            .y_label_area_size(75)
            .build_cartesian_2d(0f64..spec.x_max, 0f64..1f64)
            .map_err(draw_err)?;
        let x_decimals = if spec.x_max > 1.0 { 0 } else { 1 };
        chart
            .configure_mesh()
            .x_labels(11)
            .y_labels(11)
            .x_label_formatter(&|x| format!("{x:.x_decimals$}"))
            .y_label_formatter(&|y| format!("{y:.1}"))
            .x_desc(spec.x_label)
            .y_desc(spec.y_label)
            .label_style((FONT, 17))
            .axis_desc_style((FONT, 20))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK.stroke_width(1))
            .draw()
            .map_err(draw_err)?;

        // Worst first so better curves sit on top; highlighted trackers last of all.
        let order = self
            .ranked
            .iter()
            .rev()
            .filter(|s| !s.highlighted)
            .chain(self.ranked.iter().rev().filter(|s| s.highlighted));
        for s in order {
            for run in finite_runs(s.series.points.iter().copied()) {
                draw_line(&mut chart, run, s.stroke)?;
            }
            if let Some(p) = s
                .series
                .marker
                .filter(|p| p.0.is_finite() && p.1.is_finite())
            {
                let size = s.stroke.width as i32 + 4;
                chart
                    .draw_series(std::iter::once(Circle::new(
                        p,
                        size,
                        s.stroke.colour.filled(),
                    )))
                    .map_err(draw_err)?;
            }
        }
        self.paint_legend(&legend_area)
    }
}

impl CurvePainter<'_> {
    /// The legend, outside the axes on the right, one row per tracker, best first.
    fn paint_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let n = self.ranked.len();
        if n == 0 {
            return Ok(());
        }
        let (w, h) = area.dim_in_pixel();
        let top = 14i32;
        let bottom_margin = 70i32;
        let avail = (h as i32 - top - bottom_margin).max(40);
        let row = (avail / n as i32).clamp(12, 30);
        let font_px = ((row as f64) * 0.62).clamp(10.0, 18.0);
        let sample = 40i32;
        let x0 = 6i32;
        let box_h = row * n as i32 + 10;
        area.draw(&Rectangle::new(
            [(0, top - 6), (w as i32 - 8, top - 6 + box_h)],
            RGBColor(160, 160, 160).stroke_width(1),
        ))
        .map_err(draw_err)?;
        for (i, s) in self.ranked.iter().enumerate() {
            let y = top + row / 2 + i as i32 * row;
            let style = s.stroke.colour.stroke_width(s.stroke.width);
            if s.stroke.dashed {
                for (a, b) in [(0, 11), (16, 27), (32, 40)] {
                    area.draw(&PathElement::new(vec![(x0 + a, y), (x0 + b, y)], style))
                        .map_err(draw_err)?;
                }
            } else {
                area.draw(&PathElement::new(vec![(x0, y), (x0 + sample, y)], style))
                    .map_err(draw_err)?;
            }
            let font = if s.highlighted {
                (FONT, font_px).into_font().style(FontStyle::Bold)
            } else {
                (FONT, font_px).into_font()
            };
            let text = TextStyle::from(font).pos(Pos::new(HPos::Left, VPos::Center));
            area.draw(&Text::new(s.label.clone(), (x0 + sample + 8, y), text))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
