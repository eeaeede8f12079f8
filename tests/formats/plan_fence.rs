//! The geofence and rally points in a `.plan`: byte-identical round trips, QGroundControl's
//! structure, QGC's acceptance rules (the model in `qgc_model`) applied to what we write, and
//! what QGC refuses (or loads but mavplan cannot carry) refused naming the JSON path.

use mavplan::fence::{Geofence, LatLonE7, RallyPoint, Zone};
use mavplan::formats::qgc;
use mavplan::mission::{Mission, Vehicle};
use mavplan_testkit::ZURICH;
use serde_json::{json, Value};

use super::qgc_model::qgc_load;
use super::*;

fn at(dlat: f64, dlon: f64) -> LatLonE7 {
    LatLonE7::from_deg(ZURICH.lat_deg + dlat, ZURICH.lon_deg + dlon)
}

/// A plane mission with every kind of zone, a return point and two rally points; the zones
/// are interleaved, which a `.plan` cannot keep (polygons come first on reading).
pub(crate) fn fenced(vehicle: Vehicle) -> Mission {
    let mut m = awkward(vehicle);
    let square = |d: f64| vec![at(-d, -d), at(-d, d), at(d, d), at(d, -d)];
    m.fence = Geofence {
        zones: vec![
            Zone::Polygon {
                inclusion: true,
                vertices: square(0.02),
            },
            Zone::Circle {
                inclusion: false,
                center: at(0.003, -0.004),
                radius_m: 120.5,
            },
            Zone::Polygon {
                inclusion: false,
                vertices: vec![
                    at(0.001, 0.001),
                    at(0.002, 0.004),
                    at(-0.0011111, 0.0033333),
                ],
            },
            Zone::Circle {
                inclusion: true,
                center: at(0.0, 0.0),
                radius_m: 2500.0,
            },
        ],
        return_point: Some(at(-0.0005, 0.0007)),
    };
    m.rally = vec![
        RallyPoint {
            position: at(0.0042, 0.0013),
            alt_m: 40.0,
        },
        RallyPoint {
            position: at(-0.0031, -0.0027),
            alt_m: 62.5,
        },
    ];
    m
}

/// The zones in the order a `.plan` gives them back: polygons, then circles.
fn plan_order(zones: &[Zone]) -> Vec<Zone> {
    let (mut p, c): (Vec<Zone>, Vec<Zone>) = zones
        .iter()
        .cloned()
        .partition(|z| matches!(z, Zone::Polygon { .. }));
    p.extend(c);
    p
}

#[test]
fn the_fence_and_rally_points_round_trip_byte_identical() {
    for vehicle in [Vehicle::Copter, Vehicle::Plane] {
        let m = fenced(vehicle);
        let text = qgc::to_string(&m).unwrap();
        let back = qgc::parse(&text).unwrap();
        assert_eq!(back.fence.zones, plan_order(&m.fence.zones));
        assert_eq!(back.fence.return_point, m.fence.return_point);
        assert_eq!(back.rally, m.rally);
        assert_same_items(&back.items, &m.items, ".plan with a fence");
        assert_eq!(qgc::to_string(&back).unwrap(), text, "write, read, write");
    }
}

#[test]
fn the_fence_is_written_as_qgroundcontrol_writes_it() {
    let m = fenced(Vehicle::Plane);
    let doc: Value = serde_json::from_str(&qgc::to_string(&m).unwrap()).unwrap();
    let fence = &doc["geoFence"];
    assert_eq!(fence["version"], 2);
    assert_eq!(
        fence["polygons"][1],
        json!({
            "inclusion": false,
            "polygon": [[47.398742, 8.546594], [47.399742, 8.549594], [47.3966309, 8.5489273]],
            "version": 1
        })
    );
    assert_eq!(
        fence["circles"][0],
        json!({"circle": {"center": [47.400742, 8.541594], "radius": 120.5}, "inclusion": false, "version": 1})
    );
    assert_eq!(fence["circles"][1]["circle"]["radius"], 2500);
    assert_eq!(fence["breachReturn"], json!([47.397242, 8.546294, 0]));
    assert_eq!(
        doc["rallyPoints"],
        json!({"version": 2, "points": [[47.401942, 8.546894, 40], [47.394642, 8.542894, 62.5]]})
    );
    // Without a return point there is no breachReturn, as QGC writes it.
    let mut m = m;
    m.fence.return_point = None;
    let doc: Value = serde_json::from_str(&qgc::to_string(&m).unwrap()).unwrap();
    assert!(doc["geoFence"].get("breachReturn").is_none());
}

