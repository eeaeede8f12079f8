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
//!   matches the parameter's stored form: NAV_LAND's param4 NaN reads back 1 and a takeoff
//!   pitch of 15.7 reads back 15 on every build, a waypoint's hold time 0 on a plane.
//! - `current` and `autocontinue` are not compared: ArduPilot does not store them.
//!
//! Accepting the item as sent too keeps a vehicle that stores more than ArduPilot (or a
//! different autopilot) verifiable: a read-back equal to what was sent is never wrong.

use std::fmt;

use crate::mission::{cmd, frame, Mission, MissionItem, MissionKind, Vehicle};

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
    /// Which of the vehicle's lists differs (the mission, the fence, the rally points).
    pub list: MissionKind,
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
        // The mission's differences read as they always did; the other lists are named.
        if self.list != MissionKind::Mission {
            write!(f, "{} ", self.list.name())?;
        }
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
            list: MissionKind::Mission,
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
            list: MissionKind::Mission,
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

/// What the vehicle reads back for `item` of its list `kind`: [`stored_form`] for the mission;
/// for the other lists, ArduPilot's own records read back as MISSION_ITEM_INT:
///
/// - FENCE (`AC_PolyFenceItem`, read back by `MissionItemProtocol_Fence::
///   get_item_as_mission_item`): frame GLOBAL (0), z 0, params 2–4 0; param1 is a polygon's
///   vertex count as the byte it is stored in (`static_cast<uint8_t>`, truncated), a circle's
///   radius as the float it is stored in (`AC_PolyFence_loader::write_fence`: `write_float`),
///   and 0 for the return point.
/// - RALLY (`RallyLocation`, read back by `MissionItemProtocol_Rally::get_item`): frame
///   GLOBAL_RELATIVE_ALT (3), params 0, the altitude as the int16 of whole metres it is stored in
///   (`ret.alt = cmd.z`: the C conversion truncates toward zero).
/// - `current` and `autocontinue` read back 0 (the reply starts zeroed).
pub fn stored_list_form(kind: MissionKind, vehicle: Vehicle, item: &MissionItem) -> MissionItem {
    let zeroed = MissionItem {
        current: false,
        autocontinue: false,
        ..*item
    };
    match kind {
        MissionKind::Mission => stored_form(vehicle, item),
        MissionKind::Fence => {
            let p1 = match item.command {
                cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION
                | cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION => f32::from(item.params[0] as u8),
                cmd::NAV_FENCE_RETURN_POINT => 0.0,
                _ => item.params[0],
            };
            MissionItem {
                frame: frame::GLOBAL,
                params: [p1, 0.0, 0.0, 0.0],
                alt_m: 0.0,
                ..zeroed
            }
        }
        MissionKind::Rally => MissionItem {
            frame: frame::GLOBAL_RELATIVE_ALT,
            params: [0.0; 4],
            alt_m: f32::from(item.alt_m as i16),
            ..zeroed
        },
    }
}

/// Compare the list `kind` as sent with `got`, the same list read back from a vehicle of kind
/// `vehicle`: every difference, or `Ok`. The mission is compared as [`verify_for`] does (item 0,
/// home, skipped). A FENCE or RALLY list has no home: every item counts, and each field read back
/// must equal the one sent or its [`stored_list_form`] (positions to 1e-7°, the altitude to 1 cm,
/// the frame exactly).
pub fn verify_list(
    kind: MissionKind,
    vehicle: Vehicle,
    sent: &[MissionItem],
    got: &[MissionItem],
) -> Result<(), Vec<Mismatch>> {
    if kind == MissionKind::Mission {
        return verify_for(
            vehicle,
            &Mission::new(vehicle, sent.to_vec()),
            &Mission::new(vehicle, got.to_vec()),
        );
    }
    let mut out = Vec::new();
    let mut differ = |seq: usize, field: ItemField, sent: String, read_back: String| {
        out.push(Mismatch {
            list: kind,
            seq,
            field,
            sent,
            read_back,
        })
    };
    if sent.len() != got.len() {
        differ(
            sent.len().min(got.len()),
            ItemField::Count,
            sent.len().to_string(),
            got.len().to_string(),
        );
    }
    for (seq, (s, g)) in sent.iter().zip(got).enumerate() {
        if s.command != g.command {
            differ(
                seq,
                ItemField::Command,
                s.command.to_string(),
                g.command.to_string(),
            );
            continue;
        }
        let k = stored_list_form(kind, vehicle, s);
        for i in 0..4 {
            let (a, st, b) = (s.params[i], k.params[i], g.params[i]);
            if !param_equal(a, b) && !param_equal(st, b) {
                let text = sent_text(a, st, param_equal(a, st));
                differ(seq, ItemField::Param(i as u8 + 1), text, b.to_string());
            }
        }
        if s.frame != g.frame && k.frame != g.frame {
            let text = sent_text(s.frame, k.frame, s.frame == k.frame);
            differ(seq, ItemField::Frame, text, g.frame.to_string());
        }
        if s.lat_e7.abs_diff(g.lat_e7) > 1 {
            let deg = |i: &MissionItem| format!("{:.7}", i.lat_deg());
            differ(seq, ItemField::Latitude, deg(s), deg(g));
        }
        if s.lon_e7.abs_diff(g.lon_e7) > 1 {
            let deg = |i: &MissionItem| format!("{:.7}", i.lon_deg());
            differ(seq, ItemField::Longitude, deg(s), deg(g));
        }
        let close = |a: f32| (a - g.alt_m).abs() <= ALT_TOLERANCE_M * 1.001;
        if !close(s.alt_m) && !close(k.alt_m) {
            let m = |v: f32| format!("{v:.3}");
            let text = sent_text(m(s.alt_m), m(k.alt_m), s.alt_m == k.alt_m);
            differ(seq, ItemField::Altitude, text, m(g.alt_m));
        }
    }
    if out.is_empty() {
        Ok(())
    } else {
        Err(out)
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
#[path = "verify_tests.rs"]
mod tests;
