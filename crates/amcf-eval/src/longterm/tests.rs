//! Tests of the long-term measures: worked examples, thresholds and confidence files.

use super::*;
use crate::runner::FrameTimes;

fn b(x: f64, y: f64, w: f64, h: f64) -> BBox {
    BBox::new(x, y, w, h)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[track_caller]
fn assert_curve(got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(close(*g, *w), "index {i}: {g} vs {w} in {got:?}");
    }
}

/// Six frames, the target absent in frames 4 and 5 (ground truth 10×10 at (1,1) elsewhere).
///
/// | frame | ground truth | prediction      | IoU | confidence |
/// |-------|--------------|-----------------|-----|------------|
/// | 1     | present      | far off (init)  | –   | 1.0 (left out) |
/// | 2     | present      | (1,1,10,10)     | 1   | 0.9 |
/// | 3     | present      | (6,1,10,10)     | 50/150 = 1/3 | 0.8 |
/// | 4     | NaN          | (1,1,10,10)     | 0   | 0.3 |
/// | 5     | NaN          | (1,1,10,10)     | 0   | 0.7 |
/// | 6     | present      | (1,1,10,20)     | 100/200 = 1/2 | 0.2 |
fn six_frames() -> (Vec<BBox>, Vec<f64>, Vec<BBox>) {
    let g = b(1.0, 1.0, 10.0, 10.0);
    let anno = vec![g, g, g, BBox::NAN, BBox::NAN, g];
    let res = vec![
        b(200.0, 200.0, 5.0, 5.0),
        g,
        b(6.0, 1.0, 10.0, 10.0),
        g,
        g,
        b(1.0, 1.0, 10.0, 20.0),
    ];
    (res, vec![1.0, 0.9, 0.8, 0.3, 0.7, 0.2], anno)
}

#[test]
fn six_frame_sequence_worked_by_hand() {
    let (res, conf, anno) = six_frames();
    let f = LongTermFrames::new(&res, &conf, &anno).unwrap();
    // Frame 1 is left out; the target is present in frames 2, 3 and 6.
    assert_eq!(f.visible, 3);
    assert_curve(&f.overlap, &[1.0, 1.0 / 3.0, 0.0, 0.0, 0.5]);
    // 5 confidences ≤ 98: all of them, decreasing, between +∞ and −∞ (not frame 1's 1.0).
    let t = thresholds(f.confidence.iter().copied(), DEFAULT_RESOLUTION);
    assert_eq!(
        t,
        [f64::INFINITY, 0.9, 0.8, 0.7, 0.3, 0.2, f64::NEG_INFINITY]
    );
    let c = pr_curve(&f, &t);
    // τ = +∞: nothing predicted: Pr 1, Re 0.
    // τ = 0.9: frame 2:          Pr 1/1,           Re 1/3.
    // τ = 0.8: frames 2, 3:      Pr (4/3)/2 = 2/3, Re (4/3)/3 = 4/9.
    // τ = 0.7: + frame 5 (absent target, confident box: 0 to the sum, 1 to the count):
    //                            Pr (4/3)/3 = 4/9, Re 4/9.
    // τ = 0.3: + frame 4:        Pr (4/3)/4 = 1/3, Re 4/9.
    // τ = 0.2: + frame 6:        Pr (11/6)/5 = 11/30, Re (11/6)/3 = 11/18.
    // τ = −∞: the same frames as 0.2.
    assert_curve(
        &c.precision,
        &[
            1.0,
            1.0,
            2.0 / 3.0,
            4.0 / 9.0,
            1.0 / 3.0,
            11.0 / 30.0,
            11.0 / 30.0,
        ],
    );
    assert_curve(
        &c.recall,
        &[
            0.0,
            1.0 / 3.0,
            4.0 / 9.0,
            4.0 / 9.0,
            4.0 / 9.0,
            11.0 / 18.0,
            11.0 / 18.0,
        ],
    );
    // F = 2PrRe/(Pr+Re): 0, 1/2, (16/27)/(10/9) = 8/15, 4/9, (8/27)/(7/9) = 8/21,
    // (121/270)/(88/90) = 11/24, 11/24. Maximum 8/15 at τ = 0.8.
    let e = evaluate(&[&f], DEFAULT_RESOLUTION).unwrap();
    let s = &e.overall;
    assert_curve(
        &s.f,
        &[
            0.0,
            0.5,
            8.0 / 15.0,
            4.0 / 9.0,
            8.0 / 21.0,
            11.0 / 24.0,
            11.0 / 24.0,
        ],
    );
    assert_eq!(s.best, 2);
    assert!(close(s.f_max(), 8.0 / 15.0));
    assert!(close(s.precision_at_best(), 2.0 / 3.0));
    assert!(close(s.recall_at_best(), 4.0 / 9.0));
    assert_eq!(s.threshold(), 0.8);
    // One sequence: the mean curves are its own.
    assert_eq!(e.per_sequence[0], *s);
}

