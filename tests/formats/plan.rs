//! QGroundControl `.plan`: round trips, QGC's structure, files QGC wrote, and refusals
//! naming the JSON path.

use std::fs;

use mavplan::formats::{self, qgc, wpl, FormatError};
use mavplan::mission::{Mission, MissionItem, Vehicle};
use mavplan_testkit::ZURICH;
use serde_json::Value;

use super::*;

#[test]
fn plan_round_trips_through_items() {
    for vehicle in [Vehicle::Copter, Vehicle::Plane] {
        let m = awkward(vehicle);
        let text = qgc::to_string(&m).unwrap();
        let back = qgc::parse(&text).unwrap();
        assert_eq!(back.vehicle, vehicle);
        assert_same_items(&back.items, &m.items, ".plan round trip");
        assert_eq!(
            qgc::to_string(&back).unwrap(),
            text,
            "plan -> items -> plan is identical"
        );
    }
}

#[test]
fn plan_has_qgroundcontrols_structure() {
    let m = awkward(Vehicle::Copter);
    let doc: Value = serde_json::from_str(&qgc::to_string(&m).unwrap()).unwrap();
    assert_eq!(doc["fileType"], "Plan");
    assert_eq!(doc["version"], 1);
    assert_eq!(doc["groundStation"], "mavplan");
    assert_eq!(
        doc["geoFence"],
        serde_json::json!({"version": 2, "circles": [], "polygons": []})
    );
    assert_eq!(
        doc["rallyPoints"],
        serde_json::json!({"version": 2, "points": []})
    );
    let mission = &doc["mission"];
    assert_eq!(mission["version"], 2);
    assert_eq!(mission["firmwareType"], 3);
    assert_eq!(mission["vehicleType"], 2);
    assert_eq!(
        mission["hoverSpeed"].as_f64().unwrap() as f32,
        13.7,
        "copter: planned speed is hoverSpeed"
    );
    assert_eq!(mission["cruiseSpeed"], 15);
    assert_eq!(
        mission["globalPlanAltitudeMode"], 0,
        "frames 3, 0 and 10 mixed"
    );
    assert_eq!(
        mission["plannedHomePosition"],
        serde_json::json!([ZURICH.lat_deg, ZURICH.lon_deg, 488])
    );
    let items = mission["items"].as_array().unwrap();
    assert_eq!(items.len(), m.items.len() - 1, "home is not an item");
    for (i, it) in items.iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["doJumpId"], i + 1);
        assert_eq!(it["autoContinue"], true);
        assert_eq!(it["params"].as_array().unwrap().len(), 7);
    }
    // takeoff (frame 3): relative; NaN yaw is null.
    assert_eq!(items[0]["AltitudeMode"], 1);
    assert_eq!(items[0]["Altitude"], 30);
    assert_eq!(
        items[0]["params"],
        serde_json::json!([0, 0, 0, null, 0, 0, 30])
    );
    assert!(items[0]["AMSLAltAboveTerrain"].is_null());
    // DO_CHANGE_SPEED and RTL carry no altitude keys.
    assert_eq!(
        items[1]["params"],
        serde_json::json!([1, 13.7, -1, 0, 0, 0, 0])
    );
    for i in [1, 6] {
        assert!(items[i].get("AltitudeMode").is_none(), "item {i}");
        assert!(items[i].get("Altitude").is_none(), "item {i}");
    }
    assert_eq!(
        items[2]["params"],
        serde_json::json!([0, 0, 0, null, 47.3981234, 8.5462347, 61.37])
    );
    assert_eq!(items[4]["AltitudeMode"], 2, "frame 0: absolute");
    assert_eq!(items[5]["AltitudeMode"], 4, "frame 10: terrain frame");

    let plane: Value =
        serde_json::from_str(&qgc::to_string(&awkward(Vehicle::Plane)).unwrap()).unwrap();
    assert_eq!(plane["mission"]["vehicleType"], 1);
    assert_eq!(
        plane["mission"]["cruiseSpeed"].as_f64().unwrap() as f32,
        13.7,
        "plane: cruiseSpeed"
    );
    assert_eq!(plane["mission"]["hoverSpeed"], 5);

    // Python's json module (strict: no NaN tokens) agrees.
    let dir = tmp();
    let file = dir.path().join("m.plan");
    qgc::write(&file, &m).unwrap();
    let py = python("json_check.py", &["plan", file.to_str().unwrap()]);
    assert_eq!(py["items"], m.items.len() - 1);
    assert_eq!(
        py["commands"],
        serde_json::json!([22, 178, 16, 16, 16, 16, 20])
    );
    assert_eq!(py["fence"], serde_json::json!([0, 0]));
}

