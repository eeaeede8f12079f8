//! The mission file as written: serde structs that mirror the TOML, before any check.

use serde::Deserialize;

use super::{AltitudeSpec, ItemsSpec, SolverSpec, WaypointSpec};
use crate::risk::Shape;
use crate::terrain::TerrainSpec;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFile {
    pub(super) name: Option<String>,
    pub(super) frame: RawFrame,
    pub(super) route: RawRoute,
    pub(super) limits: RawLimits,
    #[serde(default)]
    pub(super) hazard: Vec<RawHazard>,
    #[serde(default)]
    pub(super) terrain: TerrainSpec,
    #[serde(default)]
    pub(super) altitude: AltitudeSpec,
    #[serde(default)]
    pub(super) waypoints: WaypointSpec,
    #[serde(default)]
    pub(super) mission: ItemsSpec,
    #[serde(default)]
    pub(super) solver: SolverSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFrame {
    pub(super) origin: RawOrigin,
    #[serde(default = "one")]
    pub(super) unit_m: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawOrigin {
    pub(super) lat: f64,
    pub(super) lon: f64,
    pub(super) alt_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRoute {
    pub(super) start: RawPoint,
    pub(super) goal: RawPoint,
}

/// A route point: `[east, north]` in map units, or `{ lat = .., lon = .. }`.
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
    pub(super) path_length: Option<[f64; 2]>,
    pub(super) speed_mps: Option<[f64; 2]>,
    pub(super) time_s: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawHazard {
    pub(super) center: RawPoint,
    pub(super) a: f64,
    #[serde(default = "one")]
    pub(super) b: f64,
    #[serde(default = "one")]
    pub(super) c: f64,
    #[serde(default = "one")]
    pub(super) d: f64,
    #[serde(default)]
    pub(super) rotation_deg: f64,
    #[serde(default)]
    pub(super) shape: Shape,
    pub(super) name: Option<String>,
}
