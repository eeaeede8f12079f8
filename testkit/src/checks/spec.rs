//! The mission-file parser, `mavplan::spec::parse`: any text gives `Ok` or `Err`, never a
//! panic; an error names the file; an `Ok` mission holds only finite numbers that keep the
//! invariants the planner relies on (a non-empty length range at or above the chord, positive
//! widths and offsets, a hazard field that is finite where the planner starts to look at it).

use std::path::Path;

use mavplan::plan::pmp::Terminal;
use mavplan::risk::Shape;
use mavplan::spec::{self, MissionSpec};

/// The file name the fuzzed text is parsed as.
pub const FILE: &str = "fuzz.toml";

/// Parse `data` (as UTF-8, invalid bytes replaced) as a mission file and check the outcome.
pub fn check(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    match spec::parse(&text, Path::new(FILE)) {
        Ok(m) => check_mission(&m),
        Err(e) => {
            let shown = e.to_string();
            assert!(
                shown.starts_with(FILE),
                "the error does not name the file: {shown}"
            );
            assert!(
                !e.message.trim().is_empty(),
                "an error without a message: {shown}"
            );
        }
    }
}

fn finite(what: &str, v: f64) {
    assert!(v.is_finite(), "the parsed mission has {what} = {v}");
}

fn finite_all(what: &str, vs: &[f64]) {
    for (i, v) in vs.iter().enumerate() {
        finite(&format!("{what}[{i}]"), *v);
    }
}

/// The fence and rally points of a mission that parsed: every number finite and in the range
/// the fence stage and ArduPilot take.
fn check_fence(m: &MissionSpec) {
    use mavplan::fence::Zone;
    if let Some(f) = &m.fence {
        if let Some(level) = f.level {
            assert!(level.is_finite() && level > 0.0, "fence.level {level}");
        }
        assert!(
            f.margin_m.is_finite() && f.margin_m >= 0.0,
            "margin {}",
            f.margin_m
        );
        assert!(
            (3..=255).contains(&f.max_vertices),
            "max_vertices {}",
            f.max_vertices
        );
        if let Some(w) = f.inclusion_buffer_m {
            assert!(w.is_finite() && w > 0.0, "inclusion buffer {w}");
        }
        assert!(
            f.level.is_some() || f.inclusion_buffer_m.is_some() || !f.zones.is_empty(),
            "a fence that makes no zone"
        );
        for z in &f.zones {
            match z {
                Zone::Polygon { vertices, .. } => {
                    assert!((3..=255).contains(&vertices.len()), "{z:?}")
                }
                Zone::Circle { radius_m, .. } => {
                    assert!(radius_m.is_finite() && *radius_m > 0.0, "{z:?}")
                }
            }
        }
    }
    for (at, alt) in &m.rally.points {
        assert!(at.lat_e7.unsigned_abs() <= 900_000_000, "{at:?}");
        if let Some(a) = alt {
            assert!(
                a.is_finite() && a.abs() <= f64::from(i16::MAX),
                "rally alt {a}"
            );
        }
    }
    assert!(m.rally.pick <= 46 && m.rally.reach_m.is_finite() && m.rally.reach_m > 0.0);
}

/// The properties of a mission that parsed.
pub fn check_mission(m: &MissionSpec) {
    check_fence(m);
    assert!(!m.name.trim().is_empty(), "empty mission name");
    assert!(!m.name.contains(['/', '\\', '\0']), "name {:?}", m.name);

    finite("frame.unit_m", m.frame.unit_m);
    assert!(m.frame.unit_m > 0.0, "unit_m {}", m.frame.unit_m);
    let o = m.frame.local.origin();
    finite_all("frame.origin", &[o.lat_deg, o.lon_deg, o.alt_m]);

    finite_all("start", &m.plan.start);
    finite_all("goal", &m.plan.goal);
    let chord = m.plan.chord();
    finite("chord", chord);
    assert!(chord > 0.0, "start equals goal");

    let l = &m.plan.limits;
    finite_all("limits.path_length", &l.path_length);
    assert!(
        l.path_length[0] <= l.path_length[1],
        "empty length range {:?}",
        l.path_length
    );
    assert!(
        l.path_length[0] >= chord && l.path_length[1] >= chord,
        "length range {:?} below the chord {chord}",
        l.path_length
    );
    for (what, r) in [
        ("limits.speed_mps", l.speed_mps),
        ("limits.time_s", l.time_s),
    ] {
        if let Some(r) = r {
            finite_all(what, &r);
            assert!(0.0 < r[0] && r[0] <= r[1], "{what} {r:?}");
        }
    }

    assert_eq!(m.hazard_names.len(), m.plan.field.sources.len());
    for (name, s) in m.hazard_names.iter().zip(&m.plan.field.sources) {
        finite_all(
            &format!("{name}: center, a, b, c, d, rotation"),
            &[s.center[0], s.center[1], s.a, s.b, s.c, s.d, s.rotation],
        );
        assert!(s.a >= 0.0 && s.c >= 0.0 && s.d >= 0.0, "{name}: {s:?}");
        if s.shape == Shape::Rational {
            assert!(s.b > 0.0, "{name}: rational with b = {}", s.b);
        }
    }
    for (i, b) in m.terrain.bump.iter().enumerate() {
        finite_all(
            &format!("terrain.bump[{i}]"),
            &[b.center[0], b.center[1], b.a, b.b, b.c, b.d, b.rotation_deg],
        );
    }

    let a = &m.altitude;
    finite("altitude.clearance_m", a.clearance_m);
    finite("altitude.max_climb_deg", a.max_climb_deg);
    assert!(a.clearance_m >= 0.0 && a.max_climb_deg > 0.0 && a.max_climb_deg < 90.0);
    if let Some(alt) = a.alt_m {
        finite("altitude.alt_m", alt);
    }
    finite("waypoints.tolerance_m", m.legs.tolerance_m);
    finite("waypoints.max_spacing_m", m.legs.max_spacing_m);
    assert!(m.legs.tolerance_m > 0.0);
    assert!(m.legs.max_spacing_m >= m.legs.tolerance_m);
    finite("mission.takeoff_alt_m", m.items.takeoff_alt_m);
    assert!(m.items.takeoff_alt_m >= 0.0);

    let s = &m.plan.solver;
    assert!((1..=4096).contains(&s.sweep), "solver.sweep {}", s.sweep);
    assert!(
        (64..=200_000).contains(&s.steps),
        "solver.steps {}",
        s.steps
    );
    assert!(
        (11..=801).contains(&s.lattice),
        "solver.lattice {}",
        s.lattice
    );
    if let Terminal::Penalty(k) = s.terminal {
        finite("solver.k", k);
        assert!(k > 0.0);
    }

    // The field and its derivatives where the planner first evaluates them.
    let field = m.plan.field.clone();
    let mut at = vec![m.plan.start, m.plan.goal];
    at.extend(m.plan.field.sources.iter().map(|s| s.center));
    for p in at {
        let j = field.jet(p);
        finite_all(
            &format!("the hazard field's value, gradient and Hessian at {p:?}"),
            &[j.f, j.grad[0], j.grad[1], j.hess[0], j.hess[1], j.hess[2]],
        );
    }
}
