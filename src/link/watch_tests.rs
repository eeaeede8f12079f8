//! The flight watch with a fake clock: recording, the arming sequence and its refusals, a lost
//! command, a lost link, an interrupt, a mode change by someone else.

use std::time::Duration;

use mavlink::dialects::common::{
    MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavResult, MavSeverity, MavState, MavType,
    COMMAND_ACK_DATA, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA, MISSION_CURRENT_DATA,
    MISSION_ITEM_REACHED_DATA, STATUSTEXT_DATA,
};

use super::error::LinkError;
use super::machine::{Action, Transfer};
use super::testkit::{done, mission, sent, timing, Clock, VEHICLE};
use super::watch::{Watch, WatchOptions, ARM_RETRY};
use crate::flight::{mode, Ending, EventKind, Flight};

fn heartbeat(custom_mode: u32, armed: bool) -> MavMessage {
    let mut base_mode = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
    if armed {
        base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode,
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode,
        system_status: if armed {
            MavState::MAV_STATE_ACTIVE
        } else {
            MavState::MAV_STATE_STANDBY
        },
        mavlink_version: 3,
    })
}

fn position(t_ms: u32, rel_alt_m: f64) -> MavMessage {
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: t_ms,
        lat: 473_977_420 + t_ms as i32,
        lon: 85_455_940,
        alt: ((488.0 + rel_alt_m) * 1000.0) as i32,
        relative_alt: (rel_alt_m * 1000.0) as i32,
        ..Default::default()
    })
}

fn ack(command: MavCmd, result: MavResult) -> MavMessage {
    MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
        command,
        result,
        ..Default::default()
    })
}

fn text(t: &str) -> MavMessage {
    MavMessage::STATUSTEXT(STATUSTEXT_DATA {
        severity: MavSeverity::MAV_SEVERITY_CRITICAL,
        text: t.into(),
        ..Default::default()
    })
}

fn reached(seq: u16) -> MavMessage {
    MavMessage::MISSION_ITEM_REACHED(MISSION_ITEM_REACHED_DATA { seq })
}

fn current(seq: u16) -> MavMessage {
    MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
        seq,
        ..Default::default()
    })
}

fn watch(opts: WatchOptions) -> (Clock, Watch) {
    let clock = Clock::new();
    let mut w = Watch::new(&mission(8), VEHICLE, timing(), opts);
    w.start(clock.at(0));
    (clock, w)
}

fn arming() -> WatchOptions {
    WatchOptions {
        arm: true,
        ..WatchOptions::default()
    }
}

/// The COMMAND_LONGs among `actions`, as (command, param1, param2, confirmation).
fn commands(actions: &[Action<Flight>]) -> Vec<(MavCmd, f32, f32, u8)> {
    sent(actions)
        .into_iter()
        .filter_map(|m| match m {
            MavMessage::COMMAND_LONG(c) => Some((c.command, c.param1, c.param2, c.confirmation)),
            _ => None,
        })
        .collect()
}

fn notes(actions: &[Action<Flight>]) -> Vec<String> {
    actions
        .iter()
        .filter_map(|a| match a {
            Action::Note(n) => Some(n.clone()),
            _ => None,
        })
        .collect()
}

