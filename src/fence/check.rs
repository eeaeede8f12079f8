//! The mission against its fence: how far every leg stays from every zone's boundary, on the
//! side the zone asks, and the refusal of a fence the mission itself would breach.
//!
//! A leg is the straight line between two positions the vehicle flies through in order (home,
//! the waypoints, home again after RTL). Its clearance from an exclusion zone is its least
//! distance to the zone (negative: how deep it goes in); from an inclusion zone, its least
//! distance to the boundary while inside (negative: how far it leaves). A leg keeps to the
//! fence when every clearance is at least the tolerance: the vehicle may stray that far from
//! the line and still not breach.

use super::geometry::{distance_to_boundary, inside, point_segment, segment_to_boundary, P};
use super::{FenceError, Geofence, LatLonE7, Zone};
use crate::geo::MapFrame;

/// A zone in metres east and north of the frame's origin.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A polygon's ring.
    Polygon(Vec<P>),
    /// A circle: centre and radius.
    Circle(P, f64),
}

/// The position in metres east and north of the frame's origin.
pub fn metres(frame: &MapFrame, p: LatLonE7) -> P {
    let (e, n) = frame.local.latlon_to_map(p.lat_deg(), p.lon_deg());
    [e, n]
}

/// The zone's shape in metres.
pub fn shape(frame: &MapFrame, zone: &Zone) -> Shape {
    match zone {
        Zone::Polygon { vertices, .. } => {
            Shape::Polygon(vertices.iter().map(|v| metres(frame, *v)).collect())
        }
        Zone::Circle {
            center, radius_m, ..
        } => Shape::Circle(metres(frame, *center), f64::from(*radius_m)),
    }
}

/// The zones of `fence` in metres, each with whether it is an inclusion zone.
pub fn zones_m(fence: &Geofence, frame: &MapFrame) -> Vec<(bool, Shape)> {
    fence
        .zones
        .iter()
        .map(|z| (z.inclusion(), shape(frame, z)))
        .collect()
}

/// Clearance of the segment `a`–`b` from the zone, on the side it asks (see the module).
pub fn clearance(a: P, b: P, inclusion: bool, shape: &Shape) -> f64 {
    match shape {
        Shape::Circle(c, r) => {
            if inclusion {
                // The farthest point of a segment from a point is an end.
                let far = (a[0] - c[0])
                    .hypot(a[1] - c[1])
                    .max((b[0] - c[0]).hypot(b[1] - c[1]));
                r - far
            } else {
                point_segment(*c, a, b) - r
            }
        }
        Shape::Polygon(ring) => {
            let d = segment_to_boundary(a, b, ring);
            let crosses = d == 0.0;
            let (ia, ib) = (inside(a, ring), inside(b, ring));
            let in_zone_side = if inclusion { ia && ib } else { !ia && !ib };
            if in_zone_side && !crosses {
                d
            } else {
                -depth(a, b, inclusion, ring)
            }
        }
    }
}

/// How far the segment goes to the wrong side of the polygon's boundary: the largest distance
/// to the boundary among its points on that side, sampled every metre (and at its ends).
fn depth(a: P, b: P, inclusion: bool, ring: &[P]) -> f64 {
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let n = (len.ceil() as usize).max(1);
    (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
        })
        .filter(|p| inside(*p, ring) != inclusion)
        .map(|p| distance_to_boundary(p, ring))
        .fold(0.0, f64::max)
}

