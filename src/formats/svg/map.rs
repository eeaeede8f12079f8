//! The risk contour map (paper Figs. 1 and 2): filled contour bands of f, the hazard centres,
//! the chosen path bold over the other V̄ extremals, waypoints, start and goal, axes in metres at
//! one scale on both axes, a scale bar, a colour bar and a legend.

use super::axes::{self, marker, Axis, Rect, Scale};
use super::contour::{self, Grid};
use super::doc::{self, num, Anchor, Doc, BLUE, INK, LABEL_PX, TICK_PX, TITLE_PX};
use super::key::{
    at, draw_colour_bar, family_opacity, goal_attrs, hazard_attrs, legend, ramp, start_attrs,
    waypoint_attrs, END_R, FAMILY, HAZARD_R, WAYPOINT_R,
};
use super::place::Placer;
use super::{finite, finite_points, SvgError};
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
}

/// Picture width and the plot area's place in it, pixels.
const WIDTH: f64 = 900.0;
const PLOT_LEFT: f64 = 92.0;
const PLOT_TOP: f64 = 58.0;
const PLOT_W: f64 = 560.0;
const BOTTOM: f64 = 68.0;
const PLOT_H_RANGE: [f64; 2] = [440.0, 760.0];
/// Grid nodes across the map for the contours.
const GRID_N: usize = 200;
/// How many contour levels.
const LEVELS: usize = 10;

