//! `.waypoints`: exact round trips, pymavlink's mavwp reading ours and writing for us,
//! hand-written files, and every malformed line.

use std::fs;

use mavplan::formats::{qgc, wpl};
use mavplan::mission::{MissionItem, Vehicle};
use mavplan_testkit::rng::SplitMix64;
use mavplan_testkit::ZURICH;

use super::*;

/// The float32s of MISSION_ITEM that pymavlink packs: param1–4 and the altitude.
fn floats(it: &MissionItem) -> [f32; 5] {
    [
        it.params[0],
        it.params[1],
        it.params[2],
        it.params[3],
        it.alt_m,
    ]
}

#[test]
fn waypoints_write_then_read_is_exact() {
    let m = awkward(Vehicle::Copter);
    let text = wpl::to_string(&m.items);
    assert!(text.starts_with("QGC WPL 110\n"));
    for line in text.lines().skip(1) {
        assert_eq!(line.split('\t').count(), 12, "tab-separated: {line:?}");
    }
    // The home, in 8 decimals.
    let home = format!("\t{:.8}\t{:.8}\t488\t", ZURICH.lat_deg, ZURICH.lon_deg);
    assert!(text.contains(&home), "{text}");
    assert!(
        text.contains("\t-33.86881970\t-151.20929550\t60\t"),
        "{text}"
    );
    assert_same_items(&wpl::parse(&text).unwrap(), &m.items, ".waypoints");
    // NaN is spelt `NaN`, the one spelling .NET Framework (Mission Planner) reads; we read any.
    assert!(text.contains("\tNaN\t") && !text.contains("nan"), "{text}");
    for spelling in ["nan", "NAN", "-nan", "+NaN"] {
        let other = text.replace("\tNaN\t", &format!("\t{spelling}\t"));
        assert_same_items(&wpl::parse(&other).unwrap(), &m.items, spelling);
    }
}

#[test]
fn pymavlink_reads_our_waypoints_as_the_same_items() {
    let dir = tmp();
    let file = dir.path().join("m.waypoints");
    let m = awkward(Vehicle::Copter);
    wpl::write(&file, &m.items).unwrap();
    let got = python("wpl_load.py", &[file.to_str().unwrap()]);
    assert_eq!(got["count"], m.items.len());
    for (i, (it, py)) in m
        .items
        .iter()
        .zip(got["items"].as_array().unwrap())
        .enumerate()
    {
        assert_eq!(py["seq"], i);
        assert_eq!(py["command"], it.command, "item {i}");
        assert_eq!(py["frame"], it.frame, "item {i}");
        assert_eq!(py["current"], u8::from(it.current), "item {i}");
        assert_eq!(py["autocontinue"], u8::from(it.autocontinue), "item {i}");
        // What mavwp parsed, before any float32: lat/lon equal our decimal far below 1e-7.
        assert!(
            (py["x"].as_f64().unwrap() - it.lat_e7 as f64 * 1e-7).abs() < 1e-9,
            "item {i} lat"
        );
        assert!(
            (py["y"].as_f64().unwrap() - it.lon_e7 as f64 * 1e-7).abs() < 1e-9,
            "item {i} lon"
        );
        for k in 0..4 {
            match py["params"][k].as_f64() {
                None => assert!(it.params[k].is_nan(), "item {i} p{}", k + 1),
                Some(v) => assert_eq!(v as f32, it.params[k], "item {i} p{}", k + 1),
            }
        }
        // What MISSION_ITEM carries after pymavlink packs it: the very same float32 bits.
        let wire: Vec<u32> = py["wire_bits"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_u64().unwrap() as u32)
            .collect();
        for (k, (w, o)) in wire.iter().zip(floats(it)).enumerate() {
            if o.is_nan() {
                assert!(f32::from_bits(*w).is_nan(), "item {i} float {k}");
            } else {
                assert_eq!(
                    *w,
                    o.to_bits(),
                    "item {i} float {k}: {} vs {o}",
                    f32::from_bits(*w)
                );
            }
        }
    }
}

