//! The link's handling of incoming MAVLink messages: the upload, download and clear state
//! machines fed a hostile vehicle's messages and clock ticks, decoded from the fuzz input.
//!
//! Properties: nothing panics; a machine that reports done says nothing more; an upload that
//! succeeds sent every item, and sent none unasked except the one after the item it probed
//! when the vehicle answered INVALID_SEQUENCE (fast recovery) and, as a probe, the newest item
//! it sent (which may be one that went by fast recovery); a downloaded mission has exactly
//! the announced count, at most `max_items`, with finite positions, windowed or not; and when
//! the vehicle falls silent every machine ends by its own deadlines within its patience (no
//! hang beyond the configured timeouts). The timer is adaptive (10–100 ms), so the round-trip
//! estimate and its back-off are fuzzed too.

// The vehicle side speaks the deprecated MISSION_REQUEST and MISSION_ITEM too (ArduPilot does).
#![allow(deprecated)]

use std::time::{Duration, Instant};

use mavlink::dialects::common::*;
use mavplan::link::clear::Clear;
use mavplan::link::download::Download;
use mavplan::link::machine::{Action, Timing, Transfer};
use mavplan::link::upload::Upload;
use mavplan::mission::{cmd, frame, Mission, MissionItem, Vehicle};
use num_traits::FromPrimitive;

use crate::frame::ZURICH;
use crate::missions::e7;

/// Reads the fuzz input as little-endian fields; past the end it reads zeros.
pub(crate) struct Bytes<'a>(pub(crate) &'a [u8]);

impl Bytes<'_> {
    pub(crate) fn u8(&mut self) -> u8 {
        let (b, rest) = self.0.split_first().map_or((0, &[][..]), |(b, r)| (*b, r));
        self.0 = rest;
        b
    }
    pub(crate) fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    pub(crate) fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    pub(crate) fn f32(&mut self) -> f32 {
        f32::from_bits(self.u32())
    }
    pub(crate) fn empty(&self) -> bool {
        self.0.is_empty()
    }
}

const US: (u8, u8) = (255, 190);
const VEHICLE: (u8, u8) = (1, 1);
const MAX_ITEMS: usize = 64;

fn timing() -> Timing {
    Timing {
        timeout: Duration::from_millis(100),
        retries: 3,
        floor: Duration::from_millis(10),
    }
}

fn mission(n: usize) -> Mission {
    let wp = |k: usize| MissionItem {
        command: cmd::NAV_WAYPOINT,
        frame: frame::GLOBAL_RELATIVE_ALT,
        current: k == 0,
        autocontinue: true,
        params: [0.0, 0.0, 0.0, 0.0],
        lat_e7: e7(ZURICH.lat_deg) + k as i32 * 100,
        lon_e7: e7(ZURICH.lon_deg) - k as i32 * 100,
        alt_m: 30.0 + k as f32,
    };
    Mission::new(Vehicle::Copter, (0..n).map(wp).collect())
}

fn mission_type(b: u8) -> MavMissionType {
    // Mostly the mission, sometimes fence, rally or garbage (which decodes as the mission).
    MavMissionType::from_u8(if b < 200 { 0 } else { b % 4 })
        .unwrap_or(MavMissionType::MAV_MISSION_TYPE_MISSION)
}

/// One event from the vehicle's side: a message, an undecodable frame, or time passing.
// Events are made and consumed one at a time: boxing the message would only add an allocation.
#[allow(clippy::large_enum_variant)]
enum Event {
    Message(MavMessage),
    Undecodable(u32),
    Wait(u64),
}

