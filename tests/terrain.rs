//! Terrain models through `terrain::load`, on DEM files written here whose heights are known
//! functions of latitude and longitude (or of the map point), so every answer is checked
//! against an independent formula.

use std::path::{Path, PathBuf};

use mavplan::geo::{Geodetic, LocalFrame, MapFrame};
use mavplan::risk::Shape;
use mavplan::terrain::{load, BumpSpec, Terrain, TerrainError, TerrainSpec};
use tiff::encoder::{colortype, TiffEncoder};
use tiff::tags::Tag;

fn frame_at(lat_deg: f64, lon_deg: f64, unit_m: f64) -> MapFrame {
    MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg,
            lon_deg,
            alt_m: 488.0,
        }),
        unit_m,
    }
}

fn zurich() -> MapFrame {
    frame_at(47.397742, 8.545594, 1.0)
}

fn file_spec(file: &str) -> TerrainSpec {
    TerrainSpec {
        file: Some(file.into()),
        ..TerrainSpec::default()
    }
}

fn open(dir: &Path, file: &str, frame: &MapFrame) -> Box<dyn Terrain> {
    load(&file_spec(file), frame, 488.0, dir).unwrap_or_else(|e| panic!("{e}"))
}

fn open_err(dir: &Path, file: &str, frame: &MapFrame) -> TerrainError {
    match load(&file_spec(file), frame, 488.0, dir) {
        Ok(t) => panic!("{file} loaded as {}", t.describe()),
        Err(e) => e,
    }
}

/// The map point (metres) of a latitude and longitude.
fn at(frame: &MapFrame, lat: f64, lon: f64) -> (f64, f64) {
    frame.local.latlon_to_map(lat, lon)
}

/// Write an SRTM tile of `side`² samples, `value(row, col)` with row 0 the northernmost.
fn write_hgt(dir: &Path, name: &str, side: usize, value: impl Fn(usize, usize) -> i16) -> PathBuf {
    let mut bytes = Vec::with_capacity(side * side * 2);
    for r in 0..side {
        for c in 0..side {
            bytes.extend_from_slice(&value(r, c).to_be_bytes());
        }
    }
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The plane h = 500 + 1200 (lat − 47) + 2400 (lon − 8) m, which a 3″ tile at N47E008 or
/// N47E009 holds exactly in whole metres.
fn plane(lat: f64, lon: f64) -> f64 {
    500.0 + 1200.0 * (lat - 47.0) + 2400.0 * (lon - 8.0)
}

fn plane_tile(dir: &Path, lon0: i32) -> PathBuf {
    let name = format!("N47E{lon0:03}.hgt");
    let east = 2400 * (lon0 - 8) as usize;
    write_hgt(dir, &name, 1201, |r, c| {
        (500 + (1200 - r) + east + 2 * c) as i16
    })
}

fn assert_plane(
    t: &dyn Terrain,
    frame: &MapFrame,
    points: &[(f64, f64)],
    f: impl Fn(f64, f64) -> f64,
) {
    for &(e, n) in points {
        let (lat, lon) = frame.local.map_to_latlon(e, n);
        let h = t.height_m(e, n).unwrap_or_else(|err| panic!("{err}"));
        assert!(
            (h - f(lat, lon)).abs() < 1e-6,
            "({e}, {n}) lat {lat} lon {lon}: {h} vs {}",
            f(lat, lon)
        );
    }
}

fn spread(half_m: f64, k: usize) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for i in 0..k {
        for j in 0..k {
            let s = |t: usize| -half_m + 2.0 * half_m * (t as f64 + 0.37) / k as f64;
            v.push((s(i), s(j)));
        }
    }
    v
}

