//! The altitude profile (paper Fig. 5): the terrain under the route, filled; the clearance band
//! the straight legs must stay in; the planned altitude; the waypoints and the legs between them;
//! a plane's landing glide on to its touchdown.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::chart::{
    axis, draw_axes, draw_corner_legend, draw_frame, drawn, fill, line_chart, line_plot_height,
    stroke, text, ticks, titles, top_above_legend, Scale, BLUE, GREEN, INK, SIMPLIFY_PX, SWATCH,
    TICK_PX, VERMILLION,
};
use super::contour::simplify;
use super::{finite, short, tick_label, SvgError};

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
    /// A plane's landing glide on from the last waypoint as [distance along the route, terrain
    /// AMSL, altitude AMSL], metres, the touchdown last; empty when there is none.
    pub glide: Vec<[f64; 3]>,
    /// What the vehicle flew over the route, drawn over the plan; `None` for the plan alone.
    pub flown: Option<FlownProfile>,
}

/// A flown altitude for the profile.
#[derive(Debug, Clone, PartialEq)]
pub struct FlownProfile {
    /// (distance along the planned path of the track point's projection, altitude AMSL),
    /// metres, in the track's order.
    pub points: Vec<(f64, f64)>,
    /// The least height above the terrain flown over the route, metres, for the legend.
    pub least_height_m: Option<f64>,
}

const WIDTH: u32 = 900;
const HEIGHT: u32 = 620;
const MARGIN_RIGHT: u32 = 28;

const TERRAIN_FILL: RGBColor = RGBColor(0xd8, 0xc6, 0xa0);
const TERRAIN_LINE: RGBColor = RGBColor(0x7a, 0x5c, 0x32);
const WAYPOINT_R: i32 = 4;

