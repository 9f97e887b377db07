//! Tests of the plots: their files, legends and styles, long-term plots and timelines.

use super::timeline::FrameState;
use super::*;

fn test_dir(name: &str) -> amcf_testdata::TestDir {
    amcf_testdata::TestDir::new(&format!("plots-{name}"))
}

const NAMES: [&str; 16] = [
    "AMCF",
    "ECO-HC",
    "ARCF-H",
    "STRCF",
    "BACF",
    "ECO-HC-like-long-name",
    "SRDCF",
    "Staple",
    "Staple_CA",
    "KCF",
    "DSST",
    "fDSST",
    "SAMF",
    "MCCT-H",
    "CSR-DCF",
    "DCF",
];

/// Plausible monotone curves: precision rises with the threshold, success falls with IoU.
fn curves(precision: bool) -> Vec<Curve> {
    NAMES
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let q = 0.45 + 0.025 * ((k * 7) % 16) as f64;
            let values: Vec<f64> = if precision {
                (0..PRECISION_POINTS)
                    .map(|t| q * (1.0 - (-(t as f64) / (6.0 + k as f64)).exp()) + 0.03)
                    .collect()
            } else {
                (0..SUCCESS_POINTS)
                    .map(|i| {
                        let o = i as f64 * 0.05;
                        if i == 20 {
                            0.0
                        } else {
                            q * (1.0 - o.powf(1.5 + 0.1 * k as f64)) + 0.02 * (1.0 - o)
                        }
                    })
                    .collect()
            };
            let score = if precision {
                values[20]
            } else {
                values.iter().sum::<f64>() / SUCCESS_POINTS as f64
            };
            Curve {
                name: name.to_string(),
                values,
                score,
            }
        })
        .collect()
}

fn assert_png(path: &Path, w: u32, h: u32) {
    let bytes = std::fs::read(path).expect("PNG written");
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "PNG signature of {path:?}"
    );
    let dec = png::Decoder::new(std::io::Cursor::new(bytes));
    let reader = dec.read_info().expect("decodable PNG");
    let info = reader.info();
    assert_eq!((info.width, info.height), (w, h));
}

