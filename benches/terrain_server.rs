//! The terrain server: how many TERRAIN_DATA sub-blocks (16 heights each) a second mavplan
//! answers from the Zurich DEM (missions/zurich-dem.toml's 1″ ESRI grid), the whole of one
//! grid block at ArduPilot's default 100 m spacing per iteration. The baseline is the same
//! 896 heights read straight from the terrain model at map points computed beforehand: what
//! the server adds is the grid's geometry and the latitude/longitude to map conversion.
//! Target: far above a radio's 110 sub-blocks a second.

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use mavlink::dialects::common::{MavMessage, TERRAIN_REQUEST_DATA};
use mavplan::link::terrain::{
    data_point, grid_info, place, point_latlon, Served, TerrainOptions, TerrainServer,
};
use mavplan::terrain::Terrain;
use mavplan_testkit::repo;

const ALL: u64 = (1 << 56) - 1;

fn bench(c: &mut Criterion) {
    let spec = mavplan::spec::load(&repo().join("missions/zurich-dem.toml")).unwrap();
    let source = mavplan::pipeline::mission_heights(&spec).unwrap();
    // The block around home, wholly inside the DEM.
    let block = grid_info(473_977_420, 85_455_940, 100).unwrap().block;
    let request = MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA {
        mask: ALL,
        lat: block.lat_e7,
        lon: block.lon_e7,
        grid_spacing: block.spacing,
    });
    // No pacing: the whole block in one call.
    let opts = TerrainOptions {
        rate_per_s: 1e9,
        burst: 56,
    };
    let mut group = c.benchmark_group("terrain_server");
    group.throughput(Throughput::Elements(56));
    group.measurement_time(Duration::from_secs(5));
    group.bench_function(
        "serve one grid block (56 sub-blocks) from the Zurich DEM",
        |b| {
            let now = Instant::now();
            b.iter(|| {
                let mut server = TerrainServer::new(source.clone(), opts);
                let out = server.on_message(black_box(&request), now);
                let sent = out.iter().filter(|s| matches!(s, Served::Send(_))).count();
                assert_eq!(sent, 56);
                out
            })
        },
    );
    // Baseline: the model alone at the same points, their map coordinates computed before.
    let terrain: Arc<dyn Terrain> =
        Arc::from(mavplan::terrain::load(&spec.terrain, &spec.frame, 488.0, spec.dir()).unwrap());
    let p = place(block).unwrap();
    let points: Vec<(f64, f64)> = (0..56u8)
        .flat_map(|bit| (0..16).map(move |i| data_point(bit, i)))
        .map(|(x, y)| {
            let (lat, lon) = point_latlon(p, 100, x, y).unwrap();
            spec.frame.local.latlon_to_map(lat, lon)
        })
        .collect();
    group.bench_function(
        "baseline: the same 896 heights from the model at map points",
        |b| {
            b.iter(|| {
                points
                    .iter()
                    .map(|&(e, n)| terrain.height_m(black_box(e), n).unwrap())
                    .sum::<f64>()
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
