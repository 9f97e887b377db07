//! Tests of reading datasets: ground-truth files, frame order and image decoding.

use super::*;

fn p() -> &'static Path {
    Path::new("gt.txt")
}

/// The JPEG decoder carries libjpeg-turbo's SIMD code (mozjpeg-sys's `nasm_simd`, which needs
/// NASM at build time and otherwise falls back to the C code with only a build warning):
/// the same pixels, but decoding 720p frames about 2.8 times as fast, which end-to-end tracking
/// depends on. Under CI (which installs NASM) its absence is a failure.
#[cfg(all(feature = "libjpeg", target_arch = "x86_64"))]
#[test]
fn jpeg_decoder_is_built_with_simd() {
    extern "C" {
        /// libjpeg-turbo's own query (`jsimd.c`; `jsimd_none.c`, built without SIMD, returns
        /// 0): whether the accurate integer IDCT runs in SIMD on this CPU.
        fn jsimd_can_idct_islow() -> std::os::raw::c_int;
    }
    // SAFETY: no arguments; the function only detects the CPU's features (once).
    let simd = unsafe { jsimd_can_idct_islow() } != 0;
    let msg = "libjpeg-turbo was built without its SIMD code (install NASM and rebuild): \
               the same pixels, decoded about a third as fast";
    if std::env::var_os("CI").is_some_and(|v| v == "true") {
        assert!(simd, "{msg}");
    } else if !simd {
        eprintln!("note: {msg}");
    }
}

#[test]
fn separators_and_nan_rows() {
    let text = "1,2,3,4\n5 6 7 8\n9\t10\t11\t12\n13, 14 ,15\t 16\nNaN,NaN,NaN,NaN\nnan nan nan nan\n1.5,.5,7.,-2e1\r\n\n  \n";
    let b = parse_groundtruth(text, p()).unwrap();
    assert_eq!(b.len(), 7);
    assert_eq!(b[0], BBox::new(1.0, 2.0, 3.0, 4.0));
    assert_eq!(b[1], BBox::new(5.0, 6.0, 7.0, 8.0));
    assert_eq!(b[2], BBox::new(9.0, 10.0, 11.0, 12.0));
    assert_eq!(b[3], BBox::new(13.0, 14.0, 15.0, 16.0));
    assert!(b[4].all_nan() && b[5].all_nan());
    assert_eq!(b[6], BBox::new(1.5, 0.5, 7.0, -20.0));
    // No trailing newline, UTF-8 BOM.
    let b = parse_groundtruth("\u{feff}1,2,3,4\n5,6,7,8", p()).unwrap();
    assert_eq!(b[1], BBox::new(5.0, 6.0, 7.0, 8.0));
}

#[test]
fn parse_errors_name_file_and_line() {
    match parse_groundtruth("1,2,3,4\n1,2,3\n", p()) {
        Err(EvalError::ColumnCount {
            line: 2,
            found: 3,
            expected: "4",
            ref path,
        }) => assert_eq!(path, p()),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        parse_groundtruth("1,2,3,4,5\n", p()),
        Err(EvalError::ColumnCount {
            line: 1,
            found: 5,
            ..
        })
    ));
    let e = parse_groundtruth("1,2,3,4\n\n1,2,x3,4\n", p()).unwrap_err();
    // The blank line comes first.
    assert!(matches!(e, EvalError::Parse { line: 2, .. }), "{e}");
    let e = parse_groundtruth("1,2,3,4\n1,2,abc,4\n", p()).unwrap_err();
    assert!(matches!(e, EvalError::Parse { line: 2, .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("gt.txt:2") && msg.contains("`abc`"), "{msg}");
    assert!(matches!(
        parse_groundtruth("1,,2,3\n", p()),
        Err(EvalError::Parse { line: 1, .. })
    ));
    assert!(matches!(
        parse_groundtruth("1,2,inf,3\n", p()),
        Err(EvalError::Parse { line: 1, .. })
    ));
    assert!(matches!(
        parse_groundtruth("\n\n", p()),
        Err(EvalError::Parse { line: 1, .. })
    ));
    // Results may carry a 5th column.
    let (b, c) = parse_rows("1,2,3,4,0.9\n1 2 3 4\n", p(), true).unwrap();
    assert_eq!(b.len(), 2);
    assert_eq!(c, vec![Some(0.9), None]);
    assert!(matches!(
        parse_rows("1,2,3,4,5,6\n", p(), true),
        Err(EvalError::ColumnCount {
            found: 6,
            expected: "4 or 5",
            ..
        })
    ));
}

#[test]
fn natural_sort() {
    let mut v = vec![
        "10.jpg",
        "2.jpg",
        "1.jpg",
        "img10b.png",
        "img10a.png",
        "img9.png",
    ];
    v.sort_by(|a, b| natural_cmp(a, b));
    assert_eq!(
        v,
        [
            "1.jpg",
            "2.jpg",
            "10.jpg",
            "img9.png",
            "img10a.png",
            "img10b.png"
        ]
    );
    assert_eq!(natural_cmp("000002.jpg", "000010.jpg"), Ordering::Less);
    assert_eq!(natural_cmp("02.jpg", "2.jpg"), "02.jpg".cmp("2.jpg"));
    assert_eq!(natural_cmp("a", "a1"), Ordering::Less);
    assert_eq!(natural_cmp("x", "x"), Ordering::Equal);
}

#[test]
fn owned_frame_checks_its_buffer() {
    assert!(OwnedFrame::new(2, 2, PixelFormat::Rgb8, vec![0; 12]).is_some());
    assert!(OwnedFrame::new(2, 2, PixelFormat::Rgb8, vec![0; 11]).is_none());
    assert!(OwnedFrame::new(0, 2, PixelFormat::Gray8, vec![]).is_none());
    assert!(OwnedFrame::new(1, 1, PixelFormat::Rgba8, vec![0; 4]).is_none());
    let f = OwnedFrame::new(3, 1, PixelFormat::Gray8, vec![1, 2, 3]).unwrap();
    let v = f.as_frame();
    assert_eq!((v.width(), v.height(), v.stride()), (3, 1, 3));
    assert_eq!(v.format(), PixelFormat::Gray8);
}

#[test]
fn jpeg_completeness() {
    assert!(jpeg_is_complete(
        b"\xff\xd8..\xff\xda scan \xff\x00 \xff\xd9"
    ));
    assert!(jpeg_is_complete(b"\xff\xd8\xff\xda\xff\xd9 trailing"));
    assert!(!jpeg_is_complete(b"\xff\xd8..\xff\xda scan cut"));
    // A thumbnail's EOI before the main scan does not count.
    assert!(!jpeg_is_complete(b"\xff\xd8\xff\xda\xff\xd9\xff\xda cut"));
    assert!(!jpeg_is_complete(b""));
}

#[test]
fn decode_rejects_garbage() {
    let e = decode_frame(b"\xff\xd8\xff\xe0garbage", Path::new("bad.jpg")).unwrap_err();
    assert!(matches!(e, EvalError::Decode { .. }));
    assert!(e.to_string().contains("bad.jpg"), "{e}");
    let e = decode_frame(b"hello", Path::new("x.bin")).unwrap_err();
    assert!(matches!(e, EvalError::Decode { .. }), "{e}");
}
