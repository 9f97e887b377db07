//! Test-only access to the shared data: the workspace's `amcf-testdata` crate, under the path
//! the unit tests use (`crate::testdata`).

pub use amcf_testdata::*;
