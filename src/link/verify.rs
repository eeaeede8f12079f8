//! Comparing the mission sent with the one read back, the way the vehicle stores a mission
//! (docs/mavlink.md gives each storage rule with its ArduPilot source).
//!
//! ArduPilot keeps its own packed command, not the MAVLink item, and which parameters survive
//! depends on the build: [`stored_form`] is what a vehicle of a kind reads back for an item.
//! [`verify_for`] takes each item read back as matching the one sent when it equals either the
//! item as sent or its [`stored_form`] for that vehicle:
//!
//! - Item 0 is skipped: the vehicle replaces it by its home.
//! - Commands must match exactly.
//! - Frames match modulo the `_INT` synonyms ([`frame::canonical`]: 6≡3, 11≡10, 5≡0), or as
//!   stored (frame 2 on a command with a position reads back as 0).
//! - Latitude and longitude match to 1e-7° (one unit of degrees × 10⁷), altitude to 1 cm
//!   (ArduPilot stores centimetres).
//! - Commands without a position ([`has_position`]: RTL, DO_CHANGE_SPEED, …) have their frame,
//!   position and altitude skipped: ArduPilot reads RTL back in frame 0 with zeros.
//! - Each parameter matches the one sent to f32 precision (a relative 1e-6), where NaN on one
//!   side equals NaN or 0 on the other (ArduPilot has no NaN in its packed storage), or it
//!   matches the parameter's stored form: on a plane NAV_LAND's param4 NaN reads back 1 and a
//!   waypoint's hold time 0, on every build a takeoff pitch of 15.7 reads back 15.
//! - `current` and `autocontinue` are not compared: ArduPilot does not store them.
//!
//! Accepting the item as sent too keeps a vehicle that stores more than ArduPilot (or a
//! different autopilot) verifiable: a read-back equal to what was sent is never wrong.

use std::fmt;

use crate::mission::{cmd, frame, Mission, MissionItem, Vehicle};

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

/// MAV_CMD_NAV_LOITER_UNLIM.
const NAV_LOITER_UNLIM: u16 = 17;
/// MAV_CMD_NAV_LOITER_TIME.
const NAV_LOITER_TIME: u16 = 19;
/// MAV_CMD_DO_JUMP.
const DO_JUMP: u16 = 177;
/// MAV_CMD_DO_LAND_START: a marker with a location (ArduPlane jumps to the closest one).
const DO_LAND_START: u16 = 189;

/// What `vehicle` reads back for `item` (any item but 0, which reads back as home): the item
/// through ArduPilot's `AP_Mission::mavlink_int_to_mission_cmd` and back through
/// `mission_cmd_to_mavlink_int`, as an ArduPlane build ([`Vehicle::Plane`]) or any other build
/// ([`Vehicle::Copter`]) does it.
///
/// - Frames become the plain ones ([`frame::canonical`]), and frame 2 (MISSION) on a command
///   with a position becomes 0 (ArduPilot reads it as an absolute altitude).
/// - The altitude is kept as whole centimetres (f32 metres × 100, truncated).
/// - Commands without a position ([`has_position`]) read back in frame 0 at 0, 0, 0.
/// - Parameters: see [`stored_params`].
/// - `current` reads back false, `autocontinue` true.
pub fn stored_form(vehicle: Vehicle, item: &MissionItem) -> MissionItem {
    let mut out = MissionItem {
        current: false,
        autocontinue: true,
        params: stored_params(vehicle, item.command, item.params),
        ..*item
    };
    if has_position(item.command) {
        out.frame = match frame::canonical(item.frame) {
            frame::MISSION => frame::GLOBAL,
            f => f,
        };
        // `cmd.content.location.alt = packet.z * 100.0f` into an int32, read back `/ 100.0f`.
        out.alt_m = ((item.alt_m * 100.0) as i32) as f32 / 100.0;
    } else {
        out.frame = frame::GLOBAL;
        out.lat_e7 = 0;
        out.lon_e7 = 0;
        out.alt_m = 0.0;
    }
    out
}

