use super::*;
use crate::geo::{Geodetic, LocalFrame, MapFrame};
use crate::path3d;
use crate::path3d::{AltitudeMode, AltitudeOptions};
use crate::risk::{Shape, Source};
use crate::terrain::Analytic;

fn frame() -> MapFrame {
    MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: 47.397742,
            lon_deg: 8.545594,
            alt_m: 488.0,
        }),
        unit_m: 1.0,
    }
}

/// Rolling hills in metres (map unit = 1 m).
fn rolling(f: &MapFrame) -> Analytic {
    Analytic::new(
        f,
        488.0,
        vec![
            Source::new(
                [150.0, 60.0],
                60.0,
                1.0,
                1.0 / 80f64.powi(2),
                1.0 / 60f64.powi(2),
                0.0,
                Shape::Gaussian,
            ),
            Source::new(
                [420.0, -30.0],
                45.0,
                1.0,
                1.0 / 40f64.powi(2),
                1.0 / 90f64.powi(2),
                30.0,
                Shape::Gaussian,
            ),
        ],
    )
}

fn altitude() -> AltitudeOptions {
    AltitudeOptions {
        mode: AltitudeMode::Terrain,
        clearance_m: 40.0,
        max_climb_deg: 15.0,
        alt_m: None,
    }
}

/// The exact fewest legs over the samples, by dynamic programming over every fitting leg.
fn fewest_legs(p: &Path3d, t: &dyn Terrain, spec: &LegLimits) -> usize {
    let n = p.points.len();
    let mut legs = vec![usize::MAX; n];
    legs[0] = 0;
    for i in 0..n {
        if legs[i] == usize::MAX {
            continue;
        }
        for j in i + 1..n {
            if p.points[j].dist_m - p.points[i].dist_m > 2.0 * spec.max_spacing_m {
                break;
            }
            if legs[i] + 1 < legs[j] && leg_fault(p, t, spec, i, j).unwrap().is_none() {
                legs[j] = legs[i] + 1;
            }
        }
    }
    legs[n - 1]
}

#[test]
fn greedy_matches_the_exact_fewest() {
    let f = frame();
    let t = rolling(&f);
    let spec = LegLimits {
        tolerance_m: 0.5,
        max_spacing_m: 60.0,
    };
    let arc: Vec<[f64; 2]> = (0..601)
        .map(|i| {
            let a = 4.0 * i as f64 / 600.0;
            [150.0 * a.sin(), 150.0 * (1.0 - a.cos())]
        })
        .collect();
    let s_curve: Vec<[f64; 2]> = (0..601)
        .map(|i| {
            let u = i as f64 / 600.0;
            [600.0 * u, 40.0 * (std::f64::consts::TAU * 2.0 * u).sin()]
        })
        .collect();
    for (name, route, slack) in [("arc", arc, 0), ("S", s_curve, 1)] {
        let p = path3d::build(&route, &f, &t, &altitude(), 12.0).unwrap();
        let greedy = select(&p, &t, &spec).unwrap().len() - 1;
        let exact = fewest_legs(&p, &t, &spec);
        eprintln!("{name}: greedy {greedy} legs, exact {exact}");
        assert!(
            greedy >= exact && greedy <= exact + slack,
            "{name}: {greedy} vs {exact}"
        );
    }
}

#[test]
fn a_leg_over_a_cliff_is_refused() {
    // A steep narrow peak inside a bend: the chord across the bend cuts its flank.
    let f = frame();
    let t = Analytic::new(
        &f,
        0.0,
        vec![Source::new(
            [0.0, 0.0],
            300.0,
            1.0,
            1.0 / 12f64.powi(2),
            1.0 / 12f64.powi(2),
            0.0,
            Shape::Gaussian,
        )],
    );
    let route: Vec<[f64; 2]> = (0..401)
        .map(|i| {
            let a = std::f64::consts::PI * i as f64 / 400.0;
            [-30.0 * a.cos(), 30.0 * a.sin()]
        })
        .collect();
    let p = path3d::build(
        &route,
        &f,
        &t,
        &AltitudeOptions {
            mode: AltitudeMode::Fixed,
            alt_m: Some(120.0),
            ..altitude()
        },
        10.0,
    )
    .unwrap();
    let loose = LegLimits {
        tolerance_m: 10.0,
        max_spacing_m: 500.0,
    };
    // Terrain under the path: 300 e^(−30²/288) = 13 m; under the middle of the chord from
    // 0° to 60° (26 m from the peak): 28 m; clearance 40 − 10 = 30 still holds there, but the
    // chord from 0° to 180° passes over the peak itself.
    let last = p.points.len() - 1;
    match leg_fault(&p, &t, &loose, 0, last).unwrap() {
        Some(LegFault::OffPath { .. }) => {}
        other => panic!("{other:?}"),
    }
    let wide = LegLimits {
        tolerance_m: 40.0,
        ..loose
    };
    match leg_fault(&p, &t, &wide, 0, last).unwrap() {
        Some(LegFault::TooLow {
            clearance_m,
            east_m,
            north_m,
        }) => {
            assert!(clearance_m < 0.0 && east_m.abs() < 30.0 && north_m.abs() < 1.0);
        }
        other => panic!("{other:?}"),
    }
    // And what select returns never does that.
    let w = select(&p, &t, &loose).unwrap();
    let r = check_legs(&w, &t, &Field::default()).unwrap();
    assert!(r.min_clearance_m >= 40.0 - 10.0, "{r:?}");
}

#[test]
fn impossible_spacing_and_bad_values_are_explained() {
    let f = frame();
    let t = rolling(&f);
    let route = [[0.0, 0.0], [100.0, 0.0]];
    let p = path3d::build(&route, &f, &t, &altitude(), 12.0).unwrap();
    let tiny = LegLimits {
        tolerance_m: 3.0,
        max_spacing_m: 0.5,
    };
    let err = select(&p, &t, &tiny).unwrap_err();
    assert!(matches!(
        err,
        WaypointError::NoLeg {
            fault: LegFault::TooLong { .. },
            ..
        }
    ));
    assert!(err.to_string().contains("waypoints.max_spacing_m"), "{err}");
    let zero = LegLimits {
        tolerance_m: 0.0,
        max_spacing_m: 250.0,
    };
    assert!(matches!(
        select(&p, &t, &zero),
        Err(WaypointError::BadSpec {
            key: "tolerance_m",
            ..
        })
    ));
}

#[test]
fn leg_samples_are_dense_and_include_the_ends() {
    let short: Vec<_> = leg_samples([0.0, 0.0, 10.0], [3.0, 4.0, 20.0]).collect();
    assert_eq!(short.len(), LEG_MIN_SAMPLES);
    assert_eq!(short[0], (0.0, 0.0, 10.0));
    assert_eq!(*short.last().unwrap(), (3.0, 4.0, 20.0));
    let long: Vec<_> = leg_samples([0.0, 0.0, 0.0], [300.0, 400.0, 0.0]).collect();
    for w in long.windows(2) {
        assert!((w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) <= LEG_STEP_M + 1e-12);
    }
}
