//! The terrain server: how many TERRAIN_DATA sub-blocks (16 heights each) a second mavplan
//! answers from the Zurich DEM (missions/zurich-dem.toml's 1″ ESRI grid), the whole of one
//! grid block at ArduPilot's default 100 m spacing per iteration. The baseline is the same
//! 896 heights read straight from the terrain model at map points computed beforehand: what
//! the server adds is the grid's geometry and the latitude/longitude to map conversion.
//! Target: far above a radio's 110 sub-blocks a second.
//!
//! The second group is the whole link: `mavplan::link::serve_terrain` on loopback UDP (its UDP
//! pacing, 2,000 sub-blocks a second in bursts of 56) answering a vehicle that asks at once for
//! every block of the zurich-dem route at 30 m spacing (the DEM's resolution) as ArduPilot
//! would hold them flying it: the block under every 10 m of the legs and the 3 × 3 around
//! (±0.7 block, `AP_Terrain::send_request`): 9.4 km of legs, 46 blocks. One iteration is from the first
//! TERRAIN_REQUEST to the last TERRAIN_DATA of what the DEM covers. Target: under 2 s.

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use std::sync::mpsc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use mavlink::dialects::common::{
    MavAutopilot, MavMessage, MavModeFlag, MavState, MavType, HEARTBEAT_DATA, TERRAIN_REQUEST_DATA,
};
use mavlink::{MavConnection, MavHeader};
use mavplan::link::terrain::{
    data_point, grid_info, place, point_latlon, Block, Served, TerrainOptions, TerrainServer,
};
use mavplan::link::LinkOptions;
use mavplan::terrain::Terrain;
use mavplan_testkit::repo;

const ALL: u64 = (1 << 56) - 1;

fn bench(c: &mut Criterion) {
    let spec = mavplan::spec::load(&repo().join("missions/zurich-dem.toml")).unwrap();
    let source = mavplan::pipeline::mission_heights(&spec).unwrap();
    // The block around home, wholly inside the DEM.
    let block = grid_info(473_977_420, 85_455_940, 100).unwrap().block;
    let request = request(block);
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

/// The blocks a vehicle flying the zurich-dem legs at `spacing` holds, and how many
/// sub-blocks of them the server covers (asked of the sans-IO server, unpaced).
fn route_blocks(spacing: u16) -> (Vec<Block>, usize) {
    let spec = mavplan::spec::load(&repo().join("missions/zurich-dem.toml")).unwrap();
    let frame = spec.frame;
    let source = mavplan::pipeline::mission_heights(&spec).unwrap();
    let planned = mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent).unwrap();
    let s = f64::from(spacing);
    let (dn, de) = (0.7 * 24.0 * s, 0.7 * 28.0 * s);
    let mut blocks = std::collections::BTreeSet::new();
    for w in planned.waypoints.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let steps = ((b.east_m - a.east_m).hypot(b.north_m - a.north_m) / 10.0).ceil() as usize;
        for k in 0..=steps {
            let u = k as f64 / steps.max(1) as f64;
            let (e, n) = (
                a.east_m + u * (b.east_m - a.east_m),
                a.north_m + u * (b.north_m - a.north_m),
            );
            for (on, oe) in [
                (-dn, -de),
                (-dn, 0.0),
                (-dn, de),
                (0.0, -de),
                (0.0, 0.0),
                (0.0, de),
                (dn, -de),
                (dn, 0.0),
                (dn, de),
            ] {
                let (lat, lon) = frame.local.map_to_latlon(e + oe, n + on);
                let at = grid_info(
                    (lat * 1e7).round() as i32,
                    (lon * 1e7).round() as i32,
                    spacing,
                );
                blocks.insert(at.unwrap().block);
            }
        }
    }
    let blocks: Vec<Block> = blocks.into_iter().collect();
    let unpaced = TerrainOptions {
        rate_per_s: 1e9,
        burst: 56,
    };
    let mut server = TerrainServer::new(source, unpaced);
    let now = Instant::now();
    let sent = |out: Vec<Served>| out.iter().filter(|s| matches!(s, Served::Send(_))).count();
    let mut covered = 0;
    for b in &blocks {
        covered += sent(server.on_message(&request(*b), now));
        while let Some(at) = server.deadline() {
            covered += sent(server.on_tick(at));
        }
    }
    (blocks, covered)
}

fn request(b: Block) -> MavMessage {
    MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA {
        mask: ALL,
        lat: b.lat_e7,
        lon: b.lon_e7,
        grid_spacing: b.spacing,
    })
}

fn route(c: &mut Criterion) {
    let (blocks, covered) = route_blocks(30);
    eprintln!(
        "zurich-dem route at 30 m: {} blocks, {covered} sub-blocks covered by the DEM",
        blocks.len()
    );
    let port = mavplan_testkit::mavproxy::free_udp_port();
    // The vehicle: udpin, so the server (udpout) finds it by its HEARTBEAT.
    let vehicle =
        Arc::new(mavlink::connect::<MavMessage>(&format!("udpin:127.0.0.1:{port}")).unwrap());
    let (tx, rx) = mpsc::channel();
    let listener = vehicle.clone();
    std::thread::spawn(move || {
        while let Ok((_, msg)) = listener.recv() {
            if let MavMessage::TERRAIN_DATA(d) = msg {
                if tx.send(d).is_err() {
                    return;
                }
            }
        }
    });
    let header = MavHeader {
        system_id: 1,
        component_id: 1,
        sequence: 0,
    };
    let heartbeat = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_STANDBY,
        mavlink_version: 3,
    });
    let spec = mavplan::spec::load(&repo().join("missions/zurich-dem.toml")).unwrap();
    let source = mavplan::pipeline::mission_heights(&spec).unwrap();
    let url = format!("udpout:127.0.0.1:{port}");
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        let served = rt.block_on(mavplan::link::serve_terrain(
            &url,
            &LinkOptions::default(),
            source,
            Duration::from_secs(3600),
            &mavplan::progress::Silent,
            std::future::pending(),
        ));
        panic!("the server stopped: {served:?}");
    });
    // Until the server has found the vehicle, its HEARTBEATs go unanswered.
    vehicle.send(&header, &heartbeat).unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    while rx.try_recv().is_err() {
        assert!(Instant::now() < deadline, "the server never answered");
        vehicle.send(&header, &heartbeat).unwrap();
        vehicle.send(&header, &request(blocks[0])).unwrap();
        std::thread::sleep(Duration::from_millis(200));
    }
    std::thread::sleep(Duration::from_millis(500));
    while rx.try_recv().is_ok() {}

    let mut group = c.benchmark_group("terrain_server_route");
    group.sample_size(10);
    group.throughput(Throughput::Elements(covered as u64));
    group.measurement_time(Duration::from_secs(20));
    group.bench_function(
        format!(
            "the 9.4 km zurich-dem route at 30 m spacing over loopback UDP ({} blocks)",
            blocks.len()
        ),
        |b| {
            b.iter(|| {
                vehicle.send(&header, &heartbeat).unwrap();
                for block in &blocks {
                    vehicle.send(&header, &request(*block)).unwrap();
                }
                let mut got = std::collections::HashSet::new();
                while got.len() < covered {
                    let d = rx
                        .recv_timeout(Duration::from_secs(5))
                        .expect("every covered sub-block arrives");
                    got.insert((d.lat, d.lon, d.gridbit));
                }
                got.len()
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench, route);
criterion_main!(benches);