#[test]
fn two_sequences_average_the_curves_not_the_f_scores() {
    let (res, conf, anno) = six_frames();
    let a = LongTermFrames::new(&res, &conf, &anno).unwrap();
    // Sequence B, three frames, target present in both frames after the first:
    // frame 2 exact (IoU 1, confidence 0.5), frame 3 no box (NaN row; its 0.95 is ignored).
    let g = b(1.0, 1.0, 10.0, 10.0);
    let bseq = LongTermFrames::new(&[g, g, BBox::NAN], &[1.0, 0.5, 0.95], &[g, g, g]).unwrap();
    assert_eq!(bseq.visible, 2);
    assert!(bseq.confidence[1].is_nan());
    let e = evaluate(&[&a, &bseq], DEFAULT_RESOLUTION).unwrap();
    // Thresholds from both sequences' confidences: A's 0.9, 0.8, 0.7, 0.3, 0.2 and B's 0.5.
    let t = [
        f64::INFINITY,
        0.9,
        0.8,
        0.7,
        0.5,
        0.3,
        0.2,
        f64::NEG_INFINITY,
    ];
    assert_eq!(e.overall.thresholds, t);
    // B: Pr 1, Re 0 above 0.5 (nothing predicted); Pr 1, Re 1/2 from 0.5 down.
    // A at 0.5 is A at 0.7 (no confidence between): Pr 4/9, Re 4/9.
    // Mean Pr: 1, 1, (2/3+1)/2 = 5/6, (4/9+1)/2 = 13/18, 13/18, (1/3+1)/2 = 2/3,
    //          (11/30+1)/2 = 41/60, 41/60.
    // Mean Re: 0, 1/6, 2/9, 2/9, (4/9+1/2)/2 = 17/36, 17/36, (11/18+1/2)/2 = 5/9, 5/9.
    assert_curve(
        &e.overall.precision,
        &[
            1.0,
            1.0,
            5.0 / 6.0,
            13.0 / 18.0,
            13.0 / 18.0,
            2.0 / 3.0,
            41.0 / 60.0,
            41.0 / 60.0,
        ],
    );
    assert_curve(
        &e.overall.recall,
        &[
            0.0,
            1.0 / 6.0,
            2.0 / 9.0,
            2.0 / 9.0,
            17.0 / 36.0,
            17.0 / 36.0,
            5.0 / 9.0,
            5.0 / 9.0,
        ],
    );
    // F of the mean curves: 0, (1/3)/(7/6) = 2/7, (10/27)/(19/18) = 20/57,
    // (26/81)/(17/18) = 52/153, (221/324)/(43/36) = 221/387, (17/27)/(41/36) = 68/123,
    // (41/54)/(223/180) = 410/669, 410/669. Maximum 410/669 ≈ 0.613 at τ = 0.2.
    assert_curve(
        &e.overall.f,
        &[
            0.0,
            2.0 / 7.0,
            20.0 / 57.0,
            52.0 / 153.0,
            221.0 / 387.0,
            68.0 / 123.0,
            410.0 / 669.0,
            410.0 / 669.0,
        ],
    );
    assert_eq!(e.overall.threshold(), 0.2);
    assert!(close(e.overall.precision_at_best(), 41.0 / 60.0));
    assert!(close(e.overall.recall_at_best(), 5.0 / 9.0));
    // Per sequence at the common thresholds: A's best is still 8/15 at 0.8; B's is
    // 2·1·(1/2)/(3/2) = 2/3 at 0.5. Their mean (0.6) is not the F-score of the mean curves.
    assert!(close(e.per_sequence[0].f_max(), 8.0 / 15.0));
    assert_eq!(e.per_sequence[0].threshold(), 0.8);
    assert!(close(e.per_sequence[1].f_max(), 2.0 / 3.0));
    assert_eq!(e.per_sequence[1].threshold(), 0.5);
}

