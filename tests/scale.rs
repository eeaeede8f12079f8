//! Correctness at scale, not timing (that is `benches/scale.rs`; both in docs/benchmarks.md): a
//! 5,000-item mission through `.waypoints`, `.plan` and an upload to the mock vehicle; 1,000
//! hazards through the planner; a route across four SRTM tiles and their seams.

use std::ffi::OsStr;
use std::time::Duration;

use mavplan::formats::{qgc, wpl};
use mavplan::link::{self, LinkOptions};
use mavplan::mission::{cmd, frame};
use mavplan::plan::MAX_MISS;
use mavplan::terrain::{self, TerrainError, TerrainSpec};
use mavplan_testkit::mock::{Mock, Transport};
use mavplan_testkit::rng::SplitMix64;
use mavplan_testkit::scale;
use mavplan_testkit::{assert_same_items, python_output};

const ITEMS: usize = 5000;

// -- a 5,000-item mission -------------------------------------------------------------------

#[test]
fn a_5000_item_mission_round_trips_through_waypoints_and_plan() {
    let m = scale::long_mission(ITEMS);

    let text = wpl::to_string(&m.items);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), ITEMS + 1, "header + one line per item");
    // Read the columns ourselves: seq, command and the 8-decimal positions of every line.
    for (seq, (line, it)) in lines[1..].iter().zip(&m.items).enumerate() {
        let f: Vec<&str> = line.split('\t').collect();
        assert_eq!(f.len(), 12, "line {}", seq + 2);
        assert_eq!(f[0].parse::<usize>().unwrap(), seq);
        assert_eq!(
            f[3].parse::<u16>().unwrap(),
            it.command,
            "item {seq} command"
        );
        let lat: f64 = f[8].parse().unwrap();
        assert_eq!((lat * 1e7).round() as i32, it.lat_e7, "item {seq} latitude");
        assert!(f[8].split('.').nth(1).is_some_and(|d| d.len() >= 8));
    }
    let back = wpl::parse(&text).unwrap();
    assert_same_items(&back, &m.items, ".waypoints");
    assert_eq!(
        wpl::to_string(&back),
        text,
        "write → read → write is identical"
    );

    let plan = qgc::to_string(&m).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&plan).unwrap();
    let items = doc["mission"]["items"].as_array().unwrap();
    assert_eq!(items.len(), ITEMS - 1, "home is not an item of a .plan");
    assert_eq!(items[ITEMS - 2]["doJumpId"], ITEMS - 1);
    let back = qgc::parse(&plan).unwrap();
    assert_eq!(back.vehicle, m.vehicle);
    assert_same_items(&back.items, &m.items, ".plan");
    assert_eq!(qgc::to_string(&back).unwrap(), plan);

    // pymavlink's own reader takes the whole file, item for item.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.waypoints");
    wpl::write(&path, &m.items).unwrap();
    let script = "import sys\nfrom pymavlink import mavwp\nw = mavwp.MAVWPLoader()\n\
                  n = w.load(sys.argv[1])\nlast = w.wp(n - 2)\n\
                  print(n, last.command, '%.8f' % last.x, '%.8f' % last.y)\n";
    let out = python_output([OsStr::new("-c"), OsStr::new(script), path.as_os_str()]);
    let last = &m.items[ITEMS - 2];
    assert_eq!(
        out.trim(),
        format!(
            "{ITEMS} {} {:.8} {:.8}",
            last.command,
            last.lat_deg(),
            last.lon_deg()
        )
    );
}

