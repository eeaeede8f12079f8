//! The terrain server against a vehicle played as ArduPilot's AP_Terrain reads the grid, with
//! a fake clock and analytic height fields.

use std::sync::Arc;
use std::time::{Duration, Instant};

use mavlink::dialects::common::{
    MavMessage, TERRAIN_CHECK_DATA, TERRAIN_DATA_DATA, TERRAIN_REPORT_DATA, TERRAIN_REQUEST_DATA,
};

use super::terrain::*;
use super::testkit::Clock;

/// h = base + a·north + b·east, north and east measured from the degree corner (`lat0`,
/// `lon0`) by ArduPilot's forward `get_distance_NE` on the real-valued position; `None` east
/// of `east_limit_m`.
struct Linear {
    lat0: f64,
    lon0: f64,
    base: f64,
    a: f64,
    b: f64,
    east_limit_m: f64,
}

impl Linear {
    fn at(lat0: f64, lon0: f64) -> Self {
        Linear {
            lat0,
            lon0,
            base: 400.0,
            a: 0.01,
            b: 0.02,
            east_limit_m: f64::INFINITY,
        }
    }
    fn north_east(&self, lat: f64, lon: f64) -> (f64, f64) {
        let lat_e7 = lat * 1e7;
        let north = (lat_e7 - self.lat0 * 1e7) * LOCATION_SCALING_FACTOR;
        let mid = (self.lat0 * 1e7 + lat_e7) / 2.0;
        let scale = (mid * 1e-7).to_radians().cos();
        let east = (lon - self.lon0) * 1e7 * LOCATION_SCALING_FACTOR * scale;
        (north, east)
    }
    fn height(&self, north: f64, east: f64) -> f64 {
        self.base + self.a * north + self.b * east
    }
}

impl HeightSource for Linear {
    fn height_amsl(&self, lat: f64, lon: f64) -> Option<f64> {
        let (n, e) = self.north_east(lat, lon);
        (e <= self.east_limit_m).then(|| self.height(n, e))
    }
}

fn request(b: Block, mask: u64) -> MavMessage {
    MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA {
        mask,
        lat: b.lat_e7,
        lon: b.lon_e7,
        grid_spacing: b.spacing,
    })
}

fn data(out: &[Served]) -> Vec<TERRAIN_DATA_DATA> {
    out.iter()
        .filter_map(|s| match s {
            Served::Send(MavMessage::TERRAIN_DATA(d)) => Some(d.clone()),
            _ => None,
        })
        .collect()
}

/// Feed `msg`, then tick at the server's deadlines until nothing waits; everything sent.
fn serve_all(server: &mut TerrainServer, msg: &MavMessage, now: Instant) -> Vec<TERRAIN_DATA_DATA> {
    let mut sent = data(&server.on_message(msg, now));
    while let Some(at) = server.deadline() {
        sent.extend(data(&server.on_tick(at)));
    }
    sent
}

const ALL: u64 = (1 << 56) - 1;

/// The vehicle's copy of a block: heights per (x, y) and which sub-blocks it holds.
struct VehicleBlock {
    block: Block,
    height: [[i16; 32]; 28],
    bitmap: u64,
}

impl VehicleBlock {
    fn new(block: Block) -> Self {
        VehicleBlock {
            block,
            height: [[0; 32]; 28],
            bitmap: 0,
        }
    }
    /// `AP_Terrain::handle_terrain_data`.
    fn take(&mut self, d: &TERRAIN_DATA_DATA) {
        assert_eq!(
            (d.lat, d.lon, d.grid_spacing),
            (self.block.lat_e7, self.block.lon_e7, self.block.spacing)
        );
        assert!(d.gridbit < 56);
        let x0 = (d.gridbit / 8) as usize * 4;
        let y0 = (d.gridbit % 8) as usize * 4;
        for x in 0..4 {
            for y in 0..4 {
                self.height[x0 + x][y0 + y] = d.data[x * 4 + y];
            }
        }
        self.bitmap |= 1 << d.gridbit;
    }
    /// `AP_Terrain::height_amsl`: bilinear between the four points around the location.
    fn height_amsl(&self, lat_e7: i32, lon_e7: i32) -> Option<f64> {
        let info = grid_info(lat_e7, lon_e7, self.block.spacing)?;
        assert_eq!(info.block, self.block, "the location is in another block");
        let (x, y) = (info.idx_x, info.idx_y);
        for (px, py) in [(x, y), (x, y + 1), (x + 1, y), (x + 1, y + 1)] {
            if self.bitmap & (1 << grid_bitnum(px, py)) == 0 {
                return None;
            }
        }
        let h = |px: u32, py: u32| f64::from(self.height[px as usize][py as usize]);
        let avg1 = (1.0 - info.frac_x) * h(x, y) + info.frac_x * h(x + 1, y);
        let avg2 = (1.0 - info.frac_x) * h(x, y + 1) + info.frac_x * h(x + 1, y + 1);
        Some((1.0 - info.frac_y) * avg1 + info.frac_y * avg2)
    }
}

fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

/// A small deterministic generator for test positions.
struct Lcg(u64);
impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Every point of every sub-block of the block around (`lat`, `lon`) holds the field's height
/// at the place the vehicle's own indexing puts it, computed here from the vehicle's side.
fn check_layout(lat: f64, lon: f64, spacing: u16) {
    let (lat_e7, lon_e7) = (e7(lat), e7(lon));
    let (lat0, lon0) = (lat.floor(), lon.floor());
    let field = Linear::at(lat0, lon0);
    let info = grid_info(lat_e7, lon_e7, spacing).unwrap();
    // The block's index in the degree, from the vehicle's side: its integer grid index / 24, / 28.
    let s = f64::from(spacing);
    let north = f64::from(lat_e7 - e7(lat0)) * LOCATION_SCALING_FACTOR;
    let mid = ((i64::from(e7(lat0)) + i64::from(lat_e7)) / 2) as i32;
    let east = f64::from(lon_e7 - e7(lon0)) * LOCATION_SCALING_FACTOR * longitude_scale(mid);
    let gx = (north / s) as u32 / BLOCK_SPACING_X;
    let gy = (east / s) as u32 / BLOCK_SPACING_Y;

    let mut server = TerrainServer::new(Arc::new(field), TerrainOptions::default());
    let clock = Clock::new();
    let sent = serve_all(&mut server, &request(info.block, ALL), clock.at(0));
    assert_eq!(sent.len(), 56);
    let p = place(info.block).unwrap();
    assert_eq!((p.gx, p.gy), (gx, gy), "{info:?}");
    let field = Linear::at(lat0, lon0);
    let mut vehicle = VehicleBlock::new(info.block);
    for d in &sent {
        for (i, &got) in d.data.iter().enumerate() {
            let x = u32::from(d.gridbit / 8) * 4 + i as u32 / 4;
            let y = u32::from(d.gridbit % 8) * 4 + i as u32 % 4;
            let want = field.height(
                f64::from(gx * BLOCK_SPACING_X + x) * s,
                f64::from(gy * BLOCK_SPACING_Y + y) * s,
            );
            assert!(
                (f64::from(got) - want).abs() <= 0.5 + 1e-6,
                "bit {} point ({x}, {y}): {got} for {want}",
                d.gridbit
            );
        }
        vehicle.take(d);
    }
    assert_eq!(vehicle.bitmap, ALL);
    // The vehicle's interpolation anywhere in the block is the field's height within the
    // metre rounding.
    let (c_lat, c_lon) = (info.block.lat_e7, info.block.lon_e7);
    let mut rng = Lcg(u64::from(spacing) * 7919 + lat_e7 as u64);
    let mut checked = 0;
    for _ in 0..400 {
        let l = c_lat + (rng.unit() * 23.0 * s / LOCATION_SCALING_FACTOR) as i32;
        let g = c_lon
            + (rng.unit() * 27.0 * s / LOCATION_SCALING_FACTOR / longitude_scale(c_lat)) as i32;
        let Some(i) = grid_info(l, g, spacing) else {
            continue;
        };
        if i.block != info.block {
            continue;
        }
        let got = vehicle.height_amsl(l, g).unwrap();
        let want = field
            .height_amsl(f64::from(l) * 1e-7, f64::from(g) * 1e-7)
            .unwrap();
        assert!(
            (got - want).abs() <= 0.5 + 1e-3,
            "at {l}, {g}: {got} for {want}"
        );
        checked += 1;
    }
    assert!(checked > 300, "{checked}");
}

