//! A model of what QGroundControl accepts in a `.plan`'s `geoFence` and `rallyPoints`, written
//! from its loaders (docs/formats.md names each rule's source): `PlanMasterController::
//! loadFromFile`, `GeoFenceController::load`, `QGCFencePolygon::loadFromJson`,
//! `QGCMapPolygon::loadFromJson`, `QGCFenceCircle::loadFromJson`, `QGCMapCircle::loadFromJson`,
//! `RallyPointController::load` and `JsonHelper`'s `validateKeys`, `loadGeoCoordinate` and
//! `loadGeoCoordinateArray`. Keys a loader does not list are ignored, as `validateKeys` ignores
//! them.

use serde_json::{Map, Value};

/// What QGC loads: polygons (inclusion, [lat, lon]), circles (inclusion, centre, radius), the
/// breach return point (lat, lon, alt) and the rally points (lat, lon, alt); NaN for null.
#[derive(Debug, Default, PartialEq)]
pub struct QgcFence {
    pub polygons: Vec<(bool, Vec<[f64; 2]>)>,
    pub circles: Vec<(bool, [f64; 2], f64)>,
    pub breach_return: Option<[f64; 3]>,
    pub rally: Vec<[f64; 3]>,
}

/// The JSON types QGC's `KeyValidateInfo` names.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Type {
    Double,
    Bool,
    Array,
    Object,
}

fn type_of(v: &Value) -> Option<Type> {
    match v {
        Value::Number(_) => Some(Type::Double),
        Value::Bool(_) => Some(Type::Bool),
        Value::Array(_) => Some(Type::Array),
        Value::Object(_) => Some(Type::Object),
        _ => None,
    }
}

/// `JsonHelper::validateKeys`: every required key present, every listed key that is present of
/// its type; other keys ignored.
fn validate_keys(obj: &Map<String, Value>, keys: &[(&str, Type, bool)]) -> Result<(), String> {
    for &(key, _, required) in keys {
        if required && !obj.contains_key(key) {
            return Err(format!("The following required keys are missing: {key}"));
        }
    }
    for &(key, ty, _) in keys {
        if let Some(v) = obj.get(key) {
            if type_of(v) != Some(ty) {
                return Err(format!("Incorrect value type - key {key}: expected {ty:?}"));
            }
        }
    }
    Ok(())
}

/// `QJsonValue::toInt()`: the integer a whole double holds, else 0.
fn to_int(v: &Value) -> i64 {
    match v.as_f64() {
        Some(f) if f.fract() == 0.0 => f as i64,
        _ => 0,
    }
}

/// `QJsonValue::toDouble()` through `JsonHelper::possibleNaNJsonValue`: null is NaN.
fn nan_or(v: &Value) -> f64 {
    if v.is_null() {
        f64::NAN
    } else {
        v.as_f64().unwrap_or(0.0)
    }
}

/// `JsonHelper::loadGeoCoordinate`: an array of exactly 2 (3 with the altitude) numbers or nulls.
fn coordinate(v: &Value, altitude_required: bool) -> Result<Vec<f64>, String> {
    let a = v.as_array().ok_or("value for coordinate is not array")?;
    let count = if altitude_required { 3 } else { 2 };
    if a.len() != count {
        return Err(format!("Coordinate array must contain {count} values"));
    }
    if a.iter().any(|x| !(x.is_number() || x.is_null())) {
        return Err("Coordinate array may only contain double values".into());
    }
    Ok(a.iter().map(nan_or).collect())
}

/// `JsonHelper::loadGeoCoordinateArray`.
fn coordinates(v: &Value, altitude_required: bool) -> Result<Vec<Vec<f64>>, String> {
    let a = v
        .as_array()
        .ok_or("value for coordinate array is not array")?;
    a.iter().map(|c| coordinate(c, altitude_required)).collect()
}