#[test]
fn qgroundcontrols_loaders_accept_what_we_write_and_load_the_same_fence() {
    let m = fenced(Vehicle::Plane);
    let doc: Value = serde_json::from_str(&qgc::to_string(&m).unwrap()).unwrap();
    let q = qgc_load(&doc).unwrap();
    let deg = |p: LatLonE7| [p.lat_deg(), p.lon_deg()];
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9;
    let zones = plan_order(&m.fence.zones);
    assert_eq!(q.polygons.len() + q.circles.len(), zones.len());
    for (z, (inc, verts)) in zones.iter().zip(&q.polygons) {
        let Zone::Polygon {
            inclusion,
            vertices,
        } = z
        else {
            panic!("{z:?}")
        };
        assert_eq!(inc, inclusion);
        assert!(vertices.iter().zip(verts).all(|(v, q)| close(deg(*v), *q)));
        assert_eq!(vertices.len(), verts.len());
    }
    for (z, (inc, center_q, radius)) in zones[q.polygons.len()..].iter().zip(&q.circles) {
        let Zone::Circle {
            inclusion,
            center,
            radius_m,
        } = z
        else {
            panic!("{z:?}")
        };
        assert_eq!((inc, *radius as f32), (inclusion, *radius_m));
        assert!(close(deg(*center), *center_q));
    }
    let b = q.breach_return.unwrap();
    assert!(close(deg(m.fence.return_point.unwrap()), [b[0], b[1]]));
    assert_eq!(q.rally.len(), 2);
    for (r, q) in m.rally.iter().zip(&q.rally) {
        assert!(close(deg(r.position), [q[0], q[1]]));
        assert_eq!(q[2] as f32, r.alt_m);
    }
    // And an empty fence, as every mission without one writes it.
    let plain: Value =
        serde_json::from_str(&qgc::to_string(&awkward(Vehicle::Copter)).unwrap()).unwrap();
    assert_eq!(qgc_load(&plain).unwrap(), Default::default());
}

/// A change to a `.plan` document.
type Edit = Box<dyn Fn(&mut Value)>;

/// Our `.plan` of [`fenced`] with `edit` applied.
fn edited(edit: impl FnOnce(&mut Value)) -> (Value, String) {
    let mut doc: Value =
        serde_json::from_str(&qgc::to_string(&fenced(Vehicle::Plane)).unwrap()).unwrap();
    edit(&mut doc);
    let text = serde_json::to_string_pretty(&doc).unwrap();
    (doc, text)
}

