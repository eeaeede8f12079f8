//! Terrain models through `terrain::load`, on DEM files written here whose heights are known
//! functions of latitude and longitude (or of the map point), so every answer is checked
//! against an independent formula.

use std::path::{Path, PathBuf};

use mavplan::geo::MapFrame;
use mavplan::risk::Shape;
use mavplan::terrain::{load, BumpSpec, Terrain, TerrainError, TerrainSpec};
use mavplan_testkit::dem::write_hgt;
use mavplan_testkit::zurich;

mod esri;
mod geotiff;
mod srtm;
mod tin;

fn file_spec(file: &str) -> TerrainSpec {
    TerrainSpec {
        file: Some(file.into()),
        ..TerrainSpec::default()
    }
}

fn open(dir: &Path, file: &str, frame: &MapFrame) -> Box<dyn Terrain> {
    load(&file_spec(file), frame, 488.0, dir).unwrap_or_else(|e| panic!("{e}"))
}

fn open_err(dir: &Path, file: &str, frame: &MapFrame) -> TerrainError {
    match load(&file_spec(file), frame, 488.0, dir) {
        Ok(t) => panic!("{file} loaded as {}", t.describe()),
        Err(e) => e,
    }
}

/// The map point (metres) of a latitude and longitude.
fn at(frame: &MapFrame, lat: f64, lon: f64) -> (f64, f64) {
    frame.local.latlon_to_map(lat, lon)
}

/// The plane h = 500 + 1200 (lat − 47) + 2400 (lon − 8) m, which a 3″ tile at N47E008 or
/// N47E009 holds exactly in whole metres.
fn plane(lat: f64, lon: f64) -> f64 {
    500.0 + 1200.0 * (lat - 47.0) + 2400.0 * (lon - 8.0)
}

fn plane_tile(dir: &Path, lon0: i32) -> PathBuf {
    let name = format!("N47E{lon0:03}.hgt");
    let east = 2400 * (lon0 - 8) as usize;
    write_hgt(dir, &name, 1201, |r, c| {
        (500 + (1200 - r) + east + 2 * c) as i16
    })
}

fn assert_plane(
    t: &dyn Terrain,
    frame: &MapFrame,
    points: &[(f64, f64)],
    f: impl Fn(f64, f64) -> f64,
) {
    for &(e, n) in points {
        let (lat, lon) = frame.local.map_to_latlon(e, n);
        let h = t.height_m(e, n).unwrap_or_else(|err| panic!("{err}"));
        assert!(
            (h - f(lat, lon)).abs() < 1e-6,
            "({e}, {n}) lat {lat} lon {lon}: {h} vs {}",
            f(lat, lon)
        );
    }
}

fn spread(half_m: f64, k: usize) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for i in 0..k {
        for j in 0..k {
            let s = |t: usize| -half_m + 2.0 * half_m * (t as f64 + 0.37) / k as f64;
            v.push((s(i), s(j)));
        }
    }
    v
}

/// `n` map points spread over lat0..lat0 + dlat, lon0..lon0 + dlon: latitudes in order,
/// longitudes shuffled by striding `stride` (coprime to `n`).
fn spread_latlon(
    frame: &MapFrame,
    (lat0, dlat): (f64, f64),
    (lon0, dlon): (f64, f64),
    n: usize,
    stride: usize,
) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let lat = lat0 + dlat * i as f64 / n as f64;
            let lon = lon0 + dlon * ((i * stride) % n) as f64 / n as f64;
            at(frame, lat, lon)
        })
        .collect()
}

/// Panics unless `t` says the map point `(e, n)` is not covered.
fn assert_not_covered(t: &dyn Terrain, (e, n): (f64, f64)) {
    let got = t.height_m(e, n);
    assert!(
        matches!(got, Err(TerrainError::NotCovered { .. })),
        "({e}, {n}): {got:?}"
    );
}

fn file_message(e: TerrainError) -> (PathBuf, String) {
    match e {
        TerrainError::File { path, message } => (path, message),
        other => panic!("not a file error: {other:?}"),
    }
}

fn bump(center: [f64; 2], a: f64, b: f64, c: f64, d: f64) -> BumpSpec {
    BumpSpec {
        center,
        a,
        b,
        c,
        d,
        rotation_deg: 0.0,
        shape: Shape::Rational,
    }
}

#[test]
fn bumps_add_on_top_of_a_file_and_of_flat_ground() {
    let dir = tempfile::tempdir().unwrap();
    plane_tile(dir.path(), 8);
    let f = zurich(100.0);
    let spec = TerrainSpec {
        file: Some("N47E008.hgt".into()),
        bump: vec![bump([1.0, -2.0], 3.0, 2.0, 0.5, 0.25)],
        ..TerrainSpec::default()
    };
    let t = load(&spec, &f, 488.0, dir.path()).unwrap();
    assert_eq!(t.describe(), "SRTM N47E008.hgt + 1 analytic bumps");
    // At (250 m, -100 m) = (2.5, -1) map units: u = 1.5, v = 1; bump = 3 / (2 + 0.5·2.25 + 0.25)
    // map units = 100 · 3 / 3.375 m.
    let (lat, lon) = f.local.map_to_latlon(250.0, -100.0);
    let want = plane(lat, lon) + 100.0 * 3.0 / 3.375;
    assert!((t.height_m(250.0, -100.0).unwrap() - want).abs() < 1e-6);

    let flat = load(&TerrainSpec::default(), &f, 488.0, dir.path()).unwrap();
    assert_eq!(flat.describe(), "flat at 488.0 m AMSL");
    assert_eq!(flat.height_m(-12_345.0, 6_789.0).unwrap(), 488.0);
    let hill = TerrainSpec {
        bump: vec![bump([0.0, 0.0], 1.0, 4.0, 1.0, 1.0)],
        ..TerrainSpec::default()
    };
    let t = load(&hill, &f, 488.0, dir.path()).unwrap();
    assert!((t.height_m(0.0, 0.0).unwrap() - (488.0 + 25.0)).abs() < 1e-9);
}

#[test]
fn spec_mistakes_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
    let spec: TerrainSpec = toml::from_str("file = \"a.hgt\"\nfiles = [\"b.hgt\"]").unwrap();
    match load(&spec, &f, 488.0, dir.path()) {
        Err(TerrainError::Spec { key, message }) => {
            assert_eq!(key, "terrain.files");
            assert!(message.contains("not both"));
        }
        other => panic!("{:?}", other.err()),
    }
    for (b, key) in [
        (bump([0.0, 0.0], 1.0, 0.0, 1.0, 1.0), "terrain.bump[1].b"),
        (bump([0.0, 0.0], 1.0, 1.0, -1.0, 1.0), "terrain.bump[1].c"),
        (
            bump([0.0, f64::NAN], 1.0, 1.0, 1.0, 1.0),
            "terrain.bump[1].center",
        ),
    ] {
        let spec = TerrainSpec {
            bump: vec![bump([0.0, 0.0], 1.0, 1.0, 1.0, 1.0), b],
            ..TerrainSpec::default()
        };
        let err = load(&spec, &f, 488.0, dir.path()).err().unwrap();
        assert!(err.to_string().starts_with(&format!("{key}: ")), "{err}");
    }
    let listed: TerrainSpec = toml::from_str("files = [\"pts.csv\"]").unwrap();
    std::fs::write(dir.path().join("pts.csv"), "east_m,north_m,alt_m\n").unwrap();
    let (_, msg) = file_message(load(&listed, &f, 488.0, dir.path()).err().unwrap());
    assert!(msg.contains("give it alone as `file`"), "{msg}");
}