#[test]
fn plan_and_waypoints_of_one_mission_carry_the_same_items() {
    let dir = tmp();
    let m = awkward(Vehicle::Plane);
    let (w, p) = (dir.path().join("m.waypoints"), dir.path().join("m.plan"));
    wpl::write(&w, &m.items).unwrap();
    qgc::write(&p, &m).unwrap();
    let from_wpl = formats::read_mission(&w).unwrap();
    let from_plan = formats::read_mission(&p).unwrap();
    assert_same_items(&from_wpl.items, &from_plan.items, ".waypoints vs .plan");
    assert_same_items(&from_plan.items, &m.items, ".plan vs the mission");
    assert_eq!(from_plan.vehicle, Vehicle::Plane);
    assert!(matches!(
        formats::read_mission(&dir.path().join("m.kml")),
        Err(FormatError::UnknownExtension { .. })
    ));
}

/// A plan as QGroundControl 4.x saves it (keys sorted, 4-space indent, NaN as null).
const QGC_PLAN: &str = r#"{
    "fileType": "Plan",
    "geoFence": { "circles": [], "polygons": [], "version": 2 },
    "groundStation": "QGroundControl",
    "mission": {
        "cruiseSpeed": 15,
        "firmwareType": 3,
        "globalPlanAltitudeMode": 1,
        "hoverSpeed": 5,
        "items": [
            { "AMSLAltAboveTerrain": null, "Altitude": 50, "AltitudeMode": 1, "autoContinue": true,
              "command": 22, "doJumpId": 1, "frame": 3, "params": [0, 0, 0, null, 0, 0, 50], "type": "SimpleItem" },
            { "AMSLAltAboveTerrain": null, "Altitude": 50, "AltitudeMode": 1, "autoContinue": true,
              "command": 16, "doJumpId": 2, "frame": 3,
              "params": [0, 0, 0, null, 47.39690359, 8.54521264, 50], "type": "SimpleItem" },
            { "AMSLAltAboveTerrain": 540.5, "Altitude": 60, "AltitudeMode": 3, "autoContinue": true,
              "command": 16, "doJumpId": 3, "frame": 0,
              "params": [0, 0, 0, null, 47.3975, 8.5461, 540.5], "type": "SimpleItem" },
            { "autoContinue": true, "command": 20, "doJumpId": 4, "frame": 2,
              "params": [0, 0, 0, 0, 0, 0, 0], "type": "SimpleItem" }
        ],
        "plannedHomePosition": [47.3977419, 8.5455938, 488.1],
        "vehicleType": 2,
        "version": 2
    },
    "rallyPoints": { "points": [], "version": 2 },
    "version": 1
}"#;

#[test]
fn a_plan_written_by_qgroundcontrol_reads() {
    let m = qgc::parse(QGC_PLAN).unwrap();
    assert_eq!(m.vehicle, Vehicle::Copter);
    assert_eq!(m.items.len(), 5);
    assert_same_items(
        &m.items[..1],
        &[qgc::home_item(473_977_419, 85_455_938, 488.1)],
        "home",
    );
    assert_eq!(
        (m.items[2].lat_e7, m.items[2].lon_e7, m.items[2].alt_m),
        (473_969_036, 85_452_126, 50.0)
    );
    assert!(m.items[2].params[3].is_nan());
    assert_eq!(
        (m.items[3].frame, m.items[3].alt_m),
        (0, 540.5),
        "calculated-above-terrain: AMSL in params[6]"
    );
    assert_eq!((m.items[4].command, m.items[4].frame), (20, 2));
}

