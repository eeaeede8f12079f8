//! The V̄ sweep (paper Fig. 3): the criterion V̄·J_aux = ∫ f dℓ of each solved boundary problem
//! against V̄, the rows that did not converge marked on the axis, and the chosen V̄ highlighted.

use plotters::prelude::*;

use super::chart::{
    anchored, axis, bold, draw_axes, draw_corner_legend, draw_frame, drawn, fill, legend_entry,
    line_chart, line_plot_height, pixel, plot_rect, stroke, text, titles, top_above_legend,
    BackendCoord, Scale, BLUE, LABEL_PX, ORANGE, SWATCH, TICK_PX, VERMILLION,
};
use super::place::{Placer, Rect};
use super::{finite, pretty, tick_label, SvgError};
use crate::plan::SweepRow;

/// The sweep to draw (filled by the caller from the plan).
#[derive(Debug, Clone)]
pub struct SweepInput<'a> {
    /// The mission's name, for the title.
    pub name: String,
    /// Every V̄ tried, converged or not (at least one converged).
    pub rows: &'a [SweepRow],
    /// The chosen V̄, map units (a converged row's `vbar`).
    pub best_vbar: f64,
}

const WIDTH: u32 = 900;
const HEIGHT: u32 = 640;
const MARGIN_RIGHT: u32 = 30;

/// Marker sizes, pixels: a converged row's dot, an unconverged row's cross, the chosen row's
/// ring; and how far above the axis the crosses sit.
const POINT_R: i32 = 4;
const MISS_R: i32 = 5;
const BEST_R: i32 = 8;
const MISS_UP: i32 = 10;

/// A converged row's dot: blue on a white rim.
fn dot<C, DB: DrawingBackend>(
    at: C,
) -> plotters::element::ComposedElement<C, DB, Circle<BackendCoord, i32>, Circle<BackendCoord, i32>>
{
    EmptyElement::at(at)
        + Circle::new((0, 0), POINT_R, fill(WHITE, 1.0))
        + Circle::new((0, 0), POINT_R - 1, fill(BLUE, 1.0))
}

