//! `mavplan fly` against the flying mock vehicle (sitl/flight.py): complete flights of the
//! bundled missions with `--arm` and with the operator arming, a vehicle that refuses to arm,
//! a mode change by someone else, a link lost mid-flight. The mock runs simulated time faster
//! (`--speedup`); mavplan takes every time from the vehicle's clock, so the figures are flight
//! seconds.

use std::path::Path;

use mavplan_testkit::mock::{flying, home_flag, Mock, Transport};
use mavplan_testkit::repo;
use serde_json::Value;

/// Plans `mission` as `mavplan fly` will, for the home the mock must start at and the figures
/// the flight is judged by.
fn planned(mission: &str) -> mavplan::pipeline::Planned {
    let spec = mavplan::spec::load(&repo().join(mission)).unwrap();
    mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent).unwrap()
}

/// Runs `mavplan fly MISSION --connect URL --out out FLAGS --json` in `dir`.
fn fly(mission: &str, url: &str, flags: &[&str], dir: &Path) -> (i32, String, String) {
    let mission = repo().join(mission).display().to_string();
    let mut args = vec!["fly", &mission, "--connect", url, "--out", "out", "--json"];
    args.extend_from_slice(flags);
    mavplan_testkit::run(env!("CARGO_BIN_EXE_mavplan"), &args, dir)
}

fn json(stdout: &str) -> Value {
    serde_json::from_str(stdout).unwrap_or_else(|e| panic!("{e}: {stdout}"))
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("fidelity.{key} is {}", v[key]))
}

/// The acceptance figures of a complete flight: the risk flown within 1 % of the planned
/// path's, the least height on the route at least clearance − tolerance, the route time within
/// 5 % of the plan's plus the time lost accelerating to the planned speed at `accel_mps2`.
fn assert_faithful(f: &Value, p: &mavplan::pipeline::Planned, accel_mps2: f64) {
    assert_eq!(f["route_complete"], true, "{f:#}");
    assert_eq!(f["ending"]["reason"], "landed", "{f:#}");
    let ratio = num(f, "risk_ratio");
    assert!((ratio - 1.0).abs() < 0.01, "risk flown / planned = {ratio}");
    let floor = p.spec.altitude.clearance_m - p.spec.legs.tolerance_m;
    let least = num(f, "min_height_route_m");
    assert!(least >= floor, "least height {least} m below {floor} m");
    let planned_s = num(f, "planned_route_time_s");
    let flown_s = num(f, "route_time_s");
    let v = p.plan.timing.speed_mps;
    let allowance = 0.05 * planned_s + v / (2.0 * accel_mps2);
    assert!(
        (flown_s - planned_s).abs() <= allowance,
        "route flown in {flown_s:.1} s, planned {planned_s:.1} s (allowance {allowance:.1} s)"
    );
    assert_eq!(f["waypoints_reached"], f["waypoints_planned"]);
}

