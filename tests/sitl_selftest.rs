//! The mock vehicle's own self-test (`sitl/test_mock.py`: pymavlink drives it as a ground
//! station would), run here so that CI checks the mock the link tests rely on.

use std::process::Command;

use mavplan_testkit::{python, repo};

#[test]
fn the_mock_vehicle_passes_its_self_test() {
    let out = Command::new(python())
        .arg(repo().join("sitl/test_mock.py"))
        .output()
        .expect("cannot run sitl/test_mock.py");
    let report = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "sitl/test_mock.py failed:\n{report}");
    // unittest's summary: every test ran (none skipped for a missing module).
    assert!(
        report.contains("\nOK") && !report.contains("skipped"),
        "{report}"
    );
}