#[test]
fn srtm_tile_is_bilinear_exact_on_a_plane_with_rows_north_to_south() {
    let dir = tempfile::tempdir().unwrap();
    plane_tile(dir.path(), 8);
    let f = zurich();
    let t = open(dir.path(), "N47E008.hgt", &f);
    assert_eq!(t.describe(), "SRTM N47E008.hgt");
    assert_plane(&*t, &f, &spread(20_000.0, 15), plane);
    // The file's first sample is the north-west corner, its last the south-east corner.
    let (e, n) = at(&f, 48.0, 8.0);
    assert!((t.height_m(e, n).unwrap() - 1700.0).abs() < 1e-6);
    let (e, n) = at(&f, 47.0, 9.0);
    assert!((t.height_m(e, n).unwrap() - 2900.0).abs() < 1e-6);
    // Just outside the tile.
    let (e, n) = at(&f, 48.001, 8.5);
    match t.height_m(e, n) {
        Err(TerrainError::NotCovered { lat_deg, what, .. }) => {
            assert!((lat_deg - 48.001).abs() < 1e-9);
            assert!(
                what.contains("N47E008.hgt covers lat 47.0000..48.0000, lon 8.0000..9.0000"),
                "{what}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn srtm_name_is_the_south_west_corner_in_the_southern_and_western_hemispheres() {
    let dir = tempfile::tempdir().unwrap();
    // S33W071 covers 33°..32° S, 71°..70° W; heights grow to the south and to the east.
    write_hgt(dir.path(), "S33W071.hgt", 1201, |r, c| {
        (1000 + r + c) as i16
    });
    let f = frame_at(-32.5, -70.5, 1.0);
    let t = open(dir.path(), "S33W071.hgt", &f);
    let expect = |lat: f64, lon: f64| 1000.0 + 1200.0 * (-32.0 - lat) + 1200.0 * (lon + 71.0);
    assert_plane(&*t, &f, &spread(30_000.0, 9), expect);
    assert!((t.height_m(0.0, 0.0).unwrap() - 2200.0).abs() < 1e-6);
    let (e, n) = at(&f, -33.2, -70.5);
    let err = t.height_m(e, n).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("lat -33.200000")
            && msg.contains("lat -33.0000..-32.0000, lon -71.0000..-70.0000"),
        "{msg}"
    );
}

#[test]
fn srtm_one_arc_second_tile_is_read_by_its_length() {
    let dir = tempfile::tempdir().unwrap();
    write_hgt(dir.path(), "N47E008.hgt", 3601, |r, c| {
        (100 + (3600 - r) + c) as i16
    });
    let f = zurich();
    let t = open(dir.path(), "N47E008.hgt", &f);
    let expect = |lat: f64, lon: f64| 100.0 + 3600.0 * (lat - 47.0) + 3600.0 * (lon - 8.0);
    assert_plane(&*t, &f, &spread(5_000.0, 7), expect);
}

#[test]
fn srtm_void_is_reported_where_it_has_weight() {
    let dir = tempfile::tempdir().unwrap();
    // Void at row 720, column 660: lat 47.4, lon 8.55.
    write_hgt(dir.path(), "N47E008.hgt", 1201, |r, c| {
        if (r, c) == (720, 660) {
            -32768
        } else {
            (500 + (1200 - r) + 2 * c) as i16
        }
    });
    let f = zurich();
    let t = open(dir.path(), "N47E008.hgt", &f);
    let cell = 1.0 / 1200.0;
    let (e, n) = at(&f, 47.4 - 0.3 * cell, 8.55 + 0.4 * cell);
    match t.height_m(e, n) {
        Err(TerrainError::Void {
            lat_deg,
            lon_deg,
            what,
            ..
        }) => {
            assert!(
                (lat_deg - (47.4 - 0.3 * cell)).abs() < 1e-9
                    && (lon_deg - (8.55 + 0.4 * cell)).abs() < 1e-9
            );
            assert_eq!(what, "SRTM N47E008.hgt");
        }
        other => panic!("{other:?}"),
    }
    assert!(t.height_m(e, n).unwrap_err().to_string().contains("void"));
    // Two cells away, and on the next sample (the void has no weight there): heights.
    let (e, n) = at(&f, 47.4, 8.55 + 2.5 * cell);
    assert!((t.height_m(e, n).unwrap() - plane(47.4, 8.55 + 2.5 * cell)).abs() < 1e-6);
    let (e, n) = at(&f, 47.4, 8.55 + cell);
    assert!((t.height_m(e, n).unwrap() - plane(47.4, 8.55 + cell)).abs() < 1e-6);
}

#[test]
fn srtm_route_across_two_tiles_from_a_folder_or_a_list() {
    let dir = tempfile::tempdir().unwrap();
    let tiles = dir.path().join("tiles");
    std::fs::create_dir(&tiles).unwrap();
    plane_tile(&tiles, 8);
    plane_tile(&tiles, 9);
    std::fs::write(tiles.join("README.txt"), "not a tile").unwrap();
    let f = zurich();
    // A route along lat 47.4 from lon 8.9 to 9.1, crossing the tiles' shared edge at 9°.
    let route: Vec<(f64, f64)> = (0..=200)
        .map(|i| at(&f, 47.4, 8.9 + 0.2 * i as f64 / 200.0))
        .chain([at(&f, 47.4, 9.0)])
        .collect();
    let folder = open(dir.path(), "tiles/", &f);
    assert!(
        folder.describe().starts_with("2 DEM tiles from "),
        "{}",
        folder.describe()
    );
    assert_plane(&*folder, &f, &route, plane);
    let list = TerrainSpec {
        files: vec!["tiles/N47E008.hgt".into(), "tiles/N47E009.hgt".into()],
        ..TerrainSpec::default()
    };
    let listed = load(&list, &f, 488.0, dir.path()).unwrap();
    assert_plane(&*listed, &f, &route, plane);
    let (e, n) = at(&f, 47.4, 10.2);
    let msg = listed.height_m(e, n).unwrap_err().to_string();
    assert!(
        msg.contains("N47E008.hgt covers")
            && msg.contains("N47E009.hgt covers lat 47.0000..48.0000, lon 9.0000..10.0000"),
        "{msg}"
    );
    // One tile of the two: the other side of the route is not covered.
    let only = TerrainSpec {
        files: vec!["tiles/N47E009.hgt".into()],
        ..TerrainSpec::default()
    };
    let t = load(&only, &f, 488.0, dir.path()).unwrap();
    let (e, n) = at(&f, 47.4, 8.99);
    assert!(matches!(
        t.height_m(e, n),
        Err(TerrainError::NotCovered { .. })
    ));
}

fn file_message(e: TerrainError) -> (PathBuf, String) {
    match e {
        TerrainError::File { path, message } => (path, message),
        other => panic!("not a file error: {other:?}"),
    }
}

#[test]
fn srtm_files_that_cannot_be_tiles_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich();
    std::fs::write(dir.path().join("N47E008.hgt"), vec![0u8; 1000]).unwrap();
    let (path, msg) = file_message(open_err(dir.path(), "N47E008.hgt", &f));
    assert_eq!(path, dir.path().join("N47E008.hgt"));
    assert!(
        msg.contains("is 1000 bytes") && msg.contains("2884802 bytes") && msg.contains("truncated"),
        "{msg}"
    );
    // The same check when the tile comes from a folder (tiles there are read on first use).
    std::fs::create_dir(dir.path().join("tiles")).unwrap();
    std::fs::write(dir.path().join("tiles/N47E008.hgt"), vec![0u8; 2_884_801]).unwrap();
    let (_, msg) = file_message(open_err(dir.path(), "tiles", &f));
    assert!(msg.contains("is 2884801 bytes"), "{msg}");
    write_hgt(dir.path(), "dem.hgt", 1201, |_, _| 0);
    let (_, msg) = file_message(open_err(dir.path(), "dem.hgt", &f));
    assert!(
        msg.contains("`dem.hgt` is not an SRTM tile name") && msg.contains("N47E008.hgt"),
        "{msg}"
    );
    let (path, msg) = file_message(open_err(dir.path(), "N46E008.hgt", &f));
    assert!(
        path.ends_with("N46E008.hgt") && msg.contains("not found"),
        "{msg}"
    );
    std::fs::create_dir(dir.path().join("empty")).unwrap();
    let (_, msg) = file_message(open_err(dir.path(), "empty", &f));
    assert!(msg.contains("holds no DEM tiles"), "{msg}");
    std::fs::write(dir.path().join("N47E008.hgt.zip"), b"PK").unwrap();
    let (_, msg) = file_message(open_err(dir.path(), "N47E008.hgt.zip", &f));
    assert!(msg.contains("compressed"), "{msg}");
    std::fs::write(dir.path().join("dem.png"), b"x").unwrap();
    let (_, msg) = file_message(open_err(dir.path(), "dem.png", &f));
    assert!(msg.contains("unknown terrain type `.png`"), "{msg}");
    // The Display names the file.
    let shown = open_err(dir.path(), "N47E008.hgt", &f).to_string();
    assert!(
        shown.starts_with(&dir.path().join("N47E008.hgt").display().to_string()),
        "{shown}"
    );
}

/// An ESRI grid of 100×80 cells of 0.001° from (47.35, 8.5), heights 400 + row + col / 2
/// (row 0 north), so h = 400 + (lat_n − lat) / 0.001 + (lon − lon_w) / 0.002 between the
/// cell centres lat_n, lon_w of the north-west cell.
fn write_asc(dir: &Path, name: &str, registration: &str, void: Option<(usize, usize)>) {
    let (ncols, nrows) = (100, 80);
    let (x, y) = match registration {
        "corner" => ("xllcorner 8.5", "yllcorner 47.35"),
        _ => ("xllcenter 8.5005", "yllcenter 47.3505"),
    };
    let mut s =
        format!("ncols {ncols}\nnrows {nrows}\n{x}\n{y}\ncellsize 0.001\nNODATA_value -9999\n");
    for r in 0..nrows {
        let row: Vec<String> = (0..ncols)
            .map(|c| {
                if Some((r, c)) == void {
                    "-9999".into()
                } else {
                    format!("{}", 400.0 + r as f64 + c as f64 / 2.0)
                }
            })
            .collect();
        s += &row.join(" ");
        s += "\n";
    }
    std::fs::write(dir.join(name), s).unwrap();
}

fn asc_plane(lat: f64, lon: f64) -> f64 {
    let (lat_n, lon_w) = (47.35 + 79.5 * 0.001, 8.5 + 0.5 * 0.001);
    400.0 + (lat_n - lat) / 0.001 + (lon - lon_w) / 0.002
}

#[test]
fn esri_grid_is_georeferenced_by_its_corner_or_centre() {
    let dir = tempfile::tempdir().unwrap();
    write_asc(dir.path(), "corner.asc", "corner", None);
    write_asc(dir.path(), "centre.asc", "centre", None);
    let f = zurich();
    let corner = open(dir.path(), "corner.asc", &f);
    let centre = open(dir.path(), "centre.asc", &f);
    assert_eq!(corner.describe(), "ESRI grid corner.asc");
    // Inside the cell centres' hull: 47.3505..47.4295, 8.5005..8.5995.
    let pts: Vec<(f64, f64)> = (0..40)
        .map(|i| {
            at(
                &f,
                47.351 + 0.078 * i as f64 / 40.0,
                8.501 + 0.098 * ((i * 7) % 40) as f64 / 40.0,
            )
        })
        .collect();
    assert_plane(&*corner, &f, &pts, asc_plane);
    assert_plane(&*centre, &f, &pts, asc_plane);
    // The corner-registered grid reaches its declared edge (the outer half cell takes the
    // edge value); the centre-registered one ends at its outer samples.
    let (e, n) = at(&f, 47.3502, 8.5002);
    assert!((corner.height_m(e, n).unwrap() - 479.0).abs() < 1e-6);
    let msg = centre.height_m(e, n).unwrap_err().to_string();
    assert!(
        msg.contains("ESRI grid centre.asc covers lat 47.3505..47.4295, lon 8.5005..8.5995"),
        "{msg}"
    );
    let (e, n) = at(&f, 47.4301, 8.55);
    assert!(matches!(
        corner.height_m(e, n),
        Err(TerrainError::NotCovered { .. })
    ));
}

#[test]
fn esri_nodata_truncation_and_projection_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich();
    write_asc(dir.path(), "void.asc", "corner", Some((40, 50)));
    let t = open(dir.path(), "void.asc", &f);
    // Cell (40, 50) has its centre at lat 47.35 + 39.5 * 0.001, lon 8.5 + 50.5 * 0.001.
    let (e, n) = at(&f, 47.3893, 8.5507);
    assert!(matches!(t.height_m(e, n), Err(TerrainError::Void { .. })));
    let (e, n) = at(&f, 47.3893, 8.5527);
    assert!((t.height_m(e, n).unwrap() - asc_plane(47.3893, 8.5527)).abs() < 1e-6);

    let text = std::fs::read_to_string(dir.path().join("void.asc")).unwrap();
    std::fs::write(dir.path().join("cut.asc"), &text[..text.len() - 200]).unwrap();
    let (_, msg) = file_message(open_err(dir.path(), "cut.asc", &f));
    assert!(
        msg.contains("truncated: the header promises 100×80 = 8000 values"),
        "{msg}"
    );
    std::fs::write(
        dir.path().join("bad.asc"),
        text.replacen("401.5", "4O1.5", 1),
    )
    .unwrap();
    let (_, msg) = file_message(open_err(dir.path(), "bad.asc", &f));
    assert!(msg.contains("line 7: `4O1.5` is not a number"), "{msg}");
    write_asc(dir.path(), "lv95.asc", "corner", None);
    std::fs::write(
        dir.path().join("lv95.prj"),
        "PROJCS[\"CH1903+ / LV95\",GEOGCS[...]]",
    )
    .unwrap();
    let (_, msg) = file_message(open_err(dir.path(), "lv95.asc", &f));
    assert!(msg.contains("projected CRS"), "{msg}");
}