/// Number of non-white pixels in a column band of a PNG: text and lines make ink.
fn ink_in_box(path: &Path, x0: u32, x1: u32, y0: u32, y1: u32) -> usize {
    let bytes = std::fs::read(path).expect("PNG written");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("decodable PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("frame");
    let w = info.width as usize;
    let mut ink = 0;
    for y in y0 as usize..y1 as usize {
        for x in x0 as usize..x1 as usize {
            let p = &buf[(y * w + x) * 3..(y * w + x) * 3 + 3];
            if p.iter().any(|&c| c < 200) {
                ink += 1;
            }
        }
    }
    ink
}

#[test]
fn precision_plot_writes_png_and_svg_with_one_series_per_tracker() {
    let dir = test_dir("precision");
    let cs = curves(true);
    let out = precision_plot(
        &cs,
        "Precision plots of OPE on UAV123",
        &dir.join("precision"),
    )
    .expect("plot");
    assert_eq!(out.png, dir.join("precision.png"));
    assert_eq!(out.svg, dir.join("precision.svg"));
    assert_png(&out.png, 1100, 680);
    assert_eq!(out.series, 16);
    assert_eq!(out.legend.len(), 16);
    let svg = std::fs::read_to_string(&out.svg).expect("SVG written");
    assert!(svg.starts_with("<svg"));
    for label in &out.legend {
        let lines = svg.lines().filter(|l| l.trim() == label).count();
        assert_eq!(lines, 1, "{label} once in SVG");
    }
    // Every solid curve is one 51-point polyline in the SVG (dashed ones are split in dashes).
    let series = sampled_series(&cs, 1.0, PRECISION_POINTS).unwrap();
    let solid = style_curves(&series, &PlotOptions::default())
        .iter()
        .filter(|s| !s.stroke.dashed)
        .count();
    let full = svg
        .lines()
        .filter(|l| l.starts_with("<polyline") && l.contains("stroke-width"))
        .filter_map(|l| l.split("points=\"").nth(1)?.split('"').next())
        .filter(|pts| pts.split_whitespace().count() == PRECISION_POINTS)
        .count();
    assert_eq!(full, solid);
    // The legend panel (right 30 %) has text in it: fonts are embedded and render.
    assert!(ink_in_box(&out.png, 800, 1090, 60, 500) > 2000);
    // The title has ink too.
    assert!(ink_in_box(&out.png, 300, 800, 0, 40) > 300);
}

#[test]
fn legend_is_sorted_by_score_best_first_with_three_decimals() {
    let cs = vec![
        Curve {
            name: "B".into(),
            values: vec![0.5; 51],
            score: 0.5,
        },
        Curve {
            name: "A".into(),
            values: vec![0.7; 51],
            score: 0.7126,
        },
        Curve {
            name: "N".into(),
            values: vec![0.7; 51],
            score: f64::NAN,
        },
        Curve {
            name: "C".into(),
            values: vec![0.6; 51],
            score: 0.6,
        },
    ];
    let dir = test_dir("legend");
    let out = precision_plot(&cs, "t", &dir.join("p")).expect("plot");
    assert_eq!(
        out.legend,
        ["A [0.713]", "C [0.600]", "B [0.500]", "N [n/a]"]
    );
    let opts = PlotOptions {
        score_format: ScoreFormat::Percent1,
        ..PlotOptions::default()
    };
    let out = precision_plot_with(&cs, "t", &dir.join("p2"), &opts).expect("plot");
    assert_eq!(out.legend[0], "A [71.3]");
}

#[test]
fn styles_are_distinct_for_sixteen_trackers_and_ours_is_thicker() {
    let cs = curves(true);
    let series = sampled_series(&cs, 1.0, PRECISION_POINTS).unwrap();
    let styled = style_curves(&series, &PlotOptions::default());
    for (i, a) in styled.iter().enumerate() {
        for b in &styled[i + 1..] {
            assert_ne!(a.stroke, b.stroke, "{} vs {}", a.label, b.label);
        }
    }
    let ours = styled
        .iter()
        .find(|s| s.series.name == "AMCF")
        .expect("AMCF");
    assert!(ours.highlighted);
    assert!(styled
        .iter()
        .filter(|s| !s.highlighted)
        .all(|s| s.stroke.width < ours.stroke.width));
}

#[test]
fn success_plot_writes_both_files() {
    let dir = test_dir("success");
    let cs = curves(false);
    let out = success_plot(
        &cs,
        "Success plots of OPE on UAV123",
        &dir.join("success.png"),
    )
    .expect("plot");
    assert_png(&out.png, 1100, 680);
    assert!(out.svg.exists());
    assert_eq!(out.series, 16);
    assert!(out.legend[0].ends_with(']'));
}

#[test]
fn long_term_plots_draw_points_and_markers() {
    let dir = test_dir("longterm");
    let curve = |name: &str, f: f64| XyCurve {
        name: name.into(),
        points: vec![(0.0, 1.0), (0.3, 0.8), (f64::NAN, 0.5), (0.6, 0.5)],
        score: f,
        marker: Some((0.3, 0.8)),
    };
    let cs = vec![curve("ECO_HC", 0.41), curve("AMCF", 0.52)];
    let out = precision_recall_plot_with(&cs, "t", &dir.join("pr"), &PlotOptions::default())
        .expect("plot");
    assert_png(&out.png, 1100, 680);
    assert_eq!(out.legend, ["AMCF [0.520]", "ECO_HC [0.410]"]);
    let svg = std::fs::read_to_string(&out.svg).expect("SVG written");
    // One dot per curve at its maximum of F.
    assert_eq!(svg.matches("<circle").count(), 2, "{svg}");
    let out = f_score_plot_with(&cs, "t", &dir.join("f"), &PlotOptions::default()).expect("plot");
    assert!(out.svg.exists());
    let empty = vec![XyCurve {
        name: "X".into(),
        points: vec![],
        score: 0.0,
        marker: None,
    }];
    assert!(matches!(
        f_score_plot_with(&empty, "t", &dir.join("e"), &PlotOptions::default()),
        Err(PlotError::InvalidInput(_))
    ));
}

#[test]
fn wrong_curve_length_is_an_error_not_a_panic() {
    let dir = test_dir("bad");
    let cs = vec![Curve {
        name: "X".into(),
        values: vec![0.1; 20],
        score: 0.1,
    }];
    assert!(matches!(
        success_plot(&cs, "t", &dir.join("s")),
        Err(PlotError::InvalidInput(_))
    ));
    assert!(matches!(
        precision_plot(&cs, "t", &dir.join("p")),
        Err(PlotError::InvalidInput(_))
    ));
}

#[test]
fn timeline_marks_failures_and_gaps() {
    let n = 300;
    let mut err: Vec<f64> = (0..n)
        .map(|i| 3.0 + (i as f64 * 0.1).sin().abs() * 5.0)
        .collect();
    let mut iou: Vec<f64> = (0..n)
        .map(|i| 0.7 + 0.1 * (i as f64 * 0.07).cos())
        .collect();
    for i in 120..160 {
        err[i] = 40.0 + (i - 120) as f64 * 4.0;
        iou[i] = 0.02;
    }
    for i in 200..215 {
        err[i] = f64::NAN;
        iou[i] = -1.0;
    }
    err[250] = 25.0; // error failure alone
    let t = Timeline::new("AMCF on bike1", &err, &iou);
    assert_eq!(t.runs(FrameState::Failure), [(120, 160), (250, 251)]);
    assert_eq!(t.runs(FrameState::NoTruth), [(200, 215)]);
    assert_eq!(t.state(0), FrameState::Ok);

    let dir = test_dir("timeline");
    let out = timeline_plot("AMCF on bike1", &err, &iou, &dir.join("timeline")).expect("plot");
    assert_png(&out.png, 1100, 640);
    assert_eq!(out.series, 2);
    assert!(out.svg.exists());
}

#[test]
fn timeline_rejects_mismatched_lengths() {
    let dir = test_dir("timeline-bad");
    assert!(timeline_plot("x", &[1.0, 2.0], &[0.5], &dir.join("t")).is_err());
    assert!(timeline_plot("x", &[], &[], &dir.join("t")).is_err());
}

#[test]
fn finite_runs_split_at_nan() {
    let pts = [(0.0, 1.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0)];
    assert_eq!(
        finite_runs(pts.into_iter()),
        vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]
    );
}
