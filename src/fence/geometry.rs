//! Plane geometry of zones and legs, in metres east and north of home: the few exact
//! predicates the fence needs (inside, distance, crossing) and the outward simplification that
//! keeps a zone round what it must contain.

/// A point, metres east and north.
pub type P = [f64; 2];

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1]]
}
fn cross(a: P, b: P) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn dot(a: P, b: P) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Twice the signed area of `ring` (positive when counter-clockwise).
pub fn signed_area2(ring: &[P]) -> f64 {
    (0..ring.len())
        .map(|k| cross(ring[k], ring[(k + 1) % ring.len()]))
        .sum()
}

/// Whether `p` is inside the closed `ring` (even-odd rule), as the map's contours decide it.
pub use crate::risk::level_set::inside;

/// Distance from `p` to the segment `a`–`b`.
pub fn point_segment(p: P, a: P, b: P) -> f64 {
    point_segment2(p, a, b).sqrt()
}

/// The square of [`point_segment`]: what a search for the nearest segment compares (one square
/// root at the end; metres never come near overflow, so no `hypot`).
pub fn point_segment2(p: P, a: P, b: P) -> f64 {
    project(p, a, b).1
}

/// The point of the segment `a`–`b` nearest `p`, as its fraction t ∈ [0, 1] along the segment,
/// and the squared distance to it.
pub fn project(p: P, a: P, b: P) -> (f64, f64) {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let t = if len2 == 0.0 {
        0.0
    } else {
        (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
    };
    let d = [p[0] - a[0] - t * ab[0], p[1] - a[1] - t * ab[1]];
    (t, dot(d, d))
}

/// Whether the segments `a`–`b` and `c`–`d` share a point.
pub fn segments_meet(a: P, b: P, c: P, d: P) -> bool {
    let side = |p: P, q: P, r: P| cross(sub(q, p), sub(r, p));
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    // Touching or collinear: some endpoint lies on the other segment.
    point_segment(a, c, d) == 0.0
        || point_segment(b, c, d) == 0.0
        || point_segment(c, a, b) == 0.0
        || point_segment(d, a, b) == 0.0
}

/// Distance between the segments `a`–`b` and `c`–`d` (0 when they meet).
pub fn segment_segment(a: P, b: P, c: P, d: P) -> f64 {
    if segments_meet(a, b, c, d) {
        return 0.0;
    }
    point_segment(a, c, d)
        .min(point_segment(b, c, d))
        .min(point_segment(c, a, b))
        .min(point_segment(d, a, b))
}

/// Distance from `p` to the boundary of `ring`.
pub fn distance_to_boundary(p: P, ring: &[P]) -> f64 {
    (0..ring.len())
        .map(|k| point_segment(p, ring[k], ring[(k + 1) % ring.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from the segment `a`–`b` to the boundary of `ring`.
pub fn segment_to_boundary(a: P, b: P, ring: &[P]) -> f64 {
    (0..ring.len())
        .map(|k| segment_segment(a, b, ring[k], ring[(k + 1) % ring.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// Whether the closed `ring` is simple: no two non-adjacent edges meet, no edge has length 0.
pub fn is_simple(ring: &[P]) -> bool {
    let n = ring.len();
    if n < 3 {
        return false;
    }
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if a == b {
            return false;
        }
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue; // adjacent through the closing edge
            }
            if segments_meet(a, b, ring[j], ring[(j + 1) % n]) {
                return false;
            }
        }
    }
    true
}

/// Ramer–Douglas–Peucker on a closed ring: the vertices kept so that every dropped one lies
/// within `tolerance` of the chord that replaces it. The ring is cut at its vertex farthest from
/// the first, so both halves are open polylines.
pub fn simplify_ring(ring: &[P], tolerance: f64) -> Vec<P> {
    let n = ring.len();
    if n <= 3 {
        return ring.to_vec();
    }
    let far = (1..n)
        .max_by(|&i, &j| {
            let d = |k: usize| (ring[k][0] - ring[0][0]).hypot(ring[k][1] - ring[0][1]);
            d(i).total_cmp(&d(j))
        })
        .unwrap_or(n / 2);
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[far] = true;
    let mut stack = vec![(0, far), (far, n)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (ring[a], ring[b % n]);
        let mut worst = (0.0, a);
        for (k, &p) in ring.iter().enumerate().take(b).skip(a + 1) {
            let d = point_segment(p, pa, pb);
            if d > worst.0 {
                worst = (d, k);
            }
        }
        if worst.0 > tolerance {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
    ring.iter()
        .zip(keep)
        .filter_map(|(p, k)| k.then_some(*p))
        .collect()
}

/// The convex hull of `points`, counter-clockwise (Andrew's monotone chain).
pub fn convex_hull(points: &[P]) -> Vec<P> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<P> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &P>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(
                    sub(hull[hull.len() - 1], hull[hull.len() - 2]),
                    sub(p, hull[hull.len() - 2]),
                ) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// `ring` (counter-clockwise) with every edge moved outward by `d` and the vertices where the
/// moved edges meet (a mitred offset: it contains every point within `d` of the ring's region).
/// `None` when two neighbouring edges are parallel and point back on each other.
pub fn offset_outward(ring: &[P], d: f64) -> Option<Vec<P>> {
    let n = ring.len();
    let normal = |k: usize| {
        let e = sub(ring[(k + 1) % n], ring[k]);
        let len = e[0].hypot(e[1]);
        [e[1] / len, -e[0] / len] // right of a counter-clockwise edge: outward
    };
    (0..n)
        .map(|k| {
            let (prev, next) = ((k + n - 1) % n, k);
            let (n0, n1) = (normal(prev), normal(next));
            // The moved lines through ring[k] + d n0 and ring[k] + d n1 meet at ring[k] + d m,
            // with m the bisector scaled so that m·n0 = m·n1 = 1.
            let s = [n0[0] + n1[0], n0[1] + n1[1]];
            let c = 1.0 + dot(n0, n1);
            (c > 1e-9).then(|| {
                let p = ring[k];
                [p[0] + d * s[0] / c, p[1] + d * s[1] / c]
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_and_crossings_of_segments() {
        assert_eq!(point_segment([0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]), 1.0);
        assert_eq!(point_segment([3.0, 4.0], [0.0, 0.0], [0.0, 0.0]), 5.0);
        assert!(segments_meet(
            [0.0, 0.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [2.0, 0.0]
        ));
        assert!(!segments_meet(
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0]
        ));
        assert_eq!(
            segment_segment([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]),
            1.0
        );
    }

    #[test]
    fn the_outward_offset_of_a_square_is_the_larger_square() {
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(signed_area2(&sq) > 0.0);
        let big = offset_outward(&sq, 0.5).unwrap();
        let want = [[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]];
        for (p, q) in big.iter().zip(want) {
            assert!(
                (p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12,
                "{p:?}"
            );
        }
        assert!(is_simple(&big));
        assert!(!is_simple(&[
            [0.0, 0.0],
            [1.0, 1.0],
            [1.0, 0.0],
            [0.0, 1.0]
        ]));
    }

    #[test]
    fn simplification_keeps_corners_within_tolerance() {
        let mut ring = Vec::new();
        for k in 0..40 {
            ring.push([k as f64 / 10.0, 0.0]);
        }
        for k in 0..40 {
            ring.push([4.0, k as f64 / 10.0]);
        }
        for k in 0..40 {
            ring.push([4.0 - k as f64 / 10.0, 4.0]);
        }
        for k in 0..40 {
            ring.push([0.0, 4.0 - k as f64 / 10.0]);
        }
        let s = simplify_ring(&ring, 1e-6);
        assert_eq!(s.len(), 4, "{s:?}");
        let hull = convex_hull(&ring);
        assert_eq!(hull.len(), 4);
        assert!(signed_area2(&hull) > 0.0);
    }
}