const GEOGRAPHIC_KEYS: [u16; 12] = [1, 1, 0, 2, 1024, 0, 1, 2, 2048, 0, 1, 4326];

/// Write a GeoTIFF with a tie point (0, 0) → (lon0, lat0), a pixel scale and geo keys.
fn write_tif<C: colortype::ColorType>(
    path: &Path,
    (w, h): (u32, u32),
    data: &[C::Inner],
    (lon0, lat0, scale): (f64, f64, f64),
    keys: &[u16],
    nodata: Option<&str>,
) where
    [C::Inner]: tiff::encoder::TiffValue,
{
    let mut file = std::fs::File::create(path).unwrap();
    let mut tif = TiffEncoder::new(&mut file).unwrap();
    let mut img = tif.new_image::<C>(w, h).unwrap();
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

/// A deterministic scatter in a square of half-side `half` around the origin, corners included.
fn scatter(half: f64, n: usize) -> Vec<(f64, f64)> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut v = vec![(-half, -half), (half, -half), (half, half), (-half, half)];
    v.extend((0..n).map(|_| (half * (2.0 * next() - 1.0), half * (2.0 * next() - 1.0))));
    v
}

#[test]
fn tin_reproduces_a_plane_from_scattered_points() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich();
    let h = |e: f64, n: f64| 300.0 + 0.1 * e - 0.05 * n;
    let mut csv = String::from("# a plane sampled at scattered points\neast_m,north_m,alt_m\n");
    for (e, n) in scatter(1000.0, 500) {
        csv += &format!("{e:.17},{n:.17},{:.17}\n", h(e, n));
    }
    std::fs::write(dir.path().join("plane.csv"), csv).unwrap();
    let t = open(dir.path(), "plane.csv", &f);
    assert_eq!(t.describe(), "TIN plane.csv (504 points, Delaunay)");
    for (e, n) in scatter(990.0, 1000) {
        let got = t.height_m(e, n).unwrap();
        assert!(
            (got - h(e, n)).abs() < 1e-9,
            "({e}, {n}): {got} vs {}",
            h(e, n)
        );
    }
    let msg = t.height_m(1001.0, 0.0).unwrap_err().to_string();
    assert!(
        msg.contains(
            "TIN plane.csv covers the convex hull of 504 points within east -1000.0..1000.0 m"
        ),
        "{msg}"
    );

    // The same plane given as lat/lon points (an .xyz, white-space separated, columns reordered).
    let mut xyz = String::from("alt_m lat lon\n");
    for (e, n) in scatter(1000.0, 300) {
        let (lat, lon) = f.local.map_to_latlon(e, n);
        xyz += &format!("{:.17} {lat:.15} {lon:.15}\n", h(e, n));
    }
    std::fs::write(dir.path().join("plane.xyz"), xyz).unwrap();
    let t = open(dir.path(), "plane.xyz", &f);
    for (e, n) in scatter(990.0, 300) {
        assert!((t.height_m(e, n).unwrap() - h(e, n)).abs() < 1e-6);
    }
}

