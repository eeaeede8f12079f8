//! The flight watch fed a hostile vehicle's telemetry and clock ticks, decoded from the fuzz
//! input: HEARTBEATs with any mode and armed state, GLOBAL_POSITION_INT with any numbers,
//! MISSION_CURRENT, MISSION_ITEM_REACHED, STATUSTEXT of any bytes, COMMAND_ACKs of any command
//! and result.
//!
//! Properties: nothing panics; the watch reports done once and says nothing after; its track's
//! times only grow; it sends nothing but COMMAND_LONG, and only with `arm`; it never sends the
//! ARM command after the vehicle last said it is armed or more than 1 m above home; with a
//! silent vehicle it ends by its own deadlines within the link timeout.

use std::time::{Duration, Instant};

use mavlink::dialects::common::*;
use mavplan::flight::Flight;
use mavplan::link::machine::{Action, Timing, Transfer};
use mavplan::link::watch::{Watch, WatchOptions, AIRBORNE_M};
use mavplan::mission::{cmd, frame, Mission, MissionItem, Vehicle};
use num_traits::FromPrimitive;

use super::link::Bytes;
use crate::frame::ZURICH;
use crate::missions::e7;

const VEHICLE: (u8, u8) = (1, 1);
const LINK_TIMEOUT: Duration = Duration::from_millis(500);

fn mission() -> Mission {
    let item = |k: usize, command| MissionItem {
        command,
        frame: frame::GLOBAL_RELATIVE_ALT,
        current: k == 0,
        autocontinue: true,
        params: [0.0; 4],
        lat_e7: e7(ZURICH.lat_deg) + k as i32 * 1000,
        lon_e7: e7(ZURICH.lon_deg),
        alt_m: 30.0,
    };
    let mut items = vec![item(0, cmd::NAV_WAYPOINT), item(1, cmd::NAV_TAKEOFF)];
    items.extend((2..8).map(|k| item(k, cmd::NAV_WAYPOINT)));
    items.push(item(8, cmd::NAV_RETURN_TO_LAUNCH));
    Mission::new(Vehicle::Copter, items)
}

// Events are made and consumed one at a time: boxing the message would only add an allocation.
#[allow(clippy::large_enum_variant)]
enum Event {
    Message(MavMessage),
    Wait(u64),
}

fn event(b: &mut Bytes) -> Event {
    match b.u8() % 8 {
        0 => Event::Wait(u64::from(b.u16() % 1000)),
        1 | 2 => {
            let flags = b.u8();
            let mut base_mode = MavModeFlag::from_bits_truncate(flags);
            if flags & 1 != 0 {
                base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
            }
            Event::Message(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: u32::from(b.u8() % 30),
                mavtype: MavType::from_u8(b.u8() % 30).unwrap_or(MavType::MAV_TYPE_QUADROTOR),
                autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                base_mode,
                system_status: MavState::MAV_STATE_STANDBY,
                mavlink_version: 3,
            }))
        }
        3 | 4 => Event::Message(MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            time_boot_ms: b.u32() % 100_000,
            lat: b.u32() as i32,
            lon: b.u32() as i32,
            alt: b.u32() as i32,
            // Mostly near the ground, sometimes anything.
            relative_alt: if b.u8() < 200 {
                i32::from(b.u16() % 4000) - 2000
            } else {
                b.u32() as i32
            },
            ..Default::default()
        })),
        5 => {
            let seq = b.u16() % 12;
            Event::Message(if b.u8().is_multiple_of(2) {
                MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
                    seq,
                    ..Default::default()
                })
            } else {
                MavMessage::MISSION_ITEM_REACHED(MISSION_ITEM_REACHED_DATA { seq })
            })
        }
        6 => {
            let mut text = [0u8; 50];
            for t in text.iter_mut() {
                *t = b.u8();
            }
            Event::Message(MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity: MavSeverity::from_u8(b.u8() % 8)
                    .unwrap_or(MavSeverity::MAV_SEVERITY_INFO),
                text: text.into(),
                ..Default::default()
            }))
        }
        _ => {
            let command = [
                MavCmd::MAV_CMD_DO_SET_MODE,
                MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                MavCmd::MAV_CMD_MISSION_START,
                MavCmd::MAV_CMD_NAV_WAYPOINT,
            ][usize::from(b.u8() % 4)];
            Event::Message(MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                command,
                result: MavResult::from_u8(b.u8() % 10).unwrap_or(MavResult::MAV_RESULT_ACCEPTED),
                ..Default::default()
            }))
        }
    }
}

