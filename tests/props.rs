//! Hostile input (docs/bad-input.md), by property: where a byte fuzzer seldom gets past the
//! syntax (a planner run, whole missions written and read back, grids and point sets of every
//! shape), proptest builds the structured input and the testkit's hostile-input checks (the
//! same code the fuzzers run) judge the outcome. Case counts stay small so that `cargo test`
//! stays fast; the fuzzers run the byte-level search for hours (docs/fuzzing.md).

use std::path::Path;

use mavplan::formats::qgc::home_item;
use mavplan::mission::{Mission, MissionItem, Vehicle};
use mavplan::plan::pmp::Terminal;
use mavplan::spec::{self, MissionSpec};
use mavplan_testkit::checks;
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------------
// The planner.

/// One hazard line of a mission file.
fn hazard() -> impl Strategy<Value = String> {
    (
        (-5.0..5.0f64, -5.0..5.0f64),
        0.05..6.0f64,
        0.2..2.0f64,
        (0.1..3.0f64, 0.1..3.0f64),
        0.0..180.0f64,
        any::<bool>(),
    )
        .prop_map(|((x, y), a, b, (c, d), rot, gaussian)| {
            let shape = if gaussian { "gaussian" } else { "rational" };
            format!(
                "[[hazard]]\ncenter = [{x}, {y}]\na = {a}\nb = {b}\nc = {c}\nd = {d}\n\
                 rotation_deg = {rot}\nshape = \"{shape}\"\n"
            )
        })
}

/// The `[limits]` of a random mission, relative to its chord (map units of 100 m).
#[derive(Debug, Clone)]
enum Limits {
    /// `path_length` from chord·(1 + lo), `width` chords wide.
    Length { lo: f64, width: f64 },
    /// `speed_mps` up to `v`, `time_s` up to what reaches the goal with `slack` to spare.
    SpeedTime { v: f64, slack: f64 },
}

impl Limits {
    fn text(&self, chord: f64) -> String {
        match *self {
            Limits::Length { lo, width } => {
                let l0 = chord * (1.0 + lo);
                format!("path_length = [{l0}, {}]\n", l0 + chord * width)
            }
            Limits::SpeedTime { v, slack } => {
                let t = chord * 100.0 / v * (1.0 + slack);
                format!(
                    "speed_mps = [{}, {v}]\ntime_s = [{}, {t}]\n",
                    0.5 * v,
                    0.5 * t
                )
            }
        }
    }
}

fn limits() -> impl Strategy<Value = Limits> {
    prop_oneof![
        (0.0..0.6f64, 0.0..0.8f64).prop_map(|(lo, width)| Limits::Length { lo, width }),
        (5.0..20.0f64, 0.0..1.5f64).prop_map(|(v, slack)| Limits::SpeedTime { v, slack }),
    ]
}

/// A small random mission: up to three hazards between a random start and goal.
fn mission() -> impl Strategy<Value = String> {
    (
        (-6.0..6.0f64, -6.0..6.0f64),
        (-6.0..6.0f64, -6.0..6.0f64),
        proptest::collection::vec(hazard(), 0..=3),
        limits(),
        (1usize..=4, 21usize..=41, any::<bool>()),
    )
        .prop_filter("start and goal apart", |(a, b, ..)| {
            (a.0 - b.0).hypot(a.1 - b.1) > 0.5
        })
        .prop_map(|(a, b, hazards, limits, (sweep, lattice, penalty))| {
            let chord = (a.0 - b.0).hypot(a.1 - b.1);
            let method = if penalty { "penalty" } else { "exact" };
            format!(
                "[frame]\norigin = {{ lat = 47.0, lon = 8.0, alt_m = 400.0 }}\nunit_m = 100.0\n\
                 [route]\nstart = [{}, {}]\ngoal = [{}, {}]\n[limits]\n{}{}\
                 [solver]\nsweep = {sweep}\nsteps = 256\nlattice = {lattice}\nmethod = \"{method}\"\n",
                a.0,
                a.1,
                b.0,
                b.1,
                limits.text(chord),
                hazards.concat()
            )
        })
}

