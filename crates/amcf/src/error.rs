//! Typed errors of the tracker. Every fallible public call returns [`Result`].

/// What went wrong, in terms a caller can act on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// The frame buffer does not describe a valid image.
    #[error("invalid frame: {0}")]
    InvalidFrame(String),
    /// The frame is too small to track in .
    #[error("frame of {width}x{height} pixels is too small: at least {min}x{min} is needed")]
    FrameTooSmall {
        /// Frame width.
        width: usize,
        /// Frame height.
        height: usize,
        /// Smallest allowed side.
        min: usize,
    },
    /// A frame's size differs from the frame the tracker was initialised on.
    #[error("frame size changed from {expected_width}x{expected_height} to {width}x{height}; re-initialise the tracker for a new video")]
    FrameSizeChanged {
        /// Width at init.
        expected_width: usize,
        /// Height at init.
        expected_height: usize,
        /// Width of this frame.
        width: usize,
        /// Height of this frame.
        height: usize,
    },
    /// The initial box is unusable (NaN, non-positive size, outside the frame, ...).
    #[error("invalid box: {0}")]
    InvalidBox(String),
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParams {
        /// The parameter.
        name: &'static str,
        /// Why it is rejected.
        reason: String,
    },
    /// A [`MultiTracker`](crate::MultiTracker) has no target of this identifier.
    #[error("no target {0}: it was never added or has been removed")]
    UnknownTarget(u64),
    /// `update` was called before `init`.
    #[error("the tracker is not initialised: call init(frame, box) first")]
    NotInitialised,
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
