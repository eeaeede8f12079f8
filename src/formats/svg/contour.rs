//! Contours of the hazard field: contour levels that show the structure of long-tailed rational
//! hazards, and the rings of {f ≥ level} ([`crate::risk::level_set`]) in the order to paint them.
//!
//! plotters fills plain polygons, without holes; a region {f ≥ Lₖ} can have holes (a local
//! minimum of f ringed by higher values). So the rings of all levels are painted one by one,
//! each filled with the band of f just inside it, every ring after all the rings round it
//! ([`patches`]): a point then takes the colour of the innermost ring round it, and no contour
//! lies between the two, so the colour is the point's own band.

pub(super) use crate::risk::level_set::Grid;
use crate::risk::level_set::{inside, superlevel_rings};

/// About `n` contour levels, evenly spaced in log f between the 5th percentile of the grid and
/// its maximum, each rounded to two significant digits.
///
/// Rational hazards fall off like 1/r², so most of a map is low: evenly spaced levels would put
/// every line in a small disc round each centre, while geometric ones space them evenly in
/// distance. Empty when f is flat (no hazards, or all zero).
pub(super) fn levels(grid: &Grid, n: usize) -> Vec<f64> {
    // Only the maximum and one order statistic are needed: a selection, not a sort.
    let Some(hi) = grid.v.iter().copied().max_by(f64::total_cmp) else {
        return Vec::new();
    };
    if hi <= 0.0 {
        return Vec::new();
    }
    let mut values: Vec<f64> = grid.v.clone();
    let k = values.len() / 20;
    let (_, &mut fifth, _) = values.select_nth_unstable_by(k, f64::total_cmp);
    let lo = fifth.max(hi * 1e-3);
    if hi <= lo * 1.05 {
        return Vec::new();
    }
    // Stop short of the maximum: a level at the peak would be a dot.
    let top = lo * (hi / lo).powf(0.97);
    let mut out: Vec<f64> = (0..n)
        .map(|k| round2(lo * (top / lo).powf(k as f64 / (n - 1).max(1) as f64)))
        .collect();
    out.dedup();
    out
}

/// `v` rounded to two significant digits, as the nearest double to that decimal (so that it
/// prints as 0.47, not 0.47000000000000003).
fn round2(v: f64) -> f64 {
    format!("{v:.1e}").parse().unwrap_or(v)
}

/// One ring to paint: a closed contour in map units, and the band of f just inside it
/// (band 0 lies below the lowest level, band k + 1 between levels k and k + 1).
#[derive(Debug, Clone)]
pub(super) struct Patch {
    pub ring: Vec<[f64; 2]>,
    pub level: usize,
    pub band: usize,
}

/// Every contour ring of every level, in the order to paint them: each after all the rings
/// that contain it, lower levels first among rings at the same depth (rings along the whole
/// edge of the map coincide).
pub(super) fn patches(grid: &Grid, levels: &[f64]) -> Vec<Patch> {
    use rayon::prelude::*;
    // The levels are independent: traced in parallel, kept in order.
    let rings: Vec<(usize, Vec<[f64; 2]>)> = levels
        .par_iter()
        .enumerate()
        .flat_map_iter(|(k, &level)| {
            superlevel_rings(grid, level)
                .into_iter()
                .map(move |r| (k, r))
        })
        .collect();
    // A vertex strictly inside the map stands for its ring: rings of different levels never
    // cross, but they can share the map's edge. A ring with no such vertex runs round the
    // whole edge and is inside nothing.
    let (x1, y1) = (
        grid.x0 + (grid.nx - 1) as f64 * grid.dx,
        grid.y0 + (grid.ny - 1) as f64 * grid.dy,
    );
    let (ex, ey) = (1e-9 * grid.dx.abs(), 1e-9 * grid.dy.abs());
    let probe = |ring: &[[f64; 2]]| {
        ring.iter().copied().find(|p| {
            p[0] > grid.x0 + ex && p[0] < x1 - ex && p[1] > grid.y0 + ey && p[1] < y1 - ey
        })
    };
    let mut out: Vec<(usize, Patch)> = rings
        .iter()
        .enumerate()
        .map(|(i, (k, ring))| {
            let (mut depth, mut same) = (0, 0);
            if let Some(p) = probe(ring) {
                for (j, (kj, other)) in rings.iter().enumerate() {
                    if j != i && inside(p, other) {
                        depth += 1;
                        same += usize::from(kj == k);
                    }
                }
            }
            // Inside an even number of its own level's rings, the ring bounds {f ≥ Lₖ} from
            // outside (band k + 1 within); inside an odd number it bounds a hole (band k).
            let band = if same % 2 == 0 { k + 1 } else { *k };
            (
                depth,
                Patch {
                    ring: ring.clone(),
                    level: *k,
                    band,
                },
            )
        })
        .collect();
    out.sort_by_key(|(depth, p)| (*depth, p.level));
    out.into_iter().map(|(_, p)| p).collect()
}

