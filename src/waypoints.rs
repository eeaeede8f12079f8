//! Waypoints: the fewest straight legs that fly the smooth 3D path closely and safely, and the
//! dense check of the legs the autopilot will actually fly.
//!
//! An autopilot flies straight lines between waypoints, not the smooth curve. A leg from one
//! waypoint to the next is accepted when
//! (a) every point of the smooth curve between them lies within `tolerance_m` of the leg,
//!     horizontally and, at the same place along the leg, vertically (checked at every sample
//!     and every mid-sample, ≤ 1 m apart);
//! (b) the leg itself is never closer than `clearance_m − tolerance_m` to the terrain model,
//!     sampled every [`LEG_STEP_M`] and at least [`LEG_MIN_SAMPLES`] times per leg, ends
//!     included (the ends are on the curve, but a ridge between them need not be);
//! (c) the leg is no longer than `max_spacing_m` (3D length);
//! (d) the leg's flight-path angle is within `altitude.max_climb_deg`. A leg between two
//!     neighbouring samples always meets (d) (the profile keeps a slightly smaller limit, see
//!     [`crate::path3d::CLIMB_MARGIN`]), and so does any leg across a bend of a climb unless
//!     the bend is tighter than about twice the leg's length (a chord is shorter than its arc,
//!     so it is steeper): the flown legs keep the limit itself.
//!
//! Waypoints are chosen among the samples of the 3D path, so each lies exactly on the smooth
//! curve. First waypoint at the start, last at the goal.

use crate::path3d::Path3d;
use crate::risk::Field;
use crate::terrain::{Terrain, TerrainError};

/// The longest step between two terrain samples along a leg, metres.
pub const LEG_STEP_M: f64 = 1.0;

/// The fewest terrain samples along any leg, ends included.
pub const LEG_MIN_SAMPLES: usize = 16;

/// A waypoint: a sample of the 3D path where one straight leg ends and the next begins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// Index of the sample in [`Path3d::points`].
    pub index: usize,
    /// Horizontal position, map units.
    pub map: [f64; 2],
    /// Metres east of the origin.
    pub east_m: f64,
    /// Metres north of the origin.
    pub north_m: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Altitude above mean sea level, metres.
    pub alt_amsl_m: f64,
    /// Altitude above the terrain model here, metres.
    pub alt_terrain_m: f64,
    /// Horizontal distance from the start along the path, metres.
    pub dist_m: f64,
    /// Time of arrival along the smooth curve at the planned speed, seconds.
    pub t_s: f64,
}

/// Why a leg between two samples is refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum LegFault {
    /// (c): longer than `max_spacing_m`.
    #[error("the leg is {length_m:.1} m long, more than waypoints.max_spacing_m")]
    TooLong {
        /// 3D length, metres.
        length_m: f64,
    },
    /// (d): steeper than `max_climb_deg`.
    #[error("the leg climbs or descends at {climb_deg:.2}°, more than altitude.max_climb_deg")]
    TooSteep {
        /// Flight-path angle, degrees.
        climb_deg: f64,
    },
    /// (a): the smooth curve strays from the leg.
    #[error("the smooth path strays {horizontal_m:.2} m horizontally and {vertical_m:.2} m vertically from the leg at {dist_m:.1} m along the route, more than waypoints.tolerance_m")]
    OffPath {
        /// Horizontal distance from the leg, metres.
        horizontal_m: f64,
        /// Vertical distance from the leg, metres.
        vertical_m: f64,
        /// Where, horizontal distance from the start, metres.
        dist_m: f64,
    },
    /// (b): the leg comes too close to the terrain.
    #[error("the leg passes {clearance_m:.2} m above the terrain at east {east_m:.1} m, north {north_m:.1} m, less than altitude.clearance_m − waypoints.tolerance_m")]
    TooLow {
        /// Height above the terrain there, metres.
        clearance_m: f64,
        /// Where, metres east of the origin.
        east_m: f64,
        /// Where, metres north of the origin.
        north_m: f64,
    },
}

