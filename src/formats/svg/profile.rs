//! The altitude profile (paper Fig. 5): the terrain under the route, filled; the clearance band
//! the straight legs must stay in; the planned altitude; the waypoints and the legs between them.

use super::axes::{self, marker, Axis, Entry, Rect, Scale, Swatch};
use super::doc::{self, Anchor, Doc, BLUE, GREEN, SMALL_PX, TITLE_PX, VERMILLION};
use super::{finite, short, SvgError};

/// The profile along the route, in metres (filled by the caller from the 3D path).
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileInput {
    /// The mission's name, for the title.
    pub name: String,
    /// Distance along the route from the start, metres, non-decreasing (at least 2 samples).
    pub distance_m: Vec<f64>,
    /// Terrain height AMSL at each distance, metres.
    pub terrain_m: Vec<f64>,
    /// The smooth planned altitude AMSL at each distance, metres.
    pub altitude_m: Vec<f64>,
    /// The clearance the plan keeps above the terrain (`altitude.clearance_m`).
    pub clearance_m: f64,
    /// How far a straight leg may stray from the smooth path (`waypoints.tolerance_m`).
    pub tolerance_m: f64,
    /// The waypoints as (distance along the route, altitude AMSL), metres; may be empty.
    pub waypoints: Vec<(f64, f64)>,
}

const WIDTH: f64 = 900.0;
const HEIGHT: f64 = 620.0;
const PLOT_LEFT: f64 = 96.0;
const PLOT_RIGHT: f64 = 28.0;
const BOTTOM: f64 = 68.0;

const TERRAIN_FILL: &str = "#d8c6a0";
const TERRAIN_LINE: &str = "#7a5c32";

/// The altitude profile of `input` as an SVG document.
///
/// Fails (never panics) when the series are shorter than 2 or of different lengths, a number is
/// not finite, the distances decrease, or the clearance or tolerance is negative.
pub fn profile_svg(input: &ProfileInput) -> Result<String, SvgError> {
    check(input)?;
    let d = &input.distance_m;
    let (d0, d1) = (d[0], d[d.len() - 1]);
    let band_top: Vec<f64> = input
        .terrain_m
        .iter()
        .map(|t| t + input.clearance_m)
        .collect();
    let band_bottom: Vec<f64> = band_top.iter().map(|t| t - input.tolerance_m).collect();
    let lowest = input
        .terrain_m
        .iter()
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let highest = input
        .altitude_m
        .iter()
        .chain(&band_top)
        .chain(input.waypoints.iter().map(|w| &w.1))
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);

    let mut doc = Doc::new(WIDTH, HEIGHT, &format!("{} — altitude profile", input.name));
    doc.text(
        (WIDTH / 2.0, 30.0),
        TITLE_PX,
        Anchor::Middle,
        &format!("{} — altitude profile", input.name),
        "class=\"title\" font-weight=\"bold\"",
    );
    let least = input
        .altitude_m
        .iter()
        .zip(&input.terrain_m)
        .map(|(a, t)| a - t)
        .fold(f64::INFINITY, f64::min);
    doc.text(
        (WIDTH / 2.0, 51.0),
        SMALL_PX + 1.0,
        Anchor::Middle,
        &format!(
            "lowest height of the planned altitude above the terrain: {} m (clearance {} m, tolerance {} m)",
            short(least, 3),
            short(input.clearance_m, 3),
            short(input.tolerance_m, 3)
        ),
        "class=\"subtitle\" fill=\"#444444\"",
    );
    let legend_h = axes::legend_row(&mut doc, WIDTH / 2.0, 76.0, WIDTH - 40.0, &legend(input));
    let top = 76.0 + legend_h + 4.0;
    let area = Rect {
        x: PLOT_LEFT,
        y: top,
        w: WIDTH - PLOT_LEFT - PLOT_RIGHT,
        h: HEIGHT - top - BOTTOM,
    };

    let km = d1 - d0 > 2000.0;
    let xstep = axes::nice_step(d1 - d0, 9);
    let sx = Scale {
        d0,
        d1: if d1 > d0 { d1 } else { d0 + 1.0 },
        p0: area.x,
        p1: area.right(),
    };
    let (ylo, yhi, ystep) = axes::nice_range(lowest, highest, 0.06, 7);
    let sy = Scale {
        d0: ylo,
        d1: yhi,
        p0: area.bottom(),
        p1: area.y,
    };
    let x_axis = Axis {
        scale: sx,
        ticks: axes::ticks(sx.d0, sx.d1, xstep),
        step: xstep,
        label_factor: if km { 0.001 } else { 1.0 },
        title: if km {
            "distance along the route (km)"
        } else {
            "distance along the route (m)"
        },
    };
    let y_axis = Axis {
        scale: sy,
        ticks: axes::ticks(ylo, yhi, ystep),
        step: ystep,
        label_factor: 1.0,
        title: "altitude AMSL (m)",
    };
    let pt = |x: f64, y: f64| (sx.px(x), sy.px(y));
    let series =
        |ys: &[f64]| -> Vec<(f64, f64)> { d.iter().zip(ys).map(|(&x, &y)| pt(x, y)).collect() };

    axes::draw_grid(&mut doc, area, &x_axis, &y_axis);
    let clip = doc.clip_rect(area.x, area.y, area.w, area.h);
    doc.open_group(&format!("class=\"plot\" clip-path=\"{clip}\""));

    // Terrain: filled down to the bottom of the plot.
    let terrain = doc::simplify(&series(&input.terrain_m), 0.25);
    let mut ground = terrain.clone();
    ground.push((sx.px(d1), area.bottom() + 2.0));
    ground.push((sx.px(d0), area.bottom() + 2.0));
    doc.polygon(
        &ground,
        &format!("class=\"terrain\" fill=\"{TERRAIN_FILL}\" stroke=\"none\""),
    );
    doc.polyline(
        &terrain,
        &format!("class=\"terrain-line\" stroke=\"{TERRAIN_LINE}\" stroke-width=\"1.5\""),
    );

    // The clearance band: terrain + clearance − tolerance … terrain + clearance.
    let upper = doc::simplify(&series(&band_top), 0.25);
    let mut band = upper.clone();
    band.extend(doc::simplify(&series(&band_bottom), 0.25).into_iter().rev());
    doc.polygon(
        &band,
        &format!("class=\"clearance-band\" fill=\"{GREEN}\" fill-opacity=\"0.3\" stroke=\"none\""),
    );
    doc.polyline(
        &upper,
        &format!(
            "class=\"clearance-line\" stroke=\"{GREEN}\" stroke-width=\"1\" stroke-dasharray=\"5 3\""
        ),
    );

    // The planned altitude, every sample kept.
    doc.polyline(
        &series(&input.altitude_m),
        &format!(
            "class=\"altitude\" stroke=\"{BLUE}\" stroke-width=\"2.6\" stroke-linejoin=\"round\""
        ),
    );

    doc.close_group();
    axes::draw_frame(&mut doc, area, &x_axis, &y_axis);

    // The legs the autopilot flies, and the waypoints: over the frame, unclipped, so that the
    // first and last (at the ends of the axis) show whole.
    let wps: Vec<(f64, f64)> = input.waypoints.iter().map(|&(x, y)| pt(x, y)).collect();
    if wps.len() >= 2 {
        doc.polyline(
            &wps,
            &format!(
                "class=\"legs\" stroke=\"{VERMILLION}\" stroke-width=\"1.3\" stroke-dasharray=\"6 3\""
            ),
        );
    }
    doc.open_group(&format!(
        "class=\"waypoints\" fill=\"{VERMILLION}\" stroke=\"#ffffff\" stroke-width=\"1.2\""
    ));
    for &w in &wps {
        doc.circle(w, 4.2, "class=\"waypoint\"");
    }
    doc.close_group();
    Ok(doc.finish())
}

