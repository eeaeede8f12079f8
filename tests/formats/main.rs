//! Mission files against independent readers and writers: pymavlink's `mavwp` for
//! `.waypoints`, Python's `json` for `.plan` and GeoJSON, plus malformed input and atomic writes.

mod atomic;
mod geojson;
mod geojson_fence;
mod plan;
mod plan_fence;
mod qgc_model;
mod waypoints;

use std::fs;
use std::path::Path;

use mavplan_testkit::assert_same_items;
use mavplan_testkit::missions::awkward;
use serde_json::Value;

/// What the repository's Python script `tests/py/SCRIPT` printed, as JSON.
pub(crate) fn python(script: &str, args: &[&str]) -> Value {
    mavplan_testkit::python_json(&format!("tests/py/{script}"), args)
}

pub(crate) fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

pub(crate) fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}
