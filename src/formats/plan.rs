//! QGroundControl `.plan` files (JSON): the mission as QGC's Plan view opens and saves it.
//!
//! Layout (DESIGN §7): `{"fileType": "Plan", "version": 1, "groundStation": "mavplan",
//! "mission": {...}, "geoFence": {"version": 2, "circles": [], "polygons": []},
//! "rallyPoints": {"version": 2, "points": []}}`, the mission being
//! `{"version": 2, "firmwareType": 3, "vehicleType", "cruiseSpeed", "hoverSpeed",
//! "globalPlanAltitudeMode", "plannedHomePosition": [lat, lon, amsl], "items": [...]}`.
//! Home is not an item in a `.plan`: item 0 of a [`Mission`] becomes `plannedHomePosition`, and
//! reading rebuilds it (see [`home_item`]).
//!
//! Each other item is a `SimpleItem` with `command`, `frame`, `params` (7 numbers: p1–p4,
//! latitude, longitude, altitude; NaN is written `null`, as QGC does), `autoContinue` and
//! `doJumpId` (the item's 1-based number, home being 0). Items that carry an altitude also get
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
use super::{read_text, write_atomic, FormatError};
use crate::mission::{cmd, deg_to_e7, frame, Mission, MissionItem, Vehicle};

/// The `groundStation` we write.
pub const GROUND_STATION: &str = "mavplan";
/// MAV_AUTOPILOT_ARDUPILOTMEGA: the `firmwareType` we write.
pub const FIRMWARE_ARDUPILOT: u64 = 3;
/// QGC's offline default cruise speed (m/s), written when the plan is not for a plane.
pub const DEFAULT_CRUISE_SPEED_MPS: f64 = 15.0;
/// QGC's offline default hover speed (m/s), written when the plan is not for a copter.
pub const DEFAULT_HOVER_SPEED_MPS: f64 = 5.0;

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
pub struct PlanError {
    /// The JSON path of the offending value, e.g. `mission.items[3].params[2]`.
    pub json_path: String,
    /// What is wrong, and what was expected.
    pub message: String,
}

