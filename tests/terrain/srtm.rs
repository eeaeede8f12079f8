//! SRTM .hgt tiles: orientation, naming, voids, mosaics, refusals.

use mavplan::geo::Geodetic;
use mavplan_testkit::map_frame;

use super::*;

#[test]
fn srtm_tile_is_bilinear_exact_on_a_plane_with_rows_north_to_south() {
    let dir = tempfile::tempdir().unwrap();
    plane_tile(dir.path(), 8);
    let f = zurich(1.0);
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
    let origin = Geodetic {
        lat_deg: -32.5,
        lon_deg: -70.5,
        alt_m: 488.0,
    };
    let f = map_frame(origin, 1.0);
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
    let f = zurich(1.0);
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
    let f = zurich(1.0);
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
    let f = zurich(1.0);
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
    assert_not_covered(&*t, at(&f, 47.4, 8.99));
}

#[test]
fn srtm_files_that_cannot_be_tiles_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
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
