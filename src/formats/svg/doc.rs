//! A small SVG writer: elements appended to one string, numbers in pixels rounded to 0.01,
//! text escaped. Presentation attributes rather than CSS, so that every viewer (browsers,
//! librsvg, Inkscape, GIS tools) draws the same picture.

use std::fmt::Write;

/// The font stack of every picture: DejaVu Sans first (it has V̄, ∫ and ℓ), then the usual
/// sans-serif fonts.
pub(super) const FONT: &str = "DejaVu Sans, Verdana, Helvetica, Arial, sans-serif";

/// Title, axis-label, tick-label and small-text sizes in pixels.
pub(super) const TITLE_PX: f64 = 20.0;
pub(super) const LABEL_PX: f64 = 15.0;
pub(super) const TICK_PX: f64 = 13.0;
pub(super) const SMALL_PX: f64 = 12.0;

/// Text colour and the light grey of grid lines.
pub(super) const INK: &str = "#222222";
pub(super) const GRID: &str = "#d9d9d9";

/// Okabe–Ito colours: distinguishable with every common colour-vision deficiency.
pub(super) const BLUE: &str = "#0072B2";
pub(super) const ORANGE: &str = "#E69F00";
pub(super) const VERMILLION: &str = "#D55E00";
pub(super) const GREEN: &str = "#009E73";
/// Reddish purple, the goal's marker.
pub(super) const PURPLE: &str = "#CC79A7";

