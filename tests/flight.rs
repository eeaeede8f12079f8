//! End to end: `mavplan plan` writes a `.waypoints` file; pymavlink reads it back, and every
//! straight leg the autopilot will fly is walked independently against the terrain model.

use std::path::Path;

use mavplan::mission::{cmd, frame, Home};
use mavplan_testkit::{assert_same_items, python_json, repo};
use serde_json::Value;

/// Runs the `mavplan` binary with `args` in `dir`: exit code, stdout, stderr.
fn mavplan(args: &[&str], dir: &Path) -> (i32, String, String) {
    mavplan_testkit::run(env!("CARGO_BIN_EXE_mavplan"), args, dir)
}

/// Runs `mavplan plan` on a bundled mission into a temporary folder; returns the folder and
/// the JSON summary, after checking that it warned of no transit from home into the ground.
fn plan(mission: &str) -> (tempfile::TempDir, Value) {
    let dir = tempfile::tempdir().unwrap();
    let mission = format!("missions/{mission}.toml");
    let out = dir.path().to_str().unwrap();
    let (code, stdout, stderr) = mavplan(&["plan", &mission, "--json", "--out", out], &repo());
    assert_eq!(code, 0, "{stderr}");
    assert!(!stderr.contains("transit from home"), "{stderr}");
    (dir, serde_json::from_str(&stdout).unwrap())
}

