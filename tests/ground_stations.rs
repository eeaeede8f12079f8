//! Every bundled mission, for a copter and for a plane, loads whole in the ground stations'
//! readers as modelled in `mavplan_testkit::ground_stations` (Mission Planner's `.waypoints`
//! reader and `.plan` import, QGroundControl's `.waypoints` loader), with the very values
//! pymavlink reads; and the models refuse what those readers refuse, so that these tests fail
//! when a file would not load.

use mavplan::formats::{qgc, wpl};
use mavplan::mission::{Mission, Vehicle};
use mavplan_testkit::ground_stations::mission_planner::{self as mp, Dialog, Locationwp};
use mavplan_testkit::ground_stations::qgroundcontrol::{self as qgcs, CORRUPTED, NOT_COMPATIBLE};
use mavplan_testkit::ground_stations::{dotnet, qt};
use mavplan_testkit::missions::{bundled, plan_text, with_vehicle};
use mavplan_testkit::python_json;
use serde_json::Value;

/// Every bundled mission as it is and for each vehicle (the same text only once), and a
/// plane's landing: a label and the planned mission.
fn missions() -> Vec<(String, Mission)> {
    let mut out: Vec<(String, Mission)> = Vec::new();
    for (path, text) in bundled() {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let mut texts = vec![(name.clone(), text.clone())];
        for vehicle in ["plane", "copter"] {
            let variant = with_vehicle(&text, vehicle);
            if texts.iter().all(|(_, t)| *t != variant) {
                texts.push((format!("{name} ({vehicle})"), variant));
            }
        }
        // A plane's landing sequence too (DO_LAND_START, the goal, NAV_LAND beyond it): the
        // paper's hill mission is a plane with open ground past its goal.
        if name == "paper-fig6" {
            let landing = text.replace("finish = \"rtl\"", "finish = \"land\"");
            assert_ne!(landing, text, "paper-fig6 finishes with rtl");
            texts.push((format!("{name} (landing)"), landing));
        }
        for (label, text) in texts {
            out.push((label, plan_text(&text, &path)));
        }
    }
    assert!(
        out.len() >= 6,
        "the bundled missions, each for both vehicles"
    );
    for vehicle in [Vehicle::Copter, Vehicle::Plane] {
        assert!(
            out.iter().filter(|(_, m)| m.vehicle == vehicle).count() >= 3,
            "every bundled mission for a {vehicle:?}"
        );
    }
    out
}

/// One item as pymavlink's `mavwp` reads it (`tests/py/wpl_load.py`).
struct Py {
    seq: u64,
    current: u64,
    frame: u64,
    command: u64,
    autocontinue: u64,
    /// p1–p4 as Python floats, NaN for null.
    params: [f64; 4],
    x: f64,
    y: f64,
    z: f64,
    /// p1–p4 and z as the float32 of MISSION_ITEM.
    wire: [f32; 5],
}

/// The `.waypoints` text of `mission`, and the items pymavlink reads from it.
fn written_and_pymavlink(mission: &Mission) -> (String, Vec<Py>) {
    let text = wpl::to_string(&mission.items);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("m.waypoints");
    std::fs::write(&file, &text).unwrap();
    let got = python_json("tests/py/wpl_load.py", [&file]);
    let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    let items = got["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| Py {
            seq: i["seq"].as_u64().unwrap(),
            current: i["current"].as_u64().unwrap(),
            frame: i["frame"].as_u64().unwrap(),
            command: i["command"].as_u64().unwrap(),
            autocontinue: i["autocontinue"].as_u64().unwrap(),
            params: std::array::from_fn(|k| num(&i["params"][k])),
            x: num(&i["x"]),
            y: num(&i["y"]),
            z: num(&i["z"]),
            wire: std::array::from_fn(|k| {
                f32::from_bits(i["wire_bits"][k].as_u64().unwrap() as u32)
            }),
        })
        .collect();
    (text, items)
}

/// Equal numbers, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

