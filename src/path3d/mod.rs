//! The 3D path: the terrain profile under the 2D path, the altitude profile over it, a smooth
//! curve through that profile and its constant-speed parametrisation (paper §4.2–4.4).
//!
//! Decisions, so that callers know what they get:
//! - **Samples.** The 2D path is resampled so that no two points are more than
//!   [`PROFILE_STEP_M`] apart horizontally, keeping every point of the path itself. All the
//!   numbers below live on these samples.
//! - **`mode = "terrain"`.** The altitude profile is the lowest one that keeps `clearance_m`
//!   above the terrain at every sample and never climbs or descends steeper than
//!   `max_climb_deg` (flight-path angle atan(dz/dℓ), ℓ the horizontal distance): the upper
//!   envelope of terrain + clearance under the slope limit ([`climb_envelope`]). The envelope
//!   uses the gradient tan(max_climb_deg) / (1 + [`CLIMB_MARGIN`]): a straight leg that cuts a
//!   bend of a climb is shorter than the arc it replaces and so steeper, and the 1 % margin
//!   lets legs across bends of radius down to about twice their length stay within the limit
//!   itself (a climb limit of 12° builds the profile at 11.88°). Nothing is
//!   imposed at the ends: the profile starts and ends where the envelope is, which may be above
//!   terrain + clearance when a ridge near an end must be climbed early or left late. The
//!   vehicle takes off to (or arrives at) that altitude vertically; the takeoff item and the
//!   first waypoint (at the start, at the profile's altitude) see to it.
//! - **`mode = "fixed"`.** Constant `alt_m` AMSL; refused when the terrain anywhere on the route
//!   comes within `clearance_m`, naming the worst point and how much higher to fly.
//! - **The smooth curve.** Horizontally the curve is the resampled 2D path itself (the planner
//!   delivers it dense, equally spaced in arc length); vertically, altitude against horizontal
//!   distance is a monotone cubic Hermite interpolant (PCHIP, [`pchip`]) through the profile,
//!   C¹ and free of the ringing of the paper's single Lagrange polynomial: between two samples
//!   it stays between their altitudes. Where the profile changes slope (the foot and the crest
//!   of a climb at the limit) no C¹ curve through the samples can keep the exact limit, so the
//!   smooth curve's steepest angle ([`Path3d::max_climb_deg`]) can exceed `max_climb_deg`
//!   within one sample step (≤ 2 m, a few centimetres of height); the profile itself
//!   ([`Path3d::profile_max_climb_deg`]) and the straight legs that `waypoints` cuts keep it.
//! - **Constant speed.** The 3D arc length s(ℓ) = ∫ √(1 + z′(ℓ)²) dℓ is integrated exactly per
//!   interval (Gauss–Legendre on the cubic), and every point is reached at t = s / V with V the
//!   planned speed: the paper's μ(t) with |(ẋ, ẏ, ż)| = V ([`Path3d::at_time`]).

mod pchip;
mod profile;

pub use pchip::Pchip;
pub use profile::{climb_envelope, PROFILE_STEP_M};

/// The share of the climb gradient that the profile leaves unused, for the straight legs that
/// cut its bends (see the module notes).
pub const CLIMB_MARGIN: f64 = 0.01;

use crate::geo::MapFrame;
use crate::terrain::{Terrain, TerrainError};

