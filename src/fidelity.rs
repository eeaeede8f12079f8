//! How faithfully a vehicle flew its plan: the risk it flew against the planned ∫ f dℓ, how far
//! it strayed from the planned path, how low it came over the terrain, when it reached each
//! waypoint against the plan, and how the flight ended (docs/math.md, "The fidelity report").
//!
//! Pure functions from a recorded [`Flight`] and the plan's [`Reference`] to a [`Fidelity`].
//! The route segment of the track runs from the moment the route's first waypoint is reported
//! reached to the moment its last one is (or to the end of the track): the climb from home and
//! the transit home are not the planned path and would only blur its figures.

use serde::Serialize;

use crate::flight::{Ending, Flight};
use crate::geo::MapFrame;
use crate::risk::Field;
use crate::terrain::Terrain;

#[cfg(test)]
mod tests;

/// What a flight is judged against: the plan's path, route, timing and limits, and the models
/// (map frame, hazard field, terrain) it was planned over.
pub struct Reference<'a> {
    /// The map frame, to turn latitude and longitude into map units and metres.
    pub frame: MapFrame,
    /// The hazard field f.
    pub field: &'a Field,
    /// The terrain model: heights AMSL in metres under map metres.
    pub terrain: &'a dyn Terrain,
    /// The planned 2D path, start to goal, map units (at least 2 points).
    pub path: Vec<[f64; 2]>,
    /// ∫ f dℓ along the planned path, map units (the summary's `path.risk_integral`).
    pub risk_planned: f64,
    /// The route's waypoints in order, the start first and the goal last.
    pub route: Vec<RouteWaypoint>,
    /// T*, the planned flight time, seconds.
    pub flight_time_s: f64,
    /// The clearance the plan keeps above the terrain, metres.
    pub clearance_m: f64,
    /// How far a leg may stray from the smooth path, metres.
    pub tolerance_m: f64,
    /// Home, where the vehicle takes off and lands, map units.
    pub home: [f64; 2],
}

/// One waypoint of the planned route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteWaypoint {
    /// Its mission item number.
    pub seq: u16,
    /// Its planned time of arrival from the start along the smooth path, seconds.
    pub t_s: f64,
    /// Its horizontal position, map units.
    pub map: [f64; 2],
}

/// Why a flight cannot be assessed at all.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FidelityError {
    /// The track has no usable position report.
    #[error("the flight has no position report (of {points} track points none has a finite latitude, longitude and altitude): nothing to compare with the plan")]
    NoPosition {
        /// How many track points there were.
        points: usize,
    },
    /// The reference lacks what a comparison needs (a path, a route).
    #[error("the plan to compare with has {what}")]
    Reference {
        /// What is missing.
        what: String,
    },
}

/// The fidelity report of one flight: the JSON summary's `fidelity` object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fidelity {
    /// Whether the route's last waypoint was reported reached.
    pub route_complete: bool,
    /// Whether the route's first waypoint was reported reached; when not, the route segment
    /// begins where the vehicle first flew towards a later route waypoint.
    pub route_start_reached: bool,
    /// The vehicle time the route segment begins and ends, seconds (null: the route never began).
    pub route_begin_t_s: Option<f64>,
    /// See `route_begin_t_s`.
    pub route_end_t_s: Option<f64>,
    /// How many route waypoints were reported reached.
    pub waypoints_reached: usize,
    /// How many waypoints the route has.
    pub waypoints_planned: usize,
    /// ∫ f dℓ along the flown horizontal track over the route segment, map units.
    pub risk_flown: Option<f64>,
    /// ∫ f dℓ along the planned path, map units.
    pub risk_planned: f64,
    /// `risk_flown / risk_planned`.
    pub risk_ratio: Option<f64>,
    /// Largest horizontal distance of a route-segment track point from the planned path, metres.
    pub cross_track_max_m: Option<f64>,
    /// Its 95th percentile (nearest rank), metres.
    pub cross_track_p95_m: Option<f64>,
    /// Least height above the terrain model over the route segment, metres.
    pub min_height_route_m: Option<f64>,
    /// Least height above the terrain model while airborne (armed, more than 1 m above home),
    /// the climb from home and the transit home included, metres.
    pub min_height_flight_m: Option<f64>,
    /// Least height above the terrain model while airborne off the route (the way to its
    /// start and back home, RTL included) more than [`HOME_RADIUS_M`] from home (the climb
    /// after takeoff and the descent to land are left out), metres; `None` when never there.
    pub min_height_off_route_m: Option<f64>,
    /// The height the plan's legs keep at least: clearance − tolerance, metres.
    pub height_floor_m: f64,
    /// Samples of the heights that fell outside the terrain model (not counted in the minima).
    pub terrain_missing: usize,
    /// The route segment's duration, seconds.
    pub route_time_s: Option<f64>,
    /// The planned time from the first route waypoint to the last, seconds.
    pub planned_route_time_s: f64,
    /// T*, the planned flight time, seconds.
    pub flight_time_s: f64,
    /// Each route waypoint's arrival, planned and flown.
    pub arrivals: Vec<Arrival>,
    /// Why the recording ended.
    pub ending: Ending,
    /// The flight-mode changes, in order.
    pub modes: Vec<ModeChange>,
    /// How many track points the flight has; how many lie in the route segment.
    pub track_points: usize,
    /// See `track_points`.
    pub route_points: usize,
    /// Per track point, in the track's order (for the CSV and the pictures; not in the JSON).
    #[serde(skip)]
    pub points: Vec<PointFit>,
}

