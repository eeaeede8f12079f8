//! GeoTIFF: every sample type, PixelIsPoint, NODATA, refusals.

use super::*;
use tiff::encoder::colortype;

const GEOGRAPHIC_KEYS: [u16; 12] = [1, 1, 0, 2, 1024, 0, 1, 2, 2048, 0, 1, 4326];

/// Write a GeoTIFF with a tie point (0, 0) → (lon0, lat0), a pixel scale and geo keys.
fn write_tif<C: colortype::ColorType>(
    path: &Path,
    size: (u32, u32),
    data: &[C::Inner],
    tie: (f64, f64, f64),
    keys: &[u16],
    nodata: Option<&str>,
) where
    [C::Inner]: tiff::encoder::TiffValue,
{
    std::fs::write(
        path,
        crate::support::geotiff::<C>(size, data, tie, keys, nodata),
    )
    .unwrap();
}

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

#[test]
fn geotiff_of_every_sample_type_is_bilinear_exact() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich();
    let geo = (8.49, 47.45, 0.002);
    let k = &GEOGRAPHIC_KEYS[..];
    write_tif::<colortype::GrayI16>(
        &dir.path().join("i16.tif"),
        (60, 50),
        &tif_values(|v| v as i16),
        geo,
        k,
        None,
    );
    write_tif::<colortype::Gray16>(
        &dir.path().join("u16.tif"),
        (60, 50),
        &tif_values(|v| v as u16),
        geo,
        k,
        None,
    );
    write_tif::<colortype::GrayI32>(
        &dir.path().join("i32.tif"),
        (60, 50),
        &tif_values(|v| v as i32),
        geo,
        k,
        None,
    );
    write_tif::<colortype::Gray32Float>(
        &dir.path().join("f32.tif"),
        (60, 50),
        &tif_values(|v| v as f32),
        geo,
        k,
        None,
    );
    write_tif::<colortype::Gray64Float>(
        &dir.path().join("f64.tiff"),
        (60, 50),
        &tif_values(|v| v),
        geo,
        k,
        None,
    );
    let pts: Vec<(f64, f64)> = (0..30)
        .map(|i| {
            at(
                &f,
                47.352 + 0.096 * i as f64 / 30.0,
                8.492 + 0.116 * ((i * 11) % 30) as f64 / 30.0,
            )
        })
        .collect();
    for name in ["i16.tif", "u16.tif", "i32.tif", "f32.tif", "f64.tiff"] {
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
    let f = zurich();
    let pts: Vec<(f64, f64)> = (0..30)
        .map(|i| at(&f, 47.352 + 0.003 * i as f64, 8.492 + 0.0037 * i as f64))
        .collect();
    for (name, compression) in [
        ("deflate.tif", Compression::Deflate(DeflateLevel::Balanced)),
        ("lzw.tif", Compression::Lzw),
        ("packbits.tif", Compression::Packbits),
    ] {
        let tif = crate::support::geotiff_compressed::<colortype::GrayI16>(
            compression,
            (60, 50),
            &tif_values(|v| v as i16),
            (8.49, 47.45, 0.002),
            &GEOGRAPHIC_KEYS,
            None,
        );
        std::fs::write(dir.path().join(name), tif).unwrap();
        assert_plane(&*open(dir.path(), name, &f), &f, &pts, tif_plane);
    }
}

#[test]
fn geotiff_pixel_is_point_and_nodata() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich();
    // RasterPixelIsPoint: the tie point is the north-west sample itself.
    let keys = [1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 2, 2048, 0, 1, 4326];
    let mut values = tif_values(|v| v as f32);
    values[10 * 60 + 20] = -9999.0;
    write_tif::<colortype::Gray32Float>(
        &dir.path().join("p.tif"),
        (60, 50),
        &values,
        (8.49, 47.45, 0.002),
        &keys,
        Some("-9999"),
    );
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
    let f = zurich();
    let geo = (8.49, 47.45, 0.002);
    let p = |n: &str| dir.path().join(n);
    let rgb: Vec<u8> = vec![0; 60 * 50 * 3];
    write_tif::<colortype::RGB8>(&p("rgb.tif"), (60, 50), &rgb, geo, &GEOGRAPHIC_KEYS, None);
    let projected = [1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 2056];
    write_tif::<colortype::GrayI16>(
        &p("lv95.tif"),
        (60, 50),
        &tif_values(|v| v as i16),
        (2_683_000.0, 1_247_000.0, 25.0),
        &projected,
        None,
    );
    write_tif::<colortype::GrayI16>(
        &p("plain.tif"),
        (60, 50),
        &tif_values(|v| v as i16),
        geo,
        &[],
        None,
    );
    write_tif::<colortype::Gray8>(
        &p("u8.tif"),
        (60, 50),
        &tif_values(|v| v as u8),
        geo,
        &GEOGRAPHIC_KEYS,
        None,
    );
    std::fs::write(p("junk.tif"), b"II*\0garbage").unwrap();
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
