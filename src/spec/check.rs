//! Checks a mission file as written and translates it into the stages' options: every number
//! finite and in range, every point in map units, each refusal naming its key and place. One
//! function per table; the defaults are the stages' own `Default`s.

use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use super::raw::{Method, Num, RawFile, RawLimits, RawPoint, RawSource, RawTerrain};
use super::MissionSpec;
use crate::geo::{Geodetic, LocalFrame, MapFrame};
use crate::mission::ItemOptions;
use crate::path3d::{AltitudeMode, AltitudeOptions};
use crate::plan::{pmp::Terminal, Limits, PlanInput, SolverOptions, DEFAULT_PENALTY_K};
use crate::risk::{Field, Shape, Source};
use crate::terrain::{BumpSpec, TerrainSpec};
use crate::waypoints::LegLimits;

/// Why a value is refused: its key, where it stands (a byte range of the text), what is wrong.
pub(super) struct Refusal {
    pub(super) key: String,
    pub(super) span: Option<Range<usize>>,
    pub(super) message: String,
}

pub(super) type Check<T> = Result<T, Refusal>;

pub(super) fn refuse<T>(key: &str, span: Range<usize>, message: impl Into<String>) -> Check<T> {
    Err(Refusal {
        key: key.into(),
        span: Some(span),
        message: message.into(),
    })
}

pub(super) fn finite(key: &str, v: &Num) -> Check<f64> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        refuse(key, v.span(), format!("must be a finite number, not {x}"))
    }
}

pub(super) fn positive(key: &str, v: &Num) -> Check<f64> {
    let x = finite(key, v)?;
    if x > 0.0 {
        Ok(x)
    } else {
        refuse(key, v.span(), format!("must be greater than 0, not {x}"))
    }
}

pub(super) fn non_negative(key: &str, v: &Num) -> Check<f64> {
    let x = finite(key, v)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        refuse(key, v.span(), format!("must be 0 or more, not {x}"))
    }
}

/// An optional number through `check`, else `default`.
pub(super) fn or_default(
    key: &str,
    v: &Option<Num>,
    default: f64,
    check: fn(&str, &Num) -> Check<f64>,
) -> Check<f64> {
    v.as_ref().map_or(Ok(default), |v| check(key, v))
}

/// A range [lo, hi] of positive numbers with lo ≤ hi.
fn range(key: &str, r: &Spanned<[f64; 2]>) -> Check<[f64; 2]> {
    let [lo, hi] = *r.get_ref();
    for (i, v) in [lo, hi].into_iter().enumerate() {
        positive(&format!("{key}[{i}]"), &Spanned::new(r.span(), v))?;
    }
    if lo > hi {
        return refuse(
            key,
            r.span(),
            format!("is empty: the lower bound {lo} is above the upper bound {hi}"),
        );
    }
    Ok([lo, hi])
}

fn latitude(key: &str, span: Range<usize>, lat: f64) -> Check<f64> {
    finite(key, &Spanned::new(span.clone(), lat))?;
    if !(-90.0..=90.0).contains(&lat) {
        return refuse(
            key,
            span,
            format!("latitude {lat} is outside -90..90 degrees"),
        );
    }
    Ok(lat)
}

fn longitude(key: &str, span: Range<usize>, lon: f64) -> Check<f64> {
    finite(key, &Spanned::new(span.clone(), lon))?;
    if !(-180.0..=180.0).contains(&lon) {
        return refuse(
            key,
            span,
            format!("longitude {lon} is outside -180..180 degrees"),
        );
    }
    Ok(lon)
}

/// ArduPilot's default TERRAIN_SPACING, metres (`AP_Terrain.cpp`, `var_info`).
pub const DEFAULT_TERRAIN_SPACING_M: u16 = 100;

