//! Starts `sitl/mock_vehicle.py` on a free loopback port for a test and reads what it stored.
//!
//! The mock prints `READY <transport> 127.0.0.1:<port>` once it listens; it is started with
//! `--exit-on-stdin-eof`, so it also goes away if the test process dies, and is terminated when
//! the [`Mock`] is dropped. Set `MAVPLAN_MOCK_VERBOSE=1` to see its protocol log on stderr.
//! Its home is [`ZURICH`].

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

use mavplan::link::LinkOptions;
use mavplan::mission::{cmd, Mission, MissionItem, Vehicle};

use crate::frame::ZURICH;
use crate::missions::{e7, NAN};
use crate::{python, repo};

/// How the test reaches the mock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transport {
    /// The mock listens on UDP (`--udp 0`); we use `udpout:`.
    UdpOut,
    /// The mock sends to a UDP port (`--udp-send 0`), as SITL does to 14550; we use `udpin:`.
    UdpIn,
    /// The mock listens on TCP (`--tcp 0`); we use `tcpout:`.
    Tcp,
    /// We listen on TCP (`tcpin:` on a free port); the mock connects (`--tcp-connect PORT`).
    TcpIn,
    /// A serial line: the mock opens a pseudo-terminal (`--pty`); we use `serial:PATH:57600`.
    Serial,
}

/// A running mock vehicle.
pub struct Mock {
    child: Child,
    /// The URL mavplan connects with.
    pub url: String,
    dir: tempfile::TempDir,
}

/// One item as the mock stores it (`--store` JSON): the fields of MAVLink's MISSION_ITEM_INT
/// (`x`, `y` the position in 10⁻⁷ degrees, `z` the altitude), as ArduPilot keeps them.
#[derive(Debug, Clone, PartialEq, serde::Deserialize, serde::Serialize)]
pub struct StoredItem {
    pub seq: u16,
    pub frame: u8,
    pub command: u16,
    pub current: u8,
    pub autocontinue: u8,
    pub param1: f64,
    pub param2: f64,
    pub param3: f64,
    pub param4: f64,
    pub x: i64,
    pub y: i64,
    pub z: f64,
    pub mission_type: u8,
}

impl StoredItem {
    /// `item` number `seq` in the mock's JSON form (NaN params as 0, as it would store them).
    pub fn from_item(seq: usize, item: &MissionItem) -> StoredItem {
        let p = |v: f32| if v.is_nan() { 0.0 } else { f64::from(v) };
        StoredItem {
            seq: seq as u16,
            frame: item.frame,
            command: item.command,
            current: u8::from(item.current),
            autocontinue: u8::from(item.autocontinue),
            param1: p(item.params[0]),
            param2: p(item.params[1]),
            param3: p(item.params[2]),
            param4: p(item.params[3]),
            x: i64::from(item.lat_e7),
            y: i64::from(item.lon_e7),
            z: f64::from(item.alt_m),
            mission_type: 0,
        }
    }
}

impl Mock {
    /// Start the mock with `flags` (in addition to the transport, `--store`, `--home` and
    /// `--exit-on-stdin-eof`).
    pub fn start(transport: Transport, flags: &[&str]) -> Mock {
        Mock::start_with(transport, flags, None)
    }

    /// Start the mock with a stored mission to begin with (`--preload`).
    pub fn start_with(transport: Transport, flags: &[&str], preload: Option<&Mission>) -> Mock {
        Mock::launch(transport, flags, preload, true, false)
    }

    /// Start the mock without `--store` (it then writes no file per item: for benchmarks).
    pub fn start_unstored(transport: Transport, flags: &[&str]) -> Mock {
        Mock::launch(transport, flags, None, false, false)
    }

    /// Start the mock with `--verbose`, its protocol log (one line per mission message, with
    /// the sender's system/component) kept in a file for [`Mock::log`].
    pub fn start_logged(transport: Transport, flags: &[&str], preload: Option<&Mission>) -> Mock {
        Mock::launch(transport, flags, preload, true, true)
    }

