//! Fuzzes the terrain server with a hostile vehicle's terrain traffic and clock ticks; the
//! check is `mavplan_testkit::checks::terrain::check`, which `tests/regressions/main.rs`
//! replays.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| mavplan_testkit::checks::terrain::check(data));
