//! Comparing the mission sent with the one read back, the way a vehicle stores a mission
//! (docs/mavlink.md describes how ArduPilot was seen to store one).
//!
//! - Item 0 is skipped: the vehicle replaces it by its home.
//! - Commands must match exactly.
//! - Frames match modulo the `_INT` synonyms ([`frame::canonical`]: 6≡3, 11≡10, 5≡0).
//! - Latitude and longitude match to 1e-7° (one unit of degrees × 10⁷), altitude to 1 cm
//!   (ArduPilot stores centimetres).
//! - Commands without a position ([`has_position`]: RTL, DO_CHANGE_SPEED, …) have their frame,
//!   position and altitude skipped: ArduPilot reads RTL back in frame 0 with zeros.
//! - Parameters match to f32 precision (a relative 1e-6). An unused parameter sent as NaN may be
//!   stored as 0 by the vehicle (ArduPilot has no NaN in its packed storage), so **NaN on one side
//!   equals NaN or 0 on the other**; any other value against NaN differs.
//! - `current` and `autocontinue` are not compared: ArduPilot does not store them.

use std::fmt;

use crate::mission::{cmd, frame, Mission, MissionItem};

/// Which part of a mission item differs between the mission sent and the one read back, or
/// [`ItemField::Count`] when the number of items does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ItemField {
    /// The number of items.
    Count,
    /// The MAV_CMD.
    Command,
    /// The MAV_FRAME (after synonyms).
    Frame,
    /// Parameter 1–4.
    Param(u8),
    /// Latitude (degrees × 10⁷).
    Latitude,
    /// Longitude (degrees × 10⁷).
    Longitude,
    /// Altitude (metres).
    Altitude,
}

impl fmt::Display for ItemField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ItemField::Count => f.write_str("item count"),
            ItemField::Command => f.write_str("command"),
            ItemField::Frame => f.write_str("frame"),
            ItemField::Param(i) => write!(f, "param{i}"),
            ItemField::Latitude => f.write_str("latitude"),
            ItemField::Longitude => f.write_str("longitude"),
            ItemField::Altitude => f.write_str("altitude"),
        }
    }
}

/// One difference between the mission sent and the one read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Mismatch {
    /// The item (for [`ItemField::Count`], the first index present on one side only).
    pub seq: usize,
    /// What differs.
    pub field: ItemField,
    /// The value sent.
    pub sent: String,
    /// The value read back.
    pub read_back: String,
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.field {
            ItemField::Count => write!(
                f,
                "item count: sent {}, read back {}",
                self.sent, self.read_back
            ),
            field => write!(
                f,
                "item {} {field}: sent {}, read back {}",
                self.seq, self.sent, self.read_back
            ),
        }
    }
}

/// Whether `command` carries a position that the vehicle keeps (RTL, DO_CHANGE_SPEED, the
/// CONDITION_* and most DO_* commands do not).
pub fn has_position(command: u16) -> bool {
    !matches!(
        command,
        cmd::NAV_RETURN_TO_LAUNCH
            | 93 // NAV_DELAY
            | 112..=159 // CONDITION_*
            | 176 // DO_SET_MODE
            | 177 // DO_JUMP
            | cmd::DO_CHANGE_SPEED
            | 180..=184 // DO_SET_PARAMETER, DO_SET_RELAY, DO_REPEAT_RELAY, DO_SET_SERVO, DO_REPEAT_SERVO
            | 203 // DO_DIGICAM_CONTROL
            | 206 // DO_SET_CAM_TRIGG_DIST
    )
}

/// Tolerance on altitude: ArduPilot stores centimetres.
const ALT_TOLERANCE_M: f32 = 0.01;

/// Compare `sent` with `got` (read back from the vehicle); every difference, or `Ok`.
pub fn verify(sent: &Mission, got: &Mission) -> Result<(), Vec<Mismatch>> {
    let mut out = Vec::new();
    if sent.items.len() != got.items.len() {
        out.push(Mismatch {
            seq: sent.items.len().min(got.items.len()),
            field: ItemField::Count,
            sent: sent.items.len().to_string(),
            read_back: got.items.len().to_string(),
        });
    }
    for (seq, (s, g)) in sent.items.iter().zip(&got.items).enumerate().skip(1) {
        compare_item(seq, s, g, &mut out);
    }
    if out.is_empty() {
        Ok(())
    } else {
        Err(out)
    }
}

fn compare_item(seq: usize, s: &MissionItem, g: &MissionItem, out: &mut Vec<Mismatch>) {
    let mut differ = |field: ItemField, sent: String, read_back: String| {
        out.push(Mismatch {
            seq,
            field,
            sent,
            read_back,
        })
    };
    if s.command != g.command {
        // Nothing else is comparable when the command differs.
        differ(
            ItemField::Command,
            s.command.to_string(),
            g.command.to_string(),
        );
        return;
    }
    for (i, (a, b)) in s.params.iter().zip(&g.params).enumerate() {
        if !param_equal(*a, *b) {
            differ(ItemField::Param(i as u8 + 1), a.to_string(), b.to_string());
        }
    }
    if !has_position(s.command) {
        return;
    }
    if frame::canonical(s.frame) != frame::canonical(g.frame) {
        differ(ItemField::Frame, s.frame.to_string(), g.frame.to_string());
    }
    if s.lat_e7.abs_diff(g.lat_e7) > 1 {
        differ(
            ItemField::Latitude,
            format!("{:.7}", s.lat_deg()),
            format!("{:.7}", g.lat_deg()),
        );
    }
    if s.lon_e7.abs_diff(g.lon_e7) > 1 {
        differ(
            ItemField::Longitude,
            format!("{:.7}", s.lon_deg()),
            format!("{:.7}", g.lon_deg()),
        );
    }
    // A hair above 1 cm so that a value rounded to the centimetre and back through f32 passes.
    let alt_close = (s.alt_m - g.alt_m).abs() <= ALT_TOLERANCE_M * 1.001;
    if !alt_close {
        differ(
            ItemField::Altitude,
            format!("{:.3}", s.alt_m),
            format!("{:.3}", g.alt_m),
        );
    }
}