#[test]
fn pymavlink_gets_every_float32_bit_exact() {
    // 400 items of random finite float32 parameters and altitudes (all magnitudes), plus the
    // one value known to trip decimal -> f64 -> f32 double rounding.
    let mut rng = SplitMix64::new(42);
    let mut random = || loop {
        let x = f32::from_bits(rng.next_u64() as u32);
        if x.is_finite() {
            return x;
        }
    };
    let mut items = vec![qgc::home_item(0, 0, 0.0)];
    for _ in 0..400 {
        items.push(MissionItem::new(
            16,
            3,
            [random(), random(), random(), random()],
            10,
            -10,
            random(),
        ));
    }
    items.push(MissionItem::new(
        16,
        3,
        [f32::from_bits(0x95ae_43fd), 0.0, 0.0, 0.0],
        0,
        0,
        1.0,
    ));
    let dir = tmp();
    let file = dir.path().join("r.waypoints");
    wpl::write(&file, &items).unwrap();
    let got = python("wpl_load.py", &[file.to_str().unwrap()]);
    let mut compared = 0;
    for (it, py) in items.iter().zip(got["items"].as_array().unwrap()) {
        for (w, o) in py["wire_bits"].as_array().unwrap().iter().zip(floats(it)) {
            assert_eq!(w.as_u64().unwrap() as u32, o.to_bits(), "{o:e}");
            compared += 1;
        }
    }
    assert_eq!(compared, 5 * items.len());
}

#[test]
fn we_read_a_file_pymavlink_wrote() {
    let dir = tmp();
    let file = dir.path().join("py.waypoints");
    let given = python("wpl_save.py", &[file.to_str().unwrap()]);
    let text = fs::read_to_string(&file).unwrap();
    assert!(
        text.contains("\t47.397742\t8.545594\t"),
        "pymavlink writes 6 decimals: {text}"
    );
    let items = wpl::read(&file).unwrap();
    let given = given.as_array().unwrap();
    assert_eq!(items.len(), given.len());
    for (i, (it, g)) in items.iter().zip(given).enumerate() {
        assert_eq!(g["command"], it.command, "item {i}");
        assert_eq!(g["frame"], it.frame, "item {i}");
        assert_eq!(g["current"] == 1, it.current, "item {i}");
        assert_eq!(g["autocontinue"] == 1, it.autocontinue, "item {i}");
        // 6 decimals: within 0.5e-6 degrees, i.e. 5 units of 1e-7.
        assert!(
            (it.lat_e7 as f64 - g["lat"].as_f64().unwrap() * 1e7).abs() <= 5.0,
            "item {i} lat"
        );
        assert!(
            (it.lon_e7 as f64 - g["lon"].as_f64().unwrap() * 1e7).abs() <= 5.0,
            "item {i} lon"
        );
        assert!(
            (f64::from(it.alt_m) - g["alt"].as_f64().unwrap()).abs() <= 5e-7,
            "item {i} alt"
        );
        for k in 0..4 {
            match g["params"][k].as_f64() {
                None => assert!(
                    it.params[k].is_nan(),
                    "item {i} p{}: pymavlink's nan",
                    k + 1
                ),
                Some(v) => assert!(
                    (f64::from(it.params[k]) - v).abs() <= 5e-7,
                    "item {i} p{}",
                    k + 1
                ),
            }
        }
    }
}

#[test]
fn hand_written_files_with_spaces_comments_and_crlf_read() {
    let text = "\u{feff}QGC WPL 110\r\n\
                # home\r\n\
                0 1 0 16 0 0 0 0 47.3977420 8.5455940 488 1\r\n\
                \r\n\
                \t# a comment after white space\r\n\
                1\t0  3   16 0.0 0 0 NaN 47.3981 8.5462 61.5 1\r\n\
                2 0 2 178 1 14 -1 0 0 0 0 1   \r\n";
    let items = wpl::parse(text).unwrap();
    assert_eq!(items.len(), 3);
    assert_eq!(
        (items[0].command, items[0].frame, items[0].current),
        (16, 0, true)
    );
    assert_eq!(
        (items[0].lat_e7, items[0].lon_e7, items[0].alt_m),
        (473_977_420, 85_455_940, 488.0)
    );
    assert_eq!(
        (items[1].frame, items[1].lat_e7, items[1].lon_e7),
        (3, 473_981_000, 85_462_000)
    );
    assert!(items[1].params[3].is_nan());
    assert_eq!(items[2].params, [1.0, 14.0, -1.0, 0.0]);
}

