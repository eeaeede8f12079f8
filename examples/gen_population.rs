//! Generate the example population raster shipped in `missions/risk/`: a synthetic density of
//! people per km² over the shipped DEM's area round the Zurich origin (lat 47.397742,
//! lon 8.545594), for the third-party ground risk of a flight (`[[risk_map]]`,
//! `missions/zurich-population.toml`). It models
//!
//! - four settlements, each a 2D Gaussian of people per km² (a town of 7000/km² on the route's
//!   chord, one of 4500/km² to the north-west, a suburb of 3000/km² to the south-east, a
//!   village of 1500/km² to the north-east);
//! - two roads with ribbon development (200/km², about 150 m wide) joining them;
//! - a rural background of 40/km²;
//! - a lake whose cells are NODATA (no one lives there: the planner counts them as 0).
//!
//! written as `zurich-population.asc`: an ESRI ASCII grid of 120 × 100 cells of 3″ (about
//! 63 m × 93 m) with the DEM's extent (lon 8.495833..8.595833, lat 47.356111..47.439444),
//! densities to 1 person/km². The output is deterministic. Run:
//! `cargo run --release --example gen_population [-- OUT_DIR]` (default `missions/risk`); it
//! reloads the file through the mission-file reader's grid reader and prints its range.

use std::fmt::Write as _;
use std::path::PathBuf;

const LAT0: f64 = 47.397742;
const LON0: f64 = 8.545594;
const NCOLS: usize = 120;
const NROWS: usize = 100;
/// 3″ cells, the south-west corner that of the shipped DEM (8° 29′ 45″ E, 47° 21′ 22″ N).
const CELL_DEG: f64 = 3.0 / 3600.0;
const WEST_DEG: f64 = (8.0 * 3600.0 + 29.0 * 60.0 + 45.0) / 3600.0;
const SOUTH_DEG: f64 = (47.0 * 3600.0 + 21.0 * 60.0 + 22.0) / 3600.0;
const NODATA: f64 = -9999.0;

/// Metres east, north of the origin (equirectangular: the map only has to look right).
fn metres(lat: f64, lon: f64) -> (f64, f64) {
    let k = std::f64::consts::PI / 180.0 * 6_371_000.0;
    ((lon - LON0) * k * LAT0.to_radians().cos(), (lat - LAT0) * k)
}

/// Settlements: east, north (m), peak people per km², σ (m).
const TOWNS: [(f64, f64, f64, f64); 4] = [
    (-300.0, 200.0, 7000.0, 650.0),
    (-2200.0, 1800.0, 4500.0, 550.0),
    (1700.0, -1500.0, 3000.0, 500.0),
    (2400.0, 1300.0, 1500.0, 350.0),
];

/// Roads: polylines (m) with ribbon development.
const ROADS: [&[(f64, f64)]; 2] = [
    &[(-2200.0, 1800.0), (-300.0, 200.0), (1700.0, -1500.0)],
    &[(-300.0, 200.0), (2400.0, 1300.0), (3800.0, 1500.0)],
];

/// Distance (m) from p to the segment a–b.
fn to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

/// People per km² at (east, north) metres, or `None` on the lake.
fn density(e: f64, n: f64) -> Option<f64> {
    // An elliptical lake south-west of the origin, its long axis north-west.
    let (u, v) = (
        0.6 * (e + 1500.0) - 0.8 * (n + 2300.0),
        0.8 * (e + 1500.0) + 0.6 * (n + 2300.0),
    );
    if (u / 900.0).powi(2) + (v / 350.0).powi(2) < 1.0 {
        return None;
    }
    let mut d = 40.0;
    for (x, y, peak, sigma) in TOWNS {
        let r2 = (e - x).powi(2) + (n - y).powi(2);
        d += peak * (-0.5 * r2 / (sigma * sigma)).exp();
    }
    for road in ROADS {
        let dist = road
            .windows(2)
            .map(|w| to_segment((e, n), w[0], w[1]))
            .fold(f64::INFINITY, f64::min);
        d += 200.0 * (-0.5 * (dist / 60.0).powi(2)).exp();
    }
    Some(d)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("missions/risk"));
    std::fs::create_dir_all(&out)?;
    let mut text = String::new();
    writeln!(text, "ncols {NCOLS}\nnrows {NROWS}")?;
    writeln!(text, "xllcorner {WEST_DEG:.12}\nyllcorner {SOUTH_DEG:.12}")?;
    writeln!(text, "cellsize {CELL_DEG:.15}\nNODATA_value {NODATA}")?;
    for r in 0..NROWS {
        // Row 0 is the northernmost; each value at its cell's centre.
        let lat = SOUTH_DEG + (NROWS - r) as f64 * CELL_DEG - 0.5 * CELL_DEG;
        let row: Vec<String> = (0..NCOLS)
            .map(|c| {
                let lon = WEST_DEG + (c as f64 + 0.5) * CELL_DEG;
                let (e, n) = metres(lat, lon);
                match density(e, n) {
                    Some(d) => format!("{d:.0}"),
                    None => format!("{NODATA}"),
                }
            })
            .collect();
        writeln!(text, "{}", row.join(" "))?;
    }
    let path = out.join("zurich-population.asc");
    std::fs::write(&path, &text)?;
    let grid = mavplan::terrain::asc::read_asc(&path)?;
    let (_, samples) = mavplan::terrain::grid::Surface::samples(&grid).ok_or("not a grid")?;
    let good: Vec<f64> = samples.iter().copied().filter(|v| !v.is_nan()).collect();
    let (lo, hi) = good
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    println!(
        "{}: {} bytes, {NCOLS} × {NROWS} cells, {} NODATA (lake), {lo:.0}..{hi:.0} people/km²",
        path.display(),
        std::fs::metadata(&path)?.len(),
        samples.len() - good.len()
    );
    Ok(())
}
