//! The pictures of a plan, as SVG text: the risk contour map with the path, its waypoints and
//! the hazards (the paper's Figs. 1 and 2), the altitude profile over the terrain (Fig. 5) and
//! the V̄ sweep, V̄·J_aux against V̄ (Fig. 3).
//!
//! Each picture is a pure function from a plain input struct (filled by the caller from the
//! plan) to the SVG document; writing it is the caller's job, with
//! [`write_atomic`](super::write_atomic) or [`write_all_atomic`](super::write_all_atomic).
//!
//! `plotters` draws the pictures (its SVG backend, charts, meshes, series and legends). Our own
//! code is what plotters does not do: the contours of the hazard field and the order to paint
//! them in, the map's box at one scale on both axes, the scale bar and colour bar, and placing
//! labels clear of each other. Text stays text (`<text>` elements): no font files needed.

mod chart;
mod contour;
mod fence;
mod key;
mod map;
mod place;
mod profile;
mod sweep;

pub use fence::{MapFence, MapZone};
pub use map::{map_svg, FlownMap, MapInput};
pub use profile::{profile_svg, FlownProfile, ProfileInput};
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

/// A tick label with as many decimals as the step needs (2.5 needs one, 0.25 two), with a
/// minus sign rather than a hyphen, and never "−0".
fn tick_label(v: f64, step: f64) -> String {
    let decimals = (0..=9)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0)
        })
        .unwrap_or(9) as usize;
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s.replacen('-', "−", 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_the_decimals_the_step_needs() {
        assert_eq!(tick_label(-200.0, 100.0), "−200");
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(1.25, 0.25), "1.25");
        assert_eq!(tick_label(7.5, 2.5), "7.5");
        assert_eq!(tick_label(-0.0, 0.1), "0.0");
    }

    #[test]
    fn lengths_and_numbers_read_naturally() {
        assert_eq!(metres(1456.2), "1456 m");
        assert_eq!(metres(12_345.0), "12.3 km");
        assert_eq!(pretty(5.7012, 3), "5.70");
        assert_eq!(short(57.0, 3), "57");
    }
}
