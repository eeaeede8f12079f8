//! Test helpers for the state machines: a fake clock, a sample mission, vehicle messages, a
//! reader of what a machine asked to send, and ways to drive a machine to its end.

// MISSION_REQUEST and MISSION_ITEM are deprecated, but vehicles still send them (ArduPilot does).
#![allow(deprecated)]

use std::time::{Duration, Instant};

use mavlink::dialects::common::{
    MavMessage, MavMissionResult, MavMissionType, MISSION_ACK_DATA, MISSION_COUNT_DATA,
    MISSION_REQUEST_DATA, MISSION_REQUEST_INT_DATA,
};

use super::error::LinkError;
use super::machine::{Action, Timing, Transfer};
use super::wire::{self, MISSION};
use crate::mission::{cmd, frame, Mission, MissionItem, Vehicle};

/// The vehicle's address in these tests.
pub const VEHICLE: (u8, u8) = (1, 1);

/// A fake clock: an arbitrary origin and millisecond offsets from it.
pub struct Clock(Instant);

impl Clock {
    pub fn new() -> Self {
        Clock(Instant::now())
    }
    /// The time `ms` milliseconds after the origin.
    pub fn at(&self, ms: u64) -> Instant {
        self.0 + Duration::from_millis(ms)
    }
}

/// A fixed 100 ms timer, 3 retries: short numbers that are easy to reason about.
pub fn timing() -> Timing {
    Timing {
        timeout: Duration::from_millis(100),
        retries: 3,
        floor: Duration::from_millis(100),
    }
}

/// mavplan's defaults: an adaptive timer between 20 ms and 1500 ms, 5 retries (9 s of patience).
pub fn adaptive() -> Timing {
    Timing::default()
}

/// A mission of `n` items shaped like mavplan's: home, takeoff, speed, waypoints, RTL.
pub fn mission(n: usize) -> Mission {
    assert!(n >= 4);
    let mut items = Vec::with_capacity(n);
    let wp = |i: usize, command: u16, f: u8| MissionItem {
        command,
        frame: f,
        current: i == 0,
        autocontinue: true,
        params: [0.0, 0.0, 0.0, f32::NAN],
        lat_e7: 473_977_420 + 1000 * i as i32,
        lon_e7: 85_455_940 - 700 * i as i32,
        alt_m: 30.0 + 0.25 * i as f32,
    };
    items.push(wp(0, cmd::NAV_WAYPOINT, frame::GLOBAL));
    items.push(wp(1, cmd::NAV_TAKEOFF, frame::GLOBAL_RELATIVE_ALT_INT));
    items.push(MissionItem {
        command: cmd::DO_CHANGE_SPEED,
        frame: frame::MISSION,
        current: false,
        autocontinue: true,
        params: [1.0, 14.0, -1.0, 0.0],
        lat_e7: 0,
        lon_e7: 0,
        alt_m: 0.0,
    });
    for i in 3..n - 1 {
        items.push(wp(i, cmd::NAV_WAYPOINT, frame::GLOBAL_RELATIVE_ALT_INT));
    }
    items.push(MissionItem {
        command: cmd::NAV_RETURN_TO_LAUNCH,
        frame: frame::MISSION,
        current: false,
        autocontinue: true,
        params: [0.0; 4],
        lat_e7: 0,
        lon_e7: 0,
        alt_m: 0.0,
    });
    Mission::new(Vehicle::Copter, items)
}

/// `machine`, started at 0 ms on a new fake clock.
pub fn started<M: Transfer>(mut machine: M) -> (Clock, M) {
    let clock = Clock::new();
    machine.start(clock.at(0));
    (clock, machine)
}

/// MISSION_REQUEST_INT(seq) from the vehicle, for the mission or another mission type.
pub fn request_of(seq: u16, mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: 255,
        target_component: 190,
        mission_type,
    })
}

/// MISSION_REQUEST_INT(seq) for the mission.
pub fn request_int(seq: u16) -> MavMessage {
    request_of(seq, MISSION)
}

/// The deprecated MISSION_REQUEST(seq), as ArduPilot sends it.
pub fn request_legacy(seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
        seq,
        target_system: 255,
        target_component: 190,
        mission_type: MISSION,
    })
}

/// MISSION_ACK(result) from the vehicle, for the mission or another mission type.
pub fn ack_of(result: MavMissionResult, mission_type: MavMissionType) -> MavMessage {
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: 255,
        target_component: 190,
        mavtype: result,
        mission_type,
        opaque_id: 0,
    })
}

