//! Checks a mission file as written into a [`MissionSpec`]: every number finite and in range,
//! every point in map units, each refusal naming its key.

use std::path::Path;

use super::raw::{RawFile, RawPoint};
use super::{AltitudeMode, Hazard, Limits, MissionSpec};
use crate::geo::{Geodetic, LocalFrame, MapFrame};
use crate::risk::{Shape, Source};

type Check<T> = Result<T, (String, String)>;

fn finite(key: &str, v: f64) -> Check<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err((key.into(), format!("must be a finite number, not {v}")))
    }
}

fn positive(key: &str, v: f64) -> Check<f64> {
    if finite(key, v)? > 0.0 {
        Ok(v)
    } else {
        Err((key.into(), format!("must be greater than 0, not {v}")))
    }
}

fn non_negative(key: &str, v: f64) -> Check<f64> {
    if finite(key, v)? >= 0.0 {
        Ok(v)
    } else {
        Err((key.into(), format!("must be 0 or more, not {v}")))
    }
}

fn range(key: &str, r: [f64; 2]) -> Check<[f64; 2]> {
    let lo = positive(&format!("{key}[0]"), r[0])?;
    let hi = positive(&format!("{key}[1]"), r[1])?;
    if lo > hi {
        return Err((
            key.into(),
            format!("is empty: the lower bound {lo} is above the upper bound {hi}"),
        ));
    }
    Ok([lo, hi])
}

