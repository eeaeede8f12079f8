//! Mission files: `.waypoints` ([`wpl`]), QGroundControl `.plan` ([`qgc`]) and GeoJSON
//! ([`geojson`]), and the atomic writes that put them on disk.
//!
//! Every format is a pair of plain functions between text and data (`to_string` / `parse`), plus
//! `read` / `write` that add the file and name it in errors. Files are only ever replaced whole:
//! [`write_atomic`] writes a temporary file in the target's folder and renames it over the target,
//! so a reader (or a crash) sees either the old file or the new one, never half of one.

pub mod control;
pub mod flown;
pub mod geojson;
pub mod qgc;
pub mod svg;
pub mod wpl;

mod atomic;
mod numbers;

pub use atomic::{write_all_atomic, write_atomic, write_files, Staging};

use std::fs;
use std::path::{Path, PathBuf};

use crate::mission::Mission;

/// What went wrong reading or writing a mission file; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file system refused (missing folder, no space, permission, ...).
    #[error("{}: {source}", path.display())]
    Io {
        /// The file that was being read or written.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A `.waypoints` file is malformed.
    #[error("{}: {source}", path.display())]
    Waypoints {
        /// The file.
        path: PathBuf,
        /// The line and what is wrong with it.
        source: wpl::WplError,
    },
    /// A `.plan` file is malformed, or a mission cannot be written as one.
    #[error("{}: {source}", path.display())]
    Plan {
        /// The file.
        path: PathBuf,
        /// The JSON path and what is wrong there.
        source: qgc::QgcError,
    },
    /// The GeoJSON input cannot be written (a non-finite or out-of-range coordinate).
    #[error("{}: {source}", path.display())]
    GeoJson {
        /// The file.
        path: PathBuf,
        /// What is wrong with the input.
        source: geojson::GeoJsonError,
    },
    /// A picture cannot be drawn from its input (a NaN, an empty path).
    #[error("{}: {source}", path.display())]
    Svg {
        /// The file.
        path: PathBuf,
        /// What is wrong with the input.
        source: svg::SvgError,
    },
    /// The file's extension says nothing about its format.
    #[error("{}: unknown mission file type: expected .waypoints (or a MAVProxy .txt) or .plan", path.display())]
    UnknownExtension {
        /// The file.
        path: PathBuf,
    },
    /// Some files of an all-or-nothing write were already replaced when a later rename failed.
    #[error(
        "{}: {source}; already replaced: {}; not written: the rest",
        path.display(),
        replaced.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    PartlyReplaced {
        /// The file whose rename failed.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
        /// The targets that already hold their new contents.
        replaced: Vec<PathBuf>,
    },
}

/// Read a mission from a `.waypoints` (also MAVProxy's `.txt`) or `.plan` file, chosen by the
/// extension.
///
/// A `.waypoints` file says nothing about the vehicle, so its mission gets the default
/// ([`crate::mission::Vehicle::Copter`]); a `.plan` file's `vehicleType` decides.
pub fn read_mission(path: &Path) -> Result<Mission, FormatError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("waypoints") || e.eq_ignore_ascii_case("txt") => {
            Ok(Mission::new(Default::default(), wpl::read(path)?))
        }
        Some(e) if e.eq_ignore_ascii_case("plan") => qgc::read(path),
        _ => Err(FormatError::UnknownExtension {
            path: path.to_path_buf(),
        }),
    }
}

/// Read a whole text file, naming it in the error.
pub(crate) fn read_text(path: &Path) -> Result<String, FormatError> {
    fs::read_to_string(path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })
}
