//! Hostile input (docs/bad-input.md): every input the fuzzers ever crashed on, and every seed
//! they start from, replayed through the very checks the fuzz targets run (the testkit's
//! `checks`; docs/fuzzing.md), so that CI guards what the long fuzzing runs established.
//!
//! Seeds live in `fuzz/seeds/<target>/`, crash inputs in `tests/data/fuzz/<target>/` (one file
//! per input, named after the bug); a file dropped into either is replayed without any change
//! here. The bugs are also pinned below by name with their input inline.

mod seeds;

use std::path::{Path, PathBuf};

use mavplan_testkit::dem::{geotiff, GEOGRAPHIC};
use mavplan_testkit::{checks, repo, zurich};

/// The files of `dir`, sorted, or none when it does not exist.
fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

/// Run `check` on every seed and crash input of `target`; fail naming each file that fails.
fn replay(target: &str) {
    let check = checks::TARGETS
        .iter()
        .find(|(name, _)| *name == target)
        .map(|(_, check)| *check)
        .unwrap();
    let seeds = files(&repo().join("fuzz/seeds").join(target));
    assert!(!seeds.is_empty(), "no seeds for {target}");
    let crashes = files(&repo().join("tests/data/fuzz").join(target));
    let mut failed = Vec::new();
    for file in seeds.iter().chain(&crashes) {
        let data = std::fs::read(file).unwrap();
        if let Err(e) = std::panic::catch_unwind(|| check(&data)) {
            let why = e
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            failed.push(format!("{}: {why}", file.display()));
        }
    }
    assert!(failed.is_empty(), "failing inputs:\n{}", failed.join("\n"));
}

#[test]
fn spec_inputs_replay() {
    replay("spec");
}

#[test]
fn wpl_inputs_replay() {
    replay("wpl");
}

#[test]
fn plan_inputs_replay() {
    replay("plan");
}

#[test]
fn srtm_inputs_replay() {
    replay("srtm");
}

#[test]
fn asc_inputs_replay() {
    replay("asc");
}

#[test]
fn geotiff_inputs_replay() {
    replay("geotiff");
}

#[test]
fn tin_inputs_replay() {
    replay("tin");
}

#[test]
fn watch_inputs_replay() {
    replay("watch");
}

#[test]
fn terrain_inputs_replay() {
    replay("terrain");
}

/// The terrain seeds serve what they were made to serve, so the fuzzer starts from real
/// requests, refusals and hostile corners.
#[test]
fn terrain_seeds_serve_as_made() {
    let seed = |name: &str| std::fs::read(repo().join("fuzz/seeds/terrain").join(name)).unwrap();
    let full = checks::terrain::run(&seed("zurich-block"));
    // 56 asked, 6 touch the model's hole; then 8 asked again.
    assert_eq!(
        (full.blocks_sent, full.blocks_refused),
        (50 + 8, 6),
        "{full:?}"
    );
    assert_eq!(full.report.map(|r| r.loaded), Some(56));
    let hole = checks::terrain::run(&seed("hole-and-spacings"));
    assert!(hole.blocks_sent > 0 && hole.blocks_refused > 0, "{hole:?}");
    let hostile = checks::terrain::run(&seed("hostile"));
    assert_eq!(hostile.blocks_sent, 0, "{hostile:?}");
    assert!(
        hostile.invalid_requests >= 3 && hostile.checks == 2,
        "{hostile:?}"
    );
}

/// The watch seeds end as their flights do, so the fuzzer starts from real flights.
#[test]
fn watch_seeds_end_as_their_flights_do() {
    let seed = |name: &str| std::fs::read(repo().join("fuzz/seeds/watch").join(name)).unwrap();
    for ok in ["arm-fly-land", "operator-until-item", "link-lost"] {
        assert_eq!(checks::watch::run(&seed(ok)), Ok(()), "{ok}");
    }
    let refused = checks::watch::run(&seed("arm-refused")).unwrap_err();
    assert!(refused.contains("Need Position Estimate"), "{refused}");
    let lost = checks::watch::run(&seed("arm-command-lost")).unwrap_err();
    assert!(lost.contains("timed out"), "{lost}");
}

