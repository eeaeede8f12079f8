//! What the three pictures share on top of `plotters`: the font and colours, the axis type that
//! maps data to the nearest whole pixel with our tick values, the ticks themselves, titles,
//! legend lines, and turning a drawing error into an [`SvgError`].

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::place::Rect;
use super::SvgError;

/// The font stack of every text: DejaVu Sans first (it has V̄, ∫, ℓ and the subscripts of J_aux),
/// then the usual sans-serif fonts. The SVG backend writes it into each `<text>` element, so the
/// text stays text and no font file is needed.
pub(super) const FONT: &str = "DejaVu Sans, Verdana, Helvetica, Arial, sans-serif";

/// Title, axis-title, tick-label and small-text sizes in pixels (sizes whose plotters size
/// divides back exactly, see [`size`]: 13 and 15 do not).
pub(super) const TITLE_PX: f64 = 20.0;
pub(super) const LABEL_PX: f64 = 15.5;
pub(super) const TICK_PX: f64 = 12.5;
pub(super) const SMALL_PX: f64 = 12.0;

/// Text colour, grid lines, and the grey of notes.
pub(super) const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);
pub(super) const GRID: RGBColor = RGBColor(0xd9, 0xd9, 0xd9);
pub(super) const NOTE: RGBColor = RGBColor(0x55, 0x55, 0x55);
/// The grey border of boxes over a plot (legend, scale bar).
pub(super) const BORDER: RGBColor = RGBColor(0x99, 0x99, 0x99);

/// Okabe–Ito colours: distinguishable with every common colour-vision deficiency.
pub(super) const BLUE: RGBColor = RGBColor(0x00, 0x72, 0xB2);
pub(super) const ORANGE: RGBColor = RGBColor(0xE6, 0x9F, 0x00);
pub(super) const VERMILLION: RGBColor = RGBColor(0xD5, 0x5E, 0x00);
pub(super) const GREEN: RGBColor = RGBColor(0x00, 0x9E, 0x73);
/// Reddish purple, the goal's marker.
pub(super) const PURPLE: RGBColor = RGBColor(0xCC, 0x79, 0xA7);

/// A text style of `px` pixels in [`FONT`] and [`INK`].
pub(super) fn text(px: f64) -> TextStyle<'static> {
    FontDesc::new(FontFamily::Name(FONT), size(px), FontStyle::Normal).color(&INK)
}

/// [`text`] in bold.
pub(super) fn bold(px: f64) -> TextStyle<'static> {
    FontDesc::new(FontFamily::Name(FONT), size(px), FontStyle::Bold).color(&INK)
}

/// The plotters font size for text of `px` pixels. plotters writes `font-size` as its size ÷
/// 1.24 (its em box), so this is `px × 1.24`, nudged by a few units in the last place so that
/// the division gives back `px` exactly: `font-size="12.5"`, not `"12.500000000000002"`. (No
/// such nudge exists for some sizes, 13 and 15 among them; they are not used.)
fn size(px: f64) -> f64 {
    let s = px * 1.24;
    (-64i64..=64)
        .map(|k| f64::from_bits((s.to_bits() as i64 + k) as u64))
        .find(|c| c / 1.24 == px)
        .unwrap_or(s)
}

/// A stroke of `width` whole pixels (all plotters draws) in `colour`, `opacity` 0 … 1.
pub(super) fn stroke(colour: RGBColor, opacity: f64, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: colour.mix(opacity),
        filled: false,
        stroke_width: width,
    }
}

/// A fill in `colour`, `opacity` 0 … 1.
pub(super) fn fill(colour: RGBColor, opacity: f64) -> ShapeStyle {
    ShapeStyle {
        color: colour.mix(opacity),
        filled: true,
        stroke_width: 0,
    }
}

/// One axis as plotters sees it: the data range `[lo, hi]` across the plot, and the tick values.
///
/// plotters' own `f64` axis truncates a value to the pixel below it; this one rounds to the
/// nearest pixel, so that every mark is within half a pixel of where the axis puts it, on both
/// axes alike. The grid has lines at the ticks only (no light lines between them).
#[derive(Debug, Clone)]
pub(super) struct Scale {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Scale {
    /// An axis over `[lo, hi]` (`lo < hi`) with ticks at `ticks`.
    pub(super) fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Scale {
        Scale { lo, hi, ticks }
    }
}

impl Ranged for Scale {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = (v - self.lo) / (self.hi - self.lo);
        limit.0 + (t * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

/// The round tick values plotters chooses for `[lo, hi]` (at most `n`), and their step.
pub(super) fn ticks(lo: f64, hi: f64, n: usize) -> (Vec<f64>, f64) {
    let values = RangedCoordf64::from(lo..hi).key_points(n.max(2));
    let step = match values.as_slice() {
        [a, b, ..] => round_sig(b - a),
        _ => hi - lo,
    };
    (values, step)
}

/// An axis over `[lo, hi]` widened out to multiples of plotters' step for about `n` ticks:
/// the range, its ticks and their step.
pub(super) fn axis(lo: f64, hi: f64, n: usize) -> (f64, f64, Vec<f64>, f64) {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        // One value: a range round it, a tenth of its size (or of 1).
        let half = lo.abs().max(1.0) * 0.05;
        (lo - half, hi + half)
    };
    let step = ticks(lo, hi, n).1;
    let (lo, hi) = ((lo / step).floor() * step, (hi / step).ceil() * step);
    (lo, hi, multiples(lo, hi, step), step)
}

/// The multiples of `step` in `[lo, hi]`, e.g. to give a second axis the step of the first.
pub(super) fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| round_sig(k as f64 * step)).collect()
}

