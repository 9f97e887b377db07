//! The server's HTTP interface, request by request: paths confined to the root, unknown
//! sessions, upload limits, unreadable files, and boxes equal to `amcf track`'s (the same
//! frames tracked by `amcf_eval` directly), for a first track and for a re-initialisation.

use std::path::Path;
use std::time::Duration;

use axum::body::Body;
use axum::http::{Method, Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::{json, Value};
use tower::ServiceExt;

use amcf::{Params, Preset};
use amcf_eval::frames::FrameSelection;
use amcf_eval::metrics::BBox;
use amcf_eval::results::format_results_with_state;
use amcf_eval::runner::Session;
use amcf_eval::source::Input;
use amcf_serve::api::{router, AppState};
use amcf_serve::ServeConfig;

/// A sequence folder of PNG frames with a bright square moving right, and its ground truth.
fn square(dir: &Path, frames: usize) {
    let img = dir.join("img");
    std::fs::create_dir_all(&img).unwrap();
    let (w, h) = amcf_testdata::SQUARE_SIZE;
    let mut lines = String::new();
    for k in 0..frames {
        let f =
            amcf_eval::render::RgbFrame::from_raw(w, h, amcf_testdata::square_frame(k)).unwrap();
        amcf_eval::render::write_png(&f, &img.join(format!("{:04}.png", k + 1))).unwrap();
        lines += &(amcf_testdata::square_box(k) + "\n");
    }
    std::fs::write(dir.join("groundtruth_rect.txt"), lines).unwrap();
}

struct Server {
    state: AppState,
    _dir: tempfile::TempDir,
    root: std::path::PathBuf,
}

fn server(max_upload: u64) -> Server {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("root");
    square(&root.join("seqs/square"), 12);
    std::fs::write(dir.path().join("secret.txt"), "not yours").unwrap();
    let state = AppState::new(&ServeConfig {
        root: root.clone(),
        host: [127, 0, 0, 1].into(),
        port: 0,
        max_upload,
    })
    .unwrap();
    Server {
        state,
        _dir: dir,
        root,
    }
}

async fn call(s: &Server, method: Method, uri: &str, body: Body) -> (StatusCode, Vec<u8>) {
    let req = Request::builder()
        .method(method)
        .uri(uri)
        .header("host", "127.0.0.1:8080")
        .header("content-type", "application/json")
        .body(body)
        .unwrap();
    let resp = router(s.state.clone()).oneshot(req).await.unwrap();
    let status = resp.status();
    let bytes = resp
        .into_body()
        .collect()
        .await
        .unwrap()
        .to_bytes()
        .to_vec();
    (status, bytes)
}

async fn call_json(s: &Server, method: Method, uri: &str, body: Value) -> (StatusCode, Value) {
    let (st, bytes) = call(s, method, uri, Body::from(body.to_string())).await;
    (st, serde_json::from_slice(&bytes).unwrap_or(Value::Null))
}

async fn get_json(s: &Server, uri: &str) -> (StatusCode, Value) {
    let (st, bytes) = call(s, Method::GET, uri, Body::empty()).await;
    (st, serde_json::from_slice(&bytes).unwrap_or(Value::Null))
}

async fn wait_done(s: &Server, id: u64) -> Value {
    for _ in 0..600 {
        let (st, v) = get_json(s, &format!("/api/sessions/{id}")).await;
        assert_eq!(st, StatusCode::OK);
        let targets = v["targets"].as_array().unwrap();
        if targets
            .iter()
            .all(|t| !t["status"]["running"].as_bool().unwrap())
        {
            return v;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    panic!("tracking did not finish");
}

/// Tracks with `request` (a track route body), waits for the end, and returns the OTB export's
/// rows (of `target`, or of the only target).
async fn track_rows(s: &Server, id: u64, request: Value, target: Option<u32>) -> Vec<String> {
    let (st, v) = call_json(
        s,
        Method::POST,
        &format!("/api/sessions/{id}/track"),
        request,
    )
    .await;
    assert_eq!(st, StatusCode::OK, "{v}");
    wait_done(s, id).await;
    export_rows(s, id, target).await
}

/// The OTB export's rows (of `target`, or of the only target).
async fn export_rows(s: &Server, id: u64, target: Option<u32>) -> Vec<String> {
    let t = target.map(|t| format!("&target={t}")).unwrap_or_default();
    let (st, txt) = call(
        s,
        Method::GET,
        &format!("/api/sessions/{id}/export?format=txt{t}"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::OK);
    String::from_utf8(txt)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// What `amcf track DIR --start START --init BOX` writes (the same library calls).
fn cli_rows(dir: &Path, start: usize, init: BBox) -> Vec<String> {
    let input = Input::open(dir).unwrap();
    let frames = input
        .frames(FrameSelection::new(start, None, 1).unwrap(), 3)
        .unwrap();
    let mut run = Session::new("square", &Params::preset(Preset::Uavdt), init).unwrap();
    let boxes: Vec<BBox> = frames
        .map(|f| run.track(&f.unwrap()).unwrap().bbox)
        .collect();
    format_results_with_state(&boxes, None, None)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

#[tokio::test]
async fn paths_outside_the_root_are_refused() {
    let s = server(1 << 20);
    let (st, v) = get_json(&s, "/api/browse?path=seqs").await;
    assert_eq!(st, StatusCode::OK);
    assert_eq!(v["entries"][0]["kind"], "sequence");
    assert_eq!(v["entries"][0]["path"], "seqs/square");
    for bad in [
        "..",
        "../secret.txt",
        "seqs/../../secret.txt",
        "/../secret.txt",
    ] {
        let (st, v) = get_json(&s, &format!("/api/browse?path={bad}")).await;
        assert_eq!(st, StatusCode::FORBIDDEN, "{bad}: {v}");
        let (st, _) = call_json(&s, Method::POST, "/api/sessions", json!({ "path": bad })).await;
        assert_eq!(st, StatusCode::FORBIDDEN, "{bad}");
    }
    #[cfg(unix)]
    {
        let outside = s.root.parent().unwrap().join("secret.txt");
        std::os::unix::fs::symlink(&outside, s.root.join("link.mp4")).unwrap();
        let (st, _) = call_json(
            &s,
            Method::POST,
            "/api/sessions",
            json!({"path": "link.mp4"}),
        )
        .await;
        assert_eq!(st, StatusCode::FORBIDDEN);
        let (_, v) = get_json(&s, "/api/browse?path=").await;
        assert!(!v.to_string().contains("link.mp4"), "{v}");
    }
    let (st, v) = get_json(&s, "/api/browse?path=nope").await;
    assert_eq!(st, StatusCode::NOT_FOUND, "{v}");
    let (st, _) = get_json(&s, "/etc/passwd").await;
    assert_eq!(st, StatusCode::NOT_FOUND);
}

/// A page on another domain that resolves its name to 127.0.0.1 (DNS rebinding) gets nothing.
#[tokio::test]
async fn requests_naming_another_host_are_refused() {
    let s = server(1 << 20);
    for (host, ok) in [
        ("127.0.0.1:8080", true),
        ("localhost:8080", true),
        ("[::1]:8080", true),
        ("LOCALHOST", true),
        ("evil.example:8080", false),
        ("127.0.0.1.evil.example", false),
        ("", false),
    ] {
        let mut req = Request::builder().uri("/api/browse?path=");
        if !host.is_empty() {
            req = req.header("host", host);
        }
        let resp = router(s.state.clone())
            .oneshot(req.body(Body::empty()).unwrap())
            .await
            .unwrap();
        let want = if ok {
            StatusCode::OK
        } else {
            StatusCode::FORBIDDEN
        };
        assert_eq!(resp.status(), want, "{host:?}");
    }
}

#[tokio::test]
async fn unknown_sessions_are_not_found() {
    let s = server(1 << 20);
    for (m, uri) in [
        (Method::GET, "/api/sessions/42"),
        (Method::GET, "/api/sessions/42/frames/1"),
        (Method::GET, "/api/sessions/42/events"),
        (Method::GET, "/api/sessions/42/export"),
        (Method::POST, "/api/sessions/42/cancel"),
        (Method::DELETE, "/api/sessions/42"),
    ] {
        let (st, body) = call(&s, m.clone(), uri, Body::empty()).await;
        assert_eq!(st, StatusCode::NOT_FOUND, "{m} {uri}");
        let v: Value = serde_json::from_slice(&body).unwrap();
        assert!(v["error"].as_str().unwrap().contains("42"), "{v}");
    }
    let (st, _) = call_json(
        &s,
        Method::POST,
        "/api/sessions/42/track",
        json!({"frame": 1, "box": [1, 1, 5, 5]}),
    )
    .await;
    assert_eq!(st, StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn uploads_are_capped_checked_and_removed_at_exit() {
    let s = server(1000);
    let uploads = s.state.uploads_dir().to_path_buf();
    assert!(uploads.is_dir());
    let (st, body) = call(
        &s,
        Method::PUT,
        "/api/upload?name=big.mp4",
        Body::from(vec![0u8; 5000]),
    )
    .await;
    assert_eq!(
        st,
        StatusCode::PAYLOAD_TOO_LARGE,
        "{}",
        String::from_utf8_lossy(&body)
    );
    // A corrupt video (or one this build cannot decode) is a clear error, and is not kept.
    let (st, body) = call(
        &s,
        Method::PUT,
        "/api/upload?name=../../clip.mp4",
        Body::from(vec![7u8; 600]),
    )
    .await;
    assert_eq!(st, StatusCode::UNPROCESSABLE_ENTITY);
    let msg = String::from_utf8_lossy(&body).into_owned();
    assert!(msg.contains("clip.mp4"), "{msg}");
    assert_eq!(std::fs::read_dir(&uploads).unwrap().count(), 0);
    let (st, _) = call(
        &s,
        Method::PUT,
        "/api/upload?name=notes.txt",
        Body::from("x"),
    )
    .await;
    assert_eq!(st, StatusCode::UNPROCESSABLE_ENTITY);
    s.state.close();
    assert!(!uploads.exists());
}

#[tokio::test]
async fn tracked_and_re_initialised_boxes_equal_amcf_tracks() {
    let s = server(1 << 20);
    let (st, v) = call_json(
        &s,
        Method::POST,
        "/api/sessions",
        json!({"path": "seqs/square"}),
    )
    .await;
    assert_eq!(st, StatusCode::OK, "{v}");
    let id = v["id"].as_u64().unwrap();
    assert_eq!(
        (v["frames"].as_u64(), v["width"].as_u64()),
        (Some(12), Some(96))
    );
    assert_eq!(v["groundtruth"][0], json!([31.0, 27.0, 16.0, 16.0]));
    let (st, png) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/frames/3"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::OK);
    assert!(png.starts_with(b"\x89PNG"));
    let (st, _) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/frames/13"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::NOT_FOUND);

    // Bad requests.
    for bad in [
        json!({"frame": 0, "box": [31, 27, 16, 16]}),
        json!({"frame": 13, "box": [31, 27, 16, 16]}),
        json!({"frame": 1, "box": [31, 27, 0, 16]}),
        json!({"frame": 1, "box": [31, 27, 16, 16], "preset": "fast"}),
    ] {
        let (st, v) = call_json(&s, Method::POST, &format!("/api/sessions/{id}/track"), bad).await;
        assert_eq!(st, StatusCode::BAD_REQUEST, "{v}");
    }

    let init = BBox::new(31.0, 27.0, 16.0, 16.0);
    let (st, _) = call_json(
        &s,
        Method::POST,
        &format!("/api/sessions/{id}/track"),
        json!({"frame": 1, "box": [31, 27, 16, 16], "preset": "uavdt"}),
    )
    .await;
    assert_eq!(st, StatusCode::OK);
    let v = wait_done(&s, id).await;
    assert_eq!(v["targets"][0]["id"], 1);
    assert_eq!(v["targets"][0]["status"]["tracked"], 12);
    assert!(v["targets"][0]["results"][5]["iou"].as_f64().unwrap() > 0.5);
    let dir = s.root.join("seqs/square");
    let rows = export_rows(&s, id, None).await;
    assert_eq!(rows, cli_rows(&dir, 1, init));

    // Re-initialise at frame 7 with another box: frames 1-6 stay, 7-12 are the new run.
    let again = BBox::new(44.0, 26.0, 17.0, 17.0);
    let after = track_rows(&s, id, json!({"frame": 7, "box": [44, 26, 17, 17]}), None).await;
    assert_eq!(after[..6], rows[..6]);
    assert_eq!(after[6..], cli_rows(&dir, 7, again)[..]);

    let (_, csv) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/export?format=csv"),
        Body::empty(),
    )
    .await;
    let csv = String::from_utf8(csv).unwrap();
    assert!(
        csv.starts_with("target,frame,x,y,w,h,confidence,state\n1,1,31,27,16,16,1,tracking\n"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 13);
    let (_, j) = get_json(&s, &format!("/api/sessions/{id}/export?format=json")).await;
    assert_eq!(j["targets"][0]["frames"].as_array().unwrap().len(), 12);
    let (st, _) = get_json(&s, &format!("/api/sessions/{id}/export?format=xml")).await;
    assert_eq!(st, StatusCode::BAD_REQUEST);

    // The frames with the boxes drawn.
    let (st, gif) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/export?format=gif"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::OK);
    assert!(gif.starts_with(b"GIF89a"));
    let frames = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&gif)).unwrap();
    assert_eq!(image::AnimationDecoder::into_frames(frames).count(), 12);
    let (st, mp4) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/export?format=mp4"),
        Body::empty(),
    )
    .await;
    if cfg!(feature = "video") {
        assert_eq!(st, StatusCode::OK);
        assert!(mp4.len() > 100);
    } else {
        assert_eq!(st, StatusCode::UNPROCESSABLE_ENTITY);
        assert!(String::from_utf8_lossy(&mp4).contains("video"));
    }
    assert_eq!(std::fs::read_dir(s.state.uploads_dir()).unwrap().count(), 0);

    // A second target tracks on its own; the first keeps its boxes.
    for bad in [0, 65] {
        let (st, _) = call_json(
            &s,
            Method::POST,
            &format!("/api/sessions/{id}/track"),
            json!({"frame": 1, "box": [31, 27, 16, 16], "target": bad}),
        )
        .await;
        assert_eq!(st, StatusCode::BAD_REQUEST);
    }
    let second = BBox::new(29.0, 25.0, 20.0, 20.0);
    let (st, _) = call_json(
        &s,
        Method::POST,
        &format!("/api/sessions/{id}/track"),
        json!({"frame": 3, "box": [29, 25, 20, 20], "target": 2}),
    )
    .await;
    assert_eq!(st, StatusCode::OK);
    let v = wait_done(&s, id).await;
    assert_eq!(v["targets"].as_array().unwrap().len(), 2);
    let (st, _) = get_json(&s, &format!("/api/sessions/{id}/export?format=txt")).await;
    assert_eq!(st, StatusCode::BAD_REQUEST);
    let two = export_rows(&s, id, Some(2)).await;
    assert_eq!(two[..2], ["NaN,NaN,NaN,NaN", "NaN,NaN,NaN,NaN"]);
    assert_eq!(two[2..], cli_rows(&dir, 3, second)[..]);
    assert_eq!(export_rows(&s, id, Some(1)).await, after);
    let (st, gif) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/export?format=gif"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::OK);
    assert!(gif.starts_with(b"GIF89a"));
    let (st, _) = call(
        &s,
        Method::DELETE,
        &format!("/api/sessions/{id}/targets/2"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::NO_CONTENT);
    let (st, _) = call(
        &s,
        Method::DELETE,
        &format!("/api/sessions/{id}/targets/2"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::NOT_FOUND);
    let (st, _) = get_json(
        &s,
        &format!("/api/sessions/{id}/export?format=txt&target=2"),
    )
    .await;
    assert_eq!(st, StatusCode::NOT_FOUND);
    let (st, _) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/export?format=txt"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::OK);

    // Closing frees it.
    assert_eq!(s.state.sessions().len(), 1);
    let (st, _) = call(
        &s,
        Method::DELETE,
        &format!("/api/sessions/{id}"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::NO_CONTENT);
    assert!(s.state.sessions().is_empty());
}

#[tokio::test]
async fn the_page_is_served_from_the_binary() {
    let s = server(1 << 20);
    for (uri, needle) in [
        ("/", "<canvas id=\"canvas\""),
        ("/app.js", "EventSource"),
        ("/app.css", "canvas"),
    ] {
        let (st, body) = call(&s, Method::GET, uri, Body::empty()).await;
        assert_eq!(st, StatusCode::OK);
        let text = String::from_utf8(body).unwrap();
        assert!(text.contains(needle), "{uri}");
        // Nothing from elsewhere: the page works offline.
        assert!(
            !text.contains("http://") && !text.contains("https://"),
            "{uri}"
        );
    }
}

/// An uploaded video: opened, its frames served, tracked to the boxes `amcf track VIDEO` gives.
#[cfg(feature = "video")]
#[tokio::test]
async fn an_uploaded_video_tracks_like_amcf_track() {
    let s = server(1 << 24);
    let dir = tempfile::tempdir().unwrap();
    let clip = dir.path().join("square.mp4");
    {
        let seq = amcf_eval::dataset::Sequence::open(&s.root.join("seqs/square")).unwrap();
        let mut sink = amcf_eval::video::FrameSink::create(&clip, 96, 72, 25.0).unwrap();
        for k in 0..seq.len() {
            let f = seq.load_frame(k).unwrap();
            let rgb = amcf_eval::render::RgbFrame::from_raw(96, 72, f.into_data()).unwrap();
            sink.push(k + 1, &rgb).unwrap();
        }
        sink.finish().unwrap();
    }
    let bytes = std::fs::read(&clip).unwrap();
    let (st, body) = call(
        &s,
        Method::PUT,
        "/api/upload?name=square.mp4",
        Body::from(bytes),
    )
    .await;
    assert_eq!(st, StatusCode::OK, "{}", String::from_utf8_lossy(&body));
    let v: Value = serde_json::from_slice(&body).unwrap();
    let id = v["id"].as_u64().unwrap();
    assert_eq!(
        (v["frames"].as_u64(), v["width"].as_u64()),
        (Some(12), Some(96))
    );
    let (st, png) = call(
        &s,
        Method::GET,
        &format!("/api/sessions/{id}/frames/4"),
        Body::empty(),
    )
    .await;
    assert_eq!(st, StatusCode::OK);
    assert!(png.starts_with(b"\x89PNG"));
    let rows = track_rows(&s, id, json!({"frame": 1, "box": [31, 27, 16, 16]}), None).await;
    assert_eq!(rows, cli_rows(&clip, 1, BBox::new(31.0, 27.0, 16.0, 16.0)));
    let uploads = s.state.uploads_dir().to_path_buf();
    s.state.close();
    assert!(!uploads.exists());
}
