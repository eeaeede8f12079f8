//! The mission file (DESIGN §2): TOML parsed with serde, then checked into a [`MissionSpec`]
//! whose every number is finite and in range, with all points in map units.
//!
//! Errors name the file and the key (`hazard[2].b`) and say what is wrong, so that a user
//! can mend the file without reading the code.

use std::path::{Path, PathBuf};

use serde::Deserialize;

mod check;
mod raw;
mod toml_error;

use crate::geo::MapFrame;
use crate::mission::Vehicle;
use crate::risk::{Field, Source};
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
    /// Where the vehicle is launched: the map's origin (`frame.origin`) or the route's start.
    #[serde(default)]
    pub home: Home,
}

/// `mission.home`: where item 0 (home) is, and what "relative" altitudes are above.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Home {
    /// `frame.origin`, at its altitude (DESIGN §2).
    #[default]
    Origin,
    /// `route.start`, on the terrain there: the vehicle takes off where the route begins.
    Start,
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
            home: Home::Origin,
            vehicle: Vehicle::Copter,
        }
    }
}

/// `[solver]`: how the V̄ sweep and each boundary problem are solved.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// How many V̄ values are enumerated over the admissible range (paper §3.5).
    #[serde(default = "default_sweep")]
    pub sweep: usize,
    /// RK4 steps along s ∈ [0, 1] for the reported extremal (its `points` − 1).
    #[serde(default = "default_steps")]
    pub steps: usize,
    /// `"exact"`: shoot until x(1) = B; `"penalty"`: the paper's ψ(1) = −k (x(1) − B).
    #[serde(default)]
    pub method: Method,
    /// The paper's terminal-penalty weight k, for `method = "penalty"`.
    #[serde(default = "default_k")]
    pub k: f64,
    /// Lattice nodes along the longer side of the box for the global initial guess.
    #[serde(default = "default_lattice")]
    pub lattice: usize,
}

/// `solver.method`: how the boundary problem of paper §3.4 is closed.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// x(1) = B exactly (shooting on ψ(0)).
    #[default]
    Exact,
    /// The paper's terminal penalty, ψ(1) = −k (x(1) − B).
    Penalty,
}

fn default_sweep() -> usize {
    64
}
fn default_steps() -> usize {
    2000
}
fn default_k() -> f64 {
    1000.0
}
fn default_lattice() -> usize {
    81
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            sweep: default_sweep(),
            steps: default_steps(),
            method: Method::Exact,
            k: default_k(),
            lattice: default_lattice(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The checked mission.

/// The admissible flight limits, in both forms the file may give them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Admissible path lengths V̄ (map units), already clipped below by the straight line.
    pub path_length: [f64; 2],
    /// Speed limits [V_min, V_max] in m/s, when the file gave them.
    pub speed_mps: Option<[f64; 2]>,
    /// Flight-time limits [T_min, T_max] in seconds, when the file gave them.
    pub time_s: Option<[f64; 2]>,
}

/// A hazard source with an optional name for summaries and maps.
#[derive(Debug, Clone, PartialEq)]
pub struct Hazard {
    /// Its field term.
    pub source: Source,
    /// As the file names it, or `hazard[i]`.
    pub name: String,
}

/// A mission file, checked: every number finite and in range, points in map units.
#[derive(Debug, Clone)]
pub struct MissionSpec {
    /// The mission's name (`name`, else the file stem).
    pub name: String,
    /// The file it came from.
    pub file: PathBuf,
    /// The map: origin (home) and metres per map unit.
    pub frame: MapFrame,
    /// Start A, map units.
    pub start: [f64; 2],
    /// Goal B, map units.
    pub goal: [f64; 2],
    /// The admissible path lengths and, when given, speed and time limits.
    pub limits: Limits,
    /// The hazard sources.
    pub hazards: Vec<Hazard>,
    /// The terrain section as written (paths relative to the file's folder).
    pub terrain: TerrainSpec,
    /// How high to fly.
    pub altitude: AltitudeSpec,
    /// How the path is cut into legs.
    pub waypoints: WaypointSpec,
    /// How the legs become MAVLink items.
    pub items: ItemsSpec,
    /// How the planner solves.
    pub solver: SolverSpec,
}

impl MissionSpec {
    /// The hazard field f = Σ fᵢ.
    pub fn field(&self) -> Field {
        Field::new(self.hazards.iter().map(|h| h.source.clone()).collect())
    }

    /// The folder relative to which the file's paths are read.
    pub fn dir(&self) -> &Path {
        self.file.parent().unwrap_or(Path::new("."))
    }

    /// The straight-line distance |B − A| in map units.
    pub fn chord(&self) -> f64 {
        (self.goal[0] - self.start[0]).hypot(self.goal[1] - self.start[1])
    }
}

/// Reads and checks a mission file.
pub fn load(path: &Path) -> Result<MissionSpec, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|e| SpecError {
        file: path.to_path_buf(),
        key: String::new(),
        message: format!("cannot read the mission file: {e}"),
    })?;
    parse(&text, path)
}

/// Parses and checks mission-file text; `path` names it in messages and anchors relative paths.
pub fn parse(text: &str, path: &Path) -> Result<MissionSpec, SpecError> {
    let err = |key: &str, message: String| SpecError {
        file: path.to_path_buf(),
        key: key.to_string(),
        message,
    };
    let raw: raw::RawFile =
        toml::from_str(text).map_err(|e| toml_error::to_spec_error(path, text, e))?;
    check::check(raw, path).map_err(|(k, m)| err(&k, m))
}
