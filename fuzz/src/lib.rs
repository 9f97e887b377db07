//! The checks of the fuzz targets, shared with the corpus replay test
//! (`crates/amcf-eval/tests/fuzz_corpus.rs` includes `checks.rs` by path), so that CI replays
//! the committed corpus through exactly the code that the fuzzer runs, on stable Rust.

mod checks;

pub use checks::{check_text, check_track};
