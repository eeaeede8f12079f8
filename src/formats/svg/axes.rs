//! Axes: linear scales, "nice" ticks (1, 2, 5 × 10ᵏ), the plot frame with its tick labels and
//! axis titles, and legends.

use super::doc::{self, num, Anchor, Doc, GRID, INK, LABEL_PX, SMALL_PX, TICK_PX};

/// A rectangle in pixels: left, top, width, height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

impl Rect {
    pub(super) fn right(&self) -> f64 {
        self.x + self.w
    }
    pub(super) fn bottom(&self) -> f64 {
        self.y + self.h
    }
    /// The area the two rectangles share.
    pub(super) fn overlap(&self, o: &Rect) -> f64 {
        let w = self.right().min(o.right()) - self.x.max(o.x);
        let h = self.bottom().min(o.bottom()) - self.y.max(o.y);
        if w > 0.0 && h > 0.0 {
            w * h
        } else {
            0.0
        }
    }
    pub(super) fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x && p.0 <= self.right() && p.1 >= self.y && p.1 <= self.bottom()
    }
}

/// A linear map from data values `[d0, d1]` to pixels `[p0, p1]` (p1 < p0 for an upward y).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Scale {
    pub d0: f64,
    pub d1: f64,
    pub p0: f64,
    pub p1: f64,
}

impl Scale {
    pub(super) fn px(&self, v: f64) -> f64 {
        self.p0 + (v - self.d0) * (self.p1 - self.p0) / (self.d1 - self.d0)
    }
}

/// A step of 1, 2, 2.5 or 5 × 10ᵏ that cuts `span` into about `target` intervals.
pub(super) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f < 1.5 {
        1.0
    } else if f < 2.25 {
        2.0
    } else if f < 3.5 {
        2.5
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// The multiples of `step` within `[lo, hi]` (with a little slack for rounding).
pub(super) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let eps = step * 1e-9;
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if v.abs() < eps {
                0.0
            } else {
                // 0.3, not 0.30000000000000004, in the picture's data-value.
                format!("{v:.9}").parse().unwrap_or(v)
            }
        })
        .collect()
}

/// `[lo, hi]` widened by `pad` of its span each side and then out to multiples of a nice step;
/// returns the range and the step.
pub(super) fn nice_range(lo: f64, hi: f64, pad: f64, target: usize) -> (f64, f64, f64) {
    let span = if hi > lo {
        hi - lo
    } else {
        lo.abs().max(1.0) * 0.1
    };
    let (lo, hi) = (lo - pad * span, hi + pad * span);
    let step = nice_step(hi - lo, target);
    ((lo / step).floor() * step, (hi / step).ceil() * step, step)
}

/// A tick label with as many decimals as the step needs.
pub(super) fn tick_label(v: f64, step: f64) -> String {
    // The fewest decimals that print the step exactly (2.5 needs one, 0.25 two).
    let decimals = (0..=9)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0)
        })
        .unwrap_or(9) as usize;
    let s = format!("{v:.decimals$}");
    // A minus sign, not a hyphen; and no "-0".
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s.replacen('-', "−", 1)
    }
}

/// One axis: its scale, the tick values, how to print them, and its title.
pub(super) struct Axis<'a> {
    pub scale: Scale,
    pub ticks: Vec<f64>,
    pub step: f64,
    /// Printed value = data value × `label_factor` (e.g. 0.001 for km from metres).
    pub label_factor: f64,
    pub title: &'a str,
}

/// Grid lines, the frame, ticks with labels and the axis titles of a plot in `area`.
///
/// Each tick mark carries `class="tick-x"`/`"tick-y"` and its data value in `data-value`, so
/// that a reader (and the tests) can recover the pixel ↔ data map from the picture itself.
pub(super) fn draw_grid(doc: &mut Doc, area: Rect, x: &Axis, y: &Axis) {
    doc.open_group(&format!(
        "class=\"grid\" stroke=\"{GRID}\" stroke-width=\"1\""
    ));
    for &v in &x.ticks {
        let px = x.scale.px(v);
        doc.line((px, area.y), (px, area.bottom()), "");
    }
    for &v in &y.ticks {
        let py = y.scale.px(v);
        doc.line((area.x, py), (area.right(), py), "");
    }
    doc.close_group();
}

