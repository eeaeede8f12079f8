//! The paper's example (Andreev, Miller, Miller, Stepanyan 2012, eq. 2.2 and Figs. 1–3), as
//! `missions/paper-fig2.toml` flies it: four rational hazards between A = (−3, −4) and
//! B = (3, 3), V̄ ∈ [9.22, 14.56], one map unit 100 m in the [`ZURICH`](crate::ZURICH) frame.

use mavplan::risk::{Field, Shape, Source};
use mavplan::spec::{self, MissionSpec};

use crate::frame::{origin_toml, ZURICH};

/// One of the paper's hazards: c = d = 1, no rotation, rational.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hazard {
    /// Its name in `missions/paper-fig2.toml`.
    pub name: &'static str,
    /// Its centre, map units.
    pub center: [f64; 2],
    /// Its peak rate a.
    pub a: f64,
    /// Its b (the peak is a / b).
    pub b: f64,
}

/// The paper's four hazards, eq. (2.2).
pub const HAZARDS: [Hazard; 4] = [
    Hazard {
        name: "radar A",
        center: [-1.3, -1.3],
        a: 4.0,
        b: 1.0,
    },
    Hazard {
        name: "radar B",
        center: [1.9, 1.6],
        a: 2.0,
        b: 1.0,
    },
    Hazard {
        name: "threat C",
        center: [0.4, 0.1],
        a: 1.0,
        b: 1.0,
    },
    Hazard {
        name: "threat D",
        center: [0.6, 0.1],
        a: 1.0,
        b: 0.5,
    },
];

/// Σ aᵢ of the paper's hazards.
pub const TOTAL_A: f64 = HAZARDS[0].a + HAZARDS[1].a + HAZARDS[2].a + HAZARDS[3].a;

/// A, the start, map units.
pub const START: [f64; 2] = [-3.0, -4.0];
/// B, the goal, map units.
pub const GOAL: [f64; 2] = [3.0, 3.0];
/// The admissible path lengths V̄, map units.
pub const PATH_LENGTH: [f64; 2] = [9.22, 14.56];
/// Metres per map unit in the bundled mission.
pub const UNIT_M: f64 = 100.0;

/// The paper's hazard field.
pub fn field() -> Field {
    Field::new(
        HAZARDS
            .iter()
            .map(|h| Source::new(h.center, h.a, h.b, 1.0, 1.0, 0.0, Shape::Rational))
            .collect(),
    )
}

/// The hazards' names and centres, as the map's labels take them.
pub fn named_centres() -> Vec<(String, [f64; 2])> {
    HAZARDS
        .iter()
        .map(|h| (h.name.to_string(), h.center))
        .collect()
}

/// The `[frame]`, `[route]` and `[limits]` tables of the paper's mission (path length only).
pub fn route_toml() -> String {
    format!(
        "[frame]\n{}\nunit_m = {UNIT_M:?}\n[route]\nstart = {START:?}\ngoal = {GOAL:?}\n\
         [limits]\npath_length = {PATH_LENGTH:?}\n",
        origin_toml(ZURICH)
    )
}

/// `h` as a `[[hazard]]` table of a mission file.
pub fn hazard_toml(h: &Hazard) -> String {
    format!(
        "[[hazard]]\nname = \"{}\"\ncenter = {:?}\na = {:?}\nb = {:?}\n",
        h.name, h.center, h.a, h.b
    )
}

/// `missions/paper-fig2.toml`, loaded.
pub fn spec() -> MissionSpec {
    spec::load(&crate::repo().join("missions/paper-fig2.toml"))
        .expect("missions/paper-fig2.toml loads")
}
