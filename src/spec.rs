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
// The file as written.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: Option<String>,
    frame: RawFrame,
    route: RawRoute,
    limits: RawLimits,
    #[serde(default)]
    hazard: Vec<RawHazard>,
    #[serde(default)]
    terrain: TerrainSpec,
    #[serde(default)]
    altitude: AltitudeSpec,
    #[serde(default)]
    waypoints: WaypointSpec,
    #[serde(default)]
    mission: ItemsSpec,
    #[serde(default)]
    solver: SolverSpec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFrame {
    origin: RawOrigin,
    #[serde(default = "one")]
    unit_m: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOrigin {
    lat: f64,
    lon: f64,
    alt_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoute {
    start: RawPoint,
    goal: RawPoint,
}

/// A route point: `[east, north]` in map units, or `{ lat = .., lon = .. }`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawPoint {
    Map([f64; 2]),
    Geo(RawLatLon),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLatLon {
    lat: f64,
    lon: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLimits {
    path_length: Option<[f64; 2]>,
    speed_mps: Option<[f64; 2]>,
    time_s: Option<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHazard {
    center: RawPoint,
    a: f64,
    #[serde(default = "one")]
    b: f64,
    #[serde(default = "one")]
    c: f64,
    #[serde(default = "one")]
    d: f64,
    #[serde(default)]
    rotation_deg: f64,
    #[serde(default)]
    shape: Shape,
    name: Option<String>,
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
    let raw: RawFile = toml::from_str(text).map_err(|e| toml_error(path, text, e))?;
    check(raw, path).map_err(|(k, m)| err(&k, m))
}

fn toml_error(path: &Path, text: &str, e: toml::de::Error) -> SpecError {
    let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((0, 0));
    let mut message = e
        .message()
        .trim()
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a whole number");
    if message.starts_with("data did not match any variant of untagged enum RawPoint") {
        message = "a point must be [east, north] in map units or { lat = .., lon = .. }".into();
    }
    let key = match (line, e.span()) {
        (0, _) | (_, None) => String::new(),
        (_, Some(span)) => match key_at(text, span.start) {
            Some(k) => format!("{k} (line {line}, column {col})"),
            None => format!("line {line}, column {col}"),
        },
    };
    SpecError {
        file: path.to_path_buf(),
        key,
        message,
    }
}

/// The dotted key at a byte offset: the table header above it (`hazard[2]` for the third
/// `[[hazard]]`) and the bare key written there, when it is one.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let before = &text[..offset.min(text.len())];
    let mut table = String::new();
    let mut arrays: std::collections::HashMap<String, usize> = Default::default();
    for l in before.lines() {
        let t = l.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let n = arrays.entry(name.clone()).or_insert(0);
            table = format!("{name}[{n}]");
            *n += 1;
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    let bare = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    let rest = &text[offset.min(text.len())..];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let here: String = match before[line_start..].split_once('=') {
        // The error is in a value: the key is the one this line assigns.
        Some((k, _)) if k.trim().chars().all(bare) => k.trim().to_string(),
        _ if rest.trim_start_matches(bare).trim_start().starts_with('=') => {
            rest.chars().take_while(|&c| bare(c)).collect()
        }
        _ => String::new(),
    };
    match (table.is_empty(), here.is_empty()) {
        (true, true) => None,
        (true, false) => Some(here),
        (false, true) => Some(table),
        (false, false) => Some(format!("{table}.{here}")),
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

type Check<T> = Result<T, (String, String)>;

fn finite(key: &str, v: f64) -> Check<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err((key.into(), format!("must be a finite number, not {v}")))
    }
}

fn positive(key: &str, v: f64) -> Check<f64> {
    if finite(key, v)? > 0.0 {
        Ok(v)
    } else {
        Err((key.into(), format!("must be greater than 0, not {v}")))
    }
}

fn non_negative(key: &str, v: f64) -> Check<f64> {
    if finite(key, v)? >= 0.0 {
        Ok(v)
    } else {
        Err((key.into(), format!("must be 0 or more, not {v}")))
    }
}

fn range(key: &str, r: [f64; 2]) -> Check<[f64; 2]> {
    let lo = positive(&format!("{key}[0]"), r[0])?;
    let hi = positive(&format!("{key}[1]"), r[1])?;
    if lo > hi {
        return Err((
            key.into(),
            format!("is empty: the lower bound {lo} is above the upper bound {hi}"),
        ));
    }
    Ok([lo, hi])
}

fn check(raw: RawFile, path: &Path) -> Check<MissionSpec> {
    let o = &raw.frame.origin;
    let lat = finite("frame.origin.lat", o.lat)?;
    let lon = finite("frame.origin.lon", o.lon)?;
    if !(-90.0..=90.0).contains(&lat) {
        return Err((
            "frame.origin.lat".into(),
            format!("latitude {lat} is outside -90..90 degrees"),
        ));
    }
    if !(-180.0..=180.0).contains(&lon) {
        return Err((
            "frame.origin.lon".into(),
            format!("longitude {lon} is outside -180..180 degrees"),
        ));
    }
    if lat.abs() > 89.0 {
        return Err((
            "frame.origin.lat".into(),
            format!("latitude {lat} is too close to a pole for a local map"),
        ));
    }
    let alt = finite("frame.origin.alt_m", o.alt_m)?;
    let unit_m = positive("frame.unit_m", raw.frame.unit_m)?;
    let frame = MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: lat,
            lon_deg: lon,
            alt_m: alt,
        }),
        unit_m,
    };

    let point = |key: &str, p: &RawPoint| -> Check<[f64; 2]> {
        match p {
            RawPoint::Map(xy) => Ok([
                finite(&format!("{key}[0]"), xy[0])?,
                finite(&format!("{key}[1]"), xy[1])?,
            ]),
            RawPoint::Geo(g) => {
                let la = finite(&format!("{key}.lat"), g.lat)?;
                let lo = finite(&format!("{key}.lon"), g.lon)?;
                if !(-90.0..=90.0).contains(&la) {
                    return Err((
                        format!("{key}.lat"),
                        format!("latitude {la} is outside -90..90 degrees"),
                    ));
                }
                if !(-180.0..=180.0).contains(&lo) {
                    return Err((
                        format!("{key}.lon"),
                        format!("longitude {lo} is outside -180..180 degrees"),
                    ));
                }
                let xy = frame.from_latlon(la, lo);
                if xy[0].hypot(xy[1]) * unit_m > 500_000.0 {
                    return Err((
                        key.into(),
                        format!(
                            "lies {:.0} km from the origin; a local map holds 500 km at most",
                            xy[0].hypot(xy[1]) * unit_m / 1000.0
                        ),
                    ));
                }
                Ok(xy)
            }
        }
    };
    let start = point("route.start", &raw.route.start)?;
    let goal = point("route.goal", &raw.route.goal)?;
    let chord = (goal[0] - start[0]).hypot(goal[1] - start[1]);
    if chord <= 1e-9 * (1.0 + start[0].abs().max(start[1].abs())) {
        return Err((
            "route.goal".into(),
            "is the same point as route.start; give two different points".into(),
        ));
    }

    let l = &raw.limits;
    let (lengths, speed_mps, time_s) = match (l.path_length, l.speed_mps, l.time_s) {
        (Some(pl), v, None) => {
            let v = v.map(|v| range("limits.speed_mps", v)).transpose()?;
            (range("limits.path_length", pl)?, v, None)
        }
        (None, Some(v), Some(t)) => {
            let v = range("limits.speed_mps", v)?;
            let t = range("limits.time_s", t)?;
            // Every V̄ = V·T with V, T in range is admissible (paper §3.6 recovers T*, V from it).
            let lengths = [v[0] * t[0] / unit_m, v[1] * t[1] / unit_m];
            if !lengths[1].is_finite() {
                return Err(("limits".into(), format!("speed_mps[1] · time_s[1] / frame.unit_m = {} · {} / {unit_m} overflows: no path is that long; give physical limits", v[1], t[1])));
            }
            (lengths, Some(v), Some(t))
        }
        (Some(_), _, Some(_)) => return Err(("limits.time_s".into(), "goes with speed_mps instead of path_length: give path_length (and optionally speed_mps), or speed_mps and time_s".into())),
        (None, Some(_), None) => return Err(("limits.time_s".into(), "is missing: speed_mps needs time_s (or give path_length)".into())),
        (None, None, Some(_)) => return Err(("limits.speed_mps".into(), "is missing: time_s needs speed_mps".into())),
        (None, None, None) => return Err(("limits".into(), "give path_length = [min, max] (map units), or speed_mps = [min, max] and time_s = [min, max]".into())),
    };
    if lengths[1] < chord {
        let what = if time_s.is_some() {
            "V_max · T_max"
        } else {
            "the longest admissible path"
        };
        return Err(("limits".into(), format!("{what} ({:.4} map units) is shorter than the straight line from start to goal ({chord:.4}): no path can reach the goal", lengths[1])));
    }
    let path_length = [lengths[0].max(chord), lengths[1]];

    let mut hazards = Vec::with_capacity(raw.hazard.len());
    for (i, h) in raw.hazard.iter().enumerate() {
        let k = |f: &str| format!("hazard[{i}].{f}");
        let center = point(&k("center"), &h.center)?;
        let a = non_negative(&k("a"), h.a)?;
        let b = match h.shape {
            Shape::Rational => positive(&k("b"), h.b)?,
            Shape::Gaussian => finite(&k("b"), h.b)?,
        };
        let c = non_negative(&k("c"), h.c)?;
        let d = non_negative(&k("d"), h.d)?;
        let rot = finite(&k("rotation_deg"), h.rotation_deg)?;
        let name = h.name.clone().unwrap_or_else(|| format!("hazard[{i}]"));
        hazards.push(Hazard {
            source: Source::new(center, a, b, c, d, rot, h.shape),
            name,
        });
    }
    // A huge a over a tiny b makes the field (or its curvature, ~a / b³) overflow at the
    // centre; the planner would then answer NaN. Each term peaks at its centre.
    let mut peaks = [0.0f64; 4];
    for (i, h) in hazards.iter().enumerate() {
        let s = &h.source;
        let j = s.jet(s.center);
        // g''(0), which multiplies ∇q ⊗ ∇q next to the centre.
        let g2 = match s.shape {
            Shape::Rational => 2.0 * (s.a / s.b) / s.b / s.b,
            Shape::Gaussian => 0.25 * s.a,
        };
        let at_centre = [j.f, j.hess[0], j.hess[1], j.hess[2]];
        if !(g2.is_finite() && at_centre.iter().all(|v| v.is_finite())) {
            return Err((
                format!("hazard[{i}]"),
                format!(
                    "a = {}, b = {}, c = {}, d = {} make the hazard's value or curvature at its \
                     centre overflow a 64-bit number; use a smaller a or a larger b",
                    s.a, s.b, s.c, s.d
                ),
            ));
        }
        for (p, v) in peaks.iter_mut().zip(at_centre) {
            *p += v.abs();
        }
    }
    if !peaks.iter().all(|p| p.is_finite()) {
        return Err((
            "hazard".into(),
            "the hazards' peaks add up to more than a 64-bit number holds; use smaller a".into(),
        ));
    }
    for (i, b) in raw.terrain.bump.iter().enumerate() {
        let k = |f: &str| format!("terrain.bump[{i}].{f}");
        finite(&k("center[0]"), b.center[0])?;
        finite(&k("center[1]"), b.center[1])?;
        finite(&k("a"), b.a)?;
        if b.shape == Shape::Rational {
            positive(&k("b"), b.b)?;
        }
        non_negative(&k("c"), b.c)?;
        non_negative(&k("d"), b.d)?;
        finite(&k("rotation_deg"), b.rotation_deg)?;
    }

    let alt = &raw.altitude;
    non_negative("altitude.clearance_m", alt.clearance_m)?;
    let climb = positive("altitude.max_climb_deg", alt.max_climb_deg)?;
    if climb >= 90.0 {
        return Err((
            "altitude.max_climb_deg".into(),
            format!("must be below 90 degrees, not {climb}"),
        ));
    }
    match (alt.mode, alt.alt_m) {
        (AltitudeMode::Fixed, None) => {
            return Err((
                "altitude.alt_m".into(),
                "is required with mode = \"fixed\" (altitude AMSL in metres)".into(),
            ))
        }
        (_, Some(a)) => {
            finite("altitude.alt_m", a)?;
        }
        _ => {}
    }
    let wp = &raw.waypoints;
    let tol = positive("waypoints.tolerance_m", wp.tolerance_m)?;
    let spacing = positive("waypoints.max_spacing_m", wp.max_spacing_m)?;
    if spacing < tol {
        return Err((
            "waypoints.max_spacing_m".into(),
            format!("({spacing} m) must not be shorter than waypoints.tolerance_m ({tol} m)"),
        ));
    }
    non_negative("mission.takeoff_alt_m", raw.mission.takeoff_alt_m)?;

    let s = &raw.solver;
    if s.sweep == 0 {
        return Err((
            "solver.sweep".into(),
            "must be at least 1 (how many V̄ values to try)".into(),
        ));
    }
    if s.sweep > 4096 {
        return Err((
            "solver.sweep".into(),
            format!("{} is more V̄ values than useful; use at most 4096", s.sweep),
        ));
    }
    if !(64..=200_000).contains(&s.steps) {
        return Err((
            "solver.steps".into(),
            format!("must be between 64 and 200000, not {}", s.steps),
        ));
    }
    if !(11..=801).contains(&s.lattice) {
        return Err((
            "solver.lattice".into(),
            format!("must be between 11 and 801, not {}", s.lattice),
        ));
    }
    positive("solver.k", s.k)?;

    let name = match &raw.name {
        Some(n) if n.trim().is_empty() => return Err(("name".into(), "must not be empty".into())),
        Some(n) if n.contains(['/', '\\', '\0']) => {
            return Err((
                "name".into(),
                format!("{n:?} is used in file names and must not contain / or \\"),
            ))
        }
        Some(n) => n.clone(),
        None => path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "mission".into()),
    };
    Ok(MissionSpec {
        name,
        file: path.to_path_buf(),
        frame,
        start,
        goal,
        limits: Limits {
            path_length,
            speed_mps,
            time_s,
        },
        hazards,
        terrain: raw.terrain,
        altitude: raw.altitude,
        waypoints: raw.waypoints,
        items: raw.mission,
        solver: raw.solver,
    })
}