fn event(b: &mut Bytes) -> Event {
    let (ts, tc) = US;
    match b.u8() % 10 {
        0 => Event::Wait(u64::from(b.u16() % 2000)),
        1 | 2 => Event::Message(MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
            seq: b.u16() % 80,
            target_system: ts,
            target_component: tc,
            mission_type: mission_type(b.u8()),
        })),
        3 => Event::Message(MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
            seq: b.u16() % 80,
            target_system: ts,
            target_component: tc,
            mission_type: mission_type(b.u8()),
        })),
        4 => Event::Message(MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: ts,
            target_component: tc,
            mavtype: MavMissionResult::from_u8(b.u8() % 16)
                .unwrap_or(MavMissionResult::MAV_MISSION_ACCEPTED),
            mission_type: mission_type(b.u8()),
            opaque_id: b.u32(),
        })),
        5 => {
            let c = b.u16();
            Event::Message(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: if c & 0x8000 != 0 { c } else { c % 80 },
                target_system: ts,
                target_component: tc,
                mission_type: mission_type(b.u8()),
                opaque_id: b.u32(),
            }))
        }
        6 | 7 => Event::Message(MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            param1: b.f32(),
            param2: b.f32(),
            param3: b.f32(),
            param4: b.f32(),
            x: b.u32() as i32,
            y: b.u32() as i32,
            z: b.f32(),
            seq: b.u16() % 80,
            command: MavCmd::from_u16(b.u16() % 300).unwrap_or(MavCmd::MAV_CMD_NAV_WAYPOINT),
            target_system: ts,
            target_component: tc,
            frame: MavFrame::from_u8(b.u8() % 12).unwrap_or(MavFrame::MAV_FRAME_GLOBAL),
            current: b.u8() % 2,
            autocontinue: b.u8() % 2,
            mission_type: mission_type(b.u8()),
        })),
        8 => Event::Message(MavMessage::MISSION_ITEM(MISSION_ITEM_DATA {
            param1: b.f32(),
            param2: b.f32(),
            param3: b.f32(),
            param4: b.f32(),
            x: b.f32(),
            y: b.f32(),
            z: b.f32(),
            seq: b.u16() % 80,
            command: MavCmd::from_u16(b.u16() % 300).unwrap_or(MavCmd::MAV_CMD_NAV_WAYPOINT),
            target_system: ts,
            target_component: tc,
            frame: MavFrame::from_u8(b.u8() % 12).unwrap_or(MavFrame::MAV_FRAME_GLOBAL),
            current: b.u8() % 2,
            autocontinue: b.u8() % 2,
            mission_type: mission_type(b.u8()),
        })),
        _ => {
            if b.u8().is_multiple_of(2) {
                Event::Undecodable(b.u32() % 100_000)
            } else {
                Event::Message(MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()))
            }
        }
    }
}

/// What the check remembers of one transfer.
struct Log<T> {
    done: Option<Result<T, String>>,
    /// Upload items the vehicle asked for (by MISSION_REQUEST_INT or MISSION_REQUEST).
    asked: Vec<bool>,
    /// Upload items the machine sent.
    sent: Vec<bool>,
    /// Whether the last vehicle message was MISSION_ACK(INVALID_SEQUENCE).
    invalid_sequence: bool,
    /// The first mission-typed MISSION_COUNT the vehicle sent before the end (download).
    count: Option<u16>,
}

fn take<T>(log: &mut Log<T>, actions: Vec<Action<T>>) {
    assert!(
        actions.len() <= 8,
        "one event made {} actions",
        actions.len()
    );
    for a in actions {
        match a {
            Action::Done(r) => {
                assert!(log.done.is_none(), "a transfer reported done twice");
                log.done = Some(r.map_err(|e| e.to_string()));
            }
            Action::Send(MavMessage::MISSION_ITEM_INT(i)) => {
                assert!(log.done.is_none(), "a transfer acted after it was done");
                let seq = usize::from(i.seq);
                let fast_recovery =
                    log.invalid_sequence && seq > 0 && log.sent.get(seq - 1) == Some(&true);
                // A probe sends the newest item again, which may be one that went as a fast
                // recovery: the highest item sent so far.
                let probe = log.sent.get(seq) == Some(&true)
                    && log.sent.get(seq + 1..).is_some_and(|s| !s.contains(&true));
                assert!(
                    log.asked.get(seq) == Some(&true) || fast_recovery || probe,
                    "item {seq} went unasked, and not as a fast recovery or a probe"
                );
                if let Some(s) = log.sent.get_mut(seq) {
                    *s = true;
                }
            }
            _ => assert!(log.done.is_none(), "a transfer acted after it was done"),
        }
    }
}