/// Why no waypoints could be chosen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaypointError {
    /// A `[waypoints]` value that cannot be used.
    #[error("waypoints.{key}: {message}")]
    BadSpec {
        /// The key under `[waypoints]`.
        key: &'static str,
        /// What is wrong and what to write.
        message: String,
    },
    /// The terrain model has no height under a leg.
    #[error("terrain under a leg: {0}")]
    Terrain(#[from] TerrainError),
    /// A plane cannot glide from the goal to the ground ahead of it.
    #[error("mission.finish = \"land\" for a plane: {why}")]
    Landing {
        /// Why, and what to change.
        why: String,
    },
    /// Not even the leg to the next sample fits.
    #[error("no straight leg from {dist_m:.1} m along the route (east {east_m:.1} m, north {north_m:.1} m) fits, not even to the next path point: {fault}; raise waypoints.tolerance_m (or waypoints.max_spacing_m if the leg is too long)")]
    NoLeg {
        /// Where, horizontal distance from the start, metres.
        dist_m: f64,
        /// Where, metres east of the origin.
        east_m: f64,
        /// Where, metres north of the origin.
        north_m: f64,
        /// What is wrong with the shortest leg.
        fault: LegFault,
    },
}

/// How finely the smooth path is cut into straight legs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLimits {
    /// How far a straight leg may stray from the smooth 3D path, metres.
    pub tolerance_m: f64,
    /// Longest leg, metres.
    pub max_spacing_m: f64,
}

impl Default for LegLimits {
    /// Legs within 3 m of the path, at most 250 m long.
    fn default() -> Self {
        LegLimits {
            tolerance_m: 3.0,
            max_spacing_m: 250.0,
        }
    }
}

/// The fewest waypoints whose legs all fit (a)–(d), from the start to the goal.
///
/// Greedy farthest reach: from each waypoint, the next is the farthest sample that a fitting leg
/// reaches (all candidates up to twice `max_spacing_m` along the path are tried, farthest
/// first, so a leg refused in the middle does not hide a longer one that fits). Why this is
/// the fewest: call the criteria *hereditary* if every sub-leg (i′, j′), i ≤ i′ < j′ ≤ j, of a
/// fitting leg (i, j) fits too. Then greedy stays ahead of any valid choice o₀ < o₁ < …: if
/// its k-th waypoint gₖ ≥ oₖ, either gₖ ≥ oₖ₊₁ already, or (gₖ, oₖ₊₁) is a sub-leg of
/// (oₖ, oₖ₊₁) and fits, so gₖ₊₁ ≥ oₖ₊₁; by induction greedy reaches the goal in no more
/// legs. Spacing and climb are hereditary up to the path's bending within a leg, and the
/// tolerance and clearance are hereditary on a leg along which the path bends one way (a
/// sub-chord of an arc lies closer to it than the chord); only an S-bend inside a tolerance
/// tube can make greedy lose a waypoint to the exact optimum, and the tests measure that.
pub fn select(
    path: &Path3d,
    terrain: &dyn Terrain,
    limits: &LegLimits,
) -> Result<Vec<Waypoint>, WaypointError> {
    check_limits(limits)?;
    let pts = &path.points;
    let n = pts.len();
    let reach_m = 2.0 * limits.max_spacing_m;
    let mut chosen = vec![0usize];
    let mut i = 0;
    while i < n - 1 {
        let mut last = i + 1;
        while last + 1 < n && pts[last + 1].dist_m - pts[i].dist_m <= reach_m {
            last += 1;
        }
        let mut next = None;
        for j in (i + 1..=last).rev() {
            if leg_fault(path, terrain, limits, i, j)?.is_none() {
                next = Some(j);
                break;
            }
        }
        let Some(j) = next else {
            let fault = leg_fault(path, terrain, limits, i, i + 1)?
                .expect("the leg to the next sample was just refused");
            return Err(WaypointError::NoLeg {
                dist_m: pts[i].dist_m,
                east_m: pts[i].east_m,
                north_m: pts[i].north_m,
                fault,
            });
        };
        chosen.push(j);
        i = j;
    }
    Ok(chosen.into_iter().map(|k| waypoint(path, k)).collect())
}

