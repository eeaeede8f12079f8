//! The superlevel sets {f ≥ level} of a hazard field, traced on a grid by marching squares:
//! what the map's contours paint and what the geofence's exclusion zones are made of.
//!
//! The grid is padded with one ring of nodes that sit on the boundary nodes' positions and lie
//! below every level, so every ring closes: a region that reaches the edge of the grid is
//! closed along the edge.

use super::Field;

/// f sampled at `nx` × `ny` nodes spanning `[x0, x1] × [y0, y1]` (map units), row by row from
/// the south.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
    /// x of the first column.
    pub x0: f64,
    /// y of the first row.
    pub y0: f64,
    /// Node spacing along x.
    pub dx: f64,
    /// Node spacing along y.
    pub dy: f64,
    /// f at node (i, j), at `j * nx + i`.
    pub v: Vec<f64>,
}

impl Grid {
    /// f at the nodes of the box; `Err((x, y, f))` at the first node where f is not finite.
    pub fn sample(
        field: &Field,
        x: [f64; 2],
        y: [f64; 2],
        nx: usize,
        ny: usize,
    ) -> Result<Grid, (f64, f64, f64)> {
        use rayon::prelude::*;
        let dx = (x[1] - x[0]) / (nx - 1) as f64;
        let dy = (y[1] - y[0]) / (ny - 1) as f64;
        let at = |k: usize| [x[0] + (k % nx) as f64 * dx, y[0] + (k / nx) as f64 * dy];
        // Rows in parallel (the map's grid is its largest single cost after the contours).
        let v: Vec<f64> = (0..nx * ny)
            .into_par_iter()
            .with_min_len(nx)
            .map(|k| field.value(at(k)))
            .collect();
        if let Some(k) = v.iter().position(|f| !f.is_finite()) {
            let p = at(k);
            return Err((p[0], p[1], v[k]));
        }
        Ok(Grid {
            nx,
            ny,
            x0: x[0],
            y0: y[0],
            dx,
            dy,
            v,
        })
    }

    /// f at node (i, j).
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.v[j * self.nx + i]
    }
}