/// The zone whose edge `p` is nearest on the side it asks (or farthest on the wrong side), and
/// that clearance.
pub fn nearest_zone(p: P, zones: &[(bool, Shape)]) -> Option<(usize, f64)> {
    zones
        .iter()
        .enumerate()
        .map(|(k, (inclusion, s))| {
            let (d, is_in) = match s {
                Shape::Circle(c, r) => {
                    let d = (p[0] - c[0]).hypot(p[1] - c[1]) - r;
                    (d.abs(), d < 0.0)
                }
                Shape::Polygon(ring) => (distance_to_boundary(p, ring), inside(p, ring)),
            };
            (k, if is_in == *inclusion { d } else { -d })
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Refuses a return point that is not at least `tolerance_m` on the right side of every zone:
/// ArduPlane flies there on a breach, so it must lie where the fence lets the vehicle be.
pub fn check_return_point(
    fence: &Geofence,
    labels: &[String],
    frame: &MapFrame,
    tolerance_m: f64,
) -> Result<(), FenceError> {
    let Some(at) = fence.return_point else {
        return Ok(());
    };
    match nearest_zone(metres(frame, at), &zones_m(fence, frame)) {
        Some((k, d)) if d < tolerance_m => {
            Err(FenceError::new(
                "fence.return_point",
                format!(
                "{:.7}, {:.7} is {} the edge of {} ({d:.1} m, the tolerance is {tolerance_m} m): \
                 a vehicle returning there would breach the fence; move it inside the fence",
                at.lat_deg(),
                at.lon_deg(),
                if d < 0.0 { "on the wrong side of" } else { "too near" },
                zone_name(fence, k, labels)
            ),
            ))
        }
        _ => Ok(()),
    }
}

/// How close the route comes to one zone's boundary.
#[derive(Debug, Clone, PartialEq)]
pub struct ZoneClearance {
    /// The zone's index in the fence.
    pub zone: usize,
    /// "exclusion polygon 2 (f ≥ 0.5 round radar A)".
    pub name: String,
    /// The least clearance of any leg, metres (negative: a breach).
    pub least_m: f64,
    /// The leg where it is least: its index and its name.
    pub leg: (usize, String),
}

/// The named positions of a route, flown in order; leg k joins position k and k + 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Each position and its name ("home", "item 4").
    pub points: Vec<(LatLonE7, String)>,
}

impl Route {
    /// The name of leg `k`: "item 3 → item 4".
    pub fn leg_name(&self, k: usize) -> String {
        format!("{} → {}", self.points[k].1, self.points[k + 1].1)
    }
}

/// The name of zone `i` for messages: its kind and number, and its label if it has one.
pub fn zone_name(fence: &Geofence, i: usize, labels: &[String]) -> String {
    let kind = fence.zones[i].kind();
    match labels.get(i) {
        Some(l) if !l.is_empty() => format!("{kind} {} ({l})", i + 1),
        _ => format!("{kind} {}", i + 1),
    }
}

/// Every zone's least clearance along `route`; fails on the first zone (in upload order) a leg
/// comes closer to than `tolerance_m` (or breaches), naming the first such leg in flight order
/// and the zone.
pub fn check(
    fence: &Geofence,
    labels: &[String],
    route: &Route,
    frame: &MapFrame,
    tolerance_m: f64,
) -> Result<Vec<ZoneClearance>, FenceError> {
    let pts: Vec<P> = route
        .points
        .iter()
        .map(|(p, _)| metres(frame, *p))
        .collect();
    let mut out = Vec::with_capacity(fence.zones.len());
    for (i, zone) in fence.zones.iter().enumerate() {
        let s = shape(frame, zone);
        let legs: Vec<f64> = pts
            .windows(2)
            .map(|w| clearance(w[0], w[1], zone.inclusion(), &s))
            .collect();
        let (leg, least) = legs
            .iter()
            .copied()
            .enumerate()
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap_or((0, f64::INFINITY));
        let name = zone_name(fence, i, labels);
        // The first leg in flight order that comes too near: where the vehicle would breach.
        if let Some((leg, least)) = legs
            .iter()
            .copied()
            .enumerate()
            .find(|(_, c)| *c < tolerance_m)
        {
            let how = if least < 0.0 {
                format!(
                    "goes {:.1} m {}",
                    -least,
                    if zone.inclusion() { "outside" } else { "into" }
                )
            } else {
                format!("comes within {least:.1} m of its edge")
            };
            let leg_name = route.leg_name(leg);
            let hint = if leg_name.ends_with("(RTL)") {
                "; RTL flies straight to home or the nearest rally point: put a [[rally]] point \
                 near the goal, or end with mission.finish = \"land\""
            } else {
                ""
            };
            return Err(FenceError::new(
                "fence",
                format!(
                    "leg {} ({leg_name}) {how} {name}, closer than the tolerance of \
                     {tolerance_m} m: the vehicle would breach the fence flying its own mission; \
                     raise fence.level, lower fence.margin_m, or widen the inclusion \
                     buffer{hint}",
                    leg + 1,
                ),
            ));
        }
        out.push(ZoneClearance {
            zone: i,
            name,
            least_m: least,
            leg: (leg, route.leg_name(leg.min(pts.len().saturating_sub(2)))),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_return_point_inside_an_exclusion_zone_or_outside_the_inclusion_is_refused() {
        let frame = MapFrame {
            local: crate::geo::LocalFrame::new(crate::geo::Geodetic {
                lat_deg: 47.0,
                lon_deg: 8.0,
                alt_m: 0.0,
            }),
            unit_m: 1.0,
        };
        let at = |e: f64, n: f64| {
            let (lat, lon) = frame.local.map_to_latlon(e, n);
            LatLonE7::from_deg(lat, lon)
        };
        let square = |inclusion, h: f64| Zone::Polygon {
            inclusion,
            vertices: vec![at(-h, -h), at(h, -h), at(h, h), at(-h, h)],
        };
        let fence = |p| Geofence {
            zones: vec![square(true, 1000.0), square(false, 100.0)],
            return_point: Some(p),
        };
        let labels = ["buffer".to_string(), "radar".to_string()];
        assert!(check_return_point(&fence(at(500.0, 0.0)), &labels, &frame, 3.0).is_ok());
        let inside = check_return_point(&fence(at(50.0, 0.0)), &labels, &frame, 3.0);
        let e = inside.unwrap_err();
        assert_eq!(e.key, "fence.return_point");
        assert!(
            e.message
                .contains("wrong side of the edge of exclusion polygon 2 (radar)"),
            "{e}"
        );
        let out = check_return_point(&fence(at(1500.0, 0.0)), &labels, &frame, 3.0);
        assert!(out
            .unwrap_err()
            .message
            .contains("inclusion polygon 1 (buffer)"));
        let near = check_return_point(&fence(at(998.5, 0.0)), &labels, &frame, 3.0);
        assert!(near.unwrap_err().message.contains("too near"));
    }

    #[test]
    fn clearance_of_a_leg_from_each_kind_of_zone() {
        let sq = Shape::Polygon(vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]);
        // Beside the square, 3 m off its east edge.
        assert_eq!(clearance([13.0, -5.0], [13.0, 15.0], false, &sq), 3.0);
        // Through it: 5 m deep at the centre line.
        assert_eq!(clearance([-5.0, 5.0], [15.0, 5.0], false, &sq), -5.0);
        // Inside it as an inclusion zone: 2 m from the west edge.
        assert_eq!(clearance([2.0, 5.0], [8.0, 5.0], true, &sq), 2.0);
        // Leaving it: 4 m out.
        assert_eq!(clearance([5.0, 5.0], [14.0, 5.0], true, &sq), -4.0);
        let c = Shape::Circle([0.0, 0.0], 5.0);
        assert_eq!(clearance([-10.0, 8.0], [10.0, 8.0], false, &c), 3.0);
        assert_eq!(clearance([-1.0, 0.0], [3.0, 0.0], true, &c), 2.0);
    }
}
