//! The fence stage on the bundled zurich-dem mission with its test fence (level 1.5, a 600 m
//! buffer, three picked rally points and one near the goal): what `plan_fence` adds to a plan,
//! against the baseline in the same run of tracing the field on the same 241-node grid (the
//! superlevel set's share). The planned mission is made once, outside the timing.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use mavplan::fence::zones::superlevel_polygons;
use mavplan::pipeline::{outbound, plan_fence};

fn fence(c: &mut Criterion) {
    let (text, path) = mavplan_testkit::missions::fenced("zurich-dem");
    let spec = mavplan::spec::parse(&text, &path).unwrap();
    let planned =
        mavplan::pipeline::plan_mission(spec.clone(), &mavplan::progress::Silent).unwrap();
    let mut bare = planned.mission.clone();
    bare.fence = Default::default();
    bare.rally.clear();
    let route_m: Vec<[f64; 2]> = outbound(&bare)
        .points
        .iter()
        .map(|(p, _)| mavplan::fence::check::metres(&spec.frame, *p))
        .collect();
    let mut g = c.benchmark_group("fence");
    g.sample_size(20);
    g.bench_function("zurich-dem: zones, buffer, rally points, checks", |b| {
        b.iter(|| {
            let mut m = bare.clone();
            black_box(plan_fence(&spec, &mut m, planned.terrain.as_ref()).unwrap())
        })
    });
    g.bench_function("baseline: the superlevel polygons alone", |b| {
        b.iter(|| {
            black_box(
                superlevel_polygons(&spec.plan.field, &spec.frame, &route_m, 1.5, 10.0, 20)
                    .unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, fence);
criterion_main!(benches);
