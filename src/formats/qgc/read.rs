//! Reading `.plan` files: the inverse of the writer in [`super`], refusing what mavplan cannot
//! carry faithfully, with the JSON path of the offending value.
//!
//! The document is read into typed structs, [`serde_path_to_error`] naming the place of a value
//! that does not fit; what needs two keys at once, or a place inside `params`, is checked after.

use std::marker::PhantomData;
use std::path::Path;

use serde::de::{self, value::MapAccessDeserializer, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use serde_json::Value;
use serde_path_to_error::Segment;

use super::fence::{read_geofence, read_rally};
use super::{err, home_item, QgcError, ALT_MODE_CALC_ABOVE_TERRAIN, MAV_CMD_DO_JUMP};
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
/// `params[6]`, a DO_JUMP whose param1 (a `doJumpId` in a `.plan`) is no item's `doJumpId`, and a
/// `geoFence` or `rallyPoints` that QGroundControl would refuse or that mavplan cannot carry (a
/// version other than 2, a polygon of fewer than 3 vertices, a radius that is not positive, a
/// position that is null or out of range; docs/formats.md). The fence's polygons come
/// first among its zones, then its circles.
pub fn parse(text: &str) -> Result<Mission, QgcError> {
    // Through a `Value`, so that an item's `type` is read before the rest of the item.
    let doc: Value =
        serde_json::from_str(text).map_err(|e| err("", format!("not valid JSON: {e}")))?;
    typed::<Object<Header>>(&doc, "")?;
    let Object(Document {
        mission: Object(mission),
        geo_fence,
        rally_points,
    }) = typed(&doc, "")?;
    let mut items = Vec::with_capacity(mission.items.len() + 1);
    items.push(home_position(&mission.planned_home_position)?);
    let mut jump_ids = Vec::with_capacity(mission.items.len());
    for (i, v) in mission.items.iter().enumerate() {
        let (it, jump_id) = item(v, &format!("mission.items[{i}]"))?;
        items.push(it);
        jump_ids.push(jump_id);
    }
    resolve_jumps(&mut items[1..], &jump_ids)?;
    let mut out = Mission::new(mission.vehicle_type, items);
    if let Some(fence) = geo_fence {
        out.fence = read_geofence(&fence)?;
    }
    if let Some(rally) = rally_points {
        out.rally = read_rally(&rally)?;
    }
    Ok(out)
}

/// What says which file this is: read first, so that a file of another kind or version is
/// refused as such rather than for what it holds.
#[derive(Deserialize)]
struct Header {
    #[serde(rename = "fileType", deserialize_with = "plan_file")]
    _file_type: (),
    #[serde(rename = "version", deserialize_with = "version::<_, 1>")]
    _version: (),
    #[serde(rename = "mission")]
    _mission: Object<MissionHeader>,
}

#[derive(Deserialize)]
struct MissionHeader {
    #[serde(rename = "version", deserialize_with = "version::<_, 2>")]
    _version: (),
}

/// The document. Keys not listed (`groundStation`, the speeds, ...) rebuild nothing.
#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Document {
    mission: Object<MissionDoc>,
    #[serde(default, deserialize_with = "present")]
    /// Read by [`read_geofence`], which names the place of what is wrong.
    geo_fence: Option<Value>,
    #[serde(default, deserialize_with = "present")]
    rally_points: Option<Value>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct MissionDoc {
    /// Required, though any autopilot's will do: the items are MAVLink's either way.
    #[serde(rename = "firmwareType")]
    _firmware_type: Whole,
    #[serde(default, deserialize_with = "vehicle")]
    vehicle_type: Vehicle,
    planned_home_position: Vec<Num>,
    /// Each read by [`item`], which looks at its `type` first.
    items: Vec<Value>,
}

/// What every item has: its kind, and for a `ComplexItem` which pattern it is.
#[derive(Deserialize)]
struct ItemKind {
    #[serde(rename = "type", deserialize_with = "string")]
    kind: String,
    #[serde(rename = "complexItemType")]
    complex: Option<Value>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct SimpleItem {
    #[serde(deserialize_with = "mav_cmd")]
    command: u16,
    #[serde(deserialize_with = "mav_frame")]
    frame: u8,
    #[serde(deserialize_with = "flag")]
    auto_continue: bool,
    /// The id a DO_JUMP's param1 names this item by; QGC reads a missing one as -1.
    #[serde(
        rename = "doJumpId",
        default = "no_jump_id",
        deserialize_with = "item_number"
    )]
    do_jump_id: i64,
    params: Vec<Num>,
    #[serde(rename = "AltitudeMode", default, deserialize_with = "present")]
    altitude_mode: Option<Whole>,
    /// Read (as a [`Num`]) only where it must agree with `params[6]`, as QGC itself reads it.
    #[serde(rename = "Altitude")]
    altitude: Option<Value>,
}

