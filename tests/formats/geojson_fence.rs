//! The geofence and rally points in the GeoJSON: zones as closed counter-clockwise Polygon
//! features (a circle as a 64-gon on the sphere with its centre and radius), the return point
//! and the rally points as Points, and refusals.

use mavplan::fence::{Geofence, LatLonE7, RallyPoint, Zone};
use mavplan::formats::geojson;
use serde_json::{json, Value};

use super::geojson::geo_input;
use super::{python, tmp};

fn e7(lat: f64, lon: f64) -> LatLonE7 {
    LatLonE7::from_deg(lat, lon)
}

fn fenced() -> geojson::GeoJsonInput {
    let mut input = geo_input();
    input.fence = Geofence {
        zones: vec![
            // Clockwise as given: the GeoJSON ring must come out counter-clockwise.
            Zone::Polygon {
                inclusion: true,
                vertices: vec![
                    e7(47.39, 8.53),
                    e7(47.405, 8.53),
                    e7(47.405, 8.56),
                    e7(47.39, 8.56),
                ],
            },
            Zone::Circle {
                inclusion: false,
                center: e7(47.3965, 8.544),
                radius_m: 150.0,
            },
        ],
        return_point: Some(e7(47.3955, 8.5425)),
    };
    input.rally = vec![RallyPoint {
        position: e7(47.3991, 8.5471),
        alt_m: 45.5,
    }];
    input
}

/// Great-circle distance on the mean sphere, metres.
fn haversine(a: [f64; 2], b: [f64; 2]) -> f64 {
    let (p1, p2) = (a[1].to_radians(), b[1].to_radians());
    let (dp, dl) = (p2 - p1, (b[0] - a[0]).to_radians());
    let h = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * 6_371_008.8 * h.sqrt().asin()
}

fn lon_lat(v: &Value) -> [f64; 2] {
    [v[0].as_f64().unwrap(), v[1].as_f64().unwrap()]
}

/// Twice the signed area of a closed ring of [lon, lat]: positive is counter-clockwise.
fn signed_area(ring: &[Value]) -> f64 {
    ring.windows(2)
        .map(|w| {
            let (a, b) = (lon_lat(&w[0]), lon_lat(&w[1]));
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

#[test]
fn zones_rally_and_return_point_are_features() {
    let doc: Value = serde_json::from_str(&geojson::to_string(&fenced()).unwrap()).unwrap();
    let features = doc["features"].as_array().unwrap();
    let kinds: Vec<&str> = features
        .iter()
        .map(|f| f["properties"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        [
            "path",
            "waypoint",
            "waypoint",
            "hazard",
            "start",
            "goal",
            "fence",
            "fence",
            "fence_return",
            "rally"
        ]
    );

    let poly = &features[6];
    assert_eq!(poly["geometry"]["type"], "Polygon");
    assert_eq!(
        poly["properties"],
        json!({"kind": "fence", "zone": "inclusion", "shape": "polygon", "index": 0})
    );
    let ring = poly["geometry"]["coordinates"][0].as_array().unwrap();
    assert_eq!(ring.len(), 5, "4 vertices, closed");
    assert_eq!(ring[0], ring[4]);
    assert!(signed_area(ring) > 0.0, "counter-clockwise (RFC 7946)");
    let mut corners: Vec<[f64; 2]> = ring[..4].iter().map(lon_lat).collect();
    corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
    assert_eq!(
        corners,
        [[8.53, 47.39], [8.53, 47.405], [8.56, 47.39], [8.56, 47.405]]
    );

    let circle = &features[7];
    let p = &circle["properties"];
    assert_eq!(
        (&p["zone"], &p["shape"], &p["index"]),
        (&json!("exclusion"), &json!("circle"), &json!(1))
    );
    assert_eq!(p["center"], json!([8.544, 47.3965]));
    assert_eq!(p["radius_m"], 150.0);
    let ring = circle["geometry"]["coordinates"][0].as_array().unwrap();
    assert_eq!(ring.len(), geojson::CIRCLE_SIDES + 1);
    assert_eq!(ring[0], ring[geojson::CIRCLE_SIDES]);
    assert!(signed_area(ring) > 0.0, "counter-clockwise");
    for v in ring {
        let d = haversine([8.544, 47.3965], lon_lat(v));
        assert!(
            (d - 150.0).abs() < 0.01,
            "vertex {v} is {d} m from the centre"
        );
    }

    assert_eq!(
        features[8]["geometry"],
        json!({"type": "Point", "coordinates": [8.5425, 47.3955]})
    );
    assert_eq!(
        features[9]["geometry"],
        json!({"type": "Point", "coordinates": [8.5471, 47.3991]})
    );
    assert_eq!(
        features[9]["properties"],
        json!({"kind": "rally", "index": 0, "alt_rel_m": 45.5})
    );
}

#[test]
fn a_bad_zone_is_refused_naming_it() {
    let mut input = fenced();
    input.fence.zones[1] = Zone::Circle {
        inclusion: true,
        center: e7(47.0, 8.0),
        radius_m: 0.0,
    };
    assert_eq!(
        geojson::to_string(&input).unwrap_err().what,
        "fence.zones[1].radius_m"
    );
    let mut input = fenced();
    input.fence.zones[0] = Zone::Polygon {
        inclusion: false,
        vertices: vec![e7(47.0, 8.0), e7(47.1, 8.0)],
    };
    let e = geojson::to_string(&input).unwrap_err();
    assert_eq!(e.what, "fence.zones[0]");
    assert!(e.message.contains("has 2 vertices"), "{e}");
    let mut input = fenced();
    input.rally[0].alt_m = f32::NAN;
    assert_eq!(
        geojson::to_string(&input).unwrap_err().what,
        "rally[0].alt_rel_m"
    );
}

#[test]
fn the_bundled_missions_fences_are_strict_geojson_polygons() {
    for name in ["paper-fig2", "zurich-dem"] {
        let (text, path) = mavplan_testkit::missions::fenced(name);
        let spec = mavplan::spec::parse(&text, &path).unwrap();
        let planned = mavplan::pipeline::plan_mission(spec, &mavplan::progress::Silent).unwrap();
        let dir = tmp();
        let files = mavplan::pipeline::render(&planned, dir.path()).unwrap();
        let (file, bytes) = files
            .iter()
            .find(|(p, _)| p.extension().is_some_and(|e| e == "geojson"))
            .unwrap();
        std::fs::write(file, bytes).unwrap();
        let py = python("json_check.py", &["geojson", file.to_str().unwrap()]);
        let kinds = &py["kinds"];
        assert_eq!(
            kinds["fence"].as_u64(),
            Some(planned.mission.fence.zones.len() as u64),
            "{name}: {kinds}"
        );
        assert_eq!(
            kinds["rally"].as_u64(),
            Some(planned.mission.rally.len() as u64),
            "{name}: {kinds}"
        );
    }
}