#[test]
fn every_malformed_line_is_refused_with_its_number() {
    let ok = "0\t1\t0\t16\t0\t0\t0\t0\t47.0\t8.0\t488\t1";
    let cases: &[(&str, usize, &str)] = &[
        ("", 1, "expected the header"),
        ("QGC WPL 100\n", 1, "not supported"),
        ("QGC WPL PB 110\n", 1, "not supported"),
        (
            "mission\n",
            1,
            "expected the header `QGC WPL 110`, found `mission`",
        ),
        (
            "QGC WPL 110\n0 1 0 16 0 0 0 0 47 8 488\n",
            2,
            "expected 12 fields",
        ),
        (
            "QGC WPL 110\n0 1 0 16 0 0 0 0 47 8 488 1 9\n",
            2,
            "found 13",
        ),
        (
            "QGC WPL 110\n\n# c\n0 1 0 16 0 x 0 0 47 8 488 1\n",
            4,
            "param2 `x` is not a number",
        ),
        (
            "QGC WPL 110\nzero 1 0 16 0 0 0 0 47 8 488 1\n",
            2,
            "seq `zero` is not an integer",
        ),
        (
            "QGC WPL 110\n1 1 0 16 0 0 0 0 47 8 488 1\n",
            2,
            "seq 1 is out of order: expected 0",
        ),
        (
            "QGC WPL 110\n{ok}\n0 0 3 16 0 0 0 0 47 8 50 1\n",
            3,
            "seq 0 is out of order: expected 1",
        ),
        (
            "QGC WPL 110\n0 1 22 16 0 0 0 0 47 8 488 1\n",
            2,
            "frame 22 is out of range",
        ),
        (
            "QGC WPL 110\n0 1 -1 16 0 0 0 0 47 8 488 1\n",
            2,
            "frame -1 is out of range",
        ),
        (
            "QGC WPL 110\n0 1 0 70000 0 0 0 0 47 8 488 1\n",
            2,
            "command 70000 is out of range",
        ),
        (
            "QGC WPL 110\n0 1 0 16.5 0 0 0 0 47 8 488 1\n",
            2,
            "command `16.5` is not an integer",
        ),
        (
            "QGC WPL 110\n0 1 0 16 0 0 0 0 90.5 8 488 1\n",
            2,
            "latitude 90.5 is out of range",
        ),
        (
            "QGC WPL 110\n0 1 0 16 0 0 0 0 47 -180.01 488 1\n",
            2,
            "longitude -180.01 is out of range",
        ),
        (
            "QGC WPL 110\n0 1 0 16 0 0 0 0 nan 8 488 1\n",
            2,
            "latitude is nan",
        ),
        (
            "QGC WPL 110\n0 1 0 16 0 0 0 0 47 8 high 1\n",
            2,
            "altitude `high` is not a number",
        ),
        (
            "QGC WPL 110\n0 2 0 16 0 0 0 0 47 8 488 1\n",
            2,
            "current is 2: expected 0 or 1",
        ),
        (
            "QGC WPL 110\n0 1 0 16 0 0 0 0 47 8 488 7\n",
            2,
            "autocontinue is 7",
        ),
    ];
    for (text, line, needle) in cases {
        let text = text.replace("{ok}", ok);
        let e = wpl::parse(&text).expect_err(&text);
        assert_eq!(e.line, *line, "{text:?}: {e}");
        let msg = e.to_string();
        assert!(msg.starts_with(&format!("line {line}: ")), "{msg}");
        assert!(msg.contains(needle), "{text:?}: {msg}");
    }
    // Through a file, the message names the file too.
    let dir = tmp();
    let file = dir.path().join("bad.waypoints");
    fs::write(&file, "QGC WPL 110\n0 1 0 16 0 0 0 0 47 8\n").unwrap();
    let msg = wpl::read(&file).unwrap_err().to_string();
    assert!(
        msg.contains("bad.waypoints: line 2: expected 12 fields"),
        "{msg}"
    );
}