/// Parameter equality: NaN ≡ NaN ≡ 0 (an unused parameter), else equal to f32 precision.
fn param_equal(a: f32, b: f32) -> bool {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => true,
        (true, false) => b == 0.0,
        (false, true) => a == 0.0,
        (false, false) => (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::testkit::mission;

    /// What ArduPilot does to a mission it stores: home replaced, frames plain, RTL in frame 0
    /// with zeros, NaN params as 0, altitude in centimetres.
    fn as_ardupilot_stores(m: &Mission) -> Mission {
        let mut out = m.clone();
        out.items[0] = MissionItem {
            lat_e7: 0,
            lon_e7: 0,
            alt_m: 0.0,
            ..out.items[0]
        };
        for it in &mut out.items[1..] {
            it.frame = frame::canonical(it.frame);
            for p in &mut it.params {
                if p.is_nan() {
                    *p = 0.0;
                }
            }
            it.alt_m = (it.alt_m * 100.0).round() / 100.0;
            if it.command == cmd::NAV_RETURN_TO_LAUNCH {
                it.frame = frame::GLOBAL;
            }
            it.autocontinue = true;
        }
        out
    }

    #[test]
    fn a_mission_as_ardupilot_stores_it_verifies() {
        let mut sent = mission(12);
        sent.items[4].alt_m = 123.456;
        let got = as_ardupilot_stores(&sent);
        assert_eq!(verify(&sent, &got), Ok(()));
    }

    #[test]
    fn every_real_difference_is_reported() {
        let sent = mission(12);
        let mut got = as_ardupilot_stores(&sent);
        got.items[3].lat_e7 += 2; // 2e-7°, ~2 cm
        got.items[4].alt_m += 0.02;
        got.items[5].frame = frame::GLOBAL_TERRAIN_ALT;
        got.items[6].params[0] = 5.0;
        got.items[7].command = cmd::NAV_LAND;
        got.items[8].params[3] = 1.0; // sent NaN
        let err = verify(&sent, &got).unwrap_err();
        let found: Vec<(usize, ItemField)> = err.iter().map(|m| (m.seq, m.field)).collect();
        assert_eq!(
            found,
            vec![
                (3, ItemField::Latitude),
                (4, ItemField::Altitude),
                (5, ItemField::Frame),
                (6, ItemField::Param(1)),
                (7, ItemField::Command),
                (8, ItemField::Param(4)),
            ]
        );
        assert_eq!(
            err[0].to_string(),
            "item 3 latitude: sent 47.3980420, read back 47.3980422"
        );
    }

    #[test]
    fn one_unit_of_1e7_degrees_and_one_centimetre_pass() {
        let sent = mission(6);
        let mut got = sent.clone();
        got.items[3].lon_e7 -= 1;
        got.items[3].alt_m += 0.01;
        assert_eq!(verify(&sent, &got), Ok(()));
    }

    #[test]
    fn item_zero_and_positions_of_positionless_commands_are_skipped() {
        let sent = mission(6);
        let mut got = sent.clone();
        got.items[0].lat_e7 = 1;
        got.items[0].command = cmd::NAV_TAKEOFF;
        let speed = sent
            .items
            .iter()
            .position(|i| i.command == cmd::DO_CHANGE_SPEED)
            .unwrap();
        got.items[speed].lat_e7 = 123;
        got.items[speed].frame = frame::GLOBAL;
        let rtl = sent.items.len() - 1;
        got.items[rtl].alt_m = 55.0;
        assert_eq!(verify(&sent, &got), Ok(()));
        assert!(has_position(cmd::NAV_WAYPOINT) && has_position(cmd::NAV_LAND));
        assert!(!has_position(cmd::NAV_RETURN_TO_LAUNCH) && !has_position(cmd::DO_CHANGE_SPEED));
    }

    #[test]
    fn a_missing_item_is_a_count_mismatch() {
        let sent = mission(6);
        let mut got = sent.clone();
        got.items.pop();
        let err = verify(&sent, &got).unwrap_err();
        assert_eq!(err.len(), 1);
        assert_eq!(err[0].to_string(), "item count: sent 6, read back 5");
    }

    #[test]
    fn nan_params_match_nan_or_zero_only() {
        assert!(param_equal(f32::NAN, f32::NAN));
        assert!(param_equal(f32::NAN, 0.0));
        assert!(param_equal(0.0, f32::NAN));
        assert!(!param_equal(f32::NAN, 1.0));
        assert!(param_equal(14.0, 14.0));
        assert!(!param_equal(14.0, 14.01));
    }
}
