//! Single-band geographic GeoTIFF (`.tif`) elevation rasters, read with the `tiff` crate.
//!
//! The georeference is ModelTiepoint (33922) + ModelPixelScale (33550), the CRS kind comes from
//! the GeoKeyDirectory (34735): GTModelType must be geographic (2), GTRasterType says whether a
//! pixel is an area (default; its value sits at the pixel's centre) or a point. Samples may be
//! i16, u16, i32, f32 or f64; GDAL_NODATA (42113) marks voids. Anything else (a projected CRS,
//! several bands, a rotated raster) is refused with a message saying how to convert it.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use super::grid::{GeoGrid, Lattice, Sample, Surface};
use super::{file_error, read_error, TerrainError};

/// GeoKey ids (GeoTIFF 1.0 §6.2) that decide how the raster is read.
const GT_MODEL_TYPE: u16 = 1024;
const GT_RASTER_TYPE: u16 = 1025;
const GEOG_ANGULAR_UNITS: u16 = 2054;
const PROJECTED_CS_TYPE: u16 = 3072;
/// GTModelType values.
const MODEL_GEOGRAPHIC: u16 = 2;
/// GTRasterType: RasterPixelIsPoint.
const RASTER_PIXEL_IS_POINT: u16 = 2;
/// Angular units: degree, and degree (supplier-defined).
const ANGULAR_DEGREE: [u16; 2] = [9102, 9122];

const CONVERT: &str = "convert it with `gdalwarp -t_srs EPSG:4326` (and `-b 1` for one band)";

/// The GeoKeys this reader looks at, from the GeoKeyDirectory.
#[derive(Debug, Default, PartialEq)]
struct GeoKeys {
    model_type: Option<u16>,
    raster_type: Option<u16>,
    angular_units: Option<u16>,
    projected: bool,
}

/// Parse the short-valued keys of a GeoKeyDirectory (header of 4 shorts, then 4 per key:
/// id, location, count, value; location 0 means the value is inline).
fn geo_keys(dir: &[u16]) -> Result<GeoKeys, String> {
    if dir.len() < 4 || dir.len() < 4 + 4 * dir[3] as usize {
        return Err("its GeoKeyDirectory (34735) is truncated".into());
    }
    let mut keys = GeoKeys::default();
    for k in dir[4..4 + 4 * dir[3] as usize].chunks_exact(4) {
        let inline = (k[1] == 0).then_some(k[3]);
        match k[0] {
            GT_MODEL_TYPE => keys.model_type = inline,
            GT_RASTER_TYPE => keys.raster_type = inline,
            GEOG_ANGULAR_UNITS => keys.angular_units = inline,
            PROJECTED_CS_TYPE => keys.projected = true,
            _ => {}
        }
    }
    Ok(keys)
}

/// Read a single-band geographic GeoTIFF.
pub fn read_tif(path: &Path) -> Result<Box<dyn Surface>, TerrainError> {
    let file = File::open(path).map_err(|e| read_error(path, &e))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    decode(BufReader::new(file), format!("GeoTIFF {name}")).map_err(|m| file_error(path, m))
}

fn tiff_message(e: tiff::TiffError) -> String {
    format!("cannot be decoded as TIFF: {e}")
}

