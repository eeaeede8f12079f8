//! GeoJSON: structure checked with serde_json and Python's json, and refusals.

use mavplan::formats::geojson::{self, GeoJsonInput, HazardFeature, WaypointFeature};
use mavplan::risk::Shape;
use serde_json::Value;

use super::*;

pub(crate) fn geo_input() -> GeoJsonInput {
    GeoJsonInput {
        name: "paper-fig2".into(),
        path: vec![(47.3950, 8.5420), (47.3961, 8.5433), (47.3980, 8.5460)],
        waypoints: vec![
            WaypointFeature {
                seq: 3,
                lat_deg: 47.3950,
                lon_deg: 8.5420,
                alt_amsl_m: 548.0,
                alt_rel_m: 60.0,
                time_s: 0.0,
            },
            WaypointFeature {
                seq: 4,
                lat_deg: 47.3980,
                lon_deg: 8.5460,
                alt_amsl_m: 560.25,
                alt_rel_m: 72.25,
                time_s: 31.5,
            },
        ],
        hazards: vec![HazardFeature {
            index: 0,
            lat_deg: 47.3965,
            lon_deg: 8.5440,
            a: 4.0,
            b: 1.0,
            c: 1.0,
            d: 0.5,
            rotation_deg: 30.0,
            shape: Shape::Gaussian,
        }],
        start: (47.3950, 8.5420),
        goal: (47.3980, 8.5460),
        fence: Default::default(),
        rally: Vec::new(),
    }
}

#[test]
fn geojson_is_a_feature_collection_of_path_waypoints_hazards_start_goal() {
    let input = geo_input();
    let doc: Value = serde_json::from_str(&geojson::to_string(&input).unwrap()).unwrap();
    assert_eq!(doc["type"], "FeatureCollection");
    assert_eq!(doc["name"], "paper-fig2");
    let features = doc["features"].as_array().unwrap();
    let kinds: Vec<&str> = features
        .iter()
        .map(|f| f["properties"]["kind"].as_str().unwrap())
        .collect();
    assert_eq!(
        kinds,
        ["path", "waypoint", "waypoint", "hazard", "start", "goal"]
    );
    assert!(features.iter().all(|f| f["type"] == "Feature"));
    assert_eq!(features[0]["geometry"]["type"], "LineString");
    assert_eq!(
        features[0]["geometry"]["coordinates"][0],
        serde_json::json!([8.542, 47.395]),
        "[lon, lat]"
    );
    assert_eq!(
        features[0]["geometry"]["coordinates"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    let w = &features[2];
    assert_eq!(
        w["geometry"],
        serde_json::json!({"type": "Point", "coordinates": [8.546, 47.398]})
    );
    assert_eq!(w["properties"]["seq"], 4);
    assert_eq!(w["properties"]["alt_amsl_m"], 560.25);
    assert_eq!(w["properties"]["alt_rel_m"], 72.25);
    assert_eq!(w["properties"]["time_s"], 31.5);
    let h = &features[3]["properties"];
    assert_eq!(
        (h["a"].as_f64(), h["d"].as_f64(), h["rotation_deg"].as_f64()),
        (Some(4.0), Some(0.5), Some(30.0))
    );
    assert_eq!(h["shape"], "gaussian");
    assert_eq!(
        features[5]["geometry"]["coordinates"],
        serde_json::json!([8.546, 47.398])
    );

    let dir = tmp();
    let file = dir.path().join("m.geojson");
    geojson::write(&file, &input).unwrap();
    let py = python("json_check.py", &["geojson", file.to_str().unwrap()]);
    assert_eq!(
        py["kinds"],
        serde_json::json!({"path": 1, "waypoint": 2, "hazard": 1, "start": 1, "goal": 1})
    );
    assert_eq!(py["path_first"], serde_json::json!([8.542, 47.395]));
}

#[test]
fn geojson_refuses_what_json_cannot_say() {
    let mut input = geo_input();
    input.path.truncate(1);
    assert_eq!(geojson::to_string(&input).unwrap_err().what, "path");
    let mut input = geo_input();
    input.waypoints[1].alt_amsl_m = f64::NAN;
    assert_eq!(
        geojson::to_string(&input).unwrap_err().what,
        "waypoints[1].alt_amsl_m"
    );
    let mut input = geo_input();
    input.goal = (91.0, 8.0);
    assert!(geojson::to_string(&input)
        .unwrap_err()
        .to_string()
        .starts_with("goal: latitude 91"));
}