#[test]
fn every_bundled_mission_loads_whole_in_mission_planner() {
    for (label, mission) in missions() {
        let (text, py) = written_and_pymavlink(&mission);
        let read = mp::read_waypoints(&text);
        assert_eq!(read.dialogs, vec![], "{label}: Mission Planner complains");
        assert_eq!(read.skipped, Vec::<String>::new(), "{label}: lines skipped");
        assert_eq!(read.items.len(), mission.items.len(), "{label}: item count");
        assert_eq!(py.len(), mission.items.len(), "{label}: pymavlink's count");
        for (i, (m, p)) in read.items.iter().zip(&py).enumerate() {
            let at = format!("{label}, item {i}");
            assert_eq!(
                (u64::from(m.id), u64::from(m.frame)),
                (p.command, p.frame),
                "{at}"
            );
            // Mission Planner's floats are pymavlink's MISSION_ITEM float32s, bit for bit.
            for (k, (ours, theirs)) in [m.p1, m.p2, m.p3, m.p4, m.alt]
                .into_iter()
                .zip(p.wire)
                .enumerate()
            {
                assert!(
                    ours.to_bits() == theirs.to_bits() || (ours.is_nan() && theirs.is_nan()),
                    "{at}, float {k}: {ours} vs {theirs}"
                );
            }
            assert_eq!((m.lat, m.lng), (p.x, p.y), "{at}: position");
            let it = &mission.items[i];
            assert_eq!(
                ((m.lat * 1e7).round() as i32, (m.lng * 1e7).round() as i32),
                (it.lat_e7, it.lon_e7),
                "{at}: the planned position"
            );
        }
    }
}

#[test]
fn every_bundled_mission_loads_whole_in_qgroundcontrol() {
    for (label, mission) in missions() {
        let (text, py) = written_and_pymavlink(&mission);
        let loaded = qgcs::load_text(&text).unwrap_or_else(|e| panic!("{label}: {e}"));
        assert_eq!(loaded.version, 110, "{label}: item 0 is the planned home");
        assert_eq!(loaded.items.len(), py.len(), "{label}: item count");
        assert_eq!(py.len(), mission.items.len(), "{label}: pymavlink's count");
        for (i, (q, p)) in loaded.items.iter().zip(&py).enumerate() {
            let at = format!("{label}, item {i}");
            let ints = [q.seq, q.frame, q.command].map(|v| u64::try_from(v).unwrap());
            assert_eq!(ints, [p.seq, p.frame, p.command], "{at}");
            assert_eq!(
                (u64::from(q.current), u64::from(q.autocontinue)),
                (p.current, p.autocontinue),
                "{at}"
            );
            let theirs = [
                p.params[0],
                p.params[1],
                p.params[2],
                p.params[3],
                p.x,
                p.y,
                p.z,
            ];
            for (k, (a, b)) in q.params.iter().zip(theirs).enumerate() {
                assert!(same(*a, b), "{at}, param {}: {a} vs {b}", k + 1);
            }
        }
    }
}

#[test]
fn every_bundled_plan_imports_in_mission_planner() {
    for (label, mission) in missions() {
        let doc = qgc::to_string(&mission).unwrap();
        // Mission Planner declares the speeds `int`: they must be JSON integers.
        let json: Value = serde_json::from_str(&doc).unwrap();
        for key in ["cruiseSpeed", "hoverSpeed"] {
            assert!(
                json["mission"][key].is_i64(),
                "{label}: {key} is {}",
                json["mission"][key]
            );
        }
        let items = mp::read_plan(&doc).unwrap_or_else(|e| panic!("{label}: {e}"));
        assert_eq!(items.len(), mission.items.len(), "{label}: item count");
        let home = &mission.items[0];
        assert_eq!(
            (items[0].id, items[0].frame, items[0].alt.to_bits()),
            (0, 0, home.alt_m.to_bits()),
            "{label}: home"
        );
        // The planned items, but for NaN: a .plan's null becomes 0 in Mission Planner.
        let nan_to_zero = |x: f32| if x.is_nan() { 0.0 } else { x };
        for (i, (got, it)) in items.iter().zip(&mission.items).enumerate() {
            let at = format!("{label}, item {i}");
            let e7 = |deg: f64| (deg * 1e7).round() as i32;
            assert_eq!((e7(got.lat), e7(got.lng)), (it.lat_e7, it.lon_e7), "{at}");
            if i == 0 {
                continue;
            }
            assert_eq!((got.id, got.frame), (it.command, it.frame), "{at}");
            let floats = [got.p1, got.p2, got.p3, got.p4, got.alt];
            let want = [
                it.params[0],
                it.params[1],
                it.params[2],
                it.params[3],
                it.alt_m,
            ];
            assert_eq!(floats, want.map(nan_to_zero), "{at}");
        }
    }
}

