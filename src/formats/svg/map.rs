//! The risk contour map (paper Figs. 1 and 2): filled contour bands of f, the hazard centres,
//! the chosen path bold over the other V̄ extremals, waypoints, start and goal, axes in metres at
//! one scale on both axes, a scale bar, a colour bar and a legend; the geofence and rally points
//! when the mission has them.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::chart::{
    anchored, bold, draw_axes, draw_frame, drawn, legend_height, multiples, pixel, plot_rect,
    stroke, text, ticks, title_height, Chart, Scale, LABEL_PX, LEGEND_MARGIN, LEGEND_SLOT,
    SIMPLIFY_PX, TICK_PX, TITLE_PX,
};
use super::contour::{self, Grid};
use super::fence::{self, MapFence};
use super::key::{self, marker, END_R, HAZARD_R, WAYPOINT_R};
use super::place::{Placer, Rect};
use super::{finite, finite_points, tick_label, SvgError};
use crate::risk::Field;

/// Everything the map shows, in map units (filled by the caller from the plan).
#[derive(Debug, Clone)]
pub struct MapInput<'a> {
    /// The mission's name, for the title.
    pub name: String,
    /// Metres per map unit (`frame.unit_m`); the axes and the scale bar are in metres.
    pub unit_m: f64,
    /// The hazard field whose contours are drawn.
    pub field: &'a Field,
    /// The hazards' names and centres, map units.
    pub hazards: Vec<(String, [f64; 2])>,
    /// The chosen 2D path, start to goal, map units (at least 2 points).
    pub path: Vec<[f64; 2]>,
    /// The other extremals of the V̄ sweep (paper Fig. 2), drawn faint; may be empty.
    pub family: Vec<Vec<[f64; 2]>>,
    /// The waypoints' horizontal positions, map units; may be empty.
    pub waypoints: Vec<[f64; 2]>,
    /// Start A, map units.
    pub start: [f64; 2],
    /// Goal B, map units.
    pub goal: [f64; 2],
    /// What the vehicle flew, drawn over the plan; `None` for the plan alone.
    pub flown: Option<FlownMap>,
    /// The geofence and rally points ([`MapFence::new`] from the mission; default: none).
    pub fence: MapFence,
}

/// A flown track for the map.
#[derive(Debug, Clone, PartialEq)]
pub struct FlownMap {
    /// The track's horizontal positions in order, map units (at least 1 point).
    pub track: Vec<[f64; 2]>,
    /// The indices of `track` that fly the route, drawn solid; the rest (the climb from home,
    /// the way home) dashed.
    pub route: std::ops::Range<usize>,
    /// ∫ f dℓ flown over the route segment, map units, for the legend.
    pub risk: Option<f64>,
}

/// Picture width; the margins round the plot and its width, pixels.
const WIDTH: u32 = 900;
const MARGIN_TOP: u32 = 12;
const TITLE_GAP: u32 = 16;
const MARGIN_LEFT: u32 = 12;
const Y_LABELS: u32 = 80;
const PLOT_W: u32 = 560;
const X_LABELS: u32 = 52;
const MARGIN_BOTTOM: u32 = 14;
const PLOT_H_RANGE: [f64; 2] = [440.0, 760.0];
/// The gap between the plot and the column of legend and colour bar.
const COLUMN_GAP: i32 = 18;
/// Grid nodes across the map for the contours.
const GRID_N: usize = 200;
/// How many contour levels.
const LEVELS: usize = 10;
/// Pixels between grid lines, about.
const TICK_SPACING: f64 = 55.0;

