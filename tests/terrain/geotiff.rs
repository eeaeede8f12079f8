//! GeoTIFF: every sample type, PixelIsPoint, NODATA, refusals.

use mavplan_testkit::dem::{geotiff, geotiff_compressed, GEOGRAPHIC, PROJECTED};
use tiff::encoder::colortype::{self, ColorType};
use tiff::encoder::TiffValue;

use super::*;

/// The raster's size in pixels, and its tie point (lon, lat) and pixel size, degrees.
const SIZE: (u32, u32) = (60, 50);
const GEO: (f64, f64, f64) = (8.49, 47.45, 0.002);

/// Heights 300 + 2 col + row over a 60×50 raster of 0.002° from (47.45 N, 8.49 E), pixels
/// as areas: the pixel (r, c) holds its centre's height.
fn tif_plane(lat: f64, lon: f64) -> f64 {
    let (lat_n, lon_w) = (47.45 - 0.001, 8.49 + 0.001);
    300.0 + 2.0 * (lon - lon_w) / 0.002 + (lat_n - lat) / 0.002
}

fn tif_values<T>(cast: impl Fn(f64) -> T) -> Vec<T> {
    (0..50)
        .flat_map(|r| (0..60).map(move |c| 300.0 + 2.0 * c as f64 + r as f64))
        .map(cast)
        .collect()
}

/// The geographic GeoTIFF of [`tif_values`] in `C`'s samples.
fn plane_tif<C: ColorType>(cast: impl Fn(f64) -> C::Inner) -> Vec<u8>
where
    [C::Inner]: TiffValue,
{
    geotiff::<C>(SIZE, &tif_values(cast), GEO, &GEOGRAPHIC, None)
}

#[test]
fn geotiff_of_every_sample_type_is_bilinear_exact() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
    let pts = spread_latlon(&f, (47.352, 0.096), (8.492, 0.116), 30, 11);
    for (name, tif) in [
        ("i16.tif", plane_tif::<colortype::GrayI16>(|v| v as i16)),
        ("u16.tif", plane_tif::<colortype::Gray16>(|v| v as u16)),
        ("i32.tif", plane_tif::<colortype::GrayI32>(|v| v as i32)),
        ("f32.tif", plane_tif::<colortype::Gray32Float>(|v| v as f32)),
        ("f64.tiff", plane_tif::<colortype::Gray64Float>(|v| v)),
    ] {
        std::fs::write(dir.path().join(name), tif).unwrap();
        let t = open(dir.path(), name, &f);
        assert_eq!(t.describe(), format!("GeoTIFF {name}"));
        assert_plane(&*t, &f, &pts, tif_plane);
    }
}

/// The lossless compressions elevation GeoTIFFs come with (GDAL's COMPRESS=DEFLATE, LZW,
/// PACKBITS) read as the uncompressed raster does: the `tiff` features mavplan enables.
#[test]
fn geotiff_compressed_losslessly_reads() {
    use tiff::encoder::{Compression, DeflateLevel};
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
    let pts = spread_latlon(&f, (47.352, 0.096), (8.492, 0.116), 30, 11);
    for (name, compression) in [
        ("deflate.tif", Compression::Deflate(DeflateLevel::Balanced)),
        ("lzw.tif", Compression::Lzw),
        ("packbits.tif", Compression::Packbits),
    ] {
        let tif = geotiff_compressed::<colortype::GrayI16>(
            compression,
            SIZE,
            &tif_values(|v| v as i16),
            GEO,
            &GEOGRAPHIC,
            None,
        );
        std::fs::write(dir.path().join(name), tif).unwrap();
        assert_plane(&*open(dir.path(), name, &f), &f, &pts, tif_plane);
    }
}

#[test]
fn geotiff_pixel_is_point_and_nodata() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
    // RasterPixelIsPoint: the tie point is the north-west sample itself.
    let keys = [1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 2, 2048, 0, 1, 4326];
    let mut values = tif_values(|v| v as f32);
    values[10 * 60 + 20] = -9999.0;
    let tif = geotiff::<colortype::Gray32Float>(SIZE, &values, GEO, &keys, Some("-9999"));
    std::fs::write(dir.path().join("p.tif"), tif).unwrap();
    let t = open(dir.path(), "p.tif", &f);
    let (e, n) = at(&f, 47.45, 8.49);
    assert!((t.height_m(e, n).unwrap() - 300.0).abs() < 1e-6);
    let (e, n) = at(&f, 47.45 - 0.002 * 3.0, 8.49 + 0.002 * 5.5);
    assert!((t.height_m(e, n).unwrap() - (300.0 + 11.0 + 3.0)).abs() < 1e-6);
    // Row 10, column 20 is a void.
    let (e, n) = at(&f, 47.45 - 0.002 * 10.2, 8.49 + 0.002 * 20.3);
    assert!(matches!(t.height_m(e, n), Err(TerrainError::Void { .. })));
}

#[test]
fn geotiff_that_cannot_be_read_is_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
    let p = |n: &str| dir.path().join(n);
    let rgb: Vec<u8> = vec![0; 60 * 50 * 3];
    let i16s = tif_values(|v| v as i16);
    let lv95 = (2_683_000.0, 1_247_000.0, 25.0);
    for (name, tif) in [
        (
            "rgb.tif",
            geotiff::<colortype::RGB8>(SIZE, &rgb, GEO, &GEOGRAPHIC, None),
        ),
        (
            "lv95.tif",
            geotiff::<colortype::GrayI16>(SIZE, &i16s, lv95, &PROJECTED, None),
        ),
        (
            "plain.tif",
            geotiff::<colortype::GrayI16>(SIZE, &i16s, GEO, &[], None),
        ),
        ("u8.tif", plane_tif::<colortype::Gray8>(|v| v as u8)),
        ("junk.tif", b"II*\0garbage".to_vec()),
    ] {
        std::fs::write(p(name), tif).unwrap();
    }
    for (name, expect) in [
        ("rgb.tif", "has 3 bands per pixel"),
        ("lv95.tif", "its CRS is projected"),
        ("plain.tif", "no GeoKeyDirectory"),
        ("u8.tif", "has u8 samples"),
        ("junk.tif", "cannot be decoded as TIFF"),
    ] {
        let (path, msg) = file_message(open_err(dir.path(), name, &f));
        assert_eq!(path, p(name));
        assert!(msg.contains(expect), "{name}: {msg}");
    }
}