/// One route waypoint's arrival.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Arrival {
    /// Its mission item number.
    pub seq: u16,
    /// Planned time from the route's first waypoint, seconds.
    pub planned_s: f64,
    /// Flown time from the route segment's beginning, seconds; null when never reached.
    pub flown_s: Option<f64>,
    /// Horizontal distance from the waypoint of the position reported when it was reached,
    /// metres.
    pub miss_m: Option<f64>,
    /// The track point reported when it was reached.
    #[serde(skip)]
    pub track_index: Option<usize>,
}

/// A flight-mode change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeChange {
    /// The vehicle time, seconds (null before the first position report).
    pub t_s: Option<f64>,
    /// ArduPilot's name of the mode.
    pub name: String,
}

/// What the report knows of one track point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointFit {
    /// Its horizontal position, map units (NaN for a point without a position).
    pub map: [f64; 2],
    /// The terrain model under it, metres AMSL (none outside the model).
    pub terrain_m: Option<f64>,
    /// Its altitude AMSL minus `terrain_m`, metres.
    pub height_m: Option<f64>,
    /// Distance along the planned path of its projection onto it, metres.
    pub along_m: f64,
    /// Horizontal distance from the planned path, metres.
    pub cross_track_m: f64,
    /// Whether it lies in the route segment.
    pub on_route: bool,
}

/// Heights are sampled at most this far apart between track points, metres.
const HEIGHT_STEP_M: f64 = 5.0;
/// The risk integrand is sampled at most this far apart, metres.
const RISK_STEP_M: f64 = 1.0;
/// Within this horizontal distance of home the vehicle climbs after takeoff and descends to
/// land: heights there are not judged as a transit's, metres.
pub const HOME_RADIUS_M: f64 = 10.0;

/// A vehicle is airborne when armed and more than this above home, metres.
const AIRBORNE_M: f64 = 1.0;

