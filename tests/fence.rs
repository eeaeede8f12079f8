//! The geofence and rally points end to end: planned for the bundled missions at a level their
//! paths respect, uploaded with the mission through a lossy link to the mock vehicle and read
//! back, written to a `.plan` that round-trips byte for byte, and the legs' clearance from every
//! zone checked against an independent computation (tests/py/fence_clearance.py); a fence the
//! mission would breach is refused, naming the leg and the zone.

use std::path::{Path, PathBuf};

use mavplan::mission::{fence_items, rally_items};
use mavplan_testkit::missions::fence_for;
use mavplan_testkit::mock::{Mock, StoredItem, Transport};
use mavplan_testkit::{python_json, repo, run};
use serde_json::Value;

/// The bundled mission `name` with `extra` appended, written into `dir` (its DEM path made
/// absolute).
fn mission_with(dir: &Path, name: &str, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join(format!("missions/{name}.toml"))).unwrap();
    let dem = repo().join("missions/terrain/zurich-hills-1s.asc");
    let risk = repo().join("missions/risk/zurich-population.asc");
    let text = text
        .replace("terrain/zurich-hills-1s.asc", dem.to_str().unwrap())
        .replace("risk/zurich-population.asc", risk.to_str().unwrap())
        + extra;
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn mavplan(args: &[&str], dir: &Path) -> (i32, String, String) {
    run(env!("CARGO_BIN_EXE_mavplan"), args, dir)
}

/// `mavplan plan --json` of `mission` into `dir/out`: the summary.
fn plan_json(mission: &Path, dir: &Path) -> Value {
    let (code, stdout, stderr) = mavplan(
        &["plan", mission.to_str().unwrap(), "--out", "out", "--json"],
        dir,
    );
    assert_eq!(code, 0, "{stderr}");
    serde_json::from_str(&stdout).unwrap()
}

/// `stored` equals the items mavplan sent, field by field (positions exactly).
fn assert_list(stored: &[StoredItem], sent: &[mavplan::mission::MissionItem], what: &str) {
    assert_eq!(stored.len(), sent.len(), "{what}: item count");
    for (k, (s, m)) in stored.iter().zip(sent).enumerate() {
        let want = StoredItem::from_item(k, m);
        assert_eq!(
            (s.command, s.frame, s.x, s.y, s.param1, s.z),
            (
                want.command,
                want.frame,
                want.x,
                want.y,
                want.param1,
                want.z
            ),
            "{what} item {k}"
        );
    }
}

#[test]
fn both_bundled_missions_upload_their_fence_and_rally_points_through_loss() {
    for name in ["paper-fig2", "zurich-dem"] {
        let fence = fence_for(name);
        let dir = tempfile::tempdir().unwrap();
        let mission = mission_with(dir.path(), name, fence);
        let mock = Mock::start(Transport::UdpOut, &["--drop", "0.2", "--seed", "7"]);
        let (code, stdout, stderr) = mavplan(
            &[
                "upload",
                mission.to_str().unwrap(),
                "--connect",
                &mock.url,
                "--out",
                "out",
                "--timeout-ms",
                "300",
                "--retries",
                "20",
                "--enable-fence",
            ],
            dir.path(),
        );
        assert_eq!(code, 0, "{name}: {stderr}");
        for list in ["mission", "fence", "rally points"] {
            let line = stdout
                .lines()
                .find(|l| l.starts_with(&format!("uploaded the {list} (")))
                .unwrap_or_else(|| panic!("{name}: no {list} line in {stdout}"));
            assert!(line.contains("read back and verified"), "{name}: {line}");
        }
        assert!(
            stdout.contains("fence enabled: FENCE_TYPE = 4, FENCE_ENABLE = 1"),
            "{stdout}"
        );
        // What the vehicle holds is what the .plan says.
        let plan_file = dir.path().join(format!("out/{name}.plan"));
        let planned = mavplan::formats::read_mission(&plan_file).unwrap();
        assert!(
            planned.fence.zones.len() >= 2,
            "{name}: {:?}",
            planned.fence
        );
        assert!(planned.rally.len() >= 2, "{name}: {:?}", planned.rally);
        assert_list(
            &mock.stored_list("fence"),
            &fence_items(&planned.fence),
            name,
        );
        assert_list(
            &mock.stored_list("rally"),
            &rally_items(&planned.rally),
            name,
        );
        // Downloaded again into a .plan: the same fence and rally points.
        let (code, stdout, stderr) = mavplan(
            &[
                "download",
                "--connect",
                &mock.url,
                "-o",
                "back.plan",
                "--type",
                "fence,rally",
            ],
            dir.path(),
        );
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains("fence ("), "{stdout}");
        let back = mavplan::formats::read_mission(&dir.path().join("back.plan")).unwrap();
        assert_eq!(back.fence, planned.fence, "{name}");
        assert_eq!(back.rally, planned.rally, "{name}");
        // Clearing the fence leaves the rally points and the mission.
        let (code, _, stderr) = mavplan(
            &["clear", "--connect", &mock.url, "--type", "fence"],
            dir.path(),
        );
        assert_eq!(code, 0, "{stderr}");
        assert!(mock.stored_list("fence").is_empty());
        assert_eq!(mock.stored_list("rally").len(), planned.rally.len());
        assert_eq!(mock.stored().len(), planned.items.len());
    }
}

