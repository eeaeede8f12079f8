//! The binary seeds of the fuzzers, written from code so that they can be made again: small
//! GeoTIFFs of each sample type and georeference, SRTM input patterns, binary point sets,
//! `.plan` files and the link seeds of the windowed download and the upload's fast recovery
//! (the older link seeds were written by hand). The text seeds (mission files, `.waypoints`, `.asc`, point files) are
//! written by hand in `fuzz/seeds/`.

use std::path::Path;

use mavlink::dialects::common::MavMissionResult;
use mavplan::formats::qgc;
use mavplan::mission::{Mission, MissionItem, Vehicle};
use mavplan_testkit::dem::{geotiff, GEOGRAPHIC, PROJECTED};
use mavplan_testkit::ZURICH;
use tiff::encoder::colortype;

/// Geographic, pixels are points (1025 = 2), degrees (2054 = 9102).
const POINT_DEGREES: [u16; 16] = [1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 2, 2054, 0, 1, 9102];

fn put(dir: &Path, name: &str, bytes: &[u8]) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn geotiffs(dir: &Path) {
    let i16s: Vec<i16> = (0..12).map(|k| 300 + 7 * k).collect();
    let g = (8.49, 47.45, 0.002);
    put(
        dir,
        "i16-nodata.tif",
        &geotiff::<colortype::GrayI16>((4, 3), &i16s, g, &GEOGRAPHIC, Some("307")),
    );
    let u16s: Vec<u16> = (0..6).map(|k| 65535 - k).collect();
    put(
        dir,
        "u16-point.tif",
        &geotiff::<colortype::Gray16>((3, 2), &u16s, (-180.0, 90.0, 1.0), &POINT_DEGREES, None),
    );
    let i32s: Vec<i32> = vec![i32::MIN, -1, 0, i32::MAX];
    put(
        dir,
        "i32.tif",
        &geotiff::<colortype::GrayI32>((2, 2), &i32s, g, &GEOGRAPHIC, Some("-2147483648")),
    );
    let f32s = vec![1.5f32, f32::NAN, -0.0, 3.4e38, 1e-45, 8848.0];
    put(
        dir,
        "f32-nan.tif",
        &geotiff::<colortype::Gray32Float>((3, 2), &f32s, g, &GEOGRAPHIC, Some("nan")),
    );
    let f64s = vec![-1e308, 1e308, 0.0, 5.0];
    put(
        dir,
        "f64.tif",
        &geotiff::<colortype::Gray64Float>((2, 2), &f64s, (359.0, -89.0, 0.5), &GEOGRAPHIC, None),
    );
    put(
        dir,
        "projected.tif",
        &geotiff::<colortype::GrayI16>((4, 3), &i16s, g, &PROJECTED, None),
    );
    let u8s: Vec<u8> = (0..6).collect();
    put(
        dir,
        "u8.tif",
        &geotiff::<colortype::Gray8>((3, 2), &u8s, g, &GEOGRAPHIC, None),
    );
}

fn srtm(dir: &Path) {
    // [lat byte, lon byte, cut flag, cut (u16 LE), pattern...]
    put(dir, "flat.bin", &[137, 133, 0, 0, 0, 0x01, 0xf4]);
    put(
        dir,
        "voids.bin",
        &[137, 133, 0, 0, 0, 0x80, 0x00, 0x01, 0xf4, 0x7f, 0xff],
    );
    put(dir, "ramp.bin", &(0u8..=255).collect::<Vec<u8>>());
    put(dir, "short.bin", &[0, 0, 1, 1, 0, 0x12, 0x34]);
    put(dir, "name.bin", b"N47E008.hgt\x00\x00\x80\x00");
}

fn points(dir: &Path) {
    // Mode 1 (binary), scale index, then (east, north, height) as i16 LE triples.
    let bin = |scale: u8, pts: &[[i16; 3]]| -> Vec<u8> {
        let mut v = vec![1, scale];
        for p in pts {
            for c in p {
                v.extend_from_slice(&c.to_le_bytes());
            }
        }
        v
    };
    let square = [
        [0, 0, 100],
        [10, 0, 110],
        [0, 10, 120],
        [10, 10, 130],
        [5, 5, 115],
    ];
    put(dir, "square.bin", &bin(3, &square));
    let thin = [[0, 0, 0], [30000, 1, 500], [-30000, -1, -500], [0, 1, 9]];
    put(dir, "thin.bin", &bin(7, &thin));
    let line = [[0, 0, 1], [1, 1, 2], [2, 2, 3]];
    put(dir, "collinear.bin", &bin(1, &line));
    let repeat = [[1, 1, 5], [1, 1, 6], [2, 1, 5], [1, 2, 5]];
    put(dir, "repeat.bin", &bin(0, &repeat));
}

