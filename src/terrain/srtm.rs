//! SRTM `.hgt` tiles: a square grid of big-endian `i16` heights in metres, 1201² samples
//! (3″) or 3601² (1″), rows from north to south, void = −32768, named by the south-west
//! corner (`N47E008.hgt` covers 47°..48° N, 8°..9° E, its edges shared with the neighbours).

use std::path::Path;

use super::grid::{Deferred, GeoGrid, LatLonBox, Lattice, Surface};
use super::{file_error, read_error, TerrainError};

/// The SRTM void value.
pub const VOID: i16 = -32768;

/// Samples per side of the tile sizes that exist: 3″ (1201) and 1″ (3601).
const SIDES: [usize; 2] = [1201, 3601];

/// The south-west corner (lat, lon in whole degrees) named by an SRTM file name such as
/// `N47E008.hgt`, `s33w071.hgt` or `N47E008.SRTMGL1.hgt`; `None` when the name is not one.
pub fn corner_of_name(file_name: &str) -> Option<(i32, i32)> {
    let b = file_name.as_bytes();
    if b.len() < 7 || (b.len() > 7 && b[7] != b'.') {
        return None;
    }
    let digits = |s: &[u8]| -> Option<i32> {
        s.iter().try_fold(0i32, |acc, &c| {
            c.is_ascii_digit().then(|| acc * 10 + i32::from(c - b'0'))
        })
    };
    let lat = digits(&b[1..3])?;
    let lon = digits(&b[4..7])?;
    let lat = match b[0].to_ascii_uppercase() {
        b'N' if lat <= 89 => lat,
        b'S' if (1..=90).contains(&lat) => -lat,
        _ => return None,
    };
    let lon = match b[3].to_ascii_uppercase() {
        b'E' if lon <= 179 => lon,
        b'W' if (1..=180).contains(&lon) => -lon,
        _ => return None,
    };
    Some((lat, lon))
}

/// The tile side (1201 or 3601) of a file of `len` bytes.
pub fn side_of_len(len: u64) -> Option<usize> {
    SIDES.into_iter().find(|&s| (s * s * 2) as u64 == len)
}

fn size_message(len: u64) -> String {
    format!(
        "is {len} bytes, but an SRTM tile is {} bytes (1201×1201 samples, 3″) or {} bytes \
         (3601×3601, 1″): the file is truncated or not an SRTM .hgt tile (unzip .hgt.zip first)",
        1201 * 1201 * 2,
        3601 * 3601 * 2
    )
}

fn name_and_corner(path: &Path) -> Result<(String, (i32, i32)), TerrainError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let corner = corner_of_name(&name).ok_or_else(|| {
        file_error(
            path,
            format!(
                "`{name}` is not an SRTM tile name: a tile is named by its south-west corner, \
                 like N47E008.hgt or S33W071.hgt, and that name is its only georeference"
            ),
        )
    })?;
    Ok((name, corner))
}

fn lattice(side: usize, (lat0, lon0): (i32, i32)) -> Lattice {
    let d = 1.0 / (side - 1) as f64;
    Lattice {
        ncols: side,
        nrows: side,
        lat_north: f64::from(lat0 + 1),
        lon_west: f64::from(lon0),
        dlat: d,
        dlon: d,
        margin: 0.0,
    }
}

/// Read an SRTM tile: one read and one byte-swap pass.
pub fn read_hgt(path: &Path) -> Result<GeoGrid<i16>, TerrainError> {
    let (name, corner) = name_and_corner(path)?;
    let bytes = std::fs::read(path).map_err(|e| read_error(path, &e))?;
    parse_hgt(&name, corner, &bytes).map_err(|m| file_error(path, m))
}

/// The tile in `bytes` (the whole content of an `.hgt` file) whose south-west corner is
/// `corner` (lat, lon in whole degrees, as [`corner_of_name`] gives it); `name` names it in
/// messages. Fails with a message when the length is not that of an SRTM tile.
pub fn parse_hgt(name: &str, corner: (i32, i32), bytes: &[u8]) -> Result<GeoGrid<i16>, String> {
    let side = side_of_len(bytes.len() as u64).ok_or_else(|| size_message(bytes.len() as u64))?;
    let values: Vec<i16> = bytes
        .chunks_exact(2)
        .map(|b| i16::from_be_bytes([b[0], b[1]]))
        .collect();
    GeoGrid::new(
        format!("SRTM {name}"),
        lattice(side, corner),
        Some(VOID),
        values,
    )
}

/// An SRTM tile whose name and size are checked now and whose heights are read on first use.
pub fn defer_hgt(path: &Path) -> Result<Box<dyn Surface>, TerrainError> {
    let (name, corner) = name_and_corner(path)?;
    let len = std::fs::metadata(path)
        .map_err(|e| read_error(path, &e))?
        .len();
    let side = side_of_len(len).ok_or_else(|| file_error(path, size_message(len)))?;
    let at = lattice(side, corner);
    let bounds = LatLonBox {
        south: f64::from(corner.0),
        north: f64::from(corner.0 + 1),
        west: f64::from(corner.1),
        east: f64::from(corner.1 + 1),
    };
    debug_assert_eq!(at.lat_north, bounds.north);
    let owned = path.to_path_buf();
    Ok(Box::new(Deferred::new(
        format!("SRTM {name}"),
        bounds,
        Box::new(move || read_hgt(&owned)),
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_give_the_south_west_corner() {
        assert_eq!(corner_of_name("N47E008.hgt"), Some((47, 8)));
        assert_eq!(corner_of_name("S33W071.hgt"), Some((-33, -71)));
        assert_eq!(corner_of_name("n00e000.HGT"), Some((0, 0)));
        assert_eq!(corner_of_name("S90W180.hgt"), Some((-90, -180)));
        assert_eq!(corner_of_name("N47E008.SRTMGL1.hgt"), Some((47, 8)));
        assert_eq!(corner_of_name("N47E008"), Some((47, 8)));
        for bad in [
            "N90E000.hgt",
            "S00E000.hgt",
            "N47E180.hgt",
            "N47W000.hgt",
            "X47E008.hgt",
            "N4E008.hgt",
            "N47E0081.hgt",
            "N47E00a.hgt",
            "dem.hgt",
        ] {
            assert_eq!(corner_of_name(bad), None, "{bad}");
        }
    }

    #[test]
    fn sizes_are_inferred_from_the_length() {
        assert_eq!(side_of_len(2_884_802), Some(1201));
        assert_eq!(side_of_len(25_934_402), Some(3601));
        assert_eq!(side_of_len(2_884_800), None);
        assert_eq!(side_of_len(0), None);
    }
}