#[test]
fn tin_interpolates_in_the_delaunay_triangle_that_holds_the_point() {
    let dir = tempfile::tempdir().unwrap();
    // A(0,0) 100, B(100,0) 200, C(0,100) 50, D(120,130) 0: D lies outside the circle through
    // A, B, C (centre (50, 50), radius 70.7), so the Delaunay triangles are ABC and BCD.
    // The map is in units of 10 m here.
    std::fs::write(
        dir.path().join("four.csv"),
        "east,north,alt_m\n0,0,100\n10,0,200\n0,10,50\n12,13,0\n",
    )
    .unwrap();
    let f = frame_at(47.397742, 8.545594, 10.0);
    let t = open(dir.path(), "four.csv", &f);
    // P = 0.5A + 0.2B + 0.3C = (20, 30) m: 0.5·100 + 0.2·200 + 0.3·50 = 105.
    assert!((t.height_m(20.0, 30.0).unwrap() - 105.0).abs() < 1e-9);
    // Q = 0.2B + 0.3C + 0.5D = (80, 95) m: 0.2·200 + 0.3·50 + 0.5·0 = 55.
    assert!((t.height_m(80.0, 95.0).unwrap() - 55.0).abs() < 1e-9);
    // On the shared edge BC, halfway: (200 + 50) / 2.
    assert!((t.height_m(50.0, 50.0).unwrap() - 125.0).abs() < 1e-9);
    assert!(matches!(
        t.height_m(-1.0, 50.0),
        Err(TerrainError::NotCovered { .. })
    ));
}

