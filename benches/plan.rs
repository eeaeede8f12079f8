//! The whole 2D plan of the paper's example (64 V̄), on all cores and, as the baseline in the
//! same run, on one thread; plus the parts: the lattice seed and one boundary problem. And the
//! plan over a 1000 × 1000-cell raster risk map with ten point sources (16 V̄), with the
//! raster's build and one evaluation of its field.

use criterion::{criterion_group, criterion_main, Criterion};
use mavplan::plan::pmp::{Problem, Terminal};
use mavplan::plan::seed::{guess_from_path, Lattice};
use mavplan::plan::shooting;
use mavplan_testkit::paper::spec as paper;

fn bench(c: &mut Criterion) {
    let spec = paper();
    let mut g = c.benchmark_group("paper-fig2");
    g.sample_size(30);
    g.bench_function("plan, 64 V̄, all cores", |b| {
        b.iter(|| mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap())
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("plan, 64 V̄, one thread (baseline)", |b| {
        b.iter(|| {
            one.install(|| mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap())
        })
    });
    let field = spec.plan.field.clone();
    g.bench_function("lattice 81, one geodesic", |b| {
        b.iter(|| {
            Lattice::new(&field, spec.plan.start, spec.plan.goal, 14.56, 81)
                .geodesic(0.3)
                .unwrap()
        })
    });
    let lat = Lattice::new(&field, spec.plan.start, spec.plan.goal, 14.56, 81);
    let lp = lat.geodesic(0.3).unwrap();
    let p = Problem {
        field: &field,
        start: spec.plan.start,
        goal: spec.plan.goal,
        vbar: 14.56,
        terminal: Terminal::Exact,
    };
    g.bench_function("one boundary problem, 2000 steps", |b| {
        b.iter(|| {
            shooting::solve(
                &p,
                &guess_from_path(&field, &lp.points, 0.3, 14.56, 8),
                2000,
            )
            .unwrap()
        })
    });
    g.finish();
}

fn bench_raster(c: &mut Criterion) {
    let input = mavplan_testkit::raster::city(1000, 16);
    let plan = mavplan::plan::plan(&input, &mavplan::progress::Silent).unwrap();
    let converged = plan.sweep.iter().filter(|r| r.converged).count();
    println!(
        "raster 1000 × 1000 + 10 sources: {converged} of {} V̄ converged, best ∫f dℓ = {:.6}",
        plan.sweep.len(),
        plan.best.risk_integral()
    );
    let mut g = c.benchmark_group("raster-1000");
    g.sample_size(10);
    g.bench_function("plan, 16 V̄, all cores", |b| {
        b.iter(|| mavplan::plan::plan(&input, &mavplan::progress::Silent).unwrap())
    });
    g.bench_function("build the 1000 × 1000 raster and its spline", |b| {
        b.iter(|| mavplan_testkit::raster::city(1000, 16))
    });
    let map = &input.field.maps[0];
    g.bench_function("one jet of the raster's field", |b| {
        b.iter(|| map.jet(std::hint::black_box([0.3, -1.7])))
    });
    g.finish();
}

criterion_group!(benches, bench, bench_raster);
criterion_main!(benches);
