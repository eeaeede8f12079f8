//! The V̄ sweep (paper Fig. 3): the criterion V̄·J_aux = ∫ f dℓ of each solved boundary problem
//! against V̄, the rows that did not converge marked on the axis, and the chosen V̄ highlighted.

use super::axes::{self, marker, Axis, Entry, Rect, Scale, Swatch};
use super::doc::{num, Anchor, Doc, BLUE, INK, LABEL_PX, ORANGE, TITLE_PX, VERMILLION};
use super::place::Placer;
use super::{finite, pretty, SvgError};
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

const WIDTH: f64 = 900.0;
const HEIGHT: f64 = 640.0;
const PLOT_LEFT: f64 = 96.0;
const PLOT_RIGHT: f64 = 30.0;
const BOTTOM: f64 = 68.0;

const POINT_R: f64 = 3.8;
const MISS_R: f64 = 5.0;

fn point_attrs() -> String {
    format!("fill=\"{BLUE}\" stroke=\"#ffffff\" stroke-width=\"1\"")
}
fn miss_attrs() -> String {
    format!("fill=\"none\" stroke=\"{VERMILLION}\" stroke-width=\"2.4\" stroke-linecap=\"round\"")
}
fn best_attrs() -> String {
    format!("fill=\"none\" stroke=\"{ORANGE}\" stroke-width=\"3\"")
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

    let mut doc = Doc::new(WIDTH, HEIGHT, &format!("{} — V̄ sweep", input.name));
    doc.text(
        (WIDTH / 2.0, 30.0),
        TITLE_PX,
        Anchor::Middle,
        &format!("{} — V̄ sweep", input.name),
        "class=\"title\" font-weight=\"bold\"",
    );
    doc.text(
        (WIDTH / 2.0, 51.0),
        LABEL_PX - 2.0,
        Anchor::Middle,
        &format!(
            "{} path lengths V̄ tried, {} solved; the least ∫f dℓ is taken",
            rows.len(),
            solved.len()
        ),
        "class=\"subtitle\" fill=\"#444444\"",
    );
    let mut entries = vec![Entry {
        swatch: Swatch::LineMarker(
            format!("stroke=\"{BLUE}\" stroke-width=\"2\""),
            marker::circle(POINT_R),
            point_attrs(),
        ),
        text: "converged extremal".into(),
        detail: None,
    }];
    if misses > 0 {
        entries.push(Entry {
            swatch: Swatch::Marker(marker::cross(MISS_R), miss_attrs()),
            text: format!("not converged ({misses}), at the axis"),
            detail: None,
        });
    }
    entries.push(Entry {
        swatch: Swatch::Marker(marker::circle(8.0), best_attrs()),
        text: "chosen V̄*".into(),
        detail: None,
    });
    let legend_h = axes::legend_row(&mut doc, WIDTH / 2.0, 76.0, WIDTH - 60.0, &entries);
    let top = 76.0 + legend_h + 4.0;
    let area = Rect {
        x: PLOT_LEFT,
        y: top,
        w: WIDTH - PLOT_LEFT - PLOT_RIGHT,
        h: HEIGHT - top - BOTTOM,
    };

    let (vlo, vhi) = (rows[0].vbar, rows[rows.len() - 1].vbar);
    let (xlo, xhi, xstep) = axes::nice_range(vlo, vhi, 0.03, 9);
    let (jlo, jhi) = solved
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), r| {
            (a.min(r.vbar_j_aux), b.max(r.vbar_j_aux))
        });
    // Room below the lowest point for the crosses of unconverged rows.
    let (ylo, yhi, ystep) = axes::nice_range(jlo, jhi, 0.08, 7);
    let sx = Scale {
        d0: xlo,
        d1: xhi,
        p0: area.x,
        p1: area.right(),
    };
    let sy = Scale {
        d0: ylo,
        d1: yhi,
        p0: area.bottom(),
        p1: area.y,
    };
    let x_axis = Axis {
        scale: sx,
        ticks: axes::ticks(xlo, xhi, xstep),
        step: xstep,
        label_factor: 1.0,
        title: "V̄ (map units)",
    };
    let y_axis = Axis {
        scale: sy,
        ticks: axes::ticks(ylo, yhi, ystep),
        step: ystep,
        label_factor: 1.0,
        title: "V̄·J_aux = ∫f dℓ",
    };
    let pt = |r: &SweepRow| (sx.px(r.vbar), sy.px(r.vbar_j_aux));

    axes::draw_grid(&mut doc, area, &x_axis, &y_axis);
    let clip = doc.clip_rect(area.x, area.y, area.w, area.h);
    doc.open_group(&format!("class=\"plot\" clip-path=\"{clip}\""));
    let mut placer = Placer::new(area);

    // The chosen V̄: a dashed vertical line under everything.
    let bp = pt(best);
    doc.line(
        (bp.0, area.y),
        (bp.0, area.bottom()),
        &format!(
            "class=\"best-line\" stroke=\"{ORANGE}\" stroke-width=\"1.5\" stroke-dasharray=\"6 4\""
        ),
    );
    placer.avoid_line(&[(bp.0, area.y), (bp.0, area.bottom())], 0.5);

    // Lines through runs of converged rows: a gap where a row failed.
    for run in rows.split(|r| !r.converged) {
        let pts: Vec<(f64, f64)> = run.iter().map(|r| pt(r)).collect();
        if pts.len() >= 2 {
            placer.avoid_line(&pts, 1.0);
            doc.polyline(
                &pts,
                &format!("class=\"sweep-line\" stroke=\"{BLUE}\" stroke-width=\"2\" stroke-linejoin=\"round\""),
            );
        }
    }
    let dot = marker::circle(POINT_R);
    doc.open_group(&format!("class=\"converged\" {}", point_attrs()));
    for r in &solved {
        let p = pt(r);
        placer.block(Rect {
            x: p.0 - POINT_R,
            y: p.1 - POINT_R,
            w: 2.0 * POINT_R,
            h: 2.0 * POINT_R,
        });
        doc.path(
            &dot,
            &format!(
                "class=\"point\" data-vbar=\"{}\" data-value=\"{}\" transform=\"translate({} {})\"",
                r.vbar,
                r.vbar_j_aux,
                num(p.0),
                num(p.1)
            ),
        );
    }
    doc.close_group();
    let cross = marker::cross(MISS_R);
    doc.open_group(&format!("class=\"unconverged\" {}", miss_attrs()));
    for r in rows.iter().filter(|r| !r.converged) {
        let p = (sx.px(r.vbar), area.bottom() - MISS_R - 4.0);
        doc.path(
            &cross,
            &format!(
                "class=\"miss\" data-vbar=\"{}\" transform=\"translate({} {})\"",
                r.vbar,
                num(p.0),
                num(p.1)
            ),
        );
    }
    doc.close_group();

    doc.circle(
        bp,
        8.0,
        &format!(
            "class=\"best\" data-vbar=\"{}\" {}",
            best.vbar,
            best_attrs()
        ),
    );
    let label = format!(
        "V̄* = {}, ∫f dℓ = {}",
        pretty(best.vbar, 4),
        pretty(best.vbar_j_aux, 3)
    );
    let spot = placer.place(bp, 9.0, &label, LABEL_PX);
    doc.halo_text(
        spot.at,
        LABEL_PX,
        spot.anchor,
        &label,
        &format!("class=\"best-label\" font-weight=\"bold\" fill=\"{INK}\""),
    );
    doc.close_group();
    axes::draw_frame(&mut doc, area, &x_axis, &y_axis);
    Ok(doc.finish())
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