#[test]
fn every_point_is_where_the_vehicle_reads_it() {
    check_layout(47.397742, 8.545594, 100); // Zurich, ArduPilot's default spacing
    check_layout(47.93, 8.97, 30); // far from the degree corner, a fine grid
    check_layout(-33.45, -70.66, 100); // south and west: the degree corner is below
    check_layout(64.1, -21.9, 50); // far north: longitude scale 0.44
}

#[test]
fn a_block_corner_is_placed_in_its_degree() {
    let mut rng = Lcg(42);
    for _ in 0..2000 {
        let lat = e7(-80.0 + 160.0 * rng.unit());
        let lon = e7(-179.0 + 358.0 * rng.unit());
        let spacing = [5, 30, 100, 250, 1000][(rng.unit() * 5.0) as usize];
        let info = grid_info(lat, lon, spacing).unwrap();
        let p = place(info.block).unwrap_or_else(|e| panic!("{info:?}: {e:?}"));
        assert_eq!(
            (p.ref_lat_e7, p.ref_lon_e7),
            (degree_floor_e7(lat), degree_floor_e7(lon))
        );
        let s = f64::from(spacing);
        let north = f64::from(lat - p.ref_lat_e7) * LOCATION_SCALING_FACTOR;
        assert_eq!(p.gx, (north / s) as u32 / BLOCK_SPACING_X, "{info:?}");
    }
}

#[test]
fn a_lossy_link_fills_the_block_as_the_vehicle_asks_again() {
    let info = grid_info(e7(47.4), e7(8.5), 100).unwrap();
    let mut server = TerrainServer::new(Arc::new(Linear::at(47.0, 8.0)), TerrainOptions::default());
    let clock = Clock::new();
    let mut vehicle = VehicleBlock::new(info.block);
    let (mut t, mut k, mut sends) = (0, 0, 0);
    // ArduPilot asks for what it lacks every 2 s (`AP_Terrain::send_request`); every third
    // TERRAIN_DATA is lost.
    while vehicle.bitmap != ALL {
        assert!(t < 60_000, "not filled after a minute");
        let mut sent =
            data(&server.on_message(&request(info.block, ALL & !vehicle.bitmap), clock.at(t)));
        while let Some(at) = server.deadline().filter(|&d| d < clock.at(t + 2000)) {
            sent.extend(data(&server.on_tick(at)));
        }
        for d in sent {
            sends += 1;
            k += 1;
            if k % 3 != 0 {
                vehicle.take(&d);
            }
        }
        t += 2000;
    }
    let stats = server.stats();
    assert_eq!(stats.blocks_sent, sends);
    assert!(sends > 56 && stats.requests > 1, "{stats:?}");
    assert_eq!(stats.blocks_refused, 0);
}

#[test]
fn a_request_again_replaces_what_is_owed() {
    let info = grid_info(e7(47.4), e7(8.5), 100).unwrap();
    let opts = TerrainOptions {
        rate_per_s: 10.0,
        burst: 4,
    };
    let mut server = TerrainServer::new(Arc::new(Linear::at(47.0, 8.0)), opts);
    let clock = Clock::new();
    let first = data(&server.on_message(&request(info.block, ALL), clock.at(0)));
    assert_eq!(first.len(), 4, "a burst, then paced");
    assert_eq!(
        server.deadline(),
        Some(clock.at(100)),
        "one token per 100 ms"
    );
    // The vehicle asks again for two sub-blocks only: those two are owed, nothing else.
    let mut sent = data(&server.on_message(&request(info.block, 1 << 10 | 1 << 55), clock.at(50)));
    assert!(sent.is_empty());
    while let Some(at) = server.deadline() {
        sent.extend(data(&server.on_tick(at)));
    }
    let bits: Vec<u8> = sent.iter().map(|d| d.gridbit).collect();
    assert_eq!(bits, [10, 55]);
    // A request at another spacing is served at that spacing.
    let other = grid_info(e7(47.4), e7(8.5), 30).unwrap().block;
    let sent = serve_all(&mut server, &request(other, 0b11), clock.at(10_000));
    assert!(sent
        .iter()
        .all(|d| d.grid_spacing == 30 && (d.lat, d.lon) == (other.lat_e7, other.lon_e7)));
    assert_eq!(sent.len(), 2);
}

