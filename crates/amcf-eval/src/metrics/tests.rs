//! Tests of the OPE metrics: worked examples, NaN rules, thresholds and aggregation.

use super::*;

fn b(x: f64, y: f64, w: f64, h: f64) -> BBox {
    BBox::new(x, y, w, h)
}

#[test]
fn centre_uses_inclusive_pixel_convention() {
    // 10 px wide starting at column 1 covers 1..=10: centre 5.5.
    assert_eq!(b(1.0, 1.0, 10.0, 4.0).centre(), (5.5, 2.5));
    assert_eq!(b(3.0, 7.0, 1.0, 1.0).centre(), (3.0, 7.0));
}

#[test]
fn iou_by_hand() {
    // a covers columns 1..=10, rows 1..=10; b covers 6..=15, 6..=15: overlap 5x5 = 25.
    let a = b(1.0, 1.0, 10.0, 10.0);
    let c = b(6.0, 6.0, 10.0, 10.0);
    assert_eq!(iou(&a, &c), 25.0 / 175.0);
    assert_eq!(iou(&c, &a), 25.0 / 175.0);
    assert!((iou_got10k(&a, &c) - 25.0 / 175.0).abs() < 1e-15);
    assert_eq!(iou(&a, &a), 1.0);
    // Touching but not overlapping: a ends at column 10, d starts at 11.
    let d = b(11.0, 1.0, 5.0, 10.0);
    assert_eq!(iou(&a, &d), 0.0);
    assert_eq!(iou_got10k(&a, &d), 0.0);
    // Contained box: 2x2 inside 10x10.
    assert_eq!(iou(&a, &b(3.0, 3.0, 2.0, 2.0)), 4.0 / 100.0);
}

#[test]
fn centre_error_by_hand() {
    // centres (5.5, 5.5) and (8.5, 9.5): distance 5.
    assert_eq!(
        centre_error(&b(1.0, 1.0, 10.0, 10.0), &b(4.0, 5.0, 10.0, 10.0)),
        5.0
    );
}

#[test]
fn nan_handling_in_overlaps() {
    let g = b(1.0, 1.0, 10.0, 10.0);
    // NaN width: the area is NaN, so is the IoU (both toolkits).
    assert!(iou(&b(1.0, 1.0, f64::NAN, 10.0), &g).is_nan());
    assert!(iou_got10k(&b(1.0, 1.0, f64::NAN, 10.0), &g).is_nan());
    // NaN x alone: MATLAB's min/max ignore NaN, so calcRectInt uses the GT's extent in x:
    // iw = 10, ih = 10 (rows 1..=10 against 1..=10), areas 100 + 100.
    assert_eq!(iou(&b(f64::NAN, 1.0, 10.0, 10.0), &g), 100.0 / 100.0);
    // numpy propagates it.
    assert!(iou_got10k(&b(f64::NAN, 1.0, 10.0, 10.0), &g).is_nan());
}

#[test]
fn thresholds() {
    let t = success_thresholds();
    assert_eq!((t[0], t[10], t[20]), (0.0, 0.5, 1.0));
    for (k, v) in t.iter().enumerate() {
        assert!((v - k as f64 / 20.0).abs() < 1e-15);
    }
    // A tie: an IoU of exactly 13/20 is not a success at k = 13 (strict >).
    assert_eq!(t[13], 13.0 / 20.0);
}

#[test]
fn replacement_rule() {
    let gt = vec![b(1.0, 1.0, 10.0, 10.0); 6];
    let res = vec![
        b(50.0, 50.0, 10.0, 10.0),             // frame 1: forced to GT afterwards
        BBox::NAN,                             // all NaN: copies the ORIGINAL row 1
        b(2.0, 1.0, 10.0, 10.0),               // valid
        b(9.0, 9.0, 0.0, 10.0),                // w <= 0: copies row 3
        b(9.0, 9.0, 10.0, -1.0),               // h <= 0: copies row 4 (= row 3)
        b(f64::NAN, f64::NAN, f64::NAN, 10.0), // partial NaN: kept
    ];
    let e = frame_errors(&res, &gt, Protocol::OtbMatlab).unwrap();
    // Frame 1: forced, IoU 1, error 0.
    assert_eq!((e.iou[0], e.centre_error[0]), (1.0, 0.0));
    // Frame 2: original row 1 (50,50) -> centre (54.5,54.5) vs (5.5,5.5).
    assert_eq!(e.iou[1], 0.0);
    assert_eq!(e.centre_error[1], (2.0f64 * 49.0 * 49.0).sqrt());
    // Frames 3-5: (2,1,10,10): overlap 9x10 = 90, union 110, error 1.
    for i in 2..5 {
        assert_eq!(e.iou[i], 90.0 / 110.0, "frame {}", i + 1);
        assert_eq!(e.centre_error[i], 1.0, "frame {}", i + 1);
    }
    // Frame 6: not replaced, undefined.
    assert!(e.iou[5].is_nan());
    assert!(e.centre_error[5].is_nan());
}