pub(super) fn check(raw: RawFile, path: &Path) -> Check<MissionSpec> {
    let frame = check_frame(&raw)?;
    let (start, goal) = check_route(&raw, &frame)?;
    let limits = check_limits(
        &raw.limits,
        (goal[0] - start[0]).hypot(goal[1] - start[1]),
        frame.unit_m,
    )?;
    let (hazard_names, mut field) = check_hazards(&raw.hazard, &frame)?;
    field.maps = super::risk_map::check_risk_maps(&raw.risk_map, &frame, path)?;
    let terrain = check_terrain(raw.terrain.as_ref(), &frame)?;
    let altitude = check_altitude(&raw)?;
    let legs = check_legs(&raw)?;
    let items = check_items(&raw, altitude.max_climb_deg)?;
    let solver = check_solver(&raw)?;
    Ok(MissionSpec {
        name: check_name(&raw, path)?,
        file: path.to_path_buf(),
        frame,
        hazard_names,
        plan: PlanInput {
            field,
            start,
            goal,
            limits,
            unit_m: frame.unit_m,
            solver,
        },
        terrain,
        altitude,
        legs,
        items,
        terrain_spacing_m: check_terrain_spacing(&raw)?,
        fence: super::fence::check_fence(raw.fence.as_ref(), &frame)?,
        rally: super::fence::check_rally(&raw, &frame)?,
    })
}

/// `mission.terrain_spacing_m`: a TERRAIN_REQUEST's `grid_spacing` (uint16, and ArduPilot's
/// TERRAIN_SPACING is an int16 that must be positive).
fn check_terrain_spacing(raw: &RawFile) -> Check<u16> {
    let v = raw
        .mission
        .as_ref()
        .and_then(|m| m.get_ref().terrain_spacing_m.as_ref());
    let s = count(
        "mission.terrain_spacing_m",
        &v.cloned(),
        DEFAULT_TERRAIN_SPACING_M.into(),
        within(1, i16::MAX as usize),
    )?;
    Ok(s as u16)
}

/// `[frame]`: a local map around an origin that is neither off the globe nor at a pole.
fn check_frame(raw: &RawFile) -> Check<MapFrame> {
    let o = &raw.frame.get_ref().origin;
    let lat = latitude("frame.origin.lat", o.lat.span(), *o.lat.get_ref())?;
    let lon = longitude("frame.origin.lon", o.lon.span(), *o.lon.get_ref())?;
    if lat.abs() > 89.0 {
        return refuse(
            "frame.origin.lat",
            o.lat.span(),
            format!("latitude {lat} is too close to a pole for a local map"),
        );
    }
    let alt = finite("frame.origin.alt_m", &o.alt_m)?;
    let unit_m = or_default("frame.unit_m", &raw.frame.get_ref().unit_m, 1.0, positive)?;
    Ok(MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: lat,
            lon_deg: lon,
            alt_m: alt,
        }),
        unit_m,
    })
}

/// A point in map units, from map units or from a latitude and longitude within 500 km.
pub(super) fn check_point(frame: &MapFrame, key: &str, p: &Spanned<RawPoint>) -> Check<[f64; 2]> {
    let span = p.span();
    match p.get_ref() {
        RawPoint::Map(xy) => {
            for (i, &v) in xy.iter().enumerate() {
                finite(&format!("{key}[{i}]"), &Spanned::new(span.clone(), v))?;
            }
            Ok(*xy)
        }
        RawPoint::Geo(g) => {
            let la = latitude(&format!("{key}.lat"), span.clone(), g.lat)?;
            let lo = longitude(&format!("{key}.lon"), span.clone(), g.lon)?;
            let xy = frame.from_latlon(la, lo);
            let km = xy[0].hypot(xy[1]) * frame.unit_m / 1000.0;
            if km > 500.0 {
                return refuse(
                    key,
                    span,
                    format!("lies {km:.0} km from the origin; a local map holds 500 km at most"),
                );
            }
            Ok(xy)
        }
    }
}

/// `[route]`: two different points.
fn check_route(raw: &RawFile, frame: &MapFrame) -> Check<([f64; 2], [f64; 2])> {
    let route = raw.route.get_ref();
    let start = check_point(frame, "route.start", &route.start)?;
    let goal = check_point(frame, "route.goal", &route.goal)?;
    let chord = (goal[0] - start[0]).hypot(goal[1] - start[1]);
    if chord <= 1e-9 * (1.0 + start[0].abs().max(start[1].abs())) {
        return refuse(
            "route.goal",
            route.goal.span(),
            "is the same point as route.start; give two different points",
        );
    }
    Ok((start, goal))
}

