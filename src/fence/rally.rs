//! Rally points: the user's, and low-risk points near the route picked by the planner, each
//! checked against the terrain (at least the clearance above it) and the fence (out of every
//! exclusion zone and inside every inclusion zone by at least the tolerance).

use super::check::{metres, nearest_zone, zones_m, Shape};
use super::geometry::{project, P};
use super::{FenceError, Geofence, LatLonE7, RallyPoint};
use crate::geo::MapFrame;
use crate::risk::Field;
use crate::terrain::Terrain;

/// Where rally points stand: the field and terrain, the map, home's altitude (AMSL, metres),
/// the least height above the terrain (`altitude.clearance_m`) and the legs' tolerance.
pub struct Ground<'a> {
    /// The hazard field.
    pub field: &'a Field,
    /// The height model.
    pub terrain: &'a dyn Terrain,
    /// The map.
    pub frame: &'a MapFrame,
    /// Home's altitude AMSL, metres: rally altitudes are above it.
    pub home_alt_m: f64,
    /// The least height above the terrain, metres.
    pub clearance_m: f64,
    /// How far the vehicle may stray, metres.
    pub tolerance_m: f64,
}

/// What a rally point has below and around it.
#[derive(Debug, Clone, PartialEq)]
pub struct RallyCheck {
    /// Height above the terrain under it, metres.
    pub clearance_m: f64,
    /// Least distance to a zone's boundary on the side the zone asks, metres (∞: no zones).
    pub fence_m: f64,
    /// The hazard rate f there.
    pub f: f64,
}

/// Where a rally point stands against the fence: its least clearance, on the side each zone
/// asks (negative: on the wrong side).
fn fence_clearance(p: P, zones: &[(bool, Shape)]) -> f64 {
    nearest_zone(p, zones).map_or(f64::INFINITY, |(_, d)| d)
}

/// The rally points' terrain and fence figures; fails, naming the point (`rally[i]`), on one
/// lower than `clearance_m − tolerance_m` above the terrain, or nearer a zone's edge than
/// `tolerance_m` (or on its wrong side).
pub fn check(
    rally: &[RallyPoint],
    fence: &Geofence,
    labels: &[String],
    ground: &Ground,
) -> Result<Vec<RallyCheck>, FenceError> {
    let Ground {
        field,
        terrain,
        frame,
        home_alt_m,
        clearance_m,
        tolerance_m,
    } = *ground;
    let zones = zones_m(fence, frame);
    rally
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let key = format!("rally[{i}]");
            let p = metres(frame, r.position);
            let ground = terrain
                .height_m(p[0], p[1])
                .map_err(|e| FenceError::new(&key, e.to_string()))?;
            let above = home_alt_m + f64::from(r.alt_m) - ground;
            if above < clearance_m - tolerance_m {
                return Err(FenceError::new(
                    &key,
                    format!(
                        "the rally point at {:.7}, {:.7} is {above:.1} m above the terrain \
                         ({ground:.1} m), less than the clearance of {clearance_m} m; raise its \
                         alt_m",
                        r.position.lat_deg(),
                        r.position.lon_deg()
                    ),
                ));
            }
            let (zone, fence_m) = nearest_zone(p, &zones).unwrap_or((0, f64::INFINITY));
            if fence_m < tolerance_m {
                return Err(FenceError::new(
                    &key,
                    format!(
                        "the rally point at {:.7}, {:.7} is {} the edge of {} ({fence_m:.1} m, \
                         the tolerance is {tolerance_m} m): the vehicle would breach the fence \
                         returning there",
                        r.position.lat_deg(),
                        r.position.lon_deg(),
                        if fence_m < 0.0 {
                            "on the wrong side of"
                        } else {
                            "too near"
                        },
                        super::check::zone_name(fence, zone, labels),
                    ),
                ));
            }
            let u = frame.unit_m;
            Ok(RallyCheck {
                clearance_m: above,
                fence_m,
                f: field.exact_value([p[0] / u, p[1] / u]),
            })
        })
        .collect()
}