/// A `T` read from a JSON object, and only from one: serde would also build a struct from an
/// array, taking its fields by position.
struct Object<T>(T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Object<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = T;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
                T::deserialize(MapAccessDeserializer::new(map))
            }
        }
        d.deserialize_map(V(PhantomData)).map(Object)
    }
}

/// A whole number (QGC writes integers; `16.0` is accepted too).
#[derive(Clone, Copy)]
struct Whole(i64);

impl<'de> Deserialize<'de> for Whole {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let whole = |f: &f64| f.fract() == 0.0 && f.abs() < 9e15;
        leaf(d, "a whole number", |v| {
            v.as_i64().or(v.as_f64().filter(whole).map(|f| f as i64))
        })
        .map(Whole)
    }
}

/// A number, or null for NaN (QGC writes NaN as null).
#[derive(Clone, Copy)]
struct Num(f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let nan = |v: &Value| v.is_null().then_some(f64::NAN);
        leaf(d, "a number or null", |v| v.as_f64().or(nan(v))).map(Num)
    }
}

/// A JSON value that `take` turns into a `T`, or an error saying what it is and what was
/// `expected` instead.
fn leaf<'de, D: Deserializer<'de>, T>(
    d: D,
    expected: &str,
    take: impl FnOnce(&Value) -> Option<T>,
) -> Result<T, D::Error> {
    let v = Value::deserialize(d)?;
    take(&v).ok_or_else(|| {
        let is = match &v {
            Value::Null => "null".to_string(),
            Value::Bool(_) => "a boolean".to_string(),
            Value::Number(n) => n.to_string(),
            Value::String(_) => "a string".to_string(),
            Value::Array(_) => "an array".to_string(),
            Value::Object(_) => "an object".to_string(),
        };
        de::Error::custom(format!("is {is}: expected {expected}"))
    })
}

fn string<'de, D: Deserializer<'de>>(d: D) -> Result<String, D::Error> {
    leaf(d, "a string", |v| v.as_str().map(str::to_string))
}

fn flag<'de, D: Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
    leaf(d, "true or false", Value::as_bool)
}

/// An optional key that, when there, must hold a `T`: null is refused like any other wrong value
/// (QGC writes no null there), where serde's `Option` would take it for a missing key.
fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

fn plan_file<'de, D: Deserializer<'de>>(d: D) -> Result<(), D::Error> {
    let file_type = string(d)?;
    if file_type != "Plan" {
        return Err(de::Error::custom(format!(
            "is \"{file_type}\": expected \"Plan\" (a QGroundControl plan file)"
        )));
    }
    Ok(())
}

fn version<'de, D: Deserializer<'de>, const WANT: i64>(d: D) -> Result<(), D::Error> {
    let Whole(got) = Whole::deserialize(d)?;
    if got != WANT {
        return Err(de::Error::custom(format!(
            "is {got}: only version {WANT} is supported (open and save the plan in a current QGroundControl)"
        )));
    }
    Ok(())
}

/// `vehicleType`: MAV_TYPE to the vehicle kinds mavplan plans for.
fn vehicle<'de, D: Deserializer<'de>>(d: D) -> Result<Vehicle, D::Error> {
    match Whole::deserialize(d)? {
        Whole(1) => Ok(Vehicle::Plane),
        // Quadrotor, coaxial, helicopter, hexarotor, octorotor, tricopter, dodecarotor, decarotor.
        Whole(2 | 3 | 4 | 13 | 14 | 15 | 29 | 35) => Ok(Vehicle::Copter),
        Whole(other) => Err(de::Error::custom(format!(
            "MAV_TYPE {other} is not supported: expected a fixed wing (1) or a multirotor (2, 3, 4, 13, 14, 15, 29, 35)"
        ))),
    }
}