fn plans(dir: &Path) {
    let item =
        |command: u16, frame: u8, params: [f32; 4], lat: f64, lon: f64, alt: f32| MissionItem {
            command,
            frame,
            current: false,
            autocontinue: true,
            params,
            lat_e7: (lat * 1e7).round() as i32,
            lon_e7: (lon * 1e7).round() as i32,
            alt_m: alt,
        };
    let home_alt = ZURICH.alt_m as f32;
    let mut home = item(16, 0, [0.0; 4], ZURICH.lat_deg, ZURICH.lon_deg, home_alt);
    home.current = true;
    let mission = Mission {
        vehicle: Vehicle::Copter,
        fence: Default::default(),
        rally: Vec::new(),
        items: vec![
            home,
            item(22, 3, [0.0, 0.0, 0.0, f32::NAN], 0.0, 0.0, 30.0),
            item(178, 2, [1.0, 14.0, -1.0, 0.0], 0.0, 0.0, 0.0),
            item(
                16,
                3,
                [0.0, 0.0, 0.0, f32::NAN],
                47.3985421,
                8.5460112,
                61.25,
            ),
            item(16, 10, [0.0; 4], -89.9999999, -180.0, 1e-3),
            item(16, 6, [0.1, 3.4e38, -1e-45, 0.0], 90.0, 179.9999999, -12.5),
            item(20, 0, [0.0; 4], 0.0, 0.0, 0.0),
        ],
    };
    put(
        dir,
        "copter.plan",
        qgc::to_string(&mission).unwrap().as_bytes(),
    );
    let plane = Mission::new(
        Vehicle::Plane,
        vec![home, item(21, 5, [0.0; 4], 47.4, 8.5, 0.0)],
    );
    put(
        dir,
        "plane.plan",
        qgc::to_string(&plane).unwrap().as_bytes(),
    );
}

/// The vehicle's side of a link transfer, encoded as `checks::link`'s `event()` decodes it
/// (little-endian fields; mission type 0 is MISSION).
struct Events(Vec<u8>);

impl Events {
    /// The first byte: `which % 3` picks upload, download or clear; the top bit a window of 4.
    fn new(which: u8) -> Self {
        Events(vec![which])
    }
    fn bytes(mut self, b: &[u8]) -> Self {
        self.0.extend_from_slice(b);
        self
    }
    fn wait(self, ms: u16) -> Self {
        self.bytes(&[0]).bytes(&ms.to_le_bytes())
    }
    fn request_int(self, seq: u16) -> Self {
        self.bytes(&[1]).bytes(&seq.to_le_bytes()).bytes(&[0])
    }
    fn ack(self, result: MavMissionResult) -> Self {
        self.bytes(&[4, result as u8, 0, 0, 0, 0, 0])
    }
    fn count(self, n: u16) -> Self {
        self.bytes(&[5])
            .bytes(&n.to_le_bytes())
            .bytes(&[0, 0, 0, 0, 0])
    }
    /// MISSION_ITEM_INT `seq`: a NAV_WAYPOINT (16) in GLOBAL_RELATIVE_ALT (3) near Zurich.
    fn item_int(self, seq: u16) -> Self {
        let lat = 473_977_420 + i32::from(seq) * 100;
        let lon = 85_455_940 - i32::from(seq) * 100;
        self.bytes(&[6])
            .bytes(&[0; 16])
            .bytes(&lat.to_le_bytes())
            .bytes(&lon.to_le_bytes())
            .bytes(&(30.0f32 + f32::from(seq)).to_le_bytes())
            .bytes(&seq.to_le_bytes())
            .bytes(&16u16.to_le_bytes())
            .bytes(&[3, u8::from(seq == 0), 1, 0])
    }
}

fn link(dir: &Path) {
    use MavMissionResult::{MAV_MISSION_ACCEPTED, MAV_MISSION_INVALID_SEQUENCE};
    // 130 % 3 == 1 with the top bit: a download with a window of 4. Six items: requests 0..=3
    // go at once; 1 arrives ahead of 0 (held), 0 then releases both and the window asks for 4
    // and 5; 3 arrives ahead of 2; then the rest are lost for 150 ms (every timer runs out:
    // they go again and the window halves), and 2, 4, 5 end it.
    let windowed = Events::new(0x82)
        .count(6)
        .item_int(1)
        .item_int(0)
        .item_int(3)
        .wait(150)
        .item_int(2)
        .item_int(4)
        .item_int(5);
    put(dir, "download-windowed", &windowed.0);
    // An upload of 3 items: the vehicle asks for 0, the request for 1 is lost, the timer runs
    // out and item 0 goes again (the probe); the vehicle had it and answers INVALID_SEQUENCE,
    // so item 1 goes unasked (fast recovery); then it asks for 2 and accepts.
    let recovery = Events::new(0)
        .bytes(&[2])
        .request_int(0)
        .wait(20)
        .ack(MAV_MISSION_INVALID_SEQUENCE)
        .request_int(2)
        .ack(MAV_MISSION_ACCEPTED);
    put(dir, "upload-fast-recovery", &recovery.0);
}

/// Write every binary seed under `root` (`fuzz/seeds`).
pub fn write(root: &Path) {
    geotiffs(&root.join("geotiff"));
    srtm(&root.join("srtm"));
    points(&root.join("tin"));
    plans(&root.join("plan"));
    link(&root.join("link"));
}