fn drive<M: Transfer>(machine: &mut M, input: &mut Bytes, log: &mut Log<M::Output>) {
    let t0 = Instant::now();
    let mut now = t0;
    take(log, machine.start(now));
    let mut events = 0;
    while !input.empty() && events < 2_000 {
        events += 1;
        match event(input) {
            Event::Wait(ms) => {
                now += Duration::from_millis(ms);
                take(log, machine.on_tick(now));
            }
            Event::Undecodable(id) => take(log, machine.on_undecodable(id, "fuzz", now)),
            Event::Message(m) => {
                match &m {
                    MavMessage::MISSION_REQUEST_INT(r)
                        if r.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION =>
                    {
                        if let Some(a) = log.asked.get_mut(usize::from(r.seq)) {
                            *a = true;
                        }
                    }
                    MavMessage::MISSION_REQUEST(r)
                        if r.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION =>
                    {
                        if let Some(a) = log.asked.get_mut(usize::from(r.seq)) {
                            *a = true;
                        }
                    }
                    // The count the download acts on: the first one, while it lists (later ones
                    // are duplicates, a protocol error, or after the end).
                    MavMessage::MISSION_COUNT(c)
                        if c.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION
                            && log.done.is_none()
                            && log.count.is_none() =>
                    {
                        log.count = Some(c.count);
                    }
                    _ => {}
                }
                log.invalid_sequence = matches!(&m, MavMessage::MISSION_ACK(a)
                    if a.mavtype == MavMissionResult::MAV_MISSION_INVALID_SEQUENCE);
                take(log, machine.on_message(&m, now));
            }
        }
    }
    // The vehicle falls silent: the machine must end by its own deadlines within its patience
    // (a deadline at most a timeout away, a few requests in flight, each backing off).
    let steps = 64 * (timing().retries as usize + 2);
    let give_up = now + timing().patience();
    for _ in 0..steps {
        match machine.deadline() {
            None => break,
            Some(d) => {
                assert!(
                    d <= now + timing().timeout * 2,
                    "a deadline {:?} past the timeout",
                    d - now
                );
                now = now.max(d);
                assert!(now <= give_up, "still running after the patience");
                take(log, machine.on_tick(now));
            }
        }
    }
    assert!(
        machine.deadline().is_none() && log.done.is_some(),
        "a silent vehicle left the transfer running"
    );
}

/// Feeds the decoded events to an upload, a download or a clear, checking the properties.
pub fn check(data: &[u8]) {
    let _ended = run(data);
}

/// [`check`], returning how the transfer ended: `Ok(())` or its error message.
pub fn run(data: &[u8]) -> Result<(), String> {
    let mut input = Bytes(data);
    let which = input.u8();
    match which % 3 {
        0 => {
            let n = 1 + usize::from(input.u8() % 40);
            let m = mission(n);
            let mut up = Upload::new(&m, VEHICLE, timing()).expect("a plain mission uploads");
            let mut log = Log {
                done: None,
                asked: vec![false; n],
                sent: vec![false; n],
                invalid_sequence: false,
                count: None,
            };
            drive(&mut up, &mut input, &mut log);
            if let Some(Ok(_)) = &log.done {
                assert!(
                    log.sent.iter().all(|&a| a),
                    "the upload succeeded before every item was sent"
                );
            }
            log.done.expect("checked in drive").map(|_| ())
        }
        1 => {
            // The top bit of the first byte asks for a window of 4 (the seeds have it clear).
            let window = if which & 0x80 != 0 { 4 } else { 1 };
            let mut down =
                Download::new(VEHICLE, Vehicle::Copter, timing(), MAX_ITEMS).windowed(window);
            let mut log = Log {
                done: None,
                asked: Vec::new(),
                sent: Vec::new(),
                invalid_sequence: false,
                count: None,
            };
            drive(&mut down, &mut input, &mut log);
            if let Some(Ok(got)) = &log.done {
                assert!(
                    got.items.len() <= MAX_ITEMS,
                    "{} items kept, more than the limit",
                    got.items.len()
                );
                assert_eq!(
                    Some(got.items.len()),
                    log.count.map(usize::from),
                    "the mission has the announced count"
                );
                for (k, it) in got.items.iter().enumerate() {
                    assert!(it.alt_m.is_finite(), "item {k} has a non-finite altitude");
                    // What a .waypoints or .plan file can hold.
                    assert!(
                        it.lat_e7.unsigned_abs() <= 900_000_000,
                        "item {k} latitude {}",
                        it.lat_e7
                    );
                    assert!(
                        it.lon_e7.unsigned_abs() <= 1_800_000_000,
                        "item {k} longitude {}",
                        it.lon_e7
                    );
                }
            }
            log.done.expect("checked in drive").map(|_| ())
        }
        _ => {
            let mut clear = Clear::new(VEHICLE, timing());
            let mut log = Log {
                done: None,
                asked: Vec::new(),
                sent: Vec::new(),
                invalid_sequence: false,
                count: None,
            };
            drive(&mut clear, &mut input, &mut log);
            log.done.expect("checked in drive")
        }
    }
}