#[test]
fn the_plan_file_with_a_fence_round_trips_byte_for_byte() {
    for name in ["paper-fig2", "zurich-dem"] {
        let fence = fence_for(name);
        let dir = tempfile::tempdir().unwrap();
        plan_json(&mission_with(dir.path(), name, fence), dir.path());
        let path = dir.path().join(format!("out/{name}.plan"));
        let bytes = std::fs::read(&path).unwrap();
        let mission = mavplan::formats::read_mission(&path).unwrap();
        let again = mavplan::formats::qgc::to_string(&mission).unwrap();
        assert_eq!(again.as_bytes(), &bytes[..], "{name}");
    }
}

#[test]
fn the_legs_clearance_from_every_zone_agrees_with_an_independent_computation() {
    for name in ["paper-fig2", "zurich-dem"] {
        let fence = fence_for(name);
        let dir = tempfile::tempdir().unwrap();
        let summary = plan_json(&mission_with(dir.path(), name, fence), dir.path());
        let plan = dir.path().join(format!("out/{name}.plan"));
        let py = python_json("tests/py/fence_clearance.py", [plan.as_os_str()]);
        let ours = summary["fence"]["zones"].as_array().unwrap();
        let theirs = py["zones"].as_array().unwrap();
        assert_eq!(ours.len(), theirs.len(), "{name}");
        // The .plan lists polygons before circles; so does the mission (no circles here).
        for (o, t) in ours.iter().zip(theirs) {
            assert_eq!(o["kind"], t["kind"]);
            let (a, b) = (
                o["least_clearance_m"].as_f64().unwrap(),
                t["least_m"].as_f64().unwrap(),
            );
            // Sampled every 0.5 m, the independent figure is at most 0.25 m above the truth.
            assert!(
                a > 3.0 && (a - b).abs() < 0.3,
                "{name} {}: {a} vs {b}",
                o["kind"]
            );
        }
        assert_eq!(
            summary["fence"]["route_end"],
            py["route"].as_array().unwrap().last().unwrap().clone(),
            "{name}: where RTL goes"
        );
    }
}

#[test]
fn a_fence_the_mission_would_breach_is_refused_naming_the_leg_and_the_zone() {
    let dir = tempfile::tempdir().unwrap();
    // A level the paper's path goes through (the rally point near the goal keeps RTL short).
    let low = mission_with(
        dir.path(),
        "paper-fig2",
        "\n[fence]\nlevel = 0.5\n\n[[rally]]\nat = [3.4, 2.6]\n",
    );
    let (code, _, stderr) = mavplan(&["plan", low.to_str().unwrap(), "--out", "out"], dir.path());
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("fence: leg 1 (home → item 2) goes ")
            && stderr.contains("into exclusion polygon")
            && stderr.contains("f ≥ 0.5 round"),
        "{stderr}"
    );
    assert!(!dir.path().join("out").exists(), "nothing is written");

    // A square the user drew over a stretch of the planned route: the independent computation
    // on the mission items planned without it names the same first leg.
    let clean = plan_json(
        &mission_with(dir.path(), "paper-fig2", fence_for("paper-fig2")),
        dir.path(),
    );
    let items = clean["mission"]["items"].as_u64().unwrap();
    assert!(items > 10);
    let plan = mavplan::formats::read_mission(&dir.path().join("out/paper-fig2.plan")).unwrap();
    let wp = plan.items[8];
    let (lat, lon) = (wp.lat_deg(), wp.lon_deg());
    let d = 0.0004;
    let square = format!(
        "\n[[fence.polygon]]\npoints = [{{ lat = {a}, lon = {b} }}, {{ lat = {a}, lon = {c} }}, \
         {{ lat = {e}, lon = {c} }}, {{ lat = {e}, lon = {b} }}]\n",
        a = lat - d,
        b = lon - d,
        c = lon + d,
        e = lat + d
    );
    let drawn = mission_with(
        dir.path(),
        "paper-fig2",
        &(fence_for("paper-fig2").to_string() + &square),
    );
    let (code, _, stderr) = mavplan(
        &["plan", drawn.to_str().unwrap(), "--out", "out2"],
        dir.path(),
    );
    assert_eq!(code, 2, "{stderr}");
    // Independently: the same fence, the route of the clean plan.
    let mut with_square = plan.clone();
    with_square.fence.zones = vec![mavplan::fence::Zone::Polygon {
        inclusion: false,
        vertices: [(-d, -d), (-d, d), (d, d), (d, -d)]
            .iter()
            .map(|(dl, dn)| mavplan::fence::LatLonE7::from_deg(lat + dl, lon + dn))
            .collect(),
    }];
    let probe = dir.path().join("probe.plan");
    mavplan::formats::qgc::write(&probe, &with_square).unwrap();
    let py = python_json("tests/py/fence_clearance.py", [probe.as_os_str()]);
    let zone = &py["zones"][0];
    assert!(zone["least_m"].as_f64().unwrap() < 0.0, "{py}");
    let route: Vec<&str> = py["route"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let leg = zone["first"].as_u64().unwrap() as usize;
    let named = format!("leg {leg} ({} → {})", route[leg - 1], route[leg]);
    assert!(
        stderr.contains(&named) && stderr.contains("exclusion polygon 3 (fence.polygon[0])"),
        "{named}: {stderr}"
    );
}

