//! The Zurich frame that most fixtures plan in: the paper's example flown near Zurich, and
//! the home of the mock vehicle and of the sample missions.

use mavplan::geo::{Geodetic, LocalFrame, MapFrame};

/// The origin of the bundled missions and of most fixtures: near Zurich, 488 m AMSL.
pub const ZURICH: Geodetic = Geodetic {
    lat_deg: 47.397742,
    lon_deg: 8.545594,
    alt_m: 488.0,
};

/// The map with origin `origin` and `unit_m` metres per map unit.
pub fn map_frame(origin: Geodetic, unit_m: f64) -> MapFrame {
    MapFrame {
        local: LocalFrame::new(origin),
        unit_m,
    }
}

/// The map at [`ZURICH`] with `unit_m` metres per map unit.
pub fn zurich(unit_m: f64) -> MapFrame {
    map_frame(ZURICH, unit_m)
}

/// `origin` as a mission file's `[frame]` writes it:
/// `origin = { lat = …, lon = …, alt_m = … }`.
pub fn origin_toml(origin: Geodetic) -> String {
    format!(
        "origin = {{ lat = {:?}, lon = {:?}, alt_m = {:?} }}",
        origin.lat_deg, origin.lon_deg, origin.alt_m
    )
}