/// What QGC would load from the `.plan` document `doc`, or the reason it refuses the plan.
pub fn qgc_load(doc: &Value) -> Result<QgcFence, String> {
    let root = doc.as_object().ok_or("root is not an object")?;
    // PlanMasterController::loadFromFile: the three sections are required objects.
    validate_keys(
        root,
        &[
            ("mission", Type::Object, true),
            ("geoFence", Type::Object, true),
            ("rallyPoints", Type::Object, true),
        ],
    )?;
    let mut out = QgcFence::default();
    geofence(root["geoFence"].as_object().unwrap(), &mut out)?;
    rally(root["rallyPoints"].as_object().unwrap(), &mut out)?;
    Ok(out)
}

/// `GeoFenceController::load`.
fn geofence(json: &Map<String, Value>, out: &mut QgcFence) -> Result<(), String> {
    // No version, or version 1: ignored, loading nothing.
    match json.get("version") {
        None => return Ok(()),
        Some(v) if to_int(v) == 1 => return Ok(()),
        Some(_) => {}
    }
    validate_keys(
        json,
        &[
            ("version", Type::Double, true),
            ("circles", Type::Array, true),
            ("polygons", Type::Array, true),
            ("breachReturn", Type::Array, false),
        ],
    )?;
    if to_int(&json["version"]) != 2 {
        return Err("GeoFence supports version 2".into());
    }
    for p in json["polygons"].as_array().unwrap() {
        let p = p
            .as_object()
            .ok_or("GeoFence polygon not stored as object")?;
        // QGCFencePolygon::loadFromJson(required = true).
        validate_keys(
            p,
            &[
                ("version", Type::Double, true),
                ("inclusion", Type::Bool, true),
            ],
        )?;
        if to_int(&p["version"]) != 1 {
            return Err("GeoFence Polygon only supports version 1".into());
        }
        // QGCMapPolygon::loadFromJson: "polygon" required, any number of [lat, lon].
        let vertices = p
            .get("polygon")
            .ok_or("The following required keys are missing: polygon")?;
        let vertices = coordinates(vertices, false)?
            .into_iter()
            .map(|c| [c[0], c[1]])
            .collect();
        out.polygons
            .push((p["inclusion"].as_bool().unwrap(), vertices));
    }
    for c in json["circles"].as_array().unwrap() {
        let c = c
            .as_object()
            .ok_or("GeoFence circle not stored as object")?;
        // QGCFenceCircle::loadFromJson, then QGCMapCircle::loadFromJson.
        validate_keys(
            c,
            &[
                ("version", Type::Double, true),
                ("inclusion", Type::Bool, true),
            ],
        )?;
        if to_int(&c["version"]) != 1 {
            return Err("GeoFence Circle only supports version 1".into());
        }
        validate_keys(c, &[("circle", Type::Object, true)])?;
        let circle = c["circle"].as_object().unwrap();
        validate_keys(
            circle,
            &[
                ("center", Type::Array, true),
                ("radius", Type::Double, true),
            ],
        )?;
        let center = coordinate(&circle["center"], false)?;
        out.circles.push((
            c["inclusion"].as_bool().unwrap(),
            [center[0], center[1]],
            circle["radius"].as_f64().unwrap(),
        ));
    }
    if let Some(b) = json.get("breachReturn") {
        let b = coordinate(b, true)?;
        out.breach_return = Some([b[0], b[1], b[2]]);
    }
    Ok(())
}

/// `RallyPointController::load`.
fn rally(json: &Map<String, Value>, out: &mut QgcFence) -> Result<(), String> {
    // Version 1: ignored (a missing version is an error here, unlike the fence's).
    if json.get("version").is_some_and(|v| to_int(v) == 1) {
        return Ok(());
    }
    validate_keys(
        json,
        &[
            ("version", Type::Double, true),
            ("points", Type::Array, true),
        ],
    )?;
    if to_int(&json["version"]) != 2 {
        return Err("Rally Points supports version 2".into());
    }
    out.rally = coordinates(&json["points"], true)
        .map_err(|e| format!("Rally: {e}"))?
        .into_iter()
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Ok(())
}