fn mav_cmd<'de, D: Deserializer<'de>>(d: D) -> Result<u16, D::Error> {
    let Whole(c) = Whole::deserialize(d)?;
    u16::try_from(c).map_err(|_| de::Error::custom(format!("is {c}: a MAV_CMD is 0 to 65535")))
}

fn mav_frame<'de, D: Deserializer<'de>>(d: D) -> Result<u8, D::Error> {
    match Whole::deserialize(d)? {
        Whole(f) if (0..=i64::from(MAX_FRAME)).contains(&f) => Ok(f as u8),
        Whole(f) => Err(de::Error::custom(format!(
            "is {f}: a MAV_FRAME is 0 to {MAX_FRAME}"
        ))),
    }
}

fn item_number<'de, D: Deserializer<'de>>(d: D) -> Result<i64, D::Error> {
    match Whole::deserialize(d)? {
        Whole(n @ 0..) => Ok(n),
        _ => Err(de::Error::custom("expected a non-negative item number")),
    }
}

/// The `doJumpId` of an item without one, as QGC's `MissionItem::load` reads it.
fn no_jump_id() -> i64 {
    -1
}

/// Deserialize `v` as a `T`; an error names its JSON path, `prefix` being the path of `v`.
fn typed<'a, T: Deserialize<'a>>(v: &'a Value, prefix: &str) -> Result<T, QgcError> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let mut path = prefix.to_string();
        for segment in e.path().iter() {
            if !path.is_empty() && !matches!(segment, Segment::Seq { .. }) {
                path.push('.');
            }
            path.push_str(&segment.to_string());
        }
        err(path, e.into_inner().to_string())
    })
}

/// A latitude or longitude (NaN: null) within ±`limit`, as degrees × 10⁷.
pub(super) fn position(deg: f64, path: String, limit: f64) -> Result<i32, QgcError> {
    if deg.is_nan() {
        return Err(err(
            path,
            "is null: positions are kept as degrees x 1e7 and need a number (0 for a command without a position)",
        ));
    }
    if !deg.is_finite() || deg.abs() > limit {
        return Err(err(
            path,
            format!("is {deg}: expected -{limit} to {limit} degrees"),
        ));
    }
    Ok(deg_to_e7(deg))
}

/// A MAVLink parameter or altitude (NaN: null) within the range of an `f32`. A larger number
/// would silently become an infinity, which no .plan can carry.
pub(super) fn single(x: f64, path: String) -> Result<f32, QgcError> {
    let single = x as f32;
    if single.is_infinite() {
        return Err(err(
            path,
            format!("is {x}: beyond the ±3.4e38 of the 32-bit float that MAVLink carries"),
        ));
    }
    Ok(single)
}

fn home_position(home: &[Num]) -> Result<MissionItem, QgcError> {
    let path = "mission.plannedHomePosition";
    let &[Num(lat), Num(lon), Num(alt)] = home else {
        return Err(err(
            path,
            format!(
                "has {} values: expected [latitude, longitude, AMSL altitude]",
                home.len()
            ),
        ));
    };
    let lat = position(lat, format!("{path}[0]"), 90.0)?;
    let lon = position(lon, format!("{path}[1]"), 180.0)?;
    if alt.is_nan() {
        return Err(err(
            format!("{path}[2]"),
            "is null: expected the home's AMSL altitude in metres",
        ));
    }
    Ok(home_item(lat, lon, single(alt, format!("{path}[2]"))?))
}