/// Why a 3D path could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Path3dError {
    /// Fewer than two distinct points.
    #[error("the 2D path needs two or more distinct points, got {points} points spanning {length_m:.3} m")]
    TooShort {
        /// How many points were given.
        points: usize,
        /// How long they are, metres.
        length_m: f64,
    },
    /// A NaN or infinite coordinate.
    #[error("2D path point {index} is not finite: {point:?}")]
    NotFinite {
        /// Its index in the path.
        index: usize,
        /// The point, map units.
        point: [f64; 2],
    },
    /// The planned speed is not a positive number.
    #[error("the planned speed must be a positive number of m/s, got {0}")]
    BadSpeed(f64),
    /// An `[altitude]` value that cannot be used.
    #[error("altitude.{key}: {message}")]
    BadSpec {
        /// The key under `[altitude]`.
        key: &'static str,
        /// What is wrong and what to write.
        message: String,
    },
    /// The terrain model has no height under a point of the route.
    #[error("terrain under the route at {dist_m:.1} m from the start (east {east_m:.1} m, north {north_m:.1} m): {source}")]
    Terrain {
        /// Horizontal distance from the start, metres.
        dist_m: f64,
        /// Metres east of the origin.
        east_m: f64,
        /// Metres north of the origin.
        north_m: f64,
        /// The model's own message.
        source: TerrainError,
    },
    /// `mode = "fixed"` would fly closer than `clearance_m` to the terrain.
    #[error("altitude.alt_m = {alt_m:.1} m AMSL comes within altitude.clearance_m = {clearance_m:.1} m of the terrain: at {dist_m:.1} m along the route (east {east_m:.1} m, north {north_m:.1} m; lat {lat_deg:.6}, lon {lon_deg:.6}) the terrain is {terrain_m:.1} m AMSL, {shortfall_m:.1} m too close; raise altitude.alt_m to at least {needed_m:.1} m or use mode = \"terrain\"")]
    FixedTooLow {
        /// The fixed altitude, m AMSL.
        alt_m: f64,
        /// The clearance asked for, metres.
        clearance_m: f64,
        /// Where the shortfall is worst: horizontal distance from the start, metres.
        dist_m: f64,
        /// There, metres east of the origin.
        east_m: f64,
        /// There, metres north of the origin.
        north_m: f64,
        /// There, latitude.
        lat_deg: f64,
        /// There, longitude.
        lon_deg: f64,
        /// The terrain there, m AMSL.
        terrain_m: f64,
        /// How much clearance is missing there, metres.
        shortfall_m: f64,
        /// The least `alt_m` that keeps the clearance over the whole route.
        needed_m: f64,
    },
}

/// One point of the 3D path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point3d {
    /// Horizontal position, map units.
    pub map: [f64; 2],
    /// Metres east of the origin.
    pub east_m: f64,
    /// Metres north of the origin.
    pub north_m: f64,
    /// Terrain height here, m AMSL.
    pub terrain_m: f64,
    /// Altitude of the path here, m AMSL.
    pub alt_m: f64,
    /// Horizontal distance from the start, metres.
    pub dist_m: f64,
    /// 3D arc length from the start along the smooth curve, metres.
    pub s_m: f64,
    /// Time of arrival at the planned speed, seconds from the start.
    pub t_s: f64,
}

impl Point3d {
    /// Height above the terrain, metres.
    pub fn clearance_m(&self) -> f64 {
        self.alt_m - self.terrain_m
    }
}

/// A position on the smooth curve between samples (no terrain height: that needs the model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Horizontal position, map units.
    pub map: [f64; 2],
    /// Metres east of the origin.
    pub east_m: f64,
    /// Metres north of the origin.
    pub north_m: f64,
    /// Altitude, m AMSL.
    pub alt_m: f64,
    /// Horizontal distance from the start, metres.
    pub dist_m: f64,
    /// 3D arc length from the start, metres.
    pub s_m: f64,
    /// Time of arrival, seconds.
    pub t_s: f64,
    /// Flight-path angle, degrees (positive climbing).
    pub climb_deg: f64,
}

/// The 3D path over the terrain, sampled, with its smooth curve and summary numbers.
#[derive(Debug, Clone)]
pub struct Path3d {
    /// The samples, from start to goal.
    pub points: Vec<Point3d>,
    /// The mission's map (for latitudes and longitudes).
    pub frame: MapFrame,
    /// How the altitude was chosen.
    pub mode: AltitudeMode,
    /// The clearance asked for, metres.
    pub clearance_m: f64,
    /// The flight-path angle limit asked for, degrees: what the straight legs keep.
    pub climb_limit_deg: f64,
    /// The flight-path angle the profile was built with, degrees: `climb_limit_deg` less the
    /// [`CLIMB_MARGIN`] (in gradient).
    pub profile_limit_deg: f64,
    /// The planned speed, m/s.
    pub speed_mps: f64,
    /// Horizontal length, metres.
    pub horizontal_length_m: f64,
    /// 3D length of the smooth curve, metres.
    pub length_m: f64,
    /// Flight time at the planned speed, seconds.
    pub flight_time_s: f64,
    /// Least height above the terrain over the samples, metres.
    pub min_clearance_m: f64,
    /// Index of the sample where the clearance is least.
    pub min_clearance_index: usize,
    /// Steepest flight-path angle between consecutive samples of the profile, degrees.
    pub profile_max_climb_deg: f64,
    /// Steepest flight-path angle of the smooth curve anywhere, degrees.
    pub max_climb_deg: f64,
    curve: Pchip,
}

/// How high to fly over the terrain.
#[derive(Debug, Clone, PartialEq)]
pub struct AltitudeOptions {
    /// Terrain following or a fixed altitude.
    pub mode: AltitudeMode,
    /// Least height above the terrain, metres.
    pub clearance_m: f64,
    /// Steepest climb or descent, degrees of flight-path angle.
    pub max_climb_deg: f64,
    /// Altitude AMSL for [`AltitudeMode::Fixed`], metres.
    pub alt_m: Option<f64>,
}

