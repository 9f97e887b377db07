//! The HTTP interface: the embedded page, the JSON routes and the event stream.
//!
//! | route | what |
//! |---|---|
//! | `GET /` , `/app.js`, `/app.css` | the page (embedded in the binary; no external resource) |
//! | `GET /api/browse?path=REL` | the folders, sequences and videos in a folder under the root |
//! | `POST /api/sessions` `{"path": REL}` | opens a sequence folder or a video under the root |
//! | `PUT /api/upload?name=FILE` (body: the file) | uploads a video and opens it |
//! | `GET /api/sessions/{id}` | the session: frames, size, ground truth, each target's results and status |
//! | `GET /api/sessions/{id}/frames/{n}` | frame `n` (1-based) as an image |
//! | `POST /api/sessions/{id}/track` `{"frame": n, "box": [x,y,w,h], "preset": P, "target": t}` | tracks target `t` (default 1; a new number adds a target) from frame `n` with the box (a re-initialisation when it has results) |
//! | `POST /api/sessions/{id}/cancel[?target=t]` | stops tracking (one target, or all) |
//! | `DELETE /api/sessions/{id}/targets/{t}` | removes a target |
//! | `GET /api/sessions/{id}/events` | server-sent events: `results` with the frames changed, every target's status and the targets removed |
//! | `GET /api/sessions/{id}/export?format=txt\|csv\|json\|gif\|mp4[&target=t]` | the boxes (`txt`: of one target), or the frames with them drawn |
//! | `DELETE /api/sessions/{id}` | closes the session and frees its tracker |