/// `[limits]`: path lengths directly, or speed and time; either way long enough for the chord.
fn check_limits(limits: &Spanned<RawLimits>, chord: f64, unit_m: f64) -> Check<Limits> {
    let l = limits.get_ref();
    let whole = limits.span();
    let (lengths, speed_mps, time_s, range_key) = match (&l.path_length, &l.speed_mps, &l.time_s)
    {
        (Some(pl), v, None) => {
            let v = v.as_ref().map(|v| range("limits.speed_mps", v)).transpose()?;
            (range("limits.path_length", pl)?, v, None, ("limits.path_length", pl.span()))
        }
        (None, Some(vs), Some(ts)) => {
            let v = range("limits.speed_mps", vs)?;
            let t = range("limits.time_s", ts)?;
            // Every V̄ = V·T with V, T in range is admissible (paper §3.6 recovers T*, V from it).
            let lengths = [v[0] * t[0] / unit_m, v[1] * t[1] / unit_m];
            if !lengths[1].is_finite() {
                return refuse("limits", whole, format!("speed_mps[1] · time_s[1] / frame.unit_m = {} · {} / {unit_m} overflows: no path is that long; give physical limits", v[1], t[1]));
            }
            (lengths, Some(v), Some(t), ("limits.speed_mps", vs.span()))
        }
        (Some(_), _, Some(ts)) => return refuse("limits.time_s", ts.span(), "goes with speed_mps instead of path_length: give path_length (and optionally speed_mps), or speed_mps and time_s"),
        (None, Some(vs), None) => return refuse("limits.time_s", vs.span(), "is missing: speed_mps needs time_s (or give path_length)"),
        (None, None, Some(ts)) => return refuse("limits.speed_mps", ts.span(), "is missing: time_s needs speed_mps"),
        (None, None, None) => return refuse("limits", whole, "give path_length = [min, max] (map units), or speed_mps = [min, max] and time_s = [min, max]"),
    };
    if lengths[1] < chord {
        let (key, span) = range_key;
        let what = if time_s.is_some() {
            "V_max · T_max (speed_mps[1] · time_s[1] / frame.unit_m = "
        } else {
            "the longest admissible path ("
        };
        return refuse(key, span, format!("{what}{:.4} map units) is shorter than the straight line from start to goal ({chord:.4}): no path can reach the goal", lengths[1]));
    }
    Ok(Limits {
        path_length: [lengths[0].max(chord), lengths[1]],
        speed_mps,
        time_s,
    })
}

/// What may be negative in a source: a hazard's rate may not, a bump's height may (a valley).
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Hazard,
    Bump,
}

/// A hazard's or bump's numbers, each in its range.
struct Terms {
    center: [f64; 2],
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    rotation_deg: f64,
    shape: Shape,
}

impl Terms {
    fn source(&self) -> Source {
        Source::new(
            self.center,
            self.a,
            self.b,
            self.c,
            self.d,
            self.rotation_deg,
            self.shape,
        )
    }
}

/// A hazard or bump term, each number in its range.
fn check_terms(frame: &MapFrame, key: &str, raw: &RawSource, kind: Kind) -> Check<Terms> {
    let k = |f: &str| format!("{key}.{f}");
    let center = check_point(frame, &k("center"), &raw.center)?;
    let a = match kind {
        Kind::Hazard => non_negative(&k("a"), &raw.a)?,
        Kind::Bump => finite(&k("a"), &raw.a)?,
    };
    let b = match (&raw.b, raw.shape) {
        (None, _) => 1.0,
        (Some(b), Shape::Rational) => positive(&k("b"), b)?,
        (Some(b), Shape::Gaussian) => finite(&k("b"), b)?,
    };
    let c = or_default(&k("c"), &raw.c, 1.0, non_negative)?;
    let d = or_default(&k("d"), &raw.d, 1.0, non_negative)?;
    let rotation_deg = or_default(&k("rotation_deg"), &raw.rotation_deg, 0.0, finite)?;
    if let (Kind::Bump, Some(name)) = (kind, &raw.name) {
        return refuse(
            &k("name"),
            name.span(),
            "a terrain bump has no name; remove the key",
        );
    }
    Ok(Terms {
        center,
        a,
        b,
        c,
        d,
        rotation_deg,
        shape: raw.shape,
    })
}

