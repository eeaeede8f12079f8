//! The mission file (docs/mission-file.md): TOML read with serde, then checked and translated
//! into each stage's own options ([`PlanInput`], [`AltitudeOptions`], [`LegLimits`],
//! [`ItemOptions`], [`TerrainSpec`]), every number finite and in range, every point in map units.
//!
//! This module is the only one that knows the file's keys. Errors name the file, the key
//! (`hazard[2].b`), its line and what is wrong, so that a user can mend the file without
//! reading the code.

use std::path::{Path, PathBuf};

mod check;
mod fence;
mod raw;
mod risk_map;

use crate::fence::{FenceOptions, LatLonE7};
use crate::geo::MapFrame;
use crate::mission::ItemOptions;
use crate::path3d::AltitudeOptions;
use crate::plan::PlanInput;
use crate::terrain::TerrainSpec;
use crate::waypoints::LegLimits;

/// A place in the mission file, counted from 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineCol {
    /// Line number.
    pub line: usize,
    /// Column, in characters.
    pub column: usize,
}

impl LineCol {
    /// The place of byte `offset` in `text`.
    pub fn of(text: &str, offset: usize) -> LineCol {
        let before = &text[..offset.min(text.len())];
        LineCol {
            line: before.matches('\n').count() + 1,
            column: before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
        }
    }
}

/// A mission file that cannot be used, with the file, the key, its place and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {}{message}", file.display(), where_(key, at))]
pub struct SpecError {
    /// The mission file.
    pub file: PathBuf,
    /// The key (`limits.path_length`, `hazard[1].b`), empty when the whole file or a place in
    /// its syntax is at fault.
    pub key: String,
    /// Where in the file, when known.
    pub at: Option<LineCol>,
    /// What is wrong and, where it helps, what to write instead.
    pub message: String,
}

/// `key (line L, column C): `, `key: `, `line L, column C: ` or nothing.
fn where_(key: &str, at: &Option<LineCol>) -> String {
    match (key.is_empty(), at) {
        (true, None) => String::new(),
        (true, Some(p)) => format!("line {}, column {}: ", p.line, p.column),
        (false, None) => format!("{key}: "),
        (false, Some(p)) => format!("{key} (line {}, column {}): ", p.line, p.column),
    }
}

/// A mission file, checked and translated: each stage's options, ready to run.
#[derive(Debug, Clone)]
pub struct MissionSpec {
    /// The mission's name (`name`, else the file stem).
    pub name: String,
    /// The file it came from.
    pub file: PathBuf,
    /// The map: origin and metres per map unit.
    pub frame: MapFrame,
    /// The hazards' names, as the file gives them or `hazard[i]`, in the order of
    /// `plan.field.sources`.
    pub hazard_names: Vec<String>,
    /// The planner's input: field, route, limits, solver.
    pub plan: PlanInput,
    /// The terrain section (paths relative to the file's folder, bumps checked).
    pub terrain: TerrainSpec,
    /// How high to fly.
    pub altitude: AltitudeOptions,
    /// How the path is cut into legs.
    pub legs: LegLimits,
    /// How the legs become MAVLink items.
    pub items: ItemOptions,
    /// The vehicle's TERRAIN_SPACING, metres (`mission.terrain_spacing_m`, ArduPilot's default
    /// 100): the grid a terrain-frame mission's legs are checked on as the vehicle flies them.
    pub terrain_spacing_m: u16,
    /// `[fence]`: the zones to make and the user's own; `None`: no fence.
    pub fence: Option<FenceOptions>,
    /// `[[rally]]` and `fence.rally_pick`: the rally points.
    pub rally: RallySpec,
}

/// The rally points of a mission file: the user's (altitude `None`: the clearance over the
/// terrain there, decided when the terrain is loaded) and how many to pick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RallySpec {
    /// `[[rally]]`: position and altitude above home, metres.
    pub points: Vec<(LatLonE7, Option<f64>)>,
    /// `fence.rally_pick`: how many low-risk points to pick near the route.
    pub pick: usize,
    /// `fence.rally_reach_m`: how far from the route a picked point may be.
    pub reach_m: f64,
}