#[test]
fn link_inputs_replay() {
    replay("link");
}

/// The link seeds drive the machines where they are meant to go, so the fuzzer starts from
/// real transfers and not only from refusals.
#[test]
fn link_seeds_end_as_the_protocol_says() {
    let seed = |name: &str| std::fs::read(repo().join("fuzz/seeds/link").join(name)).unwrap();
    for ok in [
        "upload-clean",
        "upload-legacy-dup-invalid",
        "download-clean",
        "clear",
        "download-windowed",
        "upload-fast-recovery",
    ] {
        assert_eq!(checks::link::run(&seed(ok)), Ok(()), "{ok}");
    }
    // Those two end well only through the new paths: without its window the download drops the
    // items that come ahead and times out; without the MISSION_ACK(INVALID_SEQUENCE) (event 4,
    // result 13) item 1 never goes.
    let mut one_at_a_time = seed("download-windowed");
    one_at_a_time[0] &= 0x7f;
    let e = checks::link::run(&one_at_a_time).unwrap_err();
    assert!(e.contains("timed out"), "{e}");
    let mut no_recovery = seed("upload-fast-recovery");
    let invalid = [4, 13, 0, 0, 0, 0, 0];
    let at = no_recovery.windows(7).position(|w| w == invalid).unwrap();
    no_recovery.drain(at..at + 7);
    let e = checks::link::run(&no_recovery).unwrap_err();
    assert!(e.contains("ACCEPTED after only 2 of 3"), "{e}");
    for (bad, says) in [
        ("upload-silent", "timed out"),
        ("upload-early-accept", "ACCEPTED after only"),
        ("download-hostile-count", "65535"),
        ("download-bad-seq", "item"),
        ("clear-silent", "timed out"),
    ] {
        let e = checks::link::run(&seed(bad)).unwrap_err();
        assert!(e.contains(says), "{bad}: {e}");
    }
}

#[test]
fn every_target_has_a_fuzzer_and_seeds() {
    let cargo = std::fs::read_to_string(repo().join("fuzz/Cargo.toml")).unwrap();
    for (name, _) in checks::TARGETS {
        assert!(
            cargo.contains(&format!("name = \"{name}\"")),
            "fuzz/Cargo.toml lacks the target {name}"
        );
        assert!(repo()
            .join(format!("fuzz/fuzz_targets/{name}.rs"))
            .is_file());
        assert!(!files(&repo().join("fuzz/seeds").join(name)).is_empty());
    }
}

// ---------------------------------------------------------------------------------------------
// The bugs found, by name, with their inputs.

/// Found by `triangulations_answer_within_their_heights` (tests/props.rs): points that are
/// collinear up to rounding make spade (exact predicates) build sliver triangles whose
/// barycentric determinant rounds to 0, and the TIN answered NaN inside them. Fixed in
/// `src/terrain/tin.rs`: a sliver is interpolated along the line it almost is.
#[test]
fn tin_sliver_of_nearly_collinear_points_has_finite_heights() {
    let points = [
        [0.0, 0.0, 0.0],
        [9900.569904149028, -6711.232305096169, 0.0],
        [2475.142476037257, -1677.8080762740422, 0.0],
        [4950.284952074514, -3355.6161525480843, 0.0],
        [29701.709712447082, -20133.696915288507, 0.0],
        [0.0, 0.0, 0.0],
    ];
    checks::tin::check_points(&points, b"sliver");
    let frame = zurich(1.0);
    let tin =
        mavplan::terrain::tin::Tin::new("sliver".into(), &frame, &points, |i| format!("point {i}"))
            .unwrap();
    use mavplan::terrain::Terrain;
    // The centroid of points 2..=4, where the answer was NaN; every point is at 0 m.
    let (e, n) = (11550.664888173866, -7829.771022612197);
    match tin.height_m(e, n) {
        Ok(h) => assert_eq!(h, 0.0),
        Err(err) => assert!(
            matches!(err, mavplan::terrain::TerrainError::NotCovered { .. }),
            "{err}"
        ),
    }
    // With heights rising along the line, a point halfway between two of them gets the mean
    // (inside the slivers: the same six points, so the same triangles).
    let rising: Vec<[f64; 3]> = points.iter().map(|p| [p[0], p[1], p[0] / 100.0]).collect();
    let tin =
        mavplan::terrain::tin::Tin::new("rising".into(), &frame, &rising, |i| format!("point {i}"))
            .unwrap();
    let mid = [
        0.5 * (rising[1][0] + rising[3][0]),
        0.5 * (rising[1][1] + rising[3][1]),
    ];
    let h = tin
        .height_m(mid[0], mid[1])
        .expect("the midpoint lies in the slivers");
    let want = 0.5 * (rising[1][2] + rising[3][2]);
    assert!((h - want).abs() < 1e-6 * want.abs(), "{h} vs {want}");
}