/// Decode a GeoTIFF from `r`; `name` names it for messages.
pub fn decode<R: std::io::Read + std::io::Seek>(
    r: R,
    name: String,
) -> Result<Box<dyn Surface>, String> {
    let mut dec = Decoder::new(r).map_err(tiff_message)?;
    let bands: u16 = dec
        .find_tag_unsigned(Tag::SamplesPerPixel)
        .map_err(tiff_message)?
        .unwrap_or(1);
    if bands != 1 {
        return Err(format!(
            "has {bands} bands per pixel; only single-band elevation rasters are read: {CONVERT}"
        ));
    }
    let dir = dec
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(tiff_message)?
        .ok_or_else(|| {
            format!("is not a GeoTIFF: it has no GeoKeyDirectory (tag 34735), so its CRS is unknown; {CONVERT}")
        })?
        .into_u16_vec()
        .map_err(tiff_message)?;
    let keys = geo_keys(&dir)?;
    if keys.projected || keys.model_type != Some(MODEL_GEOGRAPHIC) {
        let kind = match keys.model_type {
            Some(1) => "projected".to_string(),
            Some(3) => "geocentric".to_string(),
            Some(k) => format!("type {k}"),
            None if keys.projected => "projected".to_string(),
            None => "unstated".to_string(),
        };
        return Err(format!(
            "its CRS is {kind} (GTModelTypeGeoKey), not geographic lat/lon; {CONVERT}"
        ));
    }
    if let Some(u) = keys.angular_units.filter(|u| !ANGULAR_DEGREE.contains(u)) {
        return Err(format!(
            "its angular unit is EPSG {u}, not degrees (9102); {CONVERT}"
        ));
    }
    let f64s = |dec: &mut Decoder<R>, tag: Tag| -> Result<Option<Vec<f64>>, String> {
        dec.find_tag(tag)
            .map_err(tiff_message)?
            .map(|v| v.into_f64_vec().map_err(tiff_message))
            .transpose()
    };
    let scale = f64s(&mut dec, Tag::ModelPixelScaleTag)?;
    let tie = f64s(&mut dec, Tag::ModelTiepointTag)?;
    let (scale, tie) =
        match (scale, tie) {
            (Some(s), Some(t)) if s.len() >= 2 && t.len() >= 6 => (s, t),
            (None, _) | (_, None)
                if dec
                    .find_tag(Tag::ModelTransformationTag)
                    .map_err(tiff_message)?
                    .is_some() =>
            {
                return Err(format!(
                "is georeferenced by a ModelTransformation (34264), which may rotate the raster; \
                 only north-up rasters with ModelTiepoint + ModelPixelScale are read; {CONVERT}"
            ))
            }
            _ => return Err(
                "lacks ModelPixelScale (33550) or ModelTiepoint (33922): it is not georeferenced"
                    .into(),
            ),
        };
    if tie.len() > 6 {
        return Err(format!(
            "has {} tie points (a warped raster); only one tie point with a pixel scale is read; \
             {CONVERT}",
            tie.len() / 6
        ));
    }
    let (sx, sy) = (scale[0], scale[1]);
    if !(sx.is_finite() && sy.is_finite() && sx > 0.0 && sy > 0.0) {
        return Err(format!(
            "its pixel scale ({sx}, {sy}) must be positive (a north-up raster); {CONVERT}"
        ));
    }
    let (ti, tj, tx, ty) = (tie[0], tie[1], tie[3], tie[4]);
    let nodata = match dec.find_tag(Tag::GdalNodata).map_err(tiff_message)? {
        None => None,
        Some(v) => {
            let s = v.into_string().map_err(tiff_message)?;
            let s = s.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(
                s.parse::<f64>()
                    .map_err(|_| format!("its GDAL_NODATA (42113) is `{s}`, not a number"))?,
            )
        }
    };
    let (ncols, nrows) = dec.dimensions().map_err(tiff_message)?;
    // A pixel that is an area has its value at its centre, half a pixel from the raster
    // coordinate of its corner; a pixel that is a point has it at the raster coordinate.
    let (offset, margin) = if keys.raster_type == Some(RASTER_PIXEL_IS_POINT) {
        (0.0, 0.0)
    } else {
        (0.5, 0.5)
    };
    let at = Lattice {
        ncols: ncols as usize,
        nrows: nrows as usize,
        lat_north: ty - (offset - tj) * sy,
        lon_west: tx + (offset - ti) * sx,
        dlat: sy,
        dlon: sx,
        margin,
    };
    let image = dec.read_image().map_err(tiff_message)?;
    fn grid<T: Sample>(
        name: String,
        at: Lattice,
        nodata: Option<f64>,
        values: Vec<T>,
        cast: impl Fn(f64) -> Option<T>,
    ) -> Result<Box<dyn Surface>, String> {
        Ok(Box::new(GeoGrid::new(
            name,
            at,
            nodata.and_then(cast),
            values,
        )?))
    }
    // A NODATA value the sample type cannot hold marks nothing.
    fn int<T: TryFrom<i64>>(v: f64) -> Option<T> {
        (v.fract() == 0.0 && v.abs() < 9e15)
            .then(|| T::try_from(v as i64).ok())
            .flatten()
    }
    match image {
        DecodingResult::I16(v) => grid(name, at, nodata, v, int::<i16>),
        DecodingResult::U16(v) => grid(name, at, nodata, v, int::<u16>),
        DecodingResult::I32(v) => grid(name, at, nodata, v, int::<i32>),
        DecodingResult::F32(v) => grid(name, at, nodata, v, |x| Some(x as f32)),
        DecodingResult::F64(v) => grid(name, at, nodata, v, Some),
        other => {
            let kind = match other {
                DecodingResult::U8(_) => "u8",
                DecodingResult::I8(_) => "i8",
                DecodingResult::U32(_) => "u32",
                DecodingResult::U64(_) => "u64",
                DecodingResult::I64(_) => "i64",
                DecodingResult::F16(_) => "f16",
                _ => "unknown",
            };
            Err(format!(
                "has {kind} samples; elevation samples must be i16, u16, i32, f32 or f64 \
                 (`gdal_translate -ot Float32`)"
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geo_keys_reads_inline_shorts_and_flags_projection() {
        let dir = [1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 2, 2054, 0, 1, 9102];
        assert_eq!(
            geo_keys(&dir).unwrap(),
            GeoKeys {
                model_type: Some(2),
                raster_type: Some(2),
                angular_units: Some(9102),
                projected: false
            }
        );
        let projected = [1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 2056];
        let k = geo_keys(&projected).unwrap();
        assert!(k.projected && k.model_type == Some(1));
        assert!(geo_keys(&[1, 1, 0, 5, 1024, 0, 1, 2])
            .unwrap_err()
            .contains("truncated"));
    }
}
