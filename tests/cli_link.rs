//! The `upload`, `download` and `clear` commands, run as a user runs them, against the
//! pymavlink mock vehicle on a free loopback port.

use std::path::Path;

use mavplan_testkit::mock::{self, Mock, Transport};
use mavplan_testkit::repo;

fn repo_str(p: &str) -> String {
    repo().join(p).display().to_string()
}

/// Runs the `mavplan` binary with `args`, then `--connect url` and `flags`, in `dir`: exit
/// code, stdout, stderr.
fn over(url: &str, args: &[&str], flags: &[&str], dir: &Path) -> (i32, String, String) {
    let mut all = args.to_vec();
    all.extend(["--connect", url]);
    all.extend_from_slice(flags);
    mavplan_testkit::run(env!("CARGO_BIN_EXE_mavplan"), &all, dir)
}

/// `mavplan upload` of the paper's mission to `url`, writing the planned files to `out` in
/// `dir`, with `flags` after.
fn upload_fig2(url: &str, flags: &[&str], dir: &Path) -> (i32, String, String) {
    let mission = repo_str("missions/paper-fig2.toml");
    over(url, &["upload", &mission, "--out", "out"], flags, dir)
}

#[test]
fn upload_a_toml_then_download_and_clear() {
    let dir = tempfile::tempdir().unwrap();
    let mock = Mock::start(Transport::UdpOut, &[]);
    let out = dir.path().join("out");
    let (code, stdout, stderr) = upload_fig2(&mock.url, &["--timeout-ms", "300"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("uploaded the mission (20 items)")
            && stdout.contains("read back and verified"),
        "{stdout}"
    );
    // The planned files were written too, and the vehicle holds the planned mission.
    let planned = mavplan::formats::wpl::read(&out.join("paper-fig2.waypoints")).unwrap();
    let stored = mock.stored();
    assert_eq!(stored.len(), planned.len());
    for (s, p) in stored.iter().zip(&planned).skip(1) {
        assert_eq!(
            (s.command, s.x, s.y),
            (p.command, i64::from(p.lat_e7), i64::from(p.lon_e7))
        );
    }

    for name in ["back.waypoints", "back.plan"] {
        let (code, stdout, stderr) = over(
            &mock.url,
            &["download"],
            &["--timeout-ms", "300", "-o", name],
            dir.path(),
        );
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains("downloaded mission (20 items)"), "{stdout}");
        let got = mavplan::formats::read_mission(&dir.path().join(name)).unwrap();
        let sent = mavplan::mission::Mission::new(got.vehicle, planned.clone());
        mavplan::link::verify(&sent, &got).unwrap_or_else(|m| panic!("{name}: {m:?}"));
    }
    // A downloaded .waypoints uploads again as it is.
    let (code, stdout, stderr) = over(
        &mock.url,
        &["upload", "back.waypoints"],
        &["--timeout-ms", "300"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("verified"), "{stdout}");

    let (code, stdout, stderr) = over(&mock.url, &["clear"], &["--timeout-ms", "300"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("cleared"));
    assert!(mock.stored().is_empty());
}

#[test]
fn a_refused_item_is_named_with_its_result_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let mock = Mock::start(Transport::Tcp, &["--nack", "MAV_MISSION_INVALID_PARAM1@5"]);
    let (code, stdout, stderr) = upload_fig2(&mock.url, &["--timeout-ms", "300"], dir.path());
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stderr.contains("item 5")
            && stderr.contains("MAV_MISSION_INVALID_PARAM1")
            && stderr.contains("partial"),
        "{stderr}"
    );
}

#[test]
fn a_silent_vehicle_exits_1_saying_the_mission_may_be_partial() {
    let dir = tempfile::tempdir().unwrap();
    let mock = Mock::start(Transport::UdpOut, &["--silent-after", "4"]);
    let (code, _, stderr) = upload_fig2(
        &mock.url,
        &["--timeout-ms", "100", "--retries", "2"],
        dir.path(),
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(
        // Patience is (retries + 1) × timeout without progress, whatever the adaptive timer
        // made of the tries in between.
        stderr.contains("timed out")
            && stderr.contains("partial")
            && stderr.contains("over 300 ms"),
        "{stderr}"
    );
}

#[test]
fn link_arguments_that_cannot_work_are_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let wp = repo_str("missions/paper-fig2.toml");
    let nowhere = "udpout:127.0.0.1:9";
    for (url, args, flags, named) in [
        (
            "carrier-pigeon:1",
            &["upload", &wp][..],
            &["--out", "out"][..],
            &["carrier-pigeon"][..],
        ),
        (nowhere, &["clear"], &["--signing-key", "nokey"], &["nokey"]),
        (
            nowhere,
            &["download"],
            &["-o", "m.kml"],
            &["m.kml", ".waypoints"],
        ),
        (
            nowhere,
            &["upload", "nowhere.waypoints"],
            &[],
            &["nowhere.waypoints"],
        ),
        (
            nowhere,
            &["clear"],
            &["--min-timeout-ms", "0"],
            &["--min-timeout-ms"],
        ),
        (
            nowhere,
            &["clear"],
            &["--min-timeout-ms", "2000"],
            &["--min-timeout-ms", "1500", "2000"],
        ),
        (
            nowhere,
            &["download"],
            &["-o", "m.plan", "--window", "0"],
            &["--window"],
        ),
        (
            nowhere,
            &["clear"],
            &["--source", "0:190"],
            &["--source", "broadcast"],
        ),
        (nowhere, &["clear"], &["--source", "255"], &["SYS:COMP"]),
    ] {
        let (code, _, stderr) = over(url, args, flags, dir.path());
        assert_eq!(code, 2, "{args:?}: {stderr}");
        for n in named {
            assert!(stderr.contains(n), "{args:?}: {stderr}");
        }
    }
}