use std::collections::BTreeMap;
use std::convert::Infallible;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use axum::body::Body;
use axum::extract::{DefaultBodyLimit, Path as UrlPath, Query, Request, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::{self, Next};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{delete, get, post, put};
use axum::{Json, Router};
use futures_util::stream::{self, Stream, StreamExt};
use serde::{Deserialize, Serialize};
use tokio::io::AsyncWriteExt;

use amcf::Preset;
use amcf_eval::metrics::BBox;
use amcf_eval::results::format_results_with_state;
use amcf_eval::source::is_video_path;

use crate::paths::Root;
use crate::sessions::{FrameResult, Session, Sessions, Status};
use crate::{ServeConfig, ServeError};

const INDEX_HTML: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const APP_CSS: &str = include_str!("../assets/app.css");

/// What every handler shares.
#[derive(Clone)]
pub struct AppState {
    inner: Arc<Inner>,
}

struct Inner {
    root: Root,
    sessions: Sessions,
    max_upload: u64,
    /// Bound to loopback: only requests naming a loopback host are served.
    loopback: bool,
    uploads: std::sync::Mutex<Option<tempfile::TempDir>>,
    uploads_dir: PathBuf,
}

impl AppState {
    /// The state of a server set up as `cfg` says; uploads go to a new temporary folder.
    pub fn new(cfg: &ServeConfig) -> Result<Self, ServeError> {
        let root = Root::new(&cfg.root)?;
        let uploads = tempfile::Builder::new()
            .prefix("amcf-serve-uploads-")
            .tempdir()
            .map_err(|e| ServeError::Internal(format!("cannot create the upload folder: {e}")))?;
        let uploads_dir = uploads.path().to_path_buf();
        Ok(AppState {
            inner: Arc::new(Inner {
                root,
                sessions: Sessions::default(),
                max_upload: cfg.max_upload,
                loopback: cfg.host.is_loopback(),
                uploads: std::sync::Mutex::new(Some(uploads)),
                uploads_dir,
            }),
        })
    }

    /// The folder uploads are kept in (removed by [`AppState::close`]).
    pub fn uploads_dir(&self) -> &Path {
        &self.inner.uploads_dir
    }

    /// The open sessions.
    pub fn sessions(&self) -> &Sessions {
        &self.inner.sessions
    }

    /// Closes every session and removes the uploads.
    pub fn close(&self) {
        self.inner.sessions.clear();
        if let Ok(mut u) = self.inner.uploads.lock() {
            if let Some(dir) = u.take() {
                let _ = dir.close();
            }
        }
    }
}

/// The routes over `state`.
pub fn router(state: AppState) -> Router {
    let limit = usize::try_from(state.inner.max_upload).unwrap_or(usize::MAX);
    Router::new()
        .route(
            "/",
            get(|| async { page(INDEX_HTML, "text/html; charset=utf-8") }),
        )
        .route(
            "/app.js",
            get(|| async { page(APP_JS, "text/javascript; charset=utf-8") }),
        )
        .route(
            "/app.css",
            get(|| async { page(APP_CSS, "text/css; charset=utf-8") }),
        )
        .route("/api/browse", get(browse))
        .route("/api/sessions", post(open_session))
        .route(
            "/api/upload",
            put(upload).layer(DefaultBodyLimit::max(limit)),
        )
        .route(
            "/api/sessions/{id}",
            get(session_info).delete(close_session),
        )
        .route("/api/sessions/{id}/frames/{n}", get(frame))
        .route("/api/sessions/{id}/track", post(track))
        .route("/api/sessions/{id}/cancel", post(cancel))
        .route("/api/sessions/{id}/targets/{t}", delete(remove_target))
        .route("/api/sessions/{id}/events", get(events))
        .route("/api/sessions/{id}/export", get(export))
        .fallback(|| async { ServeError::NotFound("no such page".into()) })
        .layer(middleware::from_fn_with_state(state.clone(), check_host))
        .with_state(state)
}

/// Whether a `Host` header names this machine's loopback interface (`127.0.0.1`, `[::1]` or
/// `localhost`, with any port).
pub fn is_loopback_host(host: &str) -> bool {
    let name = match host.strip_prefix('[') {
        Some(v6) => v6.split(']').next().unwrap_or_default(),
        None => host.rsplit_once(':').map_or(host, |(name, _)| name),
    };
    name.eq_ignore_ascii_case("localhost")
        || name
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

/// On loopback, a request whose `Host` is another name is refused: a web page cannot rebind its
/// own domain name to 127.0.0.1 and read the root through the visitor's browser.
async fn check_host(State(s): State<AppState>, req: Request, next: Next) -> Response {
    if s.inner.loopback {
        let host = req
            .headers()
            .get(header::HOST)
            .and_then(|h| h.to_str().ok())
            .unwrap_or_default();
        if !is_loopback_host(host) {
            return ServeError::Forbidden(format!(
                "host {host:?} is not this machine's loopback address: open the URL amcf serve printed"
            ))
            .into_response();
        }
    }
    next.run(req).await
}

fn page(body: &'static str, kind: &'static str) -> Response {
    ([(header::CONTENT_TYPE, kind)], body).into_response()
}

#[derive(Deserialize)]
struct PathQuery {
    #[serde(default)]
    path: String,
}

#[derive(Serialize)]
struct BrowseEntry {
    name: String,
    path: String,
    /// `folder`, `sequence` or `video`.
    kind: &'static str,
}

fn is_sequence_folder(dir: &Path) -> bool {
    amcf_eval::source::Input::open(dir).is_ok_and(|i| i.sequence().is_some())
}

async fn browse(
    State(s): State<AppState>,
    Query(q): Query<PathQuery>,
) -> Result<Json<serde_json::Value>, ServeError> {
    let dir = s.inner.root.resolve(&q.path)?;
    if !dir.is_dir() {
        return Err(ServeError::BadRequest(format!(
            "{:?} is not a folder",
            q.path
        )));
    }
    let root = s.inner.root.clone();
    let shown = root.relative(&dir);
    let entries = tokio::task::spawn_blocking(move || -> Result<Vec<BrowseEntry>, ServeError> {
        let mut out = Vec::new();
        let listing = std::fs::read_dir(&dir)
            .map_err(|e| ServeError::Internal(format!("cannot list {}: {e}", dir.display())))?;
        let mut paths: Vec<PathBuf> = listing.flatten().map(|e| e.path()).collect();
        paths.sort_by(|a, b| {
            amcf_eval::dataset::natural_cmp(
                &a.file_name().unwrap_or_default().to_string_lossy(),
                &b.file_name().unwrap_or_default().to_string_lossy(),
            )
        });
        for p in paths {
            // Links out of the root are left out.
            let Ok(canon) = p.canonicalize() else {
                continue;
            };
            if !canon.starts_with(root.dir()) {
                continue;
            }
            let name = p
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            if name.starts_with('.') {
                continue;
            }
            let kind = if canon.is_dir() {
                if is_sequence_folder(&canon) {
                    "sequence"
                } else {
                    "folder"
                }
            } else if is_video_path(&canon) {
                "video"
            } else {
                continue;
            };
            out.push(BrowseEntry {
                name,
                path: root.relative(&canon),
                kind,
            });
        }
        Ok(out)
    })
    .await
    .map_err(|e| ServeError::Internal(e.to_string()))??;
    Ok(Json(serde_json::json!({
        "path": shown,
        "entries": entries,
    })))
}

#[derive(Serialize)]
struct SessionInfo {
    id: u64,
    name: String,
    frames: usize,
    width: usize,
    height: usize,
    groundtruth: Option<Vec<Option<[f64; 4]>>>,
    targets: Vec<TargetInfo>,
}

#[derive(Serialize)]
struct TargetInfo {
    id: u32,
    results: Vec<Option<FrameResult>>,
    status: Status,
}

fn info(s: &Session) -> SessionInfo {
    let mut statuses = s.statuses();
    SessionInfo {
        id: s.id,
        name: s.name.clone(),
        frames: s.frame_count,
        width: s.size.0,
        height: s.size.1,
        groundtruth: s.groundtruth.as_ref().map(|g| {
            g.iter()
                .map(|b| (!b.has_nan()).then(|| b.to_array()))
                .collect()
        }),
        targets: s
            .results_now()
            .into_iter()
            .filter_map(|(id, results)| {
                statuses.remove(&id).map(|status| TargetInfo {
                    id,
                    results,
                    status,
                })
            })
            .collect(),
    }
}

#[derive(Deserialize)]
struct OpenRequest {
    path: String,
}

async fn open_session(
    State(s): State<AppState>,
    Json(req): Json<OpenRequest>,
) -> Result<Json<SessionInfo>, ServeError> {
    let path = s.inner.root.resolve(&req.path)?;
    let id = s.inner.sessions.next_id();
    let session = tokio::task::spawn_blocking(move || Session::open(id, &path, None))
        .await
        .map_err(|e| ServeError::Internal(e.to_string()))??;
    let session = s.inner.sessions.insert(session);
    Ok(Json(info(&session)))
}

#[derive(Deserialize)]
struct UploadQuery {
    name: String,
}

/// A file name kept to its last component's safe characters.
fn safe_name(name: &str) -> String {
    let last = name.rsplit(['/', '\\']).next().unwrap_or_default();
    let clean: String = last
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect();
    let clean = clean.trim_start_matches('.').to_string();
    if clean.is_empty() {
        "upload".into()
    } else {
        clean
    }
}

async fn upload(
    State(s): State<AppState>,
    Query(q): Query<UploadQuery>,
    req: Request,
) -> Result<Json<SessionInfo>, ServeError> {
    let max = s.inner.max_upload;
    if let Some(len) = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok())
    {
        if len > max {
            return Err(ServeError::TooLarge(max));
        }
    }
    let name = safe_name(&q.name);
    if !is_video_path(Path::new(&name)) {
        return Err(ServeError::Unsupported(format!(
            "{name}: upload a video file (.mp4, .avi, .mkv, .mov, ...)"
        )));
    }
    let id = s.inner.sessions.next_id();
    let dir = s.inner.uploads_dir.join(id.to_string());
    tokio::fs::create_dir_all(&dir)
        .await
        .map_err(|e| ServeError::Internal(e.to_string()))?;
    let path = dir.join(&name);
    let mut file = tokio::fs::File::create(&path)
        .await
        .map_err(|e| ServeError::Internal(e.to_string()))?;
    let mut body = req.into_body().into_data_stream();
    let mut written = 0u64;
    while let Some(chunk) = body.next().await {
        let chunk = match chunk {
            Ok(c) => c,
            Err(_) => {
                let _ = tokio::fs::remove_dir_all(&dir).await;
                return Err(ServeError::TooLarge(max));
            }
        };
        written += chunk.len() as u64;
        if written > max {
            let _ = tokio::fs::remove_dir_all(&dir).await;
            return Err(ServeError::TooLarge(max));
        }
        file.write_all(&chunk)
            .await
            .map_err(|e| ServeError::Internal(e.to_string()))?;
    }
    file.flush()
        .await
        .map_err(|e| ServeError::Internal(e.to_string()))?;
    drop(file);
    let opened = {
        let path = path.clone();
        let name = name.clone();
        tokio::task::spawn_blocking(move || Session::open(id, &path, Some(&name)))
            .await
            .map_err(|e| ServeError::Internal(e.to_string()))?
    };
    match opened {
        Ok(session) => Ok(Json(info(&s.inner.sessions.insert(session)))),
        Err(e) => {
            let _ = tokio::fs::remove_dir_all(&dir).await;
            Err(e)
        }
    }
}

async fn session_info(
    State(s): State<AppState>,
    UrlPath(id): UrlPath<u64>,
) -> Result<Json<SessionInfo>, ServeError> {
    let session = s.inner.sessions.get(id)?;
    Ok(Json(info(&session)))
}

async fn close_session(
    State(s): State<AppState>,
    UrlPath(id): UrlPath<u64>,
) -> Result<StatusCode, ServeError> {
    s.inner.sessions.remove(id)?;
    Ok(StatusCode::NO_CONTENT)
}

async fn frame(
    State(s): State<AppState>,
    UrlPath((id, n)): UrlPath<(u64, usize)>,
) -> Result<Response, ServeError> {
    let session = s.inner.sessions.get(id)?;
    if n == 0 || n > session.frame_count {
        return Err(ServeError::NotFound(format!(
            "frame {n} is not a frame of the source (1 to {})",
            session.frame_count
        )));
    }
    if let Some(file) = session.frame_file(n) {
        let kind = match file
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => "image/png",
            _ => "image/jpeg",
        };
        let bytes = tokio::fs::read(file)
            .await
            .map_err(|e| ServeError::Internal(format!("{}: {e}", file.display())))?;
        return Ok(([(header::CONTENT_TYPE, kind)], bytes).into_response());
    }
    let png = tokio::task::spawn_blocking(move || session.frame_png(n))
        .await
        .map_err(|e| ServeError::Internal(e.to_string()))??;
    Ok(([(header::CONTENT_TYPE, "image/png")], png).into_response())
}

