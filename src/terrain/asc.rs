//! ESRI ASCII grids (`.asc`): a header of `key value` lines (`ncols`, `nrows`,
//! `xllcorner`|`xllcenter`, `yllcorner`|`yllcenter`, `cellsize` or `dx` and `dy`, optional
//! `NODATA_value`), then `nrows` rows of `ncols` heights from north to south. Only geographic
//! grids are read: x is longitude and y latitude, in degrees.

use std::path::Path;

use super::grid::{GeoGrid, Lattice};
use super::{file_error, read_error, TerrainError};

/// Read an ESRI ASCII grid. A `.prj` beside it that declares a projected CRS is refused.
pub fn read_asc(path: &Path) -> Result<GeoGrid<f32>, TerrainError> {
    let text = std::fs::read_to_string(path).map_err(|e| read_error(path, &e))?;
    if let Ok(prj) = std::fs::read_to_string(path.with_extension("prj")) {
        if prj.to_ascii_uppercase().contains("PROJCS") || prj.contains("PROJCRS") {
            return Err(file_error(
                path,
                "its .prj declares a projected CRS; only geographic (WGS-84 lat/lon) grids are \
                 read: reproject with `gdalwarp -t_srs EPSG:4326`"
                    .into(),
            ));
        }
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    parse_asc(&text, format!("ESRI grid {name}")).map_err(|m| file_error(path, m))
}

const KEYS: &str = "ncols, nrows, xllcorner or xllcenter, yllcorner or yllcenter, cellsize \
                    (or dx and dy) and optionally NODATA_value";

/// Which header keys were seen, and their values.
#[derive(Default)]
struct Header {
    ncols: Option<usize>,
    nrows: Option<usize>,
    /// (value, true when it is the cell's centre).
    x: Option<(f64, bool)>,
    y: Option<(f64, bool)>,
    cellsize: Option<f64>,
    dx: Option<f64>,
    dy: Option<f64>,
    nodata: Option<f64>,
}

fn set<T>(slot: &mut Option<T>, v: T, key: &str, line: usize) -> Result<(), String> {
    if slot.is_some() {
        return Err(format!("line {line}: `{key}` is given twice"));
    }
    *slot = Some(v);
    Ok(())
}

/// Parse the text of an ESRI ASCII grid; `name` names it for messages.
pub fn parse_asc(text: &str, name: String) -> Result<GeoGrid<f32>, String> {
    let mut h = Header::default();
    let mut lines = text.lines().enumerate().peekable();
    while let Some(&(i, line)) = lines.peek() {
        let mut tok = line.split_whitespace();
        let Some(key) = tok.next() else {
            lines.next();
            continue;
        };
        // The header ends at the first line that starts with a number.
        if key.parse::<f64>().is_ok() {
            break;
        }
        lines.next();
        let n = i + 1;
        let lower = key.to_ascii_lowercase();
        let value = tok
            .next()
            .ok_or_else(|| format!("line {n}: `{key}` has no value"))?;
        if let Some(extra) = tok.next() {
            return Err(format!(
                "line {n}: `{key}` has more than one value (`{extra}`)"
            ));
        }
        let num = || {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {n}: `{key}` is `{value}`, not a finite number"))
        };
        let count = || {
            value
                .parse::<usize>()
                .map_err(|_| format!("line {n}: `{key}` is `{value}`, not a whole number"))
        };
        match lower.as_str() {
            "ncols" => set(&mut h.ncols, count()?, key, n)?,
            "nrows" => set(&mut h.nrows, count()?, key, n)?,
            "xllcorner" => set(&mut h.x, (num()?, false), "xllcorner/xllcenter", n)?,
            "xllcenter" => set(&mut h.x, (num()?, true), "xllcorner/xllcenter", n)?,
            "yllcorner" => set(&mut h.y, (num()?, false), "yllcorner/yllcenter", n)?,
            "yllcenter" => set(&mut h.y, (num()?, true), "yllcorner/yllcenter", n)?,
            "cellsize" => set(&mut h.cellsize, num()?, key, n)?,
            "dx" => set(&mut h.dx, num()?, key, n)?,
            "dy" => set(&mut h.dy, num()?, key, n)?,
            "nodata_value" => set(
                &mut h.nodata,
                value
                    .parse::<f64>()
                    .map_err(|_| format!("line {n}: `{key}` is `{value}`, not a number"))?,
                key,
                n,
            )?,
            _ => {
                return Err(format!(
                    "line {n}: `{key}` is not an ESRI ASCII grid header key (expected {KEYS}); \
                     is this an .asc grid?"
                ))
            }
        }
    }
    let missing = |k: &str| format!("the header lacks `{k}` (an ESRI ASCII grid has {KEYS})");
    let ncols = h.ncols.ok_or_else(|| missing("ncols"))?;
    let nrows = h.nrows.ok_or_else(|| missing("nrows"))?;
    let (x, x_centre) = h.x.ok_or_else(|| missing("xllcorner"))?;
    let (y, y_centre) = h.y.ok_or_else(|| missing("yllcorner"))?;
    let (dx, dy) = match (h.cellsize, h.dx, h.dy) {
        (Some(c), None, None) => (c, c),
        (None, Some(dx), Some(dy)) => (dx, dy),
        (None, None, None) => return Err(missing("cellsize")),
        _ => return Err("give either `cellsize` or both `dx` and `dy`".into()),
    };
    if dx <= 0.0 || dy <= 0.0 {
        return Err(format!("the cell size must be positive, not {dx} × {dy}"));
    }
    if x_centre != y_centre {
        return Err(
            "mixes a corner and a centre (xll… and yll… must both be corner or both \
                    centre)"
                .into(),
        );
    }
    // Cell-registered (…corner): the samples are the cells' centres, half a cell in.
    let half = if x_centre { 0.0 } else { 0.5 };
    let total = ncols
        .checked_mul(nrows)
        .ok_or_else(|| format!("{ncols}×{nrows} cells is too many"))?;
    // Stored as f32: ~0.1 mm at 2 km, far below any DEM's accuracy, and half the memory.
    let nodata = h.nodata.map(|v| v as f32);
    // Reserve no more than the text can hold (a value and a separator each): a header that
    // promises more must not make us allocate it before the data proves it wrong.
    let mut values: Vec<f32> = Vec::with_capacity(total.min(text.len() / 2 + 1));
    for (i, line) in lines {
        for tok in line.split_whitespace() {
            let v: f32 = tok
                .parse()
                .map_err(|_| format!("line {}: `{tok}` is not a number", i + 1))?;
            if v.is_infinite() {
                return Err(format!("line {}: `{tok}` is not a finite height", i + 1));
            }
            if values.len() == total {
                return Err(format!(
                    "line {}: more values than the header's {ncols}×{nrows} = {total}; \
                     the header or the data is wrong",
                    i + 1
                ));
            }
            values.push(v);
        }
    }
    if values.len() < total {
        return Err(format!(
            "truncated: the header promises {ncols}×{nrows} = {total} values, the file has {} \
             (row {} of {nrows} is incomplete)",
            values.len(),
            values.len() / ncols.max(1) + 1
        ));
    }
    let at = Lattice {
        ncols,
        nrows,
        lat_north: y + (half + (nrows as f64 - 1.0)) * dy,
        lon_west: x + half * dx,
        dlat: dy,
        dlon: dx,
        margin: half,
    };
    GeoGrid::new(name, at, nodata, values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::grid::{Miss, Surface};

    const GRID: &str = "ncols 3\nnrows 2\nxllcorner 8.0\nyllcorner 47.0\ncellsize 0.5\n\
                        NODATA_value -9999\n1 2 3\n4 5 -9999\n";

    #[test]
    fn corner_registration_puts_samples_at_cell_centres() {
        let g = parse_asc(GRID, "t".into()).unwrap();
        let at = g.lattice();
        assert_eq!((at.lat_north, at.lon_west), (47.75, 8.25));
        assert_eq!(g.bounds().south, 47.0);
        assert_eq!(g.bounds().east, 9.5);
        // Row 0 is north: (47.75, 8.25) is 1, (47.25, 8.25) is 4.
        assert_eq!(g.lookup(47.75, 8.25), Ok(1.0));
        assert_eq!(g.lookup(47.25, 8.25), Ok(4.0));
        assert_eq!(g.lookup(47.5, 8.5), Ok(3.0));
        assert_eq!(g.lookup(47.5, 9.0), Err(Miss::Void));
        assert_eq!(g.sample(1, 2), None);
    }

    #[test]
    fn centre_registration_and_dx_dy() {
        let text = "NCOLS 2\nNROWS 2\nXLLCENTER 8.0\nYLLCENTER 47.0\nDX 0.25\nDY 0.5\n\
                    0 1\n2 3\n";
        let g = parse_asc(text, "t".into()).unwrap();
        assert_eq!(g.bounds().north, 47.5);
        assert_eq!(g.bounds().east, 8.25);
        assert_eq!(g.lookup(47.5, 8.25), Ok(1.0));
        assert_eq!(g.lookup(47.0, 8.0), Ok(2.0));
        // Values may wrap across lines.
        let wrapped = "ncols 2\nnrows 2\nxllcenter 8\nyllcenter 47\ncellsize 1\n0\n1 2\n3\n";
        assert_eq!(
            parse_asc(wrapped, "t".into()).unwrap().lookup(47.0, 9.0),
            Ok(3.0)
        );
    }

    #[test]
    fn malformed_grids_say_what_and_where() {
        let err = |t: &str| parse_asc(t, "t".into()).unwrap_err();
        assert!(
            err("ncols 3\nnrows 2\nxllcorner 8\nyllcorner 47\ncellsize 0.5\n1 2 3\n4 5\n")
                .contains("truncated: the header promises 3×2 = 6 values, the file has 5")
        );
        assert!(
            err("ncols 3\nnrows 2\nxllcorner 8\nyllcorner 47\ncellsize 0.5\n1 2 3\n4 x 6\n")
                .contains("line 7: `x` is not a number")
        );
        assert!(
            err("ncols 2\nnrows 1\nxllcorner 8\nyllcorner 47\ncellsize 1\n1 2\n3\n")
                .contains("line 7: more values")
        );
        assert!(
            err("ncols 3\nnrows 2\nxllcorner 8\ncellsize 0.5\n1 2 3\n4 5 6\n")
                .contains("lacks `yllcorner`")
        );
        assert!(
            err("ncols 3\nnrows 2\nxllcorner 8\nyllcorner 47\ncellsize abc\n")
                .contains("line 5: `cellsize` is `abc`")
        );
        assert!(err("ncols 3.5\n").contains("line 1: `ncols` is `3.5`, not a whole number"));
        assert!(err("ncols 3\nncols 3\n").contains("line 2: `ncols` is given twice"));
        assert!(err("hello world\n").contains("line 1: `hello` is not an ESRI"));
        assert!(
            err("ncols 2\nnrows 2\nxllcorner 8\nyllcenter 47\ncellsize 1\n1 2\n3 4\n")
                .contains("mixes a corner and a centre")
        );
        assert!(err(
            "ncols 2\nnrows 2\nxllcorner 2683000\nyllcorner 1247000\ncellsize 25\n1 2\n3 4\n"
        )
        .contains("not latitude/longitude"));
    }
}
