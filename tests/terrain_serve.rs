//! `mavplan terrain` against a vehicle played with pymavlink as ArduPilot asks for terrain
//! (tests/py/terrain_vehicle.py: AP_Terrain's block corners, its 2 s re-requests of what it
//! lacks, its filing of TERRAIN_DATA): a block inside the Zurich DEM arrives whole with the
//! DEM's heights where the vehicle reads them, a block over the DEM's edge arrives only where
//! the DEM covers it, and the summary counts what was served and refused.

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};

use mavplan::link::terrain::{data_point, grid_bitnum, place, point_latlon, Block};
use mavplan_testkit::mavproxy::free_udp_port;
use mavplan_testkit::{python, repo};
use serde_json::Value;

const ALL: u64 = (1 << 56) - 1;

#[test]
fn mavplan_terrain_serves_the_dem_where_the_vehicle_reads_it() {
    serves_where_the_vehicle_reads_it(&[repo().join("missions/zurich-dem.toml").into()]);
}

/// The same DEM given alone (`--terrain FILE`, no mission): the same heights.
#[test]
fn mavplan_terrain_serves_a_dem_without_a_mission() {
    serves_where_the_vehicle_reads_it(&[
        "--terrain".into(),
        repo().join("missions/terrain/zurich-hills-1s.asc").into(),
    ]);
}

/// `mavplan terrain SOURCE… --connect` against the Python vehicle asking for two blocks of
/// the Zurich DEM, every height checked against the mission's terrain model.
fn serves_where_the_vehicle_reads_it(source_args: &[std::ffi::OsString]) {
    let port = free_udp_port();
    let mut vehicle = Command::new(python())
        .arg(repo().join("tests/py/terrain_vehicle.py"))
        .args([&port.to_string(), "100", "47.397742,8.545594", "47.43,8.59"])
        .stdout(Stdio::piped())
        .spawn()
        .expect("the Python vehicle starts");
    let mut lines = BufReader::new(vehicle.stdout.take().unwrap());
    let mut ready = String::new();
    lines.read_line(&mut ready).unwrap();
    assert_eq!(ready.trim(), "READY");
    let mission = repo().join("missions/zurich-dem.toml");
    let server = Command::new(env!("CARGO_BIN_EXE_mavplan"))
        .arg("terrain")
        .args(source_args)
        .args(["--connect", &format!("udpout:127.0.0.1:{port}")])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut json = String::new();
    lines.read_to_string(&mut json).unwrap();
    assert!(vehicle.wait().unwrap().success());
    // Ctrl-C ends the serving with its summary.
    let killed = Command::new("kill")
        .args(["-INT", &server.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = server.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{stderr}");

    let spec = mavplan::spec::load(&mission).unwrap();
    let source = mavplan::pipeline::mission_heights(&spec).unwrap();
    let got: Value = serde_json::from_str(&json).expect("the vehicle's JSON");
    let blocks = got["blocks"].as_array().unwrap();
    let mut loaded = 0;
    for (k, b) in blocks.iter().enumerate() {
        let block = Block {
            lat_e7: b["lat"].as_i64().unwrap() as i32,
            lon_e7: b["lon"].as_i64().unwrap() as i32,
            spacing: 100,
        };
        let bitmap = b["bitmap"].as_u64().unwrap();
        loaded += bitmap.count_ones();
        let p = place(block).unwrap();
        for bit in 0..56u8 {
            let points: Vec<Option<f64>> = (0..16)
                .map(|i| {
                    let (x, y) = data_point(bit, i);
                    assert_eq!(grid_bitnum(x, y), bit);
                    let (lat, lon) = point_latlon(p, 100, x, y).unwrap();
                    source.height_amsl(lat, lon)
                })
                .collect();
            let covered = points.iter().all(Option::is_some);
            assert_eq!(bitmap & (1 << bit) != 0, covered, "block {k} bit {bit}");
            if covered {
                for (i, want) in points.iter().enumerate() {
                    let (x, y) = data_point(bit, i);
                    let h = &b["height"][x as usize][y as usize];
                    assert_eq!(
                        h.as_f64(),
                        Some(want.unwrap().round()),
                        "block {k} ({x}, {y})"
                    );
                }
            }
        }
        if k == 0 {
            assert_eq!(bitmap, ALL, "the block at home lies inside the DEM");
        } else {
            assert!(
                bitmap != 0 && bitmap != ALL,
                "the second block crosses the DEM's edge: {bitmap:#x}"
            );
        }
    }
    let refused = 112 - loaded;
    let line = stdout.lines().next().unwrap_or_default();
    let (served, rest) = line
        .strip_prefix("served ")
        .and_then(|l| l.split_once(" terrain blocks, "))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(served.parse::<u32>().unwrap() >= loaded, "{line}");
    assert_eq!(
        rest,
        format!(
            "{refused} refused (outside the DEM); the vehicle reports {refused} pending, {loaded} loaded"
        ),
        "{stdout}"
    );
    assert!(stdout.contains("(Outside)"), "{stdout}");
    assert!(stderr.contains("the vehicle asks for terrain"), "{stderr}");
}

/// What `mavplan terrain` cannot serve is refused before it connects, naming the file.
#[test]
fn mavplan_terrain_refuses_what_it_cannot_serve() {
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_mavplan"))
            .arg("terrain")
            .args(args)
            .args(["--connect", "udpout:127.0.0.1:9"])
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let spots = repo().join("missions/terrain/zurich-spots.csv");
    let (code, stderr) = run(&["--terrain", spots.to_str().unwrap()]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("zurich-spots.csv") && stderr.contains("point set"),
        "{stderr}"
    );
    let (code, stderr) = run(&[]);
    assert_eq!(code, Some(2), "{stderr}");
    let mission = repo().join("missions/zurich-dem.toml");
    let (code, stderr) = run(&[
        mission.to_str().unwrap(),
        "--terrain",
        spots.to_str().unwrap(),
    ]);
    assert_eq!(code, Some(2), "{stderr}");
}