#[test]
fn nothing_is_invented_outside_the_model() {
    let info = grid_info(e7(47.4), e7(8.5), 100).unwrap();
    let place = place(info.block).unwrap();
    // The model ends 10 m east of the block's column y = 12 (sub-block column 3).
    let limit = f64::from(place.gy * BLOCK_SPACING_Y + 12) * 100.0 + 10.0;
    let field = Linear {
        east_limit_m: limit,
        ..Linear::at(47.0, 8.0)
    };
    let mut server = TerrainServer::new(Arc::new(field), TerrainOptions::default());
    let clock = Clock::new();
    let sent = serve_all(&mut server, &request(info.block, ALL), clock.at(0));
    // Sub-block columns 0-2 hold y ≤ 11 and column 3 holds 12..15: only 0-2 are whole.
    assert!(sent.iter().all(|d| d.gridbit % 8 < 3));
    assert_eq!(sent.len(), 7 * 3);
    let again = serve_all(&mut server, &request(info.block, ALL), clock.at(2000));
    assert_eq!(again.len(), 21);
    let stats = server.stats();
    assert_eq!(
        stats.blocks_refused,
        7 * 5,
        "a refusal asked for twice counts once"
    );
    assert_eq!(stats.refused.len(), 1);
    let r = stats.refused[0];
    assert_eq!((r.block, r.why), (info.block, Refusal::Outside));
    assert_eq!(r.bits.count_ones(), 35);
    assert!(stats
        .summary()
        .starts_with("served 42 terrain blocks, 35 refused (outside the DEM)"));
}

#[test]
fn hostile_requests_get_no_data_and_no_panic() {
    let good = grid_info(e7(47.4), e7(8.5), 100).unwrap().block;
    let mut server = TerrainServer::new(Arc::new(Linear::at(47.0, 8.0)), TerrainOptions::default());
    let clock = Clock::new();
    let hostile = [
        Block { spacing: 0, ..good },
        Block {
            lat_e7: 900_000_001,
            ..good
        },
        Block {
            lon_e7: -1_800_000_001,
            ..good
        },
        Block {
            lat_e7: i32::MIN,
            lon_e7: i32::MAX,
            spacing: u16::MAX,
        },
        Block {
            lat_e7: good.lat_e7 + 1000,
            ..good
        }, // 11 m off the grid
        Block {
            lat_e7: 899_999_999,
            lon_e7: 1_799_999_999,
            spacing: 1,
        },
    ];
    for (k, b) in hostile.iter().enumerate() {
        let sent = serve_all(&mut server, &request(*b, u64::MAX), clock.at(k as u64 * 10));
        assert!(sent.is_empty(), "{b:?}: {sent:?}");
    }
    // Bits beyond 56 are no sub-blocks; the rest of such a request is served.
    let sent = serve_all(
        &mut server,
        &request(good, 1 << 56 | 1 << 63 | 1),
        clock.at(1000),
    );
    assert_eq!(sent.iter().map(|d| d.gridbit).collect::<Vec<_>>(), [0]);
    let stats = server.stats();
    assert_eq!(stats.requests, 7);
    assert!(stats.invalid_requests >= 6, "{stats:?}");
    assert!(stats.refused.iter().any(|r| r.why == Refusal::Spacing));
    assert!(stats.refused.iter().any(|r| r.why == Refusal::OffGrid));
    assert!(stats
        .refused
        .iter()
        .any(|r| r.why == Refusal::Bits && r.bits == 1 << 56 | 1 << 63));
}

#[test]
fn checks_are_answered_and_reports_kept() {
    let mut server = TerrainServer::new(Arc::new(Linear::at(47.0, 8.0)), TerrainOptions::default());
    let clock = Clock::new();
    let out = server.on_message(
        &MavMessage::TERRAIN_CHECK(TERRAIN_CHECK_DATA {
            lat: e7(47.0),
            lon: e7(8.0),
        }),
        clock.at(0),
    );
    match out.as_slice() {
        [Served::Send(MavMessage::TERRAIN_REPORT(r))] => {
            assert_eq!((r.lat, r.lon, r.spacing), (e7(47.0), e7(8.0), 100));
            assert!((r.terrain_height - 400.0).abs() < 1e-3);
        }
        other => panic!("{other:?}"),
    }
    assert!(!server.stats().report.is_some_and(|_| true));
    server.on_message(
        &MavMessage::TERRAIN_REPORT(TERRAIN_REPORT_DATA {
            lat: 1,
            lon: 2,
            terrain_height: 3.0,
            current_height: 4.0,
            spacing: 100,
            pending: 5,
            loaded: 51,
        }),
        clock.at(10),
    );
    let stats = server.stats();
    assert!(stats.asked());
    let r = stats.report.unwrap();
    assert_eq!((r.pending, r.loaded), (5, 51));
    assert!(stats
        .summary()
        .ends_with("the vehicle reports 5 pending, 51 loaded"));
    // Nothing else is the server's business.
    assert!(server
        .on_message(&MavMessage::HEARTBEAT(Default::default()), clock.at(20))
        .is_empty());
    let _ = Duration::ZERO;
}

