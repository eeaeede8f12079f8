//! Label placement: each label goes to whichever of eight spots round its anchor overlaps the
//! least with labels already placed, with markers and lines, and with the edge of the plot.

use super::axes::Rect;
use super::doc::{text_width, Anchor};

/// Where a label was put: its text's baseline point, anchor, and the box it covers.
#[derive(Debug, Clone, Copy)]
pub(super) struct Spot {
    pub at: (f64, f64),
    pub anchor: Anchor,
    pub bbox: Rect,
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

    /// The best spot for `text` at `size` px beside `anchor` (a marker of radius `gap`), and
    /// reserves it.
    pub(super) fn place(&mut self, anchor: (f64, f64), gap: f64, text: &str, size: f64) -> Spot {
        let w = text_width(text, size);
        let (x, y) = anchor;
        // Clear of the marker by a few pixels on every side, diagonals included.
        let g = gap + 4.0;
        let (above, below) = (y - g - 0.2 * size, y + g + 0.8 * size);
        // Candidates in order of preference: upper right first, as map makers do.
        let candidates = [
            (x + g, above, Anchor::Start),
            (x + g, below, Anchor::Start),
            (x - g, above, Anchor::End),
            (x - g, below, Anchor::End),
            (x + g + 2.0, y + 0.35 * size, Anchor::Start),
            (x - g - 2.0, y + 0.35 * size, Anchor::End),
            (x, above - 2.0, Anchor::Middle),
            (x, below + 2.0, Anchor::Middle),
        ];
        let mut best: Option<(f64, Spot)> = None;
        for (rank, &(bx, by, a)) in candidates.iter().enumerate() {
            let left = match a {
                Anchor::Start => bx,
                Anchor::Middle => bx - w / 2.0,
                Anchor::End => bx - w,
            };
            let bbox = Rect {
                x: left - 1.0,
                y: by - 0.8 * size - 1.0,
                w: w + 2.0,
                h: size + 2.0,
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
                        at: (bx, by),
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
