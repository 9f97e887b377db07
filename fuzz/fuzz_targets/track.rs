//! init + update with arbitrary frame sizes (0, 1, 2 px ...), strides (short, padded, huge),
//! pixel formats, boxes (NaN, infinities, huge, negative), presets, variants and switches, and
//! updates on frames of another size. See `amcf_fuzz::check_track` for what is asserted.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    amcf_fuzz::check_track(data);
});