/// `v` to 12 significant digits: 0.3, not 0.30000000000000004.
fn round_sig(v: f64) -> f64 {
    format!("{v:.11e}").parse().unwrap_or(v)
}

/// A point in pixels of the picture (plotters' backend coordinates).
pub(super) type BackendCoord = (i32, i32);

/// The whole picture, in pixels.
pub(super) type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;
/// A chart on it, in data coordinates.
pub(super) type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<Scale, Scale>>;

/// The height plotters' `titled` takes for `title` in `style`: the text's height and up to
/// 5 px above and below it (plotters' own rule), so that a plot's place can be worked out
/// before plotters lays it out.
pub(super) fn title_height(style: &TextStyle, title: &str) -> u32 {
    let h = style.font.box_size(title).map(|b| b.1).unwrap_or(0);
    h + 2 * (h / 2).min(5)
}

/// The picture's title and, under it, a note in grey; returns the area below them.
pub(super) fn titles<'b>(root: &Area<'b>, title: &str, note: &str) -> Result<Area<'b>, SvgError> {
    let area = drawn(root.margin(10, 0, 0, 0).titled(title, bold(TITLE_PX)))?;
    drawn(area.titled(note, text(TICK_PX).color(&NOTE)))
}

/// `style` anchored at its `h` end and vertical middle.
pub(super) fn anchored(style: &TextStyle<'static>, h: HPos) -> TextStyle<'static> {
    style.pos(Pos::new(h, VPos::Center))
}

/// How far a drawn line may stray from the data it stands for, pixels. plotters puts every
/// vertex on a whole pixel, so dense vertices would draw a staircase; simplified, the lines
/// run smooth between vertices of the data itself.
pub(super) const SIMPLIFY_PX: f64 = 0.5;
/// A legend's glyphs are `SWATCH` pixels wide in a slot of `LEGEND_SLOT`, leaving a gap
/// before the text.
pub(super) const SWATCH: i32 = 28;
pub(super) const LEGEND_SLOT: u32 = 38;

/// A legend line of its own, with `glyph` beside it: plotters lists the legend in the order
/// of the series, and this lets a picture list it in order of importance rather than in the
/// order things are drawn (the planned path last, over everything).
pub(super) fn legend_entry<'a, 'b, E, F>(
    chart: &mut Chart<'a, 'b>,
    label: String,
    glyph: F,
) -> Result<(), SvgError>
where
    F: Fn(BackendCoord) -> E + 'a,
    E: IntoDynElement<'a, SVGBackend<'b>, BackendCoord>,
{
    drawn(chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>()))?
        .label(label)
        .legend(glyph);
    Ok(())
}

/// The legend's height in pixels for `lines` in `style` with `margin` round them, as
/// plotters lays it out.
pub(super) fn legend_height(style: &TextStyle, lines: &[String], margin: i32) -> i32 {
    let mut text = MultiLineText::<BackendCoord, &str>::new((0, 0), style.clone());
    for l in lines {
        text.push_line(l.as_str());
    }
    text.estimate_dimension().map(|d| d.1).unwrap_or(0) + 2 * margin
}

/// The margin round a legend's lines, pixels, and the gap between its box and the data below.
pub(super) const LEGEND_MARGIN: i32 = 6;
const LEGEND_GAP: i32 = 16;

/// The top of a y axis that runs from `lo` and leaves room for a legend of `lines` in `style`
/// in the upper right of a plot `plot_h` pixels high, above data that reach `top`.
pub(super) fn top_above_legend(
    lo: f64,
    top: f64,
    plot_h: u32,
    style: &TextStyle,
    lines: &[String],
) -> f64 {
    let legend_h = legend_height(style, lines, LEGEND_MARGIN) + LEGEND_GAP;
    let free = f64::from(legend_h as u32) / f64::from(plot_h - 1);
    lo + (top - lo) / (1.0 - free).max(0.3)
}

