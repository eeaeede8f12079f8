//! QGroundControl `.plan` files (JSON): the mission as QGC's Plan view opens and saves it.
//! (Named after QGC rather than the file's extension, which would clash with the planner,
//! [`crate::plan`].)
//!
//! Layout: `{"fileType": "Plan", "version": 1, "groundStation": "mavplan",
//! "mission": {...}, "geoFence": {"version": 2, "circles": [...], "polygons": [...]},
//! "rallyPoints": {"version": 2, "points": [...]}}` (the fence and rally points: [`fence`]),
//! the mission being
//! `{"version": 2, "firmwareType": 3, "vehicleType", "cruiseSpeed", "hoverSpeed",
//! "globalPlanAltitudeMode", "plannedHomePosition": [lat, lon, amsl], "items": [...]}`.
//! Home is not an item in a `.plan`: item 0 of a [`Mission`] becomes `plannedHomePosition`, and
//! reading rebuilds it (see [`home_item`]).
//!
//! Each other item is a `SimpleItem` with `command`, `frame`, `params` (7 numbers: p1–p4,
//! latitude, longitude, altitude; NaN is written `null`, as QGC does), `autoContinue` and
//! `doJumpId` (the item's number, home being 0, as QGC's `MissionItem::save` writes its sequence
//! number). A DO_JUMP's param1 is the `doJumpId` of its target: writing, the target's number
//! (which is its `doJumpId`); reading, it is looked up among the items' `doJumpId`s as QGC does
//! on loading (`MissionController::_loadJsonMissionFileV2`). Items that carry an altitude also get
//! QGC's `AltitudeMode`, `Altitude` and `AMSLAltAboveTerrain`. QGC's altitude modes
//! (`QGroundControlQmlGlobal::AltMode`, since QGC 4.1 `AltitudeFrame`; the numbers 1–4 have not
//! changed since they were introduced) are
//!
//! | AltitudeMode | meaning                     | MAV_FRAME |
//! |--------------|-----------------------------|-----------|
//! | 0            | mixed (plan-wide only)      | —         |
//! | 1            | relative to home            | 3 (6)     |
//! | 2            | absolute (AMSL)             | 0 (5)     |
//! | 3            | AMSL calculated by QGC from its terrain data; `Altitude` is above terrain, `params[6]` and `AMSLAltAboveTerrain` AMSL | 0 |
//! | 4            | terrain frame (above terrain, autopilot's DEM) | 10 (11) |
//! | 5            | none (a distance, not an altitude) | —  |
//!
//! We write 1, 2 or 4 from the item's frame, `Altitude` = the item's altitude and
//! `AMSLAltAboveTerrain` = `null` (QGC writes NaN there for every mode but 3). Reading takes the
//! frame and `params` as the truth and refuses an `AltitudeMode` or `Altitude` that contradicts
//! them.
//!
//! `cruiseSpeed` (fixed wing) and `hoverSpeed` (multirotor) are QGC's speeds for estimating the
//! flight time until a DO_CHANGE_SPEED: the key of the mission's vehicle carries the speed of the
//! mission's first DO_CHANGE_SPEED (airspeed or ground speed), the other key QGC's own offline
//! default (15 m/s cruise, 5 m/s hover), as QGC itself would write.

use std::path::Path;

use serde_json::{json, Map, Number, Value};

use super::numbers::{e7_text, f32_json};
use super::{write_atomic, FormatError};
use crate::mission::{cmd, frame, Mission, MissionItem, Vehicle};

mod fence;
mod read;
pub use fence::{GEOFENCE_VERSION, RALLY_VERSION, ZONE_VERSION};
pub use read::{parse, read};

/// The `groundStation` we write.
pub const GROUND_STATION: &str = "mavplan";
/// MAV_AUTOPILOT_ARDUPILOTMEGA: the `firmwareType` we write.
pub const FIRMWARE_ARDUPILOT: u64 = 3;
/// QGC's offline default cruise speed (m/s), written when the plan is not for a plane.
pub const DEFAULT_CRUISE_SPEED_MPS: f64 = 15.0;
/// QGC's offline default hover speed (m/s), written when the plan is not for a copter.
pub const DEFAULT_HOVER_SPEED_MPS: f64 = 5.0;

/// MAV_CMD_DO_JUMP, whose param1 a `.plan` gives as the target's `doJumpId`.
pub const MAV_CMD_DO_JUMP: u16 = 177;

/// QGC `AltitudeMode`: relative to home.
pub const ALT_MODE_RELATIVE: u64 = 1;
/// QGC `AltitudeMode`: absolute (AMSL).
pub const ALT_MODE_ABSOLUTE: u64 = 2;
/// QGC `AltitudeMode`: AMSL computed by QGC from its terrain data (frame 0).
pub const ALT_MODE_CALC_ABOVE_TERRAIN: u64 = 3;
/// QGC `AltitudeMode`: MAV_FRAME_GLOBAL_TERRAIN_ALT.
pub const ALT_MODE_TERRAIN_FRAME: u64 = 4;