impl Default for AltitudeOptions {
    /// Terrain following at 60 m with a 12° climb limit.
    fn default() -> Self {
        AltitudeOptions {
            mode: AltitudeMode::Terrain,
            clearance_m: 60.0,
            max_climb_deg: 12.0,
            alt_m: None,
        }
    }
}

/// How the altitude profile is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AltitudeMode {
    /// The lowest profile that keeps the clearance within the climb limit.
    #[default]
    Terrain,
    /// Constant altitude AMSL.
    Fixed,
}

/// Build the 3D path over `terrain` along `path` (map units, dense, from start to goal) for the
/// `[altitude]` settings and the planned speed (m/s).
pub fn build(
    path: &[[f64; 2]],
    frame: &MapFrame,
    terrain: &dyn Terrain,
    altitude: &AltitudeOptions,
    speed_mps: f64,
) -> Result<Path3d, Path3dError> {
    if !(speed_mps.is_finite() && speed_mps > 0.0) {
        return Err(Path3dError::BadSpeed(speed_mps));
    }
    let clearance_m = altitude.clearance_m;
    if !(clearance_m.is_finite() && clearance_m >= 0.0) {
        return Err(Path3dError::BadSpec {
            key: "clearance_m",
            message: format!("must be a number of metres ≥ 0, got {clearance_m}"),
        });
    }
    let limit = altitude.max_climb_deg;
    if !(limit > 0.0 && limit < 90.0) {
        return Err(Path3dError::BadSpec {
            key: "max_climb_deg",
            message: format!("must be an angle between 0 and 90 degrees, got {limit}"),
        });
    }
    let s = profile::sample(path, frame)?;
    let terrain_m = profile::terrain_profile(&s, terrain)?;
    let floor: Vec<f64> = terrain_m.iter().map(|h| h + clearance_m).collect();
    let gradient = limit.to_radians().tan() / (1.0 + CLIMB_MARGIN);
    let alt_m = match altitude.mode {
        AltitudeMode::Terrain => climb_envelope(&s.dist_m, &floor, gradient),
        AltitudeMode::Fixed => {
            let fixed = fixed_altitude(altitude)?;
            check_fixed(fixed, clearance_m, &s, &terrain_m, frame)?;
            vec![fixed; s.map.len()]
        }
    };
    let curve = Pchip::new(s.dist_m.clone(), alt_m.clone());
    let n = s.map.len();
    let mut points = Vec::with_capacity(n);
    let mut s_m = 0.0;
    for i in 0..n {
        if i > 0 {
            s_m += curve.arc_in(i - 1, s.dist_m[i]);
        }
        points.push(Point3d {
            map: s.map[i],
            east_m: s.metres[i][0],
            north_m: s.metres[i][1],
            terrain_m: terrain_m[i],
            alt_m: alt_m[i],
            dist_m: s.dist_m[i],
            s_m,
            t_s: s_m / speed_mps,
        });
    }
    let (min_clearance_index, min_clearance_m) =
        points.iter().map(Point3d::clearance_m).enumerate().fold(
            (0, f64::INFINITY),
            |best, (i, c)| {
                if c < best.1 {
                    (i, c)
                } else {
                    best
                }
            },
        );
    let profile_max_climb_deg = points
        .windows(2)
        .map(|w| ((w[1].alt_m - w[0].alt_m).abs() / (w[1].dist_m - w[0].dist_m)).atan())
        .fold(0.0, f64::max)
        .to_degrees();
    let max_climb_deg = (0..n - 1)
        .map(|k| curve.max_abs_slope_in(k).atan())
        .fold(0.0, f64::max)
        .to_degrees();
    let last = points[n - 1];
    Ok(Path3d {
        frame: *frame,
        mode: altitude.mode,
        clearance_m,
        climb_limit_deg: limit,
        profile_limit_deg: gradient.atan().to_degrees(),
        speed_mps,
        horizontal_length_m: last.dist_m,
        length_m: last.s_m,
        flight_time_s: last.t_s,
        min_clearance_m,
        min_clearance_index,
        profile_max_climb_deg,
        max_climb_deg,
        points,
        curve,
    })
}

