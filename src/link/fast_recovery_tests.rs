//! The upload's fast recovery with a fake clock: a probe when the next request is overdue,
//! the item after it when ArduPilot answers the probe INVALID_SEQUENCE, and the cases where
//! the guess is wrong or there is nothing to guess.

use mavlink::dialects::common::MavMissionResult as R;

use super::tests::{ask, upload};
use super::*;
use crate::link::testkit::*;

#[test]
fn a_lost_request_costs_one_timeout_not_the_vehicles_timer() {
    let (clock, mut up) = started(upload(6));
    ask(&mut up, 0..4, clock.at(10));
    // The request for item 4 is lost: one timeout later item 3 goes again (the probe) ...
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![3]);
    // ... ArduPilot had it and answers INVALID_SEQUENCE: item 4 goes at once, unasked.
    let a = up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(111));
    assert_eq!(items_sent(&a), vec![4]);
    // The vehicle took item 4 and asks for 5: no request for 4 was ever seen.
    assert_eq!(
        items_sent(&up.on_message(&request_int(5), clock.at(112))),
        vec![5]
    );
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(113)));
    assert_eq!(stats.fast_recoveries, 1);
    assert_eq!(stats.invalid_sequence_acks, 1);
    assert_eq!(stats.timeouts, 1);
    assert_eq!(stats.item_sends, 7, "0..=5 once, 3 twice");
}

#[test]
fn a_lost_item_is_delivered_by_the_probe_itself() {
    let (clock, mut up) = started(upload(5));
    ask(&mut up, 0..3, clock.at(10));
    // Item 2 was lost on the way: the probe delivers it and the vehicle asks for 3.
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![2]);
    assert_eq!(
        items_sent(&up.on_message(&request_int(3), clock.at(111))),
        vec![3]
    );
    // A stale INVALID_SEQUENCE now is no answer to a probe: nothing goes unasked.
    assert!(
        items_sent(&up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(112))).is_empty()
    );
    ask(&mut up, 4..5, clock.at(113));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(114)));
    assert_eq!(stats.fast_recoveries, 0);
}

#[test]
fn one_probe_recovers_at_most_one_item() {
    let (clock, mut up) = started(upload(8));
    ask(&mut up, 0..3, clock.at(10));
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![2]);
    // The probe's INVALID_SEQUENCE and a duplicate's: only the first sends item 3.
    let a = up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(111));
    assert_eq!(items_sent(&a), vec![3]);
    let b = up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(112));
    assert!(
        items_sent(&b).is_empty(),
        "no item 4 on a second INVALID_SEQUENCE"
    );
    ask(&mut up, 4..8, clock.at(120));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(121)));
    assert_eq!(stats.fast_recoveries, 1);
}

#[test]
fn a_wrong_guess_costs_the_vehicle_one_invalid_sequence_and_nothing_else() {
    let (clock, mut up) = started(upload(6));
    ask(&mut up, 0..3, clock.at(10));
    // Item 2 was lost *and* a late INVALID_SEQUENCE (an old duplicate's) arrives after the
    // probe: mavplan guesses item 3, which the vehicle (still wanting 2 until the probe lands)
    // refuses with INVALID_SEQUENCE; the probe lands, the vehicle asks for 3, and it goes again.
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![2]);
    assert_eq!(
        items_sent(&up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(111))),
        vec![3]
    );
    assert!(
        items_sent(&up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(112))).is_empty()
    );
    assert_eq!(
        items_sent(&up.on_message(&request_int(3), clock.at(113))),
        vec![3]
    );
    ask(&mut up, 4..6, clock.at(114));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(115)));
    assert_eq!(stats.fast_recoveries, 1);
    assert_eq!(stats.item_sends, 8, "0..=5, the probe of 2, and 3 twice");
}

#[test]
fn probing_the_last_item_recovers_nothing_and_waits_for_the_ack() {
    let (clock, mut up) = started(upload(4));
    ask(&mut up, 0..4, clock.at(10));
    // The ACK was lost: the probe of item 3 is the last item again; INVALID_SEQUENCE has no
    // next item to point at.
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![3]);
    assert!(
        items_sent(&up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(111))).is_empty()
    );
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(112)));
    assert_eq!(stats.fast_recoveries, 0);
}

#[test]
fn a_vehicle_that_ignores_the_probe_is_probed_again_until_it_asks() {
    // PX4 ignores an unexpected item silently: probes go on the timer (fixed here) until the
    // vehicle's own re-request arrives.
    let (clock, mut up) = started(upload(5));
    ask(&mut up, 0..3, clock.at(10));
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![2]);
    assert_eq!(items_sent(&up.on_tick(clock.at(210))), vec![2]);
    assert_eq!(
        items_sent(&up.on_message(&request_int(3), clock.at(260))),
        vec![3]
    );
    ask(&mut up, 4..5, clock.at(261));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(262)));
    assert_eq!(stats.timeouts, 2);
    assert_eq!(stats.fast_recoveries, 0);
}

#[test]
fn an_accepted_after_a_fast_recovery_of_the_last_item_is_complete() {
    let (clock, mut up) = started(upload(4));
    ask(&mut up, 0..3, clock.at(10));
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![2]);
    // The request for the last item was lost; it goes unasked, and ACCEPTED follows.
    assert_eq!(
        items_sent(&up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(111))),
        vec![3]
    );
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(112)));
    assert_eq!(stats.fast_recoveries, 1);
}

#[test]
fn after_a_fast_recovery_the_probe_is_the_item_sent_unasked() {
    // Item 3 went unasked and the vehicle fell silent: it is the newest item, so the next probe
    // sends it again (lost, it is delivered; taken, its INVALID_SEQUENCE recovers item 4).
    let (clock, mut up) = started(upload(6));
    ask(&mut up, 0..3, clock.at(10));
    assert_eq!(items_sent(&up.on_tick(clock.at(110))), vec![2]);
    let a = up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(111));
    assert_eq!(items_sent(&a), vec![3]);
    assert_eq!(items_sent(&up.on_tick(clock.at(211))), vec![3]);
    let b = up.on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(212));
    assert_eq!(items_sent(&b), vec![4]);
    ask(&mut up, 5..6, clock.at(213));
    let stats = succeeded(up.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(214)));
    assert_eq!(stats.fast_recoveries, 2);
}

#[test]
fn the_adaptive_timer_probes_at_the_link_round_trip() {
    // 20 ms round trips: after a few clean exchanges the probe goes ~20–40 ms after the last
    // item, not at the 1500 ms ceiling nor the vehicle's 1 s timer.
    let clock = Clock::new();
    let mut up = Upload::new(&mission(40), VEHICLE, adaptive()).unwrap();
    up.start(clock.at(0));
    let mut t = 20;
    for seq in 0..30u16 {
        up.on_message(&request_int(seq), clock.at(t));
        t += 20;
    }
    let last = t - 20;
    let wait = up.deadline().unwrap() - clock.at(last);
    assert!(
        wait >= std::time::Duration::from_millis(20)
            && wait <= std::time::Duration::from_millis(60),
        "{wait:?}"
    );
}
