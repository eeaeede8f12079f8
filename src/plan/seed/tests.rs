//! Tests of the lattice seed (kept apart so that `seed.rs` reads as the search).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The plain Dijkstra's entry, ordered as `Queue` orders (least cost, then lowest node).
#[derive(PartialEq)]
struct Entry(f64, usize);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

use super::*;
use crate::risk::raster::{Cells, IndexMap};
use crate::risk::{Outside, RiskMap};

#[test]
fn every_edge_costs_more_than_zero_just_above_minus_f_min() {
    // A raster with cells of 6 on the lattice's nodes and 0 between: f is 2.7 at every
    // node and 0.7..1.3 between, so edges' mean f is below every node's. f_min must cover
    // the edges, or Dijkstra at λ just above −f_min relaxes a negative cycle for ever.
    let (a, b) = ([-3.0, -4.0], [3.0, 3.0]);
    let plain = Lattice::new(&Field::default(), a, b, 14.0, 31);
    let (h, o) = (plain.h, plain.origin);
    let (cols, rows) = (2 * plain.nx + 7, 2 * plain.ny + 7);
    let values = (0..cols * rows)
        .map(|k| {
            if (k % cols) % 2 == 0 && (k / cols) % 2 == 0 {
                6.0
            } else {
                0.0
            }
        })
        .collect();
    let cells = Cells {
        ncols: cols,
        nrows: rows,
        values,
    };
    let north_west = [o[0] - 2.0 * h, o[1] + (plain.ny + 1) as f64 * h];
    let index = IndexMap::aligned(north_west, [0.5 * h; 2]);
    let map = RiskMap::new("r".into(), cells, index, Outside::Edge, 0.0).unwrap();
    let field = Field::with_maps(Vec::new(), vec![map]);
    let lat = Lattice::new(&field, a, b, 14.0, 31);
    assert!(lat.f_min < 2.0, "f_min {} (2.7 at the nodes)", lat.f_min);
    for (k, row) in lat.edge_f.iter().enumerate() {
        for (e, fi) in row.iter().enumerate() {
            if lat.active[k] && !fi.is_nan() {
                assert!(fi / lat.edge_len[e] >= lat.f_min, "edge {k}/{e}");
            }
        }
    }
    let path = lat.geodesic(-lat.f_min + 1e-9).unwrap();
    assert!(path.length >= 6.0f64.hypot(7.0));
}

/// The least ∫ (f + λ) dℓ from A to B over the lattice by plain Dijkstra, written out here
/// apart from `geodesic`: no bound, every edge read from the stencil's own geometry.
fn plain_dijkstra(lat: &Lattice, lambda: f64) -> f64 {
    let n = lat.nx * lat.ny;
    let mut dist = vec![f64::INFINITY; n];
    let mut heap = BinaryHeap::new();
    for &(k, fi, len) in &lat.start_edges {
        let c = fi + lambda * len;
        if c < dist[k] {
            dist[k] = c;
            heap.push(Entry(c, k));
        }
    }
    let mut best = f64::INFINITY;
    while let Some(Entry(d, k)) = heap.pop() {
        if d > dist[k] || d >= best {
            continue;
        }
        for &(g, fi, len) in &lat.goal_edges {
            if g == k {
                best = best.min(d + (fi + lambda * len));
            }
        }
        let (i, j) = ((k % lat.nx) as i32, (k / lat.nx) as i32);
        for (e, &(di, dj)) in STENCIL.iter().enumerate() {
            let fi = lat.edge_f[k][e];
            if fi.is_nan() {
                continue;
            }
            let t = (j + dj) as usize * lat.nx + (i + di) as usize;
            let c = d + fi + lambda * lat.edge_len[e];
            if c < dist[t] {
                dist[t] = c;
                heap.push(Entry(c, t));
            }
        }
    }
    best
}

/// ∫ (f + λ) dℓ of a lattice path, edge by edge from the lattice's own edge integrals.
fn cost_of(lat: &Lattice, path: &LatticePath) -> f64 {
    let index = |p: [f64; 2]| {
        let i = ((p[0] - lat.origin[0]) / lat.h).round() as usize;
        let j = ((p[1] - lat.origin[1]) / lat.h).round() as usize;
        j * lat.nx + i
    };
    let pts = &path.points;
    let (first, last) = (index(pts[1]), index(pts[pts.len() - 2]));
    let start = lat.start_edges.iter().find(|e| e.0 == first).unwrap();
    let goal = lat.goal_edges.iter().find(|e| e.0 == last).unwrap();
    let mut cost = start.1 + path.lambda * start.2 + goal.1 + path.lambda * goal.2;
    for w in pts[1..pts.len() - 1].windows(2) {
        let (k, t) = (index(w[0]), index(w[1]));
        let (di, dj) = (
            (t % lat.nx) as i32 - (k % lat.nx) as i32,
            (t / lat.nx) as i32 - (k / lat.nx) as i32,
        );
        let e = STENCIL.iter().position(|&s| s == (di, dj)).unwrap();
        cost += lat.edge_f[k][e] + path.lambda * lat.edge_len[e];
    }
    cost
}

#[test]
fn the_bounded_search_finds_what_plain_dijkstra_finds() {
    // A*'s bound D(p) + (f_min + λ)·|p − B| must never overestimate, or `geodesic` would
    // stop at a dearer path: its path costs what plain Dijkstra's least costs, for λ from
    // just above −f_min to far above the field, on analytic sources and on a raster.
    use crate::risk::{Shape, Source};
    // The paper's four rational sources (eq. 2.2): centre, a, b.
    let paper = Field::new(
        [
            ([-1.3, -1.3], 4.0, 1.0),
            ([1.9, 1.6], 2.0, 1.0),
            ([0.4, 0.1], 1.0, 1.0),
            ([0.6, 0.1], 1.0, 0.5),
        ]
        .map(|(c, a, b)| Source::new(c, a, b, 1.0, 1.0, 0.0, Shape::Rational))
        .to_vec(),
    );
    let fields = [
        paper,
        crate::plan::test_field(),
        crate::plan::test_raster_field(),
    ];
    for (n, field) in fields.iter().enumerate() {
        let lat = Lattice::new(field, [-3.0, -4.0], [3.0, 3.0], 14.56, 41);
        for mu in [1e-6, 1e-3, 0.03, 0.1, 0.3, 1.0, 3.0, 30.0, 1e3] {
            let lambda = mu - lat.f_min;
            let path = lat.geodesic(lambda).unwrap();
            let (ours, least) = (cost_of(&lat, &path), plain_dijkstra(&lat, lambda));
            assert!(
                (ours - least).abs() <= 1e-12 * least.abs().max(1.0),
                "field {n}, λ = {lambda}: A* path costs {ours}, Dijkstra's least {least}"
            );
        }
    }
}
