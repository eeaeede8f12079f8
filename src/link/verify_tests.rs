//! Unit tests of the read-back comparison: the storage rules per vehicle and what they accept.

use super::*;
use crate::link::testkit::mission;

/// What ArduPilot does to a mission it stores: home replaced, frames plain, RTL in frame 0
/// with zeros, NaN params as 0, altitude in centimetres.
fn as_ardupilot_stores(m: &Mission) -> Mission {
    let mut out = m.clone();
    out.items[0] = MissionItem {
        lat_e7: 0,
        lon_e7: 0,
        alt_m: 0.0,
        ..out.items[0]
    };
    for it in &mut out.items[1..] {
        it.frame = frame::canonical(it.frame);
        for p in &mut it.params {
            if p.is_nan() {
                *p = 0.0;
            }
        }
        it.alt_m = (it.alt_m * 100.0).round() / 100.0;
        if it.command == cmd::NAV_RETURN_TO_LAUNCH {
            it.frame = frame::GLOBAL;
        }
        it.autocontinue = true;
    }
    out
}

#[test]
fn a_mission_as_ardupilot_stores_it_verifies() {
    let mut sent = mission(12);
    sent.items[4].alt_m = 123.456;
    let got = as_ardupilot_stores(&sent);
    assert_eq!(verify(&sent, &got), Ok(()));
}

#[test]
fn every_real_difference_is_reported() {
    let sent = mission(12);
    let mut got = as_ardupilot_stores(&sent);
    got.items[3].lat_e7 += 2; // 2e-7°, ~2 cm
    got.items[4].alt_m += 0.02;
    got.items[5].frame = frame::GLOBAL_TERRAIN_ALT;
    got.items[6].params[0] = 5.0;
    got.items[7].command = cmd::NAV_LAND;
    got.items[8].params[3] = 1.0; // sent NaN
    let err = verify(&sent, &got).unwrap_err();
    let found: Vec<(usize, ItemField)> = err.iter().map(|m| (m.seq, m.field)).collect();
    assert_eq!(
        found,
        vec![
            (3, ItemField::Latitude),
            (4, ItemField::Altitude),
            (5, ItemField::Frame),
            (6, ItemField::Param(1)),
            (7, ItemField::Command),
            (8, ItemField::Param(4)),
        ]
    );
    assert_eq!(
        err[0].to_string(),
        "item 3 latitude: sent 47.3980420, read back 47.3980422"
    );
}

#[test]
fn one_unit_of_1e7_degrees_and_one_centimetre_pass() {
    let sent = mission(6);
    let mut got = sent.clone();
    got.items[3].lon_e7 -= 1;
    got.items[3].alt_m += 0.01;
    assert_eq!(verify(&sent, &got), Ok(()));
}

#[test]
fn item_zero_and_positions_of_positionless_commands_are_skipped() {
    let sent = mission(6);
    let mut got = sent.clone();
    got.items[0].lat_e7 = 1;
    got.items[0].command = cmd::NAV_TAKEOFF;
    let speed = sent
        .items
        .iter()
        .position(|i| i.command == cmd::DO_CHANGE_SPEED)
        .unwrap();
    got.items[speed].lat_e7 = 123;
    got.items[speed].frame = frame::GLOBAL;
    let rtl = sent.items.len() - 1;
    got.items[rtl].alt_m = 55.0;
    assert_eq!(verify(&sent, &got), Ok(()));
    assert!(has_position(cmd::NAV_WAYPOINT) && has_position(cmd::NAV_LAND));
    assert!(!has_position(cmd::NAV_RETURN_TO_LAUNCH) && !has_position(cmd::DO_CHANGE_SPEED));
}

#[test]
fn a_missing_item_is_a_count_mismatch() {
    let sent = mission(6);
    let mut got = sent.clone();
    got.items.pop();
    let err = verify(&sent, &got).unwrap_err();
    assert_eq!(err.len(), 1);
    assert_eq!(err[0].to_string(), "item count: sent 6, read back 5");
}

/// A plane's mission with a landing, as mavplan builds one: takeoff with a 15° pitch,
/// airspeed, waypoints with NaN yaw, DO_LAND_START, the approach waypoint, NAV_LAND.
fn plane_mission() -> Mission {
    let it = MissionItem::new;
    let yaw = [0.0, 0.0, 0.0, f32::NAN];
    let (lat, lon) = (473_977_419, 85_455_939);
    Mission {
        vehicle: Vehicle::Plane,
        fence: Default::default(),
        rally: Vec::new(),
        items: vec![
            MissionItem {
                current: true,
                ..it(16, 0, [0.0; 4], lat, lon, 488.0)
            },
            it(22, 3, [15.0, 0.0, 0.0, f32::NAN], 0, 0, 30.0),
            it(178, 2, [0.0, 18.0, -1.0, 0.0], 0, 0, 0.0),
            it(16, 3, yaw, lat + 9_000, lon + 4_000, 80.25),
            it(16, 3, yaw, lat + 18_000, lon + 2_000, 81.5),
            it(189, 2, [0.0; 4], 0, 0, 0.0),
            it(16, 3, yaw, lat + 3_000, lon, 30.0),
            it(21, 3, yaw, lat, lon, 0.0),
        ],
    }
}

