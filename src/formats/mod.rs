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

mod numbers;

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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

/// Replace `path` by `bytes` atomically: write a temporary file in the same folder, flush it to
/// disk, and rename it over the target.
///
/// A rename within one folder is atomic on POSIX file systems (and replaces the target on
/// Windows), so at no moment does `path` hold part of the new contents; on any error the
/// temporary file is removed and the old target, if any, is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    let tmp = write_temporary(path, bytes)?;
    rename_into_place(&tmp, path).map_err(|source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes rendered files (path, bytes) all or nothing through [`write_all_atomic`], making the
/// folder `out` first if needed.
pub fn write_files(files: &[(PathBuf, Vec<u8>)], out: &Path) -> Result<(), FormatError> {
    fs::create_dir_all(out).map_err(|source| FormatError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let refs: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, b)| (p.as_path(), b.as_slice()))
        .collect();
    write_all_atomic(&refs)
}

/// Replace several files all-or-nothing as far as a file system allows: every temporary file
/// is written and flushed before the first rename, so a failure while writing (no space, a
/// missing folder) leaves every target as it was and no temporary behind.
///
/// Renames within a folder practically never fail; if one does, the remaining temporaries are
/// removed and the error ([`FormatError::PartlyReplaced`]) lists the targets already replaced.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<(), FormatError> {
    // The temporaries are written and flushed side by side: each flush waits on the disk, and
    // the file system commits concurrent flushes together.
    let written: Vec<Result<PathBuf, FormatError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = files
            .iter()
            .map(|(path, bytes)| scope.spawn(move || write_temporary(path, bytes)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a writer thread does not panic"))
            .collect()
    });
    let mut temporaries: Vec<PathBuf> = Vec::with_capacity(files.len());
    let mut failure = None;
    for w in written {
        match w {
            Ok(tmp) => temporaries.push(tmp),
            Err(e) => failure = failure.or(Some(e)),
        }
    }
    if let Some(e) = failure {
        for tmp in &temporaries {
            let _ = fs::remove_file(tmp);
        }
        return Err(e);
    }
    let mut replaced = Vec::new();
    for (i, ((path, _), tmp)) in files.iter().zip(&temporaries).enumerate() {
        if let Err(source) = rename_only(tmp, path) {
            for rest in &temporaries[i + 1..] {
                let _ = fs::remove_file(rest);
            }
            let path = path.to_path_buf();
            return Err(if replaced.is_empty() {
                FormatError::Io { path, source }
            } else {
                FormatError::PartlyReplaced {
                    path,
                    source,
                    replaced,
                }
            });
        }
        replaced.push(path.to_path_buf());
    }
    // One flush per folder makes every rename in it durable.
    let mut folders: Vec<&Path> = files.iter().map(|(p, _)| folder_of(p)).collect();
    folders.dedup();
    for f in folders {
        sync_folder(f);
    }
    Ok(())
}

/// Distinguishes temporaries of concurrent writes from one process.
static TEMPORARY_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Write `bytes` to a fresh temporary file next to `path` and flush it to disk; return its path.
fn write_temporary(path: &Path, bytes: &[u8]) -> Result<PathBuf, FormatError> {
    let io_err = |source| FormatError::Io {
        path: path.to_path_buf(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    // Hidden, and unique per process and write, so that concurrent writers never share one.
    let n = TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{n}", std::process::id()));
    let tmp = folder.join(tmp_name);
    // create_new: never follow or clobber something that is already there.
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(io_err)?;
    let written = file.write_all(bytes).and_then(|()| file.sync_all());
    drop(file);
    if let Err(source) = written {
        let _ = fs::remove_file(&tmp);
        return Err(io_err(source));
    }
    Ok(tmp)
}

/// Rename the temporary over the target; remove the temporary if that fails. Then flush the
/// folder, so that the rename itself survives a crash (where the platform allows).
fn rename_into_place(tmp: &Path, path: &Path) -> std::io::Result<()> {
    rename_only(tmp, path)?;
    sync_folder(folder_of(path));
    Ok(())
}

/// Rename the temporary over the target; remove the temporary if that fails.
fn rename_only(tmp: &Path, path: &Path) -> std::io::Result<()> {
    fs::rename(tmp, path).inspect_err(|_| {
        let _ = fs::remove_file(tmp);
    })
}

/// The folder a file is in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(f) if !f.as_os_str().is_empty() => f,
        _ => Path::new("."),
    }
}

/// Flush a folder's entries to disk. Opening a folder for fsync works on Unix only; elsewhere
/// the renames are still atomic, just not known to be durable.
fn sync_folder(folder: &Path) {
    if let Ok(dir) = File::open(folder) {
        let _ = dir.sync_all();
    }
}
