use super::*;
use crate::geo::{Geodetic, LocalFrame};
use crate::risk::{Shape, Source};
use crate::terrain::Analytic;

fn frame(unit_m: f64) -> MapFrame {
    MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: 47.397742,
            lon_deg: 8.545594,
            alt_m: 488.0,
        }),
        unit_m,
    }
}

/// Two hills and a ridge across a 6 × 1 map-unit corridor (unit 100 m).
fn hills(f: &MapFrame) -> Analytic {
    Analytic::new(
        f,
        488.0,
        vec![
            Source::new([1.5, 0.1], 1.2, 1.0, 4.0, 4.0, 0.0, Shape::Rational),
            Source::new([3.2, -0.2], 0.8, 1.0, 30.0, 1.0, 10.0, Shape::Rational),
            Source::new([4.6, 0.0], 0.5, 1.0, 2.0, 2.0, 0.0, Shape::Gaussian),
        ],
    )
}

fn straight(a: [f64; 2], b: [f64; 2], n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
        })
        .collect()
}

fn terrain_spec(clearance_m: f64, max_climb_deg: f64) -> AltitudeOptions {
    AltitudeOptions {
        mode: AltitudeMode::Terrain,
        clearance_m,
        max_climb_deg,
        alt_m: None,
    }
}

#[test]
fn samples_keep_the_path_points_and_the_step() {
    let f = frame(100.0);
    // Uneven input: one long segment, several short ones, a repeated point.
    let path = vec![
        [0.0, 0.0],
        [0.5, 0.0],
        [0.5, 0.003],
        [0.5, 0.003],
        [1.0, 0.2],
    ];
    let p = build(&path, &f, &hills(&f), &terrain_spec(50.0, 12.0), 12.0).unwrap();
    for w in p.points.windows(2) {
        let step = (w[1].east_m - w[0].east_m).hypot(w[1].north_m - w[0].north_m);
        assert!(step <= PROFILE_STEP_M + 1e-9 && step > 0.0);
        assert!((w[1].dist_m - w[0].dist_m - step).abs() < 1e-9);
    }
    for q in &path {
        assert!(p.points.iter().any(|pt| pt.map == *q), "{q:?} kept");
    }
    let expect = 50.0 + 0.3 + (0.5f64.hypot(0.197)) * 100.0;
    assert!((p.horizontal_length_m - expect).abs() < 1e-9);
}

#[test]
fn terrain_mode_is_the_lowest_profile_within_the_limits() {
    let f = frame(100.0);
    let t = hills(&f);
    let path = straight([0.0, 0.0], [6.0, 0.0], 2001);
    let (c, deg) = (60.0, 8.0);
    let p = build(&path, &f, &t, &terrain_spec(c, deg), 14.0).unwrap();
    let k = deg.to_radians().tan() / (1.0 + CLIMB_MARGIN);
    assert!((p.profile_limit_deg - k.atan().to_degrees()).abs() < 1e-12);
    // Independent: terrain from the model again, envelope by its O(n²) definition.
    for pt in &p.points {
        let h = t.height_m(pt.east_m, pt.north_m).unwrap();
        assert_eq!(h, pt.terrain_m);
        let brute = p
            .points
            .iter()
            .map(|q| q.terrain_m + c - k * (pt.dist_m - q.dist_m).abs())
            .fold(f64::NEG_INFINITY, f64::max);
        assert!((pt.alt_m - brute).abs() < 1e-9);
        assert!(pt.alt_m >= h + c - 1e-9);
    }
    assert!((p.min_clearance_m - c).abs() < 1e-9);
    assert!(p.profile_max_climb_deg <= p.profile_limit_deg + 1e-9);
    // The slope limit binds on these hills (otherwise this test proves little).
    assert!(p.profile_max_climb_deg > p.profile_limit_deg - 1e-6);
    assert!(p.points.iter().any(|q| q.clearance_m() > c + 20.0));
    // The smooth curve strays above the limit only near slope changes, and by at most 50 %.
    assert!(p.max_climb_deg < (1.5 * k).atan().to_degrees() + 1e-9);
}

