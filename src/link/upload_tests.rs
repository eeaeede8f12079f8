//! Unit tests of the upload state machine, with a fake clock: every fault that docs/mavlink.md
//! lists for the mission protocol and ArduPilot.

// MISSION_REQUEST and MISSION_ITEM are deprecated, but vehicles still send them (ArduPilot does).
#![allow(deprecated)]

use std::time::Instant;

use mavlink::dialects::common::{MavMessage, MavMissionResult as R, MavMissionType};

use super::*;
use crate::link::testkit::*;

/// An upload of [`mission`]`(n)` with the fixed test timer.
pub(super) fn upload(n: usize) -> Upload {
    Upload::new(&mission(n), VEHICLE, timing()).unwrap()
}

/// The vehicle asks for each of `seqs` in turn, all at `at`.
pub(super) fn ask(up: &mut Upload, seqs: impl IntoIterator<Item = u16>, at: Instant) {
    for seq in seqs {
        up.on_message(&request_int(seq), at);
    }
}

/// The COUNT sent by `start`.
fn counted(actions: &[Action<UploadStats>]) -> Option<u16> {
    sent(actions).into_iter().find_map(|m| match m {
        MavMessage::MISSION_COUNT(c) => Some(c.count),
        _ => None,
    })
}

#[test]
fn clean_upload_answers_every_request_and_ends_on_accepted() {
    let clock = Clock::new();
    let m = mission(10);
    let mut up = Upload::new(&m, VEHICLE, timing()).unwrap();
    let a = up.start(clock.at(0));
    assert_eq!(counted(&a), Some(10));
    for seq in 0..10u16 {
        let a = up.on_message(&request_int(seq), clock.at(1 + u64::from(seq)));
        assert_eq!(items_sent(&a), vec![seq]);
        let sent_item = match sent(&a)[0] {
            MavMessage::MISSION_ITEM_INT(i) => i.clone(),
            _ => unreachable!(),
        };
        let want = &m.items[usize::from(seq)];
        assert_eq!((sent_item.x, sent_item.y), (want.lat_e7, want.lon_e7));
        assert_eq!(sent_item.command as u16, want.command);
        assert_eq!(
            (sent_item.target_system, sent_item.target_component),
            VEHICLE
        );
        assert!(a.iter().any(
            |x| matches!(x, Action::Progress { done, total: 10 } if *done == usize::from(seq) + 1)
        ));
    }
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(20)));
    assert_eq!(
        stats,
        UploadStats {
            count_sends: 1,
            item_sends: 10,
            ..UploadStats::default()
        }
    );
    assert!(up.deadline().is_none());
    assert!(up.on_message(&request_int(3), clock.at(21)).is_empty());
    assert!(up.on_tick(clock.at(10_000)).is_empty());
}

#[test]
fn lost_count_is_resent_until_the_first_request() {
    let (clock, mut up) = started(upload(5));
    assert!(
        up.on_tick(clock.at(99)).is_empty(),
        "no resend before the timeout"
    );
    assert_eq!(counted(&up.on_tick(clock.at(100))), Some(5));
    assert_eq!(counted(&up.on_tick(clock.at(200))), Some(5));
    assert_eq!(
        items_sent(&up.on_message(&request_int(0), clock.at(250))),
        vec![0]
    );
    // Once asked, the timeout resends the item, never COUNT again.
    let a = up.on_tick(clock.at(350));
    assert_eq!(counted(&a), None);
    assert_eq!(items_sent(&a), vec![0]);
    ask(&mut up, 1..5, clock.at(400));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(401)));
    assert_eq!(stats.count_sends, 3);
    assert_eq!(stats.timeouts, 3);
}

#[test]
fn invalid_sequence_without_a_probe_is_ridden_out() {
    let (clock, mut up) = started(upload(6));
    ask(&mut up, 0..4, clock.at(10));
    // A duplicate of item 2 crossed the request for 3: ArduPilot answers INVALID_SEQUENCE.
    // Nothing was probed, so nothing is sent unasked.
    assert!(up
        .on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(11))
        .is_empty());
    ask(&mut up, 4..6, clock.at(20));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(21)));
    assert_eq!(stats.invalid_sequence_acks, 1);
    assert_eq!(stats.fast_recoveries, 0);
    assert_eq!(stats.item_sends, 6);
}