/// A mission with `[limits]` and one hazard `a`, `b` between (0, 0) and (1, 0).
fn hazard_mission(limits: &str, a: &str, b: &str) -> String {
    format!(
        "[frame]\norigin = {{ lat = 47.0, lon = 8.0, alt_m = 400.0 }}\n\
         [route]\nstart = [0.0, 0.0]\ngoal = [1.0, 0.0]\n[limits]\n{limits}\n\
         [solver]\nsweep = 3\n[[hazard]]\ncenter = [0.5, 0.0]\na = {a}\nb = {b}\n"
    )
}

fn spec_error(text: &str) -> mavplan::spec::SpecError {
    match mavplan::spec::parse(text, Path::new("fuzz.toml")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

/// Found by the spec check (finite numbers): speed_mps · time_s overflowed to an infinite
/// path length, and the mission was accepted. Fixed in `src/spec/check.rs`.
#[test]
fn spec_speed_times_time_that_overflows_is_refused() {
    let text = hazard_mission("speed_mps = [1.0, 1e200]\ntime_s = [1.0, 1e200]", "1", "1");
    checks::spec::check(text.as_bytes());
    let e = spec_error(&text);
    assert_eq!(e.key, "limits");
    assert!(e.message.contains("overflows"), "{e}");
}

/// Found by the spec check (finite field): a = 1e300 over b = 1e-300 made the field infinite
/// at the hazard's centre (and a = 1e100 over b = 1e-100 its curvature ~a/b³); the mission was
/// accepted, and the planner spent 37 s to return a plan whose risk was NaN. Fixed in
/// `src/spec/check.rs`: such a hazard is refused, naming it.
#[test]
fn spec_hazard_that_overflows_at_its_centre_is_refused() {
    for (a, b) in [("1e300", "1e-300"), ("1e100", "1e-100"), ("1", "1e-110")] {
        let text = hazard_mission("path_length = [1.0, 2.0]", a, b);
        checks::spec::check(text.as_bytes());
        let e = spec_error(&text);
        assert_eq!(e.key, "hazard[0]", "{e}");
        assert!(e.message.contains("overflow"), "{e}");
    }
    // Two hazards that are fine alone but not together.
    let mut text = hazard_mission("path_length = [1.0, 2.0]", "1e308", "1");
    text.push_str("shape = \"gaussian\"\n");
    text.push_str("[[hazard]]\ncenter = [2.0, 0.0]\na = 1e308\nshape = \"gaussian\"\n");
    checks::spec::check(text.as_bytes());
    assert_eq!(spec_error(&text).key, "hazard");
    // A hazard of a = 0 over a tiny b is no hazard, not an overflow.
    let text = hazard_mission("path_length = [1.0, 2.0]", "0", "1e-300");
    checks::spec::check(text.as_bytes());
    assert!(mavplan::spec::parse(&text, Path::new("fuzz.toml")).is_ok());
}

/// Found while checking the planner on the largest fields the spec accepts: with f near
/// 1e308, adaptive Simpson's `4 f(m)` overflowed, its error estimate became NaN, never passed
/// the tolerance, and it recursed to depth 40 on both halves (2⁴⁰ steps: the planner hung for
/// many minutes). Fixed in `src/risk.rs` (stop refining where the estimate is not finite) and
/// `src/plan/mod.rs` (an extremal whose risk is not finite is not a solution).
#[test]
fn planner_on_a_field_near_overflow_ends_with_a_clear_error() {
    let field = mavplan::risk::Field::new(vec![mavplan::risk::Source::new(
        [0.5, 0.0],
        8e307,
        1.0,
        1.0,
        1.0,
        0.0,
        mavplan::risk::Shape::Rational,
    )]);
    // Returns (it used to hang) and says the integral overflowed.
    assert_eq!(
        field.segment_integral([0.0, 0.0], [1.0, 0.0]),
        f64::INFINITY
    );
    for a in ["8e307", "3e307"] {
        let text = hazard_mission("path_length = [1.0, 3.0]", a, "1.0");
        let spec = mavplan::spec::parse(&text, Path::new("fuzz.toml")).unwrap();
        match mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent) {
            Ok(p) => panic!("a plan with risk {}", p.best.risk_integral()),
            Err(e) => assert!(e.to_string().contains("not a finite number"), "{e}"),
        }
    }
    // Just below, the plan is the straight line with the exact risk 2a·atan(1/2).
    let text = hazard_mission("path_length = [1.0, 3.0]", "1e307", "1.0");
    let spec = mavplan::spec::parse(&text, Path::new("fuzz.toml")).unwrap();
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    let exact = 2e307 * 0.5f64.atan();
    assert!((plan.best.risk_integral() / exact - 1.0).abs() < 1e-9);
    assert_eq!(plan.best.terminal_miss, 0.0);
}

/// Found by `wild_numbers_give_a_checked_mission_or_an_error` (tests/props.rs): far from a
/// narrow hazard (d = 8e307) or from one placed at 1.7e308, g'(q) underflows to 0 while ∇q
/// overflows, and the field's gradient was 0 · ∞ = NaN at the start. Fixed in `src/risk.rs`:
/// those products are 0. The inputs are also under `tests/data/fuzz/spec/`.
#[test]
fn hazard_gradient_far_from_a_narrow_source_is_zero_not_nan() {
    use mavplan::risk::{Shape, Source};
    for shape in [Shape::Rational, Shape::Gaussian] {
        let narrow = Source::new([-1.3, -1.3], 1.0, 1.0, 1.0, 8e307, 0.0, shape);
        let far = Source::new([1.7e308, 0.1], 1.0, 0.5, 1.0, 1.0, 0.0, shape);
        for (s, p) in [(&narrow, [0.6, 0.1]), (&far, [-3.0, -4.0])] {
            let j = s.jet(p);
            for v in [j.f, j.grad[0], j.grad[1], j.hess[0], j.hess[1], j.hess[2]] {
                assert!(v.abs() < 1e-300, "{shape:?} at {p:?}: {j:?}");
            }
        }
        // Near the source nothing changes: the analytic value at the centre.
        let j = narrow.jet([-1.3, -1.3]);
        assert_eq!(j.f, 1.0);
        assert_eq!(j.grad, [0.0, 0.0]);
    }
}

/// A mission near the paper's with `start`, `speed_mps` and one hazard's `a` given.
fn paper_like(start: &str, speed: &str, a: &str) -> String {
    format!(
        "[frame]\norigin = {{ lat = 47.0, lon = 8.0, alt_m = 400.0 }}\nunit_m = 100.0\n\
         [route]\nstart = {start}\ngoal = [3.0, 3.0]\n\
         [limits]\nspeed_mps = {speed}\ntime_s = [60.0, 200.0]\n\
         [[hazard]]\ncenter = [-1.3, -1.3]\na = {a}\nb = 1.0\n\
         [[hazard]]\ncenter = [0.6, 0.1]\na = 1.0\nb = 0.5\n\
         [solver]\nsweep = 3\nsteps = 128\nlattice = 21\n"
    )
}

/// Found by `wild_missions_plan_or_say_why` (tests/props.rs): a start 1e100 map units away
/// cancelled to 0 in the straight line's arithmetic, and the planner returned, as converged,
/// a path that missed the goal by 3 map units; a hazard of a = 8e307 gave a plan whose
/// flight risk T·J_aux was infinite. Fixed in `src/plan/mod.rs`: such extremals are not
/// solutions, and the error says why.
#[test]
fn planner_never_returns_a_plan_that_misses_or_overflows() {
    for (text, why) in [
        (
            paper_like("[1e100, -4.0]", "[8.0, 1.0000000000000002e100]", "4.0"),
            "misses the goal",
        ),
        (
            paper_like("[0.0, -4.0]", "[8.0, 14.0]", "8e307"),
            "not a finite number",
        ),
    ] {
        let spec = mavplan::spec::parse(&text, Path::new("fuzz.toml")).unwrap();
        match mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent) {
            Ok(p) => panic!(
                "a plan: miss {}, risk {}\n{text}",
                p.best.terminal_miss, p.timing.risk_over_time
            ),
            Err(e) => assert!(e.to_string().contains(why), "{e}"),
        }
    }
}

