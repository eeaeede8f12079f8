//! Unit tests of the download state machine: losses, duplicates, and hostile vehicles.

// MISSION_REQUEST and MISSION_ITEM are deprecated, but vehicles still send them (ArduPilot does).
#![allow(deprecated)]

use std::time::Instant;

use mavlink::dialects::common::{
    MavMessage, MavMissionResult as R, MavMissionType, MISSION_ITEM_DATA,
};

use super::*;
use crate::link::testkit::*;

fn download() -> Download {
    Download::new(VEHICLE, Vehicle::Copter, timing(), DEFAULT_MAX_ITEMS)
}

/// A download started at 0 ms and told at 1 ms that the mission has `n` items.
fn listed(n: u16) -> (Clock, Download) {
    let (clock, mut dl) = started(download());
    dl.on_message(&count(n), clock.at(1));
    (clock, dl)
}

/// The vehicle sends each of `seqs` of `m` in turn, all at `at`.
fn send_items(dl: &mut Download, m: &Mission, seqs: impl IntoIterator<Item = u16>, at: Instant) {
    for seq in seqs {
        dl.on_message(&item(m, seq), at);
    }
}

fn list_sent(actions: &[Action<Mission>]) -> bool {
    sent(actions)
        .into_iter()
        .any(|m| matches!(m, MavMessage::MISSION_REQUEST_LIST(l) if (l.target_system, l.target_component) == VEHICLE))
}

fn with_item(
    m: &Mission,
    seq: u16,
    edit: impl FnOnce(&mut mavlink::dialects::common::MISSION_ITEM_INT_DATA),
) -> MavMessage {
    match item(m, seq) {
        MavMessage::MISSION_ITEM_INT(mut i) => {
            edit(&mut i);
            MavMessage::MISSION_ITEM_INT(i)
        }
        _ => unreachable!(),
    }
}

#[test]
fn clean_download_reads_every_item_and_acks() {
    let clock = Clock::new();
    let m = mission(6);
    let mut dl = download();
    assert!(list_sent(&dl.start(clock.at(0))));
    assert_eq!(
        requests_sent(&dl.on_message(&count(6), clock.at(1))),
        vec![0]
    );
    for seq in 0..5u16 {
        let a = dl.on_message(&item(&m, seq), clock.at(2));
        assert_eq!(requests_sent(&a), vec![seq + 1]);
    }
    let a = dl.on_message(&item(&m, 5), clock.at(3));
    assert!(acks_sent(&a, R::MAV_MISSION_ACCEPTED));
    let got = succeeded(a);
    assert!(same_mission(&got, &m), "{got:?}");
    assert!(dl.deadline().is_none());
}

#[test]
fn lost_list_request_is_resent_and_a_repeated_count_is_harmless() {
    let m = mission(4);
    let (clock, mut dl) = started(download());
    assert!(list_sent(&dl.on_tick(clock.at(100))));
    assert!(list_sent(&dl.on_tick(clock.at(200))));
    dl.on_message(&count(4), clock.at(210));
    // The answer to the first REQUEST_LIST arrives late: same count, ignored.
    assert!(dl.on_message(&count(4), clock.at(211)).is_empty());
    send_items(&mut dl, &m, 0..4, clock.at(220));
    assert_eq!(dl.stats().list_sends, 3);
    assert!(dl.deadline().is_none());
}

