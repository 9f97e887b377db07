//! `amcf serve`: a local web application over the tracker. A browser tab opens a sequence folder
//! under the server's root (or uploads a video), draws the first box, and watches the frames
//! tracked as the results stream in; it can scrub, redraw the box at any frame and re-track from
//! there, and export the boxes.
//!
//! - [`paths`]: what a client may name: paths under the root only.
//! - [`sessions`]: one opened source per tab, its tracking job and results.
//! - [`api`]: the HTTP routes, the server-sent events and the embedded page.
//!
//! Tracking runs the same code as `amcf track` ([`amcf_eval::source::Input`] and
//! [`amcf_eval::runner::Session`]), so a box exported here equals the one `amcf track --start N
//! --init BOX` writes for the same frames.

pub mod api;
pub mod error;
pub mod paths;
pub mod sessions;

use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;

pub use error::ServeError;

/// The default cap of one upload: 2 GiB.
pub const DEFAULT_MAX_UPLOAD: u64 = 2 << 30;

/// How the server is set up.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// The folder whose sequences and videos clients may open (nothing outside it).
    pub root: PathBuf,
    /// Address to bind; loopback unless the user asks otherwise.
    pub host: IpAddr,
    /// Port (0: any free one).
    pub port: u16,
    /// Largest upload accepted, in bytes.
    pub max_upload: u64,
}

/// Binds the server, prints nothing, and returns the address it listens on and a future that
/// serves until `shutdown` resolves. Uploads are kept in a temporary folder removed when the
/// future ends.
pub async fn bind(
    cfg: ServeConfig,
    shutdown: impl std::future::Future<Output = ()> + Send + 'static,
) -> Result<
    (
        SocketAddr,
        impl std::future::Future<Output = std::io::Result<()>>,
    ),
    ServeError,
> {
    let state = api::AppState::new(&cfg)?;
    let app = api::router(state.clone());
    let listener = tokio::net::TcpListener::bind((cfg.host, cfg.port))
        .await
        .map_err(|e| ServeError::Bind(format!("{}:{}: {e}", cfg.host, cfg.port)))?;
    let addr = listener
        .local_addr()
        .map_err(|e| ServeError::Bind(e.to_string()))?;
    let run = async move {
        let r = axum::serve(listener, app)
            .with_graceful_shutdown(shutdown)
            .await;
        state.close();
        r
    };
    Ok((addr, run))
}