/// Parameters 1–4 of `command` as `vehicle` reads them back (`AP_Mission` packs each command
/// into a 15-byte record; the read-back starts from zeros and fills in what was stored):
///
/// - NAV_WAYPOINT: a plane keeps acceptance radius (p2) and pass-by distance (p3) as one byte
///   each (whole metres, at most 255) and drops the hold time (p1) and the yaw (p4); other
///   builds keep only the hold time, as whole seconds.
/// - NAV_TAKEOFF: only the minimum pitch (p1), whole degrees.
/// - NAV_LAND: the abort altitude (p1), whole metres, and the yaw (p4) only as its sign:
///   −1 when negative, else 1 (NaN and 0 read back 1).
/// - DO_CHANGE_SPEED: speed type (p1, a byte), speed (p2) and throttle (p3); p4 dropped.
/// - RTL and DO_LAND_START: nothing.
/// - LOITER_UNLIM (radius and direction in p3), LOITER_TIME (whole seconds, direction ±1,
///   crosstrack flag) and DO_JUMP (target, repeat count) as packed.
/// - Any other command: as sent, NaN as 0.
///
/// Float-to-integer conversions truncate toward zero; values out of the integer's range are
/// undefined in C and clamped here (mavplan never sends one).
pub fn stored_params(vehicle: Vehicle, command: u16, p: [f32; 4]) -> [f32; 4] {
    let u16_of = |v: f32| f32::from(v as u16);
    let kept = |v: f32| if v.is_nan() { 0.0 } else { v };
    let sign = |v: f32| if v < 0.0 { -1.0 } else { 1.0 };
    match command {
        cmd::NAV_WAYPOINT => match vehicle {
            Vehicle::Plane => {
                let byte = |v: f32| f32::from((v as u16).min(255));
                [0.0, byte(p[1]), byte(p[2]), 0.0]
            }
            Vehicle::Copter => [u16_of(p[0]), 0.0, 0.0, 0.0],
        },
        cmd::NAV_TAKEOFF => [u16_of(p[0]), 0.0, 0.0, 0.0],
        cmd::NAV_LAND => {
            // AP_Math's is_negative(): at or below −FLT_EPSILON.
            let ccw = p[3] <= -f32::EPSILON;
            [u16_of(p[0]), 0.0, 0.0, if ccw { -1.0 } else { 1.0 }]
        }
        cmd::DO_CHANGE_SPEED => [f32::from(p[0] as u8), kept(p[1]), kept(p[2]), 0.0],
        cmd::NAV_RETURN_TO_LAUNCH | DO_LAND_START => [0.0; 4],
        NAV_LOITER_UNLIM => [0.0, 0.0, sign(p[2]) * u16_of(p[2].abs()), 0.0],
        NAV_LOITER_TIME => [
            u16_of(p[0]),
            0.0,
            sign(p[2]),
            if p[3] > 0.0 { 1.0 } else { 0.0 },
        ],
        DO_JUMP => [u16_of(p[0]), f32::from(p[1] as i16), 0.0, 0.0],
        _ => p.map(kept),
    }
}

/// Tolerance on altitude: ArduPilot stores centimetres.
const ALT_TOLERANCE_M: f32 = 0.01;

/// Compare `sent` with `got` (read back from the vehicle) by the storage rules of the vehicle
/// `sent` is for ([`verify_for`] with `sent.vehicle`): every difference, or `Ok`.
pub fn verify(sent: &Mission, got: &Mission) -> Result<(), Vec<Mismatch>> {
    verify_for(sent.vehicle, sent, got)
}

/// Compare `sent` with `got` (read back from a vehicle of kind `vehicle`, which decides the
/// storage rules, whatever `sent.vehicle` says): every difference, or `Ok`.
pub fn verify_for(vehicle: Vehicle, sent: &Mission, got: &Mission) -> Result<(), Vec<Mismatch>> {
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
        compare_item(seq, s, &stored_form(vehicle, s), g, &mut out);
    }
    if out.is_empty() {
        Ok(())
    } else {
        Err(out)
    }
}

