//! A plane's mission against sitl/mock_vehicle.py playing an ArduPlane (`--vehicle plane`):
//! it uploads and verifies by ArduPlane's storage rules (src/link/verify.rs), the vehicle's
//! HEARTBEAT choosing the rules, and a NaN where ArduPlane refuses one is refused with the
//! right MAV_MISSION_INVALID_PARAMn, named in mavplan's error.

use mavlink::dialects::common::MavMissionResult;
use mavplan::link::{self, LinkError};
use mavplan::mission::{frame, Vehicle};
use mavplan::progress::Silent;
use mavplan_testkit::missions::e7;
use mavplan_testkit::mock::{self, opts, Mock, StoredItem, Transport};
use mavplan_testkit::ZURICH;

/// The params the mock plane holds for each item (item 0 skipped), as f32.
fn stored_params(stored: &[StoredItem]) -> Vec<[f32; 4]> {
    stored[1..]
        .iter()
        .map(|s| [s.param1, s.param2, s.param3, s.param4].map(|p| p as f32))
        .collect()
}

#[test]
fn a_plane_mission_with_a_landing_uploads_to_a_plane_and_verifies() {
    let m = mock::plane_mission_with_landing();
    let mock = Mock::start(Transport::UdpOut, &["--vehicle", "plane"]);
    let report = link::blocking::upload_and_verify(&mock.url, &m, &opts(150, 5), &Silent)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(report.verified && report.confirmed, "{report:?}");
    // What ArduPlane keeps, written out: the pitch, the airspeed without param4, no yaw on
    // the waypoints, NAV_LAND's yaw as 1; DO_LAND_START with its (zero) location in frame 0.
    let stored = mock.stored();
    let wp = [0.0; 4];
    assert_eq!(
        stored_params(&stored),
        vec![
            [15.0, 0.0, 0.0, 0.0],
            [0.0, 18.0, -1.0, 0.0],
            wp,
            wp,
            wp,
            [0.0; 4],
            wp,
            [0.0, 0.0, 0.0, 1.0],
        ]
    );
    let frames: Vec<(u16, u8)> = stored[1..].iter().map(|s| (s.command, s.frame)).collect();
    assert_eq!(
        frames,
        vec![
            (22, 3),
            (178, 0),
            (16, 3),
            (16, 3),
            (16, 3),
            (189, 0),
            (16, 3),
            (21, 3)
        ]
    );
    let land = &stored[mock::PLANE_LAND];
    assert_eq!(
        (land.x, land.y, land.z),
        (e7(ZURICH.lat_deg).into(), e7(ZURICH.lon_deg).into(), -3.5)
    );
    // The read-back differs from the mission as sent exactly where the real ArduPlane's did
    // ("item 8 param4: sent NaN, read back 1" under the rule that ignored the vehicle).
    let got = link::blocking::download(&mock.url, &opts(150, 5), &Silent).unwrap();
    assert_eq!(got.vehicle, Vehicle::Plane, "labelled from the HEARTBEAT");
    assert!(m.items[mock::PLANE_LAND].params[3].is_nan());
    assert_eq!(got.items[mock::PLANE_LAND].params[3], 1.0);
    assert_eq!(m.items[mock::PLANE_LAND_START].frame, frame::MISSION);
    assert_eq!(got.items[mock::PLANE_LAND_START].frame, frame::GLOBAL);
    assert_eq!(link::verify_for(Vehicle::Plane, &m, &got), Ok(()));
}

#[test]
fn the_heartbeat_decides_the_storage_rules_not_the_missions_label() {
    // A hold time (ArduPlane drops it, ArduCopter keeps it) and a fractional acceptance radius
    // (ArduPlane keeps 2 m, ArduCopter nothing), in a mission that says it is a copter's.
    let mut m = mock::plane_mission_with_landing();
    m.vehicle = Vehicle::Copter;
    m.items[3].params = [3.0, 2.6, 0.0, f32::NAN];
    for (vehicle, kept) in [
        ("plane", [0.0, 2.0, 0.0, 0.0]),
        ("copter", [3.0, 0.0, 0.0, 0.0]),
    ] {
        let mock = Mock::start(Transport::UdpOut, &["--vehicle", vehicle]);
        link::blocking::upload_and_verify(&mock.url, &m, &opts(150, 5), &Silent)
            .unwrap_or_else(|e| panic!("{vehicle}: {e}"));
        assert_eq!(stored_params(&mock.stored())[2], kept, "{vehicle}");
    }
}

#[test]
fn a_nan_where_arduplane_refuses_it_is_refused_and_the_param_named() {
    // AP_Mission::sanity_check_params: NaN only in param4 of waypoint, land and takeoff.
    let mock = Mock::start(Transport::UdpOut, &["--vehicle", "plane"]);
    for (seq, param, result, name) in [
        (
            mock::PLANE_SPEED,
            2,
            MavMissionResult::MAV_MISSION_INVALID_PARAM3,
            "MAV_MISSION_INVALID_PARAM3",
        ),
        (
            3,
            0,
            MavMissionResult::MAV_MISSION_INVALID_PARAM1,
            "MAV_MISSION_INVALID_PARAM1",
        ),
        (
            mock::PLANE_LAND_START,
            0,
            MavMissionResult::MAV_MISSION_INVALID_PARAM1,
            "MAV_MISSION_INVALID_PARAM1",
        ),
        (
            mock::PLANE_LAND,
            2,
            MavMissionResult::MAV_MISSION_INVALID_PARAM3,
            "MAV_MISSION_INVALID_PARAM3",
        ),
    ] {
        let mut m = mock::plane_mission_with_landing();
        m.items[seq].params[param] = f32::NAN;
        let err =
            link::blocking::upload_and_verify(&mock.url, &m, &opts(150, 5), &Silent).unwrap_err();
        match err.cause() {
            LinkError::Rejected {
                seq: got_seq,
                result: got,
                ..
            } => assert_eq!((*got_seq, *got), (Some(seq as u16), result), "{err}"),
            other => panic!("not a refusal: {other}"),
        }
        let text = err.to_string();
        assert!(
            text.contains(&format!("item {seq}")) && text.contains(name),
            "{text}"
        );
    }
}