/// The items as pymavlink's mavwp reads them: (command, frame, lat, lon, alt).
fn pymavlink_items(file: &Path) -> Vec<(u16, u8, f64, f64, f64)> {
    let v = python_json("tests/py/wpl_load.py", [file]);
    v["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| {
            (
                i["command"].as_u64().unwrap() as u16,
                i["frame"].as_u64().unwrap() as u8,
                i["x"].as_f64().unwrap(),
                i["y"].as_f64().unwrap(),
                i["z"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn check_flight(mission: &str) {
    let (dir, summary) = plan(mission);
    let spec = mavplan::spec::load(&repo().join(format!("missions/{mission}.toml"))).unwrap();
    let terrain = mavplan::terrain::load(
        &spec.terrain,
        &spec.frame,
        spec.frame.local.origin().alt_m,
        spec.dir(),
    )
    .unwrap();
    let items = pymavlink_items(&dir.path().join(format!("{}.waypoints", spec.name)));
    // Our own reader sees the same items.
    let ours =
        mavplan::formats::wpl::read(&dir.path().join(format!("{}.waypoints", spec.name))).unwrap();
    assert_eq!(ours.len(), items.len());
    // The .plan of the same plan carries the same items.
    let plan =
        mavplan::formats::qgc::read(&dir.path().join(format!("{}.plan", spec.name))).unwrap();
    assert_same_items(&plan.items, &ours, ".plan vs .waypoints");
    let geojson =
        std::fs::read_to_string(dir.path().join(format!("{}.geojson", spec.name))).unwrap();
    let geo: Value = serde_json::from_str(&geojson).unwrap();
    assert_eq!(geo["type"], "FeatureCollection");
    for (a, b) in ours.iter().zip(&items) {
        assert_eq!((a.command, a.frame), (b.0, b.1));
        assert!(
            (a.lat_deg() - b.2).abs() < 1e-9
                && (a.lon_deg() - b.3).abs() < 1e-9
                && (a.alt_m as f64 - b.4).abs() < 1e-3
        );
    }
    // Item 0 is home, at its altitude AMSL: what relative altitudes are above. Worked out
    // from the mission, not read from the file under test.
    let home_alt = match spec.items.home {
        Home::Origin => spec.frame.local.origin().alt_m,
        Home::Start => {
            let s = spec.frame.to_metres(spec.plan.start);
            terrain.height_m(s[0], s[1]).unwrap()
        }
    };
    assert!(
        (items[0].4 - home_alt).abs() < 1e-3,
        "home at {} m AMSL, expected {home_alt}",
        items[0].4
    );
    if spec.items.home == Home::Start {
        // No transit from home to check, and the key says so.
        assert_eq!(
            summary["altitude"].get("transit_clearance_m"),
            Some(&Value::Null)
        );
    }
    // Waypoints as (east m, north m, AMSL m).
    let wps: Vec<[f64; 3]> = items
        .iter()
        .skip(1) // home
        .filter(|i| i.0 == cmd::NAV_WAYPOINT)
        .map(|&(_, f, lat, lon, alt)| {
            let (e, n) = spec.frame.local.latlon_to_map(lat, lon);
            let amsl = match frame::canonical(f) {
                frame::GLOBAL_RELATIVE_ALT => alt + home_alt,
                frame::GLOBAL => alt,
                frame::GLOBAL_TERRAIN_ALT => alt + terrain.height_m(e, n).unwrap(),
                other => panic!("unexpected frame {other}"),
            };
            [e, n, amsl]
        })
        .collect();
    assert_eq!(
        wps.len() as u64,
        summary["mission"]["waypoints"].as_u64().unwrap()
    );
    let (clearance, tol, climb) = (
        spec.altitude.clearance_m,
        spec.legs.tolerance_m,
        spec.altitude.max_climb_deg,
    );
    // First and last waypoint at start and goal.
    let (s, g) = (
        spec.frame.to_metres(spec.plan.start),
        spec.frame.to_metres(spec.plan.goal),
    );
    assert!(
        (wps[0][0] - s[0]).hypot(wps[0][1] - s[1]) < tol,
        "first waypoint {:?} vs start {s:?}",
        wps[0]
    );
    let last = wps[wps.len() - 1];
    assert!(
        (last[0] - g[0]).hypot(last[1] - g[1]) < tol,
        "last waypoint {last:?} vs goal {g:?}"
    );
    // Walk every leg at 1 m.
    let mut least = f64::INFINITY;
    for w in wps.windows(2) {
        let (a, b) = (w[0], w[1]);
        let horiz = (b[0] - a[0]).hypot(b[1] - a[1]);
        let angle = (b[2] - a[2]).abs().atan2(horiz).to_degrees();
        assert!(
            angle <= climb + 1e-6,
            "leg {a:?} → {b:?} climbs at {angle:.3}° > {climb}°"
        );
        assert!(horiz <= spec.legs.max_spacing_m + 1e-6);
        let n = (horiz.ceil() as usize).max(2);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let p = [
                a[0] + t * (b[0] - a[0]),
                a[1] + t * (b[1] - a[1]),
                a[2] + t * (b[2] - a[2]),
            ];
            let c = p[2] - terrain.height_m(p[0], p[1]).unwrap();
            least = least.min(c);
            assert!(
                c >= clearance - tol - 1e-6,
                "clearance {c:.2} m at {p:?} on leg {a:?} → {b:?}"
            );
        }
    }
    // The summary's least clearance is over the legs, and agrees with ours.
    let reported = summary["altitude"]["min_clearance_m"].as_f64().unwrap();
    assert!(
        (reported - least).abs() < 0.5,
        "summary says {reported:.2} m, the walk found {least:.2} m"
    );
    // The risk flown along the straight legs is within 1 % of the smooth path's.
    let field = spec.plan.field.clone();
    let legs: Vec<[f64; 2]> = wps
        .iter()
        .map(|w| [w[0] / spec.frame.unit_m, w[1] / spec.frame.unit_m])
        .collect();
    let flown = field.path_integral(&legs);
    let planned = summary["path"]["risk_integral"].as_f64().unwrap();
    assert!(
        (flown / planned - 1.0).abs() < 0.01,
        "legs {flown} vs path {planned}"
    );
}

#[test]
fn paper_example_legs_clear_the_ground() {
    check_flight("paper-fig2");
}

#[test]
fn paper_relief_example_legs_clear_the_hill() {
    check_flight("paper-fig6");
}

#[test]
fn dem_mission_legs_clear_the_dem() {
    check_flight("zurich-dem");
}

#[test]
fn a_transit_from_home_into_a_hill_is_reported() {
    // paper-fig6 with home at the origin: the origin is on the hill's flank (250 m of relief
    // under it at the map's base altitude), so the straight transit from home at takeoff
    // altitude to the start, 2.5 km away, cuts through the ground.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo().join("missions/paper-fig6.toml")).unwrap();
    let text = text.replace("home = \"start\"", "home = \"origin\"");
    std::fs::write(dir.path().join("m.toml"), text).unwrap();
    let (code, stdout, stderr) = mavplan(&["plan", "m.toml", "--json"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("warning") && stderr.contains("transit from home"),
        "{stderr}"
    );
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert!(v["altitude"]["transit_clearance_m"].as_f64().unwrap() < 0.0);
    // With home at the start (the bundled missions) `check_flight` sees no transit and no
    // warning.
}

/// What ArduCopter flies differently from the plan is said before the flight: zurich-dem's
/// 12° legs at 18 m/s need 3.8 m/s of climb and sink (ArduCopter's defaults are 2.5 and 1.5),
/// and its return home at RTL_ALT (15 m above home) passes low over the ground near home;
/// paper-fig2 (level legs, flat ground) has neither.
#[test]
fn a_copter_plan_warns_of_vertical_speeds_and_a_low_return() {
    let warnings = |m: &str| {
        let spec = mavplan::spec::load(&repo().join(m)).unwrap();
        let p = mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent).unwrap();
        (p.warnings(), p.copter_return_clearance_m())
    };
    let (w, ret) = warnings("missions/zurich-dem.toml");
    assert!(
        w.iter()
            .any(|w| w.contains("WPNAV_SPEED_UP to at least 400")),
        "{w:?}"
    );
    let ret = ret.unwrap();
    assert!(ret < 57.0, "{ret}");
    assert!(
        w.iter()
            .any(|w| w.contains(&format!("passes only {ret:.1} m"))),
        "{w:?}"
    );
    let (w, ret) = warnings("missions/paper-fig2.toml");
    assert!(w.is_empty(), "{w:?}");
    assert!(ret.unwrap() >= 57.0);
}
