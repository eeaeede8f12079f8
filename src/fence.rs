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
//! the route.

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