/// `count` rally points near the route (metres), one in each of `count` equal stretches of it:
/// the point of least f among candidates within `reach_m` of that stretch, at least
/// `2 × tolerance_m` inside the fence, at `clearance_m` above the terrain under it (whole
/// metres above home, rounded up, as ArduPilot stores them). A stretch with no such candidate
/// gets none.
pub fn pick(
    count: usize,
    route_m: &[P],
    reach_m: f64,
    fence: &Geofence,
    ground: &Ground,
) -> Vec<RallyPoint> {
    let Ground {
        field,
        terrain,
        frame,
        home_alt_m,
        clearance_m,
        tolerance_m,
    } = *ground;
    if count == 0 || route_m.len() < 2 {
        return Vec::new();
    }
    let zones = zones_m(fence, frame);
    // Arc length at each route vertex.
    let mut s = vec![0.0];
    for w in route_m.windows(2) {
        let last = *s.last().unwrap_or(&0.0);
        s.push(last + (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]));
    }
    let total = *s.last().unwrap_or(&0.0);
    let step = (reach_m / 6.0).max(1.0);
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in route_m {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k] - reach_m);
            hi[k] = hi[k].max(p[k] + reach_m);
        }
    }
    // best[k]: (f, point) of stretch k.
    let mut best: Vec<Option<(f64, P)>> = vec![None; count];
    let (nx, ny) = (
        ((hi[0] - lo[0]) / step) as usize + 1,
        ((hi[1] - lo[1]) / step) as usize + 1,
    );
    for j in 0..ny {
        for i in 0..nx {
            let p = [lo[0] + i as f64 * step, lo[1] + j as f64 * step];
            // The nearest route point and its arc length.
            let (d2, k, t) = route_m
                .windows(2)
                .enumerate()
                .map(|(k, w)| {
                    let (t, d2) = project(p, w[0], w[1]);
                    (d2, k, t)
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap_or((f64::INFINITY, 0, 0.0));
            let (d, at) = (d2.sqrt(), s[k] + t * (s[k + 1] - s[k]));
            if d > reach_m || fence_clearance(p, &zones) < 2.0 * tolerance_m {
                continue;
            }
            let k = (((at / total.max(1e-9)) * count as f64) as usize).min(count - 1);
            let u = frame.unit_m;
            let f = field.exact_value([p[0] / u, p[1] / u]);
            if best[k].is_none_or(|(bf, _)| f < bf) && terrain.height_m(p[0], p[1]).is_ok() {
                best[k] = Some((f, p));
            }
        }
    }
    best.into_iter()
        .flatten()
        .filter_map(|(_, p)| {
            let ground = terrain.height_m(p[0], p[1]).ok()?;
            let (lat, lon) = frame.local.map_to_latlon(p[0], p[1]);
            Some(RallyPoint {
                position: LatLonE7::from_deg(lat, lon),
                alt_m: (ground + clearance_m - home_alt_m).ceil() as f32,
            })
        })
        .collect()
}

/// Where ArduPilot's RTL flies from `from` (metres): the index of the rally point it picks, or
/// `None` for home. `AP_Rally::calc_best_rally_or_home_location`: the nearest rally point
/// (`find_nearest_rally_point`; none at latitude = longitude = 0), unless a limit is set
/// (`RALLY_LIMIT_KM` > 0) and it is beyond it; taken over home when home is not included
/// (`RALLY_INCL_HOME` 0) or farther.
pub fn rtl_destination(
    from: P,
    home: P,
    rally: &[(LatLonE7, P)],
    limit_km: f64,
    include_home: bool,
) -> Option<usize> {
    let dist = |p: P| (p[0] - from[0]).hypot(p[1] - from[1]);
    let (k, d) = rally
        .iter()
        .enumerate()
        .filter(|(_, (ll, _))| ll.lat_e7 != 0 || ll.lon_e7 != 0)
        .map(|(k, (_, p))| (k, dist(*p)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    if limit_km > 0.0 && d > limit_km * 1000.0 {
        return None;
    }
    (!include_home || d < dist(home)).then_some(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rtl_picks_the_nearest_rally_point_as_ardupilot_does() {
        let ll = LatLonE7 {
            lat_e7: 1,
            lon_e7: 1,
        };
        let rally = [(ll, [100.0, 0.0]), (ll, [0.0, 250.0])];
        let (from, home) = ([0.0, 0.0], [1000.0, 1000.0]);
        // Copter defaults: within 0.3 km and nearer than home.
        assert_eq!(rtl_destination(from, home, &rally, 0.3, true), Some(0));
        // Home nearer than every rally point, and home included: home.
        assert_eq!(rtl_destination(from, [10.0, 0.0], &rally, 0.3, true), None);
        // Plane defaults: home not included, 5 km limit.
        assert_eq!(
            rtl_destination(from, [10.0, 0.0], &rally, 5.0, false),
            Some(0)
        );
        // Every rally point beyond the limit: home.
        assert_eq!(rtl_destination(from, home, &rally, 0.05, true), None);
        // A point at 0, 0 is no rally point.
        let zero = [(
            LatLonE7 {
                lat_e7: 0,
                lon_e7: 0,
            },
            [1.0, 0.0],
        )];
        assert_eq!(rtl_destination(from, home, &zero, 0.3, true), None);
    }
}
