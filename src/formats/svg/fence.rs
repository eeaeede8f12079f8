//! The geofence on the map: exclusion zones hatched and filled translucent vermillion inside a
//! solid outline (the hatching tells them from the contour bands' reds), inclusion zones as a dashed green outline, both on a white casing so that they read
//! on the darkest band; circles drawn as polygons of [`CIRCLE_SIDES`] vertices (exact in the
//! map's plane); the return point a vermillion diamond, each rally point an orange square.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::chart::{drawn, fill, pixel, stroke, Chart, GREEN, VERMILLION};
use super::place::{Placer, Rect};
use super::{finite, finite_points, SvgError};
use crate::fence::{Geofence, RallyPoint, Zone};
use crate::geo::MapFrame;

/// The fence and rally points the map shows, in map units.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapFence {
    /// The zones, drawn in order.
    pub zones: Vec<MapZone>,
    /// Where ArduPlane flies on a breach, map units.
    pub return_point: Option<[f64; 2]>,
    /// The rally points, map units.
    pub rally: Vec<[f64; 2]>,
}

/// One geofence zone in map units.
#[derive(Debug, Clone, PartialEq)]
pub enum MapZone {
    /// A polygon (at least 3 vertices, not closed).
    Polygon {
        /// Inclusion (stay inside) or exclusion (stay out).
        inclusion: bool,
        /// The vertices, map units.
        vertices: Vec<[f64; 2]>,
    },
    /// A circle.
    Circle {
        /// Inclusion (stay inside) or exclusion (stay out).
        inclusion: bool,
        /// The centre, map units.
        center: [f64; 2],
        /// The radius, map units.
        radius: f64,
    },
}

impl MapZone {
    /// Whether the vehicle must stay inside.
    pub fn inclusion(&self) -> bool {
        match self {
            MapZone::Polygon { inclusion, .. } | MapZone::Circle { inclusion, .. } => *inclusion,
        }
    }

    /// The outline as map points, not closed.
    fn ring(&self) -> Vec<[f64; 2]> {
        match self {
            MapZone::Polygon { vertices, .. } => vertices.clone(),
            MapZone::Circle { center, radius, .. } => (0..CIRCLE_SIDES)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / CIRCLE_SIDES as f64;
                    [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
                })
                .collect(),
        }
    }
}

impl MapFence {
    /// The mission's `fence` and `rally` points in the map of `frame`.
    pub fn new(fence: &Geofence, rally: &[RallyPoint], frame: &MapFrame) -> MapFence {
        let map = |p: crate::fence::LatLonE7| frame.from_latlon(p.lat_deg(), p.lon_deg());
        MapFence {
            zones: fence
                .zones
                .iter()
                .map(|z| match z {
                    Zone::Polygon {
                        inclusion,
                        vertices,
                    } => MapZone::Polygon {
                        inclusion: *inclusion,
                        vertices: vertices.iter().map(|v| map(*v)).collect(),
                    },
                    Zone::Circle {
                        inclusion,
                        center,
                        radius_m,
                    } => MapZone::Circle {
                        inclusion: *inclusion,
                        center: map(*center),
                        radius: f64::from(*radius_m) / frame.unit_m,
                    },
                })
                .collect(),
            return_point: fence.return_point.map(map),
            rally: rally.iter().map(|r| map(r.position)).collect(),
        }
    }

    /// Whether there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty() && self.return_point.is_none() && self.rally.is_empty()
    }

    /// Every point the map's box must hold: the outlines, the return and rally points.
    pub(super) fn extent(&self) -> Vec<[f64; 2]> {
        let mut all: Vec<[f64; 2]> = self.zones.iter().flat_map(MapZone::ring).collect();
        all.extend(self.return_point);
        all.extend(&self.rally);
        all
    }
}

/// Vertices of the polygon drawn for a circle.
pub(super) const CIRCLE_SIDES: usize = 72;

/// Marker half-size of the return point and the rally points, pixels.
pub(super) const FENCE_MARK_R: i32 = 6;

/// The exclusion zones' fill and outline, the inclusion zones' dashed outline.
pub(super) fn exclusion_fill() -> ShapeStyle {
    fill(VERMILLION, 0.15)
}
pub(super) fn exclusion_hatch() -> ShapeStyle {
    stroke(VERMILLION, 0.8, 1)
}
pub(super) fn exclusion_line() -> ShapeStyle {
    stroke(VERMILLION, 1.0, 2)
}
pub(super) fn inclusion_line() -> ShapeStyle {
    stroke(GREEN, 1.0, 2)
}

/// Fails for a non-finite coordinate, a polygon of fewer than 3 vertices or a radius that is
/// not positive.
pub(super) fn check(fence: &MapFence) -> Result<(), SvgError> {
    for (k, z) in fence.zones.iter().enumerate() {
        let what = format!("map.fence.zones[{k}]");
        match z {
            MapZone::Polygon { vertices, .. } => {
                if vertices.len() < 3 {
                    return Err(SvgError::new(
                        what,
                        format!(
                            "has {} vertices: a polygon needs at least 3",
                            vertices.len()
                        ),
                    ));
                }
                finite_points(&what, vertices)?;
            }
            MapZone::Circle { center, radius, .. } => {
                finite_points(&format!("{what}.center"), &[*center])?;
                finite(&format!("{what}.radius"), *radius)?;
                if *radius <= 0.0 {
                    return Err(SvgError::new(
                        format!("{what}.radius"),
                        format!("is {radius}: a circle needs a positive radius"),
                    ));
                }
            }
        }
    }
    finite_points(
        "map.fence.return_point",
        &Vec::from_iter(fence.return_point),
    )?;
    finite_points("map.fence.rally", &fence.rally)
}