#[test]
fn lost_item_is_sent_again_on_the_repeated_request() {
    let (clock, mut up) = started(upload(4));
    up.on_message(&request_int(0), clock.at(1));
    up.on_message(&request_int(1), clock.at(2));
    // Item 1 was lost; the vehicle asks again after its own timeout.
    assert_eq!(
        items_sent(&up.on_message(&request_int(1), clock.at(60))),
        vec![1]
    );
    up.on_message(&request_int(2), clock.at(61));
    up.on_message(&request_int(3), clock.at(62));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(63)));
    assert_eq!(stats.duplicate_requests, 1);
    assert_eq!(stats.item_sends, 5);
}

#[test]
fn duplicated_request_is_answered_twice_but_counts_once() {
    let (clock, mut up) = started(upload(4));
    up.on_message(&request_int(0), clock.at(1));
    let a = up.on_message(&request_int(1), clock.at(2));
    assert!(a
        .iter()
        .any(|x| matches!(x, Action::Progress { done: 2, .. })));
    let b = up.on_message(&request_int(1), clock.at(2));
    assert_eq!(items_sent(&b), vec![1]);
    assert!(!b.iter().any(|x| matches!(x, Action::Progress { .. })));
}

#[test]
fn out_of_order_requests_are_answered_and_complete_the_upload() {
    let (clock, mut up) = started(upload(6));
    for seq in [0, 2, 1, 4, 3, 5] {
        assert_eq!(
            items_sent(&up.on_message(&request_int(seq), clock.at(5))),
            vec![seq]
        );
    }
    assert!(ended(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(6))).is_ok());
}

#[test]
fn legacy_mission_request_is_answered_like_the_int_one() {
    let (clock, mut up) = started(upload(4));
    for seq in 0..4 {
        let a = up.on_message(&request_legacy(seq), clock.at(1));
        assert!(matches!(sent(&a)[..], [MavMessage::MISSION_ITEM_INT(i)] if i.seq == seq));
    }
    assert!(ended(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(2))).is_ok());
}

#[test]
fn nack_names_the_item_and_the_result_and_warns_of_a_partial_mission() {
    let (clock, mut up) = started(upload(10));
    ask(&mut up, 0..=5, clock.at(1));
    let err = failed(up.on_message(&ack(R::MAV_MISSION_UNSUPPORTED_FRAME), clock.at(2)));
    match err.cause() {
        LinkError::Rejected { seq, result, .. } => {
            assert_eq!(*seq, Some(5));
            assert_eq!(*result, R::MAV_MISSION_UNSUPPORTED_FRAME);
        }
        other => panic!("wrong cause: {other:?}"),
    }
    let text = err.to_string();
    assert!(text.contains("item 5"), "{text}");
    assert!(text.contains("MAV_MISSION_UNSUPPORTED_FRAME"), "{text}");
    assert!(text.contains("partial"), "{text}");
    assert!(text.contains("6 of 10"), "{text}");
    assert!(up.deadline().is_none());
}

#[test]
fn request_beyond_the_count_is_a_protocol_error_and_cancels() {
    let (clock, mut up) = started(upload(5));
    up.on_message(&request_int(0), clock.at(1));
    let a = up.on_message(&request_int(5), clock.at(2));
    assert!(items_sent(&a).is_empty());
    assert!(acks_sent(&a, R::MAV_MISSION_OPERATION_CANCELLED));
    let err = failed(a);
    assert!(matches!(err.cause(), LinkError::Protocol { .. }));
    assert!(err.to_string().contains("item 5"), "{err}");
}

#[test]
fn accepted_before_every_item_was_asked_for_is_an_error() {
    let (clock, mut up) = started(upload(10));
    ask(&mut up, 0..3, clock.at(1));
    let err = failed(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(2)));
    let text = err.to_string();
    assert!(matches!(err.cause(), LinkError::Protocol { .. }));
    assert!(
        text.contains("3 of 10") && text.contains("item 3"),
        "{text}"
    );

    // Even right after MISSION_COUNT.
    let (clock, mut up) = started(upload(4));
    assert!(ended(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(1))).is_err());
}