/// A `.plan` that cannot be read (or a mission that cannot be written as one): where in the
/// JSON (`mission.items[3].params`; empty for the document as a whole) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}{message}", if json_path.is_empty() { String::new() } else { format!("{json_path}: ") })]
pub struct QgcError {
    /// The JSON path of the offending value, e.g. `mission.items[3].params[2]`.
    pub json_path: String,
    /// What is wrong, and what was expected.
    pub message: String,
}

fn err(json_path: impl Into<String>, message: impl Into<String>) -> QgcError {
    QgcError {
        json_path: json_path.into(),
        message: message.into(),
    }
}

/// The home item that reading a `.plan` rebuilds from `plannedHomePosition` (a `.plan` keeps
/// only the position): NAV_WAYPOINT in frame 0 (AMSL), current, auto-continue, parameters 0.
pub fn home_item(lat_e7: i32, lon_e7: i32, alt_amsl_m: f32) -> MissionItem {
    MissionItem {
        command: cmd::NAV_WAYPOINT,
        frame: frame::GLOBAL,
        current: true,
        autocontinue: true,
        params: [0.0; 4],
        lat_e7,
        lon_e7,
        alt_m: alt_amsl_m,
    }
}

/// The QGC `AltitudeMode` for an item's frame, if the frame is one of the global altitude frames.
pub fn altitude_mode(frame: u8) -> Option<u64> {
    match frame::canonical(frame) {
        frame::GLOBAL_RELATIVE_ALT => Some(ALT_MODE_RELATIVE),
        frame::GLOBAL => Some(ALT_MODE_ABSOLUTE),
        frame::GLOBAL_TERRAIN_ALT => Some(ALT_MODE_TERRAIN_FRAME),
        _ => None,
    }
}

/// Whether QGC treats `command` as carrying an altitude (a position or an altitude alone), and
/// so writes `AltitudeMode`, `Altitude` and `AMSLAltAboveTerrain` for it.
fn carries_altitude(command: u16) -> bool {
    // NAV_WAYPOINT, LOITER_UNLIM/TURNS/TIME, LAND, TAKEOFF, CONTINUE_AND_CHANGE_ALT,
    // LOITER_TO_ALT, SPLINE_WAYPOINT, VTOL_TAKEOFF, VTOL_LAND, DO_SET_ROI_LOCATION, DO_SET_ROI.
    matches!(
        command,
        16 | 17 | 18 | 19 | 21 | 22 | 30 | 31 | 82 | 84 | 85 | 195 | 201
    )
}

/// The speed (m/s) of the mission's first DO_CHANGE_SPEED that sets an airspeed or ground speed.
fn planned_speed(items: &[MissionItem]) -> Option<f64> {
    items
        .iter()
        .find(|it| {
            it.command == cmd::DO_CHANGE_SPEED
                && (it.params[0] == 0.0 || it.params[0] == 1.0)
                && it.params[1] > 0.0
                && it.params[1].is_finite()
        })
        .and_then(|it| f32_json(it.params[1]))
}

/// A JSON number, written as an integer when it is one (as QGC writes `0`, not `0.0`).
fn number(v: f64) -> Value {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        Value::from(v as i64)
    } else {
        Number::from_f64(v).map_or(Value::Null, Value::Number)
    }
}

/// Degrees × 10⁷ as the JSON number nearest the exact decimal, so that it prints as that decimal
/// (`47.397742`, never `47.397742000000006`) and reads back to the same integer.
fn degrees(e7: i32) -> Value {
    number(e7_text(e7).parse::<f64>().unwrap_or(f64::NAN))
}

/// An `f32` as JSON, `null` for NaN; an infinity is refused (JSON cannot carry it).
fn f32_value(x: f32, path: &str) -> Result<Value, QgcError> {
    if x.is_nan() {
        return Ok(Value::Null);
    }
    f32_json(x)
        .map(number)
        .ok_or_else(|| err(path, format!("{x} cannot be written: JSON has no infinity")))
}

/// A DO_JUMP's param1 must be the number of an item after home (1 to `count - 1`), which is
/// that item's `doJumpId`.
fn jump_target(p1: f32, count: usize, item_path: &str) -> Result<(), QgcError> {
    if p1.fract() == 0.0 && p1 >= 1.0 && (p1 as usize) < count {
        return Ok(());
    }
    Err(err(
        format!("{item_path}.params[0]"),
        format!("is {p1}: a DO_JUMP in a .plan must jump to an item after home (1 to {}), whose doJumpId is its number; QGroundControl would refuse the plan (write a .waypoints file instead)", count.saturating_sub(1)),
    ))
}

