//! The ground-truth and result-file parsers (and the fps_len.json reader) on arbitrary bytes;
//! parsed boxes are written back and re-read, and scored against each other. See
//! `amcf_fuzz::check_text`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    amcf_fuzz::check_text(data);
});
