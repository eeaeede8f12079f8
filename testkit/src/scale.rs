//! The inputs of the scale tests and benchmarks (docs/benchmarks.md): seeded random hazard
//! fields on the paper's route, a long mission shaped like mavplan's, and SRTM tiles whose
//! heights are a known smooth function.
//!
//! Shared by `tests/scale.rs` (correctness) and `benches/scale.rs` (time and memory), so that
//! both measure exactly the same inputs.

use std::path::Path;

use mavplan::geo::{Geodetic, MapFrame};
use mavplan::mission::{self, Mission};
use mavplan::mission::{AltFrame, Finish, Home, ItemOptions};
use mavplan::spec::{self, MissionSpec};
use mavplan::waypoints::Waypoint;

use crate::dem::write_hgt;
use crate::frame::{map_frame, ZURICH};
use crate::paper::{self, TOTAL_A};
use crate::rng::SplitMix64;

/// Half the side of the square the hazard centres are spread over, map units (it holds the
/// paper's A and B and the longest admissible detours).
pub const BOX_HALF: f64 = 5.0;

/// The mission-file text of `n` rational hazards, seeded by `seed`, planned between the
/// paper's A and B over its lengths (so that only the number of hazards changes): centres
/// uniform over the box, a = 8 / n each (so the total risk stays comparable across n),
/// b ∈ [0.5, 1.5), c, d ∈ [0.5, 2) and a random rotation; planned with `solver.sweep = sweep`.
pub fn hazard_mission_text(n: usize, seed: u64, sweep: usize) -> String {
    split_hazard_mission_text(n, 1, seed, sweep)
}

/// The field of [`hazard_mission_text`]`(n, seed, ..)` written as `n × copies` sources: each
/// hazard split into `copies` identical ones of a / `copies`. The field, and so the planner's
/// work, is the same for every `copies` (up to rounding); only the cost of evaluating it grows.
pub fn split_hazard_mission_text(n: usize, copies: usize, seed: u64, sweep: usize) -> String {
    let mut rng = SplitMix64::new(seed);
    let mut text = format!(
        "name = \"scale-{n}-hazards\"\n{}[solver]\nsweep = {sweep}\n",
        paper::route_toml()
    );
    let a = TOTAL_A / (n * copies) as f64;
    for _ in 0..n {
        let (x, y) = (
            rng.uniform(-BOX_HALF, BOX_HALF),
            rng.uniform(-BOX_HALF, BOX_HALF),
        );
        let (b, c, d) = (
            rng.uniform(0.5, 1.5),
            rng.uniform(0.5, 2.0),
            rng.uniform(0.5, 2.0),
        );
        let rot = rng.uniform(0.0, 180.0);
        for _ in 0..copies {
            text.push_str(&format!(
                "[[hazard]]\ncenter = [{x:.6}, {y:.6}]\na = {a:e}\nb = {b:.6}\nc = {c:.6}\n\
                 d = {d:.6}\nrotation_deg = {rot:.3}\n"
            ));
        }
    }
    text
}

/// [`hazard_mission_text`] parsed and checked.
pub fn hazard_mission(n: usize, seed: u64, sweep: usize) -> MissionSpec {
    let text = hazard_mission_text(n, seed, sweep);
    spec::parse(&text, Path::new("scale.toml")).expect("the generated mission is valid")
}

/// [`split_hazard_mission_text`] parsed and checked.
pub fn split_hazard_mission(n: usize, copies: usize, seed: u64, sweep: usize) -> MissionSpec {
    let text = split_hazard_mission_text(n, copies, seed, sweep);
    spec::parse(&text, Path::new("scale.toml")).expect("the generated mission is valid")
}

