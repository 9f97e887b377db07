//! Datasets, results files, OPE metrics, reports and plots for the amcf tracker.

pub mod attributes;
pub mod dataset;
pub mod evaluate;
pub mod frames;
pub mod layouts;
pub mod longterm;
pub mod metrics;
pub mod pipeline;
pub mod plots;
pub mod render;
pub mod results;
pub mod runner;
pub mod source;
pub mod synthetic;
mod text;
pub mod toolkits;
pub mod video;

pub use metrics::{BBox, EvalError, Protocol, Result};