/// The value sent, and its stored form unless that is the `same`.
fn sent_text(sent: impl fmt::Display, stored: impl fmt::Display, same: bool) -> String {
    if same {
        sent.to_string()
    } else {
        format!("{sent} (stored as {stored})")
    }
}

fn compare_item(
    seq: usize,
    s: &MissionItem,
    stored: &MissionItem,
    g: &MissionItem,
    out: &mut Vec<Mismatch>,
) {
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
    for i in 0..4 {
        let (a, k, b) = (s.params[i], stored.params[i], g.params[i]);
        if !param_equal(a, b) && !param_equal(k, b) {
            let text = sent_text(a, k, param_equal(a, k));
            differ(ItemField::Param(i as u8 + 1), text, b.to_string());
        }
    }
    if !has_position(s.command) {
        return;
    }
    if frame::canonical(s.frame) != frame::canonical(g.frame) && stored.frame != g.frame {
        let text = sent_text(
            s.frame,
            stored.frame,
            frame::canonical(s.frame) == stored.frame,
        );
        differ(ItemField::Frame, text, g.frame.to_string());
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

    /// A plane's mission with a landing, as mavplan builds one: takeoff with a 15° pitch,
    /// airspeed, waypoints with NaN yaw, DO_LAND_START, the approach waypoint, NAV_LAND.
    fn plane_mission() -> Mission {
        let it = |command, frame, params, lat_e7, lon_e7, alt_m| MissionItem {
            command,
            frame,
            current: false,
            autocontinue: true,
            params,
            lat_e7,
            lon_e7,
            alt_m,
        };
        let yaw = [0.0, 0.0, 0.0, f32::NAN];
        let (lat, lon) = (473_977_419, 85_455_939);
        Mission {
            vehicle: Vehicle::Plane,
            items: vec![
                MissionItem {
                    current: true,
                    ..it(16, 0, [0.0; 4], lat, lon, 488.0)
                },
                it(22, 3, [15.0, 0.0, 0.0, f32::NAN], 0, 0, 30.0),
                it(178, 2, [0.0, 18.0, -1.0, 0.0], 0, 0, 0.0),
                it(16, 3, yaw, lat + 9_000, lon + 4_000, 80.25),
                it(16, 3, yaw, lat + 18_000, lon + 2_000, 81.5),
                it(189, 2, [0.0; 4], 0, 0, 0.0),
                it(16, 3, yaw, lat + 3_000, lon, 30.0),
                it(21, 3, yaw, lat, lon, 0.0),
            ],
        }
    }

    /// What ArduPlane 4.7-dev SITL read back for such a mission, written out by hand: home as
    /// 0, 0, 0, the yaw of waypoints as 0, NAV_LAND's as 1, DO_LAND_START in frame 0.
    fn as_arduplane_read_it_back(m: &Mission) -> Mission {
        let mut got = m.clone();
        got.items[0] = MissionItem {
            lat_e7: 0,
            lon_e7: 0,
            alt_m: 0.0,
            current: false,
            ..got.items[0]
        };
        let params: [[f32; 4]; 7] = [
            [15.0, 0.0, 0.0, 0.0],
            [0.0, 18.0, -1.0, 0.0],
            [0.0; 4],
            [0.0; 4],
            [0.0; 4],
            [0.0; 4],
            [0.0, 0.0, 0.0, 1.0],
        ];
        for (it, p) in got.items[1..].iter_mut().zip(params) {
            it.params = p;
            it.current = false;
        }
        got.items[2].frame = frame::GLOBAL;
        got.items[5].frame = frame::GLOBAL;
        got
    }

    #[test]
    fn a_plane_mission_with_a_landing_verifies_as_arduplane_reads_it_back() {
        let sent = plane_mission();
        let got = as_arduplane_read_it_back(&sent);
        assert_eq!(verify_for(Vehicle::Plane, &sent, &got), Ok(()));
        assert_eq!(verify(&sent, &got), Ok(()), "sent.vehicle is Plane");
        // The old rule (as sent, NaN ≡ 0) fails it where the real ArduPlane did: NAV_LAND's
        // param4 sent NaN, read back 1; and frame 2 of DO_LAND_START read back 0.
        let as_sent: Vec<(usize, usize)> = (1..sent.items.len())
            .flat_map(|k| (0..4).map(move |i| (k, i)))
            .filter(|&(k, i)| !param_equal(sent.items[k].params[i], got.items[k].params[i]))
            .collect();
        assert_eq!(as_sent, vec![(7, 3)]);
        assert_ne!(frame::canonical(sent.items[5].frame), got.items[5].frame);
        // The stored form says what the plane keeps.
        assert_eq!(stored_form(Vehicle::Plane, &sent.items[7]).params[3], 1.0);
        assert_eq!(stored_form(Vehicle::Plane, &sent.items[5]).frame, 0);
    }

    #[test]
    fn a_real_difference_names_the_stored_form() {
        let sent = plane_mission();
        let mut got = as_arduplane_read_it_back(&sent);
        got.items[7].params[3] = -1.0;
        got.items[5].frame = frame::GLOBAL_RELATIVE_ALT;
        got.items[1].params[0] = 14.0;
        let err = verify_for(Vehicle::Plane, &sent, &got).unwrap_err();
        let text: Vec<String> = err.iter().map(|m| m.to_string()).collect();
        assert_eq!(
            text,
            vec![
                "item 1 param1: sent 15, read back 14",
                "item 5 frame: sent 2 (stored as 0), read back 3",
                "item 7 param4: sent NaN (stored as 1), read back -1",
            ]
        );
    }

    #[test]
    fn the_vehicle_heard_decides_the_rules_not_the_mission_label() {
        // A hold time and a fractional acceptance radius: a plane drops the one and truncates
        // the other; a copter keeps the hold time and drops the radius.
        let mut sent = plane_mission();
        sent.vehicle = Vehicle::Copter;
        sent.items[3].params = [3.0, 2.6, 0.0, f32::NAN];
        let mut plane_got = as_arduplane_read_it_back(&sent);
        plane_got.items[3].params = [0.0, 2.0, 0.0, 0.0];
        assert_eq!(verify_for(Vehicle::Plane, &sent, &plane_got), Ok(()));
        let err = verify_for(Vehicle::Copter, &sent, &plane_got).unwrap_err();
        let found: Vec<(usize, ItemField)> = err.iter().map(|m| (m.seq, m.field)).collect();
        assert_eq!(
            found,
            vec![(3, ItemField::Param(1)), (3, ItemField::Param(2))]
        );
        assert_eq!(
            verify(&sent, &plane_got),
            Err(err),
            "verify uses sent.vehicle"
        );
        let mut copter_got = plane_got.clone();
        copter_got.items[3].params = [3.0, 0.0, 0.0, 0.0];
        assert_eq!(verify_for(Vehicle::Copter, &sent, &copter_got), Ok(()));
        assert!(verify_for(Vehicle::Plane, &sent, &copter_got).is_err());
    }

    #[test]
    fn nav_waypoint_params_per_build() {
        let nan = f32::NAN;
        let plane = |p| stored_params(Vehicle::Plane, cmd::NAV_WAYPOINT, p);
        let copter = |p| stored_params(Vehicle::Copter, cmd::NAV_WAYPOINT, p);
        // Plane: hold and yaw dropped; acceptance radius and pass-by as bytes, at most 255.
        assert_eq!(plane([3.0, 2.6, 300.5, nan]), [0.0, 2.0, 255.0, 0.0]);
        assert_eq!(plane([0.0, 255.9, 254.99, 7.0]), [0.0, 255.0, 254.0, 0.0]);
        // Other builds: the hold time in whole seconds only.
        assert_eq!(copter([2.7, 5.0, 6.0, nan]), [2.0, 0.0, 0.0, 0.0]);
        assert_eq!(copter([70_000.0, 0.0, 0.0, 0.0]), [65_535.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn takeoff_land_speed_and_markers_on_every_build() {
        let nan = f32::NAN;
        for v in [Vehicle::Plane, Vehicle::Copter] {
            let p = |command, params| stored_params(v, command, params);
            // NAV_TAKEOFF: the pitch in whole degrees, nothing else.
            assert_eq!(
                p(cmd::NAV_TAKEOFF, [15.7, 1.0, 2.0, nan]),
                [15.0, 0.0, 0.0, 0.0]
            );
            assert_eq!(
                p(cmd::NAV_TAKEOFF, [15.0, 0.0, 0.0, nan]),
                [15.0, 0.0, 0.0, 0.0]
            );
            // NAV_LAND: abort altitude in whole metres; the yaw only as its sign.
            assert_eq!(p(cmd::NAV_LAND, [0.0, 0.0, 0.0, nan]), [0.0, 0.0, 0.0, 1.0]);
            assert_eq!(
                p(cmd::NAV_LAND, [40.9, 3.0, 4.0, 0.0]),
                [40.0, 0.0, 0.0, 1.0]
            );
            assert_eq!(
                p(cmd::NAV_LAND, [0.0, 0.0, 0.0, -2.0]),
                [0.0, 0.0, 0.0, -1.0]
            );
            assert_eq!(
                p(cmd::NAV_LAND, [0.0, 0.0, 0.0, -1e-9]),
                [0.0, 0.0, 0.0, 1.0]
            );
            // DO_CHANGE_SPEED: type as a byte, speed and throttle as floats, no param4.
            let speed = p(cmd::DO_CHANGE_SPEED, [0.0, 18.5, -1.0, 3.0]);
            assert_eq!(speed, [0.0, 18.5, -1.0, 0.0]);
            assert_eq!(
                p(cmd::DO_CHANGE_SPEED, [1.9, 14.0, 50.5, 0.0])[..3],
                [1.0, 14.0, 50.5]
            );
            // RTL and DO_LAND_START keep no params.
            assert_eq!(p(cmd::NAV_RETURN_TO_LAUNCH, [1.0, 2.0, 3.0, 4.0]), [0.0; 4]);
            assert_eq!(p(DO_LAND_START, [1.0, 2.0, 3.0, 4.0]), [0.0; 4]);
            // Loiters and DO_JUMP as packed; anything else as sent, NaN as 0.
            assert_eq!(
                p(NAV_LOITER_UNLIM, [1.0, 2.0, -60.5, 4.0]),
                [0.0, 0.0, -60.0, 0.0]
            );
            assert_eq!(
                p(NAV_LOITER_TIME, [30.5, 2.0, 80.0, 0.5]),
                [30.0, 0.0, 1.0, 1.0]
            );
            assert_eq!(p(DO_JUMP, [4.0, -1.0, 3.0, 4.0]), [4.0, -1.0, 0.0, 0.0]);
            assert_eq!(p(205, [1.5, 2.0, 3.0, nan]), [1.5, 2.0, 3.0, 0.0]);
        }
    }

    #[test]
    fn stored_form_frames_positions_and_altitude() {
        let m = plane_mission();
        let land_start = MissionItem {
            lat_e7: 473_980_000,
            lon_e7: 85_460_000,
            alt_m: 12.5,
            ..m.items[5]
        };
        let s = stored_form(Vehicle::Plane, &land_start);
        assert_eq!(
            (s.frame, s.lat_e7, s.lon_e7, s.alt_m),
            (0, 473_980_000, 85_460_000, 12.5)
        );
        let wp = MissionItem {
            frame: frame::GLOBAL_RELATIVE_ALT_INT,
            alt_m: 123.456,
            current: true,
            ..m.items[3]
        };
        let s = stored_form(Vehicle::Copter, &wp);
        assert_eq!((s.frame, s.lat_e7, s.alt_m), (3, wp.lat_e7, 123.45));
        assert!(!s.current && s.autocontinue);
        let speed = MissionItem {
            lat_e7: 5,
            lon_e7: 6,
            alt_m: 7.0,
            ..m.items[2]
        };
        let s = stored_form(Vehicle::Plane, &speed);
        assert_eq!((s.frame, s.lat_e7, s.lon_e7, s.alt_m), (0, 0, 0, 0.0));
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
