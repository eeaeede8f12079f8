//! GeoJSON (RFC 7946) of a planned mission, for any GIS: the 2D path, the waypoints, the hazard
//! centres, start and goal, and the geofence and rally points ([`fence`]), in one
//! `FeatureCollection`.
//!
//! Positions are `[longitude, latitude]` in WGS-84 degrees (RFC 7946 order), rounded to 8
//! decimals (about 1 mm). Altitudes are properties, not a third coordinate, because RFC 7946's
//! third coordinate is height above the ellipsoid and ours are above mean sea level (and above
//! home). Every feature has a `kind` property (`path`, `waypoint`, `hazard`, `start`, `goal`,
//! `fence`, `fence_return`, `rally`) so
//! that a GIS can style or filter them; the collection carries the mission's `name` as a foreign
//! member, which GDAL/OGR uses as the layer name.

use std::path::Path;

use serde_json::{json, Map, Value};

use super::{write_atomic, FormatError};
use crate::fence::{Geofence, RallyPoint};
use crate::risk::Shape;

mod fence;
pub use fence::CIRCLE_SIDES;

/// Everything the GeoJSON shows, in plain numbers (filled by the caller from the plan).
#[derive(Debug, Clone, PartialEq)]
pub struct GeoJsonInput {
    /// The mission's name.
    pub name: String,
    /// The planned 2D path as (latitude, longitude) in degrees, start to goal (at least 2 points).
    pub path: Vec<(f64, f64)>,
    /// The waypoints the vehicle flies.
    pub waypoints: Vec<WaypointFeature>,
    /// The hazard sources.
    pub hazards: Vec<HazardFeature>,
    /// Start, (latitude, longitude) in degrees.
    pub start: (f64, f64),
    /// Goal, (latitude, longitude) in degrees.
    pub goal: (f64, f64),
    /// The mission's geofence (empty: no fence features).
    pub fence: Geofence,
    /// The mission's rally points (empty: none).
    pub rally: Vec<RallyPoint>,
}

/// One waypoint, as a Point feature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaypointFeature {
    /// Its mission item number (home is 0).
    pub seq: usize,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Altitude above mean sea level, metres.
    pub alt_amsl_m: f64,
    /// Altitude above home, metres.
    pub alt_rel_m: f64,
    /// Planned time of arrival from the start, seconds.
    pub time_s: f64,
}

/// One hazard source, as a Point feature at its centre with its parameters
/// (f = a / (b + c u² + d v²), or a exp(−(c u² + d v²) / 2) for the Gaussian shape).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HazardFeature {
    /// Its number in the mission file's `[[hazard]]` list, from 0.
    pub index: usize,
    /// Centre latitude, degrees.
    pub lat_deg: f64,
    /// Centre longitude, degrees.
    pub lon_deg: f64,
    /// Intensity a.
    pub a: f64,
    /// Offset b.
    pub b: f64,
    /// Inverse squared width c along u.
    pub c: f64,
    /// Inverse squared width d along v.
    pub d: f64,
    /// Rotation of the (u, v) axes, degrees.
    pub rotation_deg: f64,
    /// Radial profile.
    pub shape: Shape,
}

/// GeoJSON input that cannot be written: what is wrong, naming the feature.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what}: {message}")]
pub struct GeoJsonError {
    /// The offending feature or value, e.g. `waypoints[4].alt_amsl_m`.
    pub what: String,
    /// What is wrong.
    pub message: String,
}

/// The GeoJSON `FeatureCollection` of `input`, as text (two-space indented).
///
/// Fails for a path with fewer than 2 points (a LineString needs 2), a latitude outside ±90° or
/// longitude outside ±180°, any non-finite number (JSON has no NaN or infinity), a fence polygon
/// of fewer than 3 vertices and a circle whose radius is not positive.
pub fn to_string(input: &GeoJsonInput) -> Result<String, GeoJsonError> {
    let value = to_json(input)?;
    let mut text = serde_json::to_string_pretty(&value).map_err(|e| GeoJsonError {
        what: "collection".into(),
        message: format!("cannot serialise: {e}"),
    })?;
    text.push('\n');
    Ok(text)
}

