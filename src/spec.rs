//! The mission file (DESIGN §2): TOML parsed with serde, then checked into a [`MissionSpec`]
//! whose every number is finite and in range, with all points in map units.
//!
//! Errors name the file and the key (`hazard[2].b`) and say what is wrong, so that a user
//! can mend the file without reading the code.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::geo::{Geodetic, LocalFrame, MapFrame};
use crate::mission::Vehicle;
use crate::risk::{Field, Shape, Source};
use crate::terrain::TerrainSpec;

/// A mission file that cannot be used, with the file, the key and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {key}{}{message}", file.display(), if key.is_empty() { "" } else { ": " })]
pub struct SpecError {
    /// The mission file.
    pub file: PathBuf,
    /// The key (`limits.path_length`, `hazard[1].b`), empty when the whole file is at fault.
    pub key: String,
    /// What is wrong and, where it helps, what to write instead.
    pub message: String,
}

/// `[altitude]`: how high to fly over the terrain.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AltitudeSpec {
    /// Terrain following or a fixed altitude.
    #[serde(default)]
    pub mode: AltitudeMode,
    /// Least height above the terrain, metres.
    #[serde(default = "default_clearance")]
    pub clearance_m: f64,
    /// Steepest climb or descent, degrees of flight-path angle.
    #[serde(default = "default_climb")]
    pub max_climb_deg: f64,
    /// Altitude AMSL for `mode = "fixed"`.
    pub alt_m: Option<f64>,
}

/// `altitude.mode`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AltitudeMode {
    /// The lowest profile that keeps the clearance within the climb limit.
    #[default]
    Terrain,
    /// Constant altitude AMSL.
    Fixed,
}

/// `[waypoints]`: how finely the smooth path is cut into straight legs.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaypointSpec {
    /// How far a straight leg may stray from the smooth 3D path, metres.
    #[serde(default = "default_tolerance")]
    pub tolerance_m: f64,
    /// Longest leg, metres.
    #[serde(default = "default_spacing")]
    pub max_spacing_m: f64,
}

/// `mission.frame`: the altitude frame of the uploaded items.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AltFrame {
    /// Above home (MAV_FRAME_GLOBAL_RELATIVE_ALT = 3).
    #[default]
    Relative,
    /// Above mean sea level (MAV_FRAME_GLOBAL = 0).
    Amsl,
    /// Above the terrain (MAV_FRAME_GLOBAL_TERRAIN_ALT = 10).
    Terrain,
}

/// `mission.finish`: what the vehicle does after the last waypoint.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Finish {
    /// MAV_CMD_NAV_RETURN_TO_LAUNCH.
    #[default]
    Rtl,
    /// MAV_CMD_NAV_LAND at the goal.
    Land,
    /// Nothing: the vehicle loiters or holds at the goal.
    None,
}

/// `[mission]`: how the path becomes MAVLink items.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ItemsSpec {
    /// Altitude frame of the items.
    #[serde(default)]
    pub frame: AltFrame,
    /// Takeoff altitude above home, metres (0: no takeoff item).
    #[serde(default = "default_takeoff")]
    pub takeoff_alt_m: f64,
    /// The last item.
    #[serde(default)]
    pub finish: Finish,
    /// What flies it.
    #[serde(default)]
    pub vehicle: Vehicle,
}

fn default_clearance() -> f64 {
    60.0
}
fn default_climb() -> f64 {
    12.0
}
fn default_tolerance() -> f64 {
    3.0
}
fn default_spacing() -> f64 {
    250.0
}
fn default_takeoff() -> f64 {
    30.0
}

impl Default for AltitudeSpec {
    fn default() -> Self {
        AltitudeSpec {
            mode: AltitudeMode::Terrain,
            clearance_m: default_clearance(),
            max_climb_deg: default_climb(),
            alt_m: None,
        }
    }
}
impl Default for WaypointSpec {
    fn default() -> Self {
        WaypointSpec {
            tolerance_m: default_tolerance(),
            max_spacing_m: default_spacing(),
        }
    }
}
impl Default for ItemsSpec {
    fn default() -> Self {
        ItemsSpec {
            frame: AltFrame::Relative,
            takeoff_alt_m: default_takeoff(),
            finish: Finish::Rtl,
            vehicle: Vehicle::Copter,
        }
    }
}
