//! Generate the example DEM shipped in `missions/terrain/`: synthetic but real-looking relief
//! around the Zurich origin (lat 47.397742, lon 8.545594) — a valley running north-north-west
//! with its floor near 420 m, a ridge of about 700 m to the east and one of about 850 m to the
//! west, a few knolls, and fractal roughness — written as
//!
//! - `zurich-hills-1s.asc`: an ESRI ASCII grid of 360 × 300 cells of 1″ (lon 8.4958..8.5958,
//!   lat 47.3561..47.4394, about 7.5 km × 9.3 km), heights to 0.1 m;
//! - `zurich-spots.csv`: 400 scattered spot heights (`lat,lon,alt_m`) of the same relief
//!   within about 2 km of the origin, for the Delaunay (TIN) model.
//!
//! The output is deterministic. Run: `cargo run --release --example gen_dem [-- OUT_DIR]`
//! (default `missions/terrain`). It reloads both files through `mavplan::terrain::load` and
//! prints the height under the origin as a check.

use std::fmt::Write as _;
use std::path::PathBuf;

use mavplan::geo::{Geodetic, LocalFrame, MapFrame};
use mavplan::terrain::{load, TerrainSpec};

const LAT0: f64 = 47.397742;
const LON0: f64 = 8.545594;
/// The height the relief is given under the origin: the example missions' home altitude.
const HOME_ALT_M: f64 = 488.0;

/// Grid: whole arc-seconds, the origin near the middle.
const NCOLS: usize = 360;
const NROWS: usize = 300;
/// 8° 29′ 45″ E and 47° 21′ 22″ N, the south-west corner of the grid.
const WEST_ARCSEC: f64 = 8.0 * 3600.0 + 29.0 * 60.0 + 45.0;
const SOUTH_ARCSEC: f64 = 47.0 * 3600.0 + 21.0 * 60.0 + 22.0;

/// Metres east, north of the origin (equirectangular: the relief only has to look right).
fn metres(lat: f64, lon: f64) -> (f64, f64) {
    let k = std::f64::consts::PI / 180.0 * 6_371_000.0;
    ((lon - LON0) * k * LAT0.to_radians().cos(), (lat - LAT0) * k)
}