#[test]
fn signing_with_the_right_key_works_and_a_wrong_one_gets_nothing_through() {
    let dir = tempfile::tempdir().unwrap();
    let passphrase = "correct horse battery staple";
    std::fs::write(dir.path().join("right.key"), format!("{passphrase}\n")).unwrap();
    std::fs::write(dir.path().join("wrong.key"), "incorrect horse\n").unwrap();
    let mock = Mock::start(Transport::UdpOut, &["--require-signing", passphrase]);
    let (code, _, stderr) = upload_fig2(
        &mock.url,
        &[
            "--timeout-ms",
            "200",
            "--retries",
            "1",
            "--signing-key",
            "wrong.key",
        ],
        dir.path(),
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(mock.stored().is_empty(), "nothing got through");
    let (code, stdout, stderr) = upload_fig2(
        &mock.url,
        &["--timeout-ms", "300", "--signing-key", "right.key"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("verified"));
    assert_eq!(mock.stored().len(), 20);
}

#[test]
fn a_plane_mission_file_with_a_landing_uploads_to_a_plane_and_a_nan_it_refuses_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let mock = Mock::start(Transport::UdpOut, &["--vehicle", "plane"]);
    let mut m = mock::plane_mission_with_landing();
    // A hold time ArduPlane drops: a .waypoints file says nothing of the vehicle, so only its
    // HEARTBEAT tells mavplan that this read-back (param1 0) is right.
    m.items[3].params[0] = 3.0;
    mavplan::formats::wpl::write(&dir.path().join("plane.waypoints"), &m.items).unwrap();
    let (code, stdout, stderr) = over(
        &mock.url,
        &["upload", "plane.waypoints"],
        &["--timeout-ms", "300"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("uploaded the mission (9 items)")
            && stdout.contains("read back and verified"),
        "{stdout}"
    );
    assert_eq!(mock.stored()[mock::PLANE_LAND].param4, 1.0);

    // ArduPlane refuses NaN in DO_CHANGE_SPEED's throttle: MISSION_ACK INVALID_PARAM3.
    m.items[mock::PLANE_SPEED].params[2] = f32::NAN;
    mavplan::formats::wpl::write(&dir.path().join("nan.waypoints"), &m.items).unwrap();
    let (code, stdout, stderr) = over(
        &mock.url,
        &["upload", "nan.waypoints"],
        &["--timeout-ms", "300"],
        dir.path(),
    );
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stderr.contains(&format!("item {}", mock::PLANE_SPEED))
            && stderr.contains("MAV_MISSION_INVALID_PARAM3"),
        "{stderr}"
    );
}

/// The planned plane landing of the paper's hill mission (DO_LAND_START, the goal, NAV_LAND at
/// the touchdown) uploads to the mock playing an ArduPlane and reads back as it stores it.
#[test]
fn a_planned_plane_landing_uploads_to_a_plane_and_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo().join("missions/paper-fig6.toml"))
        .unwrap()
        .replace("finish = \"rtl\"", "finish = \"land\"");
    std::fs::write(dir.path().join("landing.toml"), text).unwrap();
    let mock = Mock::start(Transport::UdpOut, &["--vehicle", "plane"]);
    let (code, stdout, stderr) = over(
        &mock.url,
        &["upload", "landing.toml", "--out", "out"],
        &["--timeout-ms", "300"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("read back and verified"), "{stdout}");
    let stored = mock.stored();
    let commands: Vec<u16> = stored.iter().map(|s| s.command).collect();
    assert_eq!(
        &commands[commands.len() - 3..],
        [189, 16, 21],
        "{commands:?}"
    );
    // ArduPlane keeps NAV_LAND's yaw only as a direction: NaN reads back as 1.
    assert_eq!(stored.last().unwrap().param4, 1.0);
}

#[test]
fn another_source_id_is_used_for_everything_mavplan_sends() {
    // Another ground station on the link may be 255:190 too (QGroundControl and Mission Planner
    // are): `--source` moves mavplan aside. The vehicle answers the sender, and mavplan drops
    // answers addressed to anyone else, so a verified upload means every exchange used it.
    let dir = tempfile::tempdir().unwrap();
    let mock = Mock::start_logged(Transport::UdpOut, &[], None);
    let (code, stdout, stderr) = upload_fig2(&mock.url, &["--source", "254:42"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("read back and verified"), "{stdout}");
    let log = mock.log();
    assert!(
        log.contains("MISSION_COUNT") && log.contains(" from 254/42"),
        "{log}"
    );
    assert!(!log.contains(" from 255/190"), "{log}");
}
