//! How the simulated vehicle takes and keeps FENCE and RALLY items: ArduPilot's checks and its
//! stored forms (docs/mavlink.md, "Fence and rally transfers").

use mavlink::dialects::common::{MavFrame, MavMissionResult, MISSION_ITEM_INT_DATA};

use super::GCS;
use crate::link::{verify, wire};
use crate::mission::{MissionItem, MissionKind, Vehicle};

/// A FENCE item as `MissionItemProtocol_Fence` takes it (`convert_MISSION_ITEM_INT_to_
/// AC_PolyFenceItem`) and reads it back (`get_item_as_mission_item`), or its refusal.
// The `_INT` frames are deprecated synonyms, but ArduPilot still lists them.
#[allow(deprecated)]
pub(super) fn fence_item(
    i: &MISSION_ITEM_INT_DATA,
) -> Result<MISSION_ITEM_INT_DATA, MavMissionResult> {
    use MavFrame::*;
    use MavMissionResult::*;
    let frames = [
        MAV_FRAME_GLOBAL,
        MAV_FRAME_GLOBAL_INT,
        MAV_FRAME_GLOBAL_RELATIVE_ALT,
        MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        MAV_FRAME_GLOBAL_TERRAIN_ALT,
        MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
    ];
    if !frames.contains(&i.frame) {
        return Err(MAV_MISSION_UNSUPPORTED_FRAME);
    }
    if !i.param1.is_finite() {
        return Err(MAV_MISSION_INVALID_PARAM1);
    }
    let polygon = matches!(i.command as u16, 5001 | 5002);
    if polygon && !(0.0..=255.0).contains(&i.param1) {
        return Err(MAV_MISSION_INVALID_PARAM1);
    }
    if !(5000..=5004).contains(&(i.command as u16)) {
        return Err(MAV_MISSION_UNSUPPORTED);
    }
    let item = wire::item_from_wire(i).map_err(|_| MAV_MISSION_ERROR)?;
    let stored = verify::stored_list_form(MissionKind::Fence, Vehicle::Copter, &item);
    Ok(wire::item_to_wire(&stored, i.seq, GCS, i.mission_type).expect("a fence command"))
}

/// `AC_PolyFence_loader::validate_fence`, as far as the items tell: polygons of at least 3
/// vertices that agree on their count and type, positive radii, one return point at most.
pub(super) fn fence_is_valid(items: &[MISSION_ITEM_INT_DATA]) -> bool {
    let as_items: Vec<MissionItem> = items
        .iter()
        .filter_map(|i| wire::item_from_wire(i).ok())
        .collect();
    as_items.len() == items.len() && crate::mission::fence_from_items(&as_items).is_ok()
}

/// A RALLY item as `MissionItemProtocol_Rally` takes it (`convert_MISSION_ITEM_INT_to_
/// RallyLocation`) and reads it back (`get_item`), or its refusal.
#[allow(deprecated)]
pub(super) fn rally_item(
    i: &MISSION_ITEM_INT_DATA,
) -> Result<MISSION_ITEM_INT_DATA, MavMissionResult> {
    use MavMissionResult::*;
    if i.command as u16 != 5100 {
        return Err(MAV_MISSION_UNSUPPORTED);
    }
    if !matches!(
        i.frame,
        MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    ) {
        return Err(MAV_MISSION_UNSUPPORTED_FRAME);
    }
    if i.x.unsigned_abs() > 900_000_000 {
        return Err(MAV_MISSION_INVALID_PARAM5_X);
    }
    if i.y.unsigned_abs() > 1_800_000_000 {
        return Err(MAV_MISSION_INVALID_PARAM6_Y);
    }
    if !(f32::from(i16::MIN)..=f32::from(i16::MAX)).contains(&i.z) {
        return Err(MAV_MISSION_INVALID_PARAM7);
    }
    let item = wire::item_from_wire(i).map_err(|_| MAV_MISSION_ERROR)?;
    let stored = verify::stored_list_form(MissionKind::Rally, Vehicle::Copter, &item);
    Ok(wire::item_to_wire(&stored, i.seq, GCS, i.mission_type).expect("a rally command"))
}