    fn launch(
        transport: Transport,
        flags: &[&str],
        preload: Option<&Mission>,
        store: bool,
        logged: bool,
    ) -> Mock {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let mut cmd = Command::new(python());
        cmd.arg(repo().join("sitl/mock_vehicle.py"));
        match transport {
            Transport::UdpOut => cmd.args(["--udp", "0"]),
            Transport::UdpIn => cmd.args(["--udp-send", "0"]),
            Transport::Tcp => cmd.args(["--tcp", "0"]),
            Transport::TcpIn => cmd.args(["--tcp-connect", &free_tcp_port().to_string()]),
            Transport::Serial => cmd.arg("--pty"),
        };
        let home = format!("{},{},{}", ZURICH.lat_deg, ZURICH.lon_deg, ZURICH.alt_m);
        cmd.args(["--home", &home, "--exit-on-stdin-eof"])
            .args(flags);
        if store {
            cmd.arg("--store").arg(dir.path().join("store.json"));
        }
        if let Some(m) = preload {
            let path = dir.path().join("preload.json");
            write_store(&path, m);
            cmd.arg("--preload").arg(&path);
        }
        let verbose = std::env::var_os("MAVPLAN_MOCK_VERBOSE").is_some();
        if verbose || logged {
            cmd.arg("--verbose");
        }
        cmd.stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(if logged {
                let log = std::fs::File::create(dir.path().join("mock.log"))
                    .expect("creating the mock's log");
                Stdio::from(log)
            } else if verbose {
                Stdio::inherit()
            } else {
                Stdio::null()
            });
        let mut child = cmd.spawn().expect("cannot start sitl/mock_vehicle.py");
        let mut line = String::new();
        let stdout = child.stdout.take().expect("piped stdout");
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("reading the mock's READY line");
        let parts: Vec<&str> = line.split_whitespace().collect();
        assert!(
            parts.len() == 3 && parts[0] == "READY",
            "mock_vehicle.py {flags:?} did not print READY but {line:?} (run with MAVPLAN_MOCK_VERBOSE=1)"
        );
        let url = match (transport, parts[1]) {
            (Transport::UdpOut, "udp") => format!("udpout:{}", parts[2]),
            (Transport::UdpIn, "udp-send") => format!("udpin:{}", parts[2]),
            (Transport::Tcp, "tcp") => format!("tcpout:{}", parts[2]),
            (Transport::TcpIn, "tcp-connect") => format!("tcpin:{}", parts[2]),
            (Transport::Serial, "pty") => format!("serial:{}:57600", parts[2]),
            other => panic!("unexpected READY transport {other:?}"),
        };
        Mock { child, url, dir }
    }

    /// A mavplan link session to this mock on a single-threaded runtime of its own, for
    /// benchmarks that time one transfer after another on one connection.
    pub fn session(&self) -> (tokio::runtime::Runtime, mavplan::link::Session) {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("a tokio runtime");
        let session = runtime
            .block_on(mavplan::link::Session::connect(
                &self.url,
                &mavplan::link::LinkOptions::default(),
            ))
            .expect("mavplan cannot reach the mock");
        (runtime, session)
    }

    /// The mock's protocol log so far (the mock must have been started with
    /// [`Mock::start_logged`]).
    pub fn log(&self) -> String {
        std::fs::read_to_string(self.dir.path().join("mock.log")).expect("the mock's log")
    }

    /// The mission the mock holds now, as it stored it (the mock must have a store).
    pub fn stored(&self) -> Vec<StoredItem> {
        let text =
            std::fs::read_to_string(self.dir.path().join("store.json")).expect("the mock's store");
        serde_json::from_str(&text).expect("the mock's store is a JSON list of items")
    }
}

impl Mock {
    /// The fence (`"fence"`) or rally points (`"rally"`) the mock holds now, as it stored them
    /// (`store.fence.json`, `store.rally.json` beside the mission's store).
    pub fn stored_list(&self, list: &str) -> Vec<StoredItem> {
        let path = self.dir.path().join(format!("store.{list}.json"));
        let text = std::fs::read_to_string(&path).expect("the mock's store of that list");
        serde_json::from_str(&text).expect("the mock's store is a JSON list of items")
    }
}

