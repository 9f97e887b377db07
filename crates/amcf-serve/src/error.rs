//! The server's errors, each with its HTTP status and a JSON body `{"error": "..."}` the page
//! shows as it is.

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::Json;

use amcf_eval::EvalError;

/// Why a request failed.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// A path outside the root, or one naming a parent folder.
    #[error("{0}")]
    Forbidden(String),
    /// No such file, folder or session.
    #[error("{0}")]
    NotFound(String),
    /// A malformed request.
    #[error("{0}")]
    BadRequest(String),
    /// An upload over the limit.
    #[error("the upload is larger than the server's limit of {0} bytes (--max-upload)")]
    TooLarge(u64),
    /// A file amcf cannot read (corrupt, or a video without the video feature).
    #[error("{0}")]
    Unsupported(String),
    /// The server could not bind its address.
    #[error("cannot listen on {0}")]
    Bind(String),
    /// A failure of the machine (disk, threads).
    #[error("{0}")]
    Internal(String),
}

impl ServeError {
    /// The HTTP status of the error.
    pub fn status(&self) -> StatusCode {
        match self {
            ServeError::Forbidden(_) => StatusCode::FORBIDDEN,
            ServeError::NotFound(_) => StatusCode::NOT_FOUND,
            ServeError::BadRequest(_) => StatusCode::BAD_REQUEST,
            ServeError::TooLarge(_) => StatusCode::PAYLOAD_TOO_LARGE,
            ServeError::Unsupported(_) => StatusCode::UNPROCESSABLE_ENTITY,
            ServeError::Bind(_) | ServeError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }
}

impl From<EvalError> for ServeError {
    fn from(e: EvalError) -> Self {
        match e {
            EvalError::Io { .. } => ServeError::Internal(e.to_string()),
            EvalError::MissingFile { .. } | EvalError::MissingFolder { .. } => {
                ServeError::NotFound(e.to_string())
            }
            _ => ServeError::Unsupported(e.to_string()),
        }
    }
}

impl IntoResponse for ServeError {
    fn into_response(self) -> Response {
        let body = serde_json::json!({ "error": self.to_string() });
        (self.status(), Json(body)).into_response()
    }
}
