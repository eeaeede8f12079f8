//! Label placement: each label goes to whichever of eight spots round its anchor overlaps the
//! least with labels already placed, with markers and lines, and with the edge of the plot.
//! Everything here is in pixels of the picture, as plotters maps the data
//! (`ChartContext::backend_coord`).

use plotters::style::text_anchor::HPos;

/// A rectangle in pixels: left, top, width, height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Rect {
    pub x: f64,
    pub y: f64,
    pub w: f64,
    pub h: f64,
}

impl Rect {
    /// The square of half-side `r` round `c` (a marker's footprint).
    pub(super) fn square(c: (f64, f64), r: f64) -> Rect {
        Rect {
            x: c.0 - r,
            y: c.1 - r,
            w: 2.0 * r,
            h: 2.0 * r,
        }
    }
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

/// An estimate of the width of `text` at `size` px in DejaVu Sans (about 0.54 em a character),
/// for placing labels without a font file (measured in librsvg renders: 0.51–0.53 em for
/// labels like these, bold about a tenth wider).
pub(super) fn text_width(text: &str, size: f64) -> f64 {
    // Combining marks (the macron of V̄) take no room of their own.
    let n = text
        .chars()
        .filter(|c| !('\u{0300}'..='\u{036f}').contains(c))
        .count();
    0.54 * size * n as f64
}

/// Where a label was put: its text's anchor as an offset in whole pixels from the point it
/// labels (vertically the middle of the text), which end of the text that is, and the box it
/// covers in the picture.
#[derive(Clone, Copy)]
pub(super) struct Spot {
    pub offset: (i32, i32),
    pub anchor: HPos,
    pub bbox: Rect,
}

impl Spot {
    /// The box round the text relative to the point it labels, in whole pixels: for a pale
    /// backing that keeps the label readable over contours and lines.
    pub(super) fn backing(&self, at: (f64, f64)) -> [(i32, i32); 2] {
        let b = self.bbox;
        [
            ((b.x - at.0).floor() as i32, (b.y - at.1).floor() as i32),
            (
                (b.right() - at.0).ceil() as i32,
                (b.bottom() - at.1).ceil() as i32,
            ),
        ]
    }
}

/// Labels placed so far and what they must not cover.
pub(super) struct Placer {
    bounds: Rect,
    taken: Vec<Rect>,
    /// Points of lines and markers, with a weight each (a bold path counts more than a faint one).
    points: Vec<((f64, f64), f64)>,
}

impl Placer {
    /// A placer for labels inside `bounds`.
    pub(super) fn new(bounds: Rect) -> Placer {
        Placer {
            bounds,
            taken: Vec::new(),
            points: Vec::new(),
        }
    }

    /// The plot the labels go in.
    pub(super) fn bounds(&self) -> Rect {
        self.bounds
    }

    /// Something a label should not hide (a marker): a box.
    pub(super) fn block(&mut self, r: Rect) {
        self.taken.push(r);
    }

    /// A line a label should not hide, as points `spacing` px apart or closer, each of `weight`.
    pub(super) fn avoid_line(&mut self, points: &[(f64, f64)], weight: f64) {
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = ((b.0 - a.0).hypot(b.1 - a.1) / 4.0).ceil().max(1.0) as usize;
            for k in 0..n {
                let t = k as f64 / n as f64;
                self.points
                    .push(((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)), weight));
            }
        }
        if let Some(&p) = points.last() {
            self.points.push((p, weight));
        }
    }

    /// The best spot for `text` at `size` px (`bold` or not) beside `anchor` (a marker of
    /// radius `gap`), and reserves it.
    pub(super) fn place(
        &mut self,
        anchor: (f64, f64),
        gap: f64,
        text: &str,
        size: f64,
        bold: bool,
    ) -> Spot {
        let w = text_width(text, size) * if bold { 1.1 } else { 1.0 };
        // Clear of the marker by a few pixels on every side, diagonals included.
        let g = gap + 4.0;
        let (above, below) = (-g - 0.5 * size, g + 0.5 * size);
        // Candidates (offsets of the text's middle) in order of preference: upper right first,
        // as map makers do.
        let candidates = [
            (g, above, HPos::Left),
            (g, below, HPos::Left),
            (-g, above, HPos::Right),
            (-g, below, HPos::Right),
            (g + 2.0, 0.0, HPos::Left),
            (-g - 2.0, 0.0, HPos::Right),
            (0.0, above - 2.0, HPos::Center),
            (0.0, below + 2.0, HPos::Center),
        ];
        let mut best: Option<(f64, Spot)> = None;
        for (rank, &(dx, dy, a)) in candidates.iter().enumerate() {
            let offset = (dx.round() as i32, dy.round() as i32);
            let (bx, by) = (
                anchor.0 + f64::from(offset.0),
                anchor.1 + f64::from(offset.1),
            );
            let left = match a {
                HPos::Left => bx,
                HPos::Center => bx - w / 2.0,
                HPos::Right => bx - w,
            };
            let bbox = Rect {
                x: left - 2.0,
                y: by - 0.55 * size - 1.0,
                w: w + 4.0,
                h: 1.1 * size + 2.0,
            };
            let overlap: f64 = self.taken.iter().map(|r| r.overlap(&bbox)).sum();
            let crossed: f64 = self
                .points
                .iter()
                .filter(|(p, _)| bbox.contains(*p))
                .map(|(_, wt)| wt)
                .sum();
            let inside = bbox.overlap(&self.bounds);
            let outside = bbox.w * bbox.h - inside;
            let cost = overlap + 40.0 * crossed + 10.0 * outside + 0.5 * rank as f64;
            if best.as_ref().is_none_or(|(c, _)| cost < *c) {
                best = Some((
                    cost,
                    Spot {
                        offset,
                        anchor: a,
                        bbox,
                    },
                ));
            }
        }
        let spot = best.expect("eight candidates").1;
        self.taken.push(spot.bbox);
        spot
    }

    /// Of the four corner boxes of size `w` × `h` inside `bounds` (inset by `margin`), the one
    /// that hides the least: order upper left, upper right, lower left, lower right.
    pub(super) fn free_corner(&self, w: f64, h: f64, margin: f64) -> Rect {
        let b = self.bounds;
        let corners = [
            (b.x + margin, b.y + margin),
            (b.right() - margin - w, b.y + margin),
            (b.x + margin, b.bottom() - margin - h),
            (b.right() - margin - w, b.bottom() - margin - h),
        ];
        let mut best = (
            f64::MAX,
            Rect {
                x: 0.0,
                y: 0.0,
                w,
                h,
            },
        );
        for (rank, &(x, y)) in corners.iter().enumerate() {
            let r = Rect { x, y, w, h };
            let cost = self.taken.iter().map(|t| t.overlap(&r)).sum::<f64>()
                + 40.0
                    * self
                        .points
                        .iter()
                        .filter(|(p, _)| r.contains(*p))
                        .map(|(_, wt)| wt)
                        .sum::<f64>()
                + 0.1 * rank as f64;
            if cost < best.0 {
                best = (cost, r);
            }
        }
        best.1
    }
}
