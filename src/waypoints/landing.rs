//! A fixed-wing landing at the end of the route (docs/math.md, "Mission items").
//!
//! ArduPlane lands along a straight glide from the waypoint before NAV_LAND to the touchdown
//! point, at the slope that the two altitudes and their distance make (`AP_Landing_Slope.cpp`,
//! `type_slope_setup_landing_glide_slope`; the ArduPilot wiki's "Automatic Landing" asks for a
//! slope of at most 10 %). So the plane flies the whole planned route to its last waypoint, the
//! goal, and glides on straight ahead, along the direction it arrived in, to a touchdown where the
//! glide meets the ground. The glide is a leg like every other: it is walked every metre against
//! the terrain, and must keep a height above it that falls from `clearance − tolerance` at the
//! goal linearly to nothing at the touchdown.

use super::{leg_samples, Waypoint, WaypointError};
use crate::geo::MapFrame;
use crate::terrain::Terrain;

/// The steepest glide the wiki recommends for an automatic landing: 10 % (about 5.7°).
pub const MAX_GLIDE_SLOPE: f64 = 0.10;

/// Where and how a plane lands after the route.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Touchdown {
    /// Metres east of the origin.
    pub east_m: f64,
    /// Metres north of the origin.
    pub north_m: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// The ground's height there (the terrain model), metres AMSL.
    pub ground_m: f64,
    /// Horizontal length of the glide from the goal, metres.
    pub glide_m: f64,
    /// The glide's angle below the horizontal, degrees.
    pub glide_deg: f64,
}

/// A touchdown and the glide to it as walked.
#[derive(Debug, Clone, PartialEq)]
pub struct Landing {
    /// Where it lands.
    pub touchdown: Touchdown,
    /// The glide's samples as [horizontal distance beyond the goal, terrain AMSL, altitude AMSL],
    /// metres, every metre or so, the touchdown last: what was checked, and what the profile
    /// draws.
    pub glide: Vec<[f64; 3]>,
}

/// The touchdown straight ahead of the last waypoint of `waypoints` (at least two), gliding at a
/// 10 % slope, or at `max_climb_deg` when that is shallower; refused when the ground ahead is too
/// uneven for a straight glide, when the terrain comes within the falling margin
/// (`clearance_m − tolerance_m` at the goal), or has no height there.
pub fn touchdown(
    waypoints: &[Waypoint],
    terrain: &dyn Terrain,
    frame: &MapFrame,
    clearance_m: f64,
    tolerance_m: f64,
    max_climb_deg: f64,
) -> Result<Landing, WaypointError> {
    let (Some(goal), Some(before)) = (waypoints.last(), waypoints.iter().rev().nth(1)) else {
        return Err(WaypointError::Landing {
            why: "the route has fewer than two waypoints, so it has no direction to land along"
                .into(),
        });
    };
    let (de, dn) = (goal.east_m - before.east_m, goal.north_m - before.north_m);
    let len = de.hypot(dn);
    let (ue, un) = (de / len, dn / len);
    let slope = MAX_GLIDE_SLOPE.min(max_climb_deg.to_radians().tan());
    // The glide meets the ground at d where goal.alt − slope·d = ground(d): the ground under a
    // 10 % line moves slowly, so a few fixed-point steps settle it to a centimetre.
    let ground_at = |d: f64| terrain.height_m(goal.east_m + d * ue, goal.north_m + d * un);
    let mut d = (goal.alt_terrain_m / slope).max(1.0);
    let mut settled = false;
    for _ in 0..50 {
        let next = ((goal.alt_amsl_m - ground_at(d)?) / slope).max(1.0);
        settled = (next - d).abs() < 0.01;
        d = next;
        if settled {
            break;
        }
    }
    if !settled {
        return Err(WaypointError::Landing {
            why: format!(
                "the ground ahead of the goal rises and falls too steeply for a straight glide                  at {:.1}° to meet it: give a goal with level ground ahead of it, or finish = \"rtl\"",
                slope.atan().to_degrees()
            ),
        });
    }
    let ground_m = ground_at(d)?;
    let (east_m, north_m) = (goal.east_m + d * ue, goal.north_m + d * un);
    let spare_at_goal = clearance_m - tolerance_m;
    let a = [goal.east_m, goal.north_m, goal.alt_amsl_m];
    let b = [east_m, north_m, ground_m];
    let mut glide = Vec::new();
    for (e, n, alt) in leg_samples(a, b) {
        let gone = (e - a[0]).hypot(n - a[1]);
        let needed = spare_at_goal * (1.0 - gone / d).max(0.0);
        let ground = terrain.height_m(e, n)?;
        if alt - ground - needed < -1e-6 {
            return Err(WaypointError::Landing {
                why: format!(
                    "the glide at {:.1}° from the goal to a touchdown {d:.0} m beyond it passes \
                     {:.1} m above the terrain {gone:.0} m beyond the goal (east {e:.1} m, north \
                     {n:.1} m), where it must keep {needed:.1} m: give a goal with open ground \
                     ahead of it, or finish = \"rtl\"",
                    slope.atan().to_degrees(),
                    alt - ground
                ),
            });
        }
        glide.push([gone, ground, alt]);
    }
    let (lat_deg, lon_deg) = frame.local.map_to_latlon(east_m, north_m);
    Ok(Landing {
        touchdown: Touchdown {
            east_m,
            north_m,
            lat_deg,
            lon_deg,
            ground_m,
            glide_m: d,
            glide_deg: ((goal.alt_amsl_m - ground_m) / d).atan().to_degrees(),
        },
        glide,
    })
}