#[test]
fn point_files_that_cannot_be_triangulated_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich();
    for (text, expect) in [
        ("0,0,1\n1,0,2\n0,1,3\n", "line 1: there is no header line"),
        (
            "x,y,z\n0,0,1\n",
            "line 1: the header `x,y,z` must name the columns",
        ),
        (
            "east_m,north_m,alt_m\n0,0,1\n1,0\n",
            "line 3: 2 fields, but the header names 3",
        ),
        ("east_m,north_m,alt_m\n0,0,1\n1,0,2,3\n", "line 3: 4 fields"),
        (
            "east_m,north_m,alt_m\n0,0,1\n1,zero,2\n",
            "line 3: `zero` is not a finite number",
        ),
        (
            "east_m,north_m,alt_m\n0,0,1\n1,0,2\n0,1,3\n\n0,0,4\n",
            "line 2 and line 6 are at the same place with different heights",
        ),
        (
            "east_m,north_m,alt_m\n0,0,1\n1,1,2\n2,2,3\n",
            "lie on one line",
        ),
        (
            "east_m,north_m,alt_m\n0,0,1\n1,1,2\n0,0,1\n",
            "has 2 distinct points",
        ),
        ("# only a comment\n", "has no points"),
    ] {
        std::fs::write(dir.path().join("p.csv"), text).unwrap();
        let (_, msg) = file_message(open_err(dir.path(), "p.csv", &f));
        assert!(msg.contains(expect), "{text:?}: {msg}");
    }
    // A repeat with the same height is harmless.
    std::fs::write(
        dir.path().join("p.csv"),
        "east_m,north_m,alt_m\n0,0,1\n1,0,2\n0,1,3\n0,0,1\n",
    )
    .unwrap();
    assert_eq!(
        open(dir.path(), "p.csv", &f).describe(),
        "TIN p.csv (3 points, Delaunay)"
    );
}

