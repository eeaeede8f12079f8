//! Fuzzes the SRTM `.hgt` reader and heights on the tile; the check is
//! `mavplan_testkit::checks::grid::check_srtm`, which `tests/regressions/main.rs` replays on the
//! seeds and on every crash input.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| mavplan_testkit::checks::grid::check_srtm(data));
