//! A fenced mission flown on the flying mock vehicle (sitl/flight.py, which checks the fence in
//! flight as AC_Fence does): the planned mission keeps inside its fence all the way, and RTL
//! goes to the rally point near the goal, as the plan's route says; a fence across the route
//! makes the vehicle breach it there and return.

use std::path::Path;

use mavplan_testkit::missions::fenced;
use mavplan_testkit::mock::{flying, home_flag, Mock, Transport};
use serde_json::Value;

fn mavplan(args: &[&str], dir: &Path) -> (i32, String, String) {
    mavplan_testkit::run(env!("CARGO_BIN_EXE_mavplan"), args, dir)
}

/// The fenced paper-fig2 written into `dir`, and its plan.
fn fenced_fig2(dir: &Path) -> (String, mavplan::pipeline::Planned) {
    let (text, _) = fenced("paper-fig2");
    let path = dir.join("paper-fig2.toml");
    std::fs::write(&path, &text).unwrap();
    let spec = mavplan::spec::parse(&text, &path).unwrap();
    let planned = mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent).unwrap();
    (path.display().to_string(), planned)
}

/// Metres between two latitude/longitude pairs (equirectangular: fine over a few km).
fn apart(a: (f64, f64), b: (f64, f64)) -> f64 {
    let k = 6_371_000.0_f64.to_radians();
    let dn = (a.0 - b.0) * k;
    let de = (a.1 - b.1) * k * a.0.to_radians().cos();
    dn.hypot(de)
}

/// The last position of the flown track (`out/NAME-flown.geojson`'s track line).
fn last_position(dir: &Path) -> (f64, f64) {
    let text = std::fs::read_to_string(dir.join("out/paper-fig2-flown.geojson")).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let line = doc["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["geometry"]["type"] == "LineString")
        .expect("the flown track");
    let last = line["geometry"]["coordinates"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    (last[1].as_f64().unwrap(), last[0].as_f64().unwrap())
}

#[test]
fn the_planned_mission_flies_inside_its_fence_and_returns_to_the_rally_point() {
    let dir = tempfile::tempdir().unwrap();
    let (mission, p) = fenced_fig2(dir.path());
    let home = home_flag(&p);
    let mock = Mock::start(Transport::UdpOut, &flying(&home, &[]));
    let (code, stdout, stderr) = mavplan(
        &[
            "fly",
            &mission,
            "--connect",
            &mock.url,
            "--out",
            "out",
            "--json",
            "--arm",
            "--enable-fence",
        ],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.contains("fence enabled: FENCE_TYPE = 4, FENCE_ENABLE = 1"),
        "{stderr}"
    );
    assert!(!stderr.contains("breached"), "{stderr}");
    let summary: Value = serde_json::from_str(&stdout).unwrap();
    let f = &summary["fidelity"];
    assert_eq!(f["route_complete"], true, "{f:#}");
    assert_eq!(f["ending"]["reason"], "landed", "{f:#}");
    assert_eq!(summary["fence"]["route_end"], "rally point 1 (RTL)");
    // It landed at the rally point near the goal, not at home.
    let rally = p.mission.rally[0].position;
    let end = last_position(dir.path());
    let d = apart(end, (rally.lat_deg(), rally.lon_deg()));
    assert!(d < 15.0, "landed {d:.1} m from the rally point");
    assert!(apart(end, (p.home.lat_deg, p.home.lon_deg)) > 500.0);
}

#[test]
fn a_fence_across_the_route_is_breached_there_and_the_vehicle_returns() {
    let dir = tempfile::tempdir().unwrap();
    let (_, p) = fenced_fig2(dir.path());
    // The planned mission with a square drawn over its eighth item: a .plan is uploaded as it
    // is, unchecked, so the vehicle meets the square in flight.
    let mut m = p.mission.clone();
    let wp = m.items[8];
    let d = 0.0004;
    m.fence.zones.push(mavplan::fence::Zone::Polygon {
        inclusion: false,
        vertices: [(-d, -d), (-d, d), (d, d), (d, -d)]
            .iter()
            .map(|(a, b)| mavplan::fence::LatLonE7::from_deg(wp.lat_deg() + a, wp.lon_deg() + b))
            .collect(),
    });
    let plan = dir.path().join("crossed.plan");
    mavplan::formats::qgc::write(&plan, &m).unwrap();
    let home = home_flag(&p);
    let mock = Mock::start(Transport::UdpOut, &flying(&home, &[]));
    let (code, _, stderr) = mavplan(
        &[
            "fly",
            plan.to_str().unwrap(),
            "--connect",
            &mock.url,
            "--out",
            "out",
            "--arm",
            "--enable-fence",
        ],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    // The vehicle says so, then switches to RTL, before the route is done.
    let breach = stderr
        .find("Polygon fence breached")
        .unwrap_or_else(|| panic!("no breach: {stderr}"));
    let rtl = stderr[breach..]
        .find("mode RTL")
        .unwrap_or_else(|| panic!("no RTL after the breach: {stderr}"));
    // It never reached the square's item, nor anything after it.
    assert!(rtl > 0);
    for seq in 8..m.items.len() {
        assert!(
            !stderr.contains(&format!("Reached command #{seq}\n")),
            "item {seq} reached: {stderr}"
        );
    }
    assert!(stderr.contains("Reached command #7\n"), "{stderr}");
}
