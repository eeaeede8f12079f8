//! Shared support for mavplan's integration tests, benchmarks and fuzz targets, so that each
//! fixture and helper exists once: the Zurich frame and the paper's example, sample missions, random hazard fields,
//! DEM files written from known functions, the scale inputs, the Python with pymavlink and the
//! mock vehicle on it, MAVProxy between the mock and mavplan, criterion's per-run samples, the hostile-input checks that the fuzz
//! targets and `tests/regressions/main.rs` share, and models of how Mission Planner and
//! QGroundControl read mission files.
//!
//! It depends on mavplan itself (the tests' dev-dependency cycle is allowed), so its types are
//! the ones the integration tests see; the library's own unit tests cannot use it.

pub mod checks;
pub mod dem;
pub mod extremals;
pub mod fields;
pub mod frame;
pub mod ground_stations;
pub mod mavproxy;
pub mod missions;
pub mod mock;
pub mod paper;
pub mod python;
pub mod raster;
pub mod relief;
pub mod rng;
pub mod samples;
pub mod scale;

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Command;

pub use frame::{map_frame, origin_toml, zurich, ZURICH};
pub use missions::assert_same_items;
pub use python::{python, python_json, python_output};

/// The repository root (the folder above this crate).
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the testkit lives in the repository")
        .to_path_buf()
}

/// Runs the program `bin` with `args` in `dir`: its exit code (-1 when killed by a signal),
/// standard output and standard error. Integration tests pass `env!("CARGO_BIN_EXE_mavplan")`,
/// which only they know.
pub fn run(bin: impl AsRef<OsStr>, args: &[&str], dir: &Path) -> (i32, String, String) {
    let bin = bin.as_ref();
    let out = Command::new(bin)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", Path::new(bin).display()));
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}
