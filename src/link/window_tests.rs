//! The windowed download with a fake clock: requests in flight, items out of order, the
//! window's growth and halving, per-request timers, and the bound on what it keeps.

use mavlink::dialects::common::MavMissionResult as R;

use super::*;
use crate::link::testkit::*;

fn windowed(max: usize) -> Download {
    Download::new(VEHICLE, Vehicle::Copter, adaptive(), DEFAULT_MAX_ITEMS).windowed(max)
}

#[test]
fn the_count_opens_a_window_of_requests() {
    let (clock, mut dl) = started(windowed(16));
    let a = dl.on_message(&count(12), clock.at(5));
    assert_eq!(
        requests_sent(&a),
        vec![0, 1, 2, 3],
        "INITIAL_WINDOW requests at once"
    );
    // A window's worth of clean answers grows it by one (1/window per answer): 4 answers
    // take it to 4.92, the fifth past 5, when two requests go instead of one.
    let m = mission(12);
    let asked: Vec<usize> = (0..5)
        .map(|seq| requests_sent(&dl.on_message(&item(&m, seq), clock.at(10))).len())
        .collect();
    assert_eq!(asked, [1, 1, 1, 1, 2]);
}

#[test]
fn a_window_of_one_is_the_one_at_a_time_exchange() {
    let (clock, mut dl) = started(windowed(1));
    assert_eq!(
        requests_sent(&dl.on_message(&count(3), clock.at(1))),
        vec![0]
    );
    let m = mission(4);
    assert_eq!(
        requests_sent(&dl.on_message(&item(&m, 0), clock.at(2))),
        vec![1]
    );
    // An item asked for by nobody (a strict vehicle's seq + 1) is a stray and dropped.
    assert!(dl.on_message(&item(&m, 2), clock.at(3)).is_empty());
    assert_eq!(dl.stats().stray_items, 1);
    assert_eq!(
        requests_sent(&dl.on_message(&item(&m, 1), clock.at(4))),
        vec![2]
    );
    let got = succeeded(dl.on_message(&item(&m, 2), clock.at(5)));
    assert_eq!(got.items.len(), 3);
    assert_eq!(dl.stats().peak_window, 1);
}

#[test]
fn items_out_of_order_are_kept_and_the_mission_comes_out_in_order() {
    let m = mission(6);
    let (clock, mut dl) = started(windowed(8));
    dl.on_message(&count(6), clock.at(1));
    // Item 0 is lost; 1, 2, 3 arrive and are kept ahead of it.
    for seq in [1u16, 2, 3] {
        dl.on_message(&item(&m, seq), clock.at(2));
    }
    assert!(dl.deadline().is_some());
    // Its timer runs out (the ceiling: no clean sample yet for item 0's request), it goes
    // again, alone.
    let t = dl.deadline().unwrap();
    let a = dl.on_tick(t);
    assert_eq!(requests_sent(&a), vec![0]);
    assert_eq!(dl.stats().timeouts, 1);
    dl.on_message(&item(&m, 0), t);
    for seq in [4u16, 5] {
        dl.on_message(&item(&m, seq), t);
    }
    // Only now, all six: but item 5 came last and completes the mission.
    assert!(dl.deadline().is_none());
    let mut again = windowed(8);
    let _ = again.start(clock.at(0));
    let _ = again.on_message(&count(6), clock.at(1));
    let mut last = Vec::new();
    for seq in [1u16, 2, 3, 0, 4, 5] {
        last = again.on_message(&item(&m, seq), clock.at(3));
    }
    let got = succeeded(last);
    assert!(same_mission(&got, &m), "{got:?}");
}

#[test]
fn a_loss_halves_the_window_once_per_round() {
    let m = mission(40);
    let (clock, mut dl) = started(windowed(16));
    dl.on_message(&count(40), clock.at(0));
    // Clean answers at 10 ms: the window grows past its start.
    let mut next = 0u16;
    let mut t = 10;
    while next < 20 {
        dl.on_message(&item(&m, next), clock.at(t));
        next += 1;
        t += 2;
    }
    let grown = dl.inflight.len();
    assert!(grown > INITIAL_WINDOW, "{grown}");
    // Everything in flight is lost: one tick resends all that ran out, and halves once.
    let at = dl.deadline().unwrap();
    let overdue = dl.inflight.iter().filter(|p| p.deadline <= at).count();
    let a = dl.on_tick(at);
    assert_eq!(requests_sent(&a).len(), overdue);
    let halved = dl.window;
    assert!(halved <= grown as f64 / 2.0 + 1.0, "{halved} after {grown}");
    // The rest of that round running out does not halve it again.
    while let Some(d) = dl.deadline() {
        if dl.inflight.iter().all(|p| p.sent >= at) {
            break;
        }
        dl.on_tick(d);
    }
    assert_eq!(dl.window, halved);
}