/// What ArduPlane 4.7-dev SITL read back for such a mission, written out by hand: home as
/// 0, 0, 0, the yaw of waypoints as 0, NAV_LAND's as 1, DO_LAND_START in frame 0.
fn as_arduplane_read_it_back(m: &Mission) -> Mission {
    let mut got = m.clone();
    got.items[0] = MissionItem {
        lat_e7: 0,
        lon_e7: 0,
        alt_m: 0.0,
        current: false,
        ..got.items[0]
    };
    let params: [[f32; 4]; 7] = [
        [15.0, 0.0, 0.0, 0.0],
        [0.0, 18.0, -1.0, 0.0],
        [0.0; 4],
        [0.0; 4],
        [0.0; 4],
        [0.0; 4],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for (it, p) in got.items[1..].iter_mut().zip(params) {
        it.params = p;
        it.current = false;
    }
    got.items[2].frame = frame::GLOBAL;
    got.items[5].frame = frame::GLOBAL;
    got
}

#[test]
fn a_plane_mission_with_a_landing_verifies_as_arduplane_reads_it_back() {
    let sent = plane_mission();
    let got = as_arduplane_read_it_back(&sent);
    assert_eq!(verify_for(Vehicle::Plane, &sent, &got), Ok(()));
    assert_eq!(verify(&sent, &got), Ok(()), "sent.vehicle is Plane");
    // The old rule (as sent, NaN ≡ 0) fails it where the real ArduPlane did: NAV_LAND's
    // param4 sent NaN, read back 1; and frame 2 of DO_LAND_START read back 0.
    let as_sent: Vec<(usize, usize)> = (1..sent.items.len())
        .flat_map(|k| (0..4).map(move |i| (k, i)))
        .filter(|&(k, i)| !param_equal(sent.items[k].params[i], got.items[k].params[i]))
        .collect();
    assert_eq!(as_sent, vec![(7, 3)]);
    assert_ne!(frame::canonical(sent.items[5].frame), got.items[5].frame);
    // The stored form says what the plane keeps.
    assert_eq!(stored_form(Vehicle::Plane, &sent.items[7]).params[3], 1.0);
    assert_eq!(stored_form(Vehicle::Plane, &sent.items[5]).frame, 0);
}

#[test]
fn a_real_difference_names_the_stored_form() {
    let sent = plane_mission();
    let mut got = as_arduplane_read_it_back(&sent);
    got.items[7].params[3] = -1.0;
    got.items[5].frame = frame::GLOBAL_RELATIVE_ALT;
    got.items[1].params[0] = 14.0;
    let err = verify_for(Vehicle::Plane, &sent, &got).unwrap_err();
    let text: Vec<String> = err.iter().map(|m| m.to_string()).collect();
    assert_eq!(
        text,
        vec![
            "item 1 param1: sent 15, read back 14",
            "item 5 frame: sent 2 (stored as 0), read back 3",
            "item 7 param4: sent NaN (stored as 1), read back -1",
        ]
    );
}

#[test]
fn the_vehicle_heard_decides_the_rules_not_the_mission_label() {
    // A hold time and a fractional acceptance radius: a plane drops the one and truncates
    // the other; a copter keeps the hold time and drops the radius.
    let mut sent = plane_mission();
    sent.vehicle = Vehicle::Copter;
    sent.items[3].params = [3.0, 2.6, 0.0, f32::NAN];
    let mut plane_got = as_arduplane_read_it_back(&sent);
    plane_got.items[3].params = [0.0, 2.0, 0.0, 0.0];
    assert_eq!(verify_for(Vehicle::Plane, &sent, &plane_got), Ok(()));
    let err = verify_for(Vehicle::Copter, &sent, &plane_got).unwrap_err();
    let found: Vec<(usize, ItemField)> = err.iter().map(|m| (m.seq, m.field)).collect();
    assert_eq!(
        found,
        vec![(3, ItemField::Param(1)), (3, ItemField::Param(2))]
    );
    assert_eq!(
        verify(&sent, &plane_got),
        Err(err),
        "verify uses sent.vehicle"
    );
    let mut copter_got = plane_got.clone();
    copter_got.items[3].params = [3.0, 0.0, 0.0, 0.0];
    assert_eq!(verify_for(Vehicle::Copter, &sent, &copter_got), Ok(()));
    assert!(verify_for(Vehicle::Plane, &sent, &copter_got).is_err());
}

#[test]
fn nav_waypoint_params_per_build() {
    let nan = f32::NAN;
    let plane = |p| stored_params(Vehicle::Plane, cmd::NAV_WAYPOINT, p);
    let copter = |p| stored_params(Vehicle::Copter, cmd::NAV_WAYPOINT, p);
    // Plane: hold and yaw dropped; acceptance radius and pass-by as bytes, at most 255.
    assert_eq!(plane([3.0, 2.6, 300.5, nan]), [0.0, 2.0, 255.0, 0.0]);
    assert_eq!(plane([0.0, 255.9, 254.99, 7.0]), [0.0, 255.0, 254.0, 0.0]);
    // Other builds: the hold time in whole seconds only.
    assert_eq!(copter([2.7, 5.0, 6.0, nan]), [2.0, 0.0, 0.0, 0.0]);
    assert_eq!(copter([70_000.0, 0.0, 0.0, 0.0]), [65_535.0, 0.0, 0.0, 0.0]);
}

#[test]
fn takeoff_land_speed_and_markers_on_every_build() {
    let nan = f32::NAN;
    for v in [Vehicle::Plane, Vehicle::Copter] {
        let p = |command, params| stored_params(v, command, params);
        // NAV_TAKEOFF: the pitch in whole degrees, nothing else.
        assert_eq!(
            p(cmd::NAV_TAKEOFF, [15.7, 1.0, 2.0, nan]),
            [15.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(
            p(cmd::NAV_TAKEOFF, [15.0, 0.0, 0.0, nan]),
            [15.0, 0.0, 0.0, 0.0]
        );
        // NAV_LAND: abort altitude in whole metres; the yaw only as its sign.
        assert_eq!(p(cmd::NAV_LAND, [0.0, 0.0, 0.0, nan]), [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(
            p(cmd::NAV_LAND, [40.9, 3.0, 4.0, 0.0]),
            [40.0, 0.0, 0.0, 1.0]
        );
        assert_eq!(
            p(cmd::NAV_LAND, [0.0, 0.0, 0.0, -2.0]),
            [0.0, 0.0, 0.0, -1.0]
        );
        assert_eq!(
            p(cmd::NAV_LAND, [0.0, 0.0, 0.0, -1e-9]),
            [0.0, 0.0, 0.0, 1.0]
        );
        // DO_CHANGE_SPEED: type as a byte, speed and throttle as floats, no param4.
        let speed = p(cmd::DO_CHANGE_SPEED, [0.0, 18.5, -1.0, 3.0]);
        assert_eq!(speed, [0.0, 18.5, -1.0, 0.0]);
        assert_eq!(
            p(cmd::DO_CHANGE_SPEED, [1.9, 14.0, 50.5, 0.0])[..3],
            [1.0, 14.0, 50.5]
        );
        // RTL and DO_LAND_START keep no params.
        assert_eq!(p(cmd::NAV_RETURN_TO_LAUNCH, [1.0, 2.0, 3.0, 4.0]), [0.0; 4]);
        assert_eq!(p(DO_LAND_START, [1.0, 2.0, 3.0, 4.0]), [0.0; 4]);
        // Loiters and DO_JUMP as packed; anything else as sent, NaN as 0.
        assert_eq!(
            p(NAV_LOITER_UNLIM, [1.0, 2.0, -60.5, 4.0]),
            [0.0, 0.0, -60.0, 0.0]
        );
        assert_eq!(
            p(NAV_LOITER_TIME, [30.5, 2.0, 80.0, 0.5]),
            [30.0, 0.0, 1.0, 1.0]
        );
        assert_eq!(p(DO_JUMP, [4.0, -1.0, 3.0, 4.0]), [4.0, -1.0, 0.0, 0.0]);
        assert_eq!(p(205, [1.5, 2.0, 3.0, nan]), [1.5, 2.0, 3.0, 0.0]);
    }
}

#[test]
fn stored_form_frames_positions_and_altitude() {
    let m = plane_mission();
    let land_start = MissionItem {
        lat_e7: 473_980_000,
        lon_e7: 85_460_000,
        alt_m: 12.5,
        ..m.items[5]
    };
    let s = stored_form(Vehicle::Plane, &land_start);
    assert_eq!(
        (s.frame, s.lat_e7, s.lon_e7, s.alt_m),
        (0, 473_980_000, 85_460_000, 12.5)
    );
    let wp = MissionItem {
        frame: frame::GLOBAL_RELATIVE_ALT_INT,
        alt_m: 123.456,
        current: true,
        ..m.items[3]
    };
    let s = stored_form(Vehicle::Copter, &wp);
    assert_eq!((s.frame, s.lat_e7, s.alt_m), (3, wp.lat_e7, 123.45));
    assert!(!s.current && s.autocontinue);
    let speed = MissionItem {
        lat_e7: 5,
        lon_e7: 6,
        alt_m: 7.0,
        ..m.items[2]
    };
    let s = stored_form(Vehicle::Plane, &speed);
    assert_eq!((s.frame, s.lat_e7, s.lon_e7, s.alt_m), (0, 0, 0, 0.0));
}

#[test]
fn nan_params_match_nan_or_zero_only() {
    assert!(param_equal(f32::NAN, f32::NAN));
    assert!(param_equal(f32::NAN, 0.0));
    assert!(param_equal(0.0, f32::NAN));
    assert!(!param_equal(f32::NAN, 1.0));
    assert!(param_equal(14.0, 14.0));
    assert!(!param_equal(14.0, 14.01));
}
