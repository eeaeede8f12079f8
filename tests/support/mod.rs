//! Shared helpers for the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The Python with pymavlink that `test.sh` prepared (`MAVPLAN_PYTHON`), else the repository's
/// `.venv`.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("MAVPLAN_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = repo().join(".venv/bin/python");
    assert!(
        venv.exists(),
        "no Python with pymavlink: run ./test.sh, which makes .venv"
    );
    venv
}

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the `mavplan` binary with `args` in `dir`: its exit code, standard output and error.
pub fn mavplan(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mavplan"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}
