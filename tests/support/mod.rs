//! Shared helpers for the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The Python with pymavlink that `test.sh` prepared (`MAVPLAN_PYTHON`), else the repository's
/// `.venv`.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("MAVPLAN_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = repo().join(".venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with pymavlink: run ./test.sh, which makes .venv"
    );
    venv
}

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the `mavplan` binary with `args` in `dir`: its exit code, standard output and error.
pub fn mavplan(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mavplan"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A GeoTIFF of `w`×`h` samples (`data`, row by row), tied at pixel (0, 0) to (lon0, lat0) with
/// pixels `scale` degrees square, with the GeoKeyDirectory `keys` (none when empty) and an
/// optional GDAL_NODATA text; uncompressed.
pub fn geotiff<C: tiff::encoder::colortype::ColorType>(
    size: (u32, u32),
    data: &[C::Inner],
    tie: (f64, f64, f64),
    keys: &[u16],
    nodata: Option<&str>,
) -> Vec<u8>
where
    [C::Inner]: tiff::encoder::TiffValue,
{
    let none = tiff::encoder::Compression::Uncompressed;
    geotiff_compressed::<C>(none, size, data, tie, keys, nodata)
}

/// [`geotiff`] with its strips compressed by `compression`.
pub fn geotiff_compressed<C: tiff::encoder::colortype::ColorType>(
    compression: tiff::encoder::Compression,
    (w, h): (u32, u32),
    data: &[C::Inner],
    (lon0, lat0, scale): (f64, f64, f64),
    keys: &[u16],
    nodata: Option<&str>,
) -> Vec<u8>
where
    [C::Inner]: tiff::encoder::TiffValue,
{
    use tiff::tags::Tag;
    let mut out = std::io::Cursor::new(Vec::new());
    let mut enc = tiff::encoder::TiffEncoder::new(&mut out)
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

/// Panics unless `a` and `b` hold the same items field by field, bit for bit, NaN equal to NaN
/// (`MissionItem`'s `==` says NaN != NaN); `what` names the comparison.
pub fn assert_same_items(
    a: &[mavplan::mission::MissionItem],
    b: &[mavplan::mission::MissionItem],
    what: &str,
) {
    assert_eq!(a.len(), b.len(), "{what}: item count");
    let bits = |x: f32| if x.is_nan() { u32::MAX } else { x.to_bits() };
    let key = |m: &mavplan::mission::MissionItem| {
        (
            m.command,
            m.frame,
            m.current,
            m.autocontinue,
            m.params.map(bits),
            m.lat_e7,
            m.lon_e7,
            bits(m.alt_m),
        )
    };
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(key(x), key(y), "{what}: item {i}");
    }
}
