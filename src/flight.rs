//! What a vehicle flew: its track and what happened on the way, as the link recorded it.
//!
//! Pure data, filled by [`crate::link`]'s flight watch and read by [`crate::fidelity`] and the
//! output files. Times are the vehicle's own clock (GLOBAL_POSITION_INT's `time_boot_ms`), not
//! the ground station's: a simulator running faster than real time still reports flight time.

use serde::Serialize;

use crate::mission::Vehicle;

/// One position report (GLOBAL_POSITION_INT).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackPoint {
    /// The vehicle's time since boot, seconds.
    pub t_s: f64,
    /// Latitude, degrees.
    pub lat_deg: f64,
    /// Longitude, degrees.
    pub lon_deg: f64,
    /// Altitude above mean sea level, metres.
    pub alt_amsl_m: f64,
    /// Altitude above home, metres.
    pub rel_alt_m: f64,
    /// The mission item the vehicle was flying to (MISSION_CURRENT), once heard.
    pub seq: Option<u16>,
    /// Whether the vehicle was armed.
    pub armed: bool,
}

/// Something that happened during the flight.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum EventKind {
    /// The vehicle armed (HEARTBEAT's MAV_MODE_FLAG_SAFETY_ARMED set).
    Armed,
    /// The vehicle disarmed.
    Disarmed,
    /// The flight mode changed (HEARTBEAT's `custom_mode`), by anyone.
    Mode {
        /// ArduPilot's mode number.
        number: u32,
        /// Its name ([`mode_name`]).
        name: String,
    },
    /// MISSION_CURRENT: the vehicle flies to this item now.
    Current {
        /// The item.
        seq: u16,
    },
    /// MISSION_ITEM_REACHED.
    Reached {
        /// The item.
        seq: u16,
    },
    /// A STATUSTEXT from the vehicle.
    Text {
        /// MAV_SEVERITY (0 emergency … 7 debug).
        severity: u8,
        /// The text.
        text: String,
    },
}

/// One event, at the vehicle's time of the latest position report before it (`None` before
/// the first).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Event {
    /// The vehicle's time since boot, seconds.
    pub t_s: Option<f64>,
    /// What happened.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// Why the recording ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Ending {
    /// The vehicle landed and disarmed after flying.
    Landed,
    /// The vehicle reached the item the recording was asked to stop at.
    ReachedItem {
        /// The item.
        seq: u16,
    },
    /// The operator interrupted the recording (Ctrl-C).
    Interrupted,
    /// Nothing was heard from the vehicle for this long.
    LinkLost {
        /// Seconds of silence (the ground station's clock).
        silent_s: f64,
    },
    /// The vehicle's clock went back: it restarted (a reboot, a brown-out), and what it
    /// reports from then on belongs to no flight of this mission.
    Restarted {
        /// The vehicle time of the last report before, seconds.
        last_s: f64,
        /// The vehicle time of the first report after, seconds.
        now_s: f64,
    },
}

/// A recorded flight.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Flight {
    /// What flew it, as its HEARTBEAT said.
    pub vehicle: Option<Vehicle>,
    /// The position reports, in the order received, without duplicates.
    pub track: Vec<TrackPoint>,
    /// What happened, in order.
    pub events: Vec<Event>,
    /// Why the recording ended.
    pub ending: Ending,
}

impl Flight {
    /// The vehicle time at which item `seq` was first reported reached.
    pub fn reached_at(&self, seq: u16) -> Option<f64> {
        self.events.iter().find_map(|e| match e.kind {
            EventKind::Reached { seq: s } if s == seq => e.t_s,
            _ => None,
        })
    }

    /// Mode changes in order, as (vehicle time, name).
    pub fn modes(&self) -> impl Iterator<Item = (Option<f64>, &str)> {
        self.events.iter().filter_map(|e| match &e.kind {
            EventKind::Mode { name, .. } => Some((e.t_s, name.as_str())),
            _ => None,
        })
    }
}