#[test]
fn mission_planner_refuses_a_speed_that_is_not_an_integer() {
    let mission = mavplan_testkit::missions::awkward(Vehicle::Plane);
    let doc = qgc::to_string(&mission).unwrap();
    assert!(
        doc.contains("\"cruiseSpeed\": 13.7,"),
        "the awkward mission's speed"
    );
    let e = mp::read_plan(&doc).unwrap_err();
    assert!(
        e.contains("Input string '13.7' is not a valid integer"),
        "{e}"
    );
    assert!(e.contains("mission.cruiseSpeed"), "{e}");
    // Even a whole number written with a point.
    let doc = doc.replace("\"cruiseSpeed\": 13.7,", "\"cruiseSpeed\": 15.0,");
    assert!(mp::read_plan(&doc).unwrap_err().contains("'15.0'"));
    let doc = doc.replace("\"cruiseSpeed\": 15.0,", "\"cruiseSpeed\": 15,");
    assert_eq!(mp::read_plan(&doc).unwrap().len(), mission.items.len());
}

/// A good `.waypoints` line of home, and the header.
const HOME: &str = "0\t1\t0\t16\t0\t0\t0\t0\t47.39774200\t8.54559400\t488\t1";

#[test]
fn mission_planner_drops_a_nan_line_and_skips_short_ones() {
    let wp = |p4: &str| format!("1\t0\t3\t16\t0\t0\t0\t{p4}\t47.3981\t8.5462\t61.5\t1");
    let text = [
        "QGC WPL 110".to_string(),
        HOME.into(),
        wp("NaN"),
        wp("nan"),
        wp("NAN"),
        wp("+NaN"),
        wp("Infinity"),
        wp("inf"),
        "2 0 3 16 0 0 0 0 47.4 8.5".into(), // 10 fields: items[10] throws
        "3 0 3 16 0 0 0 0 47.4".into(),     // 9 fields: skipped silently
        "".into(),                          // blank: skipped
        "# a comment".into(),               // skipped
        " # not a comment: one field".into(), // skipped as short
        "4,0,3,16,0,0,0,0,47.5,8.6,70,1".into(), // commas separate
        "5  0 3 16 0.0 +2 -1 1e1 47.6 8.7 7.5E1 1".into(), // runs of spaces, sign, exponents
        "6\t0\t3.0\t16\t0\t0\t0\t0\t47.7\t8.8\t80\t1".into(), // frame "3.0" throws
        "7\t0\t3\tNAV\t0\t0\t0\t0\t47.7\t8.8\t80\t1".into(), // not a number (names not modelled)
        "8\t0\t3\t99\t1e39\t0\t0\t0\t47.7\t8.8\t80\t1".into(), // p1 overflows a float
    ]
    .join("\r\n");
    let read = mp::read_waypoints(&text);
    let dropped: Vec<&str> = read
        .dialogs
        .iter()
        .map(|d| match d {
            Dialog::LineInvalid { line, .. } => line.as_str(),
            Dialog::InvalidFile => panic!("the header is fine"),
        })
        .collect();
    assert_eq!(
        dropped,
        [
            wp("nan").as_str(),
            &wp("NAN"),
            &wp("+NaN"),
            &wp("inf"),
            "2 0 3 16 0 0 0 0 47.4 8.5",
            "6\t0\t3.0\t16\t0\t0\t0\t0\t47.7\t8.8\t80\t1",
            "7\t0\t3\tNAV\t0\t0\t0\t0\t47.7\t8.8\t80\t1",
            "8\t0\t3\t99\t1e39\t0\t0\t0\t47.7\t8.8\t80\t1",
        ]
    );
    assert_eq!(read.skipped.len(), 4, "{:?}", read.skipped);
    assert_eq!(
        read.items.len(),
        5,
        "home, NaN, Infinity, the comma and space lines"
    );
    assert!(read.items[1].p4.is_nan());
    assert_eq!(read.items[2].p4, f32::INFINITY);
    assert_eq!((read.items[3].lat, read.items[3].alt), (47.5, 70.0));
    let spaced = read.items[4];
    assert_eq!(
        (spaced.p2, spaced.p3, spaced.p4, spaced.alt),
        (2.0, -1.0, 10.0, 75.0)
    );
}