/// The fidelity report of `flight` against the plan `r`.
///
/// Fails only when nothing can be said: a track without a position, or a reference without a
/// path of 2 points or a route waypoint.
pub fn assess(flight: &Flight, r: &Reference) -> Result<Fidelity, FidelityError> {
    if r.path.len() < 2 {
        return Err(FidelityError::Reference {
            what: format!("a path of {} point(s): it needs 2", r.path.len()),
        });
    }
    let (Some(first), Some(last)) = (r.route.first(), r.route.last()) else {
        return Err(FidelityError::Reference {
            what: "no route waypoint".into(),
        });
    };
    let track = &flight.track;
    let usable = |p: &crate::flight::TrackPoint| {
        p.lat_deg.is_finite() && p.lon_deg.is_finite() && p.alt_amsl_m.is_finite()
    };
    if !track.iter().any(usable) {
        return Err(FidelityError::NoPosition {
            points: track.len(),
        });
    }
    let unit = r.frame.unit_m;
    let line = Polyline::new(&r.path);
    let mut terrain_missing = 0;
    let mut points: Vec<PointFit> = track
        .iter()
        .map(|p| {
            if !usable(p) {
                return PointFit {
                    map: [f64::NAN; 2],
                    terrain_m: None,
                    height_m: None,
                    along_m: f64::NAN,
                    cross_track_m: f64::NAN,
                    on_route: false,
                };
            }
            let map = r.frame.from_latlon(p.lat_deg, p.lon_deg);
            let [e, n] = r.frame.to_metres(map);
            let terrain_m = r.terrain.height_m(e, n).ok();
            let (along, cross) = line.project(map);
            PointFit {
                map,
                terrain_m,
                height_m: terrain_m.map(|t| p.alt_amsl_m - t),
                along_m: along * unit,
                cross_track_m: cross * unit,
                on_route: false,
            }
        })
        .collect();

    // The route segment: [begin, end] as track indices.
    let index_at = |t: f64| track.iter().position(|p| p.t_s >= t);
    let reached_start = flight.reached_at(first.seq);
    let begin = match reached_start {
        Some(t) => index_at(t),
        // Not reported: from the first report of flying towards a later route waypoint.
        None => track
            .iter()
            .position(|p| p.seq.is_some_and(|s| s > first.seq && s <= last.seq)),
    };
    let reached_end = flight.reached_at(last.seq);
    let route_complete = reached_end.is_some();
    let segment = begin.map(|b| {
        let end = match reached_end {
            Some(t) => track
                .iter()
                .rposition(|p| p.t_s <= t)
                .unwrap_or(track.len() - 1),
            _ => track.len() - 1,
        };
        (b, end.max(b))
    });
    let t_begin = segment.map(|(b, _)| track[b].t_s);

    let mut risk_flown = None;
    let mut cross_track = (None, None);
    let mut min_height_route_m = None;
    if let Some((b, e)) = segment {
        let idx: Vec<usize> = (b..=e).filter(|&i| usable(&track[i])).collect();
        for &i in &idx {
            points[i].on_route = true;
        }
        let map: Vec<[f64; 2]> = idx.iter().map(|&i| points[i].map).collect();
        risk_flown = Some(risk_along(r.field, &map, RISK_STEP_M / unit));
        let mut cross: Vec<f64> = idx.iter().map(|&i| points[i].cross_track_m).collect();
        cross.sort_by(f64::total_cmp);
        cross_track = (cross.last().copied(), percentile(&cross, 0.95));
        let pairs = idx.windows(2).map(|w| (w[0], Some(w[1])));
        let singles = (idx.len() == 1).then(|| (idx[0], None));
        min_height_route_m = least_height(r, track, &points, pairs.chain(singles), &mut 0);
    }

    // The whole airborne flight: every airborne point, and between two consecutive ones.
    let airborne = |i: usize| {
        let p = &track[i];
        usable(p) && p.armed && p.rel_alt_m > AIRBORNE_M
    };
    let spans = (0..track.len())
        .filter(|&i| airborne(i))
        .map(|i| (i, (i + 1 < track.len() && airborne(i + 1)).then_some(i + 1)));
    let min_height_flight_m = least_height(r, track, &points, spans, &mut terrain_missing);
    // Off the route: the transits to it and home, away from home itself.
    let home_m = r.frame.to_metres(r.home);
    let away = |i: usize| {
        let m = r.frame.to_metres(points[i].map);
        airborne(i)
            && !points[i].on_route
            && (m[0] - home_m[0]).hypot(m[1] - home_m[1]) > HOME_RADIUS_M
    };
    let spans = (0..track.len())
        .filter(|&i| away(i))
        .map(|i| (i, (i + 1 < track.len() && away(i + 1)).then_some(i + 1)));
    let min_height_off_route_m = least_height(r, track, &points, spans, &mut 0);

    let arrivals = r
        .route
        .iter()
        .map(|w| {
            let at = flight.reached_at(w.seq);
            let track_index = at.and_then(index_at).filter(|&i| usable(&track[i]));
            Arrival {
                seq: w.seq,
                planned_s: w.t_s - first.t_s,
                flown_s: at.zip(t_begin).map(|(t, t0)| t - t0),
                miss_m: track_index.map(|i| {
                    let p = points[i].map;
                    (p[0] - w.map[0]).hypot(p[1] - w.map[1]) * unit
                }),
                track_index,
            }
        })
        .collect::<Vec<_>>();
    let risk_ratio = risk_flown.map(|f| f / r.risk_planned);
    Ok(Fidelity {
        route_complete,
        route_start_reached: reached_start.is_some(),
        route_begin_t_s: t_begin,
        route_end_t_s: segment.map(|(_, e)| track[e].t_s),
        waypoints_reached: arrivals.iter().filter(|a| a.flown_s.is_some()).count(),
        waypoints_planned: r.route.len(),
        risk_flown,
        risk_planned: r.risk_planned,
        risk_ratio,
        cross_track_max_m: cross_track.0,
        cross_track_p95_m: cross_track.1,
        min_height_route_m,
        min_height_flight_m,
        min_height_off_route_m,
        height_floor_m: r.clearance_m - r.tolerance_m,
        terrain_missing,
        route_time_s: segment.map(|(b, e)| track[e].t_s - track[b].t_s),
        planned_route_time_s: last.t_s - first.t_s,
        flight_time_s: r.flight_time_s,
        arrivals,
        ending: flight.ending,
        modes: flight
            .modes()
            .map(|(t_s, name)| ModeChange {
                t_s,
                name: name.to_string(),
            })
            .collect(),
        track_points: track.len(),
        route_points: points.iter().filter(|p| p.on_route).count(),
        points,
    })
}