#[test]
fn the_window_never_holds_more_than_its_bound() {
    // A vehicle that answers every request at once, but whose first answer to every seventh
    // item is lost: the download completes, never holding more than the bound.
    let m = mission(200);
    let (clock, mut dl) = started(windowed(6));
    let mut queue =
        std::collections::VecDeque::from(requests_sent(&dl.on_message(&count(200), clock.at(0))));
    let mut answered = vec![0u32; 200];
    let mut now = clock.at(0);
    let got = loop {
        let actions = match queue.pop_front() {
            Some(seq) => {
                answered[usize::from(seq)] += 1;
                if seq % 7 == 3 && answered[usize::from(seq)] == 1 {
                    continue;
                }
                now += std::time::Duration::from_millis(1);
                dl.on_message(&item(&m, seq), now)
            }
            None => {
                now = dl.deadline().expect("running");
                dl.on_tick(now)
            }
        };
        assert!(dl.inflight.len() <= 6);
        assert!(dl.ahead.len() < 6, "{} kept ahead", dl.ahead.len());
        queue.extend(requests_sent(&actions));
        if let Some(r) = done(actions) {
            break r.unwrap();
        }
    };
    assert!(same_mission(&got, &m));
    assert!(dl.stats().peak_window <= 6);
    assert_eq!(dl.stats().timeouts, 29, "each lost item asked again once");
}

#[test]
fn a_silent_vehicle_fails_a_windowed_download_after_the_patience() {
    let (clock, mut dl) = started(windowed(16));
    dl.on_message(&count(10), clock.at(0));
    let (r, at) = loop {
        let d = dl.deadline().expect("running until it ends");
        if let Some(r) = done(dl.on_tick(d)) {
            break (r, d);
        }
    };
    assert!(matches!(r, Err(LinkError::Timeout { .. })), "{r:?}");
    // 9 s after the count (the last progress): (5 + 1) × 1500 ms.
    assert_eq!(at, clock.at(9000));
}

/// Found by the `link` fuzzer: a download that had ended with requests in flight sent them
/// again on a later tick (their own timers), after its `Done`.
#[test]
fn an_ended_download_sends_nothing_on_later_ticks() {
    type End = fn(&mut Download, &Clock) -> Vec<Action<Mission>>;
    let ends: [End; 3] = [
        // Patience runs out (the fuzzer's case: one tick 1024 ms after the count).
        |dl, clock| dl.on_tick(clock.at(1024)),
        // The vehicle refuses: `retries` NACKs are ridden out, the next is believed.
        |dl, clock| {
            for _ in 0..timing().retries {
                dl.on_message(&ack(R::MAV_MISSION_ERROR), clock.at(1));
            }
            dl.on_message(&ack(R::MAV_MISSION_ERROR), clock.at(2))
        },
        // An item beyond the count.
        |dl, clock| dl.on_message(&item(&mission(20), 19), clock.at(2)),
    ];
    for (k, end) in ends.into_iter().enumerate() {
        let clock = Clock::new();
        let mut dl =
            Download::new(VEHICLE, Vehicle::Copter, timing(), DEFAULT_MAX_ITEMS).windowed(4);
        dl.start(clock.at(0));
        assert_eq!(
            requests_sent(&dl.on_message(&count(16), clock.at(0))).len(),
            4
        );
        assert!(
            done(end(&mut dl, &clock)).is_some_and(|r| r.is_err()),
            "end {k}"
        );
        assert_eq!(dl.deadline(), None, "end {k}");
        for t in [1024, 2048, 60_000] {
            assert!(
                dl.on_tick(clock.at(t)).is_empty(),
                "end {k}: acted at {t} ms"
            );
        }
    }
}

#[test]
fn a_nack_resends_the_oldest_request() {
    let (clock, mut dl) = started(windowed(16));
    dl.on_message(&count(10), clock.at(0));
    let a = dl.on_message(&ack(R::MAV_MISSION_ERROR), clock.at(1));
    assert_eq!(requests_sent(&a), vec![0]);
    assert_eq!(dl.stats().nacks_ridden_out, 1);
}