/// Found by the plan check (what reads can be written): a finite JSON number beyond the range
/// of an `f32` (a parameter or altitude of 1e39, a home at -1e300 m) was read as an infinity,
/// which mavplan would upload and which no .plan can hold. Fixed in
/// `src/formats/qgc/read.rs`: such a number is refused with its JSON path. The inputs are
/// also under `tests/data/fuzz/plan/`.
#[test]
fn plan_numbers_beyond_f32_are_refused() {
    for (name, path) in [
        ("param-beyond-f32.plan", "mission.items[0].params[6]"),
        ("home-beyond-f32.plan", "mission.plannedHomePosition[2]"),
    ] {
        let text = std::fs::read_to_string(repo().join("tests/data/fuzz/plan").join(name)).unwrap();
        checks::plan::check(text.as_bytes());
        let e = mavplan::formats::qgc::parse(&text).unwrap_err();
        assert_eq!(e.json_path, path, "{e}");
        assert!(e.message.contains("32-bit float"), "{e}");
    }
    // The largest f32 itself is fine (and 3.4028235e38 rounds to it).
    let text = std::fs::read_to_string(repo().join("tests/data/fuzz/plan/param-beyond-f32.plan"))
        .unwrap()
        .replace("1e39", "3.4028235e38");
    let m = mavplan::formats::qgc::parse(&text).unwrap();
    assert_eq!(m.items[1].alt_m, f32::MAX);
}

