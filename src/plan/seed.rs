//! The global initial guess (docs/math.md, "How mavplan solves it"): shortest paths on a fine lattice with edge cost
//! ∫ (f + λ) dℓ.
//!
//! Minimising ∫ f dℓ over paths of length V̄ is minimising ∫ (f + λ) dℓ with a multiplier λ
//! for the length; along an extremal λ is the Hamiltonian H = V̄|ψ| − f, so |ψ| = (λ + f)/V̄.
//! A lattice geodesic for λ therefore gives both a corridor between the hazards (globally,
//! by Dijkstra, where Newton alone only finds the corridor it starts in) and a costate to start
//! the shooting from. Larger λ gives shorter paths; λ → −min f lets them wander.

mod queue;

use queue::Queue;

use super::pmp::State;
use super::shooting::Guess;
use crate::risk::Field;

/// 16-neighbour stencil: headings every 26.6° at most, paths within ~2.7 % of the true length.
const STENCIL: [(i32, i32); 16] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
    (2, 1),
    (1, 2),
    (-1, 2),
    (-2, 1),
    (-2, -1),
    (-1, -2),
    (1, -2),
    (2, -1),
];

/// The lattice over the ellipse of all paths from A to B no longer than the longest V̄.
pub struct Lattice {
    nx: usize,
    ny: usize,
    origin: [f64; 2],
    h: f64,
    /// Whether a node lies inside the ellipse.
    active: Vec<bool>,
    /// ∫ f dℓ along each node's 16 edges (NaN where the edge leaves the ellipse).
    edge_f: Vec<[f64; 16]>,
    edge_len: [f64; 16],
    /// Extra edges from A (node `nx*ny`) and into B (node `nx*ny + 1`): (node, ∫f, length).
    start_edges: Vec<(usize, f64, f64)>,
    goal_edges: Vec<(usize, f64, f64)>,
    /// Each node's entry in `goal_edges` (usize::MAX where it has none).
    goal_slot: Vec<usize>,
    start: [f64; 2],
    goal: [f64; 2],
    /// Each node's straight distance to B, for the A* bound.
    to_goal: Vec<f64>,
    /// Each node's least ∫ (f − f_min) dℓ on to B over the lattice (infinite where B cannot be
    /// reached), for the A* bound.
    excess_to_goal: Vec<f64>,
    /// Least f over the active nodes and the mean f along each edge: λ must stay above
    /// −f_min for Dijkstra (every edge cost positive), and every path costs at least
    /// ∫ (f − f_min) dℓ plus (f_min + λ) times its length, which makes A*'s bound.
    pub f_min: f64,
    /// Mean f over the active nodes: the scale of λ.
    pub f_mean: f64,
}

/// A lattice geodesic for one λ.
#[derive(Debug, Clone)]
pub struct LatticePath {
    /// The multiplier λ it was found for.
    pub lambda: f64,
    /// A, the lattice nodes, B.
    pub points: Vec<[f64; 2]>,
    /// Its length.
    pub length: f64,
}

fn simpson_edge(field: &Field, p: [f64; 2], q: [f64; 2]) -> (f64, f64) {
    let len = (q[0] - p[0]).hypot(q[1] - p[1]);
    let m = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
    (
        len * (field.value(p) + 4.0 * field.value(m) + field.value(q)) / 6.0,
        len,
    )
}

/// The stencil's edge pointing the other way: entries come in ± pairs.
fn reverse(e: usize) -> usize {
    let (di, dj) = STENCIL[e];
    STENCIL
        .iter()
        .position(|&(a, b)| a == -di && b == -dj)
        .expect("the stencil is symmetric")
}