#[test]
fn silent_vehicle_fails_after_retries_plus_one_timeouts() {
    let (clock, mut up) = started(upload(5));
    let mut counts = 1;
    let end = tick_until_done(&mut up, &clock, (0..=1000).step_by(10), |a| {
        counts += counted(a).map_or(0, |_| 1);
    });
    let (t, r) = end.expect("the upload must give up");
    // 3 retries of 100 ms: COUNT goes 4 times, the error comes at 400 ms.
    assert_eq!((t, counts), (400, 4));
    let text = r.unwrap_err().to_string();
    assert!(
        text.contains("timed out") && text.contains("partial"),
        "{text}"
    );
    assert!(text.contains("4 tries"), "{text}");
}

#[test]
fn vehicle_silent_mid_way_fails_within_the_bound_of_the_last_progress() {
    let (clock, mut up) = started(upload(8));
    for seq in 0..3 {
        up.on_message(&request_int(seq), clock.at(1000 + u64::from(seq)));
    }
    // Last progress at 1002 ms; give-up exactly (3 + 1) × 100 ms later.
    let mut resends = Vec::new();
    let end = tick_until_done(&mut up, &clock, 1003..2000, |a| {
        resends.extend(items_sent(a));
    });
    let (t, r) = end.unwrap();
    assert_eq!(t, 1402);
    assert_eq!(resends, vec![2, 2, 2]);
    let err = r.unwrap_err();
    assert!(matches!(err.cause(), LinkError::Timeout { .. }));
    let text = err.to_string();
    assert!(
        text.contains("item 3") && text.contains("partial") && text.contains("3 of 8"),
        "{text}"
    );
}

#[test]
fn a_vehicle_repeating_one_request_forever_still_ends() {
    let (clock, mut up) = started(upload(5));
    let mut t = 0;
    let result = loop {
        t += 25;
        assert!(t < 10_000, "never ended");
        let a = up.on_message(&request_int(0), clock.at(t));
        if let Some(r) = done(a) {
            break r;
        }
        if let Some(r) = done(up.on_tick(clock.at(t))) {
            break r;
        }
    };
    assert!(result.is_err());
    assert!(t <= 425, "ended at {t} ms");
}

#[test]
fn request_for_another_mission_type_is_refused() {
    let (clock, mut up) = started(upload(5));
    let fence = request_of(0, MavMissionType::MAV_MISSION_TYPE_FENCE);
    let err = failed(up.on_message(&fence, clock.at(1)));
    assert!(err.to_string().contains("FENCE"), "{err}");
}

#[test]
fn unrelated_messages_change_nothing() {
    let (clock, mut up) = started(upload(5));
    let before = up.deadline();
    assert!(up
        .on_message(&crate::link::wire::heartbeat(), clock.at(50))
        .is_empty());
    assert!(up.on_message(&count(3), clock.at(50)).is_empty());
    assert_eq!(up.deadline(), before);
}

#[test]
fn items_outside_the_common_dialect_are_refused_before_sending() {
    let mut m = mission(5);
    m.items[3].command = 42_424;
    let err = Upload::new(&m, VEHICLE, timing()).unwrap_err();
    assert!(matches!(err, LinkError::BadMission { seq: 3, .. }));
    assert!(err.to_string().contains("42424"));
}

#[test]
fn a_late_error_for_a_probe_is_overtaken_by_the_accepted_it_crossed() {
    // Item 2 was probed just before its request came; the probe reached the vehicle after the
    // upload ended, and its ERROR overtook the ACCEPTED.
    let (clock, mut up) = started(upload(4));
    ask(&mut up, 0..3, clock.at(1));
    assert_eq!(items_sent(&up.on_tick(clock.at(101))), vec![2]);
    ask(&mut up, 3..4, clock.at(102));
    assert!(up
        .on_message(&ack(R::MAV_MISSION_ERROR), clock.at(103))
        .is_empty());
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(104)));
    assert_eq!(stats.timeouts, 1);
}