#[test]
fn mission_planner_header_and_home_rules() {
    let wp = "1\t0\t3\t16\t0\t0\t0\t0\t47.3981\t8.5462\t61.5\t1";
    // The header is a substring test; the version is not read.
    for header in ["QGC WPL 120", "xxQGC WPLyy", "\u{feff}QGC WPL 110"] {
        let read = mp::read_waypoints(&format!("{header}\n{HOME}\n"));
        assert_eq!((read.items.len(), read.dialogs.len()), (1, 0), "{header}");
    }
    for header in ["QGC  WPL 110", "qgc wpl 110", ""] {
        let read = mp::read_waypoints(&format!("{header}\n{HOME}\n"));
        assert_eq!(read.dialogs, vec![Dialog::InvalidFile], "{header:?}");
        assert!(read.items.is_empty());
    }
    // No seq-0 line first: a blank home is added; "00" is not "0".
    for first in [wp.to_string(), HOME.replacen('0', "00", 1)] {
        let read = mp::read_waypoints(&format!("QGC WPL 110\n{first}\n"));
        assert_eq!(read.items.len(), 2, "{first}");
        assert_eq!(read.items[0], Locationwp::default());
    }
    // The blank home is added before the parse, so a first line that fails leaves it and the
    // next line adds another.
    let bad = wp.replace("61.5", "high");
    let read = mp::read_waypoints(&format!("QGC WPL 110\n{bad}\n{wp}\n"));
    assert_eq!(read.items.len(), 3);
    assert_eq!(
        (read.items[0], read.items[1]),
        (Locationwp::default(), Locationwp::default())
    );
    // Lone CRs end lines too.
    let read = mp::read_waypoints(&format!("QGC WPL 110\r{HOME}\r{wp}"));
    assert_eq!(read.items.len(), 2);
}

#[test]
fn the_mission_planner_model_fails_a_file_with_lower_case_nan() {
    // What mavplan wrote before: the same file with `nan` loses every waypoint in Mission
    // Planner, while pymavlink and QGroundControl read it.
    let (label, mission) = missions().swap_remove(0);
    let text = wpl::to_string(&mission.items);
    let with_nan = text.lines().filter(|l| l.contains("\tNaN\t")).count();
    assert!(with_nan > 3, "{label}: the waypoints' yaw is NaN");
    let old = text.replace("\tNaN\t", "\tnan\t");
    let read = mp::read_waypoints(&old);
    assert_eq!(read.dialogs.len(), with_nan, "{label}");
    assert_eq!(read.items.len(), mission.items.len() - with_nan);
    assert_eq!(
        qgcs::load_text(&old).unwrap().items.len(),
        mission.items.len()
    );
}