pub(super) fn check(raw: RawFile, path: &Path) -> Check<MissionSpec> {
    let o = &raw.frame.origin;
    let lat = finite("frame.origin.lat", o.lat)?;
    let lon = finite("frame.origin.lon", o.lon)?;
    if !(-90.0..=90.0).contains(&lat) {
        return Err((
            "frame.origin.lat".into(),
            format!("latitude {lat} is outside -90..90 degrees"),
        ));
    }
    if !(-180.0..=180.0).contains(&lon) {
        return Err((
            "frame.origin.lon".into(),
            format!("longitude {lon} is outside -180..180 degrees"),
        ));
    }
    if lat.abs() > 89.0 {
        return Err((
            "frame.origin.lat".into(),
            format!("latitude {lat} is too close to a pole for a local map"),
        ));
    }
    let alt = finite("frame.origin.alt_m", o.alt_m)?;
    let unit_m = positive("frame.unit_m", raw.frame.unit_m)?;
    let frame = MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: lat,
            lon_deg: lon,
            alt_m: alt,
        }),
        unit_m,
    };

    let point = |key: &str, p: &RawPoint| -> Check<[f64; 2]> {
        match p {
            RawPoint::Map(xy) => Ok([
                finite(&format!("{key}[0]"), xy[0])?,
                finite(&format!("{key}[1]"), xy[1])?,
            ]),
            RawPoint::Geo(g) => {
                let la = finite(&format!("{key}.lat"), g.lat)?;
                let lo = finite(&format!("{key}.lon"), g.lon)?;
                if !(-90.0..=90.0).contains(&la) {
                    return Err((
                        format!("{key}.lat"),
                        format!("latitude {la} is outside -90..90 degrees"),
                    ));
                }
                if !(-180.0..=180.0).contains(&lo) {
                    return Err((
                        format!("{key}.lon"),
                        format!("longitude {lo} is outside -180..180 degrees"),
                    ));
                }
                let xy = frame.from_latlon(la, lo);
                if xy[0].hypot(xy[1]) * unit_m > 500_000.0 {
                    return Err((
                        key.into(),
                        format!(
                            "lies {:.0} km from the origin; a local map holds 500 km at most",
                            xy[0].hypot(xy[1]) * unit_m / 1000.0
                        ),
                    ));
                }
                Ok(xy)
            }
        }
    };
    let start = point("route.start", &raw.route.start)?;
    let goal = point("route.goal", &raw.route.goal)?;
    let chord = (goal[0] - start[0]).hypot(goal[1] - start[1]);
    if chord <= 1e-9 * (1.0 + start[0].abs().max(start[1].abs())) {
        return Err((
            "route.goal".into(),
            "is the same point as route.start; give two different points".into(),
        ));
    }

    let l = &raw.limits;
    let (lengths, speed_mps, time_s) = match (l.path_length, l.speed_mps, l.time_s) {
        (Some(pl), v, None) => {
            let v = v.map(|v| range("limits.speed_mps", v)).transpose()?;
            (range("limits.path_length", pl)?, v, None)
        }
        (None, Some(v), Some(t)) => {
            let v = range("limits.speed_mps", v)?;
            let t = range("limits.time_s", t)?;
            // Every V̄ = V·T with V, T in range is admissible (paper §3.6 recovers T*, V from it).
            let lengths = [v[0] * t[0] / unit_m, v[1] * t[1] / unit_m];
            if !lengths[1].is_finite() {
                return Err(("limits".into(), format!("speed_mps[1] · time_s[1] / frame.unit_m = {} · {} / {unit_m} overflows: no path is that long; give physical limits", v[1], t[1])));
            }
            (lengths, Some(v), Some(t))
        }
        (Some(_), _, Some(_)) => return Err(("limits.time_s".into(), "goes with speed_mps instead of path_length: give path_length (and optionally speed_mps), or speed_mps and time_s".into())),
        (None, Some(_), None) => return Err(("limits.time_s".into(), "is missing: speed_mps needs time_s (or give path_length)".into())),
        (None, None, Some(_)) => return Err(("limits.speed_mps".into(), "is missing: time_s needs speed_mps".into())),
        (None, None, None) => return Err(("limits".into(), "give path_length = [min, max] (map units), or speed_mps = [min, max] and time_s = [min, max]".into())),
    };
    if lengths[1] < chord {
        let what = if time_s.is_some() {
            "V_max · T_max"
        } else {
            "the longest admissible path"
        };
        return Err(("limits".into(), format!("{what} ({:.4} map units) is shorter than the straight line from start to goal ({chord:.4}): no path can reach the goal", lengths[1])));
    }
    let path_length = [lengths[0].max(chord), lengths[1]];

    let mut hazards = Vec::with_capacity(raw.hazard.len());
    for (i, h) in raw.hazard.iter().enumerate() {
        let k = |f: &str| format!("hazard[{i}].{f}");
        let center = point(&k("center"), &h.center)?;
        let a = non_negative(&k("a"), h.a)?;
        let b = match h.shape {
            Shape::Rational => positive(&k("b"), h.b)?,
            Shape::Gaussian => finite(&k("b"), h.b)?,
        };
        let c = non_negative(&k("c"), h.c)?;
        let d = non_negative(&k("d"), h.d)?;
        let rot = finite(&k("rotation_deg"), h.rotation_deg)?;
        let name = h.name.clone().unwrap_or_else(|| format!("hazard[{i}]"));
        hazards.push(Hazard {
            source: Source::new(center, a, b, c, d, rot, h.shape),
            name,
        });
    }
    // A huge a over a tiny b makes the field (or its curvature, ~a / b³) overflow at the
    // centre; the planner would then answer NaN. Each term peaks at its centre.
    let mut peaks = [0.0f64; 4];
    for (i, h) in hazards.iter().enumerate() {
        let s = &h.source;
        let j = s.jet(s.center);
        // g''(0), which multiplies ∇q ⊗ ∇q next to the centre.
        let g2 = match s.shape {
            Shape::Rational => 2.0 * (s.a / s.b) / s.b / s.b,
            Shape::Gaussian => 0.25 * s.a,
        };
        let at_centre = [j.f, j.hess[0], j.hess[1], j.hess[2]];
        if !(g2.is_finite() && at_centre.iter().all(|v| v.is_finite())) {
            return Err((
                format!("hazard[{i}]"),
                format!(
                    "a = {}, b = {}, c = {}, d = {} make the hazard's value or curvature at its \
                     centre overflow a 64-bit number; use a smaller a or a larger b",
                    s.a, s.b, s.c, s.d
                ),
            ));
        }
        for (p, v) in peaks.iter_mut().zip(at_centre) {
            *p += v.abs();
        }
    }
    if !peaks.iter().all(|p| p.is_finite()) {
        return Err((
            "hazard".into(),
            "the hazards' peaks add up to more than a 64-bit number holds; use smaller a".into(),
        ));
    }
    for (i, b) in raw.terrain.bump.iter().enumerate() {
        let k = |f: &str| format!("terrain.bump[{i}].{f}");
        finite(&k("center[0]"), b.center[0])?;
        finite(&k("center[1]"), b.center[1])?;
        finite(&k("a"), b.a)?;
        if b.shape == Shape::Rational {
            positive(&k("b"), b.b)?;
        }
        non_negative(&k("c"), b.c)?;
        non_negative(&k("d"), b.d)?;
        finite(&k("rotation_deg"), b.rotation_deg)?;
    }

    let alt = &raw.altitude;
    non_negative("altitude.clearance_m", alt.clearance_m)?;
    let climb = positive("altitude.max_climb_deg", alt.max_climb_deg)?;
    if climb >= 90.0 {
        return Err((
            "altitude.max_climb_deg".into(),
            format!("must be below 90 degrees, not {climb}"),
        ));
    }
    match (alt.mode, alt.alt_m) {
        (AltitudeMode::Fixed, None) => {
            return Err((
                "altitude.alt_m".into(),
                "is required with mode = \"fixed\" (altitude AMSL in metres)".into(),
            ))
        }
        (_, Some(a)) => {
            finite("altitude.alt_m", a)?;
        }
        _ => {}
    }
    let wp = &raw.waypoints;
    let tol = positive("waypoints.tolerance_m", wp.tolerance_m)?;
    let spacing = positive("waypoints.max_spacing_m", wp.max_spacing_m)?;
    if spacing < tol {
        return Err((
            "waypoints.max_spacing_m".into(),
            format!("({spacing} m) must not be shorter than waypoints.tolerance_m ({tol} m)"),
        ));
    }
    non_negative("mission.takeoff_alt_m", raw.mission.takeoff_alt_m)?;

    let s = &raw.solver;
    if s.sweep == 0 {
        return Err((
            "solver.sweep".into(),
            "must be at least 1 (how many V̄ values to try)".into(),
        ));
    }
    if s.sweep > 4096 {
        return Err((
            "solver.sweep".into(),
            format!("{} is more V̄ values than useful; use at most 4096", s.sweep),
        ));
    }
    if !(64..=200_000).contains(&s.steps) {
        return Err((
            "solver.steps".into(),
            format!("must be between 64 and 200000, not {}", s.steps),
        ));
    }
    if !(11..=801).contains(&s.lattice) {
        return Err((
            "solver.lattice".into(),
            format!("must be between 11 and 801, not {}", s.lattice),
        ));
    }
    positive("solver.k", s.k)?;

    let name = match &raw.name {
        Some(n) if n.trim().is_empty() => return Err(("name".into(), "must not be empty".into())),
        Some(n) if n.contains(['/', '\\', '\0']) => {
            return Err((
                "name".into(),
                format!("{n:?} is used in file names and must not contain / or \\"),
            ))
        }
        Some(n) => n.clone(),
        None => path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "mission".into()),
    };
    Ok(MissionSpec {
        name,
        file: path.to_path_buf(),
        frame,
        start,
        goal,
        limits: Limits {
            path_length,
            speed_mps,
            time_s,
        },
        hazards,
        terrain: raw.terrain,
        altitude: raw.altitude,
        waypoints: raw.waypoints,
        items: raw.mission,
        solver: raw.solver,
    })
}