/// The 5,000 items go to the mock without `--store`: with a store it rewrites its whole JSON
/// file after every item, O(n²) work that would take minutes at 5,000. The mock
/// keeps the mission in memory either way, so the read-back over MAVLink checks what it holds;
/// the test compares that read-back itself, independently of `link::verify`.
#[test]
fn a_5000_item_upload_to_the_mock_verifies() {
    let m = scale::long_mission(ITEMS);
    let vehicle = Mock::start_unstored(Transport::UdpOut, &[]);
    let o = LinkOptions {
        // A fixed timer, so that "each item once" holds on a loaded machine too.
        timeout: Duration::from_millis(300),
        min_timeout: Duration::from_millis(300),
        retries: 5,
        connect_timeout: Duration::from_secs(3),
        ..LinkOptions::default()
    };
    let report =
        link::blocking::upload_and_verify(&vehicle.url, &m, &o, &mavplan::progress::Silent)
            .unwrap_or_else(|e| panic!("5000-item upload: {e}"));
    assert!(report.verified && report.confirmed, "{report:?}");
    assert_eq!(report.items, ITEMS);
    assert_eq!(
        report.stats.item_sends as usize, ITEMS,
        "a clean link sends each item once"
    );

    let got = link::blocking::download(&vehicle.url, &o, &mavplan::progress::Silent).unwrap();
    assert_eq!(got.items.len(), ITEMS);
    for (k, (g, it)) in got.items.iter().zip(&m.items).enumerate().skip(1) {
        assert_eq!(g.command, it.command, "item {k} command");
        let positionless = matches!(it.command, cmd::NAV_RETURN_TO_LAUNCH | cmd::DO_CHANGE_SPEED);
        if !positionless {
            assert_eq!(
                frame::canonical(g.frame),
                frame::canonical(it.frame),
                "item {k} frame"
            );
            assert_eq!(
                (g.lat_e7, g.lon_e7),
                (it.lat_e7, it.lon_e7),
                "item {k} position"
            );
            assert!(
                (g.alt_m - it.alt_m).abs() < 0.0101,
                "item {k} altitude {} vs {}",
                g.alt_m,
                it.alt_m
            );
        }
        for p in 0..4 {
            let (a, b) = (g.params[p], it.params[p]);
            let b = if b.is_nan() { 0.0 } else { b };
            let a = if a.is_nan() { 0.0 } else { a };
            assert_eq!(a, b, "item {k} param{}", p + 1);
        }
    }
}

// -- 1,000 hazards --------------------------------------------------------------------------

#[test]
fn a_thousand_hazards_plan_to_a_converged_best() {
    let spec = scale::hazard_mission(1000, 6, 4);
    assert_eq!(spec.plan.field.sources.len(), 1000);
    let field = spec.plan.field.clone();
    let plan =
        mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).expect("1000 hazards plan");
    let converged = plan.sweep.iter().filter(|r| r.converged).count();
    eprintln!(
        "1000 hazards, sweep 4: {converged}/4 V̄ converged, best V̄ {} ∫f dℓ {}",
        plan.best.vbar,
        plan.best.risk_integral()
    );
    for r in plan.sweep.iter().filter(|r| r.converged) {
        assert!(
            r.terminal_miss < MAX_MISS,
            "V̄ {}: miss {}",
            r.vbar,
            r.terminal_miss
        );
    }
    let best = &plan.best;
    assert!(best.terminal_miss < MAX_MISS, "miss {}", best.terminal_miss);

    // Independent checks on the path itself: it is V̄ long, and its ∫ f dℓ (adaptive Simpson
    // along the polyline) is the planner's V̄·J_aux.
    let pts = best.points();
    let length: f64 = pts
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    assert!(
        (length - best.vbar).abs() < 1e-4 * best.vbar,
        "{length} vs {}",
        best.vbar
    );
    let risk = field.path_integral(&pts);
    assert!(
        (risk - best.risk_integral()).abs() < 1e-4 * risk,
        "∫f dℓ {risk} vs {}",
        best.risk_integral()
    );
    // The straight line A→B is admissible (V̄ = |B − A| is the range's lower end), so the
    // optimum can be no riskier than it.
    let straight = field.segment_integral(spec.plan.start, spec.plan.goal);
    assert!(
        best.risk_integral() <= straight * (1.0 + 1e-9),
        "best {} vs straight line {straight}",
        best.risk_integral()
    );
}

// -- four SRTM tiles ------------------------------------------------------------------------

/// Rounding each sample to whole metres (±0.5 m) plus bilinear interpolation of waves this
/// long on a 3″ lattice (≤ 0.05 m).
const TOLERANCE_M: f64 = 0.6;