fn check_limits(limits: &LegLimits) -> Result<(), WaypointError> {
    for (key, v) in [
        ("tolerance_m", limits.tolerance_m),
        ("max_spacing_m", limits.max_spacing_m),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(WaypointError::BadSpec {
                key,
                message: format!("must be a positive number of metres, got {v}"),
            });
        }
    }
    Ok(())
}

/// The waypoint at sample `k`, with its altitudes in every frame.
pub fn waypoint(path: &Path3d, k: usize) -> Waypoint {
    let p = &path.points[k];
    let (lat_deg, lon_deg) = path.latlon(k);
    Waypoint {
        index: k,
        map: p.map,
        east_m: p.east_m,
        north_m: p.north_m,
        lat_deg,
        lon_deg,
        alt_amsl_m: p.alt_m,
        alt_terrain_m: p.alt_m - p.terrain_m,
        dist_m: p.dist_m,
        t_s: p.t_s,
    }
}

/// Whether the straight leg from sample `i` to sample `j` (i < j) fits (a)–(d): `None` if it
/// does, else the first criterion it breaks (cheapest checks first: spacing, climb, tolerance,
/// then the terrain).
pub fn leg_fault(
    path: &Path3d,
    terrain: &dyn Terrain,
    limits: &LegLimits,
    i: usize,
    j: usize,
) -> Result<Option<LegFault>, TerrainError> {
    let (a, b) = (&path.points[i], &path.points[j]);
    let (de, dn, dz) = (
        b.east_m - a.east_m,
        b.north_m - a.north_m,
        b.alt_m - a.alt_m,
    );
    let lh2 = de * de + dn * dn;
    let lh = lh2.sqrt();
    let length_m = lh.hypot(dz);
    // A hair of slack so that float rounding does not cost a waypoint on a grid of samples.
    if length_m > limits.max_spacing_m * (1.0 + 1e-9) {
        return Ok(Some(LegFault::TooLong { length_m }));
    }
    let limit = path.climb_limit_deg.to_radians().tan();
    if dz.abs() > limit * lh * (1.0 + 1e-12) {
        return Ok(Some(LegFault::TooSteep {
            climb_deg: dz.abs().atan2(lh).to_degrees(),
        }));
    }
    let tol = limits.tolerance_m;
    let off = |e: f64, n: f64, z: f64, dist_m: f64| {
        let u = if lh2 > 0.0 {
            (((e - a.east_m) * de + (n - a.north_m) * dn) / lh2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let horizontal_m = (e - a.east_m - u * de).hypot(n - a.north_m - u * dn);
        let vertical_m = (z - a.alt_m - u * dz).abs();
        (horizontal_m > tol || vertical_m > tol).then_some(LegFault::OffPath {
            horizontal_m,
            vertical_m,
            dist_m,
        })
    };
    // Every 8th sample first: a leg that strays usually strays over many samples, so this
    // refuses most bad candidates at an eighth of the cost.
    for k in (i + 1..j).step_by(8).chain(i + 1..j) {
        let p = &path.points[k];
        if let Some(f) = off(p.east_m, p.north_m, p.alt_m, p.dist_m) {
            return Ok(Some(f));
        }
    }
    for k in i..j {
        let mid = 0.5 * (path.points[k].dist_m + path.points[k + 1].dist_m);
        let q = path.on_interval(k, mid);
        if let Some(f) = off(q.east_m, q.north_m, q.alt_m, mid) {
            return Ok(Some(f));
        }
    }
    let floor = path.clearance_m - tol;
    for (e, n, z) in leg_samples(
        [a.east_m, a.north_m, a.alt_m],
        [b.east_m, b.north_m, b.alt_m],
    ) {
        let clearance_m = z - terrain.height_m(e, n)?;
        if clearance_m < floor {
            return Ok(Some(LegFault::TooLow {
                clearance_m,
                east_m: e,
                north_m: n,
            }));
        }
    }
    Ok(None)
}

/// Points (east, north, altitude) along the straight leg a → b, ends included, at most
/// [`LEG_STEP_M`] apart horizontally and at least [`LEG_MIN_SAMPLES`] of them.
pub fn leg_samples(a: [f64; 3], b: [f64; 3]) -> impl Iterator<Item = (f64, f64, f64)> {
    let lh = (b[0] - a[0]).hypot(b[1] - a[1]);
    let n = ((lh / LEG_STEP_M).ceil() as usize + 1).max(LEG_MIN_SAMPLES);
    (0..n).map(move |q| {
        let u = q as f64 / (n - 1) as f64;
        (
            a[0] + u * (b[0] - a[0]),
            a[1] + u * (b[1] - a[1]),
            a[2] + u * (b[2] - a[2]),
        )
    })
}

/// Least height above `terrain` of the straight line a → b (east, north, altitude AMSL),
/// sampled as [`leg_samples`] does, `skip` samples from `a` left out (0: all).
pub fn line_clearance(
    terrain: &dyn Terrain,
    a: [f64; 3],
    b: [f64; 3],
    skip: usize,
) -> Result<f64, TerrainError> {
    let mut least = f64::INFINITY;
    for (e, n, alt) in leg_samples(a, b).skip(skip) {
        least = least.min(alt - terrain.height_m(e, n)?);
    }
    Ok(least)
}

/// What the autopilot flies: the straight legs between the waypoints, checked densely.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegReport {
    /// How many legs.
    pub legs: usize,
    /// Least height above the terrain model anywhere along the legs, metres
    /// (the JSON summary's `altitude.min_clearance_m`).
    pub min_clearance_m: f64,
    /// The leg where the clearance is least (0: from the first waypoint to the second).
    pub min_clearance_leg: usize,
    /// Where the clearance is least, metres east of the origin.
    pub min_clearance_east_m: f64,
    /// Where the clearance is least, metres north of the origin.
    pub min_clearance_north_m: f64,
    /// Steepest flight-path angle of any leg, degrees (`altitude.max_climb_deg`).
    pub max_climb_deg: f64,
    /// Longest leg, 3D, metres.
    pub longest_leg_m: f64,
    /// Sum of the legs, 3D, metres.
    pub length_m: f64,
    /// Sum of the legs, horizontal, metres.
    pub horizontal_length_m: f64,
    /// ∫ f dℓ along the legs in map units, to compare with the smooth path's.
    pub risk: f64,
}

/// Check the legs between `waypoints` against the terrain (sampled as in [`leg_samples`]) and
/// integrate the hazard `field` along them.
pub fn check_legs(
    waypoints: &[Waypoint],
    terrain: &dyn Terrain,
    field: &Field,
) -> Result<LegReport, TerrainError> {
    let mut r = LegReport {
        legs: waypoints.len().saturating_sub(1),
        min_clearance_m: f64::INFINITY,
        min_clearance_leg: 0,
        min_clearance_east_m: f64::NAN,
        min_clearance_north_m: f64::NAN,
        max_climb_deg: 0.0,
        longest_leg_m: 0.0,
        length_m: 0.0,
        horizontal_length_m: 0.0,
        risk: 0.0,
    };
    for (leg, w) in waypoints.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let lh = (b.east_m - a.east_m).hypot(b.north_m - a.north_m);
        let dz = b.alt_amsl_m - a.alt_amsl_m;
        r.horizontal_length_m += lh;
        r.length_m += lh.hypot(dz);
        r.longest_leg_m = r.longest_leg_m.max(lh.hypot(dz));
        r.max_climb_deg = r.max_climb_deg.max(dz.abs().atan2(lh).to_degrees());
        let ends = (
            [a.east_m, a.north_m, a.alt_amsl_m],
            [b.east_m, b.north_m, b.alt_amsl_m],
        );
        for (e, n, z) in leg_samples(ends.0, ends.1) {
            let c = z - terrain.height_m(e, n)?;
            if c < r.min_clearance_m {
                r.min_clearance_m = c;
                r.min_clearance_leg = leg;
                r.min_clearance_east_m = e;
                r.min_clearance_north_m = n;
            }
        }
    }
    let polyline: Vec<[f64; 2]> = waypoints.iter().map(|w| w.map).collect();
    r.risk = field.path_integral(&polyline);
    Ok(r)
}

pub mod landing;
pub mod terrain_frame;

#[cfg(test)]
mod tests;
