//! A terrain-frame mission flown against the mock vehicle that asks for terrain as ArduPilot's
//! AP_Terrain does (sitl/terrain.py): mavplan serves every block from the mission's own DEM,
//! the mock checks each height against the DEM file independently, and arms once it has them.

use mavplan_testkit::mock::{flying, home_flag, Mock, Transport};
use mavplan_testkit::repo;
use serde_json::Value;

#[test]
fn a_terrain_frame_zurich_dem_is_served_checked_and_armed() {
    let dir = tempfile::tempdir().unwrap();
    // zurich-dem with its items above the terrain, its DEM by absolute path.
    let dem = repo().join("missions/terrain/zurich-hills-1s.asc");
    let text = std::fs::read_to_string(repo().join("missions/zurich-dem.toml"))
        .unwrap()
        .replace("frame = \"relative\"", "frame = \"terrain\"")
        .replace(
            "file = \"terrain/zurich-hills-1s.asc\"",
            &format!("file = {:?}", dem.display().to_string()),
        );
    assert!(text.contains("frame = \"terrain\""));
    let mission = dir.path().join("zurich-terrain.toml");
    std::fs::write(&mission, &text).unwrap();
    let spec = mavplan::spec::load(&mission).unwrap();
    let p = mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent).unwrap();
    let home = home_flag(&p);
    let log = dir.path().join("terrain.json");
    // TERRAIN_SPACING 30 m, the DEM's own 1″: at ArduPilot's default 100 m the blocks around
    // the vehicle reach beyond this DEM and it could never arm (docs/mavlink.md).
    let log_s = log.display().to_string();
    let dem_s = dem.display().to_string();
    let mock = Mock::start(
        Transport::UdpOut,
        &flying(
            &home,
            &[
                "--terrain-spacing",
                "30",
                "--terrain-dem",
                &dem_s,
                "--terrain-log",
                &log_s,
            ],
        ),
    );
    let m = mission.display().to_string();
    let (code, stdout, stderr) = mavplan_testkit::run(
        env!("CARGO_BIN_EXE_mavplan"),
        &[
            "fly",
            &m,
            "--connect",
            &mock.url,
            "--out",
            "out",
            "--json",
            "--arm",
            "--until-item",
            "4",
            "--arm-wait-s",
            "60",
        ],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stderr.contains("mavplan: flight: armed"), "{stderr}");
    // The mock writes its summary within 0.2 s of a change (sitl/terrain_check.py).
    std::thread::sleep(std::time::Duration::from_millis(400));
    drop(mock);
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&log).unwrap()).unwrap();
    // It armed, so nothing it had asked for was pending then (AP_Terrain::pre_arm_checks);
    // what it asks for after the recording stopped (the blocks ahead on the route) nobody
    // serves any more, so "unanswered" is not asserted.
    assert_eq!(summary["data_ignored"], 0, "{summary:#}");
    assert!(summary["blocks_complete"].as_u64().unwrap() > 0);
    assert!(
        summary["points_checked"].as_u64().unwrap() > 1000,
        "{summary:#}"
    );
    assert_eq!(summary["points_outside_dem"], 0, "{summary:#}");
    let worst = summary["max_abs_error_m"].as_f64().unwrap();
    assert!(
        worst <= 0.5,
        "a served height {worst} m off the DEM: {:#}",
        summary["worst"]
    );
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["fidelity"]["ending"]["reason"], "reached_item");
}