impl Lattice {
    /// A lattice of about `n` nodes along the longer side of the ellipse |p − A| + |p − B| ≤ L.
    ///
    /// Each edge's Simpson integral needs f at its ends and its midpoint: f is sampled once per
    /// node and once per undirected edge (an edge and its reverse share the midpoint), rows in
    /// parallel, and the sums are taken in a fixed order, so the lattice does not depend on the
    /// number of threads.
    pub fn new(field: &Field, start: [f64; 2], goal: [f64; 2], longest: f64, n: usize) -> Self {
        use rayon::prelude::*;
        let chord = (goal[0] - start[0]).hypot(goal[1] - start[1]);
        let a = 0.5 * longest.max(chord * 1.0001) * 1.02;
        let b = (a * a - 0.25 * chord * chord).max(0.0).sqrt();
        let th = (goal[1] - start[1]).atan2(goal[0] - start[0]);
        let wx = (a * a * th.cos().powi(2) + b * b * th.sin().powi(2)).sqrt();
        let wy = (a * a * th.sin().powi(2) + b * b * th.cos().powi(2)).sqrt();
        let c = [0.5 * (start[0] + goal[0]), 0.5 * (start[1] + goal[1])];
        let h = 2.0 * wx.max(wy) / (n - 1) as f64;
        let (nx, ny) = (
            (2.0 * wx / h).ceil() as usize + 1,
            (2.0 * wy / h).ceil() as usize + 1,
        );
        let origin = [c[0] - wx, c[1] - wy];
        let pos = |i: usize, j: usize| [origin[0] + i as f64 * h, origin[1] + j as f64 * h];
        let inside = |p: [f64; 2]| {
            (p[0] - start[0]).hypot(p[1] - start[1]) + (p[0] - goal[0]).hypot(p[1] - goal[1])
                <= 2.0 * a
        };
        // f at every node inside the ellipse (NaN outside: not a node).
        let node_f: Vec<f64> = (0..nx * ny)
            .into_par_iter()
            .map(|k| {
                let p = pos(k % nx, k / nx);
                if inside(p) {
                    field.value(p)
                } else {
                    f64::NAN
                }
            })
            .collect();
        let active: Vec<bool> = node_f.iter().map(|f| !f.is_nan()).collect();
        let (mut f_min, mut f_sum, mut count) = (f64::INFINITY, 0.0, 0usize);
        for &f in node_f.iter().filter(|f| !f.is_nan()) {
            f_min = f_min.min(f);
            f_sum += f;
            count += 1;
        }
        let edge_len = STENCIL.map(|(di, dj)| h * ((di * di + dj * dj) as f64).sqrt());
        // The far end of edge e from node (i, j), when both are nodes.
        let target = |i: usize, j: usize, e: usize| {
            let (di, dj) = STENCIL[e];
            let (ti, tj) = (i as i32 + di, j as i32 + dj);
            let inside = ti >= 0 && tj >= 0 && ti < nx as i32 && tj < ny as i32;
            let t = (tj.max(0) as usize) * nx + ti.max(0) as usize;
            (inside && active[t]).then_some(t)
        };
        // f at the midpoint of each undirected edge, held by the end whose stencil entry is the
        // first of its ± pair.
        let reversed: [usize; 16] = std::array::from_fn(reverse);
        let forward = |e: usize| e < reversed[e];
        let mid_f: Vec<[f64; 16]> = (0..nx * ny)
            .into_par_iter()
            .map(|k| {
                let mut row = [f64::NAN; 16];
                let (i, j) = (k % nx, k / nx);
                if active[k] {
                    for e in (0..16).filter(|&e| forward(e)) {
                        if target(i, j, e).is_some() {
                            let (di, dj) = STENCIL[e];
                            let q = pos((i as i32 + di) as usize, (j as i32 + dj) as usize);
                            let p = pos(i, j);
                            row[e] = field.value([0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])]);
                        }
                    }
                }
                row
            })
            .collect();
        // Each edge's Simpson integral at the stencil's length, and the least mean f along an
        // edge of each node (the bound below must cover edges as well as nodes).
        let (edge_f, edge_mins): (Vec<[f64; 16]>, Vec<f64>) = (0..nx * ny)
            .into_par_iter()
            .map(|k| {
                let mut row = [f64::NAN; 16];
                let mut least = f64::INFINITY;
                let (i, j) = (k % nx, k / nx);
                if active[k] {
                    for (e, slot) in row.iter_mut().enumerate() {
                        if let Some(t) = target(i, j, e) {
                            let fm = if forward(e) {
                                mid_f[k][e]
                            } else {
                                mid_f[t][reversed[e]]
                            };
                            *slot = edge_len[e] * (node_f[k] + 4.0 * fm + node_f[t]) / 6.0;
                            least = least.min(*slot / edge_len[e]);
                        }
                    }
                }
                (row, least)
            })
            .unzip();
        // A and B join the lattice through every active node within 2.5 h.
        let near = |p: [f64; 2]| {
            let mut out = Vec::new();
            let (ci, cj) = (
                ((p[0] - origin[0]) / h).round() as i64,
                ((p[1] - origin[1]) / h).round() as i64,
            );
            for dj in -3..=3 {
                for di in -3..=3 {
                    let (i, j) = (ci + di, cj + dj);
                    if i < 0 || j < 0 || i >= nx as i64 || j >= ny as i64 {
                        continue;
                    }
                    let (i, j) = (i as usize, j as usize);
                    let q = pos(i, j);
                    if active[j * nx + i] && (q[0] - p[0]).hypot(q[1] - p[1]) <= 2.5 * h {
                        let (fi, len) = simpson_edge(field, p, q);
                        out.push((j * nx + i, fi, len));
                    }
                }
            }
            out
        };
        let start_edges = near(start);
        let goal_edges = near(goal);
        let mut goal_slot = vec![usize::MAX; nx * ny];
        for (g, &(k, _, _)) in goal_edges.iter().enumerate() {
            goal_slot[k] = g;
        }
        // An edge's mean f can lie below every node's (a raster's low cell between nodes, a
        // narrow valley): with λ between the two some edge costs would be negative, and
        // Dijkstra would then relax a negative cycle without end. The bound covers the edges.
        f_min = edge_mins.iter().copied().fold(f_min, f64::min);
        for &(_, fi, len) in start_edges.iter().chain(&goal_edges) {
            if len > 0.0 {
                f_min = f_min.min(fi / len);
            }
        }
        let to_goal = (0..nx * ny)
            .map(|k| {
                let p = [
                    origin[0] + (k % nx) as f64 * h,
                    origin[1] + (k / nx) as f64 * h,
                ];
                (p[0] - goal[0]).hypot(p[1] - goal[1])
            })
            .collect();
        let f_min = if count > 0 { f_min } else { 0.0 };
        let excess_to_goal = excess_to_goal(&edge_f, &edge_len, &goal_edges, f_min, nx);
        Lattice {
            nx,
            ny,
            origin,
            h,
            active,
            edge_f,
            edge_len,
            start_edges,
            goal_edges,
            goal_slot,
            start,
            goal,
            to_goal,
            excess_to_goal,
            f_min,
            f_mean: if count > 0 { f_sum / count as f64 } else { 0.0 },
        }
    }

    fn pos(&self, k: usize) -> [f64; 2] {
        [
            self.origin[0] + (k % self.nx) as f64 * self.h,
            self.origin[1] + (k / self.nx) as f64 * self.h,
        ]
    }

    /// The lattice geodesic of ∫ (f + λ) dℓ from A to B (λ > −f_min), by A*: Dijkstra
    /// ordered by the cost so far plus a bound that no way on to B beats. With
    /// f + λ = (f − f_min) + (f_min + λ), a way on from p costs at least the least
    /// ∫ (f − f_min) dℓ from p to B (one backward Dijkstra, made with the lattice, whatever λ)
    /// plus (f_min + λ)·|p − B| (its length is at least the distance); the bound drops by no
    /// more than an edge's cost along it, so the first time B comes off the heap its path is
    /// the least, as Dijkstra's would be, with few nodes expanded off it.
    pub fn geodesic(&self, lambda: f64) -> Option<LatticePath> {
        let rate = (self.f_min + lambda).max(0.0);
        let rate = if rate.is_finite() { rate } else { 0.0 };
        let bound = |k: usize| {
            if k < self.to_goal.len() {
                self.excess_to_goal[k] + rate * self.to_goal[k]
            } else {
                0.0
            }
        };
        let n = self.nx * self.ny;
        let (src, dst) = (n, n + 1);
        let mut dist = vec![f64::INFINITY; n + 2];
        let mut prev = vec![usize::MAX; n + 2];
        // Node index steps of the stencil's edges (an edge is only followed when it exists).
        let step = STENCIL.map(|(di, dj)| dj as isize * self.nx as isize + di as isize);
        let mut heap = Queue::new(n + 2);
        dist[src] = 0.0;
        // A straight A → B edge when the two are close enough to be joined directly.
        for &(k, fi, len) in &self.start_edges {
            let c = fi + lambda * len;
            if c < dist[k] {
                dist[k] = c;
                prev[k] = src;
                heap.push(c + bound(k), k);
            }
        }
        // The queue holds one entry per node, at its latest cost: none is stale.
        while let Some((_, k)) = heap.pop() {
            if k == dst {
                break;
            }
            let d = dist[k];
            if let Some(&(_, fi, len)) = self.goal_edges.get(self.goal_slot[k]) {
                let c = d + (fi + lambda * len);
                if c < dist[dst] {
                    dist[dst] = c;
                    prev[dst] = k;
                    heap.push(c, dst);
                }
            }
            for (e, &fi) in self.edge_f[k].iter().enumerate() {
                if fi.is_nan() {
                    continue;
                }
                let t = (k as isize + step[e]) as usize;
                let c = d + fi + lambda * self.edge_len[e];
                if c < dist[t] {
                    dist[t] = c;
                    prev[t] = k;
                    heap.push(c + bound(t), t);
                }
            }
        }
        if !dist[dst].is_finite() {
            return None;
        }
        let mut points = vec![self.goal];
        let mut k = prev[dst];
        while k != src {
            points.push(self.pos(k));
            k = prev[k];
        }
        points.push(self.start);
        points.reverse();
        let length = points
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum();
        Some(LatticePath {
            lambda,
            points,
            length,
        })
    }

    /// Whether node `k` exists (for tests).
    pub fn is_active(&self, k: usize) -> bool {
        self.active.get(k).copied().unwrap_or(false)
    }

    /// The lattice spacing.
    pub fn spacing(&self) -> f64 {
        self.h
    }
}