#[test]
fn lost_item_is_requested_again_and_duplicates_are_dropped() {
    let m = mission(5);
    let (clock, mut dl) = listed(5);
    dl.on_message(&item(&m, 0), clock.at(2));
    dl.on_message(&item(&m, 1), clock.at(3));
    // The item 0 duplicate changes nothing.
    assert!(dl.on_message(&item(&m, 0), clock.at(4)).is_empty());
    // Item 2 is lost: the request goes again after the timeout, and again.
    assert!(
        dl.on_tick(clock.at(102)).is_empty(),
        "not before the timeout"
    );
    assert_eq!(requests_sent(&dl.on_tick(clock.at(103))), vec![2]);
    assert_eq!(requests_sent(&dl.on_tick(clock.at(203))), vec![2]);
    dl.on_message(&item(&m, 2), clock.at(210));
    dl.on_message(&item(&m, 2), clock.at(211));
    dl.on_message(&item(&m, 3), clock.at(212));
    let got = succeeded(dl.on_message(&item(&m, 4), clock.at(213)));
    assert!(same_mission(&got, &m), "{got:?}");
    assert_eq!(dl.stats().duplicate_items, 2);
    assert_eq!(dl.stats().request_sends, 7);
}

#[test]
fn an_item_never_asked_for_is_dropped() {
    let m = mission(4);
    let (clock, mut dl) = listed(4);
    assert!(dl.on_message(&item(&m, 2), clock.at(2)).is_empty());
    assert_eq!(
        requests_sent(&dl.on_message(&item(&m, 0), clock.at(3))),
        vec![1]
    );
    assert_eq!(dl.stats().stray_items, 1);
}

#[test]
fn legacy_mission_item_is_accepted() {
    let (clock, mut dl) = listed(1);
    let legacy = MavMessage::MISSION_ITEM(MISSION_ITEM_DATA {
        x: 47.5,
        y: 8.25,
        z: 12.0,
        seq: 0,
        ..MISSION_ITEM_DATA::DEFAULT
    });
    let got = succeeded(dl.on_message(&legacy, clock.at(2)));
    assert_eq!(
        (got.items[0].lat_e7, got.items[0].lon_e7),
        (475_000_000, 82_500_000)
    );
}

#[test]
fn empty_mission_is_acked_at_once() {
    let (clock, mut dl) = started(download());
    let a = dl.on_message(&count(0), clock.at(1));
    assert!(acks_sent(&a, R::MAV_MISSION_ACCEPTED));
    assert!(succeeded(a).items.is_empty());
}

#[test]
fn hostile_count_is_refused_without_allocating() {
    let (clock, mut dl) = started(download());
    let a = dl.on_message(&count(65_535), clock.at(1));
    assert!(acks_sent(&a, R::MAV_MISSION_OPERATION_CANCELLED));
    let err = failed(a);
    assert!(matches!(
        err,
        LinkError::TooManyItems {
            count: 65_535,
            max: DEFAULT_MAX_ITEMS
        }
    ));
    assert!(err.to_string().contains("65535"));

    // Allowed by the limit, it still reserves only a little and grows as items arrive.
    let mut dl = Download::new(VEHICLE, Vehicle::Copter, timing(), usize::from(u16::MAX));
    dl.start(clock.at(0));
    dl.on_message(&count(65_535), clock.at(1));
    assert!(dl.items.capacity() <= RESERVE);
}

#[test]
fn item_beyond_the_count_is_rejected() {
    let m = mission(8);
    let (clock, mut dl) = listed(5);
    let err = failed(dl.on_message(&item(&m, 7), clock.at(2)));
    assert!(matches!(err, LinkError::BadItem { seq: 7, .. }));
    assert!(err.to_string().contains("beyond"), "{err}");
}

#[test]
fn item_of_another_mission_type_is_rejected() {
    let m = mission(4);
    let (clock, mut dl) = listed(4);
    let fence = with_item(&m, 0, |i| {
        i.mission_type = MavMissionType::MAV_MISSION_TYPE_FENCE
    });
    let err = failed(dl.on_message(&fence, clock.at(2)));
    assert!(matches!(err, LinkError::BadItem { seq: 0, .. }));
    assert!(err.to_string().contains("FENCE"), "{err}");
}