/// The risk contour map of `input` as an SVG document.
///
/// Fails (never panics) for a path of fewer than 2 points, a non-finite coordinate anywhere, a
/// `unit_m` that is not positive, or a field that is not finite over the map.
pub fn map_svg(input: &MapInput) -> Result<String, SvgError> {
    check(input)?;
    let entries = legend(input)?;
    let u = input.unit_m;

    // The box round everything drawn, padded, in metres.
    let mut all: Vec<[f64; 2]> = vec![input.start, input.goal];
    all.extend(input.hazards.iter().map(|h| h.1));
    all.extend(&input.path);
    all.extend(input.family.iter().flatten());
    all.extend(&input.waypoints);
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
    let (mut x0, mut x1, mut y0, mut y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    // One scale on both axes: the plot's height follows the box within limits, and the box
    // widens to the plot's shape.
    let plot_h = (PLOT_W * (y1 - y0) / (x1 - x0)).clamp(PLOT_H_RANGE[0], PLOT_H_RANGE[1]);
    let m_per_px = ((x1 - x0) / PLOT_W).max((y1 - y0) / plot_h);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (x0, x1) = (cx - m_per_px * PLOT_W / 2.0, cx + m_per_px * PLOT_W / 2.0);
    (y0, y1) = (cy - m_per_px * plot_h / 2.0, cy + m_per_px * plot_h / 2.0);
    let area = Rect {
        x: PLOT_LEFT,
        y: PLOT_TOP,
        w: PLOT_W,
        h: plot_h,
    };
    let height = PLOT_TOP + plot_h + BOTTOM;
    let sx = Scale {
        d0: x0,
        d1: x1,
        p0: area.x,
        p1: area.right(),
    };
    let sy = Scale {
        d0: y0,
        d1: y1,
        p0: area.bottom(),
        p1: area.y,
    };
    // Map units → pixels.
    let px = |p: [f64; 2]| (sx.px(p[0] * u), sy.px(p[1] * u));

    let grid_ny = ((GRID_N as f64) * plot_h / PLOT_W).round() as usize;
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

    let mut doc = Doc::new(WIDTH, height, &format!("{} — risk map", input.name));
    doc.text(
        (WIDTH / 2.0, 32.0),
        TITLE_PX,
        Anchor::Middle,
        &format!("{} — risk map", input.name),
        "class=\"title\" font-weight=\"bold\"",
    );

    let (km, factor) = if (x1 - x0).max(y1 - y0) > 20_000.0 {
        (true, 0.001)
    } else {
        (false, 1.0)
    };
    let target = |len_px: f64| (len_px / 80.0).round().max(3.0) as usize;
    let xstep = axes::nice_step(x1 - x0, target(PLOT_W));
    let ystep = axes::nice_step(y1 - y0, target(plot_h));
    // The same step on both axes, as on a map sheet.
    let step = xstep.max(ystep);
    let x_axis = Axis {
        scale: sx,
        ticks: axes::ticks(x0, x1, step),
        step,
        label_factor: factor,
        title: if km {
            "east of origin (km)"
        } else {
            "east of origin (m)"
        },
    };
    let y_axis = Axis {
        scale: sy,
        ticks: axes::ticks(y0, y1, step),
        step,
        label_factor: factor,
        title: if km {
            "north of origin (km)"
        } else {
            "north of origin (m)"
        },
    };

    let clip = doc.clip_rect(area.x, area.y, area.w, area.h);
    doc.open_group(&format!("class=\"plot\" clip-path=\"{clip}\""));
    draw_bands(&mut doc, &grid, &levels, area, &px);
    axes::draw_grid(&mut doc, area, &x_axis, &y_axis);
    let mut placer = Placer::new(area);
    draw_paths(&mut doc, input, &px, &mut placer);
    draw_marks(&mut doc, input, &px, &mut placer);
    draw_scale_bar(&mut doc, m_per_px, &placer);
    doc.close_group();
    axes::draw_frame(&mut doc, area, &x_axis, &y_axis);

    // The right-hand column: legend, then the colour bar.
    let col_x = area.right() + 26.0;
    let legend_h = axes::legend_column(&mut doc, col_x, area.y, &entries);
    draw_colour_bar(
        &mut doc,
        &levels,
        col_x,
        area.y + legend_h + 22.0,
        area.bottom(),
    );
    Ok(doc.finish())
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

/// Filled contour bands, lowest first, each with a thin darker outline.
fn draw_bands(
    doc: &mut Doc,
    grid: &Grid,
    levels: &[f64],
    area: Rect,
    px: &dyn Fn([f64; 2]) -> (f64, f64),
) {
    let n = levels.len();
    doc.rect(
        area.x,
        area.y,
        area.w,
        area.h,
        &format!("class=\"band\" fill=\"{}\"", ramp(0.0)),
    );
    for (k, &level) in levels.iter().enumerate() {
        let rings: Vec<Vec<(f64, f64)>> = contour::superlevel_rings(grid, level)
            .iter()
            .map(|ring| {
                let mut pts: Vec<(f64, f64)> = ring.iter().map(|&p| px(p)).collect();
                pts.push(pts[0]);
                let mut s = doc::simplify(&pts, 0.3);
                s.pop();
                s
            })
            .filter(|r| r.len() >= 3)
            .collect();
        if rings.is_empty() {
            continue;
        }
        doc.rings(
            &rings,
            &format!(
                "class=\"contour\" data-level=\"{level}\" fill=\"{}\" fill-rule=\"evenodd\" \
                 stroke=\"#5a3a1a\" stroke-opacity=\"0.35\" stroke-width=\"0.7\"",
                ramp((k + 1) as f64 / n as f64)
            ),
        );
    }
}

/// The faint family, then the chosen path bold on a white casing.
fn draw_paths(
    doc: &mut Doc,
    input: &MapInput,
    px: &dyn Fn([f64; 2]) -> (f64, f64),
    placer: &mut Placer,
) {
    if !input.family.is_empty() {
        doc.open_group(&format!(
            "class=\"family\" stroke=\"{FAMILY}\" stroke-opacity=\"{}\" stroke-width=\"1.2\" \
             stroke-linejoin=\"round\"",
            num(family_opacity(input.family.len()))
        ));
        for path in &input.family {
            let pts: Vec<(f64, f64)> = path.iter().map(|&p| px(p)).collect();
            let pts = doc::simplify(&pts, 0.25);
            placer.avoid_line(&pts, 0.3);
            doc.polyline(&pts, "class=\"extremal\"");
        }
        doc.close_group();
    }
    // Every point of the chosen path is kept, so the picture is the path itself.
    let pts: Vec<(f64, f64)> = input.path.iter().map(|&p| px(p)).collect();
    placer.avoid_line(&pts, 1.0);
    doc.polyline(
        &pts,
        "class=\"route-casing\" stroke=\"#ffffff\" stroke-width=\"6.5\" stroke-linejoin=\"round\" \
         stroke-linecap=\"round\" stroke-opacity=\"0.85\"",
    );
    doc.polyline(
        &pts,
        &format!(
            "class=\"route\" stroke=\"{BLUE}\" stroke-width=\"3.2\" stroke-linejoin=\"round\" \
             stroke-linecap=\"round\""
        ),
    );
}

/// Waypoints, hazard centres, start and goal, and their labels (placed clear of each other).
fn draw_marks(
    doc: &mut Doc,
    input: &MapInput,
    px: &dyn Fn([f64; 2]) -> (f64, f64),
    placer: &mut Placer,
) {
    let square = |c: (f64, f64), r: f64| Rect {
        x: c.0 - r,
        y: c.1 - r,
        w: 2.0 * r,
        h: 2.0 * r,
    };
    doc.open_group(&format!("class=\"waypoints\" {}", waypoint_attrs()));
    for &w in &input.waypoints {
        let c = px(w);
        placer.block(square(c, WAYPOINT_R));
        doc.circle(c, WAYPOINT_R, "class=\"waypoint\"");
    }
    doc.close_group();

    let hazards: Vec<(f64, f64)> = input.hazards.iter().map(|h| px(h.1)).collect();
    let (a, b) = (px(input.start), px(input.goal));
    for &c in hazards.iter().chain([&a, &b]) {
        placer.block(square(c, HAZARD_R));
    }
    doc.open_group("class=\"hazards\"");
    let cross = marker::cross(HAZARD_R);
    for &c in &hazards {
        // A white under-stroke keeps the cross visible on the darkest band.
        doc.path(
            &cross,
            &format!(
                "{} stroke=\"#ffffff\" stroke-width=\"5\" stroke-linecap=\"round\"",
                at(c)
            ),
        );
        doc.path(
            &cross,
            &format!("class=\"hazard\" {} {}", at(c), hazard_attrs()),
        );
    }
    doc.close_group();
    doc.path(
        &marker::triangle(END_R),
        &format!("class=\"start\" {} {}", at(a), start_attrs()),
    );
    doc.path(
        &marker::star(END_R + 1.5),
        &format!("class=\"goal\" {} {}", at(b), goal_attrs()),
    );

    // Start and goal first: they matter most, so they get the best spots.
    let ends = [
        (a, "A (start)", "start-label"),
        (b, "B (goal)", "goal-label"),
    ];
    for (c, text, class) in ends {
        let spot = placer.place(c, END_R, text, LABEL_PX - 1.0);
        doc.halo_text(
            spot.at,
            LABEL_PX - 1.0,
            spot.anchor,
            text,
            &format!("class=\"{class}\" font-weight=\"bold\""),
        );
    }
    for (&c, (name, _)) in hazards.iter().zip(&input.hazards) {
        let spot = placer.place(c, HAZARD_R, name, LABEL_PX - 1.0);
        doc.halo_text(
            spot.at,
            LABEL_PX - 1.0,
            spot.anchor,
            name,
            "class=\"hazard-label\"",
        );
    }
}

/// A scale bar of a round length in the freest corner of the map.
fn draw_scale_bar(doc: &mut Doc, m_per_px: f64, placer: &Placer) {
    // About a fifth of the plot wide, a length of 1, 2 or 5 × 10ᵏ metres.
    let want = PLOT_W / 5.0 * m_per_px;
    let mag = 10f64.powf(want.log10().floor());
    let len_m = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|f| f * mag)
        .rfind(|&l| l <= want)
        .unwrap_or(mag);
    let len_px = len_m / m_per_px;
    // A round length: 500 m, 2 km.
    let label = if len_m >= 1000.0 {
        format!("{} km", len_m / 1000.0)
    } else {
        format!("{len_m} m")
    };
    let (w, h) = (len_px.max(doc::text_width(&label, TICK_PX)) + 20.0, 36.0);
    let r = placer.free_corner(w, h, 8.0);
    doc.open_group("class=\"scale-bar\"");
    doc.rect(
        r.x,
        r.y,
        r.w,
        r.h,
        "fill=\"#ffffff\" fill-opacity=\"0.8\" stroke=\"#999999\" stroke-width=\"0.8\" rx=\"3\"",
    );
    let (bx, by) = (r.x + (r.w - len_px) / 2.0, r.bottom() - 10.0);
    doc.rect(
        bx,
        by - 5.0,
        len_px / 2.0,
        5.0,
        &format!("class=\"scale-bar-half\" fill=\"{INK}\""),
    );
    doc.rect(
        bx,
        by - 5.0,
        len_px,
        5.0,
        &format!(
            "class=\"scale-bar-bar\" data-length-m=\"{len_m}\" fill=\"none\" stroke=\"{INK}\" stroke-width=\"1\""
        ),
    );
    doc.text(
        (r.x + r.w / 2.0, by - 10.0),
        TICK_PX,
        Anchor::Middle,
        &label,
        "class=\"scale-bar-label\"",
    );
    doc.close_group();
}