#[test]
fn what_qgroundcontrol_refuses_we_refuse_naming_the_json_path() {
    let cases: Vec<(Edit, &str, &str)> = vec![
        (
            Box::new(|d| d["geoFence"]["version"] = json!(3)),
            "geoFence.version",
            "only version 2",
        ),
        (
            Box::new(|d| drop(d["geoFence"].as_object_mut().unwrap().remove("polygons"))),
            "geoFence",
            "has no \"polygons\"",
        ),
        (
            Box::new(|d| d["geoFence"]["polygons"] = json!({})),
            "geoFence.polygons",
            "expected an array",
        ),
        (
            Box::new(|d| {
                drop(
                    d["geoFence"]["polygons"][0]
                        .as_object_mut()
                        .unwrap()
                        .remove("version"),
                )
            }),
            "geoFence.polygons[0]",
            "has no \"version\"",
        ),
        (
            Box::new(|d| d["geoFence"]["polygons"][0]["version"] = json!(2)),
            "geoFence.polygons[0].version",
            "only version 1",
        ),
        (
            Box::new(|d| d["geoFence"]["polygons"][1]["inclusion"] = json!("yes")),
            "geoFence.polygons[1].inclusion",
            "true or false",
        ),
        (
            Box::new(|d| d["geoFence"]["polygons"][0] = json!([1, 2])),
            "geoFence.polygons[0]",
            "expected an object",
        ),
        (
            Box::new(|d| d["geoFence"]["polygons"][0]["polygon"][1] = json!([47.4, 8.5, 100])),
            "geoFence.polygons[0].polygon[1]",
            "has 3 values: expected 2",
        ),
        (
            Box::new(|d| d["geoFence"]["polygons"][0]["polygon"][2][1] = json!("8.5")),
            "geoFence.polygons[0].polygon[2][1]",
            "expected a number",
        ),
        (
            Box::new(|d| d["geoFence"]["circles"][0]["circle"]["radius"] = json!("50")),
            "geoFence.circles[0].circle.radius",
            "expected a number",
        ),
        (
            Box::new(|d| {
                drop(
                    d["geoFence"]["circles"][1]
                        .as_object_mut()
                        .unwrap()
                        .remove("circle"),
                )
            }),
            "geoFence.circles[1]",
            "has no \"circle\"",
        ),
        (
            Box::new(|d| d["geoFence"]["circles"][0]["version"] = json!(2)),
            "geoFence.circles[0].version",
            "only version 1",
        ),
        (
            Box::new(|d| d["geoFence"]["circles"][0]["circle"]["center"] = json!([47.4])),
            "geoFence.circles[0].circle.center",
            "has 1 values: expected 2",
        ),
        (
            Box::new(|d| d["geoFence"]["breachReturn"] = json!([47.4, 8.5])),
            "geoFence.breachReturn",
            "has 2 values: expected 3",
        ),
        (
            Box::new(|d| d["rallyPoints"]["version"] = json!(3)),
            "rallyPoints.version",
            "only version 2",
        ),
        (
            Box::new(|d| drop(d["rallyPoints"].as_object_mut().unwrap().remove("version"))),
            "rallyPoints",
            "has no \"version\"",
        ),
        (
            Box::new(|d| drop(d["rallyPoints"].as_object_mut().unwrap().remove("points"))),
            "rallyPoints",
            "has no \"points\"",
        ),
        (
            Box::new(|d| d["rallyPoints"]["points"][1] = json!([47.4, 8.5])),
            "rallyPoints.points[1]",
            "has 2 values: expected 3",
        ),
        (
            Box::new(|d| d["rallyPoints"]["points"][0][0] = json!(true)),
            "rallyPoints.points[0][0]",
            "expected a number",
        ),
    ];
    for (edit, path, needle) in &cases {
        let (doc, text) = edited(edit);
        assert!(
            qgc_load(&doc).is_err(),
            "QGC's model accepts the case for {path}"
        );
        let e = qgc::parse(&text).expect_err(path);
        assert_eq!(e.json_path, *path, "{e}");
        assert!(e.to_string().contains(needle), "{e}");
    }
}

#[test]
fn what_qgroundcontrol_loads_but_mavplan_cannot_carry_is_refused() {
    let cases: Vec<(Edit, &str, &str)> = vec![
        (
            Box::new(|d| {
                d["geoFence"]["polygons"][1]["polygon"]
                    .as_array_mut()
                    .unwrap()
                    .pop();
            }),
            "geoFence.polygons[1].polygon",
            "has 2 vertices: a polygon needs at least 3",
        ),
        // QGC ignores a version 1 fence altogether: it would not be uploaded.
        (
            Box::new(|d| d["geoFence"]["version"] = json!(1)),
            "geoFence.version",
            "only version 2",
        ),
        (
            Box::new(|d| d["geoFence"]["polygons"][0]["polygon"][0][0] = Value::Null),
            "geoFence.polygons[0].polygon[0][0]",
            "is null",
        ),
        (
            Box::new(|d| d["geoFence"]["circles"][1]["circle"]["radius"] = json!(0)),
            "geoFence.circles[1].circle.radius",
            "positive",
        ),
        (
            Box::new(|d| d["rallyPoints"]["points"][0][2] = Value::Null),
            "rallyPoints.points[0][2]",
            "is null",
        ),
        (
            Box::new(|d| d["rallyPoints"]["points"][0][1] = json!(190)),
            "rallyPoints.points[0][1]",
            "-180 to 180",
        ),
    ];
    for (edit, path, needle) in &cases {
        let (doc, text) = edited(edit);
        assert!(
            qgc_load(&doc).is_ok(),
            "QGC's model refuses the case for {path}"
        );
        let e = qgc::parse(&text).expect_err(path);
        assert_eq!(e.json_path, *path, "{e}");
        assert!(e.to_string().contains(needle), "{e}");
    }
}