impl Drop for Mock {
    fn drop(&mut self) {
        // Killed at once; `--exit-on-stdin-eof` is for when the test process dies instead and
        // this never runs.
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A TCP port on 127.0.0.1 that was free a moment ago, for mavplan to listen on (`tcpin:`).
pub fn free_tcp_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").expect("a free loopback port");
    listener.local_addr().expect("its address").port()
}

/// Write `m` as the mock's JSON store format to `path`.
pub fn write_store(path: &Path, m: &Mission) {
    let items: Vec<StoredItem> = m
        .items
        .iter()
        .enumerate()
        .map(|(i, it)| StoredItem::from_item(i, it))
        .collect();
    std::fs::write(path, serde_json::to_string_pretty(&items).unwrap())
        .expect("writing the preload file");
}

/// A plane's mission with a landing at [`ZURICH`], for the mock playing a plane
/// (`--vehicle plane`): home, NAV_TAKEOFF (pitch 15°), DO_CHANGE_SPEED (airspeed 18 m/s),
/// three NAV_WAYPOINTs, DO_LAND_START (frame 2, no position), the approach NAV_WAYPOINT and
/// NAV_LAND on the ground 3.5 m below home, every yaw NaN. Indices: [`PLANE_SPEED`],
/// [`PLANE_LAND_START`], [`PLANE_LAND`].
pub fn plane_mission_with_landing() -> Mission {
    let (lat, lon) = (e7(ZURICH.lat_deg), e7(ZURICH.lon_deg));
    let yaw = [0.0, 0.0, 0.0, NAN];
    Mission {
        vehicle: Vehicle::Plane,
        fence: Default::default(),
        rally: Vec::new(),
        items: vec![
            MissionItem {
                current: true,
                ..MissionItem::new(16, 0, [0.0; 4], lat, lon, ZURICH.alt_m as f32)
            },
            MissionItem::new(22, 3, [15.0, 0.0, 0.0, NAN], 0, 0, 30.0),
            MissionItem::new(178, 2, [0.0, 18.0, -1.0, 0.0], 0, 0, 0.0),
            MissionItem::new(16, 3, yaw, lat + 40_000, lon + 10_000, 80.25),
            MissionItem::new(16, 3, yaw, lat + 60_000, lon + 50_000, 95.5),
            MissionItem::new(16, 3, yaw, lat + 20_000, lon + 60_000, 60.0),
            MissionItem::new(189, 2, [0.0; 4], 0, 0, 0.0),
            MissionItem::new(16, 3, yaw, lat + 27_000, lon, 30.0),
            MissionItem::new(21, 3, yaw, lat, lon, -3.5),
        ],
    }
}

/// The DO_CHANGE_SPEED of [`plane_mission_with_landing`].
pub const PLANE_SPEED: usize = 2;
/// The DO_LAND_START of [`plane_mission_with_landing`].
pub const PLANE_LAND_START: usize = 6;
/// The NAV_LAND of [`plane_mission_with_landing`].
pub const PLANE_LAND: usize = 8;

/// Link options for a test against the mock: `timeout_ms` per answer, `retries` tries more, and
/// 3 s to connect.
pub fn opts(timeout_ms: u64, retries: u32) -> LinkOptions {
    LinkOptions {
        timeout: std::time::Duration::from_millis(timeout_ms),
        retries,
        connect_timeout: std::time::Duration::from_secs(3),
        ..LinkOptions::default()
    }
}

/// Check, independently of `link::verify`, that the mock stored exactly `m` the way ArduPilot
/// stores it: commands, plain frames, positions, centimetre altitudes, params (NaN as 0).
pub fn assert_stored(stored: &[StoredItem], m: &Mission) {
    assert_eq!(stored.len(), m.items.len(), "stored item count");
    for (k, (s, it)) in stored.iter().zip(&m.items).enumerate().skip(1) {
        assert_eq!(s.command, it.command, "item {k} command");
        let positioned = !matches!(it.command, cmd::NAV_RETURN_TO_LAUNCH | cmd::DO_CHANGE_SPEED);
        if positioned {
            let plain = match it.frame {
                6 => 3,
                11 => 10,
                5 => 0,
                f => f,
            };
            assert_eq!(s.frame, plain, "item {k} frame");
            assert_eq!(
                (s.x, s.y),
                (i64::from(it.lat_e7), i64::from(it.lon_e7)),
                "item {k} position"
            );
            assert!(
                (s.z - f64::from(it.alt_m)).abs() < 0.0101,
                "item {k} altitude {} vs {}",
                s.z,
                it.alt_m
            );
        }
        let sent = it
            .params
            .map(|p| if p.is_nan() { 0.0 } else { f64::from(p) });
        assert_eq!(
            [s.param1, s.param2, s.param3, s.param4],
            sent,
            "item {k} params"
        );
    }
}

/// `--home LAT,LON,ALT` of `p`'s home: the vehicle stands where the mission takes off.
pub fn home_flag(p: &mavplan::pipeline::Planned) -> String {
    format!("{},{},{}", p.home.lat_deg, p.home.lon_deg, p.home.alt_m)
}

/// The flying mock's flags: flying, standing at `home`, simulated time 50× faster, a position
/// estimate after 2 s; then `flags` (a later flag wins: `--speedup 100` overrides).
pub fn flying<'a>(home: &'a str, flags: &[&'a str]) -> Vec<&'a str> {
    let mut all = vec![
        "--fly",
        "--speedup",
        "50",
        "--ekf-delay",
        "2",
        "--home",
        home,
    ];
    all.extend_from_slice(flags);
    all
}