#[test]
fn an_operator_flown_mission_is_recorded_until_it_lands_and_nothing_is_sent() {
    let (clock, mut w) = watch(WatchOptions {
        route_start: Some(3),
        ..WatchOptions::default()
    });
    let mut sends = 0;
    let mut said = Vec::new();
    let mut feed = |w: &mut Watch, ms: u64, msg: MavMessage| {
        let a = w.on_message(&msg, clock.at(ms));
        sends += commands(&a).len();
        said.extend(notes(&a));
        done(a)
    };
    assert!(feed(&mut w, 0, heartbeat(mode::copter::STABILIZE, false)).is_none());
    assert!(feed(&mut w, 10, position(1000, 0.0)).is_none());
    feed(&mut w, 20, heartbeat(mode::copter::GUIDED, true));
    feed(&mut w, 30, heartbeat(mode::copter::AUTO, true));
    feed(&mut w, 40, current(1));
    feed(&mut w, 50, position(1200, 10.0));
    // A duplicate, an overtaken report and one without a position fix add nothing.
    feed(&mut w, 51, position(1200, 10.0));
    feed(&mut w, 52, position(1100, 5.0));
    let mut no_fix = position(1300, 0.0);
    if let MavMessage::GLOBAL_POSITION_INT(p) = &mut no_fix {
        (p.lat, p.lon) = (0, 0);
    }
    feed(&mut w, 53, no_fix);
    feed(&mut w, 60, reached(1));
    feed(&mut w, 70, position(1400, 30.0));
    feed(&mut w, 80, reached(3));
    feed(&mut w, 90, position(1600, 0.0));
    let end = feed(&mut w, 100, heartbeat(mode::copter::RTL, false));
    let flight = end.expect("disarmed after flying: landed").unwrap();
    assert_eq!(sends, 0, "without --arm nothing is sent");
    assert_eq!(flight.ending, Ending::Landed);
    let times: Vec<f64> = flight.track.iter().map(|p| p.t_s).collect();
    assert_eq!(times, [1.0, 1.2, 1.4, 1.6]);
    assert_eq!(flight.track[1].seq, Some(1));
    assert!(flight.track[1].armed && !flight.track[0].armed);
    assert_eq!(
        flight.reached_at(1),
        Some(1.2),
        "at the last position before it"
    );
    assert_eq!(flight.reached_at(3), Some(1.4));
    let modes: Vec<&str> = flight.modes().map(|(_, m)| m).collect();
    assert_eq!(modes, ["STABILIZE", "GUIDED", "AUTO", "RTL"]);
    assert!(said.iter().any(|n| n.contains("waiting for the operator")));
}

#[test]
fn arm_switches_a_copter_to_guided_arms_and_starts_the_mission() {
    let (clock, mut w) = watch(arming());
    assert!(commands(&w.on_message(&heartbeat(0, false), clock.at(5))).is_empty());
    // Nothing until the position says the vehicle is on the ground.
    let a = w.on_message(&position(1000, 0.2), clock.at(10));
    assert_eq!(
        commands(&a),
        [(
            MavCmd::MAV_CMD_DO_SET_MODE,
            1.0,
            mode::copter::GUIDED as f32,
            0
        )]
    );
    // An ACK of another command is not the answer.
    let a = w.on_message(
        &ack(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            MavResult::MAV_RESULT_ACCEPTED,
        ),
        clock.at(15),
    );
    assert!(commands(&a).is_empty());
    let a = w.on_message(
        &ack(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED),
        clock.at(20),
    );
    assert_eq!(
        commands(&a),
        [(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, 1.0, 0.0, 0)]
    );
    let a = w.on_message(
        &ack(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            MavResult::MAV_RESULT_ACCEPTED,
        ),
        clock.at(30),
    );
    assert_eq!(commands(&a), [(MavCmd::MAV_CMD_MISSION_START, 0.0, 0.0, 0)]);
    let a = w.on_message(
        &ack(
            MavCmd::MAV_CMD_MISSION_START,
            MavResult::MAV_RESULT_ACCEPTED,
        ),
        clock.at(40),
    );
    assert!(commands(&a).is_empty());
    assert!(notes(&a).contains(&"mission started".to_string()));
    assert!(done(a).is_none(), "the watch goes on");
}

#[test]
fn arm_refuses_a_vehicle_that_is_armed_or_in_the_air_or_silent_about_its_position() {
    let (clock, mut w) = watch(arming());
    w.on_message(&position(1000, 0.0), clock.at(0));
    let e = done(w.on_message(&heartbeat(mode::copter::LOITER, true), clock.at(1)));
    assert!(
        matches!(&e, Some(Err(LinkError::WillNotArm { why })) if why.contains("already armed")),
        "{e:?}"
    );

    let (clock, mut w) = watch(arming());
    w.on_message(&heartbeat(0, false), clock.at(0));
    let e = done(w.on_message(&position(1000, 12.0), clock.at(1)));
    assert!(
        matches!(&e, Some(Err(LinkError::WillNotArm { why })) if why.contains("12.0 m above home")),
        "{e:?}"
    );

    let (clock, mut w) = watch(arming());
    w.on_message(&heartbeat(0, false), clock.at(0));
    assert_eq!(w.deadline(), Some(clock.at(5000)), "the link timeout first");
    for t in (1..8).map(|k| k * 4000) {
        assert!(done(w.on_message(&heartbeat(0, false), clock.at(t))).is_none());
    }
    assert_eq!(w.deadline(), Some(clock.at(30_000)), "arm_wait: 30 s");
    let e = done(w.on_tick(clock.at(30_000)));
    assert!(
        matches!(&e, Some(Err(LinkError::WillNotArm { why })) if why.contains("GLOBAL_POSITION_INT")),
        "{e:?}"
    );
}

