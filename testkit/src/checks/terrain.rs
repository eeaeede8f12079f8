//! The terrain server fed a hostile vehicle's terrain traffic and clock ticks, decoded from
//! the fuzz input: TERRAIN_REQUEST for real block corners near Zurich (at any spacing, with
//! any mask) or for any corner at all, TERRAIN_CHECK anywhere, TERRAIN_REPORT with any
//! numbers. The height model is a plane over part of the area, with a hole and a region of
//! heights beyond int16.
//!
//! Properties: nothing panics; one message or tick sends at most `burst` sub-blocks; every
//! TERRAIN_DATA answers a block the vehicle asked for, with a bit it asked for (below 56),
//! and holds at every point the model's height at the place ArduPilot's grid puts it, rounded
//! to the metre (so never a point the model lacks); a TERRAIN_CHECK is answered by exactly one
//! TERRAIN_REPORT; the stats count what was sent; after the input the queue drains by the
//! server's own deadlines.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use mavlink::dialects::common::*;
use mavplan::link::terrain::{
    data_point, grid_info, place, point_latlon, Block, HeightSource, Served, TerrainOptions,
    TerrainServer,
};

use super::link::Bytes;
use crate::frame::ZURICH;
use crate::missions::e7;

const BURST: u32 = 6;

/// A plane over a 20 km square around Zurich, with a hole, and heights beyond int16 in a
/// corner.
struct Field;

impl HeightSource for Field {
    fn height_amsl(&self, lat: f64, lon: f64) -> Option<f64> {
        let north = (lat - ZURICH.lat_deg) * 111_000.0;
        let east = (lon - ZURICH.lon_deg) * 75_000.0;
        if north.abs() > 10_000.0 || east.abs() > 10_000.0 {
            return None;
        }
        if (north - 2000.0).hypot(east + 1000.0) < 800.0 {
            return None;
        }
        if north > 8000.0 && east > 8000.0 {
            return Some(40_000.0);
        }
        Some(450.0 + 0.013 * north - 0.021 * east)
    }
}

// Events are made and consumed one at a time: boxing the message would only add an allocation.
#[allow(clippy::large_enum_variant)]
enum Event {
    Message(MavMessage),
    Wait(u64),
}

fn event(b: &mut Bytes) -> Event {
    match b.u8() % 8 {
        0 | 1 => Event::Wait(u64::from(b.u16() % 3000)),
        2..=4 => {
            // A real corner: the block of a place within about 15 km of Zurich.
            let spacing = [0, 1, 5, 30, 100, 100, 250, 65535][usize::from(b.u8() % 8)];
            let lat = e7(ZURICH.lat_deg) + i32::from(b.u16() as i16) * 40;
            let lon = e7(ZURICH.lon_deg) + i32::from(b.u16() as i16) * 60;
            let block = grid_info(lat, lon, spacing.max(1))
                .map(|i| i.block)
                .unwrap();
            let mask = match b.u8() % 4 {
                0 => (1 << 56) - 1,
                1 => u64::from(b.u32()),
                2 => u64::from(b.u32()) << 24,
                _ => u64::from(b.u32()) | u64::from(b.u32()) << 32,
            };
            Event::Message(MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA {
                mask,
                lat: block.lat_e7,
                lon: block.lon_e7,
                grid_spacing: if spacing == 0 { 0 } else { block.spacing },
            }))
        }
        5 => Event::Message(MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA {
            mask: u64::from(b.u32()) | u64::from(b.u32()) << 32,
            lat: b.u32() as i32,
            lon: b.u32() as i32,
            grid_spacing: b.u16(),
        })),
        6 => Event::Message(MavMessage::TERRAIN_CHECK(TERRAIN_CHECK_DATA {
            lat: if b.u8().is_multiple_of(2) {
                e7(ZURICH.lat_deg) + i32::from(b.u16() as i16) * 40
            } else {
                b.u32() as i32
            },
            lon: b.u32() as i32,
        })),
        _ => Event::Message(MavMessage::TERRAIN_REPORT(TERRAIN_REPORT_DATA {
            lat: b.u32() as i32,
            lon: b.u32() as i32,
            terrain_height: b.f32(),
            current_height: b.f32(),
            spacing: b.u16(),
            pending: b.u16(),
            loaded: b.u16(),
        })),
    }
}

