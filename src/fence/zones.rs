//! Zones from the plan: exclusion zones round the superlevel sets {f ≥ level} of the hazard
//! field (or one circle per hazard), and an inclusion polygon round the route, each within the
//! autopilot's vertex budget (docs/geofence.md).
//!
//! An exclusion zone must contain what it stands for, so its simplification only moves outward:
//! the traced ring is simplified (Ramer–Douglas–Peucker) to the budget, and every edge is then
//! moved out by the farthest the dropped vertices stood outside it, plus the margin and one grid
//! step (the tracing's error). The result is checked: simple, and every traced vertex inside at
//! least the margin from its edge; where the simplified ring fails (an offset that folds over a
//! narrow inlet) the ring's convex hull, whose offset cannot fold, is used instead. An inclusion
//! zone must lie within the buffer, so its simplification moves inward.

use super::geometry::{
    convex_hull, distance_to_boundary, inside, is_simple, offset_outward, point_segment2,
    signed_area2, simplify_ring, P,
};
use super::{FenceError, LatLonE7, Zone};
use crate::geo::MapFrame;
use crate::risk::level_set::{superlevel_rings, Grid};
use crate::risk::{Field, Shape};

/// Nodes along the longer side of the grid the superlevel sets are traced on.
const GRID_N: usize = 241;

/// A zone as made, with what it stands for (for messages).
#[derive(Debug, Clone, PartialEq)]
pub struct Labelled {
    /// The zone.
    pub zone: Zone,
    /// What it is round: "f ≥ 0.5 round radar A", "the route, 500 m".
    pub label: String,
}

/// The ring in metres as lat/lon vertices.
fn to_latlon(ring: &[P], frame: &MapFrame) -> Vec<LatLonE7> {
    ring.iter()
        .map(|p| {
            let (lat, lon) = frame.local.map_to_latlon(p[0], p[1]);
            LatLonE7::from_deg(lat, lon)
        })
        .collect()
}

/// The box, in metres, round `route_m` and the hazard centres, padded by a fifth of its span
/// and at least `pad_m`.
fn domain(field: &Field, frame: &MapFrame, route_m: &[P], pad_m: f64) -> [[f64; 2]; 2] {
    let mut pts: Vec<P> = route_m.to_vec();
    pts.extend(field.sources.iter().map(|s| frame.to_metres(s.center)));
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in &pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let pad = (0.2 * (hi[0] - lo[0]).max(hi[1] - lo[1])).max(pad_m);
    [[lo[0] - pad, hi[0] + pad], [lo[1] - pad, hi[1] + pad]]
}

/// The rings of {g ≥ level} on a grid over `bounds` (metres), outer rings only (a ring inside
/// an odd number of others bounds a hole, which a zone fills), counter-clockwise, in metres;
/// and the grid step.
fn outer_rings(
    g: &(dyn Fn(P) -> f64 + Sync),
    bounds: [[f64; 2]; 2],
    level: f64,
) -> Result<(Vec<Vec<P>>, f64), FenceError> {
    let span = (bounds[0][1] - bounds[0][0]).max(bounds[1][1] - bounds[1][0]);
    let h = span / (GRID_N - 1) as f64;
    let nx = ((bounds[0][1] - bounds[0][0]) / h).ceil() as usize + 1;
    let ny = ((bounds[1][1] - bounds[1][0]) / h).ceil() as usize + 1;
    // The rows are independent: sampled in parallel (the buffer's distance field is most of
    // the fence stage's time).
    use rayon::prelude::*;
    let v: Vec<f64> = (0..ny)
        .into_par_iter()
        .flat_map_iter(|j| {
            (0..nx).map(move |i| g([bounds[0][0] + i as f64 * h, bounds[1][0] + j as f64 * h]))
        })
        .collect();
    if let Some(k) = v.iter().position(|f| !f.is_finite()) {
        let p = [
            bounds[0][0] + (k % nx) as f64 * h,
            bounds[1][0] + (k / nx) as f64 * h,
        ];
        return Err(FenceError::new(
            "fence.level",
            format!(
                "f is {} at {:.1} m east, {:.1} m north: the field must be finite where the \
                 zones are traced",
                v[k], p[0], p[1]
            ),
        ));
    }
    let grid = Grid {
        nx,
        ny,
        x0: bounds[0][0],
        y0: bounds[1][0],
        dx: h,
        dy: h,
        v,
    };
    let rings = superlevel_rings(&grid, level);
    let mut outer = Vec::new();
    for (i, ring) in rings.iter().enumerate() {
        let around = rings
            .iter()
            .enumerate()
            .filter(|(j, other)| *j != i && inside(ring[0], other))
            .count();
        if around % 2 == 0 {
            let mut r = ring.clone();
            if signed_area2(&r) < 0.0 {
                r.reverse();
            }
            outer.push(r);
        }
    }
    Ok((outer, h))
}