#[test]
fn a_refused_arm_is_asked_again_and_its_reason_named_when_it_stays_refused() {
    let (clock, mut w) = watch(WatchOptions {
        arm_wait: Duration::from_secs(7),
        ..arming()
    });
    w.on_message(&heartbeat(0, false), clock.at(0));
    w.on_message(&position(1000, 0.0), clock.at(0));
    w.on_message(
        &ack(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED),
        clock.at(10),
    );
    let mut arms = vec![10];
    let mut t = 10;
    let error = loop {
        w.on_message(&text("PreArm: Need Position Estimate"), clock.at(t + 5));
        let a = w.on_message(
            &ack(
                MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                MavResult::MAV_RESULT_FAILED,
            ),
            clock.at(t + 10),
        );
        let said = notes(&a);
        if let Some(r) = done(a) {
            break r.unwrap_err();
        }
        assert!(said[0].contains("Need Position Estimate"), "{said:?}");
        let at = w.deadline().unwrap();
        assert_eq!(at, clock.at(t + 10) + ARM_RETRY);
        t = (at - clock.at(0)).as_millis() as u64;
        let a = w.on_tick(clock.at(t));
        assert_eq!(
            commands(&a),
            [(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, 1.0, 0.0, 0)]
        );
        arms.push(t);
    };
    // Each refusal 10 ms after its ARM; another ARM while it can go before arm_wait (7 s)
    // has passed since the sequence began (at 0).
    assert_eq!(
        arms,
        [10, 2020, 4030, 6040],
        "every ARM_RETRY within arm_wait"
    );
    let message = error.to_string();
    assert!(
        message.contains("refused to arm") && message.contains("Need Position Estimate"),
        "{message}"
    );
}

#[test]
fn a_lost_command_goes_again_with_a_new_confirmation_then_times_out() {
    let (clock, mut w) = watch(arming());
    w.on_message(&heartbeat(0, false), clock.at(0));
    w.on_message(&position(1000, 0.0), clock.at(0));
    let mut confirmations = Vec::new();
    let mut t = 0;
    let e = loop {
        // Heartbeats keep the link alive while the command goes unanswered.
        w.on_message(&heartbeat(0, false), clock.at(t));
        t = (w.deadline().unwrap() - clock.at(0)).as_millis() as u64;
        let a = w.on_tick(clock.at(t));
        confirmations.extend(commands(&a).into_iter().map(|c| c.3));
        if let Some(r) = done(a) {
            break r.unwrap_err();
        }
    };
    assert_eq!(
        confirmations,
        [1, 2, 3],
        "each resend counts up (timing: 3 retries)"
    );
    assert!(matches!(e, LinkError::Timeout { .. }), "{e}");
}

#[test]
fn a_silent_link_ends_the_recording_and_keeps_the_track() {
    let (clock, mut w) = watch(WatchOptions::default());
    w.on_message(&heartbeat(mode::copter::AUTO, true), clock.at(0));
    w.on_message(&position(1000, 20.0), clock.at(100));
    w.on_message(&position(1200, 22.0), clock.at(300));
    assert_eq!(w.deadline(), Some(clock.at(5300)));
    assert!(done(w.on_tick(clock.at(5299))).is_none());
    let flight = done(w.on_tick(clock.at(5300))).unwrap().unwrap();
    assert!(
        matches!(flight.ending, Ending::LinkLost { silent_s } if (silent_s - 5.0).abs() < 1e-9)
    );
    assert_eq!(flight.track.len(), 2);
    assert!(w.deadline().is_none(), "over");
}