/// A pixel coordinate or length as SVG text: two decimals at most, no trailing zeros.
pub(super) fn num(v: f64) -> String {
    let r = (v * 100.0).round() / 100.0;
    let mut s = format!("{r:.2}");
    while s.ends_with('0') {
        s.pop();
    }
    if s.ends_with('.') {
        s.pop();
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// `text` with the five XML special characters escaped.
pub(super) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// An estimate of the width of `text` at `size` px in DejaVu Sans (about 0.57 em a character),
/// for placing labels and legends without a font file (measured: 0.50–0.56 em for labels
/// like these; a little more keeps the estimate on the safe side).
pub(super) fn text_width(text: &str, size: f64) -> f64 {
    // Combining marks (the macron of V̄) take no room of their own.
    let n = text
        .chars()
        .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
        .count();
    0.57 * size * n as f64
}

/// Where a text's x coordinate is: its start, middle or end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Anchor {
    Start,
    Middle,
    End,
}

impl Anchor {
    fn as_str(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// An SVG document being written.
pub(super) struct Doc {
    out: String,
    clip_ids: usize,
}

impl Doc {
    /// A `width` × `height` picture on a white background, with `title` as its accessible name.
    pub(super) fn new(width: f64, height: f64, title: &str) -> Doc {
        let mut out = String::with_capacity(64 * 1024);
        let (w, h) = (num(width), num(height));
        let _ = write!(
            out,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"{FONT}\" fill=\"{INK}\">\n\
             <title>{}</title>\n\
             <rect class=\"background\" x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n",
            escape(title)
        );
        Doc { out, clip_ids: 0 }
    }

    /// The finished document.
    pub(super) fn finish(mut self) -> String {
        self.out.push_str("</svg>\n");
        self.out
    }

    /// A clip path of the rectangle; returns the value for a `clip-path` attribute.
    pub(super) fn clip_rect(&mut self, x: f64, y: f64, w: f64, h: f64) -> String {
        self.clip_ids += 1;
        let id = format!("clip{}", self.clip_ids);
        let _ = writeln!(
            self.out,
            "<defs><clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>",
            num(x),
            num(y),
            num(w),
            num(h)
        );
        format!("url(#{id})")
    }

    /// Opens a group with the given attributes (written as is).
    pub(super) fn open_group(&mut self, attrs: &str) {
        let _ = writeln!(self.out, "<g {attrs}>");
    }

    /// Closes the innermost group.
    pub(super) fn close_group(&mut self) {
        self.out.push_str("</g>\n");
    }

    /// A straight line.
    pub(super) fn line(&mut self, a: (f64, f64), b: (f64, f64), attrs: &str) {
        let _ = writeln!(
            self.out,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" {attrs}/>",
            num(a.0),
            num(a.1),
            num(b.0),
            num(b.1)
        );
    }

    /// A rectangle.
    pub(super) fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, attrs: &str) {
        let _ = writeln!(
            self.out,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" {attrs}/>",
            num(x),
            num(y),
            num(w.max(0.0)),
            num(h.max(0.0))
        );
    }

    /// A circle.
    pub(super) fn circle(&mut self, c: (f64, f64), r: f64, attrs: &str) {
        let _ = writeln!(
            self.out,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" {attrs}/>",
            num(c.0),
            num(c.1),
            num(r)
        );
    }

    /// An open polyline through `points`.
    pub(super) fn polyline(&mut self, points: &[(f64, f64)], attrs: &str) {
        self.out.push_str("<polyline points=\"");
        push_points(&mut self.out, points);
        let _ = writeln!(self.out, "\" fill=\"none\" {attrs}/>");
    }

    /// A closed polygon through `points`.
    pub(super) fn polygon(&mut self, points: &[(f64, f64)], attrs: &str) {
        self.out.push_str("<polygon points=\"");
        push_points(&mut self.out, points);
        let _ = writeln!(self.out, "\" {attrs}/>");
    }

    /// A path of closed rings (one subpath each), e.g. a region with holes under
    /// `fill-rule="evenodd"`.
    pub(super) fn rings(&mut self, rings: &[Vec<(f64, f64)>], attrs: &str) {
        self.out.push_str("<path d=\"");
        for ring in rings {
            for (i, p) in ring.iter().enumerate() {
                let _ = write!(
                    self.out,
                    "{}{},{}",
                    if i == 0 { "M" } else { "L" },
                    num(p.0),
                    num(p.1)
                );
            }
            self.out.push('Z');
        }
        let _ = writeln!(self.out, "\" {attrs}/>");
    }

    /// A path with the given `d` (e.g. a marker shape).
    pub(super) fn path(&mut self, d: &str, attrs: &str) {
        let _ = writeln!(self.out, "<path d=\"{d}\" {attrs}/>");
    }

    /// A line of text at baseline point `at`.
    pub(super) fn text(
        &mut self,
        at: (f64, f64),
        size: f64,
        anchor: Anchor,
        text: &str,
        attrs: &str,
    ) {
        let _ = writeln!(
            self.out,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{}\" {attrs}>{}</text>",
            num(at.0),
            num(at.1),
            num(size),
            anchor.as_str(),
            escape(text)
        );
    }

    /// A line of text in which `_aux` (as in J_aux) is set as a subscript; `aria-label` keeps
    /// the plain text for readers and search.
    pub(super) fn text_with_subscripts(
        &mut self,
        at: (f64, f64),
        size: f64,
        anchor: Anchor,
        text: &str,
        attrs: &str,
    ) {
        let mut markup = String::new();
        let parts: Vec<&str> = text.split("_aux").collect();
        for (i, part) in parts.iter().enumerate() {
            markup.push_str(&escape(part));
            if i + 1 < parts.len() {
                let _ = write!(
                    markup,
                    "<tspan dy=\"{}\" font-size=\"{}\">aux</tspan><tspan dy=\"-{}\"></tspan>",
                    num(0.3 * size),
                    num(0.72 * size),
                    num(0.3 * size)
                );
            }
        }
        let _ = writeln!(
            self.out,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{}\" aria-label=\"{}\" {attrs}>{markup}</text>",
            num(at.0),
            num(at.1),
            num(size),
            anchor.as_str(),
            escape(text)
        );
    }

    /// Text with a white halo, readable over contours and lines.
    pub(super) fn halo_text(
        &mut self,
        at: (f64, f64),
        size: f64,
        anchor: Anchor,
        text: &str,
        attrs: &str,
    ) {
        let halo = format!(
            "stroke=\"#ffffff\" stroke-width=\"3.5\" stroke-linejoin=\"round\" paint-order=\"stroke\" {attrs}"
        );
        self.text(at, size, anchor, text, &halo);
    }
}

fn push_points(out: &mut String, points: &[(f64, f64)]) {
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{},{}", num(p.0), num(p.1));
    }
}

/// `points` with those closer than `tolerance` px to the line through their kept neighbours
/// dropped (Ramer–Douglas–Peucker); the first and last points are always kept. Pictures stay
/// small (a 2001-point path becomes a few hundred points) and look the same.
pub(super) fn simplify(points: &[(f64, f64)], tolerance: f64) -> Vec<(f64, f64)> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0usize, points.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (points[a], points[b]);
        let (dx, dy) = (pb.0 - pa.0, pb.1 - pa.1);
        let len = dx.hypot(dy);
        let mut worst = (0.0, a);
        for (i, p) in points.iter().enumerate().take(b).skip(a + 1) {
            let d = if len == 0.0 {
                (p.0 - pa.0).hypot(p.1 - pa.1)
            } else {
                ((p.0 - pa.0) * dy - (p.1 - pa.1) * dx).abs() / len
            };
            if d > worst.0 {
                worst = (d, i);
            }
        }
        if worst.0 > tolerance {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
    points
        .iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(*p))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_never_negative_zero() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.234), "1.23");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(12.5), "12.5");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn simplify_keeps_corners_and_drops_collinear_points() {
        let pts: Vec<(f64, f64)> = (0..=10)
            .map(|i| (i as f64, 0.0))
            .chain((1..=10).map(|i| (10.0, i as f64)))
            .collect();
        assert_eq!(
            simplify(&pts, 0.1),
            vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)]
        );
    }
}
