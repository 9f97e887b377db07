//! The per-frame timeline of one tracker on one sequence: centre error and IoU panels with the
//! failure frames and the frames without ground truth shaded.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

use super::{draw_err, finite_runs, Painter, PlotError, FAIL_ERROR_PX, FAIL_IOU, FONT};

/// One tracker on one sequence, per frame; `None` where there is no ground truth.
pub(super) struct Timeline<'a> {
    name: &'a str,
    errors: Vec<Option<f64>>,
    ious: Vec<Option<f64>>,
}

/// What a frame of the timeline shows in its background.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum FrameState {
    Ok,
    Failure,
    NoTruth,
}

impl<'a> Timeline<'a> {
    pub(super) const LEGEND: [&'static str; 5] = [
        "centre error (px)",
        "IoU",
        "failure (IoU < 0.1 or error > 20 px)",
        "no ground truth",
        "thresholds",
    ];

    pub(super) fn new(name: &'a str, errors: &[f64], ious: &[f64]) -> Self {
        let valid = |v: f64| (v.is_finite() && v >= 0.0).then_some(v);
        Self {
            name,
            errors: errors.iter().map(|&v| valid(v)).collect(),
            ious: ious.iter().map(|&v| valid(v)).collect(),
        }
    }

    pub(super) fn state(&self, i: usize) -> FrameState {
        match (self.errors[i], self.ious[i]) {
            (None, None) => FrameState::NoTruth,
            (e, o) => {
                let fail_e = e.is_some_and(|e| e > FAIL_ERROR_PX);
                let fail_o = o.is_some_and(|o| o < FAIL_IOU);
                if fail_e || fail_o {
                    FrameState::Failure
                } else {
                    FrameState::Ok
                }
            }
        }
    }