/// The `.plan` JSON text of `mission` (item 0 is home), indented like QGroundControl's.
///
/// Fails for a mission without items (a `.plan` needs a home position), a NaN home altitude,
/// an infinite parameter or altitude (JSON has no infinity), and a DO_JUMP whose param1 is not
/// the number of an item after home (QGroundControl would refuse the plan: only items have a
/// `doJumpId`, home has none).
pub fn to_string(mission: &Mission) -> Result<String, QgcError> {
    let value = to_json(mission)?;
    let mut out = Vec::new();
    let formatter = serde_json::ser::PrettyFormatter::with_indent(b"    ");
    let mut ser = serde_json::Serializer::with_formatter(&mut out, formatter);
    serde::Serialize::serialize(&value, &mut ser)
        .map_err(|e| err("", format!("cannot serialise the plan: {e}")))?;
    out.push(b'\n');
    String::from_utf8(out).map_err(|e| err("", format!("cannot serialise the plan: {e}")))
}

/// The `.plan` document of `mission` as a JSON value (see [`to_string`]).
pub fn to_json(mission: &Mission) -> Result<Value, QgcError> {
    let home = mission.items.first().ok_or_else(|| {
        err(
            "mission.plannedHomePosition",
            "the mission has no items: a .plan needs item 0 (home) for its planned home position",
        )
    })?;
    if home.alt_m.is_nan() {
        return Err(err(
            "mission.plannedHomePosition",
            "the home item's altitude is NaN: a planned home position needs an AMSL altitude",
        ));
    }
    let home_alt = f32_value(home.alt_m, "mission.plannedHomePosition[2]")?;

    let mut items = Vec::with_capacity(mission.items.len().saturating_sub(1));
    let mut modes = Vec::new();
    for (seq, it) in mission.items.iter().enumerate().skip(1) {
        let path = format!("mission.items[{}]", seq - 1);
        if it.command == MAV_CMD_DO_JUMP {
            jump_target(it.params[0], mission.items.len(), &path)?;
        }
        let mut params = Vec::with_capacity(7);
        for (k, p) in it.params.iter().enumerate() {
            params.push(f32_value(*p, &format!("{path}.params[{k}]"))?);
        }
        params.push(degrees(it.lat_e7));
        params.push(degrees(it.lon_e7));
        let alt = f32_value(it.alt_m, &format!("{path}.params[6]"))?;
        params.push(alt.clone());

        let mut obj = Map::new();
        obj.insert("type".into(), json!("SimpleItem"));
        obj.insert("command".into(), json!(it.command));
        obj.insert("frame".into(), json!(it.frame));
        obj.insert("params".into(), Value::Array(params));
        obj.insert("autoContinue".into(), json!(it.autocontinue));
        obj.insert("doJumpId".into(), json!(seq));
        if let (true, Some(mode)) = (carries_altitude(it.command), altitude_mode(it.frame)) {
            obj.insert("AltitudeMode".into(), json!(mode));
            obj.insert("Altitude".into(), alt);
            obj.insert("AMSLAltAboveTerrain".into(), Value::Null);
            modes.push(mode);
        }
        items.push(Value::Object(obj));
    }
    // One mode for the whole plan when every altitude item agrees, else QGC's "mixed" (0).
    let global_mode = match modes.first() {
        Some(&m) if modes.iter().all(|&x| x == m) => m,
        Some(_) => 0,
        None => ALT_MODE_RELATIVE,
    };

    let speed = planned_speed(&mission.items);
    let (cruise, hover) = match mission.vehicle {
        Vehicle::Plane => (
            speed.unwrap_or(DEFAULT_CRUISE_SPEED_MPS),
            DEFAULT_HOVER_SPEED_MPS,
        ),
        Vehicle::Copter => (
            DEFAULT_CRUISE_SPEED_MPS,
            speed.unwrap_or(DEFAULT_HOVER_SPEED_MPS),
        ),
    };

    Ok(json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": GROUND_STATION,
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_ARDUPILOT,
            "vehicleType": mission.vehicle.mav_type(),
            "cruiseSpeed": number(cruise),
            "hoverSpeed": number(hover),
            "globalPlanAltitudeMode": global_mode,
            "plannedHomePosition": [degrees(home.lat_e7), degrees(home.lon_e7), home_alt],
            "items": items,
        },
        "geoFence": fence::geofence_json(&mission.fence)?,
        "rallyPoints": fence::rally_json(&mission.rally)?,
    }))
}

/// Write `mission` as a `.plan` file, atomically (see [`write_atomic`]).
pub fn write(path: &Path, mission: &Mission) -> Result<(), FormatError> {
    let text = to_string(mission).map_err(|source| FormatError::Plan {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomic(path, text.as_bytes())
}
