//! Terrain: load a 1″ SRTM tile (3601², 26 MB) and profile a route across it, the work of
//! one `mavplan plan` over real relief. Target: under 300 ms for load + profile.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use mavplan::terrain::{load, Terrain, TerrainSpec};
use mavplan_testkit::dem::write_hgt;
use mavplan_testkit::zurich;

/// A 1″ tile N47E008 with rolling relief (a few hundred metres of waves over 450 m).
fn write_tile(dir: &Path) {
    write_hgt(dir, "N47E008.hgt", 3601, |r, c| {
        let (y, x) = (r as f64 / 3600.0, c as f64 / 3600.0);
        let h = 450.0
            + 200.0 * (40.0 * x).sin() * (30.0 * y).cos()
            + 80.0 * (170.0 * x + 90.0 * y).sin();
        h.round() as i16
    });
}

/// `n` points evenly along a straight 5 km route (south-west to north-east through home).
fn route(n: usize) -> Vec<(f64, f64)> {
    let (a, b) = ((-1800.0, -1700.0), (1750.0, 1820.0));
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
        })
        .collect()
}

fn profile(t: &dyn Terrain, pts: &[(f64, f64)]) -> f64 {
    pts.iter().map(|&(e, n)| t.height_m(e, n).unwrap()).sum()
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    write_tile(dir.path());
    let frame = zurich(1.0);
    let spec = TerrainSpec {
        file: Some("N47E008.hgt".into()),
        ..TerrainSpec::default()
    };
    let every_5m = route(1001);
    let dense = route(20_000);
    let mut g = c.benchmark_group("terrain");
    g.sample_size(20).measurement_time(Duration::from_secs(8));
    g.bench_function(
        "load 1in tile + profile 5 km every 5 m (1001 queries)",
        |b| {
            b.iter(|| {
                let t = load(&spec, &frame, 488.0, dir.path()).unwrap();
                black_box(profile(&*t, &every_5m))
            })
        },
    );
    g.bench_function("load 1in tile + 20000-query profile", |b| {
        b.iter(|| {
            let t = load(&spec, &frame, 488.0, dir.path()).unwrap();
            black_box(profile(&*t, &dense))
        })
    });
    let t = load(&spec, &frame, 488.0, dir.path()).unwrap();
    g.bench_function("20000-query profile on a loaded tile", |b| {
        b.iter(|| black_box(profile(&*t, &dense)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