#[derive(Deserialize)]
struct TrackRequest {
    frame: usize,
    #[serde(rename = "box")]
    bbox: [f64; 4],
    #[serde(default)]
    preset: Option<String>,
    #[serde(default)]
    target: Option<u32>,
}

async fn track(
    State(s): State<AppState>,
    UrlPath(id): UrlPath<u64>,
    Json(req): Json<TrackRequest>,
) -> Result<Json<BTreeMap<u32, Status>>, ServeError> {
    let session = s.inner.sessions.get(id)?;
    let preset = match req.preset.as_deref() {
        None | Some("") => Preset::default(),
        Some(p) => p
            .parse()
            .map_err(|e: amcf::Error| ServeError::BadRequest(e.to_string()))?,
    };
    let [x, y, w, h] = req.bbox;
    let init = BBox::new(x, y, w, h);
    let target = req.target.unwrap_or(1);
    let started = {
        let session = session.clone();
        tokio::task::spawn_blocking(move || session.start(target, req.frame, init, preset))
            .await
            .map_err(|e| ServeError::Internal(e.to_string()))?
    };
    started?;
    Ok(Json(session.statuses()))
}

#[derive(Deserialize)]
struct TargetQuery {
    #[serde(default)]
    target: Option<u32>,
}

async fn cancel(
    State(s): State<AppState>,
    UrlPath(id): UrlPath<u64>,
    Query(q): Query<TargetQuery>,
) -> Result<Json<BTreeMap<u32, Status>>, ServeError> {
    let session = s.inner.sessions.get(id)?;
    session.cancel(q.target);
    Ok(Json(session.statuses()))
}

