//! The files of a flown mission: `NAME-flown.csv`, every position report with its height above
//! the terrain and its distance from the planned path, and `NAME-flown.geojson`, the track,
//! the waypoints as reached and the fidelity figures for a GIS.
//!
//! The GeoJSON follows [`super::geojson`]'s conventions (`[longitude, latitude]`, 8 decimals, a
//! `kind` on every feature, the mission's `name` on the collection) with one difference: the
//! track's positions carry the altitude as a third coordinate, so that a GIS can draw it in 3D.
//! That altitude is above mean sea level, as the vehicle reports it, not above the ellipsoid as
//! RFC 7946 would have it; the track's `altitude` property says so.

use std::fmt::Write;

use serde_json::{json, Map, Value};

use super::geojson::{feature, finite, point, position, props, round, GeoJsonError};
use crate::flight::TrackPoint;

/// One row of the CSV: a position report and what the fidelity report says of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownRow {
    /// The report.
    pub point: TrackPoint,
    /// The terrain model under it, metres AMSL; none outside the model.
    pub terrain_m: Option<f64>,
    /// Its height above the terrain model, metres.
    pub height_m: Option<f64>,
    /// Distance along the planned path of its projection onto it, metres.
    pub along_m: f64,
    /// Horizontal distance from the planned path, metres.
    pub cross_track_m: f64,
    /// Whether it lies in the route segment the figures are taken over.
    pub on_route: bool,
}

/// The CSV text: a header line, then one row per report. An unknown value (no MISSION_CURRENT
/// yet, no terrain under the point) is an empty cell.
pub fn csv(rows: &[FlownRow]) -> String {
    let mut out = String::from(
        "t_s,lat,lon,alt_amsl_m,rel_alt_m,seq,armed,terrain_m,height_m,along_m,cross_track_m,on_route\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.3}"));
    let num = |v: f64| {
        if v.is_finite() {
            format!("{v:.3}")
        } else {
            String::new()
        }
    };
    for r in rows {
        let p = &r.point;
        let _ = writeln!(
            out,
            "{:.3},{:.8},{:.8},{:.3},{:.3},{},{},{},{},{},{},{}",
            p.t_s,
            p.lat_deg,
            p.lon_deg,
            p.alt_amsl_m,
            p.rel_alt_m,
            p.seq.map_or(String::new(), |s| s.to_string()),
            u8::from(p.armed),
            opt(r.terrain_m),
            opt(r.height_m),
            num(r.along_m),
            num(r.cross_track_m),
            u8::from(r.on_route),
        );
    }
    out
}

/// Everything the flown GeoJSON shows (filled by the caller from the flight and its report).
#[derive(Debug, Clone, PartialEq)]
pub struct FlownGeoJsonInput {
    /// The mission's name.
    pub name: String,
    /// The position reports, in order; those without a finite position are left out.
    pub track: Vec<TrackPoint>,
    /// The route waypoints reported reached, where the vehicle was then.
    pub reached: Vec<ReachedFeature>,
    /// The fidelity figures, as the JSON summary's `fidelity` object: the track's properties.
    pub figures: Map<String, Value>,
}

/// A route waypoint as reached, a Point feature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachedFeature {
    /// Its mission item number.
    pub seq: u16,
    /// Where the vehicle was when it reported the waypoint reached: latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Altitude above mean sea level, metres.
    pub alt_amsl_m: f64,
    /// Planned time from the route's first waypoint, seconds.
    pub planned_s: f64,
    /// Flown time from the route's beginning, seconds.
    pub flown_s: f64,
    /// Horizontal distance from the planned waypoint, metres.
    pub miss_m: Option<f64>,
}