/// The layout of the profile and the sweep: margins round the chart, and the room for the
/// tick labels below and to the left of the plot, pixels.
const MARGIN: u32 = 12;
const X_LABELS: u32 = 52;
const Y_LABELS: u32 = 84;

/// The height of the plot that [`line_chart`] lays out on `area`, pixels (for fitting the
/// y axis before the chart exists).
pub(super) fn line_plot_height(area: &Area) -> u32 {
    area.dim_in_pixel().1 - MARGIN - X_LABELS - MARGIN
}

/// A chart on `area` with axes `x` and `y`, in the layout the profile and the sweep share,
/// `margin_right` pixels clear of the right edge.
pub(super) fn line_chart<'a, 'b>(
    area: &'a Area<'b>,
    margin_right: u32,
    x: Scale,
    y: Scale,
) -> Result<Chart<'a, 'b>, SvgError> {
    drawn(
        ChartBuilder::on(area)
            .margin(MARGIN)
            .margin_right(margin_right)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(x, y),
    )
}

/// Where the data point `p` lands on the picture, pixels (for placing labels).
pub(super) fn pixel(chart: &Chart, p: (f64, f64)) -> (f64, f64) {
    let b = chart.backend_coord(&p);
    (f64::from(b.0), f64::from(b.1))
}

/// The plot's pixel rectangle inside the axes, for placing labels.
pub(super) fn plot_rect(chart: &Chart) -> Rect {
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    Rect {
        x: f64::from(xs.start),
        y: f64::from(ys.start),
        w: f64::from(xs.end - xs.start - 1),
        h: f64::from(ys.end - ys.start - 1),
    }
}

/// A thin frame round the plot, drawn on `root` so that it lies over the data.
pub(super) fn draw_frame(root: &Area, chart: &Chart) -> Result<(), SvgError> {
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    drawn(root.draw(&Rectangle::new(
        [(xs.start, ys.start), (xs.end - 1, ys.end - 1)],
        stroke(INK, 1.0, 1),
    )))
}

/// The grid, axes and tick labels of every picture: `x_desc` and `y_desc` name the axes,
/// `fx` and `fy` write the ticks.
pub(super) fn draw_axes(
    chart: &mut Chart,
    x_desc: &str,
    y_desc: &str,
    fx: &dyn Fn(&f64) -> String,
    fy: &dyn Fn(&f64) -> String,
) -> Result<(), SvgError> {
    drawn(
        chart
            .configure_mesh()
            .bold_line_style(stroke(GRID, 1.0, 1))
            .axis_style(stroke(INK, 1.0, 1))
            .set_all_tick_mark_size(6)
            .label_style(text(TICK_PX))
            .axis_desc_style(text(LABEL_PX))
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_label_formatter(fx)
            .y_label_formatter(fy)
            .draw(),
    )
}

/// The legend of the series drawn so far, in a white box in the plot's upper right.
pub(super) fn draw_corner_legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    style: TextStyle,
) -> Result<(), SvgError> {
    drawn(
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .legend_area_size(LEGEND_SLOT)
            .margin(LEGEND_MARGIN as u32)
            .label_font(style)
            .background_style(fill(WHITE, 0.9))
            .border_style(stroke(BORDER, 1.0, 1))
            .draw(),
    )
}

/// A drawing error from plotters as an [`SvgError`]. The SVG backend writes into a string, so
/// this is not expected; it is reported rather than unwrapped all the same.
pub(super) fn drawn<T, E: std::fmt::Display>(r: Result<T, E>) -> Result<T, SvgError> {
    r.map_err(|e| SvgError::new("svg", format!("plotters could not draw the picture: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn font_sizes_come_out_whole() {
        for px in [TITLE_PX, LABEL_PX, LABEL_PX - 1.0, TICK_PX, SMALL_PX] {
            assert_eq!(size(px) / 1.24, px);
        }
    }

    #[test]
    fn the_axis_rounds_to_the_nearest_pixel_both_ways() {
        let s = Scale::new(0.0, 10.0, vec![]);
        // 100 px across: 3.26 → 32.6 px → 33.
        assert_eq!(s.map(&3.26, (0, 100)), 33);
        // Upward y: pixel 100 at the bottom.
        assert_eq!(s.map(&3.26, (100, 0)), 67);
        assert_eq!(s.map(&0.0, (7, 107)), 7);
        assert_eq!(s.map(&10.0, (7, 107)), 107);
    }

    #[test]
    fn ticks_are_round_and_multiples_share_the_step() {
        let (t, step) = ticks(-380.0, 560.0, 7);
        assert_eq!(step, 200.0);
        assert_eq!(t, vec![-200.0, 0.0, 200.0, 400.0]);
        assert_eq!(multiples(-0.25, 0.95, 0.1).len(), 12);
        assert_eq!(multiples(-0.25, 0.95, 0.1)[5], 0.3);
    }
}
