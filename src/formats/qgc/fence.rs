//! The `.plan`'s `geoFence` and `rallyPoints`: the mission's [`Geofence`] and rally points as
//! QGroundControl saves and loads them (docs/formats.md has QGC's rules and their sources).
//!
//! `geoFence` is `{"version": 2, "circles": [...], "polygons": [...], "breachReturn": [lat,
//! lon, alt]}` (the return point only when there is one); a polygon is `{"inclusion": bool,
//! "polygon": [[lat, lon], ...], "version": 1}`, a circle `{"circle": {"center": [lat, lon],
//! "radius": metres}, "inclusion": bool, "version": 1}`. `rallyPoints` is `{"version": 2,
//! "points": [[lat, lon, alt above home], ...]}`.
//!
//! A `.plan` keeps polygons and circles in two lists, so the zones are written polygons first,
//! then circles (the order QGC uploads them in), and read back in that order. The return point's
//! altitude is written 0 and ignored on reading: ArduPilot keeps only its latitude and
//! longitude.

use serde_json::{json, Map, Value};

use super::read::{position, single};
use super::{degrees, err, f32_value, QgcError};
use crate::fence::{Geofence, LatLonE7, RallyPoint, Zone};

/// QGC's `GeoFenceController` `_jsonCurrentVersion`.
pub const GEOFENCE_VERSION: i64 = 2;
/// QGC's `QGCFencePolygon` and `QGCFenceCircle` `_jsonCurrentVersion`.
pub const ZONE_VERSION: i64 = 1;
/// QGC's `RallyPointController` `_jsonCurrentVersion`.
pub const RALLY_VERSION: i64 = 2;

fn lat_lon(p: LatLonE7) -> Value {
    json!([degrees(p.lat_e7), degrees(p.lon_e7)])
}

/// The `geoFence` object of `fence`: polygons and circles each in the fence's order.
pub(super) fn geofence_json(fence: &Geofence) -> Result<Value, QgcError> {
    let mut polygons = Vec::new();
    let mut circles = Vec::new();
    for zone in &fence.zones {
        match zone {
            Zone::Polygon {
                inclusion,
                vertices,
            } => polygons.push(json!({
                "inclusion": inclusion,
                "polygon": vertices.iter().map(|v| lat_lon(*v)).collect::<Vec<_>>(),
                "version": ZONE_VERSION,
            })),
            Zone::Circle {
                inclusion,
                center,
                radius_m,
            } => {
                let path = format!("geoFence.circles[{}].circle.radius", circles.len());
                circles.push(json!({
                    "circle": { "center": lat_lon(*center), "radius": f32_value(*radius_m, &path)? },
                    "inclusion": inclusion,
                    "version": ZONE_VERSION,
                }));
            }
        }
    }
    let mut obj = Map::new();
    obj.insert("version".into(), json!(GEOFENCE_VERSION));
    obj.insert("circles".into(), Value::Array(circles));
    obj.insert("polygons".into(), Value::Array(polygons));
    if let Some(p) = fence.return_point {
        obj.insert(
            "breachReturn".into(),
            json!([degrees(p.lat_e7), degrees(p.lon_e7), 0]),
        );
    }
    Ok(Value::Object(obj))
}

/// The `rallyPoints` object of `rally`.
pub(super) fn rally_json(rally: &[RallyPoint]) -> Result<Value, QgcError> {
    let points = rally
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let alt = f32_value(r.alt_m, &format!("rallyPoints.points[{i}][2]"))?;
            if alt.is_null() {
                return Err(err(
                    format!("rallyPoints.points[{i}][2]"),
                    "the rally point's altitude is NaN: it needs a height above home",
                ));
            }
            Ok(json!([
                degrees(r.position.lat_e7),
                degrees(r.position.lon_e7),
                alt
            ]))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(json!({ "version": RALLY_VERSION, "points": points }))
}

/// What a JSON value is, for messages.
fn what(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(_) => "a boolean".into(),
        Value::Number(n) => n.to_string(),
        Value::String(_) => "a string".into(),
        Value::Array(a) => format!("an array of {}", a.len()),
        Value::Object(_) => "an object".into(),
    }
}

/// Key `key` of the object at `path`, which must be there.
fn required<'a>(obj: &'a Map<String, Value>, path: &str, key: &str) -> Result<&'a Value, QgcError> {
    obj.get(key).ok_or_else(|| {
        err(
            path,
            format!("has no \"{key}\": QGroundControl requires it"),
        )
    })
}

fn object<'a>(v: &'a Value, path: &str) -> Result<&'a Map<String, Value>, QgcError> {
    v.as_object()
        .ok_or_else(|| err(path, format!("is {}: expected an object", what(v))))
}

fn array<'a>(v: &'a Value, path: &str) -> Result<&'a [Value], QgcError> {
    v.as_array()
        .map(Vec::as_slice)
        .ok_or_else(|| err(path, format!("is {}: expected an array", what(v))))
}

fn boolean(v: &Value, path: &str) -> Result<bool, QgcError> {
    v.as_bool()
        .ok_or_else(|| err(path, format!("is {}: expected true or false", what(v))))
}

/// A number (not null: every number here is needed).
fn number(v: &Value, path: &str) -> Result<f64, QgcError> {
    v.as_f64()
        .ok_or_else(|| err(path, format!("is {}: expected a number", what(v))))
}

/// `version` of the object at `path` must be `want`.
fn version(obj: &Map<String, Value>, path: &str, want: i64, whose: &str) -> Result<(), QgcError> {
    let vpath = format!("{path}.version");
    let v = required(obj, path, "version")?;
    let got = number(v, &vpath)?;
    if got != want as f64 {
        return Err(err(
            vpath,
            format!("is {got}: {whose} supports only version {want} (QGroundControl too)"),
        ));
    }
    Ok(())
}