/// The risk contour map of `input` as an SVG document.
///
/// Fails (never panics) for a path of fewer than 2 points, a non-finite coordinate anywhere, a
/// `unit_m` that is not positive, or a field that is not finite over the map.
pub fn map_svg(input: &MapInput) -> Result<String, SvgError> {
    check(input)?;
    let legend = key::legend(input)?;
    let legend_lines: Vec<String> = legend.iter().map(|l| l.0.clone()).collect();
    let u = input.unit_m;

    // The box round everything drawn, padded, in metres.
    let mut all: Vec<[f64; 2]> = vec![input.start, input.goal];
    all.extend(input.hazards.iter().map(|h| h.1));
    all.extend(&input.path);
    all.extend(input.family.iter().flatten());
    all.extend(&input.waypoints);
    all.extend(input.flown.iter().flat_map(|f| &f.track));
    all.extend(input.fence.extent());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in &all {
        x0 = x0.min(p[0] * u);
        x1 = x1.max(p[0] * u);
        y0 = y0.min(p[1] * u);
        y1 = y1.max(p[1] * u);
    }
    let span = (x1 - x0).max(y1 - y0);
    if span <= 0.0 {
        return Err(SvgError::new(
            "map.path",
            "start, goal, hazards and path are all one point: nothing to draw",
        ));
    }
    let pad = 0.1 * span;
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    // One scale on both axes: the plot's height follows the box within limits, and the box
    // widens to the plot's shape. plotters puts the ends of an axis on the centres of its first
    // and last pixels, so n pixels span n − 1 pixel widths.
    let plot_h = (f64::from(PLOT_W) * (y1 - y0) / (x1 - x0))
        .clamp(PLOT_H_RANGE[0], PLOT_H_RANGE[1])
        .round() as u32;
    let (wx, wy) = (f64::from(PLOT_W - 1), f64::from(plot_h - 1));
    let m_per_px = ((x1 - x0) / wx).max((y1 - y0) / wy);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (x0, x1) = (cx - m_per_px * wx / 2.0, cx + m_per_px * wx / 2.0);
    let (y0, y1) = (cy - m_per_px * wy / 2.0, cy + m_per_px * wy / 2.0);

    let grid_ny = ((GRID_N as f64) * wy / wx).round() as usize;
    let grid = Grid::sample(
        input.field,
        [x0 / u, x1 / u],
        [y0 / u, y1 / u],
        GRID_N,
        grid_ny,
    )
    .map_err(|(x, y, f)| {
        SvgError::new(
            "map.field",
            format!("f({x}, {y}) = {f}: the hazard field must be finite over the map"),
        )
    })?;
    let levels = contour::levels(&grid, LEVELS);

    // The same tick step on both axes, as on a map sheet: the coarser of plotters' choices.
    let count = |px: u32| (f64::from(px) / TICK_SPACING).round().max(3.0) as usize;
    let step = ticks(x0, x1, count(PLOT_W))
        .1
        .max(ticks(y0, y1, count(plot_h)).1);
    let km = (x1 - x0).max(y1 - y0) > 20_000.0;
    let (factor, unit) = if km { (0.001, "km") } else { (1.0, "m") };

    let title = format!("{} — risk map", input.name);
    let title_style = bold(TITLE_PX);
    let top = MARGIN_TOP + title_height(&title_style, &title) + TITLE_GAP;
    let height = top + plot_h + X_LABELS + MARGIN_BOTTOM;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        drawn(root.fill(&WHITE))?;
        let titled = drawn(root.margin(MARGIN_TOP, 0, 0, 0).titled(&title, title_style))?;
        let mut chart = drawn(
            ChartBuilder::on(&titled)
                .margin_top(TITLE_GAP)
                .margin_left(MARGIN_LEFT)
                .margin_right(WIDTH - MARGIN_LEFT - Y_LABELS - PLOT_W)
                .margin_bottom(MARGIN_BOTTOM)
                .x_label_area_size(X_LABELS)
                .y_label_area_size(Y_LABELS)
                .build_cartesian_2d(
                    Scale::new(x0, x1, multiples(x0, x1, step)),
                    Scale::new(y0, y1, multiples(y0, y1, step)),
                ),
        )?;
        // The scale was worked out for this size; plotters' layout must agree with it.
        let laid_out = chart.plotting_area().dim_in_pixel();
        if laid_out != (PLOT_W, plot_h) {
            return Err(SvgError::new(
                "svg",
                format!(
                    "plotters laid the map's plot out at {laid_out:?} px, not ({PLOT_W}, {plot_h}): \
                     the scale would differ between the axes"
                ),
            ));
        }
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let area = plot_rect(&chart);

        draw_bands(&mut chart, &grid, &levels, u, m_per_px)?;
        let fx = |v: &f64| tick_label(v * factor, step * factor);
        draw_axes(
            &mut chart,
            &format!("east of origin ({unit})"),
            &format!("north of origin ({unit})"),
            &fx,
            &fx,
        )?;
        let mut placer = Placer::new(area);
        fence::draw_zones(&mut chart, &input.fence, u, m_per_px)?;
        draw_paths(&mut chart, input, m_per_px, &mut placer)?;
        fence::draw_points(&mut chart, &input.fence, u, &mut placer)?;
        draw_marks(&mut chart, input, &mut placer)?;
        key::draw_scale_bar(&root, m_per_px, &placer)?;
        draw_frame(&root, &chart)?;

        // The right-hand column, a chart of its own with no axes: the legend, then the
        // colour bar.
        let (_, column) = root.split_horizontally(xs.end + COLUMN_GAP);
        let mut key_chart = drawn(
            ChartBuilder::on(&column)
                .margin_top(ys.start as u32)
                .build_cartesian_2d(Scale::new(0.0, 1.0, vec![]), Scale::new(0.0, 1.0, vec![])),
        )?;
        key::draw_legend_entries(&mut key_chart, &legend)?;
        let legend_style = text(TICK_PX);
        let margin = LEGEND_MARGIN;
        drawn(
            key_chart
                .configure_series_labels()
                .position(SeriesLabelPosition::Coordinate(0, 0))
                .legend_area_size(LEGEND_SLOT)
                .margin(margin)
                .label_font(legend_style.clone())
                .draw(),
        )?;
        let legend_h = legend_height(&legend_style, &legend_lines, margin);
        key::draw_colour_bar(
            &root,
            &levels,
            xs.end + COLUMN_GAP + margin,
            ys.start + legend_h + 16,
            ys.end,
        )?;
        drawn(root.present())?;
    }
    Ok(svg)
}