/// Each DO_JUMP's param1, a `doJumpId` in a `.plan`, becomes the number of the item that has
/// that id, as QGroundControl's `MissionController::_loadJsonMissionFileV2` rewrites it: the
/// id is param1 truncated to an integer (C++'s `static_cast<int>`), the first item in file order
/// with that `doJumpId` is the target, and item `k` of `items` (after home) is number `k + 1`.
/// A DO_JUMP whose id no item has is refused, naming it (QGC refuses the whole plan: "Could
/// not find doJumpId").
fn resolve_jumps(items: &mut [MissionItem], jump_ids: &[i64]) -> Result<(), QgcError> {
    for (k, jump) in items.iter_mut().enumerate() {
        if jump.command != MAV_CMD_DO_JUMP {
            continue;
        }
        let p1 = jump.params[0];
        let path = format!("mission.items[{k}].params[0]");
        if !p1.is_finite() || p1.abs() >= 2_147_483_648.0 {
            return Err(err(
                path,
                format!(
                    "is {}: a DO_JUMP's param1 is the doJumpId of the item it jumps to",
                    if p1.is_nan() {
                        "null".to_string()
                    } else {
                        p1.to_string()
                    }
                ),
            ));
        }
        let id = p1.trunc() as i64;
        let Some(target) = jump_ids.iter().position(|&j| j == id) else {
            return Err(err(
                path,
                format!("is {p1}, but no item has doJumpId {id}: this DO_JUMP jumps nowhere (QGroundControl refuses the plan too: \"Could not find doJumpId\")"),
            ));
        };
        jump.params[0] = (target + 1) as f32;
    }
    Ok(())
}

/// One `SimpleItem` and its `doJumpId` (-1 when it has none).
fn item(v: &Value, path: &str) -> Result<(MissionItem, i64), QgcError> {
    let Object(kind) = typed::<Object<ItemKind>>(v, path)?;
    match kind.kind.as_str() {
        "SimpleItem" => {}
        "ComplexItem" => {
            let what = kind.complex.as_ref().and_then(Value::as_str);
            return Err(err(
                path,
                format!("is a ComplexItem ({}): mavplan cannot expand survey or landing patterns into items; upload the plan from QGroundControl, then `mavplan download` it to a .waypoints file", what.unwrap_or("complex item")),
            ));
        }
        other => {
            return Err(err(
                format!("{path}.type"),
                format!("is \"{other}\": expected \"SimpleItem\""),
            ))
        }
    }
    let Object(it) = typed::<Object<SimpleItem>>(v, path)?;
    let params_path = format!("{path}.params");
    let &[p1, p2, p3, p4, Num(lat), Num(lon), Num(alt)] = it.params.as_slice() else {
        return Err(err(
            params_path,
            format!(
                "has {} values: expected 7 (p1, p2, p3, p4, latitude, longitude, altitude)",
                it.params.len()
            ),
        ));
    };
    let mut params = [0f32; 4];
    for (k, (slot, Num(p))) in params.iter_mut().zip([p1, p2, p3, p4]).enumerate() {
        *slot = single(p, format!("{params_path}[{k}]"))?;
    }
    let item = MissionItem {
        command: it.command,
        frame: it.frame,
        current: false,
        autocontinue: it.auto_continue,
        params,
        lat_e7: position(lat, format!("{params_path}[4]"), 90.0)?,
        lon_e7: position(lon, format!("{params_path}[5]"), 180.0)?,
        alt_m: single(alt, format!("{params_path}[6]"))?,
    };
    if let Some(Whole(mode)) = it.altitude_mode {
        check_altitude_keys(path, mode, it.altitude.as_ref(), &item)?;
    }
    Ok((item, it.do_jump_id))
}

/// QGC's `AltitudeMode` and, if there, `Altitude` must agree with the frame and params[6].
fn check_altitude_keys(
    path: &str,
    mode: i64,
    altitude: Option<&Value>,
    item: &MissionItem,
) -> Result<(), QgcError> {
    let (frame, alt_m) = (item.frame, item.alt_m);
    let mode_path = format!("{path}.AltitudeMode");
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
                format!("{path}.params[6]"),
                "is null: QGroundControl has not calculated this item's AMSL altitude from terrain yet (AltitudeMode 3); open the plan in QGC with terrain data and save it again",
            ));
        }
        return Ok(());
    }
    let alt_path = format!("{path}.Altitude");
    if let Some(Num(stated)) = altitude.map(|a| typed(a, &alt_path)).transpose()? {
        if !stated.is_nan() && !alt_m.is_nan() && stated as f32 != alt_m {
            return Err(err(
                alt_path,
                format!("is {stated} but params[6] is {alt_m}: the file contradicts itself"),
            ));
        }
    }
    Ok(())
}