#[test]
fn the_pacing_follows_the_link() {
    use crate::link::connection::Scheme;
    let serial = TerrainOptions::for_link(Scheme::Serial, "serial:/dev/ttyUSB0:57600");
    // 57,600 baud is 5,760 bytes a second; half of it in 55-byte frames.
    assert!((serial.rate_per_s - 0.5 * 5760.0 / 55.0).abs() < 1e-9);
    let slow = TerrainOptions::for_link(Scheme::Serial, "serial:/dev/ttyS0:9600");
    assert!(slow.rate_per_s < serial.rate_per_s);
    let udp = TerrainOptions::for_link(Scheme::UdpOut, "udpout:127.0.0.1:14550");
    assert!(udp.rate_per_s >= 1000.0 && udp.burst == 56);
}

/// A rough ground in a mission's map: hills of 60 m over a few hundred metres.
struct Hills;

impl crate::terrain::Terrain for Hills {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, crate::terrain::TerrainError> {
        Ok(450.0 + 30.0 * (east_m / 170.0).sin() * (north_m / 230.0).cos() + 0.013 * north_m)
    }
    fn describe(&self) -> String {
        "hills".into()
    }
}

/// The vehicle's ground the planner checks terrain-frame legs against
/// (`terrain::ardupilot::VehicleGround`) is exactly what a vehicle interpolates from the
/// blocks the server sent it.
#[test]
fn the_planners_vehicle_ground_is_what_the_vehicle_was_sent() {
    use crate::geo::{Geodetic, LocalFrame, MapFrame};
    use crate::terrain::ardupilot::{height_at_latlon, VehicleGround};
    use crate::terrain::Terrain;

    struct Bridge(MapFrame);
    impl HeightSource for Bridge {
        fn height_amsl(&self, lat: f64, lon: f64) -> Option<f64> {
            height_at_latlon(&Hills, &self.0, lat, lon)
        }
    }
    let frame = MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: 47.3977,
            lon_deg: 8.5456,
            alt_m: 450.0,
        }),
        unit_m: 1.0,
    };
    for spacing in [30u16, 100] {
        let (lat, lon) = frame.local.map_to_latlon(0.0, 0.0);
        let info = grid_info(e7(lat), e7(lon), spacing).unwrap();
        let mut server = TerrainServer::new(Arc::new(Bridge(frame)), TerrainOptions::default());
        let sent = serve_all(&mut server, &request(info.block, ALL), Clock::new().at(0));
        let mut vehicle = VehicleBlock::new(info.block);
        sent.iter().for_each(|d| vehicle.take(d));
        assert_eq!(vehicle.bitmap, ALL);
        let ground = VehicleGround::new(&Hills, &frame, spacing);
        let s = f64::from(spacing);
        let (mut checked, mut rough) = (0, 0.0f64);
        let mut rng = Lcg(u64::from(spacing));
        for _ in 0..400 {
            let (e, n) = ((rng.unit() - 0.5) * 20.0 * s, (rng.unit() - 0.5) * 20.0 * s);
            let (la, lo) = frame.local.map_to_latlon(e, n);
            if grid_info(e7(la), e7(lo), spacing).map(|i| i.block) != Some(info.block) {
                continue;
            }
            let want = vehicle.height_amsl(e7(la), e7(lo)).unwrap();
            let got = ground.height_m(e, n).unwrap();
            assert!(
                (got - want).abs() < 1e-9,
                "{spacing} m at {e:.0}, {n:.0}: {got} vs {want}"
            );
            rough = rough.max((got - Hills.height_m(e, n).unwrap()).abs());
            checked += 1;
        }
        assert!(checked > 50, "{checked}");
        // And it is not the ground itself: beyond the half metre of rounding, the grid does
        // not resolve the hills.
        assert!(rough > 0.5, "{spacing} m: {rough}");
    }
}