/// ∫ f dℓ along the polyline `pts` (map units), by composite Simpson on every segment with
/// sub-intervals at most `step` long (an even number of them).
pub fn risk_along(field: &Field, pts: &[[f64; 2]], step: f64) -> f64 {
    let mut total = 0.0;
    for w in pts.windows(2) {
        let (p, q) = (w[0], w[1]);
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        if len == 0.0 {
            continue;
        }
        let n = (((len / step).ceil() as usize).max(2)).next_multiple_of(2);
        let at = |k: usize| {
            let t = k as f64 / n as f64;
            field.value([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])])
        };
        let mut s = at(0) + at(n);
        for k in 1..n {
            s += if k % 2 == 1 { 4.0 } else { 2.0 } * at(k);
        }
        total += s * len / (3.0 * n as f64);
    }
    total
}

/// The nearest-rank `q` quantile of ascending `sorted` values.
fn percentile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    Some(sorted[rank - 1])
}

/// The least height above the terrain over `spans`: (i, Some(j)) samples the straight line
/// from track point i to j (position and altitude linear in between) at most
/// [`HEIGHT_STEP_M`] apart; (i, None) is point i alone. Samples off the terrain model are
/// counted in `missing`.
fn least_height(
    r: &Reference,
    track: &[crate::flight::TrackPoint],
    points: &[PointFit],
    spans: impl Iterator<Item = (usize, Option<usize>)>,
    missing: &mut usize,
) -> Option<f64> {
    let mut least = f64::INFINITY;
    let mut take = |h: Option<f64>| match h {
        Some(h) => least = least.min(h),
        None => *missing += 1,
    };
    for (i, j) in spans {
        take(points[i].height_m);
        let Some(j) = j else { continue };
        let (a, b) = (
            r.frame.to_metres(points[i].map),
            r.frame.to_metres(points[j].map),
        );
        let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / HEIGHT_STEP_M).ceil() as usize;
        let (za, zb) = (track[i].alt_amsl_m, track[j].alt_amsl_m);
        for k in 1..n {
            let t = k as f64 / n as f64;
            let (east, north) = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
            take(
                r.terrain
                    .height_m(east, north)
                    .ok()
                    .map(|g| za + t * (zb - za) - g),
            );
        }
        take(points[j].height_m);
    }
    least.is_finite().then_some(least)
}

/// A polyline with its cumulative length, for projecting points onto it.
struct Polyline<'a> {
    pts: &'a [[f64; 2]],
    cum: Vec<f64>,
}

impl<'a> Polyline<'a> {
    fn new(pts: &'a [[f64; 2]]) -> Self {
        let mut cum = Vec::with_capacity(pts.len());
        let mut s = 0.0;
        cum.push(0.0);
        for w in pts.windows(2) {
            s += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            cum.push(s);
        }
        Polyline { pts, cum }
    }

    /// (distance along the polyline of the nearest point on it, distance to it), both in the
    /// polyline's units; the first nearest segment wins a tie.
    fn project(&self, p: [f64; 2]) -> (f64, f64) {
        let mut best = (0.0, f64::INFINITY);
        for (k, w) in self.pts.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            // A cheap bound first: the segment's box is farther than the best so far.
            let dx = (a[0].min(b[0]) - p[0]).max(p[0] - a[0].max(b[0])).max(0.0);
            let dy = (a[1].min(b[1]) - p[1]).max(p[1] - a[1].max(b[1])).max(0.0);
            if dx.hypot(dy) >= best.1 {
                continue;
            }
            let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
            let len2 = ux * ux + uy * uy;
            let t = if len2 > 0.0 {
                (((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (a[0] + t * ux - p[0]).hypot(a[1] + t * uy - p[1]);
            if d < best.1 {
                best = (self.cum[k] + t * (self.cum[k + 1] - self.cum[k]), d);
            }
        }
        best
    }
}
