//! The properties that mavplan's readers must keep on hostile input (nothing may crash
//! mavplan, hang it, or make it say "done" when it is not: docs/bad-input.md), one module per
//! reader.
//!
//! Each module has a `check(data: &[u8])` that feeds the bytes to the reader and panics when a
//! property fails; a panic inside the reader fails it too. The libFuzzer targets in
//! `fuzz/fuzz_targets/` call exactly these functions (docs/fuzzing.md), and
//! `tests/regressions/main.rs` replays the seed files and every crash input found through
//! them, so CI runs the same checks as the fuzzers, only on fewer inputs.

pub mod grid;
pub mod link;
pub mod plan;
pub mod spec;
pub mod terrain;
pub mod tin;
pub mod watch;
pub mod wpl;

/// A check: feeds the bytes to a reader and panics when a property fails.
pub type Check = fn(&[u8]);

/// The targets by name (the fuzz target's name and its folders under `fuzz/seeds/` and
/// `tests/data/fuzz/`), each with its check.
pub const TARGETS: [(&str, Check); 10] = [
    ("spec", spec::check),
    ("wpl", wpl::check),
    ("plan", plan::check),
    ("srtm", grid::check_srtm),
    ("asc", grid::check_asc),
    ("geotiff", grid::check_geotiff),
    ("tin", tin::check),
    ("link", link::check),
    ("watch", watch::check),
    ("terrain", terrain::check),
];

/// How strictly two `f32`s of a mission file must agree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zero {
    /// Equal bits (or both NaN): the format keeps the sign of zero (`.waypoints` writes `-0`).
    Signed,
    /// Equal numbers (or both NaN): the format writes −0 as `0`, as QGroundControl does in a
    /// `.plan`, and MAVLink's receivers compare numbers.
    Unsigned,
}

/// `a` and `b` are the same `f32` for a mission file: equal bits (or equal numbers, for
/// [`Zero::Unsigned`]), or both NaN (files spell every NaN `NaN` or `null`, so the payload is not
/// kept).
pub fn same_f32(a: f32, b: f32, zero: Zero) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()) || (zero == Zero::Unsigned && a == b)
}

/// `a` and `b` are the same mission item, with [`same_f32`] for the parameters and altitude.
pub fn same_item(
    a: &mavplan::mission::MissionItem,
    b: &mavplan::mission::MissionItem,
    zero: Zero,
) -> bool {
    a.command == b.command
        && a.frame == b.frame
        && a.current == b.current
        && a.autocontinue == b.autocontinue
        && a.params
            .iter()
            .zip(&b.params)
            .all(|(x, y)| same_f32(*x, *y, zero))
        && a.lat_e7 == b.lat_e7
        && a.lon_e7 == b.lon_e7
        && same_f32(a.alt_m, b.alt_m, zero)
}

/// Panics, showing both lists, unless `a` and `b` hold the same items (see [`same_item`]).
pub fn assert_same_items(
    a: &[mavplan::mission::MissionItem],
    b: &[mavplan::mission::MissionItem],
    zero: Zero,
    what: &str,
) {
    assert_eq!(a.len(), b.len(), "{what}: item count changed");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            same_item(x, y, zero),
            "{what}: item {i} changed\n{x:?}\n{y:?}"
        );
    }
}
