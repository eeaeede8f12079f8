//! Scattered points triangulated with Delaunay and interpolated barycentrically.

use super::*;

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
    let f = zurich(1.0);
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
    let f = zurich(10.0);
    let t = open(dir.path(), "four.csv", &f);
    // P = 0.5A + 0.2B + 0.3C = (20, 30) m: 0.5·100 + 0.2·200 + 0.3·50 = 105.
    assert!((t.height_m(20.0, 30.0).unwrap() - 105.0).abs() < 1e-9);
    // Q = 0.2B + 0.3C + 0.5D = (80, 95) m: 0.2·200 + 0.3·50 + 0.5·0 = 55.
    assert!((t.height_m(80.0, 95.0).unwrap() - 55.0).abs() < 1e-9);
    // On the shared edge BC, halfway: (200 + 50) / 2.
    assert!((t.height_m(50.0, 50.0).unwrap() - 125.0).abs() < 1e-9);
    assert_not_covered(&*t, (-1.0, 50.0));
}

#[test]
fn point_files_that_cannot_be_triangulated_are_refused_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let f = zurich(1.0);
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