#[test]
fn list_options_that_cannot_work_are_refused_before_connecting() {
    let dir = tempfile::tempdir().unwrap();
    // A .waypoints mission has no fence to enable.
    let plain = mission_with(dir.path(), "paper-fig2", "");
    let (code, _, stderr) = mavplan(
        &["plan", plain.to_str().unwrap(), "--out", "out"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    let unreachable = "udpout:127.0.0.1:9";
    let (code, _, stderr) = mavplan(
        &[
            "upload",
            "out/paper-fig2.waypoints",
            "--connect",
            unreachable,
            "--enable-fence",
        ],
        dir.path(),
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--enable-fence: out/paper-fig2.waypoints has no fence zones to enable"),
        "{stderr}"
    );
    let (code, _, stderr) = mavplan(
        &[
            "upload",
            "out/paper-fig2.waypoints",
            "--connect",
            unreachable,
            "--only",
            "rally",
        ],
        dir.path(),
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("--only rally: the mission has no rally"),
        "{stderr}"
    );
    let (code, _, stderr) = mavplan(
        &[
            "download",
            "--connect",
            unreachable,
            "-o",
            "x.waypoints",
            "--type",
            "fence",
        ],
        dir.path(),
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("x.waypoints: a .waypoints file holds only the mission"),
        "{stderr}"
    );
    assert!(!dir.path().join("x.waypoints").exists());
    let (code, _, stderr) = mavplan(
        &["clear", "--connect", unreachable, "--type", "geofence"],
        dir.path(),
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("`geofence` is none of mission, fence, rally"),
        "{stderr}"
    );
}

#[test]
fn the_return_is_judged_where_rtl_goes_to_the_rally_point_not_home() {
    let dir = tempfile::tempdir().unwrap();
    // Plain, zurich-dem's RTL flies home low over the hills, and mavplan warns.
    let plain = mission_with(dir.path(), "zurich-dem", "");
    let (code, _, stderr) = mavplan(&["plan", plain.to_str().unwrap(), "--out", "a"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("the return home"), "{stderr}");
    // With a rally point near the goal, RTL goes there, over no hill: no warning.
    let fenced = mission_with(dir.path(), "zurich-dem", fence_for("zurich-dem"));
    let (code, stdout, stderr) = mavplan(
        &["plan", fenced.to_str().unwrap(), "--out", "b", "--json"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(!stderr.contains("the return"), "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["fence"]["route_end"], "rally point 1 (RTL)");
}

#[test]
fn a_fence_beyond_the_vehicles_storage_is_warned_of_and_the_vehicle_refuses_it() {
    let dir = tempfile::tempdir().unwrap();
    // zurich-population's raster makes four zones of up to 20 vertices at f = 3: 644 bytes.
    let mission = mission_with(
        dir.path(),
        "zurich-population",
        "\n[fence]\nlevel = 3.0\ninclusion_buffer_m = 600.0\n\n[[rally]]\nat = [2200.0, 2700.0]\n",
    );
    let mock = Mock::start(Transport::UdpOut, &[]);
    let (code, stdout, stderr) = mavplan(
        &[
            "upload",
            mission.to_str().unwrap(),
            "--connect",
            &mock.url,
            "--out",
            "out",
        ],
        dir.path(),
    );
    assert!(
        stderr.contains("warning: the fence takes 644 bytes of fence storage in 79 items"),
        "{stderr}"
    );
    // As warned: the mission goes in, the fence does not, and the vehicle says why.
    assert_eq!(code, 1, "{stdout}\n{stderr}");
    assert!(
        stderr.contains("fence upload: the vehicle refused the upload: MAV_MISSION_NO_SPACE")
            && stderr.contains("The vehicle's fence is unchanged")
            && stderr.contains("(already uploaded and verified: mission)"),
        "{stderr}"
    );
    assert!(mock.stored_list("fence").is_empty());
}
