//! DEM files written from known functions, so that every height a reader gives can be checked
//! against a formula: SRTM tiles and GeoTIFFs.

use std::path::{Path, PathBuf};

use tiff::encoder::colortype::ColorType;
use tiff::encoder::{Compression, TiffEncoder, TiffValue};
use tiff::tags::Tag;

/// GeoKeyDirectory: geographic model (1024 = 2), WGS-84 (2048 = 4326).
pub const GEOGRAPHIC: [u16; 12] = [1, 1, 0, 2, 1024, 0, 1, 2, 2048, 0, 1, 4326];
/// GeoKeyDirectory: projected (1024 = 1), CH1903+ / LV95 (3072 = 2056), which mavplan refuses.
pub const PROJECTED: [u16; 12] = [1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 2056];

/// Writes the SRTM tile `dir/name` of `side`² big-endian samples (1201 for 3″, 3601 for 1″),
/// sample (row, col) = `value(row, col)` with row 0 the northernmost; returns its path.
pub fn write_hgt(
    dir: &Path,
    name: &str,
    side: usize,
    value: impl Fn(usize, usize) -> i16,
) -> PathBuf {
    let mut bytes = Vec::with_capacity(side * side * 2);
    for r in 0..side {
        for c in 0..side {
            bytes.extend_from_slice(&value(r, c).to_be_bytes());
        }
    }
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
    path
}

/// A GeoTIFF of `w`×`h` samples (`data`, row by row), tied at pixel (0, 0) to (lon0, lat0) with
/// pixels `scale` degrees square, with the GeoKeyDirectory `keys` (none when empty) and an
/// optional GDAL_NODATA text; uncompressed.
pub fn geotiff<C: ColorType>(
    size: (u32, u32),
    data: &[C::Inner],
    tie: (f64, f64, f64),
    keys: &[u16],
    nodata: Option<&str>,
) -> Vec<u8>
where
    [C::Inner]: TiffValue,
{
    geotiff_compressed::<C>(Compression::Uncompressed, size, data, tie, keys, nodata)
}

/// [`geotiff`] with its strips compressed as `compression` says (Deflate, LZW, PackBits: what
/// GDAL writes for elevation rasters).
pub fn geotiff_compressed<C: ColorType>(
    compression: Compression,
    (w, h): (u32, u32),
    data: &[C::Inner],
    (lon0, lat0, scale): (f64, f64, f64),
    keys: &[u16],
    nodata: Option<&str>,
) -> Vec<u8>
where
    [C::Inner]: TiffValue,
{
    let mut out = std::io::Cursor::new(Vec::new());
    let mut enc = TiffEncoder::new(&mut out)
        .unwrap()
        .with_compression(compression);
    let mut img = enc.new_image::<C>(w, h).unwrap();
    img.encoder()
        .write_tag(Tag::ModelPixelScaleTag, &[scale, scale, 0.0][..])
        .unwrap();
    img.encoder()
        .write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, lon0, lat0, 0.0][..])
        .unwrap();
    if !keys.is_empty() {
        img.encoder()
            .write_tag(Tag::GeoKeyDirectoryTag, keys)
            .unwrap();
    }
    if let Some(nd) = nodata {
        img.encoder().write_tag(Tag::GdalNodata, nd).unwrap();
    }
    img.write_data(data).unwrap();
    out.into_inner()
}