/// `points` with those closer than `tolerance` to the line through their kept neighbours
/// dropped (Ramer–Douglas–Peucker), distances measured after scaling x by `scale[0]` and y by
/// `scale[1]` (pixels per unit); the first and last points are always kept. Pictures stay
/// small (a 2001-point extremal becomes a few hundred points) and look the same.
pub(super) fn simplify(points: &[[f64; 2]], scale: [f64; 2], tolerance: f64) -> Vec<[f64; 2]> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let px = |p: [f64; 2]| (p[0] * scale[0], p[1] * scale[1]);
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0usize, points.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (px(points[a]), px(points[b]));
        let (dx, dy) = (pb.0 - pa.0, pb.1 - pa.1);
        let len = dx.hypot(dy);
        let mut worst = (0.0, a);
        for (i, &q) in points.iter().enumerate().take(b).skip(a + 1) {
            let p = px(q);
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
    use crate::risk::{Field, Shape, Source};

    fn shoelace(r: &[[f64; 2]]) -> f64 {
        let n = r.len();
        (0..n)
            .map(|k| {
                let (a, b) = (r[k], r[(k + 1) % n]);
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
            .abs()
            / 2.0
    }

    #[test]
    fn a_round_hazard_has_a_circular_contour_of_the_right_radius() {
        // f = 1 / (1 + r²) ≥ 0.2  ⇔  r ≤ 2.
        let field = Field::new(vec![Source::new(
            [0.0, 0.0],
            1.0,
            1.0,
            1.0,
            1.0,
            0.0,
            Shape::Rational,
        )]);
        let grid = Grid::sample(&field, [-4.0, 4.0], [-4.0, 4.0], 161, 161).unwrap();
        let rings = superlevel_rings(&grid, 0.2);
        assert_eq!(rings.len(), 1);
        for p in &rings[0] {
            let r = p[0].hypot(p[1]);
            assert!((r - 2.0).abs() < 0.01, "point {p:?} at radius {r}");
        }
        let area = shoelace(&rings[0]);
        assert!((area - std::f64::consts::PI * 4.0).abs() < 0.02, "{area}");
    }

    #[test]
    fn a_region_cut_by_the_map_edge_is_closed_along_the_edge() {
        // The half plane x ≥ 0 of a field growing eastward: a rectangle [0, 1] × [-1, 1].
        let field = Field::new(vec![Source::new(
            [5.0, 0.0],
            1.0,
            1.0,
            1.0,
            0.0,
            0.0,
            Shape::Rational,
        )]);
        let level = field.value([0.0, 0.0]);
        let grid = Grid::sample(&field, [-1.0, 1.0], [-1.0, 1.0], 41, 41).unwrap();
        let rings = superlevel_rings(&grid, level * (1.0 - 1e-12));
        assert_eq!(rings.len(), 1);
        assert!((shoelace(&rings[0]) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn geometric_levels_increase_and_stay_below_the_peak() {
        let field = Field::new(vec![Source::new(
            [0.0, 0.0],
            4.0,
            1.0,
            1.0,
            1.0,
            0.0,
            Shape::Rational,
        )]);
        let grid = Grid::sample(&field, [-5.0, 5.0], [-5.0, 5.0], 101, 101).unwrap();
        let l = levels(&grid, 10);
        assert!(l.len() >= 8);
        assert!(l.windows(2).all(|w| w[1] > w[0]));
        assert!(*l.last().unwrap() < 4.0);
        let ratios: Vec<f64> = l.windows(2).map(|w| w[1] / w[0]).collect();
        let (min, max) = ratios
            .iter()
            .fold((f64::MAX, 0f64), |(a, b), &r| (a.min(r), b.max(r)));
        assert!(max / min < 1.2, "ratios {ratios:?}");
    }

    #[test]
    fn a_hole_is_painted_in_the_band_below_its_level() {
        // Three hazards round the origin: f has a local minimum there, ringed by higher values.
        let field = Field::new(
            (0..3)
                .map(|k| {
                    let a = k as f64 * 2.0 * std::f64::consts::PI / 3.0;
                    Source::new(
                        [a.cos(), a.sin()],
                        1.0,
                        0.05,
                        1.0,
                        1.0,
                        0.0,
                        Shape::Rational,
                    )
                })
                .collect(),
        );
        let grid = Grid::sample(&field, [-3.0, 3.0], [-3.0, 3.0], 121, 121).unwrap();
        // A level between f at the minimum and f on the ring of hazards.
        let low = field.value([0.0, 0.0]);
        let level = low * 1.01;
        let levels = [level];
        let patches = patches(&grid, &levels);
        // One outer ring (band 1 inside) and the hole round the origin (band 0 inside), the
        // hole painted after the ring round it.
        assert_eq!(patches.len(), 2, "{patches:?}");
        assert_eq!(patches[0].band, 1);
        assert_eq!(patches[1].band, 0);
        assert!(inside([0.0, 0.0], &patches[1].ring));
        assert!(inside([0.0, 0.0], &patches[0].ring));
    }

    #[test]
    fn simplify_keeps_corners_and_drops_collinear_points() {
        let pts: Vec<[f64; 2]> = (0..=10)
            .map(|i| [i as f64, 0.0])
            .chain((1..=10).map(|i| [10.0, i as f64]))
            .collect();
        assert_eq!(
            simplify(&pts, [1.0, 1.0], 0.1),
            vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]
        );
        // Scaled up 100 times, a bump of 0.01 units is a pixel: kept.
        let bump = vec![[0.0, 0.0], [0.5, 0.01], [1.0, 0.0]];
        assert_eq!(simplify(&bump, [100.0, 100.0], 0.3).len(), 3);
        assert_eq!(simplify(&bump, [1.0, 1.0], 0.3).len(), 2);
    }
}
