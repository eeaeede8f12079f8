//! The geofence on the map: exclusion zones filled and outlined where their vertices are,
//! circles as polygons at their radius, inclusion zones dashed, the return point and rally
//! points marked, and the key naming each; bad zones refused.

use mavplan::formats::svg::{MapFence, MapZone};

use super::*;

/// The paper map with an inclusion box round everything, an exclusion triangle and circle, a
/// return point and two rally points (map units; 1 unit = 100 m).
fn fenced_map(field: &Field) -> MapInput<'_> {
    MapInput {
        fence: MapFence {
            zones: vec![
                MapZone::Polygon {
                    inclusion: true,
                    vertices: vec![[-5.5, -6.0], [5.5, -6.0], [5.5, 5.0], [-5.5, 5.0]],
                },
                MapZone::Polygon {
                    inclusion: false,
                    vertices: vec![[-4.5, 0.5], [-2.0, 0.5], [-3.5, 3.0]],
                },
                MapZone::Circle {
                    inclusion: false,
                    center: [3.5, -3.0],
                    radius: 1.2,
                },
            ],
            return_point: Some([-4.0, -5.0]),
            rally: vec![[4.5, 0.0], [-1.0, 4.2]],
        },
        ..paper_map(field)
    }
}

/// The filled polygons of the exclusion zones.
fn exclusions<'a, 'i>(doc: &'a Document<'i>) -> Vec<Node<'a, 'i>> {
    coloured(doc, "polygon", "fill", VERMILLION)
        .into_iter()
        .filter(|p| points(*p).len() >= 3)
        .filter(|p| {
            p.attribute("opacity")
                .is_some_and(|o| o.parse::<f64>().unwrap() < 0.5)
        })
        .collect()
}

#[test]
fn zones_and_points_are_drawn_where_they_are() {
    let field = paper_field();
    let input = fenced_map(&field);
    let svg = map_svg(&input).unwrap();
    keep("map-fence.svg", &svg);
    let doc = parse(&svg);
    let (ax, ay) = (axis(&doc, true), axis(&doc, false));
    let px = |p: [f64; 2]| (ax.px(p[0] * paper::UNIT_M), ay.px(p[1] * paper::UNIT_M));

    let zones = exclusions(&doc);
    assert_eq!(zones.len(), 2, "the triangle and the circle");
    let triangle = zones
        .iter()
        .find(|p| points(**p).len() == 3)
        .expect("the triangle");
    for (got, want) in points(*triangle)
        .iter()
        .zip([[-4.5, 0.5], [-2.0, 0.5], [-3.5, 3.0]])
    {
        let want = px(want);
        assert!(
            (got.0 - want.0).abs() <= 1.0 && (got.1 - want.1).abs() <= 1.0,
            "{got:?} vs {want:?}"
        );
    }
    let circle = zones
        .iter()
        .find(|p| points(**p).len() > 3)
        .expect("the circle");
    let c = px([3.5, -3.0]);
    let r_px = 1.2 * paper::UNIT_M * ax.k.abs();
    for p in points(*circle) {
        let d = (p.0 - c.0).hypot(p.1 - c.1);
        assert!(
            (d - r_px).abs() <= 1.0,
            "a circle vertex {d} px from the centre, not {r_px}"
        );
    }
    // Each exclusion zone has a solid outline of its colour.
    let outlines = coloured(&doc, "polyline", "stroke", VERMILLION);
    assert!(outlines.len() >= 2, "{} outlines", outlines.len());

    // The inclusion box: green dashes along its edges, and nowhere else on the map.
    let dashes: Vec<(f64, f64)> = in_plot(
        coloured(&doc, "polyline", "stroke", GREEN),
        frame(&doc),
        None,
    )
    .into_iter()
    .flat_map(points)
    .collect();
    let edges: Vec<(f64, f64)> = [
        [-5.5, -6.0],
        [5.5, -6.0],
        [5.5, 5.0],
        [-5.5, 5.0],
        [-5.5, -6.0],
    ]
    .into_iter()
    .map(px)
    .collect();
    assert!(dashes.len() > 20, "{} dash points", dashes.len());
    assert!(
        dashes.iter().all(|p| distance_to(*p, &edges) <= 1.5),
        "dashes off the box"
    );

    // The markers: an orange square at each rally point, a vermillion diamond at the return
    // point, both opaque.
    let opaque = |colour: &str| -> Vec<(f64, f64)> {
        coloured(&doc, "polygon", "fill", colour)
            .into_iter()
            .filter(|p| p.attribute("opacity").is_none_or(|o| o == "1"))
            .filter(|p| points(*p).len() == 4)
            .map(centre_of_polygon)
            .collect()
    };
    let f = frame(&doc);
    let on_map = |v: Vec<(f64, f64)>| v.into_iter().filter(|p| f.contains(*p)).collect::<Vec<_>>();
    let rally = on_map(opaque(ORANGE));
    assert_eq!(rally.len(), 2, "{rally:?}");
    for (got, want) in rally.iter().zip([[4.5, 0.0], [-1.0, 4.2]]) {
        let want = px(want);
        assert!((got.0 - want.0).abs() <= 1.0 && (got.1 - want.1).abs() <= 1.0);
    }
    let ret = on_map(opaque(VERMILLION));
    assert_eq!(ret.len(), 1, "{ret:?}");
    let want = px([-4.0, -5.0]);
    assert!((ret[0].0 - want.0).abs() <= 1.0 && (ret[0].1 - want.1).abs() <= 1.0);

    for entry in [
        "geofence: keep out (2)",
        "geofence: stay inside (1)",
        "fence return point",
        "rally points (2)",
    ] {
        label(&doc, entry);
    }
}

#[test]
fn a_map_without_a_fence_has_no_fence_in_its_key() {
    let field = paper_field();
    let doc_svg = map_svg(&paper_map(&field)).unwrap();
    let doc = parse(&doc_svg);
    assert!(labels_with(&doc, "geofence").is_empty());
    assert!(labels_with(&doc, "rally").is_empty());
    assert!(exclusions(&doc).is_empty());
}

#[test]
fn bad_zones_are_refused_naming_them() {
    let field = paper_field();
    let mut input = fenced_map(&field);
    input.fence.zones[1] = MapZone::Polygon {
        inclusion: false,
        vertices: vec![[0.0, 0.0], [1.0, 1.0]],
    };
    let e = map_svg(&input).unwrap_err();
    assert_eq!(e.what, "map.fence.zones[1]");
    assert!(e.message.contains("has 2 vertices"), "{e}");
    let mut input = fenced_map(&field);
    input.fence.zones[2] = MapZone::Circle {
        inclusion: true,
        center: [0.0, 0.0],
        radius: -1.0,
    };
    assert_eq!(
        map_svg(&input).unwrap_err().what,
        "map.fence.zones[2].radius"
    );
    let mut input = fenced_map(&field);
    input.fence.rally[1] = [f64::NAN, 0.0];
    assert_eq!(map_svg(&input).unwrap_err().what, "map.fence.rally[1]");
}