/// The planner's promise: a plan, or an error that says why; a plan's extremal reaches the
/// goal (exact method) and every sweep row that says converged is one.
fn check_plan(spec: &MissionSpec) {
    let plan = match mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent) {
        Ok(plan) => plan,
        Err(e) => {
            assert!(!e.to_string().trim().is_empty());
            return;
        }
    };
    let exact = spec.plan.solver.terminal == Terminal::Exact;
    let best = &plan.best;
    assert!(
        best.terminal_miss.is_finite(),
        "miss {}",
        best.terminal_miss
    );
    if exact {
        assert!(
            best.terminal_miss < mavplan::plan::MAX_MISS,
            "plan misses the goal by {}",
            best.terminal_miss
        );
    }
    let risk = best.risk_integral();
    assert!(risk.is_finite() && risk >= 0.0, "risk integral {risk}");
    let [lo, hi] = spec.plan.limits.path_length;
    let chord = spec.plan.chord();
    assert!(
        best.vbar >= chord * (1.0 - 1e-9) && best.vbar <= hi * (1.0 + 1e-9),
        "V̄ {} outside [{chord}, {hi}] (range from {lo})",
        best.vbar
    );
    for row in &plan.sweep {
        if row.converged {
            assert!(
                row.terminal_miss.is_finite() && row.vbar_j_aux.is_finite(),
                "{row:?}"
            );
            if exact {
                assert!(
                    row.terminal_miss < mavplan::plan::MAX_MISS,
                    "a converged row misses: {row:?}"
                );
            }
        } else {
            assert!(
                row.error.is_some(),
                "a row not converged says nothing: {row:?}"
            );
        }
    }
    let t = plan.timing;
    for v in [t.speed_mps, t.flight_time_s, t.risk_over_time] {
        assert!(v.is_finite() && v >= 0.0, "timing {t:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn the_planner_reaches_the_goal_or_says_why(text in mission()) {
        let spec = spec::parse(&text, Path::new("prop.toml"))
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        checks::spec::check_mission(&spec);
        check_plan(&spec);
    }
}

/// A random raster risk map over the box round `spec`'s route (two map units each side):
/// `n` cells a side, rates 0–5 with about a third of the cells 0, smoothed by `smoothing` map
/// units, outside "zero" or "edge".
fn raster(
    spec: &MissionSpec,
    n: [usize; 2],
    seed: u64,
    zero: bool,
    smoothing: f64,
) -> mavplan::risk::RiskMap {
    use mavplan::risk::raster::{Cells, IndexMap};
    use mavplan::risk::{Outside, RiskMap};
    let (a, b) = (spec.plan.start, spec.plan.goal);
    let lo = [a[0].min(b[0]) - 2.0, a[1].min(b[1]) - 2.0];
    let hi = [a[0].max(b[0]) + 2.0, a[1].max(b[1]) + 2.0];
    let spacing = [
        (hi[0] - lo[0]) / (n[0] - 1) as f64,
        (hi[1] - lo[1]) / (n[1] - 1) as f64,
    ];
    let mut rng = mavplan_testkit::rng::SplitMix64::new(seed);
    let values = (0..n[0] * n[1])
        .map(|_| rng.uniform(-2.5, 5.0).max(0.0))
        .collect();
    let cells = Cells {
        ncols: n[0],
        nrows: n[1],
        values,
    };
    let outside = if zero { Outside::Zero } else { Outside::Edge };
    let index = IndexMap::aligned([lo[0], hi[1]], spacing);
    RiskMap::new("prop".into(), cells, index, outside, smoothing).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn the_planner_over_a_raster_reaches_the_goal_or_says_why(
        text in mission(),
        n in (2usize..40, 2usize..40),
        seed in any::<u64>(),
        zero in any::<bool>(),
        smoothing in prop_oneof![Just(0.0), 0.05f64..1.0],
    ) {
        let mut spec = spec::parse(&text, Path::new("prop.toml"))
            .unwrap_or_else(|e| panic!("{e}\n{text}"));
        spec.plan.field.maps.push(raster(&spec, [n.0, n.1], seed, zero, smoothing));
        check_plan(&spec);
    }
}