#[test]
fn paper_fig2_flies_as_planned_over_udp_with_arm() {
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let mock = Mock::start(Transport::UdpOut, &flying(&home, &[]));
    let (code, stdout, stderr) = fly(
        "missions/paper-fig2.toml",
        &mock.url,
        &["--arm"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    let summary = json(&stdout);
    assert_faithful(&summary["fidelity"], &p, 2.5);
    for file in ["paper-fig2-flown.csv", "paper-fig2-flown.geojson"] {
        assert!(dir.path().join("out").join(file).is_file(), "{file}");
    }
    assert!(stderr.contains("mission started"), "{stderr}");
}

#[test]
fn zurich_dem_flies_as_planned_over_tcp_with_arm() {
    let p = planned("missions/zurich-dem.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    // At 18 m/s the 12° legs climb and sink at up to 3.8 m/s: more than ArduCopter's default
    // WPNAV_SPEED_UP / _DN (2.5 / 1.5 m/s), which would slow them (docs/mavlink.md).
    let mock = Mock::start(
        Transport::Tcp,
        &flying(
            &home,
            &[
                "--speedup",
                "100",
                "--param",
                "WPNAV_SPEED_UP=400",
                "--param",
                "WPNAV_SPEED_DN=400",
            ],
        ),
    );
    let (code, stdout, stderr) = fly(
        "missions/zurich-dem.toml",
        &mock.url,
        &["--arm"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    let f = &json(&stdout)["fidelity"];
    assert_faithful(f, &p, 2.5);
    // The return home is the autopilot's RTL at 15 m above home: the planner's estimate of its
    // clearance (a straight line) and what was flown agree, and both warn.
    let planned_return = p.copter_return_clearance_m().unwrap();
    let flown_return = num(f, "min_height_off_route_m");
    assert!(
        (planned_return - flown_return).abs() < 1.0,
        "return: planned {planned_return:.2} m, flown {flown_return:.2} m"
    );
    assert!(stderr.contains("the return home"), "{stderr}");
}

#[test]
fn an_operator_armed_flight_is_recorded_and_mavplan_commands_nothing() {
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let mock = Mock::start_logged(
        Transport::UdpOut,
        &flying(&home, &["--operator-arm", "20"]),
        None,
    );
    let (code, stdout, stderr) = fly("missions/paper-fig2.toml", &mock.url, &[], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("waiting for the operator"), "{stderr}");
    assert_faithful(&json(&stdout)["fidelity"], &p, 2.5);
    let log = mock.log();
    assert!(
        !log.contains("COMMAND_LONG") && !log.contains("SET_MODE"),
        "mavplan sent a command without --arm:\n{log}"
    );
    // The log is the whole flight's: the operator (the mock itself) armed it; that the log
    // shows mavplan's commands when there are some is the next test.
    assert!(log.contains("operator: arming"), "{log}");
}

#[test]
fn the_mocks_log_shows_the_commands_of_an_arm() {
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let mock = Mock::start_logged(
        Transport::UdpOut,
        &flying(&home, &["--ekf-delay", "1"]),
        None,
    );
    let (code, _, stderr) = fly(
        "missions/paper-fig2.toml",
        &mock.url,
        &["--arm", "--until-item", "4"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    let log = mock.log();
    // DO_SET_MODE 176, COMPONENT_ARM_DISARM 400, MISSION_START 300, from mavplan's 255:190.
    for command in [
        "COMMAND_LONG 176 from 255/190",
        "COMMAND_LONG 400 from 255/190",
        "COMMAND_LONG 300 from 255/190",
    ] {
        assert!(log.contains(command), "{command} not in\n{log}");
    }
}

#[test]
fn a_vehicle_that_refuses_to_arm_is_named_and_left_disarmed() {
    let dir = tempfile::tempdir().unwrap();
    let p = planned("missions/paper-fig2.toml");
    let home = home_flag(&p);
    let mock = Mock::start(
        Transport::UdpOut,
        &flying(&home, &["--refuse-arm", "Throttle below Failsafe"]),
    );
    let (code, _, stderr) = fly(
        "missions/paper-fig2.toml",
        &mock.url,
        &["--arm", "--arm-wait-s", "3"],
        dir.path(),
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("refused to arm") && stderr.contains("Throttle below Failsafe"),
        "{stderr}"
    );
    assert!(!stderr.contains("mavplan: flight: armed"), "{stderr}");
}

#[test]
fn a_mode_change_by_someone_else_is_reported_and_the_recording_goes_on() {
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let mock = Mock::start(
        Transport::UdpOut,
        &flying(&home, &["--operator-mode", "7:LOITER:15"]),
    );
    let (code, stdout, stderr) = fly(
        "missions/paper-fig2.toml",
        &mock.url,
        &["--arm"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("mode LOITER"), "{stderr}");
    let f = &json(&stdout)["fidelity"];
    let modes: Vec<&str> = f["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    let loiter = modes
        .iter()
        .position(|m| *m == "LOITER")
        .expect("LOITER recorded");
    assert_eq!(modes[loiter + 1], "AUTO", "{modes:?}");
    assert_eq!(f["route_complete"], true);
    assert_eq!(f["ending"]["reason"], "landed");
    // 15 s held in LOITER: the route takes that much longer than planned.
    let late = num(f, "route_time_s") - num(f, "planned_route_time_s");
    assert!(late > 14.0, "route only {late:.1} s late");
}

#[test]
fn a_link_lost_mid_flight_keeps_what_was_recorded_and_exits_1() {
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let mock = Mock::start(
        Transport::UdpOut,
        &flying(&home, &["--silent-at-item", "8"]),
    );
    let (code, stdout, stderr) = fly(
        "missions/paper-fig2.toml",
        &mock.url,
        &["--arm", "--link-timeout-s", "2"],
        dir.path(),
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("the link was lost"), "{stderr}");
    let f = &json(&stdout)["fidelity"];
    assert_eq!(f["route_complete"], false);
    assert_eq!(f["ending"]["reason"], "link_lost");
    let csv = std::fs::read_to_string(dir.path().join("out/paper-fig2-flown.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert!(rows > 20, "only {rows} rows recorded");
    assert_eq!(num(f, "track_points") as usize, rows);
}

#[test]
fn ctrl_c_ends_the_watch_and_keeps_what_was_recorded() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    // Nobody arms: the watch records the vehicle standing at home until interrupted.
    let mock = Mock::start(
        Transport::UdpOut,
        &["--fly", "--speedup", "20", "--home", &home],
    );
    let mission = repo().join("missions/paper-fig2.toml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mavplan"))
        .args(["fly", mission.to_str().unwrap(), "--connect", &mock.url])
        .args(["--out", "out", "--json"])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut said = String::new();
    while !said.contains("waiting for the operator") {
        let mut line = String::new();
        assert!(stderr.read_line(&mut line).unwrap() > 0, "{said}");
        said += &line;
    }
    // A second of positions at 5 Hz of vehicle time, 20× faster: about 100 reports.
    std::thread::sleep(std::time::Duration::from_secs(1));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{said}");
    let summary = json(&String::from_utf8_lossy(&out.stdout));
    let f = &summary["fidelity"];
    assert_eq!(f["ending"]["reason"], "interrupted");
    assert_eq!(f["route_complete"], false);
    let csv = std::fs::read_to_string(dir.path().join("out/paper-fig2-flown.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert!(rows > 10, "only {rows} rows recorded");
    assert_eq!(num(f, "track_points") as usize, rows);
}

#[test]
fn no_upload_with_arm_refuses_a_vehicle_holding_another_mission() {
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let mut other = p.mission.clone();
    other.items.truncate(other.items.len() - 3);
    let mock = Mock::start_with(
        Transport::UdpOut,
        &flying(&home, &["--ekf-delay", "1"]),
        Some(&other),
    );
    let (code, _, stderr) = fly(
        "missions/paper-fig2.toml",
        &mock.url,
        &["--no-upload", "--arm"],
        dir.path(),
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("did not arm") && stderr.contains("not the one given"),
        "{stderr}"
    );
    assert_eq!(
        mock.stored().len(),
        other.items.len(),
        "nothing was uploaded"
    );
}

#[test]
fn a_plane_flies_its_route_to_until_item() {
    // ArduPlane's RTL loiters over home for good: a plane's recording ends at an item.
    let p = planned("missions/paper-fig6.toml");
    let last = *p.waypoint_seqs().last().unwrap() as u16;
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let mock = Mock::start(
        Transport::UdpOut,
        &flying(&home, &["--vehicle", "plane", "--ekf-delay", "1"]),
    );
    let until = last.to_string();
    let (code, stdout, stderr) = fly(
        "missions/paper-fig6.toml",
        &mock.url,
        &["--arm", "--until-item", &until],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    let f = &json(&stdout)["fidelity"];
    assert_eq!(f["ending"]["reason"], "reached_item", "{f:#}");
    assert_eq!(f["ending"]["seq"], u64::from(last));
    assert_eq!(f["route_complete"], true, "{f:#}");
    let ratio = num(f, "risk_ratio");
    assert!(ratio.is_finite() && ratio > 0.0, "{ratio}");
}

#[test]
fn a_waypoints_file_flies_judged_by_its_plan_or_recorded_without_one() {
    let p = planned("missions/paper-fig2.toml");
    let dir = tempfile::tempdir().unwrap();
    let home = home_flag(&p);
    let file = dir.path().join("fig2.waypoints");
    std::fs::write(&file, mavplan::formats::wpl::to_string(&p.mission.items)).unwrap();
    let file = file.display().to_string();
    let plan = repo()
        .join("missions/paper-fig2.toml")
        .display()
        .to_string();
    let flags = flying(&home, &[]);

    // With --plan: the same figures as the TOML's own flight.
    let mock = Mock::start(Transport::UdpOut, &flags);
    let (code, stdout, stderr) = fly(&file, &mock.url, &["--arm", "--plan", &plan], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert_faithful(&json(&stdout)["fidelity"], &p, 2.5);

    // Without: the track is recorded and written under the file's name, with nothing to
    // compare it with.
    let mock = Mock::start(Transport::UdpOut, &flags);
    let (code, stdout, stderr) = fly(
        &file,
        &mock.url,
        &["--arm", "--until-item", "5"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    let v = json(&stdout);
    assert_eq!(v["flight"]["ending"]["reason"], "reached_item");
    let csv = std::fs::read_to_string(dir.path().join("out/fig2-flown.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    assert_eq!(rows, v["flight"]["track"].as_array().unwrap().len());
    assert!(dir.path().join("out/fig2-flown.geojson").is_file());

    // --plan must be a mission file, and a TOML is its own plan.
    let (code, _, stderr) = fly(&file, &mock.url, &["--plan", &file], dir.path());
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("--plan takes the mission file"), "{stderr}");
}