/// A hash of a lattice point to [−1, 1].
fn hash(i: i64, j: i64, seed: u64) -> f64 {
    let mut h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ seed.wrapping_mul(0x1656_67B1_9E37_79F9);
    h ^= h >> 31;
    h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    h ^= h >> 29;
    (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Smooth value noise at (x, y) in lattice units.
fn value_noise(x: f64, y: f64, seed: u64) -> f64 {
    let (i, j) = (x.floor(), y.floor());
    let (fx, fy) = (x - i, y - j);
    let s = |t: f64| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (s(fx), s(fy));
    let (i, j) = (i as i64, j as i64);
    let a = hash(i, j, seed) + sx * (hash(i + 1, j, seed) - hash(i, j, seed));
    let b = hash(i, j + 1, seed) + sx * (hash(i + 1, j + 1, seed) - hash(i, j + 1, seed));
    a + sy * (b - a)
}

/// The relief before it is lifted to put the origin at [`HOME_ALT_M`], metres.
fn relief(x: f64, y: f64) -> f64 {
    // Across-valley coordinate s (positive to the east-north-east) and along-valley t.
    let (nx, ny) = (0.8, 0.6);
    let (px, py) = (x + 600.0, y);
    let s = px * nx + py * ny;
    let t = -px * ny + py * nx;
    let gauss = |u: f64, w: f64| (-(u / w).powi(2)).exp();
    // Valley floor at 420 m, its flanks rising to the ridges.
    let mut h = 420.0 + 70.0 * (1.0 - gauss(s, 1200.0));
    // East ridge (~700 m), its crest waving along the valley.
    let east = 2300.0 + 250.0 * (t / 1700.0).sin();
    h += 220.0 * gauss(s - east, 900.0) * (1.0 + 0.15 * (t / 1100.0).cos());
    // West ridge (~850 m), steep to the valley, gentle behind.
    let west = -2900.0 + 180.0 * (t / 2300.0).cos();
    let w = if s > west { 600.0 } else { 1400.0 };
    h += 360.0 * gauss(s - west, w);
    // Knolls.
    for &(cx, cy, a, r) in &[
        (800.0, -1500.0, 90.0, 450.0),
        (-1300.0, 2600.0, 120.0, 600.0),
        (1900.0, 3200.0, 60.0, 380.0),
        (-200.0, -3600.0, 70.0, 500.0),
    ] {
        h += a * (-((x - cx).powi(2) + (y - cy).powi(2)) / (r * r)).exp();
    }
    // Fractal roughness: five octaves from 1.6 km down to 100 m.
    let (mut amp, mut wave) = (28.0, 1600.0);
    for octave in 0..5 {
        h += amp * value_noise(x / wave, y / wave, octave);
        amp *= 0.5;
        wave *= 0.5;
    }
    h
}

fn height(lat: f64, lon: f64) -> f64 {
    let (x, y) = metres(lat, lon);
    relief(x, y) - relief(0.0, 0.0) + HOME_ALT_M
}

fn write_asc(out: &std::path::Path) -> std::io::Result<PathBuf> {
    let cell = 1.0 / 3600.0;
    let (west, south) = (WEST_ARCSEC / 3600.0, SOUTH_ARCSEC / 3600.0);
    let mut s = String::with_capacity(NCOLS * NROWS * 6 + 200);
    writeln!(s, "ncols {NCOLS}").unwrap();
    writeln!(s, "nrows {NROWS}").unwrap();
    writeln!(s, "xllcorner {west:.12}").unwrap();
    writeln!(s, "yllcorner {south:.12}").unwrap();
    writeln!(s, "cellsize {cell:.15}").unwrap();
    writeln!(s, "NODATA_value -9999").unwrap();
    for r in 0..NROWS {
        // Row 0 is the northernmost; values sit at the cell centres.
        let lat = south + (NROWS - r) as f64 * cell - 0.5 * cell;
        let row: Vec<String> = (0..NCOLS)
            .map(|c| format!("{:.1}", height(lat, west + (c as f64 + 0.5) * cell)))
            .collect();
        s += &row.join(" ");
        s.push('\n');
    }
    let path = out.join("zurich-hills-1s.asc");
    std::fs::write(&path, s)?;
    Ok(path)
}

fn write_spots(out: &std::path::Path) -> std::io::Result<PathBuf> {
    let mut s = String::from(
        "# Spot heights of the zurich-hills relief (examples/gen_dem.rs), WGS-84\nlat,lon,alt_m\n",
    );
    let k = 180.0 / std::f64::consts::PI / 6_371_000.0;
    let mut seed = 0x5EED_u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    // The square's corners first, so the hull covers it, then a scatter inside.
    let corners = [
        (-2000.0, -2000.0),
        (2000.0, -2000.0),
        (2000.0, 2000.0),
        (-2000.0, 2000.0),
    ];
    let scatter: Vec<(f64, f64)> = (0..396)
        .map(|_| (4000.0 * next() - 2000.0, 4000.0 * next() - 2000.0))
        .collect();
    for (x, y) in corners.into_iter().chain(scatter) {
        let lat = LAT0 + y * k;
        let lon = LON0 + x * k / LAT0.to_radians().cos();
        writeln!(s, "{lat:.8},{lon:.8},{:.1}", height(lat, lon)).unwrap();
    }
    let path = out.join("zurich-spots.csv");
    std::fs::write(&path, s)?;
    Ok(path)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("missions/terrain"));
    std::fs::create_dir_all(&out)?;
    let frame = MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: LAT0,
            lon_deg: LON0,
            alt_m: HOME_ALT_M,
        }),
        unit_m: 1.0,
    };
    for path in [write_asc(&out)?, write_spots(&out)?] {
        let spec = TerrainSpec {
            file: Some(path.clone()),
            ..TerrainSpec::default()
        };
        let t = load(&spec, &frame, HOME_ALT_M, std::path::Path::new("."))?;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in -20..=20 {
            for j in -20..=20 {
                let h = t.height_m(90.0 * i as f64, 90.0 * j as f64)?;
                lo = lo.min(h);
                hi = hi.max(h);
            }
        }
        println!(
            "{}: {} bytes, {}; {:.1} m under the origin, {lo:.0}..{hi:.0} m within 1.8 km",
            path.display(),
            std::fs::metadata(&path)?.len(),
            t.describe(),
            t.height_m(0.0, 0.0)?
        );
    }
    Ok(())
}
