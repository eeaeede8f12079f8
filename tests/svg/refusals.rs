//! Bad input is an error naming the value, never a panic.

use super::*;

fn refuses<T: std::fmt::Debug>(r: Result<T, SvgError>, what: &str) {
    refuses_saying(r, what, "");
}

/// The map of `field` with the straight path `start` → `goal` alone (no hazards, family or
/// waypoints).
fn bare_map(field: &Field, start: [f64; 2], goal: [f64; 2]) -> MapInput<'_> {
    MapInput {
        path: vec![start, goal],
        start,
        goal,
        hazards: vec![],
        family: vec![],
        waypoints: vec![],
        ..paper_map(field)
    }
}

/// Like [`refuses`], and the message says `says`.
fn refuses_saying<T: std::fmt::Debug>(r: Result<T, SvgError>, what: &str, says: &str) {
    match r {
        Err(e) => assert!(
            e.what.contains(what) && e.message.contains(says),
            "error {e} should name {what} and say {says:?}"
        ),
        Ok(v) => panic!("accepted bad input ({what}): {v:?}"),
    }
}

#[test]
fn bad_map_input_is_an_error_not_a_panic() {
    let field = paper_field();
    let mut m = paper_map(&field);
    m.path.clear();
    refuses(map_svg(&m), "map.path");
    let mut m = paper_map(&field);
    m.path.truncate(1);
    refuses(map_svg(&m), "map.path");
    let mut m = paper_map(&field);
    m.path[7][1] = f64::NAN;
    refuses(map_svg(&m), "map.path[7]");
    let mut m = paper_map(&field);
    m.family[2][3][0] = f64::INFINITY;
    refuses(map_svg(&m), "map.family[2][3]");
    let mut m = paper_map(&field);
    m.waypoints[0][0] = f64::NAN;
    refuses(map_svg(&m), "map.waypoints[0]");
    let mut m = paper_map(&field);
    m.unit_m = 0.0;
    refuses(map_svg(&m), "map.unit_m");
    let mut m = paper_map(&field);
    m.goal = [f64::NAN, 0.0];
    refuses(map_svg(&m), "map.goal");
    let nan_field = Field::new(vec![Source::new(
        [0.0, 0.0],
        f64::NAN,
        1.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    refuses(map_svg(&paper_map(&nan_field)), "map.field");
    // f = 1/(0 + r²) is infinite at its centre, and the path runs through it: ∫ f dℓ is ∞.
    let singular = Field::new(vec![Source::new(
        [0.0, 0.0],
        1.0,
        0.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    let m = bare_map(&singular, [-1.0, -1.0], [1.0, 1.0]);
    refuses_saying(map_svg(&m), "map.field", "finite on the path");
    // f = 1e306/(1e-300 + r²) overflows to ∞ near its centre but not on a path 1 away from it
    // (∫ f dℓ ≈ 1.6e306): the map's grid finds it.
    let overflowing = Field::new(vec![Source::new(
        [0.0, 0.0],
        1e306,
        1e-300,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    let m = bare_map(&overflowing, [-1.0, 1.0], [1.0, 1.0]);
    refuses_saying(map_svg(&m), "map.field", "finite over the map");
    let m = bare_map(&field, [1.0, 1.0], [1.0, 1.0]);
    refuses(map_svg(&m), "map.path");
}

#[test]
fn bad_profile_input_is_an_error_not_a_panic() {
    let mut p = hilly_profile();
    p.distance_m.truncate(1);
    p.terrain_m.truncate(1);
    p.altitude_m.truncate(1);
    refuses(profile_svg(&p), "profile.distance_m");
    let mut p = hilly_profile();
    p.terrain_m.pop();
    refuses(profile_svg(&p), "profile.terrain_m");
    let mut p = hilly_profile();
    p.altitude_m[100] = f64::NAN;
    refuses(profile_svg(&p), "profile.altitude_m[100]");
    let mut p = hilly_profile();
    p.distance_m.swap(10, 11);
    refuses(profile_svg(&p), "profile.distance_m[11]");
    let mut p = hilly_profile();
    p.clearance_m = -1.0;
    refuses(profile_svg(&p), "profile.clearance_m");
    let mut p = hilly_profile();
    p.tolerance_m = f64::NAN;
    refuses(profile_svg(&p), "profile.tolerance_m");
    let mut p = hilly_profile();
    p.waypoints[2].1 = f64::INFINITY;
    refuses(profile_svg(&p), "profile.waypoints[2]");
    // Flat terrain and one altitude: drawable (no zero-height axis).
    let flat = ProfileInput {
        name: "flat".into(),
        distance_m: vec![0.0, 500.0],
        terrain_m: vec![400.0, 400.0],
        altitude_m: vec![460.0, 460.0],
        clearance_m: 60.0,
        tolerance_m: 0.0,
        waypoints: vec![],
        glide: vec![],
        flown: None,
    };
    parse(&profile_svg(&flat).unwrap());
}

#[test]
fn bad_sweep_input_is_an_error_not_a_panic() {
    let rows = sweep_rows();
    // The sweep of `rows` with `best_vbar` is refused, naming `key`.
    let refused = |rows: &[SweepRow], best_vbar: f64, key: &str| {
        let input = SweepInput {
            name: "x".into(),
            rows,
            best_vbar,
        };
        refuses(sweep_svg(&input), key);
    };
    refused(&[], 10.0, "sweep.rows");
    let failed: Vec<SweepRow> = rows
        .iter()
        .cloned()
        .map(|mut r| {
            r.converged = false;
            r
        })
        .collect();
    refused(&failed, 10.0, "sweep.rows");
    let mut bad = rows.clone();
    bad[5].vbar = f64::NAN;
    refused(&bad, 10.0, "sweep.rows[5].vbar");
    let mut bad = rows.clone();
    bad[6].vbar_j_aux = f64::NAN;
    refused(&bad, 10.0, "sweep.rows[6].vbar_j_aux");
    refused(&rows, f64::NAN, "sweep.best_vbar");
    // A single converged row: drawable.
    parse(
        &sweep_svg(&SweepInput {
            name: "one".into(),
            rows: &rows[..1],
            best_vbar: rows[0].vbar,
        })
        .unwrap(),
    );
}