fn check(input: &MapInput) -> Result<(), SvgError> {
    if !(input.unit_m.is_finite() && input.unit_m > 0.0) {
        return Err(SvgError::new(
            "map.unit_m",
            format!("is {}: metres per map unit must be positive", input.unit_m),
        ));
    }
    if input.path.len() < 2 {
        return Err(SvgError::new(
            "map.path",
            format!("has {} point(s): a path needs at least 2", input.path.len()),
        ));
    }
    finite_points("map.path", &input.path)?;
    for (k, f) in input.family.iter().enumerate() {
        finite_points(&format!("map.family[{k}]"), f)?;
    }
    finite_points("map.waypoints", &input.waypoints)?;
    if let Some(f) = &input.flown {
        finite_points("map.flown.track", &f.track)?;
        if let Some(r) = f.risk {
            finite("map.flown.risk", r)?;
        }
    }
    fence::check(&input.fence)?;
    finite_points("map.start", &[input.start])?;
    finite_points("map.goal", &[input.goal])?;
    for (k, (name, c)) in input.hazards.iter().enumerate() {
        finite_points(&format!("map.hazards[{k}] ({name})"), &[*c])?;
    }
    for (k, s) in input.field.sources.iter().enumerate() {
        for (key, v) in [("a", s.a), ("b", s.b), ("c", s.c), ("d", s.d)] {
            finite(&format!("map.field.sources[{k}].{key}"), v)?;
        }
    }
    Ok(())
}

/// Map units to metres.
fn metres_of(points: &[[f64; 2]], u: f64) -> Vec<(f64, f64)> {
    points.iter().map(|p| (p[0] * u, p[1] * u)).collect()
}

/// The contour bands: the lowest band over the whole plot, then every ring filled with the
/// band inside it, each with a thin darker outline.
fn draw_bands(
    chart: &mut Chart,
    grid: &Grid,
    levels: &[f64],
    u: f64,
    m_per_px: f64,
) -> Result<(), SvgError> {
    let n = levels.len();
    let (xr, yr) = (chart.x_range(), chart.y_range());
    drawn(chart.draw_series(std::iter::once(Rectangle::new(
        [(xr.start, yr.start), (xr.end, yr.end)],
        key::band_fill(0, n),
    ))))?;
    let px_per_unit = u / m_per_px;
    for patch in contour::patches(grid, levels) {
        let mut ring = patch.ring.clone();
        ring.push(ring[0]);
        let ring = contour::simplify(&ring, [px_per_unit; 2], SIMPLIFY_PX);
        if ring.len() < 4 {
            continue;
        }
        let pts = metres_of(&ring, u);
        drawn(chart.draw_series([
            Polygon::new(pts[..pts.len() - 1].to_vec(), key::band_fill(patch.band, n)).into_dyn(),
            PathElement::new(pts, stroke(key::CONTOUR_LINE, 0.35, 1)).into_dyn(),
        ]))?;
    }
    Ok(())
}

