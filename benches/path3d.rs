//! The 3D path and its waypoints for a 5 km S-curve over analytic hills (2001 planner points).

use criterion::{criterion_group, criterion_main, Criterion};
use mavplan::geo::{Geodetic, LocalFrame, MapFrame};
use mavplan::path3d;
use mavplan::path3d::{AltitudeMode, AltitudeOptions};
use mavplan::risk::{Field, Shape, Source};
use mavplan::terrain::Analytic;
use mavplan::waypoints;
use mavplan::waypoints::LegLimits;

fn setup() -> (MapFrame, Analytic, Vec<[f64; 2]>) {
    let frame = MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: 47.397742,
            lon_deg: 8.545594,
            alt_m: 488.0,
        }),
        unit_m: 100.0,
    };
    let terrain = Analytic::new(
        &frame,
        488.0,
        vec![
            Source::new([5.0, 1.0], 1.5, 1.0, 0.8, 0.8, 0.0, Shape::Rational),
            Source::new([12.0, -2.0], 1.0, 1.0, 6.0, 0.5, 35.0, Shape::Rational),
            Source::new([19.0, 2.5], 1.2, 1.0, 3.0, 3.0, 0.0, Shape::Gaussian),
            Source::new([27.0, 0.0], 0.4, 1.0, 20.0, 0.2, 80.0, Shape::Rational),
            Source::new([33.0, -1.5], 0.9, 1.0, 1.5, 1.5, 0.0, Shape::Gaussian),
        ],
    );
    // Parameter-spaced is close enough to arc-spaced for timing.
    let route = (0..2001)
        .map(|i| {
            let x = 37.0 * i as f64 / 2000.0;
            [x, 3.0 * (std::f64::consts::TAU * x / 15.0).sin()]
        })
        .collect();
    (frame, terrain, route)
}

fn bench(c: &mut Criterion) {
    let (frame, terrain, route) = setup();
    let altitude = AltitudeOptions {
        mode: AltitudeMode::Terrain,
        clearance_m: 60.0,
        max_climb_deg: 12.0,
        alt_m: None,
    };
    let spec = LegLimits {
        tolerance_m: 3.0,
        max_spacing_m: 250.0,
    };
    c.bench_function("path3d_5km", |b| {
        b.iter(|| path3d::build(&route, &frame, &terrain, &altitude, 14.0).unwrap())
    });
    let p = path3d::build(&route, &frame, &terrain, &altitude, 14.0).unwrap();
    c.bench_function("waypoints_5km", |b| {
        b.iter(|| waypoints::select(&p, &terrain, &spec).unwrap())
    });
    let wps = waypoints::select(&p, &terrain, &spec).unwrap();
    let field = Field::new(vec![Source::new(
        [8.0, 0.0],
        4.0,
        1.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    c.bench_function("check_legs_5km", |b| {
        b.iter(|| waypoints::check_legs(&wps, &terrain, &field).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
