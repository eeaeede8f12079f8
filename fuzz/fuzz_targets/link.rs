//! Fuzzes the link's mission-protocol state machines with a hostile vehicle's messages and clock
//! ticks; the check is `mavplan_testkit::checks::link::check`, which `tests/regressions/main.rs`
//! replays.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| mavplan_testkit::checks::link::check(data));
