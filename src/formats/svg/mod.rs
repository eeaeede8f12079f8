//! The pictures of a plan, as SVG text: the risk contour map with the path, its waypoints and
//! the hazards (the paper's Figs. 1 and 2), the altitude profile over the terrain (Fig. 5) and
//! the V̄ sweep, V̄·J_aux against V̄ (Fig. 3).
//!
//! Each picture is a pure function from a plain input struct (filled by the caller from the
//! plan) to the SVG document; writing it is the caller's job, with
//! [`write_atomic`](super::write_atomic) or [`write_all_atomic`](super::write_all_atomic).
//! The SVG is written directly rather than through a plotting crate so that contour regions
//! can have holes, coordinates keep sub-pixel precision, the map's scale is exactly the same
//! on both axes, and the elements carry classes (`route`, `contour`, `tick-x`, ...) by which
//! tools and tests can find them. Text stays text (`<text>` elements): no font files needed.

mod axes;
mod contour;
mod doc;
mod key;
mod map;
mod place;
mod profile;
mod sweep;

pub use map::{map_svg, MapInput};
pub use profile::{profile_svg, ProfileInput};
pub use sweep::{sweep_svg, SweepInput};

/// Input that cannot be drawn: what is wrong, naming the value (`path[3]`, `rows[2].vbar`).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what}: {message}")]
pub struct SvgError {
    /// The offending input, e.g. `map.path[3]` or `profile.terrain_m`.
    pub what: String,
    /// What is wrong, and what the picture needs instead.
    pub message: String,
}

impl SvgError {
    fn new(what: impl Into<String>, message: impl Into<String>) -> SvgError {
        SvgError {
            what: what.into(),
            message: message.into(),
        }
    }
}

/// Fails unless `v` is finite.
fn finite(what: &str, v: f64) -> Result<(), SvgError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SvgError::new(
            what,
            format!("is {v}: a picture needs finite numbers"),
        ))
    }
}

/// Fails unless every coordinate of every point is finite.
fn finite_points(what: &str, points: &[[f64; 2]]) -> Result<(), SvgError> {
    for (i, p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(SvgError::new(
                format!("{what}[{i}]"),
                format!(
                    "is ({}, {}): a picture needs finite coordinates",
                    p[0], p[1]
                ),
            ));
        }
    }
    Ok(())
}

/// A number for a legend or note: `digits` significant digits, but no exponent for everyday
/// magnitudes.
fn pretty(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    format!("{v:.decimals$}").replacen('-', "−", 1)
}

/// [`pretty`] without trailing zeros: 57 rather than 57.0, for inputs like a clearance.
fn short(v: f64, digits: usize) -> String {
    let s = pretty(v, digits);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A length in metres, as metres below 10 km and kilometres above.
fn metres(m: f64) -> String {
    if m.abs() >= 10_000.0 {
        format!("{} km", pretty(m / 1000.0, 3))
    } else {
        format!("{} m", m.round())
    }
}