/// The faint family, then the chosen path bold on a white casing.
fn draw_paths(
    chart: &mut Chart,
    input: &MapInput,
    m_per_px: f64,
    placer: &mut Placer,
) -> Result<(), SvgError> {
    let u = input.unit_m;
    let px_per_unit = u / m_per_px;
    let to_px = |chart: &Chart, pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter().map(|&p| pixel(chart, p)).collect()
    };
    if !input.family.is_empty() {
        let style = stroke(key::FAMILY, key::family_opacity(input.family.len()), 1);
        // A label may hide a faint line or two of a large family rather than the route: the
        // whole family weighs a few paths.
        let weight = (2.0 / input.family.len() as f64).min(0.3);
        for path in &input.family {
            let pts = metres_of(&contour::simplify(path, [px_per_unit; 2], SIMPLIFY_PX), u);
            placer.avoid_line(&to_px(chart, &pts), weight);
            drawn(chart.draw_series(std::iter::once(PathElement::new(pts, style))))?;
        }
    }
    let pts = metres_of(
        &contour::simplify(&input.path, [px_per_unit; 2], SIMPLIFY_PX),
        u,
    );
    placer.avoid_line(&to_px(chart, &pts), 1.0);
    // Under a flown track the planned path widens, so that it shows either side of a track
    // that follows it.
    let (casing, route) = match input.flown {
        Some(_) => (9, key::route_under_flown_style()),
        None => (7, key::route_style()),
    };
    drawn(chart.draw_series([
        PathElement::new(pts.clone(), stroke(WHITE, 0.85, casing)),
        PathElement::new(pts, route),
    ]))?;
    if let Some(f) = &input.flown {
        let n = f.track.len();
        let (a, b) = (f.route.start.min(n), f.route.end.min(n));
        let part = |r: std::ops::Range<usize>| {
            metres_of(
                &contour::simplify(&f.track[r], [px_per_unit; 2], SIMPLIFY_PX),
                u,
            )
        };
        // Off the route: before it (through its first point) and after it (from its last).
        for r in [0..(a + 1).min(n), b.saturating_sub(1)..n] {
            if r.len() < 2 {
                continue;
            }
            let pts = part(r);
            placer.avoid_line(&to_px(chart, &pts), 0.5);
            drawn(chart.draw_series(std::iter::once(DashedPathElement::new(
                pts,
                5,
                4,
                key::flown_off_route_style(),
            ))))?;
        }
        if b > a {
            let pts = part(a..b);
            placer.avoid_line(&to_px(chart, &pts), 1.0);
            drawn(chart.draw_series(std::iter::once(PathElement::new(pts, key::flown_style()))))?;
        }
    }
    Ok(())
}

/// Waypoints, hazard centres, start and goal, and their labels (placed clear of each other).
fn draw_marks(chart: &mut Chart, input: &MapInput, placer: &mut Placer) -> Result<(), SvgError> {
    let u = input.unit_m;
    let m = |p: [f64; 2]| (p[0] * u, p[1] * u);
    let px = |chart: &Chart, p: [f64; 2]| pixel(chart, m(p));
    for &w in &input.waypoints {
        placer.block(Rect::square(px(chart, w), f64::from(WAYPOINT_R)));
    }
    drawn(chart.draw_series(input.waypoints.iter().map(|&w| marker::waypoint(m(w)))))?;

    for &c in input
        .hazards
        .iter()
        .map(|h| &h.1)
        .chain([&input.start, &input.goal])
    {
        placer.block(Rect::square(px(chart, c), f64::from(HAZARD_R)));
    }
    drawn(chart.draw_series(input.hazards.iter().map(|h| marker::hazard(m(h.1)))))?;
    drawn(chart.draw_series(std::iter::once(marker::start(m(input.start)))))?;
    drawn(chart.draw_series(std::iter::once(marker::goal(m(input.goal)))))?;

    // Start and goal first: they matter most, so they get the best spots.
    let label_px = LABEL_PX - 1.0;
    let ends = [(input.start, "A (start)"), (input.goal, "B (goal)")];
    for (c, label) in ends {
        let at = px(chart, c);
        let spot = placer.place(at, f64::from(END_R), label, label_px, true);
        drawn(chart.draw_series(std::iter::once(
            EmptyElement::at(m(c))
                + Rectangle::new(spot.backing(at), key::backing())
                + Text::new(
                    label.to_string(),
                    spot.offset,
                    anchored(&bold(label_px), spot.anchor),
                ),
        )))?;
    }
    for (name, c) in &input.hazards {
        let at = px(chart, *c);
        let spot = placer.place(at, f64::from(HAZARD_R), name, label_px, false);
        drawn(chart.draw_series(std::iter::once(
            EmptyElement::at(m(*c))
                + Rectangle::new(spot.backing(at), key::backing())
                + Text::new(
                    name.clone(),
                    spot.offset,
                    anchored(&text(label_px), spot.anchor),
                ),
        )))?;
    }
    Ok(())
}
