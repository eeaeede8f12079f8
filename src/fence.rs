//! Geofence zones and rally points: what the autopilot is told of the hazards, so that it keeps
//! out of them when the vehicle leaves the plan (blown off course, an operator taking over).
//!
//! A [`Geofence`] is what ArduPilot and PX4 store: exclusion and inclusion polygons and circles
//! (and a return point, which ArduPlane flies to on a breach). Positions are degrees × 10⁷, the
//! precision of `MISSION_ITEM_INT`, like every mission item, so that the `.plan` file, the link
//! and the vehicle's read-back carry exactly the same numbers. [`RallyPoint`]s are where the
//! vehicle returns instead of home.
//!
//! The zones are made from the plan's risk field (docs/geofence.md): [`zones`] traces the
//! superlevel sets of f (or one circle per hazard) and simplifies them outward to a vertex
//! budget; [`check`] proves that every leg of the mission, widened by the tolerance, stays out
//! of every exclusion zone and inside every inclusion zone; [`rally`] picks low-risk points near
//! the route and checks every rally point against the terrain and the fence.

pub mod check;
pub mod geometry;
pub mod rally;
pub mod zones;

use crate::geo::MapFrame;
use crate::risk::Field;

/// A position as the wire carries it: latitude and longitude in degrees × 10⁷.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LatLonE7 {
    /// Latitude, degrees × 10⁷.
    pub lat_e7: i32,
    /// Longitude, degrees × 10⁷.
    pub lon_e7: i32,
}

impl LatLonE7 {
    /// The point at `lat_deg`, `lon_deg`, rounded to the wire's precision (about 1.1 cm).
    pub fn from_deg(lat_deg: f64, lon_deg: f64) -> LatLonE7 {
        LatLonE7 {
            lat_e7: (lat_deg * 1e7).round() as i32,
            lon_e7: (lon_deg * 1e7).round() as i32,
        }
    }
    /// Latitude in degrees.
    pub fn lat_deg(self) -> f64 {
        f64::from(self.lat_e7) * 1e-7
    }
    /// Longitude in degrees.
    pub fn lon_deg(self) -> f64 {
        f64::from(self.lon_e7) * 1e-7
    }
}

/// One geofence zone as an autopilot stores it.
#[derive(Debug, Clone, PartialEq)]
pub enum Zone {
    /// A simple polygon; its vertices in order, not closed (the last joins the first).
    Polygon {
        /// Inclusion (the vehicle must stay inside) or exclusion (it must stay out).
        inclusion: bool,
        /// At least 3 vertices.
        vertices: Vec<LatLonE7>,
    },
    /// A circle.
    Circle {
        /// Inclusion (the vehicle must stay inside) or exclusion (it must stay out).
        inclusion: bool,
        /// The centre.
        center: LatLonE7,
        /// The radius in metres (`MISSION_ITEM_INT.param1`, a float on the wire).
        radius_m: f32,
    },
}

impl Zone {
    /// Whether the vehicle must stay inside this zone (else: out of it).
    pub fn inclusion(&self) -> bool {
        match self {
            Zone::Polygon { inclusion, .. } | Zone::Circle { inclusion, .. } => *inclusion,
        }
    }

    /// "inclusion polygon" and the like, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Zone::Polygon {
                inclusion: true, ..
            } => "inclusion polygon",
            Zone::Polygon {
                inclusion: false, ..
            } => "exclusion polygon",
            Zone::Circle {
                inclusion: true, ..
            } => "inclusion circle",
            Zone::Circle {
                inclusion: false, ..
            } => "exclusion circle",
        }
    }
}

/// The fence of a mission: its zones, in order, and an optional return point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Geofence {
    /// The zones, in the order they are uploaded.
    pub zones: Vec<Zone>,
    /// Where ArduPlane flies on a breach (NAV_FENCE_RETURN_POINT); ArduCopter ignores it.
    pub return_point: Option<LatLonE7>,
}

impl Geofence {
    /// A fence with neither zones nor a return point (nothing to upload).
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty() && self.return_point.is_none()
    }
}

/// A rally point: where the vehicle returns instead of home (NAV_RALLY_POINT).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RallyPoint {
    /// Where it is.
    pub position: LatLonE7,
    /// Its altitude above home in metres (ArduPilot stores whole metres).
    pub alt_m: f32,
}

/// A fence refused, or one that cannot be made: the mission-file key it concerns and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct FenceError {
    /// The mission-file key ("fence.level", "rally[2]"), or "fence" for the whole.
    pub key: String,
    /// What is wrong and what to do.
    pub message: String,
}

impl FenceError {
    /// An error about `key`.
    pub fn new(key: &str, message: impl Into<String>) -> FenceError {
        FenceError {
            key: key.to_string(),
            message: message.into(),
        }
    }
}

/// How the exclusion zones round the hazards are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ZoneShape {
    /// The superlevel set {f ≥ level} as polygons (every hazard and risk map together).
    #[default]
    Polygons,
    /// One circle per hazard, at the radius where that hazard alone reaches the level.
    Circles,
}