#[test]
fn no_replacement_when_gt_has_nan() {
    let gt = vec![b(1.0, 1.0, 10.0, 10.0), BBox::NAN, b(1.0, 1.0, 10.0, 10.0)];
    let res = vec![b(1.0, 1.0, 10.0, 10.0), BBox::NAN, BBox::NAN];
    let e = frame_errors(&res, &gt, Protocol::OtbMatlab).unwrap();
    // Frame 2: GT absent -> -1, -1.
    assert_eq!((e.iou[1], e.centre_error[1]), (-1.0, -1.0));
    // Frame 3: copies row 2, which stayed NaN (its GT had NaN): undefined.
    assert!(e.iou[2].is_nan());
    assert!(e.centre_error[2].is_nan());
}

#[test]
fn invalid_gt_gets_minus_one_and_counts_precise_never_successful() {
    // A border box (x = 0) and an absent one: -1 in both vectors.
    let gt = vec![b(1.0, 1.0, 10.0, 10.0), b(0.0, 5.0, 10.0, 10.0), BBox::NAN];
    let res = vec![b(1.0, 1.0, 10.0, 10.0); 3];
    let e = frame_errors(&res, &gt, Protocol::OtbMatlab).unwrap();
    assert_eq!(e.iou, vec![1.0, -1.0, -1.0]);
    assert_eq!(e.centre_error, vec![0.0, -1.0, -1.0]);
    let s =
        SequenceScore::from_errors(&e, Protocol::OtbMatlab, Denominator::AnnotationRows).unwrap();
    // Precise at every threshold (including 0 px), successful only in frame 1.
    assert!(s
        .precision_curve
        .iter()
        .all(|&p| p == 3.0 / (3.0 + MATLAB_EPS)));
    assert_eq!(s.success_curve[0], 1.0 / (3.0 + MATLAB_EPS));
    // got10k: the border box is an ordinary frame, the NaN frame is removed.
    let g = frame_errors(&res, &gt, Protocol::Got10k).unwrap();
    assert_eq!(g.counted_frames, 2);
    // Centres (5.5, 5.5) and (4.5, 9.5); overlap 9 x 6 = 54 of 100 + 100 - 54.
    assert_eq!(g.centre_error[1], 17f64.sqrt());
    assert!((g.iou[1] - 54.0 / 146.0).abs() < 1e-15);
    assert!(g.iou[2].is_nan());
}

#[test]
fn got10k_forces_frame_one_but_does_not_replace() {
    let gt = vec![b(1.0, 1.0, 10.0, 10.0); 2];
    let res = vec![b(100.0, 1.0, 10.0, 10.0), b(1.0, 1.0, 0.0, 10.0)];
    let g = frame_errors(&res, &gt, Protocol::Got10k).unwrap();
    // 100 / (100 + eps) rounds to exactly 1.
    assert_eq!(g.iou[0], 1.0);
    assert_eq!(g.centre_error[0], 0.0);
    // w = 0: IoU 0, centre (0.5, 5.5) vs (5.5, 5.5): 5 px.
    assert_eq!(g.iou[1], 0.0);
    assert_eq!(g.centre_error[1], 5.0);
    // MATLAB would have replaced it by the original frame 1 (100,1,10,10).
    let m = frame_errors(&res, &gt, Protocol::OtbMatlab).unwrap();
    assert_eq!(m.centre_error[1], 99.0);
}