#[test]
fn four_tiles_as_a_folder_answer_the_known_ground_across_the_seams() {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("dem");
    std::fs::create_dir(&dem).unwrap();
    scale::write_tiles(&dem, 1201);
    let frame = scale::corner_frame();
    let spec = TerrainSpec {
        file: Some("dem/".into()),
        ..TerrainSpec::default()
    };
    let t = terrain::load(&spec, &frame, 500.0, dir.path()).unwrap();
    assert!(t.describe().contains("4 DEM tiles"), "{}", t.describe());
    let at = |lat: f64, lon: f64| {
        let p = frame.from_latlon(lat, lon);
        t.height_m(p[0], p[1])
            .unwrap_or_else(|e| panic!("({lat}, {lon}): {e}"))
    };

    // On the samples themselves the tile's integer comes back (no interpolation error).
    let mut rng = SplitMix64::new(11);
    for (lat0, lon0) in scale::TILES {
        for _ in 0..200 {
            let (r, c) = (
                (rng.uniform(0.0, 1201.0) as usize).min(1200),
                (rng.uniform(0.0, 1201.0) as usize).min(1200),
            );
            let lat = f64::from(lat0 + 1) - r as f64 / 1200.0;
            let lon = f64::from(lon0) + c as f64 / 1200.0;
            let want = scale::ground_m(lat, lon).round();
            let got = at(lat, lon);
            assert!(
                (got - want).abs() < 1e-3,
                "sample row {r} col {c} of N{lat0}E{lon0:03}: {got} vs {want}"
            );
        }
        // Anywhere in the tile: the known function, within rounding.
        for _ in 0..500 {
            let lat = f64::from(lat0) + rng.uniform(0.0, 1.0);
            let lon = f64::from(lon0) + rng.uniform(0.0, 1.0);
            let (got, want) = (at(lat, lon), scale::ground_m(lat, lon));
            assert!(
                (got - want).abs() < TOLERANCE_M,
                "({lat}, {lon}): {got} vs {want}"
            );
        }
    }

    // The seams: on them, just either side, and the common corner.
    for k in 0..=400 {
        let s = k as f64 / 400.0;
        for eps in [0.0, 1e-7, -1e-7, 1e-4, -1e-4] {
            for (lat, lon) in [
                (48.0 + eps, 8.0 + 2.0 * s), // the east–west seam
                (47.0 + 2.0 * s, 9.0 + eps), // the north–south seam
            ] {
                let (got, want) = (at(lat, lon), scale::ground_m(lat, lon));
                assert!(
                    (got - want).abs() < TOLERANCE_M,
                    "seam ({lat}, {lon}): {got} vs {want}"
                );
            }
        }
    }
    let corner = at(48.0, 9.0);
    assert!((corner - scale::ground_m(48.0, 9.0).round()).abs() < 1e-3);

    // A route through all four tiles (SW → SE → NE → NW), every 250 m.
    let corners: Vec<[f64; 2]> = scale::TOUR
        .iter()
        .map(|&(lat, lon)| frame.from_latlon(lat, lon))
        .collect();
    let route = scale::along(&corners, 250.0);
    let mut visited = [false; 4];
    for p in &route {
        let (lat, lon) = frame.to_latlon(*p);
        let got = t.height_m(p[0], p[1]).unwrap();
        let want = scale::ground_m(lat, lon);
        assert!(
            (got - want).abs() < TOLERANCE_M,
            "route ({lat}, {lon}): {got} vs {want}"
        );
        visited[usize::from(lat >= 48.0) * 2 + usize::from(lon >= 9.0)] = true;
    }
    assert_eq!(visited, [true; 4], "the route crosses all four tiles");

    // Just outside the four tiles: refused, naming what is covered.
    let p = frame.from_latlon(46.99, 8.5);
    match t.height_m(p[0], p[1]) {
        Err(TerrainError::NotCovered { what, .. }) => {
            assert!(what.contains("N47E008"), "{what}")
        }
        other => panic!("expected NotCovered, got {other:?}"),
    }
}
