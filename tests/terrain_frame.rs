//! A terrain-frame mission's legs as the vehicle flies them (`altitude.terrain_frame` of the
//! JSON summary), against an independent computation: tests/py/terrain_frame_flown.py reads
//! the `.waypoints` mavplan wrote and flies its legs over the vehicle's terrain as the mock's
//! own AP_Terrain model builds it from the DEM (sitl/terrain.py, sitl/terrain_check.py).

use std::path::Path;

use mavplan_testkit::{python_json, repo, run};
use serde_json::Value;

/// The bundled zurich-dem mission in the terrain frame at `spacing` m (none: the default),
/// written beside the DEM's folder so its relative path holds; planned with `--json`.
fn plan_terrain_frame(dir: &Path, spacing: Option<u16>) -> (Value, String) {
    let text = std::fs::read_to_string(repo().join("missions/zurich-dem.toml")).unwrap();
    let spacing = spacing.map_or(String::new(), |s| format!("\nterrain_spacing_m = {s}"));
    let text = text.replace(
        "frame = \"relative\"",
        &format!("frame = \"terrain\"{spacing}"),
    );
    assert!(text.contains("frame = \"terrain\""));
    let dem = repo().join("missions/terrain/zurich-hills-1s.asc");
    let text = text.replace("terrain/zurich-hills-1s.asc", dem.to_str().unwrap());
    let mission = dir.join("zurich-tf.toml");
    std::fs::write(&mission, text).unwrap();
    let out = dir.join("out");
    let (code, stdout, stderr) = run(
        env!("CARGO_BIN_EXE_mavplan"),
        &[
            "plan",
            mission.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ],
        dir,
    );
    assert_eq!(code, 0, "{stderr}");
    (serde_json::from_str(&stdout).unwrap(), stderr)
}

#[test]
fn the_flown_clearance_agrees_with_an_independent_vehicle() {
    for spacing in [Some(30), None] {
        let dir = tempfile::tempdir().unwrap();
        let (summary, _) = plan_terrain_frame(dir.path(), spacing);
        let t = &summary["altitude"]["terrain_frame"];
        let grid = spacing.unwrap_or(100);
        assert_eq!(t["spacing_m"], grid);
        assert!(t["uncovered"].is_null(), "{t}");
        let wpl = dir.path().join("out/zurich-dem.waypoints");
        let py = python_json(
            "tests/py/terrain_frame_flown.py",
            [
                repo()
                    .join("missions/terrain/zurich-hills-1s.asc")
                    .as_os_str(),
                wpl.as_os_str(),
                grid.to_string().as_ref(),
            ],
        );
        let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
        // The two sample the legs a little differently (map metres against degrees) and the
        // file keeps heights to 0.1 mm: centimetres.
        for k in [
            "min_clearance_m",
            "max_ground_error_m",
            "home_ground_error_m",
        ] {
            assert!(
                (f(t, k) - f(&py, k)).abs() < 0.02,
                "{grid} m, {k}: mavplan {t} Python {py}"
            );
        }
        assert_eq!(t["min_clearance_leg"], py["min_clearance_leg"], "{t} {py}");
        // The vehicle's grid is off the DEM, and the straight AMSL legs are not what it flies.
        assert!(f(t, "max_ground_error_m") > 0.5, "{t}");
        let straight = summary["altitude"]["min_clearance_m"].as_f64().unwrap();
        assert!(
            (f(t, "min_clearance_m") - straight).abs() > 0.1,
            "{t} {straight}"
        );
    }
}

#[test]
fn a_coarse_vehicle_grid_is_warned_about_and_other_frames_have_no_report() {
    let dir = tempfile::tempdir().unwrap();
    let (summary, stderr) = plan_terrain_frame(dir.path(), Some(1000));
    let t = &summary["altitude"]["terrain_frame"];
    assert!(t["min_clearance_m"].as_f64().unwrap() < 57.0, "{t}");
    assert!(
        stderr.contains("flown in the terrain frame over its 1000 m terrain grid")
            && stderr.contains("below the terrain"),
        "{stderr}"
    );
    let (code, stdout, _) = run(
        env!("CARGO_BIN_EXE_mavplan"),
        &[
            "plan",
            repo().join("missions/zurich-dem.toml").to_str().unwrap(),
            "--out",
            dir.path().join("rel").to_str().unwrap(),
            "--json",
        ],
        dir.path(),
    );
    assert_eq!(code, 0);
    let rel: Value = serde_json::from_str(&stdout).unwrap();
    assert!(
        rel["altitude"].get("terrain_frame").is_none(),
        "{}",
        rel["altitude"]
    );
}