/// Found by the `asc` fuzzer (libFuzzer, 66 s): a header promising ncols 1844674407370955161
/// × 3 values made the reader reserve them all before reading one, and `Vec::with_capacity`
/// panicked ("capacity overflow"); a smaller huge header aborted on allocation. Fixed in
/// `src/terrain/asc.rs`: reserve no more than the text can hold. The crash input is
/// `tests/data/fuzz/asc/header-promises-capacity-overflow.asc`.
#[test]
fn asc_header_promising_too_many_cells_is_an_error() {
    for (ncols, nrows) in [("1844674407370955161", "3"), ("100000", "100000")] {
        let text = format!(
            "ncols {ncols}\nnrows {nrows}\nxllcorner 8\nyllcorner 47\ncellsize 0.001\n1 2 3\n"
        );
        checks::grid::check_asc(text.as_bytes());
        let e = mavplan::terrain::asc::parse_asc(&text, "t".into()).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
    }
}

/// Found by the `geotiff` fuzzer (libFuzzer, 23 min, 6.1 million runs): a float raster with an
/// infinite sample (not NODATA) loaded, and the heights beside it were infinite. Fixed in
/// `src/terrain/grid.rs`: a grid with an infinite sample is refused, naming the sample (the
/// ESRI reader already refused one). The crash input is
/// `tests/data/fuzz/geotiff/infinite-f32-sample.tif`.
#[test]
fn geotiff_with_an_infinite_sample_is_refused() {
    use tiff::encoder::colortype::Gray32Float;
    let g = (8.49, 47.45, 0.002);
    let inf = geotiff::<Gray32Float>(
        (2, 2),
        &[1.0, 2.0, f32::INFINITY, 4.0],
        g,
        &GEOGRAPHIC,
        None,
    );
    checks::grid::check_geotiff(&inf);
    let e = mavplan::terrain::geotiff::decode(std::io::Cursor::new(inf), "t".into())
        .err()
        .unwrap();
    assert!(e.contains("row 1, column 0 is inf"), "{e}");
    // An infinite NODATA marks voids, and the other samples answer.
    let voids = geotiff::<Gray32Float>(
        (2, 2),
        &[1.0, 2.0, f32::NEG_INFINITY, 4.0],
        g,
        &GEOGRAPHIC,
        Some("-inf"),
    );
    checks::grid::check_geotiff(&voids);
    let s = mavplan::terrain::geotiff::decode(std::io::Cursor::new(voids), "t".into()).unwrap();
    let b = s.bounds();
    assert_eq!(s.lookup(b.north, b.west), Ok(1.0));
    assert_eq!(
        s.lookup(b.south, b.west),
        Err(mavplan::terrain::grid::Miss::Void)
    );
}

