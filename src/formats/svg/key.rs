//! The map's key and styles: the band colours, the markers shared by the map and its legend,
//! the legend entries (the geofence's among them), the colour bar of the contour levels and the scale bar.

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::chart::{
    anchored, bold, drawn, fill, legend_entry, stroke, text, Area, BackendCoord, Chart, BLUE,
    BORDER, INK, NOTE, SMALL_PX, SWATCH, TICK_PX,
};
use super::fence;
use super::map::MapInput;
use super::place::{text_width, Placer};
use super::{metres, pretty, SvgError};

/// Light-to-dark sequential colours for the bands (ColorBrewer's YlOrRd, softened): low risk
/// stays pale so that the paths and labels stand out, and lightness falls steadily, which reads
/// in grey and with any colour-vision deficiency.
const RAMP: [(u8, u8, u8); 9] = [
    (255, 255, 242),
    (255, 243, 200),
    (253, 224, 165),
    (250, 196, 138),
    (245, 160, 112),
    (232, 120, 92),
    (207, 82, 80),
    (166, 48, 72),
    (110, 22, 60),
];

/// The colour at `t` ∈ [0, 1] along [`RAMP`].
fn ramp(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0) * (RAMP.len() - 1) as f64;
    let k = (t.floor() as usize).min(RAMP.len() - 2);
    let f = t - k as f64;
    let (a, b) = (RAMP[k], RAMP[k + 1]);
    let mix = |x: u8, y: u8| (x as f64 + f * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The fill of band `band` of `n + 1` (band 0 below the lowest of `n` levels).
pub(super) fn band_fill(band: usize, n: usize) -> ShapeStyle {
    fill(ramp(band as f64 / n.max(1) as f64), 1.0)
}

/// The contour outlines' brown.
pub(super) const CONTOUR_LINE: RGBColor = RGBColor(0x5a, 0x3a, 0x1a);

/// The faint extremals' colour, and how faint: a sweep of 64 paths would otherwise hatch the
/// map dark, so the more paths the fainter each.
pub(super) const FAMILY: RGBColor = RGBColor(0x1b, 0x2a, 0x49);
pub(super) fn family_opacity(n: usize) -> f64 {
    (0.45 * (5.0 / n.max(1) as f64).sqrt()).clamp(0.12, 0.45)
}

/// The planned path's stroke.
pub(super) fn route_style() -> ShapeStyle {
    stroke(BLUE, 1.0, 3)
}

/// The planned path's stroke under a flown track: wider, to show on both sides of it.
pub(super) fn route_under_flown_style() -> ShapeStyle {
    stroke(BLUE, 1.0, 6)
}

/// The flown track's stroke over the route.
pub(super) fn flown_style() -> ShapeStyle {
    stroke(INK, 1.0, 2)
}

/// The flown track's stroke before and after the route (dashed).
pub(super) fn flown_off_route_style() -> ShapeStyle {
    stroke(INK, 0.8, 1)
}

/// The pale box behind a label on the map.
pub(super) fn backing() -> ShapeStyle {
    fill(WHITE, 0.72)
}

/// Marker sizes in pixels: waypoint radius, hazard cross half-size, start and goal radius.
pub(super) const WAYPOINT_R: i32 = 4;
pub(super) const HAZARD_R: i32 = 5;
pub(super) const END_R: i32 = 8;

/// The map's markers, centred on the point they mark (data coordinates on the map, pixels in
/// the legend).
pub(super) mod marker {
    use super::super::chart::{fill, stroke, BackendCoord, GREEN, INK, PURPLE};
    use super::{END_R, HAZARD_R, WAYPOINT_R};
    use plotters::element::ComposedElement;
    use plotters::prelude::*;

    /// Two shapes drawn at one point, the second over the first.
    pub type Pair<C, DB, A, B> = ComposedElement<C, DB, A, B>;
    type Dot = Circle<BackendCoord, i32>;
    type Arms = Cross<BackendCoord, i32>;
    type Outlined = (Polygon<BackendCoord>, PathElement<BackendCoord>);

    /// A white dot ringed in ink.
    pub fn waypoint<C, DB: DrawingBackend>(at: C) -> Pair<C, DB, Dot, Dot> {
        EmptyElement::at(at)
            + Circle::new((0, 0), WAYPOINT_R, fill(WHITE, 1.0))
            + Circle::new((0, 0), WAYPOINT_R, stroke(INK, 1.0, 1))
    }

    /// A diagonal ink cross on a white under-stroke, visible on the darkest band.
    pub fn hazard<C, DB: DrawingBackend>(at: C) -> Pair<C, DB, Arms, Arms> {
        EmptyElement::at(at)
            + Cross::new((0, 0), HAZARD_R, stroke(WHITE, 1.0, 5))
            + Cross::new((0, 0), HAZARD_R, stroke(INK, 1.0, 2))
    }

    /// A green upward triangle with its centroid on the start.
    pub fn start<C, DB: DrawingBackend>(
        at: C,
    ) -> Pair<C, DB, Polygon<BackendCoord>, PathElement<BackendCoord>> {
        let (h, w) = (END_R / 2, (f64::from(END_R) * 0.866).round() as i32);
        let (fill, outline) = outlined(vec![(0, -END_R), (w, h), (-w, h)], GREEN);
        EmptyElement::at(at) + fill + outline
    }

    /// A reddish-purple five-pointed star on the goal.
    pub fn goal<C, DB: DrawingBackend>(
        at: C,
    ) -> Pair<C, DB, Polygon<BackendCoord>, PathElement<BackendCoord>> {
        let r = f64::from(END_R) + 1.5;
        let points = (0..10)
            .map(|k| {
                let rad = if k % 2 == 0 { r } else { r * 0.45 };
                let a = std::f64::consts::PI * (f64::from(k) / 5.0 - 0.5);
                (
                    (rad * a.cos()).round() as i32,
                    (rad * a.sin()).round() as i32,
                )
            })
            .collect();
        let (fill, outline) = outlined(points, PURPLE);
        EmptyElement::at(at) + fill + outline
    }

    /// A polygon filled with `colour`, and its ink outline.
    fn outlined(points: Vec<BackendCoord>, colour: RGBColor) -> Outlined {
        let mut ring = points.clone();
        ring.push(points[0]);
        (
            Polygon::new(points, fill(colour, 1.0)),
            PathElement::new(ring, stroke(INK, 1.0, 1)),
        )
    }
}

/// What a legend line shows beside its text.
#[derive(Debug, Clone, Copy)]
pub(super) enum Glyph {
    /// A line sample.
    Line(ShapeStyle),
    /// A dashed line sample.
    Dashed(ShapeStyle),
    /// Nothing: a second line of the entry above.
    Nothing,
    Waypoint,
    Hazard,
    Start,
    Goal,
    /// A filled swatch with its outline (an exclusion zone).
    Area(ShapeStyle, ShapeStyle),
    Rally,
    FenceReturn,
}

/// The legend of `input`: the lines, each with its glyph, most important first. Fails if
/// ∫ f dℓ along the path is not finite.
pub(super) fn legend(input: &MapInput) -> Result<Vec<(String, Glyph)>, SvgError> {
    let length_m: f64 = input
        .path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum::<f64>()
        * input.unit_m;
    let risk = input.field.path_integral(&input.path);
    if !risk.is_finite() {
        return Err(SvgError::new(
            "map.field",
            format!("∫ f dℓ along the path is {risk}: the hazard field must be finite on the path"),
        ));
    }
    let planned = match input.flown {
        Some(_) => route_under_flown_style(),
        None => route_style(),
    };
    let mut lines = vec![
        ("planned path".to_string(), Glyph::Line(planned)),
        (
            format!("{}, ∫f dℓ = {}", metres(length_m), pretty(risk, 3)),
            Glyph::Nothing,
        ),
    ];
    if let Some(f) = &input.flown {
        lines.push(("flown track, route".to_string(), Glyph::Line(flown_style())));
        if let Some(r) = f.risk {
            lines.push((format!("∫f dℓ = {} flown", pretty(r, 3)), Glyph::Nothing));
        }
        if f.route.start > 0 || f.route.end < f.track.len() {
            lines.push((
                "flown to and from the route".to_string(),
                Glyph::Dashed(flown_off_route_style()),
            ));
        }
    }
    if !input.family.is_empty() {
        let opacity = family_opacity(input.family.len()).max(0.3);
        lines.push((
            format!("other V̄ extremals ({})", input.family.len()),
            Glyph::Line(stroke(FAMILY, opacity, 1)),
        ));
    }
    if !input.waypoints.is_empty() {
        lines.push((
            format!("waypoints ({})", input.waypoints.len()),
            Glyph::Waypoint,
        ));
    }
    if !input.hazards.is_empty() {
        lines.push(("hazard centre".to_string(), Glyph::Hazard));
    }
    let zones = &input.fence.zones;
    let count = |inclusion: bool| zones.iter().filter(|z| z.inclusion() == inclusion).count();
    if count(false) > 0 {
        lines.push((
            format!("geofence: keep out ({})", count(false)),
            Glyph::Area(fence::exclusion_fill(), fence::exclusion_line()),
        ));
    }
    if count(true) > 0 {
        lines.push((
            format!("geofence: stay inside ({})", count(true)),
            Glyph::Dashed(fence::inclusion_line()),
        ));
    }
    if input.fence.return_point.is_some() {
        lines.push(("fence return point".to_string(), Glyph::FenceReturn));
    }
    if !input.fence.rally.is_empty() {
        lines.push((
            format!("rally points ({})", input.fence.rally.len()),
            Glyph::Rally,
        ));
    }
    lines.push(("start A".to_string(), Glyph::Start));
    lines.push(("goal B".to_string(), Glyph::Goal));
    Ok(lines)
}

/// The legend's entries, for plotters to draw with the series labels.
pub(super) fn draw_legend_entries<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    legend: &[(String, Glyph)],
) -> Result<(), SvgError> {
    // plotters gives the left end of the glyph's slot.
    let mid = |(x, y): BackendCoord| (x + SWATCH / 2, y);
    for (label, glyph) in legend.iter().cloned() {
        match glyph {
            Glyph::Line(style) => legend_entry(chart, label, move |(x, y)| {
                PathElement::new(vec![(x, y), (x + SWATCH, y)], style)
            })?,
            Glyph::Dashed(style) => legend_entry(chart, label, move |(x, y)| {
                DashedPathElement::new(vec![(x, y), (x + SWATCH, y)], 5, 4, style)
            })?,
            Glyph::Nothing => legend_entry(chart, label, EmptyElement::at)?,
            Glyph::Waypoint => legend_entry(chart, label, move |c| marker::waypoint(mid(c)))?,
            Glyph::Hazard => legend_entry(chart, label, move |c| marker::hazard(mid(c)))?,
            Glyph::Start => legend_entry(chart, label, move |c| marker::start(mid(c)))?,
            Glyph::Goal => legend_entry(chart, label, move |c| marker::goal(mid(c)))?,
            Glyph::Area(inside, outline) => legend_entry(chart, label, move |(x, y)| {
                let corners = [(x, y - 7), (x + SWATCH, y + 7)];
                EmptyElement::at((0, 0))
                    + Rectangle::new(corners, inside)
                    + Rectangle::new(corners, outline)
            })?,
            Glyph::Rally => legend_entry(chart, label, move |c| fence::marker::rally(mid(c)))?,
            Glyph::FenceReturn => {
                legend_entry(chart, label, move |c| fence::marker::fence_return(mid(c)))?
            }
        }
    }
    Ok(())
}