/// `[fence]`: which zones to make, and the user's own (docs/mission-file.md).
#[derive(Debug, Clone, PartialEq)]
pub struct FenceOptions {
    /// Exclusion zones where f ≥ this level; `None`: none from the field.
    pub level: Option<f64>,
    /// Polygons of the superlevel set, or one circle per hazard.
    pub shape: ZoneShape,
    /// How far outside the level the zones' edges stand, metres.
    pub margin_m: f64,
    /// The most vertices of one polygon.
    pub max_vertices: usize,
    /// An inclusion polygon this far round the route (home, the legs, home again); `None`:
    /// none.
    pub inclusion_buffer_m: Option<f64>,
    /// The user's own zones, uploaded after the planned ones.
    pub zones: Vec<Zone>,
    /// Where ArduPlane flies on a breach.
    pub return_point: Option<LatLonE7>,
}

/// A fence as made, with a label for each zone (what it stands for).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fenced {
    /// The fence.
    pub fence: Geofence,
    /// One label per zone, in the fence's order.
    pub labels: Vec<String>,
}

/// The exclusion zones of `opts` (from `field`, in a box round `route_m` and the hazards,
/// metres east and north of the frame's origin), then the user's zones; no inclusion buffer
/// ([`buffer`] makes it, once the route's end is known).
pub fn build(
    opts: &FenceOptions,
    field: &Field,
    frame: &MapFrame,
    hazard_names: &[String],
    route_m: &[[f64; 2]],
) -> Result<Fenced, FenceError> {
    let mut made: Vec<zones::Labelled> = Vec::new();
    if let Some(level) = opts.level {
        match opts.shape {
            ZoneShape::Polygons => made.extend(zones::superlevel_zones(
                field,
                frame,
                hazard_names,
                route_m,
                level,
                opts.margin_m,
                opts.max_vertices,
            )?),
            ZoneShape::Circles => {
                if !field.maps.is_empty() {
                    return Err(FenceError::new(
                        "fence.zones",
                        "\"circles\" draws one circle per hazard, and a risk map is no \
                         hazard; use zones = \"polygons\"",
                    ));
                }
                made.extend(zones::hazard_circles(
                    field,
                    frame,
                    hazard_names,
                    level,
                    opts.margin_m,
                ))
            }
        }
    }
    made.extend(opts.zones.iter().enumerate().map(|(i, z)| zones::Labelled {
        zone: z.clone(),
        label: match z {
            Zone::Polygon { .. } => format!("fence.polygon[{i}]"),
            Zone::Circle { .. } => format!("fence.circle[{}]", i - opts.polygons()),
        },
    }));
    Ok(Fenced {
        labels: made.iter().map(|z| z.label.clone()).collect(),
        fence: Geofence {
            zones: made.into_iter().map(|z| z.zone).collect(),
            return_point: opts.return_point,
        },
    })
}

/// `fenced` with the inclusion polygon of `opts.inclusion_buffer_m` round `route_m` put first
/// (unchanged when the file asks for none).
pub fn buffer(
    mut fenced: Fenced,
    opts: &FenceOptions,
    frame: &MapFrame,
    route_m: &[[f64; 2]],
) -> Result<Fenced, FenceError> {
    if let Some(width) = opts.inclusion_buffer_m {
        let z = zones::route_buffer(frame, route_m, width, opts.max_vertices)?;
        fenced.fence.zones.insert(0, z.zone);
        fenced.labels.insert(0, z.label);
    }
    Ok(fenced)
}

impl FenceOptions {
    /// How many of the user's zones are polygons (they come before the circles).
    fn polygons(&self) -> usize {
        self.zones
            .iter()
            .filter(|z| matches!(z, Zone::Polygon { .. }))
            .count()
    }
}

/// The bytes the fence takes in ArduPilot's fence storage
/// (`AC_PolyFence_loader::fence_storage_space_required`): a 4-byte header, then per polygon a
/// type byte, a count byte and 8 bytes a vertex, per circle a type byte and 12 bytes, and the
/// return point a type byte and 8 bytes.
pub fn storage_bytes(fence: &Geofence) -> usize {
    let zones: usize = fence
        .zones
        .iter()
        .map(|z| match z {
            Zone::Polygon { vertices, .. } => 2 + 8 * vertices.len(),
            Zone::Circle { .. } => 13,
        })
        .sum();
    4 + zones + if fence.return_point.is_some() { 9 } else { 0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn storage_is_counted_as_ardupilots_loader_counts_it() {
        let p = LatLonE7 {
            lat_e7: 1,
            lon_e7: 2,
        };
        let polygon = |n| Zone::Polygon {
            inclusion: false,
            vertices: vec![p; n],
        };
        // One polygon of 70 vertices: 4 + 2 + 560 = 566 bytes, beyond a copter's 560.
        let one = Geofence {
            zones: vec![polygon(70)],
            return_point: None,
        };
        assert_eq!(storage_bytes(&one), 566);
        let mixed = Geofence {
            zones: vec![
                polygon(3),
                Zone::Circle {
                    inclusion: true,
                    center: p,
                    radius_m: 5.0,
                },
            ],
            return_point: Some(p),
        };
        assert_eq!(storage_bytes(&mixed), 4 + 26 + 13 + 9);
        assert_eq!(storage_bytes(&Geofence::default()), 4);
    }
}
