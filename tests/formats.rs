//! Mission files against independent readers and writers: pymavlink's `mavwp` for
//! `.waypoints`, Python's `json` for `.plan` and GeoJSON, plus malformed input and atomic writes.

mod support;

#[path = "formats/atomic.rs"]
mod atomic;
#[path = "formats/geojson.rs"]
mod geojson;
#[path = "formats/plan.rs"]
mod plan;
#[path = "formats/waypoints.rs"]
mod waypoints;

use std::fs;
use std::path::Path;
use std::process::Command;

use mavplan::formats::qgc;
use mavplan::mission::{Mission, MissionItem, Vehicle};
use serde_json::Value;
use support::assert_same_items;

pub(crate) const NAN: f32 = f32::NAN;

pub(crate) fn item(
    command: u16,
    frame: u8,
    params: [f32; 4],
    lat_e7: i32,
    lon_e7: i32,
    alt_m: f32,
) -> MissionItem {
    MissionItem {
        command,
        frame,
        current: false,
        autocontinue: true,
        params,
        lat_e7,
        lon_e7,
        alt_m,
    }
}

/// A mission like the planner makes (home, takeoff, speed, waypoints, RTL), with awkward numbers:
/// fractional f32 altitudes, NaN yaw, negative coordinates, frames 3, 0 and 10.
pub(crate) fn sample_mission(vehicle: Vehicle) -> Mission {
    Mission {
        vehicle,
        items: vec![
            qgc::home_item(473_977_420, 85_455_940, 488.0),
            item(22, 3, [0.0, 0.0, 0.0, NAN], 0, 0, 30.0),
            item(178, 2, [1.0, 13.7, -1.0, 0.0], 0, 0, 0.0),
            item(16, 3, [0.0, 0.0, 0.0, NAN], 473_981_234, 85_462_347, 61.37),
            item(16, 3, [0.0, 2.5, 0.0, NAN], 473_990_001, 85_470_009, 0.1),
            item(
                16,
                0,
                [0.0, 0.0, 0.0, NAN],
                474_000_123,
                85_480_777,
                563.123_4,
            ),
            item(
                16,
                10,
                [0.0, 0.0, 0.0, NAN],
                -338_688_197,
                -1_512_092_955,
                60.0,
            ),
            item(20, 3, [0.0; 4], 0, 0, 0.0),
        ],
    }
}

pub(crate) fn python(script: &str, args: &[&str]) -> Value {
    let path = support::repo().join("tests/py").join(script);
    let out = Command::new(support::python())
        .arg(path)
        .args(args)
        .output()
        .expect("run Python");
    assert!(
        out.status.success(),
        "{script} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("Python printed JSON")
}

pub(crate) fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

pub(crate) fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// SplitMix64, so the test needs no random-number crate.
pub(crate) fn next(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
