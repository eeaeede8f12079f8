//! `link::deliver` serving terrain alongside an upload and its read-back: a vehicle written
//! here with the mavlink crate takes the mission (MISSION_COUNT, MISSION_REQUEST_INT,
//! MISSION_ACK; the read-back echoes what it stored) and meanwhile asks for the grid block
//! under home every 2 s as AP_Terrain does, for whatever it still lacks. The session answers
//! both, stays while the vehicle's requests change, and reports the terrain server's stats.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::{Duration, Instant};

use mavlink::dialects::common::*;
use mavlink::{MavConnection, MavHeader};
use mavplan::link::terrain::{data_point, grid_info, place, point_latlon};
use mavplan::link::{self, LinkOptions};
use mavplan_testkit::mavproxy::free_udp_port;
use mavplan_testkit::repo;

const ALL: u64 = (1 << 56) - 1;

/// What the vehicle ended with.
struct Held {
    items: usize,
    bitmap: u64,
    requests: u32,
}

fn vehicle(port: u16, block: mavplan::link::terrain::Block, stop: Arc<AtomicBool>) -> Held {
    let conn = mavlink::connect::<MavMessage>(&format!("udpin:127.0.0.1:{port}")).unwrap();
    let header = MavHeader {
        system_id: 1,
        component_id: 1,
        sequence: 0,
    };
    let send = |m: MavMessage| {
        let _ = conn.send(&header, &m);
    };
    let mut items: Vec<Option<MISSION_ITEM_INT_DATA>> = Vec::new();
    let (mut bitmap, mut requests) = (0u64, 0u32);
    let mut heard = false;
    let (mut beat, mut asked) = (Instant::now() - Duration::from_secs(9), Instant::now());
    let start = Instant::now();
    while !stop.load(Ordering::Relaxed) && start.elapsed() < Duration::from_secs(60) {
        if beat.elapsed() >= Duration::from_secs(1) {
            beat = Instant::now();
            send(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                mavtype: MavType::MAV_TYPE_QUADROTOR,
                autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                mavlink_version: 3,
                ..Default::default()
            }));
        }
        if heard && bitmap != ALL && asked.elapsed() >= Duration::from_secs(2) {
            asked = Instant::now();
            requests += 1;
            send(MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA {
                mask: ALL & !bitmap,
                lat: block.lat_e7,
                lon: block.lon_e7,
                grid_spacing: block.spacing,
            }));
            let loaded = bitmap.count_ones() as u16;
            send(MavMessage::TERRAIN_REPORT(TERRAIN_REPORT_DATA {
                pending: 56 - loaded,
                loaded,
                spacing: block.spacing,
                ..Default::default()
            }));
        }
        let Ok((h, msg)) = conn.try_recv() else {
            thread::sleep(Duration::from_millis(1));
            continue;
        };
        if h.system_id != 255 {
            continue;
        }
        let request = |seq: u16| {
            MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq,
                target_system: 255,
                target_component: 190,
                mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
            })
        };
        match msg {
            MavMessage::HEARTBEAT(_) if !heard => {
                // The first thing it does on hearing a ground station: ask for terrain.
                heard = true;
                asked = Instant::now() - Duration::from_secs(2);
            }
            MavMessage::MISSION_COUNT(c) => {
                items = vec![None; usize::from(c.count)];
                send(request(0));
            }
            MavMessage::MISSION_ITEM_INT(it) => {
                let seq = usize::from(it.seq);
                let next = items.iter().position(Option::is_none);
                if Some(seq) == next {
                    items[seq] = Some(it);
                    match items.iter().position(Option::is_none) {
                        Some(n) => send(request(n as u16)),
                        None => send(MavMessage::MISSION_ACK(MISSION_ACK_DATA {
                            target_system: 255,
                            target_component: 190,
                            mavtype: MavMissionResult::MAV_MISSION_ACCEPTED,
                            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
                            ..Default::default()
                        })),
                    }
                }
            }
            MavMessage::MISSION_REQUEST_LIST(_) => {
                send(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                    count: items.len() as u16,
                    target_system: 255,
                    target_component: 190,
                    mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
                    ..Default::default()
                }))
            }
            MavMessage::MISSION_REQUEST_INT(r) => {
                if let Some(Some(it)) = items.get(usize::from(r.seq)) {
                    let mut it = it.clone();
                    it.target_system = 255;
                    it.target_component = 190;
                    send(MavMessage::MISSION_ITEM_INT(it));
                }
            }
            MavMessage::TERRAIN_DATA(d)
                if (d.lat, d.lon, d.grid_spacing)
                    == (block.lat_e7, block.lon_e7, block.spacing)
                    && d.gridbit < 56 =>
            {
                bitmap |= 1 << d.gridbit;
            }
            _ => {}
        }
    }
    Held {
        items: items.iter().flatten().count(),
        bitmap,
        requests,
    }
}

#[test]
fn an_upload_serves_the_terrain_the_vehicle_asks_for_meanwhile() {
    let spec = mavplan::spec::load(&repo().join("missions/zurich-dem.toml")).unwrap();
    let planned = mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent).unwrap();
    let source = mavplan::pipeline::height_source(&planned);
    let home = &planned.mission.items[0];
    let block = grid_info(home.lat_e7, home.lon_e7, 100).unwrap().block;
    let port = free_udp_port();
    let stop = Arc::new(AtomicBool::new(false));
    let v = {
        let stop = stop.clone();
        thread::spawn(move || vehicle(port, block, stop))
    };
    let opts = LinkOptions::default();
    let report = link::blocking::deliver(
        &format!("udpout:127.0.0.1:{port}"),
        &planned.mission,
        &opts,
        true,
        Some(source),
        &mavplan::progress::Silent,
    );
    stop.store(true, Ordering::Relaxed);
    let held = v.join().unwrap();
    let report = report.unwrap();
    assert!(report.verified);
    assert_eq!(held.items, planned.mission.items.len());
    let t = report
        .terrain
        .expect("the vehicle asked: the report has the terrain stats");
    // Home is the route's start, near the DEM's west edge: the block under it is partly
    // outside, and those sub-blocks are refused, not invented.
    let refused: u64 = t
        .refused
        .iter()
        .filter(|r| r.block == block)
        .map(|r| r.bits)
        .sum();
    assert_eq!(held.bitmap, ALL & !refused, "{t:?}");
    assert_eq!(t.blocks_refused, u64::from(refused.count_ones()), "{t:?}");
    let source = mavplan::pipeline::height_source(&planned);
    let p = place(block).unwrap();
    for bit in 0..56u8 {
        let covered = (0..16).all(|i| {
            let (x, y) = data_point(bit, i);
            let (lat, lon) = point_latlon(p, 100, x, y).unwrap();
            source.height_amsl(lat, lon).is_some()
        });
        assert_eq!(held.bitmap & (1 << bit) != 0, covered, "bit {bit}");
    }
    assert!(refused != 0 && held.bitmap != 0, "{t:?}");
    // The vehicle kept asking for the refused ones, and the upload did not wait for it.
    assert!(
        t.requests >= 2 && t.requests <= u64::from(held.requests),
        "{t:?}"
    );
    assert_eq!(
        t.blocks_sent,
        u64::from(held.bitmap.count_ones()),
        "no loss: each sent once"
    );
    assert!(t.summary().starts_with(&format!(
        "served {} terrain blocks, {} refused (outside the DEM)",
        t.blocks_sent, t.blocks_refused
    )));
}