#[test]
fn constant_confidence_always_predicts() {
    // Confidence 1 everywhere: every threshold but +∞ counts every frame, so the F-score
    // is that of the boxes alone: Pr = (4/3 + 1/2)/5 = 11/30, Re = 11/18 (frames of the
    // six-frame sequence), F = 11/24, at the first such threshold, 1.
    let (res, _, anno) = six_frames();
    let f = LongTermFrames::new(&res, &[1.0; 6], &anno).unwrap();
    let e = evaluate(&[&f], DEFAULT_RESOLUTION).unwrap();
    assert_eq!(
        e.overall.thresholds,
        [f64::INFINITY, 1.0, 1.0, 1.0, 1.0, 1.0, f64::NEG_INFINITY]
    );
    assert!(close(e.overall.f_max(), 11.0 / 24.0));
    assert!(close(e.overall.precision_at_best(), 11.0 / 30.0));
    assert_eq!(e.overall.threshold(), 1.0);
}

#[test]
fn thresholds_subsample_large_pools_as_the_toolkit() {
    // 200 distinct confidences s_i = 1 − i/1000 (i = 0 is the largest). 200 > 98:
    // δ = ⌊200/98⌋ = 2, indices round(linspace(2, 198, 98)), step 196/97 ≈ 2.0206.
    let pool: Vec<f64> = (0..200).rev().map(|i| 1.0 - i as f64 / 1000.0).collect();
    let t = thresholds(pool.iter().copied(), 100);
    assert_eq!(t.len(), 100);
    assert_eq!((t[0], t[99]), (f64::INFINITY, f64::NEG_INFINITY));
    let s = |i: usize| 1.0 - i as f64 / 1000.0;
    // k = 0 → 2; k = 1 → 4.02 → 4; k = 2 → 6.04 → 6; k = 48 → 98.99 → 99;
    // k = 97 → 198 (the end point).
    assert_eq!(t[1], s(2));
    assert_eq!(t[2], s(4));
    assert_eq!(t[3], s(6));
    assert_eq!(t[49], s(99));
    assert_eq!(t[98], s(198));
    assert!(t.windows(2).all(|w| w[0] > w[1]));
    // NaN is dropped; a pool of at most 98 values is kept whole (duplicates too).
    let t = thresholds([0.5, f64::NAN, 0.5, 0.7], 100);
    assert_eq!(t, [f64::INFINITY, 0.7, 0.5, 0.5, f64::NEG_INFINITY]);
    // Exactly 98 values: kept whole; 99: subsampled (δ = 1, linspace(1, 98, 98) = 1..=98,
    // so the largest value is skipped).
    let pool: Vec<f64> = (0..99).map(|i| i as f64).collect();
    assert_eq!(thresholds(pool[..98].iter().copied(), 100).len(), 100);
    let t = thresholds(pool.iter().copied(), 100);
    assert_eq!(t.len(), 100);
    assert_eq!((t[1], t[98]), (97.0, 0.0));
    // An empty pool: only the two infinities; every frame then has NaN confidence.
    assert_eq!(thresholds([], 100), [f64::INFINITY, f64::NEG_INFINITY]);
}

#[test]
fn no_prediction_at_all_scores_zero() {
    // A tracker that never gives a box: Pr 1 and Re 0 at every threshold, F 0.
    let g = b(1.0, 1.0, 10.0, 10.0);
    let f =
        LongTermFrames::new(&[g, BBox::NAN, b(1.0, 1.0, 0.0, 5.0)], &[1.0; 3], &[g; 3]).unwrap();
    let e = evaluate(&[&f], 100).unwrap();
    assert_eq!(e.overall.f_max(), 0.0);
    assert_eq!(e.overall.best, 0);
    assert_eq!(e.overall.threshold(), f64::INFINITY);
    assert_eq!(e.overall.precision_at_best(), 1.0);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let g = b(1.0, 1.0, 10.0, 10.0);
    assert!(matches!(
        LongTermFrames::new(&[g, g], &[1.0, 1.0], &[g]),
        Err(EvalError::LengthMismatch {
            results: 2,
            annotation: 1
        })
    ));
    assert!(matches!(
        LongTermFrames::new(&[g, g], &[1.0], &[g, g]),
        Err(EvalError::ColumnLength {
            values: 1,
            boxes: 2,
            ..
        })
    ));
    assert!(matches!(
        LongTermFrames::new(&[], &[], &[]),
        Err(EvalError::EmptySequence)
    ));
    // The target only in frame 1: recall undefined.
    assert!(matches!(
        LongTermFrames::new(&[g, g, g], &[1.0; 3], &[g, BBox::NAN, BBox::NAN]),
        Err(EvalError::NoVisibleTarget { frames: 2 })
    ));
    assert!(matches!(evaluate(&[], 100), Err(EvalError::NoSequences)));
    let e = LongTermInput::new("s", &[g], vec![1.0], ConfidenceSource::Constant, &[g]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "sequence `s`: none of the 0 frames after the first has the target (NaN ground \
         truth), so the long-term tracking recall is undefined: leave this sequence out"
    );
}