/// What the vehicle asked for so far: per block, every bit it ever asked for.
type Asked = HashMap<Block, u64>;

fn take(out: Vec<Served>, asked: &Asked, checks: usize, sent: &mut u64) {
    let mut data = 0;
    let mut reports = 0;
    for s in out {
        match s {
            Served::Send(MavMessage::TERRAIN_DATA(d)) => {
                data += 1;
                *sent += 1;
                let block = Block {
                    lat_e7: d.lat,
                    lon_e7: d.lon,
                    spacing: d.grid_spacing,
                };
                let bits = asked.get(&block).copied().unwrap_or(0);
                assert!(d.gridbit < 56, "gridbit {}", d.gridbit);
                assert!(
                    bits & (1 << d.gridbit) != 0,
                    "{block:?} bit {} never asked",
                    d.gridbit
                );
                let p = place(block).expect("data for a block off the grid");
                for (i, &h) in d.data.iter().enumerate() {
                    let (x, y) = data_point(d.gridbit, i);
                    let (lat, lon) = point_latlon(p, block.spacing, x, y).unwrap();
                    let want = Field
                        .height_amsl(lat, lon)
                        .expect("a height the model lacks");
                    assert_eq!(
                        f64::from(h),
                        want.round(),
                        "{block:?} bit {} point {i}",
                        d.gridbit
                    );
                }
            }
            Served::Send(MavMessage::TERRAIN_REPORT(_)) => reports += 1,
            Served::Send(other) => panic!("the server sent {other:?}"),
            Served::Note(_) => {}
        }
    }
    assert!(data <= BURST, "one call sent {data} sub-blocks");
    assert_eq!(reports, checks, "TERRAIN_CHECKs answered");
}

/// Run the input through the server (panicking when a property fails); what it did.
pub fn run(data: &[u8]) -> mavplan::link::TerrainStats {
    let mut input = Bytes(data);
    let opts = TerrainOptions {
        rate_per_s: 20.0,
        burst: BURST,
    };
    let mut server = TerrainServer::new(Arc::new(Field), opts);
    let start = Instant::now();
    let mut now = start;
    let mut asked = Asked::new();
    let mut sent = 0;
    let mut events = 0;
    while !input.empty() && events < 2000 {
        events += 1;
        match event(&mut input) {
            Event::Wait(ms) => {
                now += Duration::from_millis(ms);
                while let Some(d) = server.deadline().filter(|&d| d <= now) {
                    take(server.on_tick(d.max(start)), &asked, 0, &mut sent);
                }
            }
            Event::Message(msg) => {
                let checks = usize::from(matches!(msg, MavMessage::TERRAIN_CHECK(_)));
                if let MavMessage::TERRAIN_REQUEST(r) = &msg {
                    let block = Block {
                        lat_e7: r.lat,
                        lon_e7: r.lon,
                        spacing: r.grid_spacing,
                    };
                    *asked.entry(block).or_default() |= r.mask;
                }
                take(server.on_message(&msg, now), &asked, checks, &mut sent);
            }
        }
    }
    // The queue drains by the server's own deadlines, each one later than the last.
    let mut ticks = 0;
    while let Some(d) = server.deadline() {
        ticks += 1;
        assert!(ticks < 10_000, "the queue does not drain");
        now = now.max(d);
        take(server.on_tick(now), &asked, 0, &mut sent);
    }
    let stats = server.stats();
    assert_eq!(stats.blocks_sent, sent, "stats count what was sent");
    assert_eq!(server.queued(), 0);
    stats
}

/// The fuzz target's check: [`run`], for its panics.
pub fn check(data: &[u8]) {
    let _ = run(data);
}