/// The extremes a hostile file picks for a number.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => prop::sample::select(vec![
            0.0, -0.0, 1e-300, -1e-300, 5e-324, 1e-100, 1e-9, 1e9, 1e100, 1e150, 1e200, 1e300,
            -1e300, 8e307, 1.7e308, -1.7e308, 89.0, 90.0, 180.0,
        ]),
        1 => (-308i32..=308, any::<bool>())
            .prop_map(|(e, neg)| if neg { -10f64.powi(e) } else { 10f64.powi(e) }),
    ]
}

/// The numeric keys of [`wild_mission`] and their ordinary values (the paper's example).
const KEYS: [(&str, f64); 24] = [
    ("lat", 47.0),
    ("lon", 8.0),
    ("alt", 400.0),
    ("unit", 100.0),
    ("sx", -3.0),
    ("sy", -4.0),
    ("gx", 3.0),
    ("gy", 3.0),
    ("v0", 8.0),
    ("v1", 14.0),
    ("t0", 60.0),
    ("t1", 200.0),
    ("h0x", -1.3),
    ("h0y", -1.3),
    ("h0a", 4.0),
    ("h0b", 1.0),
    ("h0c", 1.0),
    ("h0d", 1.0),
    ("h0r", 0.0),
    ("h1x", 0.6),
    ("h1y", 0.1),
    ("h1a", 1.0),
    ("h1b", 0.5),
    ("clear", 60.0),
];