fn check(input: &ProfileInput) -> Result<(), SvgError> {
    let n = input.distance_m.len();
    if n < 2 {
        return Err(SvgError::new(
            "profile.distance_m",
            format!("has {n} sample(s): a profile needs at least 2"),
        ));
    }
    for (key, series) in [
        ("terrain_m", &input.terrain_m),
        ("altitude_m", &input.altitude_m),
    ] {
        if series.len() != n {
            return Err(SvgError::new(
                format!("profile.{key}"),
                format!(
                    "has {} samples but distance_m has {n}: give one per distance",
                    series.len()
                ),
            ));
        }
    }
    for (key, series) in [
        ("distance_m", &input.distance_m),
        ("terrain_m", &input.terrain_m),
        ("altitude_m", &input.altitude_m),
    ] {
        for (i, &v) in series.iter().enumerate() {
            finite(&format!("profile.{key}[{i}]"), v)?;
        }
    }
    if let Some(i) = input.distance_m.windows(2).position(|w| w[1] < w[0]) {
        return Err(SvgError::new(
            format!("profile.distance_m[{}]", i + 1),
            format!(
                "is {} after {}: distances along the route must not decrease",
                input.distance_m[i + 1],
                input.distance_m[i]
            ),
        ));
    }
    for (key, v) in [
        ("clearance_m", input.clearance_m),
        ("tolerance_m", input.tolerance_m),
    ] {
        finite(&format!("profile.{key}"), v)?;
        if v < 0.0 {
            return Err(SvgError::new(
                format!("profile.{key}"),
                format!("is {v}: it must not be negative"),
            ));
        }
    }
    for (i, w) in input.waypoints.iter().enumerate() {
        finite(&format!("profile.waypoints[{i}].distance_m"), w.0)?;
        finite(&format!("profile.waypoints[{i}].alt_m"), w.1)?;
    }
    Ok(())
}

fn legend(input: &ProfileInput) -> Vec<Entry> {
    let mut entries = vec![
        Entry {
            swatch: Swatch::Fill(format!(
                "fill=\"{TERRAIN_FILL}\" stroke=\"{TERRAIN_LINE}\" stroke-width=\"1\""
            )),
            text: "terrain".into(),
            detail: None,
        },
        Entry {
            swatch: Swatch::Fill(format!("fill=\"{GREEN}\" fill-opacity=\"0.3\"")),
            text: format!(
                "clearance band, {}–{} m above terrain",
                short(input.clearance_m - input.tolerance_m, 3),
                short(input.clearance_m, 3)
            ),
            detail: None,
        },
        Entry {
            swatch: Swatch::Line(format!("stroke=\"{BLUE}\" stroke-width=\"2.6\"")),
            text: "planned altitude".into(),
            detail: None,
        },
    ];
    if !input.waypoints.is_empty() {
        entries.push(Entry {
            swatch: Swatch::LineMarker(
                format!("stroke=\"{VERMILLION}\" stroke-width=\"1.3\" stroke-dasharray=\"6 3\""),
                marker::circle(4.2),
                format!("fill=\"{VERMILLION}\" stroke=\"#ffffff\" stroke-width=\"1.2\""),
            ),
            text: format!("{} waypoints, straight legs", input.waypoints.len()),
            detail: None,
        });
    }
    entries
}
