//! # amcf
//!
//! An independent Rust implementation of the AMCF tracker ("Augmented Memory for Correlation
//! Filters in Real-Time UAV Tracking", Li, Fu, Ding, Huang, Pan, IROS 2020), faithful to the
//! reference code's behaviour.
#![warn(missing_docs)]

pub mod channel_weights;
pub mod colour;
pub mod context;
pub mod error;
pub mod features;
pub mod filter;
pub mod fourier;
pub mod geometry;
pub mod image;
pub mod labels;
pub mod memory;
pub mod motion;
pub mod multi;
pub mod params;
pub mod phash;
pub mod redetect;
pub mod reliability;
pub mod scale;
mod simd;
pub mod support;
pub mod tracker;

#[cfg(test)]
pub(crate) mod testdata;

pub use error::{Error, Result};
pub use image::{Frame, ImageBuf, PixelFormat};
pub use multi::{MultiTracker, TargetId, TargetTrack};
pub use params::{MemoryNumerator, Params, Preset, Variant};
pub use reliability::TrackState;
pub use tracker::{BBox, FrameInfo, Redetection, Track, Tracker};
