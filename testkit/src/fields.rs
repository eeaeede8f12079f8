//! Random hazard fields of the kind a new user writes: 3–12 hazards, anisotropic and rotated,
//! rational and Gaussian, at least one on or near the start–goal chord, every number within
//! what the mission file accepts (docs/mission-file.md). Each field is a mission text, parsed
//! by `mavplan::spec`, so the planner sees exactly what `mavplan plan` would; the solver is
//! left at its defaults (64 V̄, 2000 steps, the exact terminal condition).

use std::path::Path;

use mavplan::spec::{self, MissionSpec};

use crate::rng::SplitMix64;

/// The mission text of field number `seed`: a flat-ground mission in the Zurich frame, one map
/// unit 100 m, a chord of 5–12 map units, V̄ from the chord up to 1.2–1.8 chords.
pub fn mission_text(seed: u64) -> String {
    let mut rng = SplitMix64::new(seed);
    let start = [rng.uniform(-6.0, 0.0), rng.uniform(-6.0, 0.0)];
    let (heading, chord) = (
        rng.uniform(0.0, std::f64::consts::TAU),
        rng.uniform(5.0, 12.0),
    );
    let goal = [
        start[0] + chord * heading.cos(),
        start[1] + chord * heading.sin(),
    ];
    let longest = chord * rng.uniform(1.2, 1.8);
    let count = 3 + (rng.next_u64() % 10) as usize;
    // One to three hazards sit on the chord (within a tenth of a map unit of it, some exactly
    // on it); the rest anywhere in the box around the route.
    let on_chord = 1 + (rng.next_u64() % 3) as usize;
    let (lo, hi) = (
        [start[0].min(goal[0]) - 2.0, start[1].min(goal[1]) - 2.0],
        [start[0].max(goal[0]) + 2.0, start[1].max(goal[1]) + 2.0],
    );
    let mut text = format!(
        "name = \"field-{seed}\"\n\
         [frame]\norigin = {{ lat = 47.397742, lon = 8.545594, alt_m = 488.0 }}\nunit_m = 100.0\n\
         [route]\nstart = [{}, {}]\ngoal = [{}, {}]\n\
         [limits]\npath_length = [{chord}, {longest}]\n",
        start[0], start[1], goal[0], goal[1]
    );
    for i in 0..count {
        let center = if i < on_chord {
            let t = rng.uniform(0.15, 0.85);
            let off = if rng.next_u64().is_multiple_of(2) {
                0.0
            } else {
                rng.uniform(-0.1, 0.1)
            };
            [
                start[0] + t * (goal[0] - start[0]) - off * heading.sin(),
                start[1] + t * (goal[1] - start[1]) + off * heading.cos(),
            ]
        } else {
            [rng.uniform(lo[0], hi[0]), rng.uniform(lo[1], hi[1])]
        };
        let gaussian = rng.next_u64().is_multiple_of(3);
        // Anisotropic: the two inverse squared widths up to 10× apart.
        let c = rng.uniform(0.2, 4.0);
        let d = c * rng.uniform(0.1, 1.0);
        text += &format!(
            "[[hazard]]\ncenter = [{}, {}]\na = {}\nb = {}\nc = {c}\nd = {d}\n\
             rotation_deg = {}\nshape = \"{}\"\n",
            center[0],
            center[1],
            rng.uniform(0.5, 5.0),
            rng.uniform(0.2, 2.0),
            rng.uniform(0.0, 180.0),
            if gaussian { "gaussian" } else { "rational" },
        );
    }
    text
}

/// Field number `seed` as the planner gets it from the mission file.
pub fn mission(seed: u64) -> MissionSpec {
    let text = mission_text(seed);
    spec::parse(&text, Path::new("field.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}