/// The paper's mission with one to three numbers replaced by extremes.
fn wild_mission() -> impl Strategy<Value = String> {
    (
        proptest::collection::vec((0..KEYS.len(), wild()), 1..=3),
        any::<bool>(),
    )
        .prop_map(|(overrides, gaussian)| {
            let mut v: Vec<f64> = KEYS.iter().map(|k| k.1).collect();
            for (k, x) in overrides {
                v[k] = x;
            }
            let shape = if gaussian { "gaussian" } else { "rational" };
            format!(
                "[frame]\norigin = {{ lat = {:e}, lon = {:e}, alt_m = {:e} }}\nunit_m = {:e}\n\
                 [route]\nstart = [{:e}, {:e}]\ngoal = [{:e}, {:e}]\n\
                 [limits]\nspeed_mps = [{:e}, {:e}]\ntime_s = [{:e}, {:e}]\n\
                 [[hazard]]\ncenter = [{:e}, {:e}]\na = {:e}\nb = {:e}\nc = {:e}\nd = {:e}\n\
                 rotation_deg = {:e}\n\
                 [[hazard]]\ncenter = [{:e}, {:e}]\na = {:e}\nb = {:e}\nshape = \"{shape}\"\n\
                 [altitude]\nclearance_m = {:e}\n\
                 [solver]\nsweep = 3\nsteps = 128\nlattice = 21\n",
                v[0],
                v[1],
                v[2],
                v[3],
                v[4],
                v[5],
                v[6],
                v[7],
                v[8],
                v[9],
                v[10],
                v[11],
                v[12],
                v[13],
                v[14],
                v[15],
                v[16],
                v[17],
                v[18],
                v[19],
                v[20],
                v[21],
                v[22],
                v[23],
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn wild_numbers_give_a_checked_mission_or_an_error(text in wild_mission()) {
        checks::spec::check(text.as_bytes());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    #[test]
    fn wild_missions_plan_or_say_why(text in wild_mission()) {
        if let Ok(spec) = spec::parse(&text, Path::new("prop.toml")) {
            check_plan(&spec);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Mission files written and read back.

/// Any `f32`, the special ones often.
fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        2 => any::<u32>().prop_map(f32::from_bits),
        1 => prop::sample::select(vec![
            0.0, -0.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MAX, f32::MIN,
            f32::MIN_POSITIVE, 1e-45, 0.1, 14.0, 488.0,
        ]),
    ]
}

/// A mission item as the readers produce it (not current; position within range).
fn item() -> impl Strategy<Value = MissionItem> {
    (
        any::<u16>(),
        0u8..=21,
        any::<bool>(),
        [any_f32(), any_f32(), any_f32(), any_f32()],
        -900_000_000i32..=900_000_000,
        -1_800_000_000i32..=1_800_000_000,
        any_f32(),
    )
        .prop_map(
            |(command, frame, autocontinue, params, lat_e7, lon_e7, alt_m)| MissionItem {
                command,
                frame,
                current: false,
                autocontinue,
                params,
                lat_e7,
                lon_e7,
                alt_m,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn waypoints_files_read_back_as_written(
        mut items in proptest::collection::vec(item(), 0..12),
        current in any::<prop::sample::Index>(),
    ) {
        if !items.is_empty() {
            let i = current.index(items.len());
            items[i].current = true;
        }
        checks::wpl::check_round_trip(&items);
    }

    #[test]
    fn plan_files_read_back_as_written(
        items in proptest::collection::vec(item(), 0..12),
        home in (-900_000_000i32..=900_000_000, -1_800_000_000i32..=1_800_000_000, -500.0..9000.0f32),
        plane in any::<bool>(),
    ) {
        let mut all = vec![home_item(home.0, home.1, home.2)];
        all.extend(items);
        let vehicle = if plane { Vehicle::Plane } else { Vehicle::Copter };
        checks::plan::check_round_trip(&Mission::new(vehicle, all));
    }
}

// ---------------------------------------------------------------------------------------------
// Terrain of every shape.

/// ESRI ASCII grid text: a random lattice anywhere on the globe and random heights and voids.
fn asc_text() -> impl Strategy<Value = String> {
    (
        (2usize..9, 2usize..9),
        (-180.0..180.0f64, -90.0..89.0f64),
        prop::sample::select(vec![1e-7, 1e-4, 0.01, 0.25, 1.0]),
        any::<bool>(),
    )
        .prop_flat_map(|((ncols, nrows), (x, y), cell, centre)| {
            let reg = if centre { "center" } else { "corner" };
            let header = format!(
                "ncols {ncols}\nnrows {nrows}\nxll{reg} {x}\nyll{reg} {y}\ncellsize {cell}\n\
                 NODATA_value -9999\n"
            );
            proptest::collection::vec(
                prop_oneof![4 => -500.0..9000.0f32, 1 => Just(-9999.0f32), 1 => Just(f32::NAN)],
                ncols * nrows,
            )
            .prop_map(move |v| {
                let body: Vec<String> = v.iter().map(|h| h.to_string()).collect();
                format!("{header}{}\n", body.join(" "))
            })
        })
}

/// A point set: a few points, often nearly on one line or repeated.
fn point_set() -> impl Strategy<Value = Vec<[f64; 3]>> {
    proptest::collection::vec(
        (
            prop_oneof![3 => -1e4..1e4f64, 1 => -1e-6..1e-6f64],
            prop_oneof![3 => -1e4..1e4f64, 1 => -1e-6..1e-6f64],
            -500.0..9000.0f64,
        ),
        0..24,
    )
    .prop_map(|v| {
        let mut pts: Vec<[f64; 3]> = v.into_iter().map(|(x, y, h)| [x, y, h]).collect();
        // A few points on the line through the first two, and a repeat of the first.
        if pts.len() >= 2 {
            let (a, b) = (pts[0], pts[1]);
            for t in [0.25, 0.5, 3.0] {
                pts.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2]]);
            }
            pts.push(a);
        }
        pts
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn grids_answer_within_their_samples(text in asc_text()) {
        checks::grid::check_asc(text.as_bytes());
    }

    #[test]
    fn triangulations_answer_within_their_heights(points in point_set()) {
        let key: Vec<u8> = points.iter().flat_map(|p| p[0].to_le_bytes()).collect();
        checks::tin::check_points(&points, &key);
    }
}