/// Each node's least ∫ (f − f_min) dℓ on to B over the lattice: Dijkstra backwards from B,
/// every edge at its own cost less f_min times its length (not below 0: f_min bounds every
/// edge's mean f), relaxed along the same edges the forward search takes.
fn excess_to_goal(
    edge_f: &[[f64; 16]],
    edge_len: &[f64; 16],
    goal_edges: &[(usize, f64, f64)],
    f_min: f64,
    nx: usize,
) -> Vec<f64> {
    let step = STENCIL.map(|(di, dj)| dj as isize * nx as isize + di as isize);
    let mut dist = vec![f64::INFINITY; edge_f.len()];
    let mut heap = Queue::new(edge_f.len());
    for &(k, fi, len) in goal_edges {
        let c = (fi - f_min * len).max(0.0);
        if c < dist[k] {
            dist[k] = c;
            heap.push(c, k);
        }
    }
    while let Some((d, t)) = heap.pop() {
        // Every node k with an edge e into t: t = k + step[e].
        for (e, &s) in step.iter().enumerate() {
            let k = t as isize - s;
            if k < 0 || k as usize >= edge_f.len() {
                continue;
            }
            let k = k as usize;
            let fi = edge_f[k][e];
            if fi.is_nan() {
                continue;
            }
            let c = d + (fi - f_min * edge_len[e]).max(0.0);
            if c < dist[k] {
                dist[k] = c;
                heap.push(c, k);
            }
        }
    }
    dist
}

