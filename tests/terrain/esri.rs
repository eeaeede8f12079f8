//! ESRI ASCII grids: registration, NODATA, truncation, projection.

use super::*;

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
    let f = zurich(1.0);
    let corner = open(dir.path(), "corner.asc", &f);
    let centre = open(dir.path(), "centre.asc", &f);
    assert_eq!(corner.describe(), "ESRI grid corner.asc");
    // Inside the cell centres' hull: 47.3505..47.4295, 8.5005..8.5995.
    let pts = spread_latlon(&f, (47.351, 0.078), (8.501, 0.098), 40, 7);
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
    assert_not_covered(&*corner, at(&f, 47.4301, 8.55));
}

#[test]
fn esri_nodata_truncation_and_projection_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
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
