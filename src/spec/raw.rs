//! The mission file as written: serde structs that mirror the TOML, before any check. Every
//! value that a check can refuse is [`Spanned`], so that its refusal names the line; a key the
//! file may leave out is an `Option`, and its default is the stage's own (see `check`).

use std::path::PathBuf;

use serde::Deserialize;
use toml::Spanned;

use crate::fence::ZoneShape;
use crate::mission::{AltFrame, Finish, Home, Vehicle};
use crate::path3d::AltitudeMode;
use crate::risk::{FarFieldMode, Outside, Shape};

/// A checked number: its value and where it stands.
pub(super) type Num = Spanned<f64>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub(super) name: Option<Spanned<String>>,
    pub(super) frame: Spanned<RawFrame>,
    pub(super) route: Spanned<RawRoute>,
    pub(super) limits: Spanned<RawLimits>,
    #[serde(default)]
    pub(super) hazard: Vec<Spanned<RawSource>>,
    #[serde(default)]
    pub(super) risk_map: Vec<Spanned<RawRiskMap>>,
    pub(super) terrain: Option<Spanned<RawTerrain>>,
    pub(super) altitude: Option<Spanned<RawAltitude>>,
    pub(super) waypoints: Option<Spanned<RawWaypoints>>,
    pub(super) mission: Option<Spanned<RawMission>>,
    pub(super) solver: Option<Spanned<RawSolver>>,
    pub(super) fence: Option<Spanned<RawFence>>,
    #[serde(default)]
    pub(super) rally: Vec<Spanned<RawRally>>,
}

/// `[fence]`: the geofence (docs/mission-file.md).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFence {
    pub(super) level: Option<Num>,
    pub(super) zones: Option<ZoneShape>,
    pub(super) margin_m: Option<Num>,
    pub(super) max_vertices: Option<Spanned<usize>>,
    pub(super) inclusion_buffer_m: Option<Num>,
    pub(super) return_point: Option<Spanned<RawPoint>>,
    #[serde(default)]
    pub(super) polygon: Vec<Spanned<RawFencePolygon>>,
    #[serde(default)]
    pub(super) circle: Vec<Spanned<RawFenceCircle>>,
    pub(super) rally_pick: Option<Spanned<usize>>,
    pub(super) rally_reach_m: Option<Num>,
}

/// `[[fence.polygon]]`: the user's polygon.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFencePolygon {
    #[serde(default)]
    pub(super) inclusion: bool,
    pub(super) points: Vec<Spanned<RawPoint>>,
}

/// `[[fence.circle]]`: the user's circle.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFenceCircle {
    #[serde(default)]
    pub(super) inclusion: bool,
    pub(super) center: Spanned<RawPoint>,
    pub(super) radius_m: Num,
}

/// `[[rally]]`: a rally point, its altitude above home (default: the clearance over the terrain).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRally {
    pub(super) at: Spanned<RawPoint>,
    pub(super) alt_m: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFrame {
    pub(super) origin: RawOrigin,
    pub(super) unit_m: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOrigin {
    pub(super) lat: Num,
    pub(super) lon: Num,
    pub(super) alt_m: Num,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRoute {
    pub(super) start: Spanned<RawPoint>,
    pub(super) goal: Spanned<RawPoint>,
}

/// A point: `[east, north]` in map units, or `{ lat = .., lon = .. }`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(super) enum RawPoint {
    Map([f64; 2]),
    Geo(RawLatLon),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLatLon {
    pub(super) lat: f64,
    pub(super) lon: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLimits {
    pub(super) path_length: Option<Spanned<[f64; 2]>>,
    pub(super) speed_mps: Option<Spanned<[f64; 2]>>,
    pub(super) time_s: Option<Spanned<[f64; 2]>>,
}

/// A `[[hazard]]` or a `[[terrain.bump]]`: both are terms a / (b + c u² + d v²) or
/// a exp(−(c u² + d v²)/2) (paper §1.1); only a hazard has a name.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSource {
    pub(super) center: Spanned<RawPoint>,
    pub(super) a: Num,
    pub(super) b: Option<Num>,
    pub(super) c: Option<Num>,
    pub(super) d: Option<Num>,
    pub(super) rotation_deg: Option<Num>,
    #[serde(default)]
    pub(super) shape: Shape,
    pub(super) name: Option<Spanned<String>>,
}

/// A `[[risk_map]]`: a raster of hazard rates (docs/mission-file.md).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRiskMap {
    pub(super) file: Spanned<PathBuf>,
    pub(super) scale: Num,
    pub(super) smoothing_m: Option<Num>,
    pub(super) outside: Option<Outside>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawTerrain {
    pub(super) file: Option<PathBuf>,
    #[serde(default)]
    pub(super) files: Vec<PathBuf>,
    #[serde(default)]
    pub(super) bump: Vec<Spanned<RawSource>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawAltitude {
    pub(super) mode: Option<AltitudeMode>,
    pub(super) clearance_m: Option<Num>,
    pub(super) max_climb_deg: Option<Num>,
    pub(super) alt_m: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWaypoints {
    pub(super) tolerance_m: Option<Num>,
    pub(super) max_spacing_m: Option<Num>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMission {
    pub(super) frame: Option<AltFrame>,
    pub(super) takeoff_alt_m: Option<Num>,
    pub(super) finish: Option<Finish>,
    pub(super) vehicle: Option<Vehicle>,
    pub(super) home: Option<Home>,
    pub(super) terrain_spacing_m: Option<Spanned<usize>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSolver {
    pub(super) sweep: Option<Spanned<usize>>,
    pub(super) steps: Option<Spanned<usize>>,
    pub(super) method: Option<Method>,
    pub(super) k: Option<Num>,
    pub(super) lattice: Option<Spanned<usize>>,
    pub(super) far_field: Option<FarFieldMode>,
}

/// `solver.method`: how the boundary problem of paper §3.4 is closed.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub(super) enum Method {
    /// x(1) = B exactly (shooting on ψ(0)).
    Exact,
    /// The paper's terminal penalty, ψ(1) = −k (x(1) − B).
    Penalty,
}