#[test]
fn lost_final_ack_resends_the_last_item_and_takes_a_repeated_accepted() {
    let (clock, mut up) = started(upload(4));
    ask(&mut up, 0..4, clock.at(1));
    assert_eq!(items_sent(&up.on_tick(clock.at(101))), vec![3]);
    assert!(ended(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(102))).is_ok());
}

#[test]
fn error_for_a_repeated_last_item_is_unconfirmed_not_refused() {
    let (clock, mut up) = started(upload(4));
    ask(&mut up, 0..4, clock.at(1));
    up.on_tick(clock.at(101));
    // ArduPilot answers an item after the upload is over with ERROR: held until the next
    // deadline (an ACCEPTED may still come), then unconfirmed.
    assert!(up
        .on_message(&ack(R::MAV_MISSION_ERROR), clock.at(102))
        .is_empty());
    let err = failed(up.on_tick(clock.at(201)));
    assert!(matches!(
        err.cause(),
        LinkError::Unconfirmed {
            result: R::MAV_MISSION_ERROR
        }
    ));
    assert!(err.upload_may_be_complete());
    assert!(err.to_string().contains("read the mission back"), "{err}");

    // The same ERROR for the last item's first send is a refusal of that item.
    let (clock, mut up) = started(upload(4));
    ask(&mut up, 0..4, clock.at(1));
    let err = failed(up.on_message(&ack(R::MAV_MISSION_ERROR), clock.at(2)));
    assert!(matches!(
        err.cause(),
        LinkError::Rejected { seq: Some(3), .. }
    ));
    assert!(!err.upload_may_be_complete());
}

#[test]
fn timeout_after_every_item_may_be_complete_but_mid_way_is_not() {
    let (clock, mut up) = started(upload(4));
    ask(&mut up, 0..4, clock.at(1));
    let (_, r) = tick_until_done(&mut up, &clock, 2..1000, |_| {}).unwrap();
    let err = r.unwrap_err();
    assert!(err.upload_may_be_complete());
    assert!(
        err.to_string().contains("MISSION_ACK after the last item"),
        "{err}"
    );

    let (clock, mut up) = started(upload(4));
    up.on_message(&request_int(0), clock.at(1));
    let (_, r) = tick_until_done(&mut up, &clock, 2..1000, |_| {}).unwrap();
    assert!(!r.unwrap_err().upload_may_be_complete());
}

#[test]
fn a_refused_count_says_the_mission_is_unchanged_but_a_cancel_says_partial() {
    for result in [
        R::MAV_MISSION_NO_SPACE,
        R::MAV_MISSION_DENIED,
        R::MAV_MISSION_UNSUPPORTED,
    ] {
        let (clock, mut up) = started(upload(10));
        let err = failed(up.on_message(&ack(result), clock.at(1)));
        assert!(matches!(err, LinkError::CountRefused { .. }), "{err:?}");
        assert!(
            matches!(err.cause(), LinkError::Rejected { seq: None, result: r, .. } if *r == result)
        );
        let text = err.to_string();
        assert!(text.contains(&format!("{result:?}")), "{text}");
        assert!(
            text.contains("unchanged") && !text.contains("partial"),
            "{text}"
        );
    }
    // OPERATION_CANCELLED comes from ArduPilot's upload timeout, after a COUNT that truncated.
    let (clock, mut up) = started(upload(10));
    let err = failed(up.on_message(&ack(R::MAV_MISSION_OPERATION_CANCELLED), clock.at(1)));
    assert!(err.to_string().contains("partial"), "{err}");
    // A refusal after the first request (storage full mid-way) leaves a partial mission.
    let (clock, mut up) = started(upload(10));
    up.on_message(&request_int(0), clock.at(1));
    let err = failed(up.on_message(&ack(R::MAV_MISSION_NO_SPACE), clock.at(2)));
    assert!(matches!(err, LinkError::UploadIncomplete { .. }), "{err:?}");
    assert!(err.to_string().contains("partial"), "{err}");
}
