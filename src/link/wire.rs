//! The mission-protocol messages mavplan sends, and the conversion between
//! [`MissionItem`] and `MISSION_ITEM_INT` (the crate does the framing; this is only the fields).

// MISSION_REQUEST and MISSION_ITEM are deprecated, but vehicles still send them (ArduPilot does).
#![allow(deprecated)]

use mavlink::dialects::common::MavParamType;
use mavlink::dialects::common::{
    MavAutopilot, MavCmd, MavFrame, MavMessage, MavMissionResult, MavMissionType, MavModeFlag,
    MavState, MavType, HEARTBEAT_DATA, MISSION_ACK_DATA, MISSION_CLEAR_ALL_DATA,
    MISSION_COUNT_DATA, MISSION_ITEM_DATA, MISSION_ITEM_INT_DATA, MISSION_REQUEST_INT_DATA,
    MISSION_REQUEST_LIST_DATA, PARAM_SET_DATA,
};
use mavlink::types::CharArray;
use num_traits::FromPrimitive;

use crate::mission::{MissionItem, MissionKind};

/// A system id and component id pair, as MAVLink addresses a node.
pub type Address = (u8, u8);

/// The flight plan's mission type (the fence and the rally points have their own).
pub const MISSION: MavMissionType = MavMissionType::MAV_MISSION_TYPE_MISSION;

/// The `mission_type` that carries `kind`'s list.
pub fn mission_type(kind: MissionKind) -> MavMissionType {
    match kind {
        MissionKind::Mission => MISSION,
        MissionKind::Fence => MavMissionType::MAV_MISSION_TYPE_FENCE,
        MissionKind::Rally => MavMissionType::MAV_MISSION_TYPE_RALLY,
    }
}

/// `item` as MISSION_ITEM_INT number `seq` of the list `mission_type`, addressed to `target`.
///
/// Fails when the command or frame is not in MAVLink's common dialect, which mavplan speaks.
pub fn item_to_wire(
    item: &MissionItem,
    seq: u16,
    target: Address,
    mission_type: MavMissionType,
) -> Result<MISSION_ITEM_INT_DATA, String> {
    let command = MavCmd::from_u16(item.command).ok_or_else(|| {
        format!(
            "command {} is not a MAV_CMD of MAVLink's common dialect, which mavplan speaks",
            item.command
        )
    })?;
    let frame = MavFrame::from_u8(item.frame).ok_or_else(|| {
        format!(
            "frame {} is not a MAV_FRAME of MAVLink's common dialect",
            item.frame
        )
    })?;
    if !item.alt_m.is_finite() {
        return Err(format!("altitude is {}, not a number", item.alt_m));
    }
    Ok(MISSION_ITEM_INT_DATA {
        param1: item.params[0],
        param2: item.params[1],
        param3: item.params[2],
        param4: item.params[3],
        x: item.lat_e7,
        y: item.lon_e7,
        z: item.alt_m,
        seq,
        command,
        target_system: target.0,
        target_component: target.1,
        frame,
        current: u8::from(item.current),
        autocontinue: u8::from(item.autocontinue),
        mission_type,
    })
}

/// A received MISSION_ITEM_INT as a [`MissionItem`]; fails on a non-finite altitude, and on a
/// latitude beyond ±90° or longitude beyond ±180° (what no mission file can hold: the
/// `.waypoints` reader refuses them too, so a download never writes a file mavplan cannot read).
pub fn item_from_wire(m: &MISSION_ITEM_INT_DATA) -> Result<MissionItem, String> {
    if !m.z.is_finite() {
        return Err(format!("its altitude (z) is {}", m.z));
    }
    if m.x.unsigned_abs() > 900_000_000 {
        return Err(format!(
            "its latitude (x) {}° is outside ±90°",
            f64::from(m.x) * 1e-7
        ));
    }
    if m.y.unsigned_abs() > 1_800_000_000 {
        return Err(format!(
            "its longitude (y) {}° is outside ±180°",
            f64::from(m.y) * 1e-7
        ));
    }
    Ok(MissionItem {
        command: m.command as u16,
        frame: m.frame as u8,
        current: m.current != 0,
        autocontinue: m.autocontinue != 0,
        params: [m.param1, m.param2, m.param3, m.param4],
        lat_e7: m.x,
        lon_e7: m.y,
        alt_m: m.z,
    })
}

/// A received legacy MISSION_ITEM (float degrees) as a [`MissionItem`].
///
/// Its f32 degrees carry only about 1 m of precision; they are rounded to degrees × 10⁷.
pub fn item_from_legacy(m: &MISSION_ITEM_DATA) -> Result<MissionItem, String> {
    let to_e7 = |v: f32, what: &str| -> Result<i32, String> {
        let e7 = (f64::from(v) * 1e7).round();
        if !v.is_finite() || e7.abs() > f64::from(i32::MAX) {
            return Err(format!("its {what} is {v}"));
        }
        Ok(e7 as i32)
    };
    let int = MISSION_ITEM_INT_DATA {
        param1: m.param1,
        param2: m.param2,
        param3: m.param3,
        param4: m.param4,
        x: to_e7(m.x, "latitude (x)")?,
        y: to_e7(m.y, "longitude (y)")?,
        z: m.z,
        seq: m.seq,
        command: m.command,
        target_system: m.target_system,
        target_component: m.target_component,
        frame: m.frame,
        current: m.current,
        autocontinue: m.autocontinue,
        mission_type: m.mission_type,
    };
    item_from_wire(&int)
}

