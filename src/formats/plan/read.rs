//! Reading `.plan` files: the inverse of the writer in [`super`], refusing what mavplan cannot
//! carry faithfully, with the JSON path of the offending value.

use std::path::Path;

use serde_json::{Map, Value};

use super::{err, home_item, PlanError, ALT_MODE_CALC_ABOVE_TERRAIN};
use crate::formats::{read_text, wpl::MAX_FRAME, FormatError};
use crate::mission::{deg_to_e7, frame, Mission, MissionItem, Vehicle};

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
    integer(
        field(mission, "mission", "firmwareType")?,
        "mission.firmwareType",
    )?;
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
    obj.get(key).ok_or_else(|| {
        err(
            join(path, key),
            "missing (required in a QGroundControl plan)",
        )
    })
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
        None => Err(err(
            path,
            format!("is {}: expected a whole number", kind(v)),
        )),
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

/// A MAVLink parameter or altitude: a number within the range of an `f32`, or null for NaN.
/// A larger number would silently become an infinity, which no .plan can carry.
fn single(v: &Value, path: &str) -> Result<f32, PlanError> {
    let x = number_or_null(v, path)?;
    let single = x as f32;
    if single.is_infinite() {
        return Err(err(
            path,
            format!("is {x}: beyond the ±3.4e38 of the 32-bit float that MAVLink carries"),
        ));
    }
    Ok(single)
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
            format!(
                "has {} values: expected [latitude, longitude, AMSL altitude]",
                a.len()
            ),
        ));
    }
    let lat = position(&a[0], &format!("{path}[0]"), 90.0)?;
    let lon = position(&a[1], &format!("{path}[1]"), 180.0)?;
    let alt_path = format!("{path}[2]");
    let alt = match &a[2] {
        Value::Number(_) => single(&a[2], &alt_path)?,
        other => {
            return Err(err(
                alt_path,
                format!(
                    "is {}: expected the home's AMSL altitude in metres",
                    kind(other)
                ),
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
    if !(0..=i64::from(MAX_FRAME)).contains(&frame) {
        return Err(err(
            frame_path,
            format!("is {frame}: a MAV_FRAME is 0 to {}", MAX_FRAME),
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
            format!(
                "has {} values: expected 7 (p1, p2, p3, p4, latitude, longitude, altitude)",
                params.len()
            ),
        ));
    }
    let mut p = [0f32; 4];
    for (k, slot) in p.iter_mut().enumerate() {
        *slot = single(&params[k], &format!("{params_path}[{k}]"))?;
    }
    let lat_e7 = position(&params[4], &format!("{params_path}[4]"), 90.0)?;
    let lon_e7 = position(&params[5], &format!("{params_path}[5]"), 180.0)?;
    let alt_m = single(&params[6], &format!("{params_path}[6]"))?;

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