/// `[[hazard]]`: each source, none (and not their sum) overflowing at its centre.
fn check_hazards(raw: &[Spanned<RawSource>], frame: &MapFrame) -> Check<(Vec<String>, Field)> {
    let mut names = Vec::with_capacity(raw.len());
    let mut sources = Vec::with_capacity(raw.len());
    // A huge a over a tiny b makes the field (or its curvature, ~a / b³) overflow at the
    // centre; the planner would then answer NaN. Each term peaks at its centre.
    let mut peaks = [0.0f64; 4];
    for (i, h) in raw.iter().enumerate() {
        let key = format!("hazard[{i}]");
        let s = check_terms(frame, &key, h.get_ref(), Kind::Hazard)?.source();
        let j = s.jet(s.center);
        // g''(0), which multiplies ∇q ⊗ ∇q next to the centre.
        let g2 = match s.shape {
            Shape::Rational => 2.0 * (s.a / s.b) / s.b / s.b,
            Shape::Gaussian => 0.25 * s.a,
        };
        let at_centre = [j.f, j.hess[0], j.hess[1], j.hess[2]];
        if !(g2.is_finite() && at_centre.iter().all(|v| v.is_finite())) {
            return refuse(
                &key,
                h.span(),
                format!(
                    "a = {}, b = {}, c = {}, d = {} make the hazard's value or curvature at its \
                     centre overflow a 64-bit number; use a smaller a or a larger b",
                    s.a, s.b, s.c, s.d
                ),
            );
        }
        for (p, v) in peaks.iter_mut().zip(at_centre) {
            *p += v.abs();
        }
        names.push(match &h.get_ref().name {
            Some(n) => n.get_ref().clone(),
            None => key,
        });
        sources.push(s);
    }
    if !peaks.iter().all(|p| p.is_finite()) {
        return Err(Refusal {
            key: "hazard".into(),
            span: raw.first().map(|h| h.span()),
            message: "the hazards' peaks add up to more than a 64-bit number holds; use smaller a"
                .into(),
        });
    }
    Ok((names, Field::new(sources)))
}

/// `[terrain]`: a DEM file or a list of tiles, not both, and checked bumps.
fn check_terrain(raw: Option<&Spanned<RawTerrain>>, frame: &MapFrame) -> Check<TerrainSpec> {
    let Some(raw) = raw else {
        return Ok(TerrainSpec::default());
    };
    let t = raw.get_ref();
    if t.file.is_some() && !t.files.is_empty() {
        return refuse(
            "terrain.files",
            raw.span(),
            "give either `file` (one DEM or a folder) or `files` (a list of tiles), not both",
        );
    }
    let mut bump = Vec::with_capacity(t.bump.len());
    for (i, b) in t.bump.iter().enumerate() {
        let t = check_terms(
            frame,
            &format!("terrain.bump[{i}]"),
            b.get_ref(),
            Kind::Bump,
        )?;
        bump.push(BumpSpec {
            center: t.center,
            a: t.a,
            b: t.b,
            c: t.c,
            d: t.d,
            rotation_deg: t.rotation_deg,
            shape: t.shape,
        });
    }
    Ok(TerrainSpec {
        file: t.file.clone(),
        files: t.files.clone(),
        bump,
    })
}

/// `[altitude]`: a clearance, a climb limit below 90°, and an altitude for `mode = "fixed"`.
fn check_altitude(raw: &RawFile) -> Check<AltitudeOptions> {
    let d = AltitudeOptions::default();
    let Some(table) = &raw.altitude else {
        return Ok(d);
    };
    let a = table.get_ref();
    let clearance_m = or_default(
        "altitude.clearance_m",
        &a.clearance_m,
        d.clearance_m,
        non_negative,
    )?;
    let max_climb_deg = or_default(
        "altitude.max_climb_deg",
        &a.max_climb_deg,
        d.max_climb_deg,
        positive,
    )?;
    if max_climb_deg >= 90.0 {
        let span = a.max_climb_deg.as_ref().map_or(table.span(), |v| v.span());
        return refuse(
            "altitude.max_climb_deg",
            span,
            format!("must be below 90 degrees, not {max_climb_deg}"),
        );
    }
    let mode = a.mode.unwrap_or(d.mode);
    let alt_m = a
        .alt_m
        .as_ref()
        .map(|v| finite("altitude.alt_m", v))
        .transpose()?;
    if mode == AltitudeMode::Fixed && alt_m.is_none() {
        return refuse(
            "altitude.alt_m",
            table.span(),
            "is required with mode = \"fixed\" (altitude AMSL in metres)",
        );
    }
    Ok(AltitudeOptions {
        mode,
        clearance_m,
        max_climb_deg,
        alt_m,
    })
}

