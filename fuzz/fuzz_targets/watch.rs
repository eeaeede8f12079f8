//! Fuzzes the flight watch with a hostile vehicle's telemetry and clock ticks; the check is
//! `mavplan_testkit::checks::watch::check`, which `tests/regressions/main.rs` replays.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| mavplan_testkit::checks::watch::check(data));