fn bump(center: [f64; 2], a: f64, b: f64, c: f64, d: f64) -> BumpSpec {
    BumpSpec {
        center,
        a,
        b,
        c,
        d,
        rotation_deg: 0.0,
        shape: Shape::Rational,
    }
}

#[test]
fn bumps_add_on_top_of_a_file_and_of_flat_ground() {
    let dir = tempfile::tempdir().unwrap();
    plane_tile(dir.path(), 8);
    let f = frame_at(47.397742, 8.545594, 100.0);
    let spec = TerrainSpec {
        file: Some("N47E008.hgt".into()),
        bump: vec![bump([1.0, -2.0], 3.0, 2.0, 0.5, 0.25)],
        ..TerrainSpec::default()
    };
    let t = load(&spec, &f, 488.0, dir.path()).unwrap();
    assert_eq!(t.describe(), "SRTM N47E008.hgt + 1 analytic bumps");
    // At (250 m, -100 m) = (2.5, -1) map units: u = 1.5, v = 1; bump = 3 / (2 + 0.5·2.25 + 0.25)
    // map units = 100 · 3 / 3.375 m.
    let (lat, lon) = f.local.map_to_latlon(250.0, -100.0);
    let want = plane(lat, lon) + 100.0 * 3.0 / 3.375;
    assert!((t.height_m(250.0, -100.0).unwrap() - want).abs() < 1e-6);

    let flat = load(&TerrainSpec::default(), &f, 488.0, dir.path()).unwrap();
    assert_eq!(flat.describe(), "flat at 488.0 m AMSL");
    assert_eq!(flat.height_m(-12_345.0, 6_789.0).unwrap(), 488.0);
    let hill = TerrainSpec {
        bump: vec![bump([0.0, 0.0], 1.0, 4.0, 1.0, 1.0)],
        ..TerrainSpec::default()
    };
    let t = load(&hill, &f, 488.0, dir.path()).unwrap();
    assert!((t.height_m(0.0, 0.0).unwrap() - (488.0 + 25.0)).abs() < 1e-9);
}

