//! The grid DEM readers (`srtm`, `asc`, `geotiff` in `mavplan::terrain`): any bytes give a grid
//! or an error message, never a panic or an abort; heights asked of a grid that loaded, at
//! random points, on its nodes and edges and outside it, are finite, lie within the range of
//! its samples (bilinear interpolation is a convex combination) where the samples are known,
//! and are refused as outside only outside the grid's bounds.

use std::io::Cursor;

use mavplan::geo::Geodetic;
use mavplan::terrain::grid::{GeoGrid, GridTerrain, Miss, Sample, Surface};
use mavplan::terrain::{asc, geotiff, srtm, Terrain, TerrainError};

use crate::frame::map_frame;
use crate::rng::SplitMix64;

/// Random queries per loaded grid (besides its corners, edges and outside points).
const QUERIES: usize = 48;

/// Check an SRTM tile built from `data`: byte 0 and 1 pick the south-west corner, byte 2 says
/// whether to cut the tile short (by bytes 3–4), and the rest is a pattern repeated over the
/// 1201² big-endian samples, so that small inputs reach every sample value, voids and
/// the size check. The first 24 bytes are also tried as a tile name.
pub fn check_srtm(data: &[u8]) {
    let name = String::from_utf8_lossy(&data[..data.len().min(24)]);
    if let Some((lat, lon)) = srtm::corner_of_name(&name) {
        assert!(
            (-90..=89).contains(&lat) && (-180..=179).contains(&lon),
            "`{name}` gives the corner ({lat}, {lon})"
        );
    }
    let byte = |i: usize| data.get(i).copied().unwrap_or(0);
    let corner = (
        i32::from(byte(0)) % 180 - 90,
        (i32::from(byte(1)) * 360 / 256) - 180,
    );
    let full = 1201 * 1201 * 2;
    let len = if byte(2) & 1 == 1 {
        full - usize::from(u16::from_le_bytes([byte(3), byte(4)])) - 1
    } else {
        full
    };
    let pattern = data.get(5..).filter(|p| !p.is_empty()).unwrap_or(&[0, 0]);
    // Whole copies of the pattern (memcpy: a byte loop would dominate the fuzzer's time).
    let mut bytes = Vec::with_capacity(len + pattern.len());
    while bytes.len() < len {
        bytes.extend_from_slice(pattern);
    }
    bytes.truncate(len);
    match srtm::parse_hgt("fuzz.hgt", corner, &bytes) {
        Ok(grid) => {
            assert_eq!(len, full, "a tile of {len} bytes was read");
            // The samples are the pattern's big-endian pairs at both phases (an odd pattern
            // shifts by a byte each copy): their range, voids left out, found independently.
            let twice: Vec<u8> = pattern.iter().chain(pattern).copied().collect();
            let range = twice
                .chunks_exact(2)
                .map(|b| i16::from_be_bytes([b[0], b[1]]))
                .filter(|&v| v != srtm::VOID)
                .map(f64::from)
                .fold(None, |r: Option<(f64, f64)>, v| {
                    Some(r.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
                });
            check_nodes(&grid, range, data);
            check_surface(Box::new(grid), range, data);
        }
        Err(m) => {
            assert!(len != full, "a full-size tile was refused: {m}");
            assert!(
                m.contains("bytes"),
                "the size message does not say the size: {m}"
            );
        }
    }
}

/// Check the ESRI ASCII grid text in `data` (as UTF-8, invalid bytes replaced).
pub fn check_asc(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match asc::parse_asc(&text, "ESRI grid fuzz.asc".into()) {
        Ok(grid) => check_grid(grid, data),
        Err(m) => assert!(!m.trim().is_empty(), "an error without a message"),
    }
}

/// Check the GeoTIFF in `data`.
pub fn check_geotiff(data: &[u8]) {
    match geotiff::decode(Cursor::new(data), "GeoTIFF fuzz.tif".into()) {
        Ok(surface) => check_surface(surface, None, data),
        Err(m) => assert!(!m.trim().is_empty(), "an error without a message"),
    }
}

/// The least and greatest sample of a grid that is not a void, if any.
fn sample_range<T: Sample>(grid: &GeoGrid<T>) -> Option<(f64, f64)> {
    let at = grid.lattice();
    let mut range: Option<(f64, f64)> = None;
    for r in 0..at.nrows {
        for c in 0..at.ncols {
            if let Some(v) = grid.sample(r, c) {
                let (lo, hi) = range.unwrap_or((v, v));
                range = Some((lo.min(v), hi.max(v)));
            }
        }
    }
    range
}

/// The checks of a grid whose samples are known: its nodes answer with their own sample (or a
/// void), and every height lies within the samples' range.
pub fn check_grid<T: Sample>(grid: GeoGrid<T>, data: &[u8]) {
    let range = sample_range(&grid);
    check_nodes(&grid, range, data);
    check_surface(Box::new(grid), range, data);
}

/// A few random nodes of `grid` answer with their own sample (`range` being the samples').
fn check_nodes<T: Sample>(grid: &GeoGrid<T>, range: Option<(f64, f64)>, data: &[u8]) {
    let at = *grid.lattice();
    let mut picks = SplitMix64::from_bytes(data);
    for _ in 0..8 {
        let r = (picks.next_u64() % at.nrows as u64) as usize;
        let c = (picks.next_u64() % at.ncols as u64) as usize;
        let lat = at.lat_north - r as f64 * at.dlat;
        let lon = at.lon_west + c as f64 * at.dlon;
        let got = grid.lookup(lat, lon);
        if let (Some(v), Ok(h), Some((lo, hi))) = (grid.sample(r, c), &got, range) {
            // The node's degrees carry rounding, a fraction of a cell that weighs in the
            // neighbours; at most the samples' spread per cell of it.
            let cells = 8.0 * f64::EPSILON * (lat.abs() + lon.abs() + 1.0) / at.dlat.min(at.dlon);
            let tol = cells * (hi - lo) + 1e-9 * v.abs().max(1.0);
            assert!(
                (h - v).abs() <= tol,
                "the node ({r}, {c}) at ({lat}, {lon}) holds {v} but reads {h}"
            );
        }
        assert!(got != Err(Miss::Outside), "node ({r}, {c}) is outside");
    }
}

/// Whether `h` lies in `range`, up to rounding.
fn within(h: f64, (lo, hi): (f64, f64)) -> bool {
    let tol = 1e-9 * lo.abs().max(hi.abs()).max(1.0);
    h >= lo - tol && h <= hi + tol
}

/// The checks of any lat/lon surface, `range` being its samples' range when known.
pub fn check_surface(s: Box<dyn Surface>, range: Option<(f64, f64)>, data: &[u8]) {
    let b = s.bounds();
    for v in [b.south, b.north, b.west, b.east] {
        assert!(v.is_finite(), "bounds {b:?}");
    }
    assert!(b.south <= b.north && b.west <= b.east, "bounds {b:?}");
    let _ = s.name();
    let mut picks = SplitMix64::from_bytes(data);
    let mut points = vec![
        (b.south, b.west),
        (b.south, b.east),
        (b.north, b.west),
        (b.north, b.east),
        (0.5 * (b.south + b.north), 0.5 * (b.west + b.east)),
    ];
    for _ in 0..QUERIES {
        points.push((
            picks.uniform(b.south, b.north),
            picks.uniform(b.west, b.east),
        ));
    }
    for (lat, lon) in points.clone() {
        let inside = b.contains(lat, lon);
        match s.lookup(lat, lon) {
            Ok(h) => {
                assert!(h.is_finite(), "height {h} at ({lat}, {lon})");
                if let Some(r) = range {
                    assert!(within(h, r), "height {h} at ({lat}, {lon}) outside {r:?}");
                }
                assert!(inside, "a height {h} at ({lat}, {lon}) outside {b:?}");
            }
            Err(Miss::Outside) => assert!(!inside, "({lat}, {lon}) in {b:?} is outside"),
            Err(Miss::Void) => assert!(inside, "a void at ({lat}, {lon}) outside {b:?}"),
            Err(Miss::Failed(e)) => panic!("an in-memory grid failed: {e}"),
        }
    }
    // Outside and not numbers.
    let span = (b.north - b.south).max(b.east - b.west).max(1e-6);
    for (lat, lon) in [
        (b.north + span, b.west),
        (b.south - span, b.east),
        (b.south, b.west - span),
        (b.north, b.east + span),
        (f64::NAN, b.west),
        (b.south, f64::NAN),
        (f64::INFINITY, f64::NEG_INFINITY),
        (1e300, -1e300),
    ] {
        let got = s.lookup(lat, lon);
        if !b.contains(lat, lon) {
            assert_eq!(got, Err(Miss::Outside), "({lat}, {lon}) outside {b:?}");
        }
    }
    // The grid under a mission map whose origin is near the grid's middle: heights in metres.
    let (lat0, lon0) = points[4];
    if lat0.abs() <= 89.0 && (-180.0..=180.0).contains(&lon0) {
        check_under_map(s, range, lat0, lon0, &mut picks);
    }
}

fn check_under_map(
    s: Box<dyn Surface>,
    range: Option<(f64, f64)>,
    lat0: f64,
    lon0: f64,
    picks: &mut SplitMix64,
) {
    let origin = Geodetic {
        lat_deg: lat0,
        lon_deg: lon0,
        alt_m: 0.0,
    };
    let frame = map_frame(origin, 1.0);
    let terrain = GridTerrain::new(&frame, vec![s], "fuzzed grid".into());
    let _ = terrain.describe();
    for k in 0..16 {
        let scale = 10f64.powi(k % 8);
        let (e, n) = (picks.uniform(-scale, scale), picks.uniform(-scale, scale));
        match terrain.height_m(e, n) {
            Ok(h) => {
                assert!(h.is_finite(), "height {h} at {e} m east, {n} m north");
                if let Some(r) = range {
                    assert!(within(h, r), "height {h} at {e}, {n} outside {r:?}");
                }
            }
            Err(TerrainError::NotCovered { .. } | TerrainError::Void { .. }) => {}
            Err(other) => panic!("unexpected terrain error: {other}"),
        }
    }
}