#[test]
fn qgroundcontrol_loads_all_or_nothing() {
    let wp = |p4: &str| format!("1\t0\t3\t16\t0\t0\t0\t{p4}\t47.3981\t8.5462\t61.5\t1");
    let load = |lines: &[&str]| qgcs::load_text(&(lines.join("\n") + "\n"));
    // NaN in any case; `+nan`, `Infinity` and junk are 0 without a word; `inf` is infinity.
    let p4 = |s: &str| load(&["QGC WPL 110", HOME, &wp(s)]).unwrap().items[1].params[3];
    for s in ["NaN", "nan", "NAN", " nan "] {
        assert!(p4(s).is_nan(), "{s}");
    }
    for s in [
        "+nan",
        "-NaN",
        "Infinity",
        "-Infinity",
        "x",
        "1,5",
        "1e",
        "",
    ] {
        assert_eq!(p4(s), 0.0, "{s:?}");
    }
    for (s, v) in [
        ("inf", f64::INFINITY),
        ("-INF", f64::NEG_INFINITY),
        ("1e400", f64::INFINITY),
    ] {
        assert_eq!(p4(s), v, "{s}");
    }
    assert_eq!(
        (p4("+2.5e1"), p4(".5"), p4("5."), p4("-0")),
        (25.0, 0.5, 5.0, 0.0)
    );
    // An integer field that is not an integer is 0: frame "3.0" is frame 0.
    let frame3 = wp("0").replacen("\t3\t", "\t3.0\t", 1);
    assert_eq!(load(&["QGC WPL 110", &frame3]).unwrap().items[0].frame, 0);
    // The header: exactly three single-space tokens, 110 or 120.
    assert_eq!(load(&["QGC WPL 120", HOME]).unwrap().version, 120);
    for header in ["QGC WPL 110 ", "QGC  WPL 110", "QGC WPL 100", "qgc wpl 110"] {
        assert_eq!(load(&[header, HOME]), Err(NOT_COMPATIBLE), "{header:?}");
    }
    // Any line that is not 12 TAB fields fails the whole load.
    let spaced = HOME.replace('\t', " ");
    let trailing_tab = format!("{HOME}\t");
    for bad in [
        "",
        "# comment",
        &spaced,
        &trailing_tab,
        &HOME[..HOME.len() - 2],
    ] {
        assert_eq!(load(&["QGC WPL 110", HOME, bad]), Err(CORRUPTED), "{bad:?}");
    }
    // A final line ending is fine, CRLF too; a blank line at the end is not.
    assert!(qgcs::load_text(&format!("QGC WPL 110\r\n{HOME}\r\n")).is_ok());
    assert!(qgcs::load_text(&format!("QGC WPL 110\n{HOME}")).is_ok());
    assert_eq!(
        qgcs::load_text(&format!("QGC WPL 110\n{HOME}\n\n")),
        Err(CORRUPTED)
    );
}

#[test]
fn number_parsers_follow_dotnet_framework_and_qt() {
    use dotnet::Thrown::{Format, Overflow};
    for (s, v) in [
        ("1.5", 1.5),
        (" -2.5e-1 ", -0.25),
        ("+3", 3.0),
        (".5", 0.5),
        ("5.", 5.0),
        ("1,000.5", 1000.5),
        ("1E3", 1000.0),
    ] {
        assert_eq!(dotnet::parse_double(s), Ok(v), "{s:?}");
    }
    assert!(dotnet::parse_double("NaN").unwrap().is_nan());
    assert_eq!(dotnet::parse_double(" -Infinity "), Ok(f64::NEG_INFINITY));
    for s in [
        "nan",
        "NAN",
        "-NaN",
        "+NaN",
        "inf",
        "+Infinity",
        "infinity",
        "1e",
        "- 1",
        ",1",
        ".",
        "0x10",
        "",
    ] {
        assert_eq!(dotnet::parse_double(s).map(|_| ()), Err(Format), "{s:?}");
    }
    assert_eq!(dotnet::parse_double("1e309"), Err(Overflow));
    assert_eq!(dotnet::parse_single("1e39"), Err(Overflow));
    assert_eq!(dotnet::parse_single("Infinity"), Ok(f32::INFINITY));
    assert_eq!(dotnet::parse_single("0.1"), Ok(0.1));
    assert_eq!(
        (dotnet::parse_int32(" +7 "), dotnet::parse_int32("3.0")),
        (Ok(7), Err(Format))
    );
    assert_eq!(dotnet::parse_int32("2147483648"), Err(Overflow));
    assert_eq!(
        (dotnet::parse_uint16("65535"), dotnet::parse_uint16("-1")),
        (Ok(65535), Err(Overflow))
    );
    assert_eq!(dotnet::parse_uint16("-0"), Ok(0));

    assert_eq!(qt::to_double_ok("1e-400"), (0.0, false));
    assert_eq!(qt::to_double_ok("0e-400"), (0.0, true));
    assert_eq!(qt::to_double_ok(" 1.5E2 "), (150.0, true));
    assert_eq!(
        (qt::to_int("+16"), qt::to_int("16.0"), qt::to_int("1e1")),
        (16, 0, 0)
    );
    assert_eq!((qt::to_int("2147483648"), qt::to_int(" -3 ")), (0, -3));
}