#[test]
fn three_frame_sequence_by_hand() {
    // GT 10x10 at (1,1) in every frame.
    // Frame 1: forced -> IoU 1, err 0.
    // Frame 2: (3,1,10,10): overlap 8x10 = 80, union 120, IoU 2/3; err 2.
    // Frame 3: (1,21,10,10): IoU 0; err 20 (exactly on the 20 px threshold, counted: <=).
    let gt = vec![b(1.0, 1.0, 10.0, 10.0); 3];
    let res = vec![
        b(500.0, 500.0, 3.0, 3.0),
        b(3.0, 1.0, 10.0, 10.0),
        b(1.0, 21.0, 10.0, 10.0),
    ];
    let s = score_sequence(&res, &gt, Protocol::OtbMatlab, Denominator::AnnotationRows).unwrap();
    let l = 3.0 + MATLAB_EPS;
    let mut p = [0.0; 51];
    for (k, v) in p.iter_mut().enumerate() {
        *v = match k {
            0 | 1 => 1.0 / l,
            2..=19 => 2.0 / l,
            _ => 3.0 / l,
        };
    }
    assert_eq!(s.precision_curve, p);
    // IoU 2/3 > θ for θ = 0 .. 0.65 (k = 0..=13); IoU 1 > θ for k = 0..=19; never at θ = 1.
    let mut su = [0.0; 21];
    for (k, v) in su.iter_mut().enumerate() {
        *v = match k {
            0..=13 => 2.0 / l,
            14..=19 => 1.0 / l,
            _ => 0.0,
        };
    }
    assert_eq!(s.success_curve, su);
    assert_eq!(s.precision_20, 3.0 / l);
    assert_eq!(s.success_50, 2.0 / l);
    assert!((s.auc - (14.0 * 2.0 + 6.0) / (21.0 * 3.0)).abs() < 1e-15);

    // UAVDT denominator: the same counts over len = 4.
    let d = score_sequence(&res, &gt, Protocol::OtbMatlab, Denominator::ResultLen(4)).unwrap();
    assert_eq!(d.precision_20, 3.0 / (4.0 + MATLAB_EPS));
    // got10k: same frames (no NaN, no replacement needed), no eps.
    let g = score_sequence(&res, &gt, Protocol::Got10k, Denominator::AnnotationRows).unwrap();
    assert_eq!(g.precision_20, 1.0);
    assert_eq!(g.success_curve[13], 2.0 / 3.0);
    assert_eq!(g.success_curve[14], 1.0 / 3.0);
}

#[test]
fn strict_success_inclusive_precision_at_thresholds() {
    // IoU exactly 0.5: (1,1,10,10) vs (1,1,10,20) -> 100 / 200.
    let gt = vec![b(1.0, 1.0, 10.0, 10.0), b(1.0, 1.0, 10.0, 20.0)];
    let res = vec![gt[0], b(1.0, 1.0, 10.0, 10.0)];
    let e = frame_errors(&res, &gt, Protocol::OtbMatlab).unwrap();
    assert_eq!(e.iou[1], 0.5);
    // Centre (5.5,5.5) vs (5.5,10.5): exactly 5 px.
    assert_eq!(e.centre_error[1], 5.0);
    let s =
        SequenceScore::from_errors(&e, Protocol::OtbMatlab, Denominator::AnnotationRows).unwrap();
    let l = 2.0 + MATLAB_EPS;
    assert_eq!(s.success_curve[9], 2.0 / l); // 0.45 < 0.5
    assert_eq!(s.success_curve[10], 1.0 / l); // 0.5 > 0.5 is false
    assert_eq!(s.precision_curve[4], 1.0 / l);
    assert_eq!(s.precision_curve[5], 2.0 / l); // 5 <= 5
}

#[test]
fn errors_on_bad_lengths() {
    let gt = vec![b(1.0, 1.0, 10.0, 10.0); 3];
    let res = vec![b(1.0, 1.0, 10.0, 10.0); 2];
    assert!(matches!(
        frame_errors(&res, &gt, Protocol::OtbMatlab),
        Err(EvalError::LengthMismatch {
            results: 2,
            annotation: 3
        })
    ));
    assert!(matches!(
        frame_errors(&[], &[], Protocol::Got10k),
        Err(EvalError::EmptySequence)
    ));
    assert!(matches!(
        score_sequence(&gt, &gt, Protocol::OtbMatlab, Denominator::ResultLen(0)),
        Err(EvalError::ZeroLength { frames: 3 })
    ));
    let absent = vec![BBox::NAN; 2];
    assert!(matches!(
        score_sequence(
            &absent,
            &absent,
            Protocol::Got10k,
            Denominator::AnnotationRows
        ),
        Err(EvalError::NoValidFrames)
    ));
    assert!(matches!(
        aggregate(&[], Protocol::OtbMatlab),
        Err(EvalError::NoSequences)
    ));
}

#[test]
fn aggregation_equal_weights_and_zero_row_dropping() {
    let mut p1 = [0.0; 51];
    p1[20] = 1.0;
    let mut s1 = [0.0; 21];
    s1[0] = 0.42;
    let a = SequenceScore::from_curves(p1, s1);
    let mut p2 = [0.0; 51];
    p2[20] = 0.5;
    let b_ = SequenceScore::from_curves(p2, [0.0; 21]); // all-zero success row
    let m = aggregate(&[a, b_], Protocol::OtbMatlab).unwrap();
    assert_eq!(m.precision_20, 0.75);
    // The zero success row is dropped: the mean is row a's.
    assert_eq!(m.success_curve[0], 0.42);
    assert_eq!(m.auc, 0.42 / 21.0);
    assert_eq!(m.sequences, 2);
    // got10k keeps it.
    let g = aggregate(&[a, b_], Protocol::Got10k).unwrap();
    assert_eq!(g.success_curve[0], 0.21);
    // Every row dropped: zeros.
    let z = aggregate(&[b_], Protocol::OtbMatlab).unwrap();
    assert_eq!(z.auc, 0.0);
}