/// The flown GeoJSON `FeatureCollection` as text (two-space indented): the track (a LineString,
/// or a Point when it has one position), then a Point per waypoint reached.
///
/// Fails for a track without a finite position, a latitude or longitude out of range, and a
/// non-finite number.
pub fn geojson(input: &FlownGeoJsonInput) -> Result<String, GeoJsonError> {
    let line = input
        .track
        .iter()
        .enumerate()
        .filter(|(_, p)| p.lat_deg.is_finite() && p.lon_deg.is_finite() && p.alt_amsl_m.is_finite())
        .map(|(i, p)| {
            let mut at = position(p.lat_deg, p.lon_deg, &format!("track[{i}]"))?;
            if let Value::Array(a) = &mut at {
                a.push(json!(round(p.alt_amsl_m, 3)));
            }
            Ok(at)
        })
        .collect::<Result<Vec<_>, GeoJsonError>>()?;
    let geometry = match line.len() {
        0 => {
            return Err(GeoJsonError {
                what: "track".into(),
                message: format!(
                    "has no finite position among its {} point(s): nothing to draw",
                    input.track.len()
                ),
            })
        }
        1 => json!({ "type": "Point", "coordinates": line[0] }),
        _ => json!({ "type": "LineString", "coordinates": line }),
    };
    let mut properties = props([
        ("kind", json!("track")),
        ("name", json!(input.name)),
        ("altitude", json!("amsl_m")),
    ]);
    properties.extend(input.figures.clone());
    let mut features = vec![feature(geometry, properties)];
    for (i, r) in input.reached.iter().enumerate() {
        let what = format!("reached[{i}]");
        let miss = match r.miss_m {
            Some(m) => finite(round(m, 3), &what, "miss_m")?,
            None => Value::Null,
        };
        features.push(feature(
            point(r.lat_deg, r.lon_deg, &what)?,
            props([
                ("kind", json!("reached")),
                ("seq", json!(r.seq)),
                (
                    "alt_amsl_m",
                    finite(round(r.alt_amsl_m, 3), &what, "alt_amsl_m")?,
                ),
                (
                    "planned_s",
                    finite(round(r.planned_s, 3), &what, "planned_s")?,
                ),
                ("flown_s", finite(round(r.flown_s, 3), &what, "flown_s")?),
                ("miss_m", miss),
            ]),
        ));
    }
    let value = json!({
        "type": "FeatureCollection",
        "name": input.name,
        "features": features,
    });
    let mut text = serde_json::to_string_pretty(&value).map_err(|e| GeoJsonError {
        what: "collection".into(),
        message: format!("cannot serialise: {e}"),
    })?;
    text.push('\n');
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tp(t_s: f64, lat_deg: f64) -> TrackPoint {
        TrackPoint {
            t_s,
            lat_deg,
            lon_deg: 8.5,
            alt_amsl_m: 512.25,
            rel_alt_m: 30.0,
            seq: (t_s > 0.0).then_some(3),
            armed: true,
        }
    }

    #[test]
    fn the_csv_has_a_row_per_report_and_empty_unknowns() {
        let row = |point, terrain_m| FlownRow {
            point,
            terrain_m,
            height_m: terrain_m.map(|t| point.alt_amsl_m - t),
            along_m: 12.5,
            cross_track_m: 0.25,
            on_route: terrain_m.is_some(),
        };
        let text = csv(&[row(tp(0.0, 47.4), None), row(tp(1.5, 47.4001), Some(480.0))]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].split(',').count(), 12);
        assert_eq!(
            lines[1],
            "0.000,47.40000000,8.50000000,512.250,30.000,,1,,,12.500,0.250,0"
        );
        assert_eq!(
            lines[2],
            "1.500,47.40010000,8.50000000,512.250,30.000,3,1,480.000,32.250,12.500,0.250,1"
        );
    }

    #[test]
    fn the_geojson_carries_altitude_and_figures() {
        let mut figures = Map::new();
        figures.insert("risk_ratio".into(), json!(1.01));
        let input = FlownGeoJsonInput {
            name: "m".into(),
            track: vec![tp(0.0, 47.4), tp(1.0, f64::NAN), tp(2.0, 47.41)],
            reached: vec![ReachedFeature {
                seq: 3,
                lat_deg: 47.41,
                lon_deg: 8.5,
                alt_amsl_m: 512.25,
                planned_s: 10.0,
                flown_s: 10.5,
                miss_m: Some(1.25),
            }],
            figures,
        };
        let v: Value = serde_json::from_str(&geojson(&input).unwrap()).unwrap();
        let track = &v["features"][0];
        assert_eq!(track["geometry"]["type"], "LineString");
        assert_eq!(
            track["geometry"]["coordinates"][1],
            json!([8.5, 47.41, 512.25])
        );
        assert_eq!(track["properties"]["risk_ratio"], 1.01);
        assert_eq!(v["features"][1]["properties"]["flown_s"], 10.5);
        let empty = FlownGeoJsonInput {
            track: vec![tp(0.0, f64::NAN)],
            reached: Vec::new(),
            ..input
        };
        assert_eq!(geojson(&empty).unwrap_err().what, "track");
    }
}