    /// Runs of consecutive frames (0-based start, end exclusive) in `state`.
    pub(super) fn runs(&self, state: FrameState) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        let mut start = None;
        for i in 0..=self.ious.len() {
            let here = i < self.ious.len() && self.state(i) == state;
            match (here, start) {
                (true, None) => start = Some(i),
                (false, Some(s)) => {
                    out.push((s, i));
                    start = None;
                }
                _ => {}
            }
        }
        out
    }

    fn paint_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &Panel,
    ) -> Result<(), PlotError> {
        let Panel {
            values,
            y_max,
            threshold,
            colour,
            y_label,
            show_x,
        } = *panel;
        let n = values.len();
        let x_range = 0.5..(n as f64 + 0.5);
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(25)
            .margin_top(8)
            .margin_bottom(4)
            .x_label_area_size(if show_x { 50 } else { 12 })
            .y_label_area_size(75)
            .build_cartesian_2d(x_range, 0f64..y_max)
            .map_err(draw_err)?;
        let y_decimals = if y_max > 1.0 { 0 } else { 1 };
        let y_fmt = |y: &f64| format!("{y:.y_decimals$}");
        let mut mesh = chart.configure_mesh();
        mesh.y_labels(6)
            .y_label_formatter(&y_fmt)
            .x_labels(12)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_desc(y_label)
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .bold_line_style(RGBColor(225, 225, 225))
            .light_line_style(TRANSPARENT);
        if show_x {
            mesh.x_desc("Frame");
        } else {
            mesh.x_label_formatter(&|_| String::new());
        }
        mesh.draw().map_err(draw_err)?;

        let bands = [
            (FrameState::Failure, RGBColor(255, 200, 200)),
            (FrameState::NoTruth, RGBColor(205, 205, 205)),
        ];
        for (state, fill) in bands {
            let rects = self.runs(state).into_iter().map(|(s, e)| {
                Rectangle::new(
                    [(s as f64 + 0.5, 0.0), (e as f64 + 0.5, y_max)],
                    fill.filled(),
                )
            });
            chart.draw_series(rects).map_err(draw_err)?;
        }
        chart
            .draw_series(DashedLineSeries::new(
                [(0.5, threshold), (n as f64 + 0.5, threshold)],
                8,
                5,
                BLACK.stroke_width(1),
            ))
            .map_err(draw_err)?;

        let pts = values
            .iter()
            .enumerate()
            .map(|(i, v)| ((i + 1) as f64, v.map_or(f64::NAN, |v| v.min(y_max))));
        for run in finite_runs(pts) {
            if run.len() == 1 {
                chart
                    .draw_series(run.iter().map(|&p| Circle::new(p, 2, colour.filled())))
                    .map_err(draw_err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(run, colour.stroke_width(2)))
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    }

    fn paint_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
    ) -> Result<(), PlotError> {
        let y = 16i32;
        let mut x = 95i32;
        let font = TextStyle::from((FONT, 16).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        let entries: [(&str, RGBColor, u8); 5] = [
            (Self::LEGEND[0], ERROR_COLOUR, 0),
            (Self::LEGEND[1], IOU_COLOUR, 0),
            (Self::LEGEND[2], RGBColor(255, 200, 200), 1),
            (Self::LEGEND[3], RGBColor(205, 205, 205), 1),
            (Self::LEGEND[4], BLACK, 2),
        ];
        for (label, colour, kind) in entries {
            match kind {
                0 => area
                    .draw(&PathElement::new(
                        vec![(x, y), (x + 30, y)],
                        colour.stroke_width(2),
                    ))
                    .map_err(draw_err)?,
                1 => area
                    .draw(&Rectangle::new(
                        [(x + 4, y - 8), (x + 26, y + 8)],
                        colour.filled(),
                    ))
                    .map_err(draw_err)?,
                _ => {
                    for (a, b) in [(0, 8), (13, 21), (26, 30)] {
                        area.draw(&PathElement::new(
                            vec![(x + a, y), (x + b, y)],
                            colour.stroke_width(1),
                        ))
                        .map_err(draw_err)?;
                    }
                }
            }
            area.draw(&Text::new(label, (x + 38, y), font.clone()))
                .map_err(draw_err)?;
            let (tw, _) = area.estimate_text_size(label, &font).map_err(draw_err)?;
            x += 38 + tw as i32 + 28;
        }
        Ok(())
    }
}

/// One panel of the timeline: a per-frame series, its y range and failure threshold.
#[derive(Clone, Copy)]
struct Panel<'a> {
    values: &'a [Option<f64>],
    y_max: f64,
    threshold: f64,
    colour: RGBColor,
    y_label: &'a str,
    show_x: bool,
}

const ERROR_COLOUR: RGBColor = RGBColor(31, 119, 180);
const IOU_COLOUR: RGBColor = RGBColor(44, 160, 44);

impl Painter for Timeline<'_> {
    fn paint<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let n = self.ious.len();
        let failures: usize = self
            .runs(FrameState::Failure)
            .iter()
            .map(|(s, e)| e - s)
            .sum();
        let title = format!("{}: {} frames, {} failures", self.name, n, failures);
        let body = root
            .margin(8, 0, 0, 0)
            .titled(&title, (FONT, 24).into_font().style(FontStyle::Bold))
            .map_err(draw_err)?;
        let (_, h) = body.dim_in_pixel();
        let (panels, legend) = body.split_vertically(h - 34);
        let (_, ph) = panels.dim_in_pixel();
        let (top, bottom) = panels.split_vertically(ph / 2 - 20);

        let max_err = self.errors.iter().flatten().fold(0f64, |m, &e| m.max(e));
        let err_max = (max_err * 1.05).max(2.5 * FAIL_ERROR_PX);
        let errors = Panel {
            values: &self.errors,
            y_max: err_max,
            threshold: FAIL_ERROR_PX,
            colour: ERROR_COLOUR,
            y_label: "Centre error (px)",
            show_x: false,
        };
        self.paint_panel(&top, &errors)?;
        let ious = Panel {
            values: &self.ious,
            y_max: 1.0,
            threshold: FAIL_IOU,
            colour: IOU_COLOUR,
            y_label: "IoU",
            show_x: true,
        };
        self.paint_panel(&bottom, &ious)?;
        self.paint_legend(&legend)
    }
}