/// The frame, ticks, tick labels and axis titles (drawn over the data).
pub(super) fn draw_frame(doc: &mut Doc, area: Rect, x: &Axis, y: &Axis) {
    doc.rect(
        area.x,
        area.y,
        area.w,
        area.h,
        &format!("class=\"frame\" fill=\"none\" stroke=\"{INK}\" stroke-width=\"1.2\""),
    );
    let tick_len = 6.0;
    for &v in &x.ticks {
        let px = x.scale.px(v);
        doc.line(
            (px, area.bottom()),
            (px, area.bottom() + tick_len),
            &format!("class=\"tick-x\" data-value=\"{v}\" stroke=\"{INK}\" stroke-width=\"1.2\""),
        );
        doc.text(
            (px, area.bottom() + tick_len + TICK_PX + 2.0),
            TICK_PX,
            Anchor::Middle,
            &tick_label(v * x.label_factor, x.step * x.label_factor),
            "class=\"tick-label-x\"",
        );
    }
    let mut widest: f64 = 0.0;
    for &v in &y.ticks {
        let py = y.scale.px(v);
        doc.line(
            (area.x - tick_len, py),
            (area.x, py),
            &format!("class=\"tick-y\" data-value=\"{v}\" stroke=\"{INK}\" stroke-width=\"1.2\""),
        );
        let label = tick_label(v * y.label_factor, y.step * y.label_factor);
        widest = widest.max(doc::text_width(&label, TICK_PX));
        doc.text(
            (area.x - tick_len - 4.0, py + 0.35 * TICK_PX),
            TICK_PX,
            Anchor::End,
            &label,
            "class=\"tick-label-y\"",
        );
    }
    doc.text(
        (
            area.x + area.w / 2.0,
            area.bottom() + tick_len + TICK_PX + 8.0 + LABEL_PX,
        ),
        LABEL_PX,
        Anchor::Middle,
        x.title,
        "class=\"axis-label-x\"",
    );
    let (lx, ly) = (
        area.x - tick_len - 12.0 - widest - 0.3 * LABEL_PX,
        area.y + area.h / 2.0,
    );
    doc.text_with_subscripts(
        (lx, ly),
        LABEL_PX,
        Anchor::Middle,
        y.title,
        &format!(
            "class=\"axis-label-y\" transform=\"rotate(-90 {} {})\"",
            num(lx),
            num(ly)
        ),
    );
}

/// What a legend entry shows beside its text.
#[derive(Debug, Clone)]
pub(super) enum Swatch {
    /// A line sample with these stroke attributes.
    Line(String),
    /// A filled box with these attributes.
    Fill(String),
    /// A marker (a path `d` centred on 0,0) with these attributes.
    Marker(String, String),
    /// A line sample with a marker on it.
    LineMarker(String, String, String),
}

/// One legend entry: a swatch and one or two lines of text (the second smaller).
#[derive(Debug, Clone)]
pub(super) struct Entry {
    pub swatch: Swatch,
    pub text: String,
    pub detail: Option<String>,
}

const SWATCH_W: f64 = 30.0;

fn draw_swatch(doc: &mut Doc, swatch: &Swatch, x: f64, cy: f64) {
    match swatch {
        Swatch::Line(attrs) => doc.line((x, cy), (x + SWATCH_W, cy), attrs),
        Swatch::Fill(attrs) => doc.rect(x, cy - 6.0, SWATCH_W, 12.0, attrs),
        Swatch::Marker(d, attrs) => doc.path(
            d,
            &format!(
                "transform=\"translate({} {})\" {attrs}",
                num(x + SWATCH_W / 2.0),
                num(cy)
            ),
        ),
        Swatch::LineMarker(line, d, attrs) => {
            doc.line((x, cy), (x + SWATCH_W, cy), line);
            doc.path(
                d,
                &format!(
                    "transform=\"translate({} {})\" {attrs}",
                    num(x + SWATCH_W / 2.0),
                    num(cy)
                ),
            );
        }
    }
}

/// A legend in one column starting at (`x`, `y`) (top left); returns its height.
pub(super) fn legend_column(doc: &mut Doc, x: f64, y: f64, entries: &[Entry]) -> f64 {
    doc.open_group("class=\"legend\"");
    let mut cy = y + 9.0;
    for e in entries {
        draw_swatch(doc, &e.swatch, x, cy);
        doc.text(
            (x + SWATCH_W + 8.0, cy + 0.35 * TICK_PX),
            TICK_PX,
            Anchor::Start,
            &e.text,
            "class=\"legend-text\"",
        );
        if let Some(d) = &e.detail {
            cy += SMALL_PX + 3.0;
            doc.text(
                (x + SWATCH_W + 8.0, cy + 0.35 * SMALL_PX),
                SMALL_PX,
                Anchor::Start,
                d,
                "class=\"legend-detail\" fill=\"#555555\"",
            );
        }
        cy += TICK_PX + 11.0;
    }
    doc.close_group();
    cy - y - 9.0
}

