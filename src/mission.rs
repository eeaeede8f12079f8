//! MAVLink mission items: the list an autopilot flies, in ArduPilot's conventions.
//!
//! Item 0 is always home (ArduPilot overwrites it, but it must be sent). Positions are kept
//! as `i32` degrees × 10⁷, the precision of `MISSION_ITEM_INT`, so that every file format and
//! the link carry exactly the same numbers.

/// MAV_CMD numbers used by mavplan (MAVLink common.xml).
pub mod cmd {
    /// MAV_CMD_NAV_WAYPOINT: fly to a position.
    pub const NAV_WAYPOINT: u16 = 16;
    /// MAV_CMD_NAV_RETURN_TO_LAUNCH: fly home (no position).
    pub const NAV_RETURN_TO_LAUNCH: u16 = 20;
    /// MAV_CMD_NAV_LAND: land at a position (0, 0: here).
    pub const NAV_LAND: u16 = 21;
    /// MAV_CMD_NAV_TAKEOFF: climb to an altitude.
    pub const NAV_TAKEOFF: u16 = 22;
    /// MAV_CMD_DO_CHANGE_SPEED: p1 speed type (1 ground), p2 speed m/s.
    pub const DO_CHANGE_SPEED: u16 = 178;
}

/// MAV_FRAME numbers used by mavplan.
pub mod frame {
    /// MAV_FRAME_GLOBAL: altitude above mean sea level.
    pub const GLOBAL: u8 = 0;
    /// MAV_FRAME_MISSION: for commands without a position.
    pub const MISSION: u8 = 2;
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude above home.
    pub const GLOBAL_RELATIVE_ALT: u8 = 3;
    /// MAV_FRAME_GLOBAL_INT (synonym of GLOBAL).
    pub const GLOBAL_INT: u8 = 5;
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT_INT (synonym of GLOBAL_RELATIVE_ALT).
    pub const GLOBAL_RELATIVE_ALT_INT: u8 = 6;
    /// MAV_FRAME_GLOBAL_TERRAIN_ALT: altitude above the terrain.
    pub const GLOBAL_TERRAIN_ALT: u8 = 10;
    /// MAV_FRAME_GLOBAL_TERRAIN_ALT_INT (synonym of GLOBAL_TERRAIN_ALT).
    pub const GLOBAL_TERRAIN_ALT_INT: u8 = 11;

    /// The plain frame a vehicle reads a frame back as (6→3, 11→10, 5→0).
    pub fn canonical(f: u8) -> u8 {
        match f {
            GLOBAL_INT => GLOBAL,
            GLOBAL_RELATIVE_ALT_INT => GLOBAL_RELATIVE_ALT,
            GLOBAL_TERRAIN_ALT_INT => GLOBAL_TERRAIN_ALT,
            other => other,
        }
    }
}

/// The kind of vehicle a mission is for; decides .plan's `vehicleType` and the finish.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Vehicle {
    /// Multirotor (MAV_TYPE_QUADROTOR = 2).
    #[default]
    Copter,
    /// Fixed wing (MAV_TYPE_FIXED_WING = 1).
    Plane,
}

impl Vehicle {
    /// The MAV_TYPE number QGroundControl writes as `vehicleType`.
    pub fn mav_type(self) -> u8 {
        match self {
            Vehicle::Copter => 2,
            Vehicle::Plane => 1,
        }
    }
}

/// One mission item, as MISSION_ITEM_INT carries it (the sequence number is its index).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionItem {
    /// MAV_CMD number.
    pub command: u16,
    /// MAV_FRAME number.
    pub frame: u8,
    /// Whether this is the current item (only home, in files).
    pub current: bool,
    /// Whether the vehicle goes on to the next item by itself.
    pub autocontinue: bool,
    /// Command parameters 1–4 (NaN where the command leaves one unused).
    pub params: [f32; 4],
    /// Latitude, degrees × 10⁷.
    pub lat_e7: i32,
    /// Longitude, degrees × 10⁷.
    pub lon_e7: i32,
    /// Altitude in metres, in the item's frame.
    pub alt_m: f32,
}

impl MissionItem {
    /// Latitude in degrees.
    pub fn lat_deg(&self) -> f64 {
        self.lat_e7 as f64 * 1e-7
    }
    /// Longitude in degrees.
    pub fn lon_deg(&self) -> f64 {
        self.lon_e7 as f64 * 1e-7
    }
}

/// Degrees to degrees × 10⁷, rounded to the nearest (the wire's precision, about 1.1 cm).
pub fn deg_to_e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

/// A whole mission: `items[0]` is home.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// What flies it.
    pub vehicle: Vehicle,
    /// Home first, then the items the vehicle flies.
    pub items: Vec<MissionItem>,
}