fn err(json_path: impl Into<String>, message: impl Into<String>) -> PlanError {
    PlanError {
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
fn f32_value(x: f32, path: &str) -> Result<Value, PlanError> {
    if x.is_nan() {
        return Ok(Value::Null);
    }
    f32_json(x)
        .map(number)
        .ok_or_else(|| err(path, format!("{x} cannot be written: JSON has no infinity")))
}

/// The `.plan` JSON text of `mission` (item 0 is home), indented like QGroundControl's.
///
/// Fails for a mission without items (a `.plan` needs a home position), a NaN home altitude,
/// and an infinite parameter or altitude (JSON has no infinity).
pub fn to_string(mission: &Mission) -> Result<String, PlanError> {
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
pub fn to_json(mission: &Mission) -> Result<Value, PlanError> {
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
        Vehicle::Plane => (speed.unwrap_or(DEFAULT_CRUISE_SPEED_MPS), DEFAULT_HOVER_SPEED_MPS),
        Vehicle::Copter => (DEFAULT_CRUISE_SPEED_MPS, speed.unwrap_or(DEFAULT_HOVER_SPEED_MPS)),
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
        "geoFence": { "version": 2, "circles": [], "polygons": [] },
        "rallyPoints": { "version": 2, "points": [] },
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

/// Read a `.plan` file into a mission.
pub fn read(path: &Path) -> Result<Mission, FormatError> {
    parse(&read_text(path)?).map_err(|source| FormatError::Plan {
        path: path.to_path_buf(),
        source,
    })
}

/// Parse `.plan` JSON text into a mission: home (rebuilt by [`home_item`] from
/// `plannedHomePosition`) followed by the `SimpleItem`s.
///
/// Refuses, naming the JSON path: a document that is not JSON or not a Plan (`fileType`,
/// `version` 1, mission `version` 2), a `vehicleType` that is neither a multirotor nor a fixed
/// wing, a `ComplexItem` (a survey or corridor pattern, which only QGC can expand into items),
/// a malformed item (`command`, `frame`, 7 `params`, `autoContinue`), a null or out-of-range
/// latitude or longitude, an `AltitudeMode` or `Altitude` that contradicts the frame or
/// `params[6]`, and a non-empty geofence or rally point list (mavplan uploads only the mission,
/// so it will not silently drop them).
pub fn parse(text: &str) -> Result<Mission, PlanError> {
    let doc: Value =
        serde_json::from_str(text).map_err(|e| err("", format!("not valid JSON: {e}")))?;
    let root = object(&doc, "")?;
    let file_type = string(field(root, "", "fileType")?, "fileType")?;
    if file_type != "Plan" {
        return Err(err(
            "fileType",
            format!("is \"{file_type}\": expected \"Plan\" (a QGroundControl plan file)"),
        ));
    }
    expect_version(root, "", 1)?;
    let mission = object(field(root, "", "mission")?, "mission")?;
    expect_version(mission, "mission", 2)?;
    integer(field(mission, "mission", "firmwareType")?, "mission.firmwareType")?;
    let vehicle = match mission.get("vehicleType") {
        None => Vehicle::default(),
        Some(v) => vehicle(integer(v, "mission.vehicleType")?)?,
    };
    let home = home_position(field(mission, "mission", "plannedHomePosition")?)?;
    let list = array(field(mission, "mission", "items")?, "mission.items")?;
    let mut items = Vec::with_capacity(list.len() + 1);
    items.push(home);
    for (i, v) in list.iter().enumerate() {
        items.push(simple_item(v, &format!("mission.items[{i}]"))?);
    }
    check_empty(root, "geoFence", &["circles", "polygons"])?;
    check_empty(root, "rallyPoints", &["points"])?;
    Ok(Mission { vehicle, items })
}

fn field<'a>(obj: &'a Map<String, Value>, path: &str, key: &str) -> Result<&'a Value, PlanError> {
    obj.get(key)
        .ok_or_else(|| err(join(path, key), "missing (required in a QGroundControl plan)"))
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>, PlanError> {
    v.as_object()
        .ok_or_else(|| err(path, format!("is {}: expected an object", kind(v))))
}

fn array<'a>(v: &'a Value, path: &str) -> Result<&'a Vec<Value>, PlanError> {
    v.as_array()
        .ok_or_else(|| err(path, format!("is {}: expected an array", kind(v))))
}

fn string<'a>(v: &'a Value, path: &str) -> Result<&'a str, PlanError> {
    v.as_str()
        .ok_or_else(|| err(path, format!("is {}: expected a string", kind(v))))
}

/// A whole number (QGC writes integers; `16.0` is accepted too).
fn integer(v: &Value, path: &str) -> Result<i64, PlanError> {
    if let Some(i) = v.as_i64() {
        return Ok(i);
    }
    match v.as_f64() {
        Some(f) if f.fract() == 0.0 && f.abs() < 9e15 => Ok(f as i64),
        Some(f) => Err(err(path, format!("is {f}: expected a whole number"))),
        None => Err(err(path, format!("is {}: expected a whole number", kind(v)))),
    }
}

/// A number, or null for NaN (QGC writes NaN as null).
fn number_or_null(v: &Value, path: &str) -> Result<f64, PlanError> {
    match v {
        Value::Null => Ok(f64::NAN),
        Value::Number(n) => Ok(n.as_f64().unwrap_or(f64::NAN)),
        other => Err(err(
            path,
            format!("is {}: expected a number or null", kind(other)),
        )),
    }
}

fn expect_version(obj: &Map<String, Value>, path: &str, want: i64) -> Result<(), PlanError> {
    let p = join(path, "version");
    let got = integer(field(obj, path, "version")?, &p)?;
    if got != want {
        return Err(err(
            p,
            format!("is {got}: only version {want} is supported (open and save the plan in a current QGroundControl)"),
        ));
    }
    Ok(())
}

