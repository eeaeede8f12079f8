//! The mock vehicle's own self-tests (`sitl/test_mock.py` for the mission protocol,
//! `sitl/test_flight.py` for the flight model, `sitl/test_terrain.py` for its terrain client:
//! pymavlink drives it as a ground station would),
//! run here so that CI checks the mock the link tests rely on.

use std::process::Command;

use mavplan_testkit::{python, repo};

fn passes(script: &str) {
    let out = Command::new(python())
        .arg(repo().join(script))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {script}: {e}"));
    let report = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{script} failed:\n{report}");
    // unittest's summary: every test ran (none skipped for a missing module).
    assert!(
        report.contains("\nOK") && !report.contains("skipped"),
        "{report}"
    );
}

#[test]
fn the_mock_vehicle_passes_its_self_test() {
    passes("sitl/test_mock.py");
}

#[test]
fn the_mock_vehicle_flies_its_self_test() {
    passes("sitl/test_flight.py");
}

#[test]
fn the_mock_vehicle_loads_terrain_in_its_self_test() {
    passes("sitl/test_terrain.py");
}