#[test]
fn extra_keys_are_ignored_as_qgroundcontrol_ignores_them() {
    let (doc, text) = edited(|d| {
        d["geoFence"]["polygons"][0]["colour"] = json!("red");
        d["geoFence"]["circles"][0]["circle"]["note"] = json!(1);
        d["rallyPoints"]["extra"] = json!([]);
    });
    qgc_load(&doc).unwrap();
    let back = qgc::parse(&text).unwrap();
    let m = fenced(Vehicle::Plane);
    assert_eq!(back.fence.zones, plan_order(&m.fence.zones));
    assert_eq!(back.rally, m.rally);
}

/// A fence and rally points as QGroundControl saves them: keys sorted, its default altitude on
/// the breach return point (which ArduPilot does not keep, so it is not read).
const QGC_FENCE: &str = r#"{
    "circles": [
        { "circle": { "center": [47.3985, 8.5449], "radius": 85.25 }, "inclusion": false, "version": 1 }
    ],
    "polygons": [
        { "inclusion": true, "polygon": [[47.39, 8.53], [47.39, 8.56], [47.405, 8.56], [47.405, 8.53]], "version": 1 }
    ],
    "breachReturn": [47.3971, 8.5462, 50],
    "version": 2
}"#;

#[test]
fn a_fence_written_by_qgroundcontrol_reads() {
    let doc = json!({
        "fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
        "mission": {"version": 2, "firmwareType": 3, "vehicleType": 1, "plannedHomePosition": [47.3977419, 8.5455938, 488.1], "items": []},
        "geoFence": serde_json::from_str::<Value>(QGC_FENCE).unwrap(),
        "rallyPoints": {"points": [[47.4001, 8.5501, 45]], "version": 2},
    });
    qgc_load(&doc).unwrap();
    let m = qgc::parse(&doc.to_string()).unwrap();
    let e7 = |lat: f64, lon: f64| LatLonE7::from_deg(lat, lon);
    assert_eq!(
        m.fence,
        Geofence {
            zones: vec![
                Zone::Polygon {
                    inclusion: true,
                    vertices: vec![
                        e7(47.39, 8.53),
                        e7(47.39, 8.56),
                        e7(47.405, 8.56),
                        e7(47.405, 8.53)
                    ],
                },
                Zone::Circle {
                    inclusion: false,
                    center: e7(47.3985, 8.5449),
                    radius_m: 85.25
                },
            ],
            return_point: Some(e7(47.3971, 8.5462)),
        }
    );
    assert_eq!(
        m.rally,
        vec![RallyPoint {
            position: e7(47.4001, 8.5501),
            alt_m: 45.0
        }]
    );
}

#[test]
fn qgroundcontrol_accepts_the_bundled_missions_planned_fences() {
    for name in ["paper-fig2", "zurich-dem"] {
        let (text, path) = mavplan_testkit::missions::fenced(name);
        let m = mavplan_testkit::missions::plan_text(&text, &path);
        assert!(m.fence.zones.len() >= 2 && m.rally.len() >= 2, "{name}");
        let doc: Value = serde_json::from_str(&qgc::to_string(&m).unwrap()).unwrap();
        let loaded = qgc_load(&doc).unwrap_or_else(|e| panic!("{name}: QGC would refuse: {e}"));
        assert_eq!(loaded.polygons.len(), m.fence.zones.len(), "{name}");
        for ((inclusion, ring), zone) in loaded.polygons.iter().zip(&m.fence.zones) {
            let Zone::Polygon {
                inclusion: want,
                vertices,
            } = zone
            else {
                panic!("{name}: the planned zones are polygons");
            };
            assert_eq!(inclusion, want);
            assert_eq!(ring.len(), vertices.len());
            for (q, v) in ring.iter().zip(vertices) {
                assert_eq!(LatLonE7::from_deg(q[0], q[1]), *v, "{name}");
            }
        }
        assert_eq!(loaded.rally.len(), m.rally.len());
        for (q, r) in loaded.rally.iter().zip(&m.rally) {
            assert_eq!(LatLonE7::from_deg(q[0], q[1]), r.position);
            assert_eq!(q[2], f64::from(r.alt_m));
        }
    }
}