/// MAV_TYPE to the vehicle kinds mavplan plans for.
fn vehicle(mav_type: i64) -> Result<Vehicle, PlanError> {
    match mav_type {
        1 => Ok(Vehicle::Plane),
        // Quadrotor, coaxial, helicopter, hexarotor, octorotor, tricopter, dodecarotor, decarotor.
        2 | 3 | 4 | 13 | 14 | 15 | 29 | 35 => Ok(Vehicle::Copter),
        other => Err(err(
            "mission.vehicleType",
            format!("MAV_TYPE {other} is not supported: expected a fixed wing (1) or a multirotor (2, 3, 4, 13, 14, 15, 29, 35)"),
        )),
    }
}

/// A latitude or longitude: a number within ±`limit`, as degrees × 10⁷.
fn position(v: &Value, path: &str, limit: f64) -> Result<i32, PlanError> {
    let deg = match v {
        Value::Number(n) => n.as_f64().unwrap_or(f64::NAN),
        Value::Null => {
            return Err(err(
                path,
                "is null: positions are kept as degrees x 1e7 and need a number (0 for a command without a position)",
            ))
        }
        other => return Err(err(path, format!("is {}: expected degrees", kind(other)))),
    };
    if !deg.is_finite() || deg.abs() > limit {
        return Err(err(
            path,
            format!("is {deg}: expected -{limit} to {limit} degrees"),
        ));
    }
    Ok(deg_to_e7(deg))
}

fn home_position(v: &Value) -> Result<MissionItem, PlanError> {
    let path = "mission.plannedHomePosition";
    let a = array(v, path)?;
    if a.len() != 3 {
        return Err(err(
            path,
            format!("has {} values: expected [latitude, longitude, AMSL altitude]", a.len()),
        ));
    }
    let lat = position(&a[0], &format!("{path}[0]"), 90.0)?;
    let lon = position(&a[1], &format!("{path}[1]"), 180.0)?;
    let alt_path = format!("{path}[2]");
    let alt = match &a[2] {
        Value::Number(n) => n.as_f64().unwrap_or(f64::NAN) as f32,
        other => {
            return Err(err(
                alt_path,
                format!("is {}: expected the home's AMSL altitude in metres", kind(other)),
            ))
        }
    };
    Ok(home_item(lat, lon, alt))
}

fn simple_item(v: &Value, path: &str) -> Result<MissionItem, PlanError> {
    let obj = object(v, path)?;
    let ty = string(field(obj, path, "type")?, &join(path, "type"))?;
    match ty {
        "SimpleItem" => {}
        "ComplexItem" => {
            let what = obj
                .get("complexItemType")
                .and_then(Value::as_str)
                .unwrap_or("complex item");
            return Err(err(
                path,
                format!("is a ComplexItem ({what}): mavplan cannot expand survey or landing patterns into items; upload the plan from QGroundControl, then `mavplan download` it to a .waypoints file"),
            ));
        }
        other => {
            return Err(err(
                join(path, "type"),
                format!("is \"{other}\": expected \"SimpleItem\""),
            ))
        }
    }
    let cmd_path = join(path, "command");
    let command = integer(field(obj, path, "command")?, &cmd_path)?;
    if !(0..=i64::from(u16::MAX)).contains(&command) {
        return Err(err(
            cmd_path,
            format!("is {command}: a MAV_CMD is 0 to 65535"),
        ));
    }
    let frame_path = join(path, "frame");
    let frame = integer(field(obj, path, "frame")?, &frame_path)?;
    if !(0..=i64::from(super::wpl::MAX_FRAME)).contains(&frame) {
        return Err(err(
            frame_path,
            format!("is {frame}: a MAV_FRAME is 0 to {}", super::wpl::MAX_FRAME),
        ));
    }
    let frame = frame as u8;
    let ac_path = join(path, "autoContinue");
    let autocontinue = field(obj, path, "autoContinue")?
        .as_bool()
        .ok_or_else(|| err(&ac_path, "expected true or false"))?;
    if let Some(id) = obj.get("doJumpId") {
        let id_path = join(path, "doJumpId");
        if integer(id, &id_path)? < 0 {
            return Err(err(id_path, "expected a non-negative item number"));
        }
    }

    let params_path = join(path, "params");
    let params = array(field(obj, path, "params")?, &params_path)?;
    if params.len() != 7 {
        return Err(err(
            params_path,
            format!("has {} values: expected 7 (p1, p2, p3, p4, latitude, longitude, altitude)", params.len()),
        ));
    }
    let mut p = [0f32; 4];
    for (k, slot) in p.iter_mut().enumerate() {
        *slot = number_or_null(&params[k], &format!("{params_path}[{k}]"))? as f32;
    }
    let lat_e7 = position(&params[4], &format!("{params_path}[4]"), 90.0)?;
    let lon_e7 = position(&params[5], &format!("{params_path}[5]"), 180.0)?;
    let alt_m = number_or_null(&params[6], &format!("{params_path}[6]"))? as f32;

    check_altitude_keys(obj, path, frame, alt_m)?;

    Ok(MissionItem {
        command: command as u16,
        frame,
        current: false,
        autocontinue,
        params: p,
        lat_e7,
        lon_e7,
        alt_m,
    })
}

