//! Sample missions at the [`ZURICH`] home, and item-by-item comparison: an awkward one for the
//! file formats and a numbered one of any length for the link (the long survey of the scale
//! tests is [`crate::scale::long_mission`]); and the bundled mission files (`missions/*.toml`),
//! planned as they are or for another vehicle.

use std::path::{Path, PathBuf};

use mavplan::formats::qgc::home_item;
use mavplan::mission::{cmd, frame, Mission, MissionItem, Vehicle};

use crate::checks::{self, Zero};
use crate::frame::ZURICH;

/// A NaN parameter (QGroundControl's "unset", e.g. yaw).
pub const NAN: f32 = f32::NAN;

/// Degrees as the 10⁻⁷ degrees of a MAVLink position.
pub fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

/// A mission like the planner makes (home, takeoff, speed, waypoints, RTL), with awkward numbers:
/// fractional f32 altitudes, NaN yaw, negative coordinates, frames 3, 0 and 10.
pub fn awkward(vehicle: Vehicle) -> Mission {
    Mission {
        vehicle,
        fence: Default::default(),
        rally: Vec::new(),
        items: vec![
            home_item(e7(ZURICH.lat_deg), e7(ZURICH.lon_deg), ZURICH.alt_m as f32),
            MissionItem::new(22, 3, [0.0, 0.0, 0.0, NAN], 0, 0, 30.0),
            MissionItem::new(178, 2, [1.0, 13.7, -1.0, 0.0], 0, 0, 0.0),
            MissionItem::new(16, 3, [0.0, 0.0, 0.0, NAN], 473_981_234, 85_462_347, 61.37),
            MissionItem::new(16, 3, [0.0, 2.5, 0.0, NAN], 473_990_001, 85_470_009, 0.1),
            MissionItem::new(
                16,
                0,
                [0.0, 0.0, 0.0, NAN],
                474_000_123,
                85_480_777,
                563.123_4,
            ),
            MissionItem::new(
                16,
                10,
                [0.0, 0.0, 0.0, NAN],
                -338_688_197,
                -1_512_092_955,
                60.0,
            ),
            MissionItem::new(20, 3, [0.0; 4], 0, 0, 0.0),
        ],
    }
}

/// A mission shaped like mavplan's: home, takeoff, speed, `n - 4` waypoints, RTL, every
/// position and altitude different; moved north by `shift` × 10⁻⁷ degrees (to tell two
/// missions apart).
pub fn numbered(n: usize, shift: i32) -> Mission {
    assert!(n >= 4, "a sample mission has at least 4 items");
    let (lat0, lon0) = (e7(ZURICH.lat_deg), e7(ZURICH.lon_deg));
    let wp = |i: usize, command: u16, f: u8| MissionItem {
        current: i == 0,
        ..MissionItem::new(
            command,
            f,
            [0.0, 0.0, 0.0, NAN],
            lat0 + 937 * i as i32 + shift,
            lon0 - 611 * (i as i32 % 97),
            30.0 + 0.37 * (i % 211) as f32,
        )
    };
    let positionless = |command: u16, params: [f32; 4]| {
        MissionItem::new(command, frame::MISSION, params, 0, 0, 0.0)
    };
    let mut items = vec![
        wp(0, cmd::NAV_WAYPOINT, frame::GLOBAL),
        wp(1, cmd::NAV_TAKEOFF, frame::GLOBAL_RELATIVE_ALT_INT),
        positionless(cmd::DO_CHANGE_SPEED, [1.0, 14.5, -1.0, 0.0]),
    ];
    items.extend((3..n - 1).map(|i| wp(i, cmd::NAV_WAYPOINT, frame::GLOBAL_RELATIVE_ALT_INT)));
    items.push(positionless(cmd::NAV_RETURN_TO_LAUNCH, [0.0; 4]));
    Mission::new(Vehicle::Copter, items)
}

/// Panics unless `a` and `b` hold the same items field by field, bit for bit, NaN equal to NaN
/// (`MissionItem`'s `==` says NaN != NaN); `what` names the comparison.
pub fn assert_same_items(a: &[MissionItem], b: &[MissionItem], what: &str) {
    checks::assert_same_items(a, b, Zero::Signed, what);
}

/// The bundled mission files (`missions/*.toml`): each path and its text, sorted by path.
pub fn bundled() -> Vec<(PathBuf, String)> {
    let dir = crate::repo().join("missions");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p)
                .unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()));
            (p, text)
        })
        .collect()
}

/// Mission-file `text` with `[mission]`'s `vehicle` set to `vehicle` (`"plane"`, `"copter"`):
/// the key's line replaced, else the key added right under `[mission]`, else a `[mission]`
/// table with it appended.
pub fn with_vehicle(text: &str, vehicle: &str) -> String {
    let key = format!("vehicle = \"{vehicle}\"");
    let mut out = Vec::new();
    let (mut table, mut header_at, mut done) = (String::new(), None, false);
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            table = t.trim_matches(['[', ']']).trim().to_string();
            if table == "mission" {
                header_at = Some(out.len());
            }
        } else if table == "mission"
            && t.strip_prefix("vehicle")
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        {
            out.push(key.clone());
            done = true;
            continue;
        }
        out.push(line.to_string());
    }
    match (done, header_at) {
        (true, _) => {}
        (false, Some(at)) => out.insert(at + 1, key),
        (false, None) => out.extend(["[mission]".to_string(), key]),
    }
    out.join("\n") + "\n"
}

/// Plans mission-file `text` as though it were the file `path` (its relative paths, such as a
/// DEM, are read beside `path`): the mission items the pipeline builds. Panics on an error.
pub fn plan_text(text: &str, path: &Path) -> Mission {
    let spec = mavplan::spec::parse(text, path)
        .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
    mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent)
        .unwrap_or_else(|e| panic!("{} does not plan: {e}", path.display()))
        .mission
}

/// The fence appended to a bundled mission for the fence tests: for paper-fig2 a level its
/// path keeps 70 m from, a 150 m inclusion buffer, three picked rally points and one near the
/// goal (where RTL then goes); for zurich-dem its hazards' level 1.5 and a 600 m buffer.
pub fn fence_for(name: &str) -> &'static str {
    match name {
        "paper-fig2" => {
            "\n[fence]\nlevel = 1.5\ninclusion_buffer_m = 150.0\nrally_pick = 3\n\n\
             [[rally]]\nat = [3.4, 2.6]\n"
        }
        "zurich-dem" => {
            "\n[fence]\nlevel = 1.5\ninclusion_buffer_m = 600.0\nrally_pick = 3\n\n\
             [[rally]]\nat = [2200.0, 2700.0]\n"
        }
        other => panic!("no test fence for {other}"),
    }
}

/// The bundled mission `name` (`missions/NAME.toml`) with `fence_for(name)` appended, as though
/// it were the file in `missions/`: (text, path) for [`plan_text`].
pub fn fenced(name: &str) -> (String, PathBuf) {
    let path = crate::repo().join(format!("missions/{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap();
    (text + fence_for(name), path)
}
