//! `[[risk_map]]`: a raster of hazard rates (a GeoTIFF or an ESRI ASCII grid, read by the
//! terrain readers), checked cell by cell and turned into a [`RiskMap`] of the mission's map.

use std::path::Path;

use toml::Spanned;

use super::check::{non_negative, positive, refuse, Check, Refusal};
use super::raw::RawRiskMap;
use crate::geo::MapFrame;
use crate::risk::raster::{Cells, IndexMap};
use crate::risk::RiskMap;
use crate::terrain::grid::{Lattice, Surface};
use crate::terrain::{asc, geotiff};

/// Each `[[risk_map]]`: its file read (relative to the mission file's folder), every cell
/// finite and ≥ 0 (NODATA cells count as 0), scaled, and splined under `frame`.
pub(super) fn check_risk_maps(
    raw: &[Spanned<RawRiskMap>],
    frame: &MapFrame,
    mission: &Path,
) -> Check<Vec<RiskMap>> {
    let dir = mission.parent().unwrap_or(Path::new("."));
    let mut maps = Vec::with_capacity(raw.len());
    for (i, r) in raw.iter().enumerate() {
        let r = r.get_ref();
        let key = format!("risk_map[{i}]");
        let scale = positive(&format!("{key}.scale"), &r.scale)?;
        let smoothing_m = match &r.smoothing_m {
            Some(v) => non_negative(&format!("{key}.smoothing_m"), v)?,
            None => 0.0,
        };
        let file_key = format!("{key}.file");
        let span = r.file.span();
        let path = dir.join(r.file.get_ref());
        let at_file = |message: String| Refusal {
            key: file_key.clone(),
            span: Some(span.clone()),
            message,
        };
        let (name, lattice, samples) = read(&path).map_err(at_file)?;
        let mut values = Vec::with_capacity(samples.len());
        for (k, v) in samples.into_iter().enumerate() {
            let cell = || {
                format!(
                    "{}: the cell at row {}, column {} (from the north-west corner, counting \
                     from 0)",
                    path.display(),
                    k / lattice.ncols,
                    k % lattice.ncols
                )
            };
            if v.is_nan() {
                // NODATA: nothing known there, so no hazard counted.
                values.push(0.0);
            } else if !(v.is_finite() && v >= 0.0) {
                return refuse(
                    &file_key,
                    span,
                    format!(
                        "{} is {v}: a hazard rate must be a finite number ≥ 0 (mark cells \
                         without data with NODATA: they count as 0)",
                        cell()
                    ),
                );
            } else if !(v * scale).is_finite() {
                return refuse(
                    &format!("{key}.scale"),
                    r.scale.span(),
                    format!("{} times scale = {scale} overflows a 64-bit number", cell()),
                );
            } else {
                values.push(v * scale);
            }
        }
        let index = geographic_index(frame, &lattice)
            .map_err(|m| at_file(format!("{}: {m}", path.display())))?;
        let cells = Cells {
            ncols: lattice.ncols,
            nrows: lattice.nrows,
            values,
        };
        let outside = r.outside.unwrap_or_default();
        let map = RiskMap::new(name, cells, index, outside, smoothing_m / frame.unit_m)
            .map_err(|m| at_file(format!("{}: {m}", path.display())))?;
        maps.push(map);
    }
    Ok(maps)
}