/// The GeoJSON `FeatureCollection` of `input` as a JSON value (see [`to_string`]).
pub fn to_json(input: &GeoJsonInput) -> Result<Value, GeoJsonError> {
    if input.path.len() < 2 {
        return Err(GeoJsonError {
            what: "path".into(),
            message: format!(
                "has {} point(s): a LineString needs at least 2",
                input.path.len()
            ),
        });
    }
    let mut features = Vec::with_capacity(3 + input.waypoints.len() + input.hazards.len());

    let line = input
        .path
        .iter()
        .enumerate()
        .map(|(i, &(lat, lon))| position(lat, lon, &format!("path[{i}]")))
        .collect::<Result<Vec<_>, _>>()?;
    features.push(feature(
        json!({ "type": "LineString", "coordinates": line }),
        props([("kind", json!("path")), ("name", json!(input.name))]),
    ));

    for (i, w) in input.waypoints.iter().enumerate() {
        let what = format!("waypoints[{i}]");
        features.push(feature(
            point(w.lat_deg, w.lon_deg, &what)?,
            props([
                ("kind", json!("waypoint")),
                ("seq", json!(w.seq)),
                (
                    "alt_amsl_m",
                    finite(round(w.alt_amsl_m, 3), &what, "alt_amsl_m")?,
                ),
                (
                    "alt_rel_m",
                    finite(round(w.alt_rel_m, 3), &what, "alt_rel_m")?,
                ),
                ("time_s", finite(round(w.time_s, 3), &what, "time_s")?),
            ]),
        ));
    }

    for (i, h) in input.hazards.iter().enumerate() {
        let what = format!("hazards[{i}]");
        let shape = match h.shape {
            Shape::Rational => "rational",
            Shape::Gaussian => "gaussian",
        };
        features.push(feature(
            point(h.lat_deg, h.lon_deg, &what)?,
            props([
                ("kind", json!("hazard")),
                ("index", json!(h.index)),
                ("a", finite(h.a, &what, "a")?),
                ("b", finite(h.b, &what, "b")?),
                ("c", finite(h.c, &what, "c")?),
                ("d", finite(h.d, &what, "d")?),
                (
                    "rotation_deg",
                    finite(h.rotation_deg, &what, "rotation_deg")?,
                ),
                ("shape", json!(shape)),
            ]),
        ));
    }

    for (kind, (lat, lon)) in [("start", input.start), ("goal", input.goal)] {
        features.push(feature(
            point(lat, lon, kind)?,
            props([("kind", json!(kind))]),
        ));
    }
    features.extend(fence::features(&input.fence, &input.rally)?);

    Ok(json!({
        "type": "FeatureCollection",
        "name": input.name,
        "features": features,
    }))
}

/// Write the GeoJSON of `input` to `path`, atomically (see [`write_atomic`]).
pub fn write(path: &Path, input: &GeoJsonInput) -> Result<(), FormatError> {
    let text = to_string(input).map_err(|source| FormatError::GeoJson {
        path: path.to_path_buf(),
        source,
    })?;
    write_atomic(path, text.as_bytes())
}

pub(super) fn feature(geometry: Value, properties: Map<String, Value>) -> Value {
    json!({ "type": "Feature", "geometry": geometry, "properties": properties })
}

pub(super) fn props<const N: usize>(pairs: [(&str, Value); N]) -> Map<String, Value> {
    pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()
}

pub(super) fn point(lat: f64, lon: f64, what: &str) -> Result<Value, GeoJsonError> {
    Ok(json!({ "type": "Point", "coordinates": position(lat, lon, what)? }))
}

/// `[lon, lat]`, checked and rounded to 8 decimals.
pub(super) fn position(lat: f64, lon: f64, what: &str) -> Result<Value, GeoJsonError> {
    let bad = |message: String| GeoJsonError {
        what: what.to_string(),
        message,
    };
    if !(lat.is_finite() && lat.abs() <= 90.0) {
        return Err(bad(format!(
            "latitude {lat} is not within -90 to 90 degrees"
        )));
    }
    if !(lon.is_finite() && lon.abs() <= 180.0) {
        return Err(bad(format!(
            "longitude {lon} is not within -180 to 180 degrees"
        )));
    }
    Ok(json!([round(lon, 8), round(lat, 8)]))
}

pub(super) fn finite(v: f64, what: &str, key: &str) -> Result<Value, GeoJsonError> {
    if v.is_finite() {
        Ok(json!(v))
    } else {
        Err(GeoJsonError {
            what: format!("{what}.{key}"),
            message: format!("is {v}: JSON has no NaN or infinity"),
        })
    }
}

/// `v` rounded to `decimals` places, via the decimal text so that it prints as such.
pub(super) fn round(v: f64, decimals: usize) -> f64 {
    if !v.is_finite() {
        return v;
    }
    format!("{v:.decimals$}").parse().unwrap_or(v)
}
