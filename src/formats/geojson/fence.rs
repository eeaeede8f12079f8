//! The geofence and rally points as GeoJSON features.
//!
//! Each zone is a `Polygon` feature with `kind` = `fence`, `zone` = `inclusion` or `exclusion`,
//! `shape` = `polygon` or `circle` and `index` (its place in the fence's list). A circle is drawn
//! as a polygon of [`CIRCLE_SIDES`] vertices on the sphere (GeoJSON has no circle; a `Point` with
//! a radius property shows as a pin in geojson.io, QGIS or Leaflet, not as the area the vehicle
//! must keep to), with its exact `center` (`[lon, lat]`) and `radius_m` in the properties. Rings
//! are closed and counter-clockwise, as RFC 7946 §3.1.6 asks of exterior rings. The return point
//! is a `Point` with `kind` = `fence_return`; each rally point a `Point` with `kind` = `rally`,
//! `index` and `alt_rel_m` (above home).

use serde_json::{json, Value};

use super::{feature, finite, point, position, props, GeoJsonError};
use crate::fence::{Geofence, LatLonE7, RallyPoint, Zone};

/// Vertices of the polygon that stands for a circle: within 0.12 % of the radius (1 − cos(π/64)).
pub const CIRCLE_SIDES: usize = 64;

/// The mean Earth radius (IUGG), metres: the sphere the circle's ring is drawn on.
const EARTH_RADIUS_M: f64 = 6_371_008.8;

/// The features of `fence` and `rally`: the zones in order, the return point, the rally points.
pub(super) fn features(fence: &Geofence, rally: &[RallyPoint]) -> Result<Vec<Value>, GeoJsonError> {
    let mut out = Vec::new();
    for (index, zone) in fence.zones.iter().enumerate() {
        let what = format!("fence.zones[{index}]");
        let zone_kind = if zone.inclusion() {
            "inclusion"
        } else {
            "exclusion"
        };
        let (ring, shape, extra) = match zone {
            Zone::Polygon { vertices, .. } => {
                if vertices.len() < 3 {
                    return Err(GeoJsonError {
                        what,
                        message: format!(
                            "has {} vertices: a polygon needs at least 3",
                            vertices.len()
                        ),
                    });
                }
                let ring: Vec<(f64, f64)> = vertices
                    .iter()
                    .map(|v| (v.lat_deg(), v.lon_deg()))
                    .collect();
                (ring, "polygon", None)
            }
            Zone::Circle {
                center, radius_m, ..
            } => {
                let r = f64::from(*radius_m);
                if !(r.is_finite() && r > 0.0) {
                    return Err(GeoJsonError {
                        what: format!("{what}.radius_m"),
                        message: format!("is {r}: a circle needs a positive radius"),
                    });
                }
                let c = position(center.lat_deg(), center.lon_deg(), &what)?;
                (circle_ring(*center, r), "circle", Some((c, r)))
            }
        };
        let mut properties = props([
            ("kind", json!("fence")),
            ("zone", json!(zone_kind)),
            ("shape", json!(shape)),
            ("index", json!(index)),
        ]);
        if let Some((c, r)) = extra {
            properties.insert("center".into(), c);
            properties.insert("radius_m".into(), finite(r, &what, "radius_m")?);
        }
        out.push(feature(
            json!({ "type": "Polygon", "coordinates": [closed_ccw(&ring, &what)?] }),
            properties,
        ));
    }
    if let Some(p) = fence.return_point {
        out.push(feature(
            point(p.lat_deg(), p.lon_deg(), "fence.return_point")?,
            props([("kind", json!("fence_return"))]),
        ));
    }
    for (index, r) in rally.iter().enumerate() {
        let what = format!("rally[{index}]");
        out.push(feature(
            point(r.position.lat_deg(), r.position.lon_deg(), &what)?,
            props([
                ("kind", json!("rally")),
                ("index", json!(index)),
                ("alt_rel_m", finite(f64::from(r.alt_m), &what, "alt_rel_m")?),
            ]),
        ));
    }
    Ok(out)
}

/// The circle round `center` of `radius_m` as (lat, lon) points, counter-clockwise from east:
/// the destination points on the sphere at that distance.
fn circle_ring(center: LatLonE7, radius_m: f64) -> Vec<(f64, f64)> {
    let (phi1, lambda1) = (center.lat_deg().to_radians(), center.lon_deg().to_radians());
    let delta = radius_m / EARTH_RADIUS_M;
    (0..CIRCLE_SIDES)
        .map(|k| {
            // Counter-clockwise from east is bearing (clockwise from north) 90° − θ.
            let theta = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_SIDES as f64;
            let bearing = std::f64::consts::FRAC_PI_2 - theta;
            let phi2 = (phi1.sin() * delta.cos() + phi1.cos() * delta.sin() * bearing.cos()).asin();
            let lambda2 = lambda1
                + (bearing.sin() * delta.sin() * phi1.cos())
                    .atan2(delta.cos() - phi1.sin() * phi2.sin());
            (phi2.to_degrees(), lambda2.to_degrees())
        })
        .collect()
}

/// The ring of `points` ((lat, lon)) as GeoJSON positions, counter-clockwise and closed.
fn closed_ccw(points: &[(f64, f64)], what: &str) -> Result<Vec<Value>, GeoJsonError> {
    // Twice the signed area in (lon, lat): positive is counter-clockwise.
    let area: f64 = (0..points.len())
        .map(|i| {
            let (a, b) = (points[i], points[(i + 1) % points.len()]);
            a.1 * b.0 - b.1 * a.0
        })
        .sum();
    let mut ring: Vec<(f64, f64)> = points.to_vec();
    if area < 0.0 {
        ring.reverse();
    }
    ring.push(ring[0]);
    ring.iter()
        .enumerate()
        .map(|(k, &(lat, lon))| position(lat, lon, &format!("{what}[{k}]")))
        .collect()
}