/// MISSION_COUNT announcing `count` items of the list `mission_type`.
pub fn count(target: Address, count: u16, mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
        count,
        target_system: target.0,
        target_component: target.1,
        mission_type,
        opaque_id: 0,
    })
}

/// MISSION_REQUEST_INT for item `seq` of the list `mission_type`.
pub fn request_int(target: Address, seq: u16, mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: target.0,
        target_component: target.1,
        mission_type,
    })
}

/// MISSION_REQUEST_LIST: start a download of the list `mission_type`.
pub fn request_list(target: Address, mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_REQUEST_LIST(MISSION_REQUEST_LIST_DATA {
        target_system: target.0,
        target_component: target.1,
        mission_type,
    })
}

/// MISSION_CLEAR_ALL for the list `mission_type` only (the other lists stay).
pub fn clear_all(target: Address, mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_CLEAR_ALL(MISSION_CLEAR_ALL_DATA {
        target_system: target.0,
        target_component: target.1,
        mission_type,
    })
}

/// MISSION_ACK with `result` for the list `mission_type`: ends a download, or cancels a
/// transfer.
pub fn ack(target: Address, result: MavMissionResult, mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: target.0,
        target_component: target.1,
        mavtype: result,
        mission_type,
        opaque_id: 0,
    })
}

/// PARAM_SET of `name` to `value`. The type sent is REAL32: ArduPilot ignores it and converts
/// the value to the parameter's own type (`GCS_MAVLINK::handle_param_set`, `AP_Param::set_float`).
pub fn param_set(target: Address, name: &str, value: f32) -> MavMessage {
    MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: value,
        target_system: target.0,
        target_component: target.1,
        param_id: name.into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    })
}

/// A parameter name as PARAM_VALUE and PARAM_ERROR carry it (up to 16 bytes, NUL-padded).
pub fn param_name(id: &CharArray<16>) -> String {
    id.to_str().unwrap_or_default().to_string()
}

/// Our HEARTBEAT: a ground control station, active.
pub fn heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

/// The name of `t` when it is not [`MISSION`] (a fence or rally point transfer, none of ours);
/// `None` for the mission. A mission transfer refuses or ignores the others' messages.
pub fn other_mission_type(t: MavMissionType) -> Option<&'static str> {
    foreign(MISSION, t)
}

/// The name of `t` when it is not `ours`, the list a transfer moves; `None` for its own. A
/// transfer refuses or ignores the other lists' messages.
pub fn foreign(ours: MavMissionType, t: MavMissionType) -> Option<&'static str> {
    (t != ours).then(|| mission_type_name(t))
}

/// A short name of a mission type for messages.
pub fn mission_type_name(t: MavMissionType) -> &'static str {
    match t {
        MavMissionType::MAV_MISSION_TYPE_MISSION => "MISSION",
        MavMissionType::MAV_MISSION_TYPE_FENCE => "FENCE",
        MavMissionType::MAV_MISSION_TYPE_RALLY => "RALLY",
        MavMissionType::MAV_MISSION_TYPE_ALL => "ALL",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::{cmd, frame};

    fn waypoint() -> MissionItem {
        MissionItem {
            command: cmd::NAV_WAYPOINT,
            frame: frame::GLOBAL_RELATIVE_ALT_INT,
            current: false,
            autocontinue: true,
            params: [0.0, 2.0, f32::NAN, f32::NAN],
            lat_e7: 473_977_420,
            lon_e7: 85_455_940,
            alt_m: 61.25,
        }
    }

    #[test]
    fn item_round_trips_through_mission_item_int() {
        let item = waypoint();
        let w = item_to_wire(&item, 7, (1, 1), MISSION).unwrap();
        assert_eq!((w.seq, w.target_system, w.command as u16), (7, 1, 16));
        assert_eq!(w.frame as u8, 6);
        let back = item_from_wire(&w).unwrap();
        assert_eq!(back.lat_e7, item.lat_e7);
        assert_eq!(back.lon_e7, item.lon_e7);
        assert_eq!(back.alt_m, item.alt_m);
        assert!(back.params[2].is_nan() && back.params[1] == 2.0);
    }

    #[test]
    fn unknown_command_and_nan_altitude_are_refused() {
        let mut item = waypoint();
        item.command = 65_000;
        assert!(item_to_wire(&item, 0, (1, 1), MISSION)
            .unwrap_err()
            .contains("65000"));
        let mut item = waypoint();
        item.alt_m = f32::NAN;
        assert!(item_to_wire(&item, 0, (1, 1), MISSION).is_err());
    }

    #[test]
    fn legacy_item_is_rounded_to_e7() {
        let w = item_to_wire(&waypoint(), 3, (1, 1), MISSION).unwrap();
        let legacy = MISSION_ITEM_DATA {
            param1: w.param1,
            param2: w.param2,
            param3: w.param3,
            param4: w.param4,
            x: 47.397_742,
            y: 8.545_594,
            z: w.z,
            seq: 3,
            command: w.command,
            target_system: 255,
            target_component: 190,
            frame: w.frame,
            current: 0,
            autocontinue: 1,
            mission_type: MISSION,
        };
        let back = item_from_legacy(&legacy).unwrap();
        // f32 keeps ~7 significant digits: within a few 1e-6 degrees of the original.
        assert!((back.lat_e7 - 473_977_420).abs() < 50, "{}", back.lat_e7);
        assert!((back.lon_e7 - 85_455_940).abs() < 10, "{}", back.lon_e7);
        let bad = MISSION_ITEM_DATA {
            x: f32::NAN,
            ..legacy
        };
        assert!(item_from_legacy(&bad).unwrap_err().contains("latitude"));
    }
}
