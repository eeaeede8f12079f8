//! The inputs of the scale tests and benchmarks (issue 6): seeded random hazard fields, a long
//! mission shaped like mavplan's, and SRTM tiles whose heights are a known smooth function.
//!
//! Shared by `tests/scale.rs` (correctness) and `benches/scale.rs` (time and memory), so that
//! both measure exactly the same inputs.
#![allow(dead_code)]

use std::path::Path;

use mavplan::geo::Geodetic;
use mavplan::mission::{self, Mission};
use mavplan::mission::{AltFrame, Finish, Home, ItemOptions};
use mavplan::spec::{self, MissionSpec};
use mavplan::waypoints::Waypoint;

/// SplitMix64: a tiny, well-mixed, seedable generator (no dependency for a few thousand draws).
pub struct Rng(u64);

impl Rng {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The paper's A and B (map units) and its admissible lengths: the route every hazard set is
/// planned on, so that only the number of hazards changes.
pub const START: [f64; 2] = [-3.0, -4.0];
/// B.
pub const GOAL: [f64; 2] = [3.0, 3.0];
/// V̄ range, map units (the paper's).
pub const PATH_LENGTH: [f64; 2] = [9.22, 14.56];
/// Half the side of the square the hazard centres are spread over, map units (it holds A, B and
/// the longest admissible detours).
pub const BOX_HALF: f64 = 5.0;
/// Σ aᵢ of every hazard set: the paper's four hazards have a = 4 + 2 + 1 + 1.
pub const TOTAL_A: f64 = 8.0;

/// The mission-file text of `n` rational hazards, seeded by `seed`: centres uniform over the
/// box, a = 8 / n each (so the total risk stays comparable across n), b ∈ [0.5, 1.5),
/// c, d ∈ [0.5, 2) and a random rotation; planned with `solver.sweep = sweep`.
pub fn hazard_mission_text(n: usize, seed: u64, sweep: usize) -> String {
    split_hazard_mission_text(n, 1, seed, sweep)
}

/// The field of [`hazard_mission_text`]`(n, seed, ..)` written as `n × copies` sources: each
/// hazard split into `copies` identical ones of a / `copies`. The field, and so the planner's
/// work, is the same for every `copies` (up to rounding); only the cost of evaluating it grows.
pub fn split_hazard_mission_text(n: usize, copies: usize, seed: u64, sweep: usize) -> String {
    let mut rng = Rng::new(seed);
    let mut text = format!(
        "name = \"scale-{n}-hazards\"\n\
         [frame]\norigin = {{ lat = 47.397742, lon = 8.545594, alt_m = 488.0 }}\nunit_m = 100.0\n\
         [route]\nstart = [{}, {}]\ngoal = [{}, {}]\n\
         [limits]\npath_length = [{}, {}]\n\
         [solver]\nsweep = {sweep}\n",
        START[0], START[1], GOAL[0], GOAL[1], PATH_LENGTH[0], PATH_LENGTH[1]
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

/// The home of the long missions (the paper's origin near Zurich).
pub const HOME: Geodetic = Geodetic {
    lat_deg: 47.397742,
    lon_deg: 8.545594,
    alt_m: 488.0,
};

/// A mission of exactly `items` items built by [`mission::build`] (home, takeoff, speed,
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
            let lat_deg = HOME.lat_deg + north_m / 111_195.0;
            let lon_deg = HOME.lon_deg + east_m / (111_195.0 * HOME.lat_deg.to_radians().cos());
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
    };
    let m = mission::build(HOME, HOME.alt_m, &waypoints, 12.5, &spec);
    assert_eq!(m.items.len(), items, "home, takeoff, speed, waypoints, RTL");
    m
}

/// The four SRTM tiles around 48° N, 9° E: their south-west corners (lat, lon).
pub const TILES: [(i32, i32); 4] = [(47, 8), (47, 9), (48, 8), (48, 9)];

/// A route through all four tiles, SW → SE → NE → NW, as (lat, lon) corners: a straight line
/// meets at most three of four tiles round a corner, so the route tours them.
pub const TOUR: [(f64, f64); 4] = [(47.5, 8.5), (47.5, 9.5), (48.5, 9.5), (48.5, 8.5)];

/// The map at the tiles' common corner, 48° N 9° E, in metres.
pub fn corner_frame() -> mavplan::geo::MapFrame {
    mavplan::geo::MapFrame {
        local: mavplan::geo::LocalFrame::new(Geodetic {
            lat_deg: 48.0,
            lon_deg: 9.0,
            alt_m: 500.0,
        }),
        unit_m: 1.0,
    }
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
    let mut bytes = Vec::with_capacity(side * side * 2);
    for r in 0..side {
        let lat = f64::from(corner.0 + 1) - r as f64 * step;
        for c in 0..side {
            let lon = f64::from(corner.1) + c as f64 * step;
            let h = ground_m(lat, lon).round() as i16;
            bytes.extend_from_slice(&h.to_be_bytes());
        }
    }
    std::fs::write(dir.join(tile_name(corner.0, corner.1)), bytes).expect("writing a tile");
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