/// What the vehicle last said of itself, for the arming property: its last HEARTBEAT, and its
/// newest position report by its own clock that has a fix (an older or duplicated report, or
/// one at 0, 0, says nothing new: the watch's rule).
#[derive(Default)]
struct Said {
    armed: bool,
    high: bool,
    newest_ms: Option<u32>,
}

fn take(
    done: &mut Option<Result<Flight, String>>,
    arm: bool,
    said: &Said,
    actions: Vec<Action<Flight>>,
) {
    assert!(
        actions.len() <= 8,
        "one event made {} actions",
        actions.len()
    );
    for a in actions {
        match a {
            Action::Done(r) => {
                assert!(done.is_none(), "the watch reported done twice");
                if let Ok(f) = &r {
                    assert!(
                        f.track.windows(2).all(|w| w[0].t_s < w[1].t_s),
                        "the track's times do not grow"
                    );
                }
                *done = Some(r.map_err(|e| e.to_string()));
            }
            Action::Send(m) => {
                assert!(done.is_none(), "the watch sent after it was done");
                assert!(arm, "the watch sent {m:?} without arm");
                let MavMessage::COMMAND_LONG(c) = &m else {
                    panic!("the watch sent {m:?}");
                };
                if c.command == MavCmd::MAV_CMD_COMPONENT_ARM_DISARM {
                    assert!(
                        !said.armed && !said.high,
                        "ARM sent to a vehicle that says it is armed or in the air"
                    );
                }
            }
            _ => assert!(done.is_none(), "the watch acted after it was done"),
        }
    }
}

/// Feeds the decoded events to a watch (arming or not, by the first byte), checking the
/// properties; returns how it ended (`Ok(())` or its error message).
pub fn run(data: &[u8]) -> Result<(), String> {
    let mut input = Bytes(data);
    let arm = input.u8() % 2 == 1;
    let timing = Timing {
        timeout: Duration::from_millis(100),
        retries: 3,
        floor: Duration::from_millis(10),
    };
    let opts = WatchOptions {
        arm,
        until_item: (input.u8() % 3 == 0).then_some(6),
        link_timeout: LINK_TIMEOUT,
        arm_wait: Duration::from_secs(3),
        route_start: Some(2),
        plan_times: vec![(2, 0.0), (3, 10.0)],
    };
    let mut watch = Watch::new(&mission(), VEHICLE, timing, opts);
    let mut now = Instant::now();
    let mut done = None;
    let mut said = Said::default();
    take(&mut done, arm, &said, watch.start(now));
    let mut events = 0;
    while !input.empty() && events < 2_000 {
        events += 1;
        match event(&mut input) {
            Event::Wait(ms) => {
                now += Duration::from_millis(ms);
                take(&mut done, arm, &said, watch.on_tick(now));
            }
            Event::Message(m) => {
                match &m {
                    MavMessage::HEARTBEAT(h) => {
                        said.armed = h
                            .base_mode
                            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
                    }
                    MavMessage::GLOBAL_POSITION_INT(p)
                        if said.newest_ms.is_none_or(|t| p.time_boot_ms > t)
                            && (p.lat, p.lon) != (0, 0) =>
                    {
                        said.newest_ms = Some(p.time_boot_ms);
                        said.high = f64::from(p.relative_alt).abs() / 1000.0 > AIRBORNE_M;
                    }
                    _ => {}
                }
                take(&mut done, arm, &said, watch.on_message(&m, now));
            }
        }
    }
    // The vehicle falls silent: the watch ends by the link timeout.
    let give_up = now + LINK_TIMEOUT;
    for _ in 0..64 {
        match watch.deadline() {
            None => break,
            Some(d) => {
                now = now.max(d);
                assert!(now <= give_up, "still watching a silent vehicle");
                take(&mut done, arm, &said, watch.on_tick(now));
            }
        }
    }
    assert!(
        watch.deadline().is_none() && done.is_some(),
        "a silent vehicle left the watch running"
    );
    done.expect("checked above").map(|_| ())
}

/// [`run`], for the fuzz target.
pub fn check(data: &[u8]) {
    let _ended = run(data);
}