#[test]
fn item_with_nan_position_is_rejected() {
    let m = mission(4);
    let (clock, mut dl) = listed(4);
    dl.on_message(&item(&m, 0), clock.at(2));
    let nan = with_item(&m, 1, |i| i.z = f32::NAN);
    let err = failed(dl.on_message(&nan, clock.at(3)));
    assert!(matches!(err, LinkError::BadItem { seq: 1, .. }));
    assert!(err.to_string().contains("NaN"), "{err}");

    let (clock, mut dl) = listed(1);
    let legacy = MavMessage::MISSION_ITEM(MISSION_ITEM_DATA {
        x: f32::NAN,
        seq: 0,
        ..MISSION_ITEM_DATA::DEFAULT
    });
    assert!(matches!(
        ended(dl.on_message(&legacy, clock.at(2))),
        Err(LinkError::BadItem { seq: 0, .. })
    ));
}

#[test]
fn silent_vehicle_fails_after_retries_plus_one_timeouts() {
    let (clock, mut dl) = started(download());
    let mut lists = 1;
    let end = tick_until_done(&mut dl, &clock, 1..1000, |a| {
        lists += usize::from(list_sent(a));
    });
    let (t, r) = end.unwrap();
    assert_eq!((t, lists), (400, 4));
    assert!(matches!(r, Err(LinkError::Timeout { tries: 4, .. })));

    // Silent after two items: the error names the item awaited.
    let m = mission(6);
    let (clock, mut dl) = listed(6);
    dl.on_message(&item(&m, 0), clock.at(2));
    dl.on_message(&item(&m, 1), clock.at(3));
    let err = tick_until_done(&mut dl, &clock, 4..1000, |_| {}).unwrap();
    assert_eq!(err.0, 403);
    assert!(err.1.unwrap_err().to_string().contains("item 2 of 6"));
}

#[test]
fn nack_during_download_is_an_error_but_stale_acks_are_not() {
    let m = mission(4);
    let (clock, mut dl) = started(download());
    assert!(dl
        .on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(1))
        .is_empty());
    dl.on_message(&count(4), clock.at(2));
    dl.on_message(&item(&m, 0), clock.at(3));
    assert!(dl
        .on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(4))
        .is_empty());
    // A NACK may be stale: item 1 is asked for again, at the cost of a try (3 retries) ...
    for t in 5..8 {
        assert_eq!(
            requests_sent(&dl.on_message(&ack(R::MAV_MISSION_DENIED), clock.at(t))),
            vec![1]
        );
    }
    // ... and one that outlasts every retry is believed.
    let err = failed(dl.on_message(&ack(R::MAV_MISSION_DENIED), clock.at(6)));
    assert!(matches!(
        err,
        LinkError::Rejected {
            seq: Some(1),
            result: R::MAV_MISSION_DENIED,
            ..
        }
    ));
}

#[test]
fn a_changed_count_mid_download_is_a_protocol_error() {
    let (clock, mut dl) = listed(4);
    let err = failed(dl.on_message(&count(9), clock.at(2)));
    assert!(matches!(err, LinkError::Protocol { .. }));
}

#[test]
fn a_stale_nack_from_the_upload_before_is_ridden_out() {
    let m = mission(4);
    let (clock, mut dl) = started(download());
    // ArduPilot's ERROR for a repeated last item of the previous upload, arriving late.
    assert!(list_sent(
        &dl.on_message(&ack(R::MAV_MISSION_ERROR), clock.at(1))
    ));
    dl.on_message(&count(4), clock.at(2));
    send_items(&mut dl, &m, 0..3, clock.at(3));
    // Progress restores the tries: a burst of stale NACKs shorter than the retries is ridden out.
    for _ in 0..3 {
        assert_eq!(
            requests_sent(&dl.on_message(&ack(R::MAV_MISSION_ERROR), clock.at(4))),
            vec![3]
        );
    }
    assert!(ended(dl.on_message(&item(&m, 3), clock.at(5))).is_ok());
    assert_eq!(dl.stats().nacks_ridden_out, 4);
}
