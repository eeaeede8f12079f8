//! A flown mission against its plan: the reference the fidelity report judges a flight by, and
//! the flown files (the track as CSV and GeoJSON, the map and profile redrawn with it).

use std::path::{Path, PathBuf};

use super::{map_input, profile_input, PipelineError, Planned};
use crate::fidelity::{Fidelity, Reference, RouteWaypoint};
use crate::flight::Flight;
use crate::formats::{flown, svg, FormatError};

/// What a flight of `planned` is judged against: its map frame, field and terrain, the chosen
/// 2D path and its ∫ f dℓ, the route's waypoints with their mission item numbers and planned
/// times, T*, clearance and tolerance.
pub fn reference(planned: &Planned) -> Reference<'_> {
    let seqs = planned.waypoint_seqs();
    Reference {
        frame: planned.spec.frame,
        field: &planned.spec.plan.field,
        terrain: planned.terrain.as_ref(),
        path: planned.plan.best.points(),
        risk_planned: planned.plan.best.risk_integral(),
        route: planned
            .waypoints
            .iter()
            .zip(&seqs)
            .map(|(w, &seq)| RouteWaypoint {
                // A mission's item count is a u16 on the wire.
                seq: u16::try_from(seq).unwrap_or(u16::MAX),
                t_s: w.t_s,
                map: w.map,
            })
            .collect(),
        flight_time_s: planned.plan.timing.flight_time_s,
        clearance_m: planned.spec.altitude.clearance_m,
        tolerance_m: planned.spec.legs.tolerance_m,
        home: planned
            .spec
            .frame
            .from_latlon(planned.home.lat_deg, planned.home.lon_deg),
    }
}

/// The files of a flown mission, rendered: `NAME-flown.csv`, `NAME-flown.geojson`, and
/// `NAME-flown-map.svg` and `NAME-flown-profile.svg`, the plan's pictures redrawn with the
/// track over the plan (beside [`render`](super::render)'s, which stay as planned). Nothing
/// is written.
pub fn render_flown(
    planned: &Planned,
    flight: &Flight,
    fidelity: &Fidelity,
    out: &Path,
) -> Result<Vec<(PathBuf, Vec<u8>)>, PipelineError> {
    let name = &planned.spec.name;
    let at = |ext: &str| out.join(format!("{name}{ext}"));
    let fits = &fidelity.points;
    let rows: Vec<flown::FlownRow> = flight
        .track
        .iter()
        .zip(fits)
        .map(|(&point, f)| flown::FlownRow {
            point,
            terrain_m: f.terrain_m,
            height_m: f.height_m,
            along_m: f.along_m,
            cross_track_m: f.cross_track_m,
            on_route: f.on_route,
        })
        .collect();

    let figures = match serde_json::to_value(fidelity) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => serde_json::Map::new(),
    };
    let reached = fidelity
        .arrivals
        .iter()
        .filter_map(|a| {
            let p = flight.track.get(a.track_index?)?;
            Some(flown::ReachedFeature {
                seq: a.seq,
                lat_deg: p.lat_deg,
                lon_deg: p.lon_deg,
                alt_amsl_m: p.alt_amsl_m,
                planned_s: a.planned_s,
                flown_s: a.flown_s?,
                miss_m: a.miss_m,
            })
        })
        .collect();
    let geo_path = at("-flown.geojson");
    let geojson = flown::geojson(&flown::FlownGeoJsonInput {
        name: name.clone(),
        track: flight.track.clone(),
        reached,
        figures,
    })
    .map_err(|source| FormatError::GeoJson {
        path: geo_path.clone(),
        source,
    })?;

    let svg_error = |path: PathBuf| move |source| FormatError::Svg { path, source };
    let mut map = map_input(planned);
    let drawn: Vec<_> = fits
        .iter()
        .filter(|f| f.map[0].is_finite() && f.map[1].is_finite())
        .collect();
    let first = drawn.iter().position(|f| f.on_route);
    let last = drawn.iter().rposition(|f| f.on_route);
    map.flown = Some(svg::FlownMap {
        track: drawn.iter().map(|f| f.map).collect(),
        route: match (first, last) {
            (Some(a), Some(b)) => a..b + 1,
            _ => 0..0,
        },
        risk: fidelity.risk_flown,
    });
    let map_path = at("-flown-map.svg");
    let map_svg = svg::map_svg(&map).map_err(svg_error(map_path.clone()))?;
    let mut profile = profile_input(planned);
    let route = flight.track.iter().zip(fits).filter(|(_, f)| f.on_route);
    profile.flown = Some(svg::FlownProfile {
        points: route.map(|(p, f)| (f.along_m, p.alt_amsl_m)).collect(),
        least_height_m: fidelity.min_height_route_m,
    });
    let profile_path = at("-flown-profile.svg");
    let profile_svg = svg::profile_svg(&profile).map_err(svg_error(profile_path.clone()))?;

    Ok(vec![
        (at("-flown.csv"), flown::csv(&rows).into_bytes()),
        (geo_path, geojson.into_bytes()),
        (map_path, map_svg.into_bytes()),
        (profile_path, profile_svg.into_bytes()),
    ])
}

/// The files of a flight recorded without its plan: `NAME-flown.csv` (no terrain, no distances
/// from a path) and `NAME-flown.geojson` (the track, no figures). Nothing is written.
pub fn render_unplanned(
    name: &str,
    flight: &Flight,
    out: &Path,
) -> Result<Vec<(PathBuf, Vec<u8>)>, PipelineError> {
    let at = |ext: &str| out.join(format!("{name}{ext}"));
    let rows: Vec<flown::FlownRow> = flight
        .track
        .iter()
        .map(|&point| flown::FlownRow {
            point,
            terrain_m: None,
            height_m: None,
            along_m: f64::NAN,
            cross_track_m: f64::NAN,
            on_route: false,
        })
        .collect();
    let mut files = vec![(at("-flown.csv"), flown::csv(&rows).into_bytes())];
    // A track without a single position has no GeoJSON: the CSV (its header) says so.
    if flight
        .track
        .iter()
        .any(|p| p.lat_deg.is_finite() && p.lon_deg.is_finite())
    {
        let geo_path = at("-flown.geojson");
        let geojson = flown::geojson(&flown::FlownGeoJsonInput {
            name: name.to_string(),
            track: flight.track.clone(),
            reached: Vec::new(),
            figures: serde_json::Map::new(),
        })
        .map_err(|source| FormatError::GeoJson {
            path: geo_path.clone(),
            source,
        })?;
        files.push((geo_path, geojson.into_bytes()));
    }
    Ok(files)
}