/// The point at arc length `l` along a polyline with cumulative lengths `cum`.
fn at_length(points: &[[f64; 2]], cum: &[f64], l: f64) -> [f64; 2] {
    let l = l.clamp(0.0, *cum.last().unwrap());
    let i = cum.partition_point(|&c| c <= l).clamp(1, points.len() - 1);
    let seg = cum[i] - cum[i - 1];
    let t = if seg > 0.0 {
        (l - cum[i - 1]) / seg
    } else {
        0.0
    };
    [
        points[i - 1][0] + t * (points[i][0] - points[i - 1][0]),
        points[i - 1][1] + t * (points[i][1] - points[i - 1][1]),
    ]
}

fn cumulative(points: &[[f64; 2]]) -> Vec<f64> {
    let mut cum = vec![0.0];
    for w in points.windows(2) {
        cum.push(cum.last().unwrap() + (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]));
    }
    cum
}

/// Resamples a polyline at `n + 1` points evenly spaced in arc length and smooths away the
/// lattice's zig-zag with a moving average `window` wide (ends stay put).
pub fn smooth(points: &[[f64; 2]], n: usize, window: f64) -> Vec<[f64; 2]> {
    let cum = cumulative(points);
    let total = *cum.last().unwrap();
    let even: Vec<[f64; 2]> = (0..=n)
        .map(|i| at_length(points, &cum, total * i as f64 / n as f64))
        .collect();
    let w = ((window / (total / n as f64)).round() as usize).max(1);
    (0..=n)
        .map(|i| {
            if i == 0 || i == n {
                return even[i];
            }
            let half = w.min(i).min(n - i);
            let (mut sx, mut sy) = (0.0, 0.0);
            for p in &even[i - half..=i + half] {
                sx += p[0];
                sy += p[1];
            }
            let c = (2 * half + 1) as f64;
            [sx / c, sy / c]
        })
        .collect()
}

/// Multiple-shooting nodes for length `vbar` along a path with multiplier `lambda`: positions at
/// s = k/M, headings along the path, |ψ| = (λ + f)/V̄.
pub fn guess_from_path(
    field: &Field,
    points: &[[f64; 2]],
    lambda: f64,
    vbar: f64,
    segments: usize,
) -> Guess {
    let cum = cumulative(points);
    let total = *cum.last().unwrap();
    let d = total / (8.0 * segments as f64);
    let nodes = (0..segments)
        .map(|k| {
            let l = total * k as f64 / segments as f64;
            let p = at_length(points, &cum, l);
            let (a, b) = (
                at_length(points, &cum, (l - d).max(0.0)),
                at_length(points, &cum, l + d),
            );
            let (tx, ty) = (b[0] - a[0], b[1] - a[1]);
            let tn = tx.hypot(ty).max(1e-300);
            let mag = ((lambda + field.value(p)) / vbar).max(1e-9);
            [p[0], p[1], mag * tx / tn, mag * ty / tn] as State
        })
        .collect();
    Guess { nodes }
}

#[cfg(test)]
mod tests;
