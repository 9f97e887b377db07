//! Shared helpers of the integration tests: the workspace's `amcf-testdata` crate (where the
//! shared data is, fixtures, temp folders).
#![allow(unused_imports)]

pub use amcf_testdata::{benchmark_dir, fixture, shared_dir, temp_dir};