/// The width of a one-row legend of `entries`.
fn row_entry_width(e: &Entry) -> f64 {
    let text = match &e.detail {
        Some(d) => format!("{} {}", e.text, d),
        None => e.text.clone(),
    };
    SWATCH_W + 6.0 + doc::text_width(&text, TICK_PX)
}

/// A legend in one row centred on `cx` at height `cy`, wrapping onto a second row when wider
/// than `max_w`; returns its height.
pub(super) fn legend_row(doc: &mut Doc, cx: f64, cy: f64, max_w: f64, entries: &[Entry]) -> f64 {
    let gap = 22.0;
    let mut rows: Vec<Vec<&Entry>> = vec![vec![]];
    let mut w = 0.0;
    for e in entries {
        let ew = row_entry_width(e);
        if w > 0.0 && w + gap + ew > max_w {
            rows.push(vec![]);
            w = 0.0;
        }
        w += if w > 0.0 { gap } else { 0.0 } + ew;
        rows.last_mut().expect("one row at least").push(e);
    }
    doc.open_group("class=\"legend\"");
    let line_h = TICK_PX + 9.0;
    for (r, row) in rows.iter().enumerate() {
        let total: f64 =
            row.iter().map(|e| row_entry_width(e)).sum::<f64>() + gap * (row.len() as f64 - 1.0);
        let mut x = cx - total / 2.0;
        let y = cy + r as f64 * line_h;
        for e in row {
            draw_swatch(doc, &e.swatch, x, y);
            let text = match &e.detail {
                Some(d) => format!("{} {}", e.text, d),
                None => e.text.clone(),
            };
            doc.text(
                (x + SWATCH_W + 6.0, y + 0.35 * TICK_PX),
                TICK_PX,
                Anchor::Start,
                &text,
                "class=\"legend-text\"",
            );
            x += row_entry_width(e) + gap;
        }
    }
    doc.close_group();
    rows.len() as f64 * line_h
}

/// Marker shapes centred on (0, 0), as path data.
pub(super) mod marker {
    /// A circle of radius `r`.
    pub fn circle(r: f64) -> String {
        format!("M{r},0A{r},{r} 0 1,1 -{r},0A{r},{r} 0 1,1 {r},0Z")
    }
    /// A diagonal cross of half-size `r`.
    pub fn cross(r: f64) -> String {
        format!("M-{r},-{r}L{r},{r}M-{r},{r}L{r},-{r}")
    }
    /// An upward triangle of circumradius `r`.
    pub fn triangle(r: f64) -> String {
        let (h, w) = (r * 0.5, r * 0.866);
        format!("M0,-{r}L{w},{h}L-{w},{h}Z")
    }
    /// A five-pointed star of outer radius `r`.
    pub fn star(r: f64) -> String {
        let mut d = String::new();
        for k in 0..10 {
            let rad = if k % 2 == 0 { r } else { r * 0.45 };
            let a = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
            d.push_str(&format!(
                "{}{},{}",
                if k == 0 { "M" } else { "L" },
                super::num(rad * a.cos()),
                super::num(rad * a.sin())
            ));
        }
        d.push('Z');
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_and_ticks() {
        assert_eq!(nice_step(10.0, 5), 2.0);
        assert_eq!(nice_step(1000.0, 8), 100.0);
        assert!((nice_step(1.0, 5) - 0.2).abs() < 1e-12);
        assert_eq!(tick_label(7.5, 2.5), "7.5");
        assert_eq!(ticks(-0.5, 3.1, 1.0), vec![0.0, 1.0, 2.0, 3.0]);
        let (lo, hi, step) = nice_range(5.7, 21.0, 0.05, 6);
        assert!(
            lo <= 5.7 - 0.05 * 15.3 && hi >= 21.0 + 0.05 * 15.3,
            "{lo} {hi} {step}"
        );
    }

    #[test]
    fn tick_labels_have_the_decimals_the_step_needs() {
        assert_eq!(tick_label(-200.0, 100.0), "−200");
        assert_eq!(tick_label(0.5, 0.5), "0.5");
        assert_eq!(tick_label(1.25, 0.25), "1.25");
        assert_eq!(tick_label(-0.0, 0.1), "0.0");
    }
}