async fn remove_target(
    State(s): State<AppState>,
    UrlPath((id, t)): UrlPath<(u64, u32)>,
) -> Result<StatusCode, ServeError> {
    s.inner.sessions.get(id)?.remove_target(t)?;
    Ok(StatusCode::NO_CONTENT)
}

async fn events(
    State(s): State<AppState>,
    UrlPath(id): UrlPath<u64>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ServeError> {
    let session = s.inner.sessions.get(id)?;
    let rx = session.subscribe();
    // The first event holds every result so far; later ones what changed since.
    let stream = stream::unfold(
        (session, rx, 0u64, true),
        |(session, mut rx, seen, first)| async move {
            if !first {
                // Coalesce bursts: at most about 30 events a second.
                tokio::time::sleep(Duration::from_millis(33)).await;
                rx.changed().await.ok()?;
            }
            rx.borrow_and_update();
            let (changes, version, targets, removed) = session.changes_since(seen);
            let body = serde_json::json!({
                "changes": changes,
                "targets": targets,
                "removed": removed,
            });
            let event = Event::default().event("results").data(body.to_string());
            Some((Ok(event), (session, rx, version, false)))
        },
    );
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

#[derive(Deserialize)]
struct ExportQuery {
    #[serde(default)]
    format: Option<String>,
    #[serde(default)]
    target: Option<u32>,
}

async fn export(
    State(s): State<AppState>,
    UrlPath(id): UrlPath<u64>,
    Query(q): Query<ExportQuery>,
) -> Result<Response, ServeError> {
    let session = s.inner.sessions.get(id)?;
    let stem = safe_name(&session.name);
    if let Some(ext @ ("gif" | "mp4")) = q.format.as_deref() {
        let out = s.inner.uploads_dir.join(format!(
            "render-{}-{}.{ext}",
            session.id,
            s.inner.sessions.next_id()
        ));
        let bytes = {
            let out = out.clone();
            tokio::task::spawn_blocking(move || -> Result<Vec<u8>, ServeError> {
                let r = session.render(&out).and_then(|()| {
                    std::fs::read(&out).map_err(|e| ServeError::Internal(e.to_string()))
                });
                let _ = std::fs::remove_file(&out);
                r
            })
            .await
            .map_err(|e| ServeError::Internal(e.to_string()))??
        };
        let kind = if ext == "gif" {
            "image/gif"
        } else {
            "video/mp4"
        };
        return attachment(Body::from(bytes), kind, &format!("{stem}.{ext}"));
    }
    let mut all = session.results_now();
    if let Some(t) = q.target {
        let one = session.target_results(t)?;
        all = BTreeMap::from([(t, one)]);
    }
    if all.values().all(|r| r.iter().all(Option::is_none)) {
        return Err(ServeError::NotFound(
            "nothing tracked yet: draw a box and track first".into(),
        ));
    }
    let (body, kind, ext) = match q.format.as_deref().unwrap_or("txt") {
        "txt" | "otb" => {
            let [(_, rows)]: [(u32, Vec<Option<FrameResult>>); 1] = all
                .into_iter()
                .collect::<Vec<_>>()
                .try_into()
                .map_err(|_| {
                    ServeError::BadRequest(
                        "the session has several targets: give target=N for an OTB file".into(),
                    )
                })?;
            // One OTB row per frame from frame 1 to the last tracked one; frames without a
            // result are NaN rows.
            let last = rows.iter().rposition(Option::is_some).unwrap_or(0);
            let boxes: Vec<BBox> = rows[..=last]
                .iter()
                .map(|r| r.map(|r| BBox::from(r.bbox)).unwrap_or(BBox::NAN))
                .collect();
            let text = format_results_with_state(&boxes, None, None)
                .map_err(|e| ServeError::Internal(e.to_string()))?;
            (text, "text/plain; charset=utf-8", "txt")
        }
        "csv" => {
            let mut text = String::from("target,frame,x,y,w,h,confidence,state\n");
            for (t, rows) in &all {
                for r in rows.iter().flatten() {
                    let [x, y, w, h] = r.bbox;
                    text += &format!(
                        "{t},{},{x},{y},{w},{h},{},{}\n",
                        r.frame,
                        r.confidence,
                        r.state.as_str()
                    );
                }
            }
            (text, "text/csv; charset=utf-8", "csv")
        }
        "json" => {
            let targets: Vec<serde_json::Value> = all
                .iter()
                .map(|(t, rows)| {
                    let frames: Vec<&FrameResult> = rows.iter().flatten().collect();
                    serde_json::json!({ "target": t, "frames": frames })
                })
                .collect();
            let body = serde_json::json!({ "name": session.name, "targets": targets });
            (body.to_string(), "application/json", "json")
        }
        other => {
            return Err(ServeError::BadRequest(format!(
                "format {other:?}: expected txt, csv, json, gif or mp4"
            )))
        }
    };
    attachment(Body::from(body), kind, &format!("{stem}.{ext}"))
}

/// A download named `filename` (already reduced to safe characters by [`safe_name`]).
fn attachment(body: Body, kind: &'static str, filename: &str) -> Result<Response, ServeError> {
    let disposition = HeaderValue::from_str(&format!("attachment; filename=\"{filename}\""))
        .map_err(|e| ServeError::Internal(e.to_string()))?;
    Ok((
        [
            (header::CONTENT_TYPE, HeaderValue::from_static(kind)),
            (header::CONTENT_DISPOSITION, disposition),
        ],
        body,
    )
        .into_response())
}