#[test]
fn bad_plans_are_refused_naming_the_json_path() {
    // QGC_PLAN with the first `from` (which must be there) replaced by `to`.
    let edit = |from: &str, to: &str| {
        assert!(QGC_PLAN.contains(from), "{from}");
        QGC_PLAN.replacen(from, to, 1)
    };
    let cases: Vec<(String, &str, &str)> = vec![
        ("{ not json".into(), "", "not valid JSON"),
        (
            edit(r#""fileType": "Plan""#, r#""fileType": "Mission""#),
            "fileType",
            "expected \"Plan\"",
        ),
        (
            edit(r#""version": 1"#, r#""version": 3"#),
            "version",
            "only version 1",
        ),
        (
            edit(
                r#""version": 2
    },"#,
                r#""version": 1
    },"#,
            ),
            "mission.version",
            "only version 2",
        ),
        (
            edit(r#""vehicleType": 2"#, r#""vehicleType": 20"#),
            "mission.vehicleType",
            "MAV_TYPE 20 is not supported",
        ),
        (
            edit(
                r#""plannedHomePosition": [47.3977419, 8.5455938, 488.1]"#,
                r#""plannedHomePosition": [47.3977419, 8.5455938]"#,
            ),
            "mission.plannedHomePosition",
            "has 2 values",
        ),
        (
            edit(
                r#""command": 22, "doJumpId": 1, "frame": 3, "params": [0, 0, 0, null, 0, 0, 50], "type": "SimpleItem""#,
                r#""complexItemType": "survey", "type": "ComplexItem""#,
            ),
            "mission.items[0]",
            "ComplexItem (survey)",
        ),
        (
            edit(
                r#""params": [0, 0, 0, null, 0, 0, 50]"#,
                r#""params": [0, 0, 0, 0, 0, 50]"#,
            ),
            "mission.items[0].params",
            "expected 7",
        ),
        (
            edit("47.39690359", "null"),
            "mission.items[1].params[4]",
            "is null",
        ),
        (
            edit("8.54521264", "181"),
            "mission.items[1].params[5]",
            "-180 to 180",
        ),
        (
            edit(r#""command": 20"#, r#""command": "RTL""#),
            "mission.items[3].command",
            "expected a whole number",
        ),
        (
            edit(r#""frame": 2"#, r#""frame": 40"#),
            "mission.items[3].frame",
            "a MAV_FRAME is 0 to 21",
        ),
        (
            edit(r#"true, "command": 20"#, r#"1, "command": 20"#),
            "mission.items[3].autoContinue",
            "true or false",
        ),
        (
            edit(r#""AltitudeMode": 1"#, r#""AltitudeMode": 2"#),
            "mission.items[0].AltitudeMode",
            "frame is 3",
        ),
        (
            edit(r#""Altitude": 50"#, r#""Altitude": 55"#),
            "mission.items[0].Altitude",
            "contradicts",
        ),
        (
            edit("540.5], ", "null], "),
            "mission.items[2].params[6]",
            "has not calculated",
        ),
        (
            edit(
                r#""polygons": []"#,
                r#""polygons": [{"inclusion": true, "polygon": [], "version": 1}]"#,
            ),
            "geoFence.polygons[0].polygon",
            "has 0 vertices: a polygon needs at least 3",
        ),
        (
            edit(r#""points": []"#, r#""points": [[47, 8]]"#),
            "rallyPoints.points[0]",
            "has 2 values: expected 3",
        ),
        (
            edit(
                r#""type": "SimpleItem" },
            { "AMSLAltAboveTerrain": null, "Altitude": 50"#,
                r#""type": "Waypoint" },
            { "AMSLAltAboveTerrain": null, "Altitude": 50"#,
            ),
            "mission.items[0].type",
            "expected \"SimpleItem\"",
        ),
    ];
    for (text, path, needle) in &cases {
        let e = qgc::parse(text).expect_err(needle);
        assert_eq!(e.json_path, *path, "{e}");
        let msg = e.to_string();
        assert!(msg.contains(needle), "{msg}");
        if !path.is_empty() {
            assert!(msg.starts_with(&format!("{path}: ")), "{msg}");
        }
    }
    // Through a file, the message names the file too.
    let dir = tmp();
    let file = dir.path().join("bad.plan");
    fs::write(&file, &cases[6].0).unwrap();
    let msg = qgc::read(&file).unwrap_err().to_string();
    assert!(
        msg.contains("bad.plan: mission.items[0]: is a ComplexItem"),
        "{msg}"
    );
}

#[test]
fn a_plan_needs_a_home_and_finite_numbers() {
    let empty = Mission::new(Vehicle::Copter, vec![]);
    assert_eq!(
        qgc::to_string(&empty).unwrap_err().json_path,
        "mission.plannedHomePosition"
    );
    let mut m = awkward(Vehicle::Copter);
    m.items[3].params[1] = f32::INFINITY;
    let e = qgc::to_string(&m).unwrap_err();
    assert_eq!(e.json_path, "mission.items[2].params[1]");
}

/// `QGC_PLAN` with its items' `doJumpId`s set to `ids` and a DO_JUMP (param1 `target`, repeat
/// 2) appended with `doJumpId` 99.
fn plan_with_jump(ids: [i64; 4], target: Value) -> String {
    let mut doc: Value = serde_json::from_str(QGC_PLAN).unwrap();
    let items = doc["mission"]["items"].as_array_mut().unwrap();
    for (item, id) in items.iter_mut().zip(ids) {
        item["doJumpId"] = id.into();
    }
    items.push(serde_json::json!({
        "autoContinue": true, "command": 177, "doJumpId": 99, "frame": 2,
        "params": [target, 2, 0, 0, 0, 0, 0], "type": "SimpleItem"
    }));
    doc.to_string()
}

#[test]
fn a_do_jump_in_a_plan_names_its_target_by_do_jump_id() {
    // As QGroundControl loads it: param1 is a doJumpId, the first item with it is the target,
    // and param1 becomes that item's number (home is 0, the first item 1).
    let m = qgc::parse(&plan_with_jump([10, 20, 30, 40], 30.into())).unwrap();
    assert_eq!(m.items[5].command, 177);
    assert_eq!(m.items[5].params, [3.0, 2.0, 0.0, 0.0]);
    // QGC truncates param1 to an int; the DO_JUMP's own id counts; the first match wins.
    let m = qgc::parse(&plan_with_jump([7, 7, 8, 9], serde_json::json!(7.9))).unwrap();
    assert_eq!(m.items[5].params[0], 1.0);
    let m = qgc::parse(&plan_with_jump([1, 2, 3, 4], 99.into())).unwrap();
    assert_eq!(m.items[5].params[0], 5.0);
    // A doJumpId that no item has is refused, naming the DO_JUMP (QGC refuses the plan).
    for (target, needle) in [
        (Value::from(2), "no item has doJumpId 2"),
        (Value::from(0), "no item has doJumpId 0"),
        (Value::Null, "is null"),
    ] {
        let e = qgc::parse(&plan_with_jump([10, 20, 30, 40], target)).unwrap_err();
        assert_eq!(e.json_path, "mission.items[4].params[0]", "{e}");
        assert!(e.to_string().contains(needle), "{e}");
    }
}

#[test]
fn our_do_jump_ids_are_the_item_numbers_qgroundcontrol_writes() {
    // QGC's MissionItem::save writes the sequence number as doJumpId and leaves a DO_JUMP's
    // param1 the target's sequence number; so do we, and we read it back the same.
    let mut m = awkward(Vehicle::Copter);
    let rtl = m.items.pop().unwrap();
    m.items
        .push(MissionItem::new(177, 2, [3.0, 1.0, 0.0, 0.0], 0, 0, 0.0));
    m.items.push(rtl);
    let text = qgc::to_string(&m).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let items = doc["mission"]["items"].as_array().unwrap();
    for (k, it) in items.iter().enumerate() {
        assert_eq!(it["doJumpId"], k + 1, "item {k}");
    }
    assert_eq!(items[6]["params"][0], 3);
    assert_same_items(
        &qgc::parse(&text).unwrap().items,
        &m.items,
        "with a DO_JUMP",
    );
    // A DO_JUMP to home, past the end or to no whole item number would give a plan that QGC
    // refuses: not written.
    for target in [0.0, 9.0, 2.5, f32::NAN] {
        m.items[7].params[0] = target;
        let e = qgc::to_string(&m).unwrap_err();
        assert_eq!(e.json_path, "mission.items[6].params[0]", "{target}: {e}");
        assert!(e.message.contains("1 to 8"), "{e}");
    }
}

#[test]
fn whole_speeds_are_json_integers() {
    // Mission Planner's .plan import declares cruiseSpeed and hoverSpeed `int`.
    let mut m = awkward(Vehicle::Plane);
    m.items[2].params[1] = 14.0;
    let text = qgc::to_string(&m).unwrap();
    assert!(text.contains("\"cruiseSpeed\": 14,"), "{text}");
    assert!(text.contains("\"hoverSpeed\": 5,"), "{text}");
    let m = awkward(Vehicle::Copter);
    let text = qgc::to_string(&m).unwrap();
    assert!(text.contains("\"cruiseSpeed\": 15,"), "{text}");
    assert!(
        text.contains("\"hoverSpeed\": 13.7,"),
        "not whole: as it is"
    );
}