#[test]
fn confidence_files() {
    let p = Path::new("seq_confidence.value");
    // An empty first line (the toolkit's initialisation frame), a trailing blank line.
    let v = parse_confidence_values("\n0.5\n0.25\n\n", p, 3).unwrap();
    assert!(v[0].is_nan());
    assert_eq!(v[1..], [0.5, 0.25]);
    assert_eq!(
        parse_confidence_values("1\n0.5\n", p, 2).unwrap(),
        [1.0, 0.5]
    );
    let e = parse_confidence_values("1\n0.5\n", p, 3).unwrap_err();
    assert!(
        e.to_string()
            .contains("2 confidence values for 3 result rows"),
        "{e}"
    );
    let e = parse_confidence_values("1\nhigh\n", p, 2).unwrap_err();
    assert!(matches!(e, EvalError::ConfidenceFile { .. }));
    assert!(
        e.to_string()
            .contains("seq_confidence.value: line 2: `high`"),
        "{e}"
    );
    let e = parse_confidence_values("1\n1\n1\n", p, 2).unwrap_err();
    assert!(e.to_string().contains("3 confidence values for 2"), "{e}");
    let values = [1.0, 0.123456789, 0.0];
    assert_eq!(format_confidence_values(&values), "1\n0.123456789\n0\n");
    let back = parse_confidence_values(&format_confidence_values(&values), p, 3).unwrap();
    assert_eq!(back, values);
}

#[test]
fn result_confidence_sources() {
    let dir = amcf_testdata::TestDir::new("longterm-sources");
    std::fs::write(dir.join("col.txt"), "1,1,5,5,1\n2,2,5,5,0.5\n").unwrap();
    std::fs::write(dir.join("file.txt"), "1,1,5,5\n2,2,5,5\n").unwrap();
    std::fs::write(confidence_path(&dir, "file"), "\n0.25\n").unwrap();
    std::fs::write(dir.join("none.txt"), "1,1,5,5\n2,2,5,5\n").unwrap();
    std::fs::write(dir.join("mixed.txt"), "1,1,5,5,1\n2,2,5,5\n").unwrap();
    let (b, c, s) = read_long_term_result(&dir, "col").unwrap();
    assert_eq!(
        (b.len(), c, s),
        (2, vec![1.0, 0.5], ConfidenceSource::Column)
    );
    let (_, c, s) = read_long_term_result(&dir, "file").unwrap();
    assert!(c[0].is_nan() && c[1] == 0.25);
    assert_eq!(s, ConfidenceSource::File(confidence_path(&dir, "file")));
    let (_, c, s) = read_long_term_result(&dir, "none").unwrap();
    assert_eq!((c, s), (vec![1.0, 1.0], ConfidenceSource::Constant));
    let e = read_long_term_result(&dir, "mixed").unwrap_err();
    assert!(
        e.to_string()
            .contains("mixed.txt: line 2 has no confidence"),
        "{e}"
    );
    assert!(matches!(
        read_long_term_result(&dir, "absent"),
        Err(EvalError::MissingFile { .. })
    ));
}

#[test]
fn thresholds_serialise_as_numbers_or_strings() {
    let s = |t: f64| {
        serde_json::to_value(LongTermEvalMeanJson {
            precision: 0.5,
            recall: 0.5,
            f: 0.5,
            threshold: t,
            fps: 1.0,
            fps_end_to_end: 1.0,
            frame_time: FrameTimes::default(),
        })
        .unwrap()["threshold"]
            .clone()
    };
    assert_eq!(s(0.25), serde_json::json!(0.25));
    assert_eq!(s(f64::NEG_INFINITY), serde_json::json!("-inf"));
    assert_eq!(s(f64::INFINITY), serde_json::json!("inf"));
}