/// `[lat, lon]` (or `[lat, lon, alt]` with `with_alt`, the altitude returned as it is).
fn coordinate<'a>(
    v: &'a Value,
    path: &str,
    with_alt: bool,
) -> Result<(LatLonE7, &'a Value), QgcError> {
    let a = array(v, path)?;
    let want = if with_alt { 3 } else { 2 };
    if a.len() != want {
        let expected = if with_alt {
            "[latitude, longitude, altitude]"
        } else {
            "[latitude, longitude]"
        };
        return Err(err(
            path,
            format!("has {} values: expected {want}, {expected}", a.len()),
        ));
    }
    let deg = |k: usize| {
        let p = format!("{path}[{k}]");
        if a[k].is_null() {
            return Err(err(p, "is null: a fence or rally position needs a number"));
        }
        number(&a[k], &p)
    };
    let lat = position(deg(0)?, format!("{path}[0]"), 90.0)?;
    let lon = position(deg(1)?, format!("{path}[1]"), 180.0)?;
    Ok((
        LatLonE7 {
            lat_e7: lat,
            lon_e7: lon,
        },
        a.get(2).unwrap_or(&Value::Null),
    ))
}

/// The fence of a `.plan`'s `geoFence` object.
pub(super) fn read_geofence(v: &Value) -> Result<Geofence, QgcError> {
    let path = "geoFence";
    let obj = object(v, path)?;
    version(obj, path, GEOFENCE_VERSION, "mavplan's geoFence reader")?;
    let mut fence = Geofence::default();
    let polygons = array(
        required(obj, path, "polygons")?,
        &format!("{path}.polygons"),
    )?;
    let circles = array(required(obj, path, "circles")?, &format!("{path}.circles"))?;
    for (i, p) in polygons.iter().enumerate() {
        fence
            .zones
            .push(polygon(p, &format!("{path}.polygons[{i}]"))?);
    }
    for (i, c) in circles.iter().enumerate() {
        fence
            .zones
            .push(circle(c, &format!("{path}.circles[{i}]"))?);
    }
    if let Some(b) = obj.get("breachReturn") {
        let bpath = format!("{path}.breachReturn");
        let (at, alt) = coordinate(b, &bpath, true)?;
        // ArduPilot keeps no altitude for the return point; QGC writes its own default there.
        if !(alt.is_null() || alt.is_number()) {
            return Err(err(
                format!("{bpath}[2]"),
                format!("is {}: expected a number or null", what(alt)),
            ));
        }
        fence.return_point = Some(at);
    }
    Ok(fence)
}

fn polygon(v: &Value, path: &str) -> Result<Zone, QgcError> {
    let obj = object(v, path)?;
    version(obj, path, ZONE_VERSION, "a geofence polygon")?;
    let inclusion = boolean(
        required(obj, path, "inclusion")?,
        &format!("{path}.inclusion"),
    )?;
    let vpath = format!("{path}.polygon");
    let list = array(required(obj, path, "polygon")?, &vpath)?;
    let vertices = list
        .iter()
        .enumerate()
        .map(|(k, c)| coordinate(c, &format!("{vpath}[{k}]"), false).map(|(at, _)| at))
        .collect::<Result<Vec<_>, _>>()?;
    if vertices.len() < 3 {
        return Err(err(
            vpath,
            format!(
                "has {} vertices: a polygon needs at least 3 (QGroundControl loads it, but it encloses nothing and ArduPilot would not take it)",
                vertices.len()
            ),
        ));
    }
    Ok(Zone::Polygon {
        inclusion,
        vertices,
    })
}

fn circle(v: &Value, path: &str) -> Result<Zone, QgcError> {
    let obj = object(v, path)?;
    version(obj, path, ZONE_VERSION, "a geofence circle")?;
    let inclusion = boolean(
        required(obj, path, "inclusion")?,
        &format!("{path}.inclusion"),
    )?;
    let cpath = format!("{path}.circle");
    let c = object(required(obj, path, "circle")?, &cpath)?;
    let (center, _) = coordinate(
        required(c, &cpath, "center")?,
        &format!("{cpath}.center"),
        false,
    )?;
    let rpath = format!("{cpath}.radius");
    let r = number(required(c, &cpath, "radius")?, &rpath)?;
    let radius_m = single(r, rpath.clone())?;
    if radius_m <= 0.0 {
        return Err(err(
            rpath,
            format!("is {r}: a circle's radius must be a positive number of metres"),
        ));
    }
    Ok(Zone::Circle {
        inclusion,
        center,
        radius_m,
    })
}

/// The rally points of a `.plan`'s `rallyPoints` object.
pub(super) fn read_rally(v: &Value) -> Result<Vec<RallyPoint>, QgcError> {
    let path = "rallyPoints";
    let obj = object(v, path)?;
    version(obj, path, RALLY_VERSION, "mavplan's rallyPoints reader")?;
    let ppath = format!("{path}.points");
    let points = array(required(obj, path, "points")?, &ppath)?;
    points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let path = format!("{ppath}[{i}]");
            let (position, alt) = coordinate(p, &path, true)?;
            let apath = format!("{path}[2]");
            if alt.is_null() {
                return Err(err(
                    apath,
                    "is null: a rally point needs its altitude above home",
                ));
            }
            let alt_m = single(number(alt, &apath)?, apath)?;
            Ok(RallyPoint { position, alt_m })
        })
        .collect()
}