impl MissionSpec {
    /// The folder relative to which the file's paths are read.
    pub fn dir(&self) -> &Path {
        self.file.parent().unwrap_or(Path::new("."))
    }
}

/// Reads and checks a mission file.
pub fn load(path: &Path) -> Result<MissionSpec, SpecError> {
    let text = std::fs::read_to_string(path).map_err(|e| SpecError {
        file: path.to_path_buf(),
        key: String::new(),
        at: None,
        message: format!("cannot read the mission file: {e}"),
    })?;
    parse(&text, path)
}

/// Parses and checks mission-file text; `path` names it in messages and anchors relative paths.
pub fn parse(text: &str, path: &Path) -> Result<MissionSpec, SpecError> {
    let raw = read(text).map_err(|(key, at, message)| SpecError {
        file: path.to_path_buf(),
        key,
        at,
        message,
    })?;
    check::check(raw, path).map_err(|e| SpecError {
        file: path.to_path_buf(),
        key: e.key,
        at: e.span.map(|s| LineCol::of(text, s.start)),
        message: e.message,
    })
}

/// The TOML as written: serde_path_to_error names the key of a value of the wrong kind, toml's
/// span gives its place; a syntax error has only its place.
fn read(text: &str) -> Result<raw::RawFile, (String, Option<LineCol>, String)> {
    let at = |e: &toml::de::Error| e.span().map(|s| LineCol::of(text, s.start));
    let de =
        toml::Deserializer::parse(text).map_err(|e| (String::new(), at(&e), plain(e.message())))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = dotted(e.path());
        let inner = e.into_inner();
        (key, at(&inner), plain(inner.message()))
    })
}

/// The path as the file writes it (`hazard[2].b`), without the segments that `toml::Spanned`
/// adds inside a value.
fn dotted(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut key = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => key.push_str(&format!("[{index}]")),
            Segment::Map { key: k } if k.starts_with("$__serde_spanned_private") => {}
            Segment::Map { key: k } => {
                if !key.is_empty() {
                    key.push('.');
                }
                key.push_str(k);
            }
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    key
}

/// serde's words for a user: numbers, not `f64`; a point's two forms, not the enum's name.
fn plain(message: &str) -> String {
    let message = message.trim();
    if message.starts_with("data did not match any variant of untagged enum RawPoint") {
        return "a point must be [east, north] in map units or { lat = .., lon = .. }".into();
    }
    message
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a whole number")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::risk::FarFieldMode;

    const ROUTE: &str = "[frame]\norigin = { lat = 47.4, lon = 8.5, alt_m = 488.0 }\n\
        unit_m = 100.0\n[route]\nstart = [-3.0, -4.0]\ngoal = [3.0, 3.0]\n\
        [limits]\npath_length = [9.22, 14.56]\n";

    fn far_field(solver: &str) -> Result<FarFieldMode, SpecError> {
        let text = format!("{ROUTE}{solver}");
        parse(&text, Path::new("m.toml")).map(|s| s.plan.solver.far_field)
    }

    #[test]
    fn solver_far_field_is_read_and_a_bad_value_refused_with_its_key_and_line() {
        assert_eq!(far_field("").unwrap(), FarFieldMode::Auto);
        assert_eq!(
            far_field("[solver]\nsweep = 8\n").unwrap(),
            FarFieldMode::Auto
        );
        for (word, mode) in [
            ("auto", FarFieldMode::Auto),
            ("exact", FarFieldMode::Exact),
            ("approximate", FarFieldMode::Approximate),
        ] {
            let solver = format!("[solver]\nfar_field = \"{word}\"\n");
            assert_eq!(far_field(&solver).unwrap(), mode);
        }
        let e = far_field("[solver]\nfar_field = \"spline\"\n").unwrap_err();
        assert_eq!(e.key, "solver.far_field");
        assert_eq!(e.at.map(|a| a.line), Some(10), "{e:?}");
        assert!(
            e.message.contains("spline") && e.message.contains("approximate"),
            "{}",
            e.message
        );
        let e = far_field("[solver]\nfar_field = 1\n").unwrap_err();
        assert_eq!(e.key, "solver.far_field");
    }
}