/// `[waypoints]`: a tolerance, and legs no shorter than it.
fn check_legs(raw: &RawFile) -> Check<LegLimits> {
    let d = LegLimits::default();
    let Some(table) = &raw.waypoints else {
        return Ok(d);
    };
    let w = table.get_ref();
    let tol = or_default(
        "waypoints.tolerance_m",
        &w.tolerance_m,
        d.tolerance_m,
        positive,
    )?;
    let spacing = or_default(
        "waypoints.max_spacing_m",
        &w.max_spacing_m,
        d.max_spacing_m,
        positive,
    )?;
    if spacing < tol {
        return refuse(
            "waypoints.max_spacing_m",
            w.max_spacing_m.as_ref().map_or(table.span(), |v| v.span()),
            format!("({spacing} m) must not be shorter than waypoints.tolerance_m ({tol} m)"),
        );
    }
    Ok(LegLimits {
        tolerance_m: tol,
        max_spacing_m: spacing,
    })
}

/// `[mission]`: the items' frame, takeoff, finish, vehicle and home; the climb limit is
/// `[altitude]`'s.
fn check_items(raw: &RawFile, climb_limit_deg: f64) -> Check<ItemOptions> {
    let d = ItemOptions {
        climb_limit_deg,
        ..ItemOptions::default()
    };
    let Some(m) = raw.mission.as_ref().map(Spanned::get_ref) else {
        return Ok(d);
    };
    Ok(ItemOptions {
        frame: m.frame.unwrap_or(d.frame),
        takeoff_alt_m: or_default(
            "mission.takeoff_alt_m",
            &m.takeoff_alt_m,
            d.takeoff_alt_m,
            non_negative,
        )?,
        finish: m.finish.unwrap_or(d.finish),
        vehicle: m.vehicle.unwrap_or(d.vehicle),
        home: m.home.unwrap_or(d.home),
        climb_limit_deg,
    })
}

/// A whole number that passes `ok` (or the default), refused with `ok`'s reason otherwise.
pub(super) fn count(
    key: &str,
    v: &Option<Spanned<usize>>,
    default: usize,
    ok: impl Fn(usize) -> Result<(), String>,
) -> Check<usize> {
    match v {
        None => Ok(default),
        Some(v) => match ok(*v.get_ref()) {
            Ok(()) => Ok(*v.get_ref()),
            Err(why) => refuse(key, v.span(), why),
        },
    }
}

/// The check that a whole number lies in `lo..=hi`.
pub(super) fn within(lo: usize, hi: usize) -> impl Fn(usize) -> Result<(), String> {
    move |n| {
        if (lo..=hi).contains(&n) {
            Ok(())
        } else {
            Err(format!("must be between {lo} and {hi}, not {n}"))
        }
    }
}

/// `[solver]`: sweep, steps and lattice within what is useful, and the terminal condition.
fn check_solver(raw: &RawFile) -> Check<SolverOptions> {
    let d = SolverOptions::default();
    let Some(s) = raw.solver.as_ref().map(Spanned::get_ref) else {
        return Ok(d);
    };
    let sweep = count("solver.sweep", &s.sweep, d.sweep, |n| match n {
        0 => Err("must be at least 1 (how many V̄ values to try)".into()),
        n if n > 4096 => Err(format!(
            "{n} is more V̄ values than useful; use at most 4096"
        )),
        _ => Ok(()),
    })?;
    let steps = count("solver.steps", &s.steps, d.steps, within(64, 200_000))?;
    let lattice = count("solver.lattice", &s.lattice, d.lattice, within(11, 801))?;
    // The paper's terminal-penalty weight, checked even when the exact method ignores it.
    let k = or_default("solver.k", &s.k, DEFAULT_PENALTY_K, positive)?;
    let terminal = match s.method {
        None | Some(Method::Exact) => Terminal::Exact,
        Some(Method::Penalty) => Terminal::Penalty(k),
    };
    Ok(SolverOptions {
        sweep,
        steps,
        terminal,
        lattice,
        far_field: s.far_field.unwrap_or(d.far_field),
    })
}

/// `name`, else the file stem: used in file names, so not empty and without separators.
fn check_name(raw: &RawFile, path: &Path) -> Check<String> {
    match &raw.name {
        Some(n) if n.get_ref().trim().is_empty() => refuse("name", n.span(), "must not be empty"),
        Some(n) if n.get_ref().contains(['/', '\\', '\0']) => refuse(
            "name",
            n.span(),
            format!(
                "{:?} is used in file names and must not contain / or \\",
                n.get_ref()
            ),
        ),
        Some(n) => Ok(n.get_ref().clone()),
        None => Ok(path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "mission".into())),
    }
}
