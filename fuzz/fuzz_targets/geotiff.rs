//! Fuzzes the GeoTIFF reader and heights on the raster; the check is
//! `mavplan_testkit::checks::grid::check_geotiff`, which `tests/regressions/main.rs` replays on the
//! seeds and on every crash input.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| mavplan_testkit::checks::grid::check_geotiff(data));