#[test]
fn fixed_mode_is_refused_below_the_clearance() {
    let f = frame(100.0);
    let t = hills(&f);
    let path = straight([0.0, 0.0], [6.0, 0.0], 601);
    let top = path
        .iter()
        .map(|q| t.height_m(q[0] * 100.0, q[1] * 100.0).unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let spec = |alt| AltitudeOptions {
        mode: AltitudeMode::Fixed,
        clearance_m: 50.0,
        max_climb_deg: 12.0,
        alt_m: Some(alt),
    };
    let err = build(&path, &f, &t, &spec(top + 20.0), 12.0).unwrap_err();
    match &err {
        Path3dError::FixedTooLow {
            shortfall_m,
            needed_m,
            east_m,
            ..
        } => {
            // The worst point is the first hill's top (its ridge sample may sit a metre off).
            assert!((shortfall_m - 30.0).abs() < 0.05, "{shortfall_m}");
            assert!((needed_m - (top + 50.0)).abs() < 0.05);
            assert!((east_m - 150.0).abs() < 5.0, "{east_m}");
        }
        other => panic!("{other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("altitude.alt_m") && msg.contains("too close"),
        "{msg}"
    );
    // High enough: accepted, level, with the clearance reported.
    let ok = build(&path, &f, &t, &spec(top + 80.0), 12.0).unwrap();
    assert!(ok.points.iter().all(|q| q.alt_m == top + 80.0));
    assert!(ok.min_clearance_m >= 80.0 - 0.05 && ok.max_climb_deg == 0.0);
    // No altitude at all.
    let none = AltitudeOptions {
        alt_m: None,
        ..spec(0.0)
    };
    let err = build(&path, &f, &t, &none, 12.0).unwrap_err().to_string();
    assert!(err.contains("altitude.alt_m"), "{err}");
}

#[test]
fn smooth_curve_does_not_overshoot_the_profile() {
    let f = frame(100.0);
    let t = hills(&f);
    let path = straight([0.0, 0.0], [6.0, 0.0], 2001);
    let p = build(&path, &f, &t, &terrain_spec(40.0, 15.0), 14.0).unwrap();
    for k in 0..p.points.len() - 1 {
        let (a, b) = (p.points[k], p.points[k + 1]);
        let (lo, hi) = (a.alt_m.min(b.alt_m), a.alt_m.max(b.alt_m));
        for j in 0..=10 {
            let d = a.dist_m + (b.dist_m - a.dist_m) * j as f64 / 10.0;
            let z = p.on_interval(k, d).alt_m;
            assert!(z >= lo - 1e-9 && z <= hi + 1e-9, "interval {k}");
        }
    }
}

#[test]
fn constant_speed_times_follow_the_arc_length() {
    let f = frame(100.0);
    let t = hills(&f);
    // An S-curve over the hills.
    let path: Vec<[f64; 2]> = (0..2001)
        .map(|i| {
            let u = i as f64 / 2000.0;
            [6.0 * u, 0.4 * (std::f64::consts::TAU * u).sin()]
        })
        .collect();
    let v = 13.0;
    let p = build(&path, &f, &t, &terrain_spec(60.0, 10.0), v).unwrap();
    let mut chords = 0.0;
    for (k, w) in p.points.windows(2).enumerate() {
        assert!(w[1].t_s > w[0].t_s);
        assert!((w[1].t_s - w[1].s_m / v).abs() < 1e-9);
        // The arc length of each interval against 50 fine chords of the curve.
        let mut prev = w[0];
        let mut sub = 0.0;
        for j in 1..=50 {
            let d = w[0].dist_m + (w[1].dist_m - w[0].dist_m) * j as f64 / 50.0;
            let q = p.on_interval(k, d);
            sub += (q.east_m - prev.east_m)
                .hypot(q.north_m - prev.north_m)
                .hypot(q.alt_m - prev.alt_m);
            prev = Point3d {
                east_m: q.east_m,
                north_m: q.north_m,
                alt_m: q.alt_m,
                ..prev
            };
        }
        assert!((sub - (w[1].s_m - w[0].s_m)).abs() < 1e-6);
        chords += sub;
    }
    assert!((chords - p.length_m).abs() < 1e-4);
    assert!(p.length_m > p.horizontal_length_m);
    assert!((p.flight_time_s - p.length_m / v).abs() < 1e-9);
}

#[test]
fn at_time_moves_at_the_planned_speed() {
    let f = frame(100.0);
    let t = hills(&f);
    let path = straight([0.0, 0.0], [6.0, 0.3], 1201);
    let v = 15.0;
    let p = build(&path, &f, &t, &terrain_spec(50.0, 12.0), v).unwrap();
    // At the samples' own times it is at the samples.
    for pt in p.points.iter().step_by(97) {
        let q = p.at_time(pt.t_s);
        assert!((q.east_m - pt.east_m).abs() < 1e-6 && (q.alt_m - pt.alt_m).abs() < 1e-6);
    }
    // Between them, the arc flown is V t, and no chord is longer than its arc; the chords of
    // 0.02 s fall short only at the profile's kinks (a valley turns 24° within 0.5 m here).
    let dt = 0.02;
    let mut prev = p.at_time(0.0);
    let mut tt = dt;
    let (mut short, mut steps) = (0, 0);
    while tt < p.flight_time_s {
        let q = p.at_time(tt);
        assert!((q.s_m - v * tt).abs() < 1e-6, "at {tt} s: {} m", q.s_m);
        assert!(q.dist_m >= prev.dist_m);
        let d = (q.east_m - prev.east_m)
            .hypot(q.north_m - prev.north_m)
            .hypot(q.alt_m - prev.alt_m);
        assert!(
            d / dt <= v * (1.0 + 1e-9) && d / dt > 0.99 * v,
            "at {tt} s: {}",
            d / dt
        );
        if d / dt < v * (1.0 - 1e-5) {
            short += 1;
        }
        prev = q;
        tt += dt;
        steps += 1;
    }
    assert!(short * 20 < steps, "{short} short steps of {steps}");
    let end = p.at_time(1e9);
    assert_eq!(end.map, p.points.last().unwrap().map);
}

/// A model that covers only x < 400 m.
struct Patch;
impl Terrain for Patch {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
        if east_m < 400.0 {
            Ok(500.0)
        } else {
            Err(TerrainError::NotCovered {
                east_m,
                north_m,
                lat_deg: 0.0,
                lon_deg: 0.0,
                what: "test patch, east < 400 m".into(),
            })
        }
    }
    fn describe(&self) -> String {
        "patch".into()
    }
}

#[test]
fn terrain_errors_name_the_place_on_the_route() {
    let f = frame(1.0);
    let path = straight([0.0, 10.0], [1000.0, 10.0], 501);
    match build(&path, &f, &Patch, &terrain_spec(50.0, 12.0), 10.0) {
        Err(Path3dError::Terrain {
            dist_m,
            east_m,
            north_m,
            ..
        }) => {
            assert!((400.0..402.0).contains(&east_m) && north_m == 10.0);
            assert!((dist_m - east_m).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_inputs_are_refused() {
    let f = frame(1.0);
    let t = Analytic::new(&f, 0.0, vec![]);
    let spec = terrain_spec(50.0, 12.0);
    let two = [[0.0, 0.0], [100.0, 0.0]];
    assert!(matches!(
        build(&[[1.0, 1.0], [1.0, 1.0]], &f, &t, &spec, 10.0),
        Err(Path3dError::TooShort { .. })
    ));
    assert!(matches!(
        build(&[[0.0, 0.0], [f64::NAN, 1.0]], &f, &t, &spec, 10.0),
        Err(Path3dError::NotFinite { index: 1, .. })
    ));
    assert!(matches!(
        build(&two, &f, &t, &spec, 0.0),
        Err(Path3dError::BadSpeed(_))
    ));
    let steep = terrain_spec(50.0, 90.0);
    assert!(matches!(
        build(&two, &f, &t, &steep, 10.0),
        Err(Path3dError::BadSpec {
            key: "max_climb_deg",
            ..
        })
    ));
    // Flat ground: level at the clearance, length = horizontal length.
    let p = build(&two, &f, &t, &spec, 10.0).unwrap();
    assert!(p.points.iter().all(|q| (q.alt_m - 50.0).abs() < 1e-12));
    assert!((p.length_m - 100.0).abs() < 1e-9 && (p.flight_time_s - 10.0).abs() < 1e-9);
}
