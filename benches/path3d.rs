//! The 3D path and its waypoints for a 5 km S-curve over analytic hills (2001 planner points).

use criterion::{criterion_group, criterion_main, Criterion};
use mavplan::geo::MapFrame;
use mavplan::path3d;
use mavplan::path3d::{AltitudeMode, AltitudeOptions};
use mavplan::risk::{Field, Shape, Source};
use mavplan::terrain::Analytic;
use mavplan::waypoints;
use mavplan::waypoints::LegLimits;
use mavplan_testkit::relief::{hills, s_curve};
use mavplan_testkit::zurich;

fn setup() -> (MapFrame, Analytic, Vec<[f64; 2]>) {
    let frame = zurich(100.0);
    let terrain = hills(&frame);
    // Parameter-spaced is close enough to arc-spaced for timing.
    let route = (0..2001).map(|i| s_curve(i as f64 / 2000.0)).collect();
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