/// The bands' colours and their lower bounds, highest at the top, in the column at `x` from
/// `top` down to at most `bottom` (pixels of the picture).
pub(super) fn draw_colour_bar(
    root: &Area,
    levels: &[f64],
    x: i32,
    top: i32,
    bottom: i32,
) -> Result<(), SvgError> {
    let top_left = bold(TICK_PX).pos(Pos::new(HPos::Left, VPos::Top));
    drawn(root.draw(&Text::new(
        "hazard rate f (contours)",
        (x, top),
        top_left.clone(),
    )))?;
    let note_style = text(SMALL_PX)
        .color(&NOTE)
        .pos(Pos::new(HPos::Left, VPos::Top));
    if levels.is_empty() {
        drawn(root.draw(&Text::new(
            "f is flat over the map: no contours",
            (x, top + 24),
            note_style,
        )))?;
        return Ok(());
    }
    let n = levels.len() as i32;
    let band_h = ((bottom - top - 60) / (n + 1)).clamp(8, 22);
    let y0 = top + 26;
    // Band k (0 = below the first level) is drawn at row n − k.
    for k in 0..=n {
        let y = y0 + (n - k) * band_h;
        drawn(root.draw(&Rectangle::new(
            [(x, y), (x + 24, y + band_h)],
            band_fill(k as usize, levels.len()),
        )))?;
        drawn(root.draw(&Rectangle::new(
            [(x, y), (x + 24, y + band_h)],
            stroke(CONTOUR_LINE, 0.35, 1),
        )))?;
    }
    for (k, &level) in levels.iter().enumerate() {
        // Level k is the boundary between bands k and k + 1.
        let y = y0 + (n - k as i32) * band_h;
        drawn(root.draw(&PathElement::new(
            vec![(x + 24, y), (x + 29, y)],
            stroke(INK, 1.0, 1),
        )))?;
        drawn(root.draw(&Text::new(
            pretty(level, 2),
            (x + 33, y),
            anchored(&text(SMALL_PX), HPos::Left),
        )))?;
    }
    drawn(root.draw(&Text::new(
        "levels spaced evenly in log f",
        (x, y0 + (n + 1) * band_h + 10),
        note_style,
    )))?;
    Ok(())
}

