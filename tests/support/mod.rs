//! Shared helpers for the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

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