/// ArduPilot's flight-mode numbers (HEARTBEAT `custom_mode`) that mavplan commands or expects.
pub mod mode {
    /// ArduCopter `Mode::Number` (ArduCopter/mode.h).
    pub mod copter {
        /// STABILIZE: the mode ArduCopter boots in.
        pub const STABILIZE: u32 = 0;
        /// AUTO: flies the mission.
        pub const AUTO: u32 = 3;
        /// GUIDED: the mode a ground station arms in.
        pub const GUIDED: u32 = 4;
        /// LOITER: holds position.
        pub const LOITER: u32 = 5;
        /// RTL: returns home and lands.
        pub const RTL: u32 = 6;
        /// LAND: lands here.
        pub const LAND: u32 = 9;
    }
    /// ArduPlane `Mode::Number` (ArduPlane/mode.h).
    pub mod plane {
        /// MANUAL: the mode ArduPlane boots in.
        pub const MANUAL: u32 = 0;
        /// AUTO: flies the mission.
        pub const AUTO: u32 = 10;
        /// RTL: returns home and loiters there.
        pub const RTL: u32 = 11;
        /// LOITER: circles here.
        pub const LOITER: u32 = 12;
        /// TAKEOFF: climbs out on the current heading.
        pub const TAKEOFF: u32 = 13;
        /// GUIDED: flies to a commanded point.
        pub const GUIDED: u32 = 15;
    }
}

/// The name ArduPilot gives mode `number` on `vehicle` (ArduCopter/mode.h and ArduPlane/mode.h
/// `Mode::Number`), or `MODE(n)` for one mavplan does not name.
pub fn mode_name(vehicle: Vehicle, number: u32) -> String {
    let copter = [
        (0, "STABILIZE"),
        (1, "ACRO"),
        (2, "ALT_HOLD"),
        (3, "AUTO"),
        (4, "GUIDED"),
        (5, "LOITER"),
        (6, "RTL"),
        (7, "CIRCLE"),
        (9, "LAND"),
        (11, "DRIFT"),
        (13, "SPORT"),
        (14, "FLIP"),
        (15, "AUTOTUNE"),
        (16, "POSHOLD"),
        (17, "BRAKE"),
        (18, "THROW"),
        (19, "AVOID_ADSB"),
        (20, "GUIDED_NOGPS"),
        (21, "SMART_RTL"),
        (22, "FLOWHOLD"),
        (23, "FOLLOW"),
        (24, "ZIGZAG"),
        (25, "SYSTEMID"),
        (26, "AUTOROTATE"),
        (27, "AUTO_RTL"),
    ];
    let plane = [
        (0, "MANUAL"),
        (1, "CIRCLE"),
        (2, "STABILIZE"),
        (3, "TRAINING"),
        (4, "ACRO"),
        (5, "FBWA"),
        (6, "FBWB"),
        (7, "CRUISE"),
        (8, "AUTOTUNE"),
        (10, "AUTO"),
        (11, "RTL"),
        (12, "LOITER"),
        (13, "TAKEOFF"),
        (14, "AVOID_ADSB"),
        (15, "GUIDED"),
        (17, "QSTABILIZE"),
        (18, "QHOVER"),
        (19, "QLOITER"),
        (20, "QLAND"),
        (21, "QRTL"),
        (22, "QAUTOTUNE"),
        (23, "QACRO"),
        (24, "THERMAL"),
        (25, "LOITER_ALT_QLAND"),
    ];
    let table: &[(u32, &str)] = match vehicle {
        Vehicle::Copter => &copter,
        Vehicle::Plane => &plane,
    };
    table
        .iter()
        .find(|(n, _)| *n == number)
        .map_or_else(|| format!("MODE({number})"), |(_, name)| name.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_names_follow_ardupilot_numbers() {
        assert_eq!(mode_name(Vehicle::Copter, mode::copter::AUTO), "AUTO");
        assert_eq!(mode_name(Vehicle::Copter, mode::copter::GUIDED), "GUIDED");
        assert_eq!(mode_name(Vehicle::Copter, mode::copter::RTL), "RTL");
        assert_eq!(mode_name(Vehicle::Plane, mode::plane::AUTO), "AUTO");
        assert_eq!(mode_name(Vehicle::Plane, mode::plane::RTL), "RTL");
        assert_eq!(mode_name(Vehicle::Plane, 3), "TRAINING");
        assert_eq!(mode_name(Vehicle::Copter, 8), "MODE(8)");
    }

    #[test]
    fn reached_at_takes_the_first_report() {
        let ev = |t, seq| Event {
            t_s: Some(t),
            kind: EventKind::Reached { seq },
        };
        let f = Flight {
            vehicle: Some(Vehicle::Copter),
            track: Vec::new(),
            events: vec![ev(1.0, 2), ev(2.0, 3), ev(2.5, 3)],
            ending: Ending::Landed,
        };
        assert_eq!(f.reached_at(3), Some(2.0));
        assert_eq!(f.reached_at(4), None);
    }
}