/// QGC's `AltitudeMode` and `Altitude`, when present, must agree with the frame and params[6].
fn check_altitude_keys(
    obj: &Map<String, Value>,
    path: &str,
    frame: u8,
    alt_m: f32,
) -> Result<(), PlanError> {
    let Some(mode_value) = obj.get("AltitudeMode") else {
        return Ok(());
    };
    let mode_path = join(path, "AltitudeMode");
    let mode = integer(mode_value, &mode_path)?;
    let canonical = frame::canonical(frame);
    let fits = match mode {
        1 => canonical == frame::GLOBAL_RELATIVE_ALT,
        2 | 3 => canonical == frame::GLOBAL,
        4 => canonical == frame::GLOBAL_TERRAIN_ALT,
        _ => {
            return Err(err(
                mode_path,
                format!("is {mode}: expected 1 (relative), 2 (absolute), 3 (calculated above terrain) or 4 (terrain frame)"),
            ))
        }
    };
    if !fits {
        return Err(err(
            mode_path,
            format!("is {mode} but the item's frame is {frame}: AltitudeMode 1 goes with frame 3 (or 6), 2 and 3 with frame 0 (or 5), 4 with frame 10 (or 11)"),
        ));
    }
    if mode as u64 == ALT_MODE_CALC_ABOVE_TERRAIN {
        // params[6] is the AMSL altitude QGC computed; `Altitude` is the height above terrain.
        if alt_m.is_nan() {
            return Err(err(
                join(path, "params[6]"),
                "is null: QGroundControl has not calculated this item's AMSL altitude from terrain yet (AltitudeMode 3); open the plan in QGC with terrain data and save it again",
            ));
        }
        return Ok(());
    }
    if let Some(a) = obj.get("Altitude") {
        let alt_path = join(path, "Altitude");
        let stated = number_or_null(a, &alt_path)?;
        if !stated.is_nan() && !alt_m.is_nan() && stated as f32 != alt_m {
            return Err(err(
                alt_path,
                format!("is {stated} but params[6] is {alt_m}: the file contradicts itself"),
            ));
        }
    }
    Ok(())
}

/// `geoFence` / `rallyPoints`, when present, must be empty: mavplan uploads only the mission.
fn check_empty(root: &Map<String, Value>, key: &str, lists: &[&str]) -> Result<(), PlanError> {
    let Some(v) = root.get(key) else {
        return Ok(());
    };
    let obj = object(v, key)?;
    for list in lists {
        if let Some(l) = obj.get(*list) {
            let p = join(key, list);
            let n = array(l, &p)?.len();
            if n > 0 {
                return Err(err(
                    p,
                    format!("has {n} entries: mavplan uploads only the mission and would drop them; remove them, or upload this plan from QGroundControl"),
                ));
            }
        }
    }
    Ok(())
}