#[test]
fn until_item_and_an_interrupt_end_the_recording_with_what_was_recorded() {
    let (clock, mut w) = watch(WatchOptions {
        until_item: Some(4),
        ..WatchOptions::default()
    });
    w.on_message(&heartbeat(mode::copter::AUTO, true), clock.at(0));
    w.on_message(&position(1000, 20.0), clock.at(1));
    assert!(done(w.on_message(&reached(3), clock.at(2))).is_none());
    let flight = done(w.on_message(&reached(4), clock.at(3)))
        .unwrap()
        .unwrap();
    assert_eq!(flight.ending, Ending::ReachedItem { seq: 4 });

    let (clock, mut w) = watch(WatchOptions::default());
    w.on_message(&position(1000, 20.0), clock.at(1));
    let flight = done(w.on_interrupt(clock.at(2))).unwrap().unwrap();
    assert_eq!(flight.ending, Ending::Interrupted);
    assert_eq!(flight.track.len(), 1);
}

#[test]
fn a_mode_change_by_someone_else_is_noted_and_the_recording_goes_on() {
    let (clock, mut w) = watch(WatchOptions::default());
    w.on_message(&heartbeat(mode::copter::AUTO, true), clock.at(0));
    w.on_message(&position(1000, 20.0), clock.at(1));
    let a = w.on_message(&heartbeat(mode::copter::LOITER, true), clock.at(2));
    assert_eq!(notes(&a), ["mode LOITER"]);
    assert!(done(a).is_none());
    w.on_message(&position(1200, 20.0), clock.at(3));
    w.on_message(&heartbeat(mode::copter::AUTO, true), clock.at(4));
    let flight = done(w.on_interrupt(clock.at(5))).unwrap().unwrap();
    assert_eq!(flight.track.len(), 2);
    let loiter = flight
        .events
        .iter()
        .find(|e| matches!(&e.kind, EventKind::Mode { name, .. } if name == "LOITER"))
        .unwrap();
    assert_eq!(loiter.t_s, Some(1.0));
}

#[test]
fn a_vehicle_that_climbs_or_is_armed_by_someone_else_before_the_arm_is_not_armed() {
    let (clock, mut w) = watch(arming());
    w.on_message(&heartbeat(0, false), clock.at(0));
    w.on_message(&position(1000, 0.0), clock.at(0));
    // GUIDED went; before its ACK the vehicle reports itself 5 m up.
    w.on_message(&position(1200, 5.0), clock.at(10));
    let a = w.on_message(
        &ack(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED),
        clock.at(20),
    );
    assert!(commands(&a).is_empty(), "no ARM: {a:?}");
    let e = done(a);
    assert!(
        matches!(&e, Some(Err(LinkError::WillNotArm { why })) if why.contains("5.0 m above home")),
        "{e:?}"
    );

    let (clock, mut w) = watch(arming());
    w.on_message(&heartbeat(0, false), clock.at(0));
    w.on_message(&position(1000, 0.0), clock.at(0));
    w.on_message(&heartbeat(mode::copter::GUIDED, true), clock.at(10));
    let e = done(w.on_message(
        &ack(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED),
        clock.at(20),
    ));
    assert!(
        matches!(&e, Some(Err(LinkError::WillNotArm { why })) if why.contains("already armed")),
        "{e:?}"
    );
}

#[test]
fn a_vehicle_whose_clock_goes_back_restarted_and_the_recording_ends() {
    let (clock, mut w) = watch(WatchOptions::default());
    w.on_message(&heartbeat(mode::copter::AUTO, true), clock.at(0));
    w.on_message(&position(60_000, 40.0), clock.at(1));
    // Late by 9 s of vehicle time: an old packet, dropped, the recording goes on.
    assert!(done(w.on_message(&position(51_000, 40.0), clock.at(2))).is_none());
    // 55 s back: the vehicle booted again.
    let a = w.on_message(&position(5_000, 0.0), clock.at(3));
    assert!(notes(&a)[0].contains("it restarted"), "{a:?}");
    let flight = done(a).unwrap().unwrap();
    assert_eq!(
        flight.ending,
        Ending::Restarted {
            last_s: 60.0,
            now_s: 5.0
        }
    );
    assert_eq!(flight.track.len(), 1);
}