/// Pixels between the hatching lines of an exclusion zone.
const HATCH_PX: f64 = 7.0;

/// The hatching of the polygon `ring` (metres, not closed): segments of the lines x − y = c,
/// `step` metres apart, inside the polygon (even-odd rule).
fn hatch(ring: &[(f64, f64)], step: f64) -> Vec<[(f64, f64); 2]> {
    let across = |p: (f64, f64)| (p.0 - p.1) / std::f64::consts::SQRT_2;
    let along = |p: (f64, f64)| (p.0 + p.1) / std::f64::consts::SQRT_2;
    let lo = ring
        .iter()
        .map(|&p| across(p))
        .fold(f64::INFINITY, f64::min);
    let hi = ring
        .iter()
        .map(|&p| across(p))
        .fold(f64::NEG_INFINITY, f64::max);
    let mut out = Vec::new();
    let mut c = (lo / step).ceil() * step;
    while c <= hi {
        let mut hits: Vec<(f64, f64)> = (0..ring.len())
            .filter_map(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
                let (ta, tb) = (across(a) - c, across(b) - c);
                // Half-open, so that a vertex on the line counts once.
                ((ta <= 0.0) != (tb <= 0.0)).then(|| {
                    let t = ta / (ta - tb);
                    (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))
                })
            })
            .collect();
        hits.sort_by(|p, q| along(*p).total_cmp(&along(*q)));
        out.extend(hits.chunks_exact(2).map(|h| [h[0], h[1]]));
        c += step;
    }
    out
}

/// The zones (under the paths), in metres on `chart`; `u` metres per map unit, `m_per_px`
/// metres per pixel.
pub(super) fn draw_zones(
    chart: &mut Chart,
    fence: &MapFence,
    u: f64,
    m_per_px: f64,
) -> Result<(), SvgError> {
    let casing = stroke(WHITE, 0.85, 4);
    for z in &fence.zones {
        let pts: Vec<(f64, f64)> = z.ring().iter().map(|p| (p[0] * u, p[1] * u)).collect();
        let mut closed = pts.clone();
        closed.push(pts[0]);
        if z.inclusion() {
            drawn(chart.draw_series([
                PathElement::new(closed.clone(), casing).into_dyn(),
                DashedPathElement::new(closed, 9, 5, inclusion_line()).into_dyn(),
            ]))?;
        } else {
            let hatching = hatch(&pts, HATCH_PX * m_per_px);
            drawn(chart.draw_series(std::iter::once(Polygon::new(pts, exclusion_fill()))))?;
            drawn(
                chart.draw_series(
                    hatching
                        .into_iter()
                        .map(|h| PathElement::new(h.to_vec(), exclusion_hatch())),
                ),
            )?;
            drawn(chart.draw_series([
                PathElement::new(closed.clone(), casing).into_dyn(),
                PathElement::new(closed, exclusion_line()).into_dyn(),
            ]))?;
        }
    }
    Ok(())
}

/// The return point and the rally points (over the paths), blocking their spots for labels.
pub(super) fn draw_points(
    chart: &mut Chart,
    fence: &MapFence,
    u: f64,
    placer: &mut Placer,
) -> Result<(), SvgError> {
    let m = |p: [f64; 2]| (p[0] * u, p[1] * u);
    for &p in fence.rally.iter().chain(&fence.return_point) {
        placer.block(Rect::square(pixel(chart, m(p)), f64::from(FENCE_MARK_R)));
    }
    drawn(chart.draw_series(fence.rally.iter().map(|&p| marker::rally(m(p)))))?;
    drawn(
        chart.draw_series(
            fence
                .return_point
                .iter()
                .map(|&p| marker::fence_return(m(p))),
        ),
    )?;
    Ok(())
}

/// The return point's and rally points' markers, centred on the point (data coordinates on the
/// map, pixels in the legend).
pub(super) mod marker {
    use super::super::chart::{fill, stroke, BackendCoord, INK, ORANGE, VERMILLION};
    use super::FENCE_MARK_R;
    use plotters::element::ComposedElement;
    use plotters::prelude::*;

    type Shape<C, DB> = ComposedElement<C, DB, Polygon<BackendCoord>, PathElement<BackendCoord>>;

    fn outlined<C, DB: DrawingBackend>(
        at: C,
        points: Vec<BackendCoord>,
        colour: RGBColor,
    ) -> Shape<C, DB> {
        let mut ring = points.clone();
        ring.push(points[0]);
        EmptyElement::at(at)
            + Polygon::new(points, fill(colour, 1.0))
            + PathElement::new(ring, stroke(INK, 1.0, 1))
    }

    /// An orange square ringed in ink.
    pub fn rally<C, DB: DrawingBackend>(at: C) -> Shape<C, DB> {
        let r = FENCE_MARK_R - 1;
        outlined(at, vec![(-r, -r), (r, -r), (r, r), (-r, r)], ORANGE)
    }

    /// A vermillion diamond ringed in ink.
    pub fn fence_return<C, DB: DrawingBackend>(at: C) -> Shape<C, DB> {
        let r = FENCE_MARK_R + 1;
        outlined(at, vec![(0, -r), (r, 0), (0, r), (-r, 0)], VERMILLION)
    }
}