/// A mission of exactly `items` items built by [`mission::build`] (home at [`ZURICH`], takeoff, speed,
/// `items − 4` waypoints, RTL): a lawn-mower survey of 40 m × 20 m steps with altitudes that
/// follow rolling ground, so that positions and altitudes are all different and awkward.
pub fn long_mission(items: usize) -> Mission {
    assert!(items >= 5, "a long mission has at least one waypoint");
    let n = items - 4;
    let per_row = 50;
    let waypoints: Vec<Waypoint> = (0..n)
        .map(|i| {
            let (row, k) = (i / per_row, i % per_row);
            let col = if row % 2 == 0 { k } else { per_row - 1 - k };
            let (east_m, north_m) = (40.0 * col as f64 + 0.37, 20.0 * row as f64 - 0.61);
            // ~1.1e-5 degrees per metre is plenty for a synthetic survey.
            let lat_deg = ZURICH.lat_deg + north_m / 111_195.0;
            let lon_deg = ZURICH.lon_deg + east_m / (111_195.0 * ZURICH.lat_deg.to_radians().cos());
            let ground = 488.0 + 35.0 * (east_m / 700.0).sin() * (north_m / 900.0).cos();
            Waypoint {
                index: i,
                map: [east_m / 100.0, north_m / 100.0],
                east_m,
                north_m,
                lat_deg,
                lon_deg,
                alt_amsl_m: ground + 60.0 + 0.013 * i as f64,
                alt_terrain_m: 60.0 + 0.013 * i as f64,
                dist_m: 0.0,
                t_s: 0.0,
            }
        })
        .collect();
    let spec = ItemOptions {
        frame: AltFrame::Relative,
        takeoff_alt_m: 30.0,
        finish: Finish::Rtl,
        home: Home::Origin,
        vehicle: mission::Vehicle::Copter,
        climb_limit_deg: 12.0,
    };
    let m = mission::build(ZURICH, ZURICH.alt_m, &waypoints, 12.5, &spec, None);
    assert_eq!(
        m.items.len(),
        items,
        "home, takeoff, waypoints with the speed after the first, RTL"
    );
    m
}

/// The four SRTM tiles around 48° N, 9° E: their south-west corners (lat, lon).
pub const TILES: [(i32, i32); 4] = [(47, 8), (47, 9), (48, 8), (48, 9)];

/// A route through all four tiles, SW → SE → NE → NW, as (lat, lon) corners: a straight line
/// meets at most three of four tiles round a corner, so the route tours them.
pub const TOUR: [(f64, f64); 4] = [(47.5, 8.5), (47.5, 9.5), (48.5, 9.5), (48.5, 8.5)];

/// The map at the tiles' common corner, 48° N 9° E, in metres.
pub fn corner_frame() -> MapFrame {
    let corner = Geodetic {
        lat_deg: 48.0,
        lon_deg: 9.0,
        alt_m: 500.0,
    };
    map_frame(corner, 1.0)
}

/// The known ground of the generated tiles, metres AMSL at (lat, lon) in degrees: two smooth
/// waves (wavelengths ~10–60 km) between about 270 and 930 m, one function over all four tiles so
/// the seams are continuous.
pub fn ground_m(lat: f64, lon: f64) -> f64 {
    use std::f64::consts::TAU;
    let (y, x) = (lat - 47.0, lon - 8.0);
    600.0
        + 250.0 * (TAU * y / 0.37).sin() * (TAU * x / 0.53).cos()
        + 80.0 * (TAU * (y / 0.11 + x / 0.13)).sin()
}

/// The SRTM file name of the tile with south-west corner (lat, lon) (northern, eastern).
pub fn tile_name(lat: i32, lon: i32) -> String {
    format!("N{lat:02}E{lon:03}.hgt")
}

/// Write the tile with south-west corner `corner` into `dir`: `side`² samples (1201 for 3″,
/// 3601 for 1″), rows north to south, each sample [`ground_m`] rounded to whole metres.
pub fn write_tile(dir: &Path, corner: (i32, i32), side: usize) {
    let step = 1.0 / (side - 1) as f64;
    write_hgt(dir, &tile_name(corner.0, corner.1), side, |r, c| {
        let lat = f64::from(corner.0 + 1) - r as f64 * step;
        let lon = f64::from(corner.1) + c as f64 * step;
        ground_m(lat, lon).round() as i16
    });
}

/// Write all four [`TILES`] of `side`² samples into `dir`.
pub fn write_tiles(dir: &Path, side: usize) {
    for corner in TILES {
        write_tile(dir, corner, side);
    }
}

/// Points every `step_m` metres along the straight map legs joining `corners` (map metres),
/// both ends included.
pub fn along(corners: &[[f64; 2]], step_m: f64) -> Vec<[f64; 2]> {
    let mut out = vec![corners[0]];
    for w in corners.windows(2) {
        let (p, q) = (w[0], w[1]);
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        let n = (len / step_m).ceil().max(1.0) as usize;
        out.extend((1..=n).map(|i| {
            let t = i as f64 / n as f64;
            [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
        }));
    }
    out
}
