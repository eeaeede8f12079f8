//! `[[risk_map]]`: a raster of hazard rates (a GeoTIFF or an ESRI ASCII grid, read by the
//! terrain readers), checked cell by cell and turned into a [`RiskMap`] of the mission's map.

use std::path::Path;

use toml::Spanned;

use super::check::{non_negative, positive, refuse, Check, Refusal};
use super::raw::RawRiskMap;
use crate::geo::MapFrame;
use crate::risk::raster::{geographic_index, Cells};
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