/// The tolerance at which `ring` simplifies to at most `max_vertices` vertices, and the result.
fn simplify_to(ring: &[P], max_vertices: usize) -> Vec<P> {
    if ring.len() <= max_vertices {
        return ring.to_vec();
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while simplify_ring(ring, hi).len() > max_vertices {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if simplify_ring(ring, mid).len() > max_vertices {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    simplify_ring(ring, hi)
}

/// How far the vertices of `ring` stand outside the polygon `s` (0 if none does).
fn outside_by(ring: &[P], s: &[P]) -> f64 {
    ring.iter()
        .filter(|p| !inside(**p, s))
        .map(|p| distance_to_boundary(*p, s))
        .fold(0.0, f64::max)
}

/// A simple polygon of at most `max_vertices` vertices that contains every vertex of `ring`
/// (counter-clockwise) at least `clearance` inside its boundary.
fn hull_outward(ring: &[P], max_vertices: usize, clearance: f64) -> Option<Vec<P>> {
    let contains = |poly: &[P]| {
        is_simple(poly)
            && ring
                .iter()
                .all(|p| inside(*p, poly) && distance_to_boundary(*p, poly) >= clearance)
    };
    let outward = |base: Vec<P>| {
        let d = outside_by(ring, &base) + clearance;
        offset_outward(&base, d * (1.0 + 1e-9)).filter(|p| contains(p))
    };
    outward(simplify_to(ring, max_vertices))
        .or_else(|| outward(simplify_to(&convex_hull(ring), max_vertices)))
}

/// The exclusion polygons round {f ≥ `level`}: one per connected region that meets the box
/// round the route and the hazards, `margin_m` outside it, at most `max_vertices` vertices each.
pub fn superlevel_polygons(
    field: &Field,
    frame: &MapFrame,
    route_m: &[P],
    level: f64,
    margin_m: f64,
    max_vertices: usize,
) -> Result<Vec<Vec<P>>, FenceError> {
    let bounds = domain(field, frame, route_m, 4.0 * margin_m);
    let u = frame.unit_m;
    let f = |p: P| field.exact_value([p[0] / u, p[1] / u]);
    let (rings, h) = outer_rings(&f, bounds, level)?;
    rings
        .iter()
        .map(|ring| {
            hull_outward(ring, max_vertices, margin_m + h).ok_or_else(|| {
                FenceError::new(
                    "fence.max_vertices",
                    format!(
                        "no simple polygon of {max_vertices} vertices holds the region f ≥ \
                         {level} near {:.0} m east, {:.0} m north; allow more vertices",
                        ring[0][0], ring[0][1]
                    ),
                )
            })
        })
        .collect()
}

/// The radius (map units) at which the source alone reaches `level` along its widest axis;
/// `None` when its peak stays below `level`.
pub fn level_radius(s: &crate::risk::Source, level: f64) -> Option<f64> {
    let q = match s.shape {
        Shape::Rational => s.a / level - s.b,
        Shape::Gaussian => 2.0 * (s.a / level).ln(),
    };
    (q > 0.0).then(|| (q / s.c.min(s.d)).sqrt())
}

/// One exclusion circle per hazard that reaches `level`, at the radius where it alone reaches
/// it, plus `margin_m`; radii rounded up to the centimetre. `names` label them.
pub fn hazard_circles(
    field: &Field,
    frame: &MapFrame,
    names: &[String],
    level: f64,
    margin_m: f64,
) -> Vec<Labelled> {
    field
        .sources
        .iter()
        .zip(names)
        .filter_map(|(s, name)| {
            let r = level_radius(s, level)? * frame.unit_m + margin_m;
            let (lat, lon) = frame.to_latlon(s.center);
            Some(Labelled {
                zone: Zone::Circle {
                    inclusion: false,
                    center: LatLonE7::from_deg(lat, lon),
                    radius_m: ((r * 100.0).ceil() / 100.0) as f32,
                },
                label: format!("f ≥ {level} round {name}, alone"),
            })
        })
        .collect()
}

/// The exclusion polygons of [`superlevel_polygons`] as zones, each labelled with the hazards
/// whose centres it holds.
pub fn superlevel_zones(
    field: &Field,
    frame: &MapFrame,
    names: &[String],
    route_m: &[P],
    level: f64,
    margin_m: f64,
    max_vertices: usize,
) -> Result<Vec<Labelled>, FenceError> {
    let polys = superlevel_polygons(field, frame, route_m, level, margin_m, max_vertices)?;
    Ok(polys
        .into_iter()
        .map(|ring| {
            let held: Vec<&str> = field
                .sources
                .iter()
                .zip(names)
                .filter(|(s, _)| inside(frame.to_metres(s.center), &ring))
                .map(|(_, n)| n.as_str())
                .collect();
            // A risk map has no centre: it may be in any zone, so say so beside the hazards.
            let round = match (held.is_empty(), field.maps.is_empty()) {
                (true, true) => "no hazard's centre (where hazards add up)".to_string(),
                (true, false) => "the risk map".to_string(),
                (false, true) => held.join(", "),
                (false, false) => format!("{} and the risk map", held.join(", ")),
            };
            Labelled {
                zone: Zone::Polygon {
                    inclusion: false,
                    vertices: to_latlon(&ring, frame),
                },
                label: format!("f ≥ {level} round {round}"),
            }
        })
        .collect())
}

/// The inclusion polygon: the points within `width_m` of the route (metres), simplified inward
/// to at most `max_vertices` vertices so that it stays within that width.
pub fn route_buffer(
    frame: &MapFrame,
    route_m: &[P],
    width_m: f64,
    max_vertices: usize,
) -> Result<Labelled, FenceError> {
    let near = |p: P| {
        let d2 = route_m
            .windows(2)
            .map(|w| point_segment2(p, w[0], w[1]))
            .fold(f64::INFINITY, f64::min);
        width_m - d2.sqrt()
    };
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in route_m {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let pad = 1.5 * width_m;
    let bounds = [[lo[0] - pad, hi[0] + pad], [lo[1] - pad, hi[1] + pad]];
    let (rings, _) = outer_rings(&near, bounds, 0.0)?;
    let ring = rings
        .into_iter()
        .max_by(|a, b| signed_area2(a).total_cmp(&signed_area2(b)))
        .ok_or_else(|| FenceError::new("fence.inclusion_buffer_m", "the buffer is empty"))?;
    let base = simplify_to(&ring, max_vertices);
    // Inward by as far as the dropped vertices stood inside the simplified ring.
    let d = ring
        .iter()
        .filter(|p| inside(**p, &base))
        .map(|p| distance_to_boundary(*p, &base))
        .fold(0.0, f64::max);
    let poly = offset_outward(&base, -d * (1.0 + 1e-9))
        .filter(|p| is_simple(p))
        .ok_or_else(|| {
            FenceError::new(
                "fence.max_vertices",
                format!(
                    "no simple polygon of {max_vertices} vertices fits the {width_m} m buffer \
                     round the route; allow more vertices or widen the buffer"
                ),
            )
        })?;
    Ok(Labelled {
        zone: Zone::Polygon {
            inclusion: true,
            vertices: to_latlon(&poly, frame),
        },
        label: format!("within {width_m} m of the route"),
    })
}