/// The sweep of `input` as an SVG document.
///
/// Fails (never panics) with no rows, no converged row, a non-finite V̄, a converged row whose
/// criterion is not finite, or a non-finite `best_vbar`.
pub fn sweep_svg(input: &SweepInput) -> Result<String, SvgError> {
    check(input)?;
    let mut rows: Vec<&SweepRow> = input.rows.iter().collect();
    rows.sort_by(|a, b| a.vbar.total_cmp(&b.vbar));
    let solved: Vec<&SweepRow> = rows.iter().copied().filter(|r| r.converged).collect();
    let best = solved
        .iter()
        .copied()
        .min_by(|a, b| {
            (a.vbar - input.best_vbar)
                .abs()
                .total_cmp(&(b.vbar - input.best_vbar).abs())
        })
        .expect("checked: one converged row at least");
    let misses = rows.len() - solved.len();

    let title = format!("{} — V̄ sweep", input.name);
    let subtitle = format!(
        "{} path lengths V̄ tried, {} solved; the least ∫f dℓ is taken",
        rows.len(),
        solved.len()
    );
    let mut legend = vec!["converged extremal".to_string()];
    if misses > 0 {
        legend.push(format!("not converged ({misses}), at the axis"));
    }
    legend.push("chosen V̄*".to_string());

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        drawn(root.fill(&WHITE))?;
        let area = titles(&root, &title, &subtitle)?;
        let plot_h = line_plot_height(&area);

        let (vlo, vhi) = (rows[0].vbar, rows[rows.len() - 1].vbar);
        let vspan = if vhi > vlo { vhi - vlo } else { 0.0 };
        let (xlo, xhi, xticks, xstep) = axis(vlo - 0.03 * vspan, vhi + 0.03 * vspan, 14);
        let (jlo, jhi) = solved
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
                (a.min(r.vbar_j_aux), b.max(r.vbar_j_aux))
            });
        // Room below the lowest point for the crosses of unconverged rows, and above the
        // highest for the legend in the upper right.
        let legend_style = text(TICK_PX);
        let jspan = if jhi > jlo {
            jhi - jlo
        } else {
            jlo.abs().max(1.0) * 0.1
        };
        let lo = jlo - 0.08 * jspan;
        let hi = top_above_legend(lo, jhi + 0.04 * jspan, plot_h, &legend_style, &legend);
        let (ylo, yhi, yticks, ystep) = axis(lo, hi, 12);

        let mut chart = line_chart(
            &area,
            MARGIN_RIGHT,
            Scale::new(xlo, xhi, xticks),
            Scale::new(ylo, yhi, yticks),
        )?;
        let fx = |v: &f64| tick_label(*v, xstep);
        let fy = |v: &f64| tick_label(*v, ystep);
        // J_aux with Unicode subscripts: plotters writes plain text.
        draw_axes(&mut chart, "V̄ (map units)", "V̄·Jₐᵤₓ = ∫f dℓ", &fx, &fy)?;
        let mut placer = Placer::new(plot_rect(&chart));

        legend_entry(&mut chart, legend[0].clone(), |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (SWATCH, 0)], stroke(BLUE, 1.0, 2))
                + dot((SWATCH / 2, 0))
        })?;
        if misses > 0 {
            legend_entry(&mut chart, legend[1].clone(), |(x, y)| {
                Cross::new((x + SWATCH / 2, y), MISS_R, stroke(VERMILLION, 1.0, 2))
            })?;
        }
        legend_entry(&mut chart, legend[legend.len() - 1].clone(), |(x, y)| {
            Circle::new((x + SWATCH / 2, y), BEST_R, stroke(ORANGE, 1.0, 3))
        })?;

        // The chosen V̄: a dashed vertical line under everything.
        let b = (best.vbar, best.vbar_j_aux);
        let line = [(best.vbar, ylo), (best.vbar, yhi)];
        placer.avoid_line(&[pixel(&chart, line[0]), pixel(&chart, line[1])], 0.5);
        drawn(chart.draw_series(DashedLineSeries::new(line, 6, 4, stroke(ORANGE, 1.0, 2))))?;

        // Lines through runs of converged rows: a gap where a row failed.
        for run in rows.split(|r| !r.converged) {
            let pts: Vec<(f64, f64)> = run.iter().map(|r| (r.vbar, r.vbar_j_aux)).collect();
            if pts.len() >= 2 {
                let on_plot: Vec<(f64, f64)> = pts.iter().map(|&p| pixel(&chart, p)).collect();
                placer.avoid_line(&on_plot, 1.0);
                drawn(chart.draw_series(LineSeries::new(pts, stroke(BLUE, 1.0, 2))))?;
            }
        }
        for r in &solved {
            placer.block(Rect::square(
                pixel(&chart, (r.vbar, r.vbar_j_aux)),
                f64::from(POINT_R),
            ));
        }
        drawn(chart.draw_series(solved.iter().map(|r| dot((r.vbar, r.vbar_j_aux)))))?;
        drawn(
            chart.draw_series(rows.iter().filter(|r| !r.converged).map(|r| {
                EmptyElement::at((r.vbar, ylo))
                    + Cross::new((0, -MISS_UP), MISS_R, stroke(VERMILLION, 1.0, 2))
            })),
        )?;
        drawn(chart.draw_series(std::iter::once(Circle::new(
            b,
            BEST_R,
            stroke(ORANGE, 1.0, 3),
        ))))?;

        let label = format!(
            "V̄* = {}, ∫f dℓ = {}",
            pretty(best.vbar, 4),
            pretty(best.vbar_j_aux, 3)
        );
        let at = pixel(&chart, b);
        let spot = placer.place(at, f64::from(BEST_R) + 1.0, &label, LABEL_PX, true);
        drawn(chart.draw_series(std::iter::once(
            EmptyElement::at(b)
                + Rectangle::new(spot.backing(at), fill(WHITE, 0.8))
                + Text::new(label, spot.offset, anchored(&bold(LABEL_PX), spot.anchor)),
        )))?;

        draw_frame(&root, &chart)?;
        draw_corner_legend(&mut chart, legend_style)?;
        drawn(root.present())?;
    }
    Ok(svg)
}

fn check(input: &SweepInput) -> Result<(), SvgError> {
    if input.rows.is_empty() {
        return Err(SvgError::new("sweep.rows", "is empty: nothing to draw"));
    }
    for (i, r) in input.rows.iter().enumerate() {
        finite(&format!("sweep.rows[{i}].vbar"), r.vbar)?;
        if r.converged {
            finite(&format!("sweep.rows[{i}].vbar_j_aux"), r.vbar_j_aux)?;
        }
    }
    if !input.rows.iter().any(|r| r.converged) {
        return Err(SvgError::new(
            "sweep.rows",
            format!(
                "none of the {} rows converged: there is no criterion to draw",
                input.rows.len()
            ),
        ));
    }
    finite("sweep.best_vbar", input.best_vbar)
}