fn fixed_altitude(altitude: &AltitudeOptions) -> Result<f64, Path3dError> {
    match altitude.alt_m {
        Some(a) if a.is_finite() => Ok(a),
        Some(a) => Err(Path3dError::BadSpec {
            key: "alt_m",
            message: format!("must be a finite altitude in metres AMSL, got {a}"),
        }),
        None => Err(Path3dError::BadSpec {
            key: "alt_m",
            message: "mode = \"fixed\" needs alt_m, the altitude above mean sea level in metres"
                .into(),
        }),
    }
}

/// Refuse a fixed altitude that comes within the clearance anywhere, naming the worst point.
fn check_fixed(
    alt_m: f64,
    clearance_m: f64,
    s: &profile::Samples,
    terrain_m: &[f64],
    frame: &MapFrame,
) -> Result<(), Path3dError> {
    let (worst, highest) =
        terrain_m
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (i, &h)| {
                if h > best.1 {
                    (i, h)
                } else {
                    best
                }
            });
    let shortfall_m = clearance_m - (alt_m - highest);
    if shortfall_m <= 0.0 {
        return Ok(());
    }
    let (lat_deg, lon_deg) = frame.to_latlon(s.map[worst]);
    Err(Path3dError::FixedTooLow {
        alt_m,
        clearance_m,
        dist_m: s.dist_m[worst],
        east_m: s.metres[worst][0],
        north_m: s.metres[worst][1],
        lat_deg,
        lon_deg,
        terrain_m: highest,
        shortfall_m,
        needed_m: highest + clearance_m,
    })
}

impl Path3d {
    /// The samples' horizontal positions in map units (the polyline whose risk ∫ f dℓ the
    /// smooth path carries).
    pub fn map_polyline(&self) -> Vec<[f64; 2]> {
        self.points.iter().map(|p| p.map).collect()
    }

    /// Latitude and longitude (degrees) of sample `i`.
    pub fn latlon(&self, i: usize) -> (f64, f64) {
        self.frame.to_latlon(self.points[i].map)
    }

    /// The point of the smooth curve at horizontal distance `dist_m` from the start (clamped to
    /// the path).
    pub fn at(&self, dist_m: f64) -> CurvePoint {
        let dist_m = dist_m.clamp(0.0, self.horizontal_length_m);
        let k = self.curve.interval(dist_m);
        self.on_interval(k, dist_m)
    }

    /// The point of the smooth curve on interval `k` (between samples k and k + 1).
    pub fn on_interval(&self, k: usize, dist_m: f64) -> CurvePoint {
        let (a, b) = (&self.points[k], &self.points[k + 1]);
        // Consecutive samples lie on one straight segment of the 2D path.
        let u = (dist_m - a.dist_m) / (b.dist_m - a.dist_m);
        let lerp = |x: f64, y: f64| x + u * (y - x);
        let (alt_m, slope) = self.curve.eval_in(k, dist_m);
        let s_m = a.s_m + self.curve.arc_in(k, dist_m);
        CurvePoint {
            map: [lerp(a.map[0], b.map[0]), lerp(a.map[1], b.map[1])],
            east_m: lerp(a.east_m, b.east_m),
            north_m: lerp(a.north_m, b.north_m),
            alt_m,
            dist_m,
            s_m,
            t_s: s_m / self.speed_mps,
            climb_deg: slope.atan().to_degrees(),
        }
    }

    /// Where the vehicle is `t_s` seconds after the start, flying the smooth curve at the
    /// planned speed (clamped to the flight): the paper's constant-speed motion (§4.4).
    pub fn at_time(&self, t_s: f64) -> CurvePoint {
        let target = (t_s * self.speed_mps).clamp(0.0, self.length_m);
        let n = self.points.len();
        let k = match self.points.partition_point(|p| p.s_m <= target) {
            0 => 0,
            i if i >= n => n - 2,
            i => i - 1,
        };
        let (a, b) = (&self.points[k], &self.points[k + 1]);
        let want = target - a.s_m;
        // ds/dℓ = √(1 + z′²) ≥ 1: Newton from the linear guess, kept inside the interval.
        let mut x = a.dist_m + (b.dist_m - a.dist_m) * want / (b.s_m - a.s_m).max(1e-300);
        for _ in 0..8 {
            let err = self.curve.arc_in(k, x) - want;
            if err.abs() < 1e-9 {
                break;
            }
            let slope = self.curve.eval_in(k, x).1;
            x = (x - err / (1.0 + slope * slope).sqrt()).clamp(a.dist_m, b.dist_m);
        }
        self.on_interval(k, x)
    }

    /// The smooth curve's altitude interpolant (altitude against horizontal distance).
    pub fn curve(&self) -> &Pchip {
        &self.curve
    }
}

#[cfg(test)]
mod tests;