/// Found by the `tin` fuzzer (libFuzzer, 11 s): a spot height of 1e300 m made the check query
/// points 1e300 m away, and spade's point location panicked ("Failed to locate position. This
/// is a bug in spade."). Fixed in `src/terrain/tin.rs`: a point outside the points' box is
/// not covered, without asking spade. The crash input is
/// `tests/data/fuzz/tin/height-1e300-query-far-outside.bin`.
#[test]
fn tin_query_far_outside_its_points_is_not_covered() {
    use mavplan::terrain::{Terrain, TerrainError};
    let crash = repo().join("tests/data/fuzz/tin/height-1e300-query-far-outside.bin");
    checks::tin::check(&std::fs::read(crash).unwrap());
    let points = [[0.0, 0.0, 1.0], [10.0, 0.0, 2.0], [0.0, 10.0, 1e300]];
    let tin = mavplan::terrain::tin::Tin::new("t".into(), &zurich(1.0), &points, |i| {
        format!("point {i}")
    })
    .unwrap();
    for (e, n) in [
        (1e300, -1e300),
        (-3e299, 5e299),
        (1e60, 1e60),
        (10.000001, 0.0),
    ] {
        assert!(
            matches!(tin.height_m(e, n), Err(TerrainError::NotCovered { .. })),
            "({e}, {n})"
        );
    }
    assert_eq!(tin.height_m(10.0, 0.0).unwrap(), 2.0);
}

/// Found by the `link` fuzzer (libFuzzer, 73 runs, on the windowed download's rewrite): a
/// download of 16 items timed out on a tick 1024 ms after the count, and the next tick sent
/// MISSION_REQUEST_INT 0 again after its `Done` (the request's own timer). Fixed in
/// `src/link/download.rs`: an ended download ignores ticks. The crash input is
/// `tests/data/fuzz/link/download-ticked-after-it-timed-out`.
#[test]
fn link_download_that_timed_out_ignores_later_ticks() {
    let crash = repo().join("tests/data/fuzz/link/download-ticked-after-it-timed-out");
    let e = checks::link::run(&std::fs::read(crash).unwrap()).unwrap_err();
    assert!(e.contains("timed out") && e.contains("item 0 of 16"), "{e}");
}

/// Found by the `link` fuzzer (libFuzzer, 166 runs): the check was wrong. After a fast recovery
/// (item 0 probed, INVALID_SEQUENCE, item 1 sent unasked) the vehicle fell silent and the next
/// timeout probed item 1, the newest item, as the upload is meant to; the check took that for
/// an item sent unasked. The check now allows a probe of the highest item sent. The input is
/// `tests/data/fuzz/link/upload-probe-of-a-fast-recovered-item`.
#[test]
fn link_upload_probes_an_item_it_sent_by_fast_recovery() {
    let input = repo().join("tests/data/fuzz/link/upload-probe-of-a-fast-recovered-item");
    let e = checks::link::run(&std::fs::read(input).unwrap()).unwrap_err();
    assert!(
        e.contains("timed out") && e.contains("request for item 2"),
        "{e}"
    );
}

/// Writes the binary seeds (GeoTIFFs, SRTM patterns, point sets, plans, two link seeds) into
/// `fuzz/seeds/`:
/// `cargo test --release --test regressions -- --ignored write_seeds`.
#[test]
#[ignore = "writes fuzz/seeds; run by hand when the seeds change"]
fn write_seeds() {
    seeds::write(&repo().join("fuzz/seeds"));
}