/// The altitude profile of `input` as an SVG document.
///
/// Fails (never panics) when the series are shorter than 2 or of different lengths, a number is
/// not finite, the distances decrease, or the clearance or tolerance is negative.
pub fn profile_svg(input: &ProfileInput) -> Result<String, SvgError> {
    check(input)?;
    let d = &input.distance_m;
    let glide_end = input.glide.last().map_or(f64::NEG_INFINITY, |g| g[0]);
    let (d0, d1) = (d[0], d[d.len() - 1].max(glide_end));
    let d1 = if d1 > d0 { d1 } else { d0 + 1.0 };
    let band_top: Vec<f64> = input
        .terrain_m
        .iter()
        .map(|t| t + input.clearance_m)
        .collect();
    let band_bottom: Vec<f64> = band_top.iter().map(|t| t - input.tolerance_m).collect();
    let lowest = input
        .terrain_m
        .iter()
        .chain(input.glide.iter().map(|g| &g[1]))
        .chain(
            input
                .flown
                .iter()
                .flat_map(|f| f.points.iter().map(|p| &p.1)),
        )
        .cloned()
        .fold(f64::INFINITY, f64::min);
    let highest = input
        .altitude_m
        .iter()
        .chain(&band_top)
        .chain(input.waypoints.iter().map(|w| &w.1))
        .chain(input.glide.iter().map(|g| &g[2]))
        .chain(
            input
                .flown
                .iter()
                .flat_map(|f| f.points.iter().map(|p| &p.1)),
        )
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max);
    let least = input
        .altitude_m
        .iter()
        .zip(&input.terrain_m)
        .map(|(a, t)| a - t)
        .fold(f64::INFINITY, f64::min);

    let title = format!("{} — altitude profile", input.name);
    let subtitle = format!(
        "lowest height of the planned altitude above the terrain: {} m (clearance {} m, tolerance {} m)",
        short(least, 3),
        short(input.clearance_m, 3),
        short(input.tolerance_m, 3)
    );
    let mut legend = vec![
        "terrain".to_string(),
        format!(
            "clearance band, {}–{} m above terrain",
            short(input.clearance_m - input.tolerance_m, 3),
            short(input.clearance_m, 3)
        ),
        "planned altitude".to_string(),
    ];
    if !input.waypoints.is_empty() {
        legend.push(format!(
            "{} waypoints, straight legs",
            input.waypoints.len()
        ));
    }
    let glide_label = match (input.glide.first(), input.glide.last()) {
        (Some(a), Some(b)) if b[0] > a[0] => Some(format!(
            "landing glide, {}° to touchdown",
            short(((a[2] - b[2]) / (b[0] - a[0])).atan().to_degrees(), 2)
        )),
        _ => None,
    };
    let flown_label = input.flown.as_ref().map(|f| match f.least_height_m {
        Some(h) => format!("flown altitude, least height {} m", short(h, 3)),
        None => "flown altitude".to_string(),
    });
    // The room for the legend counts the flown line; the plan-only picture stays as it was.
    if let Some(label) = &flown_label {
        legend.extend(glide_label.clone());
        legend.push(label.clone());
    }

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        drawn(root.fill(&WHITE))?;
        let area = titles(&root, &title, &subtitle)?;
        let plot_h = line_plot_height(&area);
        // Room above the data for the legend in the upper right.
        let legend_style = text(TICK_PX);
        let span = (highest - lowest).max(1.0);
        let lo = lowest - 0.06 * span;
        let hi = top_above_legend(lo, highest + 0.04 * span, plot_h, &legend_style, &legend);
        let (ylo, yhi, yticks, ystep) = axis(lo, hi, 11);
        let km = d1 - d0 > 2000.0;
        let (xticks, xstep) = ticks(d0, d1, 10);
        let (factor, unit) = if km { (0.001, "km") } else { (1.0, "m") };

        let mut chart = line_chart(
            &area,
            MARGIN_RIGHT,
            Scale::new(d0, d1, xticks),
            Scale::new(ylo, yhi, yticks),
        )?;
        let fx = |v: &f64| tick_label(v * factor, xstep * factor);
        let fy = |v: &f64| tick_label(*v, ystep);
        draw_axes(
            &mut chart,
            &format!("distance along the route ({unit})"),
            "altitude AMSL (m)",
            &fx,
            &fy,
        )?;

        // Pixels per metre along and up, to simplify the series by.
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let scale = [f64::from(w - 1) / (d1 - d0), f64::from(h - 1) / (yhi - ylo)];
        let series =
            |ys: &[f64]| -> Vec<[f64; 2]> { d.iter().zip(ys).map(|(&x, &y)| [x, y]).collect() };
        let pairs = |pts: Vec<[f64; 2]>| -> Vec<(f64, f64)> {
            pts.into_iter().map(|p| (p[0], p[1])).collect()
        };
        let mut terrain = series(&input.terrain_m);
        terrain.extend(input.glide.iter().map(|g| [g[0], g[1]]));
        let terrain = pairs(simplify(&terrain, scale, SIMPLIFY_PX));
        drawn(chart.draw_series(
            AreaSeries::new(terrain, ylo, fill(TERRAIN_FILL, 1.0)).border_style(stroke(
                TERRAIN_LINE,
                1.0,
                2,
            )),
        ))?
        .label(legend[0].clone())
        .legend(|(x, y)| {
            EmptyElement::at((x, y))
                + Rectangle::new([(0, -6), (SWATCH, 6)], fill(TERRAIN_FILL, 1.0))
                + Rectangle::new([(0, -6), (SWATCH, 6)], stroke(TERRAIN_LINE, 1.0, 1))
        });

        // The clearance band: terrain + clearance − tolerance … terrain + clearance.
        let upper = pairs(simplify(&series(&band_top), scale, SIMPLIFY_PX));
        let mut band = upper.clone();
        band.extend(
            pairs(simplify(&series(&band_bottom), scale, SIMPLIFY_PX))
                .into_iter()
                .rev(),
        );
        drawn(chart.draw_series(std::iter::once(Polygon::new(band, fill(GREEN, 0.3)))))?
            .label(legend[1].clone())
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + SWATCH, y + 6)], fill(GREEN, 0.3)));
        drawn(chart.draw_series(DashedLineSeries::new(upper, 5, 3, stroke(GREEN, 1.0, 1))))?;

        // The planned altitude; wider under a flown one, to show either side of it.
        let planned = stroke(BLUE, 1.0, if input.flown.is_some() { 6 } else { 3 });
        drawn(chart.draw_series(LineSeries::new(
            pairs(simplify(&series(&input.altitude_m), scale, SIMPLIFY_PX)),
            planned,
        )))?
        .label(legend[2].clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + SWATCH, y)], planned));

        // The flown altitude over the planned one.
        if let (Some(label), Some(f)) = (flown_label, &input.flown) {
            let pts: Vec<[f64; 2]> = f.points.iter().map(|p| [p.0, p.1]).collect();
            let pts = pairs(simplify(&pts, scale, SIMPLIFY_PX));
            drawn(chart.draw_series(LineSeries::new(pts, stroke(INK, 1.0, 2))))?
                .label(label)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + SWATCH, y)], stroke(INK, 1.0, 2))
                });
        }

        draw_frame(&root, &chart)?;

        // The legs the autopilot flies, and the waypoints, over the frame so that the first
        // and last (at the ends of the axis) show whole.
        if !input.waypoints.is_empty() {
            drawn(chart.draw_series(DashedLineSeries::new(
                input.waypoints.clone(),
                6,
                3,
                stroke(VERMILLION, 1.0, 1),
            )))?;
            drawn(chart.draw_series(input.waypoints.iter().map(|&w| {
                EmptyElement::at(w)
                    + Circle::new((0, 0), WAYPOINT_R + 1, fill(WHITE, 1.0))
                    + Circle::new((0, 0), WAYPOINT_R, fill(VERMILLION, 1.0))
            })))?
            .label(legend[3].clone())
            .legend(|(x, y)| {
                EmptyElement::at((x, y))
                    + DashedPathElement::new(
                        [(0, 0), (SWATCH, 0)],
                        6,
                        3,
                        stroke(VERMILLION, 1.0, 1),
                    )
                    + Circle::new((SWATCH / 2, 0), WAYPOINT_R, fill(VERMILLION, 1.0))
            });
        }
        if let (Some(label), Some(touchdown)) = (glide_label, input.glide.last()) {
            let glide: Vec<[f64; 2]> = input.glide.iter().map(|g| [g[0], g[2]]).collect();
            drawn(chart.draw_series(LineSeries::new(
                pairs(simplify(&glide, scale, SIMPLIFY_PX)),
                stroke(VERMILLION, 1.0, 2),
            )))?
            .label(label)
            .legend(|(x, y)| {
                PathElement::new(vec![(x, y), (x + SWATCH, y)], stroke(VERMILLION, 1.0, 2))
            });
            drawn(chart.draw_series(std::iter::once(
                EmptyElement::at((touchdown[0], touchdown[2]))
                    + Rectangle::new(
                        [(-WAYPOINT_R, -WAYPOINT_R), (WAYPOINT_R, WAYPOINT_R)],
                        fill(VERMILLION, 1.0),
                    ),
            )))?;
        }
        draw_corner_legend(&mut chart, legend_style)?;
        drawn(root.present())?;
    }
    Ok(svg)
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
    if let Some(f) = &input.flown {
        for (i, p) in f.points.iter().enumerate() {
            finite(&format!("profile.flown.points[{i}].distance_m"), p.0)?;
            finite(&format!("profile.flown.points[{i}].alt_m"), p.1)?;
        }
        if let Some(h) = f.least_height_m {
            finite("profile.flown.least_height_m", h)?;
        }
    }
    for (i, g) in input.glide.iter().enumerate() {
        for v in g {
            finite(&format!("profile.glide[{i}]"), *v)?;
        }
    }
    if let Some(i) = input.glide.windows(2).position(|w| w[1][0] < w[0][0]) {
        return Err(SvgError::new(
            format!("profile.glide[{}]", i + 1),
            "its distances along the route must not decrease",
        ));
    }
    Ok(())
}
