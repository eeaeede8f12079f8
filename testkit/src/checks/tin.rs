//! The point-file DEM reader (`mavplan::terrain::tin`): any text gives a triangulation or an
//! error message, never a panic; so do any point sets (near-collinear, repeated, tiny, huge).
//! A triangulation answers at each of its points with that point's height, and every height it
//! gives is finite and within the range of the points' heights (barycentric interpolation is a
//! convex combination).

use mavplan::terrain::tin::Tin;
use mavplan::terrain::{Terrain, TerrainError};

use crate::frame::zurich;
use crate::rng::SplitMix64;

/// Metres per map unit, picked by the input's first byte (for `east,north,alt_m` files).
const UNITS: [f64; 4] = [1.0, 100.0, 1e-3, 1e6];

/// Coordinate scales of the binary point mode: from sub-millimetre to beyond what the
/// triangulation accepts.
const SCALES: [f64; 8] = [1e-44, 1e-9, 1e-3, 1.0, 30.0, 1e4, 1e12, 1e60];

/// Check `data`: byte 0 chooses the mode. Even: the rest is point-file text (byte 0 also picks
/// the map unit). Odd: the rest is a binary point set, byte 1 picking the coordinate scale and
/// then 6 bytes per point (east, north, height as little-endian `i16`, height in metres).
pub fn check(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    if mode & 1 == 0 {
        check_text(rest, UNITS[usize::from(mode >> 1) % UNITS.len()]);
    } else {
        let Some((&scale, rest)) = rest.split_first() else {
            return;
        };
        let s = SCALES[usize::from(scale) % SCALES.len()];
        let points: Vec<[f64; 3]> = rest
            .chunks_exact(6)
            .map(|c| {
                let v = |i: usize| f64::from(i16::from_le_bytes([c[i], c[i + 1]]));
                [v(0) * s, v(2) * s, v(4)]
            })
            .collect();
        check_points(&points, data);
    }
}

/// Parse point-file text and query the triangulation over the box of the numbers it holds.
pub fn check_text(bytes: &[u8], unit_m: f64) {
    let text = String::from_utf8_lossy(bytes);
    let f = zurich(unit_m);
    let tin = match Tin::parse(&text, "TIN fuzz.csv".into(), &f) {
        Ok(tin) => tin,
        Err(m) => {
            assert!(!m.trim().is_empty(), "an error without a message");
            return;
        }
    };
    assert!(tin.len() >= 3, "a triangulation of {} points", tin.len());
    // The numbers of the text bound the points (as metres or map units) and their heights.
    let numbers: Vec<f64> = text
        .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter_map(|t| t.parse::<f64>().ok())
        .filter(|v| v.is_finite())
        .collect();
    let lo = numbers.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = numbers.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let reach = lo.abs().max(hi.abs()) * unit_m.max(1.0);
    let mut picks = SplitMix64::from_bytes(bytes);
    for _ in 0..32 {
        let (e, n) = (picks.uniform(-reach, reach), picks.uniform(-reach, reach));
        if let Ok(h) = tin.height_m(e, n) {
            assert!(h.is_finite(), "height {h} at {e}, {n}");
            assert!(
                h >= lo - 1e-6 * reach.max(1.0) && h <= hi + 1e-6 * reach.max(1.0),
                "height {h} at {e}, {n} is beyond every number in the file ({lo}..{hi})"
            );
        }
    }
    let _ = tin.describe();
}

/// Triangulate `points` (metres, heights in metres) and query it at its points, between them
/// and around them.
pub fn check_points(points: &[[f64; 3]], data: &[u8]) {
    let f = zurich(1.0);
    let tin = match Tin::new("TIN fuzz".into(), &f, points, |i| format!("point {i}")) {
        Ok(tin) => tin,
        Err(m) => {
            assert!(!m.trim().is_empty(), "an error without a message");
            return;
        }
    };
    let _ = tin.describe();
    let lo = points.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
    let hi = points
        .iter()
        .map(|p| p[2])
        .fold(f64::NEG_INFINITY, f64::max);
    // Barycentric weights carry rounding (the reader allows 1e-6 before it treats a triangle
    // as a sliver).
    let tol = 2e-6 * (hi - lo) + 1e-9 * lo.abs().max(hi.abs()).max(1.0);
    let check_height = |e: f64, n: f64, what: &str| match tin.height_m(e, n) {
        Ok(h) => {
            assert!(h.is_finite(), "{what}: height {h} at ({e}, {n})");
            assert!(
                h >= lo - tol && h <= hi + tol,
                "{what}: height {h} at ({e}, {n}) is outside the points' heights {lo}..{hi}"
            );
        }
        Err(TerrainError::NotCovered { .. }) => {}
        Err(other) => panic!("{what}: unexpected error at ({e}, {n}): {other}"),
    };
    for (i, p) in points.iter().enumerate() {
        match tin.height_m(p[0], p[1]) {
            Ok(h) => assert_eq!(h, p[2], "point {i} at ({}, {}) reads {h}", p[0], p[1]),
            Err(e) => panic!("point {i} at ({}, {}) has no height: {e}", p[0], p[1]),
        }
    }
    for w in points.windows(2) {
        check_height(
            0.5 * (w[0][0] + w[1][0]),
            0.5 * (w[0][1] + w[1][1]),
            "midpoint",
        );
    }
    for w in points.windows(3) {
        let c = |k: usize| (w[0][k] + w[1][k] + w[2][k]) / 3.0;
        check_height(c(0), c(1), "centroid");
    }
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in points {
        (x0, x1, y0, y1) = (x0.min(p[0]), x1.max(p[0]), y0.min(p[1]), y1.max(p[1]));
    }
    let mut picks = SplitMix64::from_bytes(data);
    for _ in 0..32 {
        check_height(picks.uniform(x0, x1), picks.uniform(y0, y1), "random");
    }
    let span = (x1 - x0).max(y1 - y0);
    for (e, n) in [
        (x1 + span + 1.0, y0),
        (x0 - span - 1.0, y1),
        (x0, y1 + span + 1.0),
        (f64::NAN, y0),
        (1e300, -1e300),
        (f64::INFINITY, 0.0),
    ] {
        assert!(
            matches!(tin.height_m(e, n), Err(TerrainError::NotCovered { .. })),
            "({e}, {n}) lies outside the points' box and must not be covered"
        );
    }
}