#[test]
fn spec_mistakes_name_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich();
    let spec: TerrainSpec = toml::from_str("file = \"a.hgt\"\nfiles = [\"b.hgt\"]").unwrap();
    match load(&spec, &f, 488.0, dir.path()) {
        Err(TerrainError::Spec { key, message }) => {
            assert_eq!(key, "terrain.files");
            assert!(message.contains("not both"));
        }
        other => panic!("{:?}", other.err()),
    }
    for (b, key) in [
        (bump([0.0, 0.0], 1.0, 0.0, 1.0, 1.0), "terrain.bump[1].b"),
        (bump([0.0, 0.0], 1.0, 1.0, -1.0, 1.0), "terrain.bump[1].c"),
        (
            bump([0.0, f64::NAN], 1.0, 1.0, 1.0, 1.0),
            "terrain.bump[1].center",
        ),
    ] {
        let spec = TerrainSpec {
            bump: vec![bump([0.0, 0.0], 1.0, 1.0, 1.0, 1.0), b],
            ..TerrainSpec::default()
        };
        let err = load(&spec, &f, 488.0, dir.path()).err().unwrap();
        assert!(err.to_string().starts_with(&format!("{key}: ")), "{err}");
    }
    let listed: TerrainSpec = toml::from_str("files = [\"pts.csv\"]").unwrap();
    std::fs::write(dir.path().join("pts.csv"), "east_m,north_m,alt_m\n").unwrap();
    let (_, msg) = file_message(load(&listed, &f, 488.0, dir.path()).err().unwrap());
    assert!(msg.contains("give it alone as `file`"), "{msg}");
}