/// The index map of a geographic lattice under `frame`, fitted over the raster's extent and
/// half of it again on each side; fails when the cubic misses the lattice by more than
/// 0.05 cells (a raster too large for one tangent-plane map).
fn geographic_index(frame: &MapFrame, at: &Lattice) -> Result<IndexMap, String> {
    let lat_south = at.lat_north - (at.nrows - 1) as f64 * at.dlat;
    let lon_east = at.lon_west + (at.ncols - 1) as f64 * at.dlon;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for lat in [at.lat_north, 0.5 * (at.lat_north + lat_south), lat_south] {
        for lon in [at.lon_west, 0.5 * (at.lon_west + lon_east), lon_east] {
            let p = frame.from_latlon(lat, lon);
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    let index = |p: [f64; 2]| {
        let (lat, lon) = frame.to_latlon(p);
        [
            (lon - at.lon_west) / at.dlon,
            (at.lat_north - lat) / at.dlat,
        ]
    };
    let wide = [
        [lo[0] - 0.5 * (hi[0] - lo[0]), lo[1] - 0.5 * (hi[1] - lo[1])],
        [hi[0] + 0.5 * (hi[0] - lo[0]), hi[1] + 0.5 * (hi[1] - lo[1])],
    ];
    let (map, worst) = IndexMap::fit(wide, index);
    if worst.is_nan() || worst > 0.05 {
        return Err(format!(
            "the raster spans {:.0} × {:.0} km, over which the map's bending of its lat/lon \
             lattice is {worst:.2} cells from a cubic; crop it to the mission's area \
             (`gdal_translate -projwin`)",
            (hi[0] - lo[0]) * frame.unit_m / 1000.0,
            (hi[1] - lo[1]) * frame.unit_m / 1000.0
        ));
    }
    Ok(map)
}

/// The raster's name, lattice and samples (voids NaN).
fn read(path: &Path) -> Result<(String, Lattice, Vec<f64>), String> {
    if !path.is_file() {
        return Err(format!(
            "{}: not found (paths in [[risk_map]] are relative to the mission file's folder)",
            path.display()
        ));
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let surface: Box<dyn Surface> = match ext.as_str() {
        "asc" => Box::new(asc::read_asc(path).map_err(|e| e.to_string())?),
        "tif" | "tiff" => geotiff::read_tif(path).map_err(|e| e.to_string())?,
        _ => {
            return Err(format!(
                "{}: a risk map must be a GeoTIFF (.tif) or an ESRI ASCII grid (.asc), in \
                 geographic lat/lon",
                path.display()
            ))
        }
    };
    let name = surface.name().to_string();
    let (lattice, samples) = surface
        .samples()
        .ok_or_else(|| format!("{}: is not a single grid", path.display()))?;
    Ok((name, lattice, samples))
}

#[cfg(test)]
mod tests {
    use super::geographic_index;
    use crate::geo::{Geodetic, LocalFrame, MapFrame};
    use crate::spec::{parse, SpecError};
    use crate::terrain::grid::Lattice;

    /// A mission beside an ESRI grid of `cells` (3 × 2, 1″, round the origin), with `keys` in
    /// its `[[risk_map]]`.
    fn mission(cells: &str, keys: &str) -> Result<crate::spec::MissionSpec, SpecError> {
        let dir = tempfile::tempdir().unwrap();
        let grid = format!(
            "ncols 3\nnrows 2\nxllcenter 8.545\nyllcenter 47.397\ncellsize 0.001\n\
             NODATA_value -9999\n{cells}\n"
        );
        std::fs::write(dir.path().join("pop.asc"), grid).unwrap();
        let text = format!(
            "[frame]\norigin = {{ lat = 47.397742, lon = 8.545594, alt_m = 488.0 }}\n\
             [route]\nstart = [-50.0, 0.0]\ngoal = [50.0, 0.0]\n[limits]\npath_length = [100.0, 150.0]\n\
             [[risk_map]]\nfile = \"pop.asc\"\n{keys}\n"
        );
        parse(&text, &dir.path().join("m.toml"))
    }

    #[test]
    fn a_raster_becomes_a_map_of_the_field() {
        let spec = mission("1 2 3\n4 -9999 6", "scale = 0.5\noutside = \"zero\"").unwrap();
        let maps = &spec.plan.field.maps;
        assert_eq!(maps.len(), 1);
        // The NODATA cell counts as 0; the largest coefficient is 6 × 0.5.
        assert_eq!(maps[0].max(), 3.0);
        assert_eq!(maps[0].outside(), crate::risk::Outside::Zero);
        assert!(!spec.plan.field.is_empty());
        // Far outside, "zero" means nothing.
        assert_eq!(spec.plan.field.value([5000.0, 0.0]), 0.0);
    }

    #[test]
    fn refusals_name_the_key_the_line_the_file_and_the_cell() {
        let e = mission("1 2 3\n4 -0.5 6", "scale = 1.0").unwrap_err();
        assert_eq!(e.key, "risk_map[0].file");
        assert_eq!(e.at.unwrap().line, 9);
        assert!(
            e.message.contains("pop.asc") && e.message.contains("row 1, column 1"),
            "{}",
            e.message
        );
        let e = mission("1 2 3\n4 5 6", "scale = 0.0").unwrap_err();
        assert_eq!(e.key, "risk_map[0].scale");
        assert!(e.message.contains("greater than 0"), "{}", e.message);
        let e = mission("1 2 3\n4 5 6", "scale = 1.0\nsmoothing_m = -3.0").unwrap_err();
        assert_eq!(e.key, "risk_map[0].smoothing_m");
        let e = mission("1 2 3\n4 5 6", "scale = 1.0\noutside = \"wrap\"").unwrap_err();
        assert_eq!(e.key, "risk_map[0].outside");
        assert!(
            e.message.contains("edge") && e.message.contains("zero"),
            "{}",
            e.message
        );
        let e = mission("1 2 3\n4 5 6", "scale = 1.0e308").unwrap_err();
        assert!(e.message.contains("overflows"), "{}", e.message);
        let text = "[frame]\norigin = { lat = 47.4, lon = 8.5, alt_m = 488.0 }\n[route]\n\
                    start = [0.0, 0.0]\ngoal = [1.0, 0.0]\n[limits]\npath_length = [1.0, 2.0]\n\
                    [[risk_map]]\nfile = \"nowhere.tif\"\nscale = 1.0\n";
        let e = parse(text, std::path::Path::new("/tmp/m.toml")).unwrap_err();
        assert_eq!(e.key, "risk_map[0].file");
        assert!(
            e.message.contains("nowhere.tif: not found"),
            "{}",
            e.message
        );
    }

    #[test]
    fn the_index_polynomial_follows_the_exact_conversion() {
        // Over the shipped DEM's extent (≈ 7.5 × 9.3 km) the cubic is within 1e-5 of a
        // 1″ cell of the tangent plane's lat/lon.
        let at = Lattice {
            ncols: 360,
            nrows: 300,
            lat_north: 47.439444,
            lon_west: 8.495972,
            dlat: 1.0 / 3600.0,
            dlon: 1.0 / 3600.0,
            margin: 0.5,
        };
        let frame = MapFrame {
            local: LocalFrame::new(Geodetic {
                lat_deg: 47.397742,
                lon_deg: 8.545594,
                alt_m: 488.0,
            }),
            unit_m: 100.0,
        };
        let map = geographic_index(&frame, &at).unwrap();
        let mut worst = 0.0f64;
        for k in 0..=17 * 13 {
            // Off the lattice's nodes, across the whole raster.
            let (u, v) = (
                359.0 * (k % 18) as f64 / 17.3,
                299.0 * (k / 18) as f64 / 12.4,
            );
            let p = map.map_point([u, v]);
            let (lat, lon) = frame.to_latlon(p);
            let (eu, ev) = (
                (lon - at.lon_west) / at.dlon - u,
                (at.lat_north - lat) / at.dlat - v,
            );
            worst = worst.max(eu.abs().max(ev.abs()));
        }
        eprintln!("index polynomial: largest error {worst:e} cells");
        assert!(worst < 1e-5, "{worst} cells");
        // A whole continent is refused.
        let huge = Lattice {
            ncols: 100,
            nrows: 100,
            lat_north: 60.0,
            lon_west: -10.0,
            dlat: 0.3,
            dlon: 0.4,
            margin: 0.5,
        };
        assert!(geographic_index(&frame, &huge)
            .unwrap_err()
            .contains("crop it"));
    }
}