/// A scale bar of a round length in the freest corner of the map.
pub(super) fn draw_scale_bar(root: &Area, m_per_px: f64, placer: &Placer) -> Result<(), SvgError> {
    // About a fifth of the plot wide, a length of 1, 2 or 5 × 10ᵏ metres.
    let want = placer.bounds().w / 5.0 * m_per_px;
    let mag = 10f64.powf(want.log10().floor());
    let len_m = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|f| f * mag)
        .rfind(|&l| l <= want)
        .unwrap_or(mag);
    let len_px = (len_m / m_per_px).round() as i32;
    // A round length: 500 m, 2 km.
    let label = if len_m >= 1000.0 {
        format!("{} km", len_m / 1000.0)
    } else {
        format!("{len_m} m")
    };
    let (w, h) = (
        f64::from(len_px).max(text_width(&label, TICK_PX)) + 20.0,
        36.0,
    );
    let r = placer.free_corner(w, h, 8.0);
    let (rx, ry) = (r.x.round() as i32, r.y.round() as i32);
    let (rw, rh) = (r.w.round() as i32, r.h.round() as i32);
    drawn(root.draw(&Rectangle::new(
        [(rx, ry), (rx + rw, ry + rh)],
        fill(WHITE, 0.8),
    )))?;
    drawn(root.draw(&Rectangle::new(
        [(rx, ry), (rx + rw, ry + rh)],
        stroke(BORDER, 1.0, 1),
    )))?;
    let (bx, by) = (rx + (rw - len_px) / 2, ry + rh - 10);
    drawn(root.draw(&Rectangle::new(
        [(bx, by - 5), (bx + len_px / 2, by)],
        fill(INK, 1.0),
    )))?;
    drawn(root.draw(&Rectangle::new(
        [(bx, by - 5), (bx + len_px, by)],
        stroke(INK, 1.0, 1),
    )))?;
    drawn(root.draw(&Text::new(
        label,
        (rx + rw / 2, by - 12),
        text(TICK_PX).pos(Pos::new(HPos::Center, VPos::Bottom)),
    )))?;
    Ok(())
}