/// The closed rings bounding {f ≥ level}, in map units.
pub fn superlevel_rings(grid: &Grid, level: f64) -> Vec<Vec<[f64; 2]>> {
    // Padded grid: node (i, j), 0 ≤ i < nx + 2, sits on the original node (i − 1, j − 1)
    // clamped into the grid; the ring of padding has value −∞ (below every level).
    let (px, py) = (grid.nx + 2, grid.ny + 2);
    let value = |i: usize, j: usize| -> f64 {
        if i == 0 || j == 0 || i == px - 1 || j == py - 1 {
            f64::NEG_INFINITY
        } else {
            grid.at(i - 1, j - 1)
        }
    };
    let position = |i: usize, j: usize| -> [f64; 2] {
        let gi = i.saturating_sub(1).min(grid.nx - 1);
        let gj = j.saturating_sub(1).min(grid.ny - 1);
        [grid.x0 + gi as f64 * grid.dx, grid.y0 + gj as f64 * grid.dy]
    };
    // Where the level crosses the edge between nodes a and b (one above, one below).
    let cross = |a: (usize, usize), b: (usize, usize)| -> [f64; 2] {
        let (va, vb) = (value(a.0, a.1), value(b.0, b.1));
        let (pa, pb) = (position(a.0, a.1), position(b.0, b.1));
        let t = if va == f64::NEG_INFINITY {
            1.0
        } else if vb == f64::NEG_INFINITY {
            0.0
        } else {
            ((level - va) / (vb - va)).clamp(0.0, 1.0)
        };
        [pa[0] + t * (pb[0] - pa[0]), pa[1] + t * (pb[1] - pa[1])]
    };
    // Edge ids: horizontal edge from node (i, j) east = 2 (j px + i); vertical edge north = +1.
    let h = |i: usize, j: usize| 2 * (j * px + i);
    let v = |i: usize, j: usize| 2 * (j * px + i) + 1;

    // Which padded nodes lie in {f ≥ level}, once, so the cell loop reads four flags; and the
    // first and last such node of each padded row, so that only the cells between them are
    // read (every other cell is wholly below the level: most of the map for the upper levels).
    let mut above = vec![0u8; px * py];
    let mut span = vec![(usize::MAX, 0); py];
    for j in 1..py - 1 {
        let row = &grid.v[(j - 1) * grid.nx..j * grid.nx];
        for (i, (a, &f)) in above[j * px + 1..j * px + 1 + grid.nx]
            .iter_mut()
            .zip(row)
            .enumerate()
        {
            if f >= level {
                *a = 1;
                span[j] = (span[j].0.min(i + 1), i + 1);
            }
        }
    }
    let mut segments: Vec<[usize; 2]> = Vec::new();
    for j in 0..py - 1 {
        let (first, last) = (span[j].0.min(span[j + 1].0), span[j].1.max(span[j + 1].1));
        if first > last {
            continue;
        }
        let (south, north) = (
            &above[j * px..(j + 1) * px],
            &above[(j + 1) * px..(j + 2) * px],
        );
        // A cell reads the nodes at i and i + 1; padding keeps first ≥ 1 and last ≤ px − 2.
        for i in first - 1..=last {
            let case = usize::from(south[i])
                | usize::from(south[i + 1]) << 1
                | usize::from(north[i + 1]) << 2
                | usize::from(north[i]) << 3;
            if case == 0 || case == 15 {
                continue;
            }
            let (bottom, right, top, left) = (h(i, j), v(i + 1, j), h(i, j + 1), v(i, j));
            let centre_up = || {
                (value(i, j) + value(i + 1, j) + value(i + 1, j + 1) + value(i, j + 1)) / 4.0
                    >= level
            };
            match case {
                0 | 15 => {}
                1 | 14 => segments.push([left, bottom]),
                2 | 13 => segments.push([bottom, right]),
                3 | 12 => segments.push([left, right]),
                4 | 11 => segments.push([right, top]),
                6 | 9 => segments.push([bottom, top]),
                7 | 8 => segments.push([left, top]),
                // Saddles: the cell's mean decides whether the high corners connect.
                5 => {
                    if centre_up() {
                        segments.push([bottom, right]);
                        segments.push([left, top]);
                    } else {
                        segments.push([left, bottom]);
                        segments.push([right, top]);
                    }
                }
                10 => {
                    if centre_up() {
                        segments.push([left, bottom]);
                        segments.push([right, top]);
                    } else {
                        segments.push([bottom, right]);
                        segments.push([left, top]);
                    }
                }
                _ => unreachable!("a four-bit case"),
            }
        }
    }

    // Every crossed edge is shared by exactly two cells of the padded grid: chain into rings.
    // The segments at each crossed edge, found by sorting (edge, segment) pairs: a table over
    // all the grid's edges would be a megabyte to fault in for a few hundred crossings.
    let mut ends: Vec<(usize, usize)> = segments
        .iter()
        .enumerate()
        .flat_map(|(k, s)| [(s[0], k), (s[1], k)])
        .collect();
    ends.sort_unstable();
    let pair_at = |edge: usize| -> [usize; 2] {
        let i = ends.partition_point(|&(e, _)| e < edge);
        let at = |i: usize| match ends.get(i) {
            Some(&(e, k)) if e == edge => k,
            _ => usize::MAX,
        };
        [at(i), at(i + 1)]
    };
    let point_of = |e: usize| -> [f64; 2] {
        let (node, vertical) = (e / 2, e % 2 == 1);
        let (i, j) = (node % px, node / px);
        if vertical {
            cross((i, j), (i, j + 1))
        } else {
            cross((i, j), (i + 1, j))
        }
    };
    let mut used = vec![false; segments.len()];
    let mut rings = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let first_edge = segments[start][0];
        let mut ring = vec![point_of(first_edge)];
        let (mut seg, mut edge) = (start, segments[start][1]);
        while edge != first_edge {
            ring.push(point_of(edge));
            let pair = pair_at(edge);
            let next = if pair[0] == seg { pair[1] } else { pair[0] };
            if next == usize::MAX || used[next] {
                break;
            }
            used[next] = true;
            seg = next;
            edge = if segments[next][0] == edge {
                segments[next][1]
            } else {
                segments[next][0]
            };
        }
        if ring.len() >= 3 {
            rings.push(ring);
        }
    }
    rings
}

/// Whether `p` is inside the closed ring (even-odd rule).
pub fn inside(p: [f64; 2], ring: &[[f64; 2]]) -> bool {
    let mut odd = false;
    let n = ring.len();
    for k in 0..n {
        let (a, b) = (ring[k], ring[(k + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                odd = !odd;
            }
        }
    }
    odd
}