/// QGroundControl's speed folding when it loads a `.plan` (`MissionController::
/// _scanForAdditionalSettings`, `SimpleMissionItem::_updateOptionalSections`,
/// `SpeedSection::scanForSection`): a DO_CHANGE_SPEED that is the first item (the mission
/// settings' speed) or directly follows a NAV_WAYPOINT, with p3 = −1, p4 = 0, no position and p1 =
/// 0 on a fixed wing or 1 on a multirotor, becomes that item's speed setting; any other stays a
/// raw "Change speed" item. Returns the folded speeds and how many stayed raw.
fn qgc_speed_sections(plan: &Value, vehicle: Vehicle) -> (Vec<f64>, usize) {
    let items = plan["mission"]["items"].as_array().unwrap();
    let command = |i: usize| items[i]["command"].as_u64().unwrap();
    let param = |i: usize, k: usize| items[i]["params"][k].as_f64();
    let type_wanted = match vehicle {
        Vehicle::Plane => 0.0,
        Vehicle::Copter => 1.0,
    };
    let (mut folded, mut raw) = (Vec::new(), 0);
    for i in 0..items.len() {
        if command(i) != 178 {
            continue;
        }
        let eligible = i == 0 || command(i - 1) == 16;
        let shaped = param(i, 2) == Some(-1.0)
            && param(i, 3) == Some(0.0)
            && (4..7).all(|k| param(i, k) == Some(0.0))
            && param(i, 0) == Some(type_wanted);
        if eligible && shaped {
            folded.push(param(i, 1).unwrap());
        } else {
            raw += 1;
        }
    }
    (folded, raw)
}

#[test]
fn qgroundcontrol_folds_every_speed_item_into_a_waypoint() {
    for (label, mission) in missions() {
        let plan: Value = serde_json::from_str(&qgc::to_string(&mission).unwrap()).unwrap();
        let (folded, raw) = qgc_speed_sections(&plan, mission.vehicle);
        assert_eq!(raw, 0, "{label}: a raw Change speed item in QGroundControl");
        let sent: Vec<f64> = mission
            .items
            .iter()
            .filter(|i| i.command == 178)
            .map(|i| f64::from(i.params[1]))
            .collect();
        assert_eq!(folded, sent, "{label}");
        assert_eq!(folded.len(), 1, "{label}");
    }
    // The model can fail: the speed item right after a takeoff, as mavplan placed it before.
    let (_, mission) = missions().remove(0);
    let mut moved = mission.clone();
    let speed = moved.items.iter().position(|i| i.command == 178).unwrap();
    let item = moved.items.remove(speed);
    let takeoff = moved.items.iter().position(|i| i.command == 22).unwrap();
    moved.items.insert(takeoff + 1, item);
    let plan: Value = serde_json::from_str(&qgc::to_string(&moved).unwrap()).unwrap();
    assert_eq!(qgc_speed_sections(&plan, moved.vehicle).1, 1);
}
