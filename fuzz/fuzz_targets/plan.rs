//! Fuzzes the QGroundControl `.plan` reader and its round trip; the check is
//! `mavplan_testkit::checks::plan::check`, which `tests/regressions/main.rs` replays on the seeds
//! and on every crash input.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| mavplan_testkit::checks::plan::check(data));