/// MISSION_ACK(result) for the mission.
pub fn ack(result: MavMissionResult) -> MavMessage {
    ack_of(result, MISSION)
}

/// MISSION_COUNT(n) from the vehicle.
pub fn count(n: u16) -> MavMessage {
    MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
        count: n,
        target_system: 255,
        target_component: 190,
        mission_type: MISSION,
        opaque_id: 0,
    })
}

/// `mission`'s item `seq` as the vehicle sends it back (MISSION_ITEM_INT).
pub fn item(mission: &Mission, seq: u16) -> MavMessage {
    MavMessage::MISSION_ITEM_INT(
        wire::item_to_wire(&mission.items[usize::from(seq)], seq, (255, 190), MISSION).unwrap(),
    )
}

/// The messages among `actions`.
pub fn sent<T>(actions: &[Action<T>]) -> Vec<&MavMessage> {
    actions
        .iter()
        .filter_map(|a| match a {
            Action::Send(m) => Some(m),
            _ => None,
        })
        .collect()
}

/// The seqs of the MISSION_ITEM_INT among `actions`.
pub fn items_sent<T>(actions: &[Action<T>]) -> Vec<u16> {
    sent(actions)
        .into_iter()
        .filter_map(|m| match m {
            MavMessage::MISSION_ITEM_INT(i) => Some(i.seq),
            _ => None,
        })
        .collect()
}

/// The seqs of the MISSION_REQUEST_INT among `actions`.
pub fn requests_sent<T>(actions: &[Action<T>]) -> Vec<u16> {
    sent(actions)
        .into_iter()
        .filter_map(|m| match m {
            MavMessage::MISSION_REQUEST_INT(r) => Some(r.seq),
            _ => None,
        })
        .collect()
}

/// The result of a `Done` among `actions`, if any.
pub fn done<T>(actions: Vec<Action<T>>) -> Option<Result<T, LinkError>> {
    actions.into_iter().find_map(|a| match a {
        Action::Done(r) => Some(r),
        _ => None,
    })
}

/// The result of the `Done` among `actions`; panics if the transfer did not end.
pub fn ended<T>(actions: Vec<Action<T>>) -> Result<T, LinkError> {
    done(actions).expect("the transfer should have ended")
}

/// What the transfer yielded, ending among `actions`; panics unless it succeeded.
pub fn succeeded<T>(actions: Vec<Action<T>>) -> T {
    ended(actions).unwrap_or_else(|e| panic!("the transfer failed: {e}"))
}

/// The error the transfer ended with among `actions`; panics unless it failed.
pub fn failed<T: std::fmt::Debug>(actions: Vec<Action<T>>) -> LinkError {
    ended(actions).expect_err("the transfer should have failed")
}

/// Tick `machine` at each of `times` (milliseconds on `clock`) until it ends, showing each
/// tick's actions to `watch` first: when it ended and how, or `None` if it never did.
pub fn tick_until_done<M: Transfer>(
    machine: &mut M,
    clock: &Clock,
    times: impl IntoIterator<Item = u64>,
    mut watch: impl FnMut(&[Action<M::Output>]),
) -> Option<(u64, Result<M::Output, LinkError>)> {
    times.into_iter().find_map(|t| {
        let actions = machine.on_tick(clock.at(t));
        watch(&actions);
        done(actions).map(|r| (t, r))
    })
}

/// Whether `actions` contain a MISSION_ACK with `result`.
pub fn acks_sent<T>(actions: &[Action<T>], result: MavMissionResult) -> bool {
    sent(actions)
        .into_iter()
        .any(|m| matches!(m, MavMessage::MISSION_ACK(a) if a.mavtype == result))
}

/// Whether two missions are identical field by field (NaN equal to NaN, unlike `==`).
pub fn same_mission(a: &Mission, b: &Mission) -> bool {
    let same_item = |x: &MissionItem, y: &MissionItem| {
        let bits = |i: &MissionItem| i.params.map(f32::to_bits);
        MissionItem {
            params: [0.0; 4],
            ..*x
        } == MissionItem {
            params: [0.0; 4],
            ..*y
        } && bits(x) == bits(y)
    };
    a.vehicle == b.vehicle
        && a.items.len() == b.items.len()
        && a.items.iter().zip(&b.items).all(|(x, y)| same_item(x, y))
}
