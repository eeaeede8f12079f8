//! The link at the speed of the radio, against sitl/mock_vehicle.py with mavplan's *default*
//! timers: 500 items through 20 % loss and 5 % duplication each way, a vehicle that gives a
//! transfer up after 5 × 500 ms of silence, a vehicle that serves downloads only in order, and
//! a read-back at 100 ms round trips. The times are printed, not asserted (benches/ measures
//! them); what is asserted is that every transfer completes and stores exactly the mission.

use std::time::{Duration, Instant};

use mavplan::link::{self, LinkOptions};
use mavplan::progress::Silent;
use mavplan_testkit::missions::numbered;
use mavplan_testkit::mock::{assert_stored, Mock, Transport};

/// mavplan's defaults, with 3 s to connect.
fn defaults() -> LinkOptions {
    LinkOptions {
        connect_timeout: Duration::from_secs(3),
        ..LinkOptions::default()
    }
}

/// 20 % loss and 5 % duplication both ways, the mock's own (ArduPilot's) 1 s re-ask.
const LOSSY: [&str; 4] = ["--drop", "0.2", "--dup", "0.05"];

fn with_seed<'a>(flags: &[&'a str], seed: &'a str) -> Vec<&'a str> {
    let mut v = flags.to_vec();
    v.extend(["--seed", seed]);
    v
}

#[test]
fn five_hundred_items_through_twenty_percent_loss_verify_with_the_defaults() {
    let m = numbered(500, 0);
    let mock = Mock::start(Transport::UdpOut, &with_seed(&LOSSY, "1"));
    let t0 = Instant::now();
    let r = link::blocking::upload_and_verify(&mock.url, &m, &defaults(), &Silent)
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "500 items, 20 % loss: upload + verify {:?}, {:?}",
        t0.elapsed(),
        r.stats
    );
    assert!(r.verified);
    assert_stored(&mock.stored(), &m);
    // The upload recovered lost requests itself, without waiting for the vehicle's timer.
    assert!(r.stats.fast_recoveries > 0, "{:?}", r.stats);
}

#[test]
fn a_vehicle_that_gives_up_early_still_gets_a_verified_upload_through_loss() {
    let m = numbered(500, 0);
    for seed in ["2", "3"] {
        let mut flags = with_seed(&LOSSY, seed);
        flags.extend(["--give-up", "5x500"]);
        let mock = Mock::start(Transport::UdpOut, &flags);
        let t0 = Instant::now();
        let r = link::blocking::upload_and_verify(&mock.url, &m, &defaults(), &Silent)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        eprintln!("give-up 5x500, seed {seed}: {:?}", t0.elapsed());
        assert!(r.verified);
        assert_stored(&mock.stored(), &m);
    }
}

#[test]
fn a_px4_vehicle_gets_one_request_at_a_time_and_verifies_through_loss() {
    // PX4 ends a download at a request ahead of the next item; with loss, a window would end
    // it within a few items. mavplan reads the HEARTBEAT's autopilot and asks one at a time.
    let m = numbered(150, 0);
    let flags = ["--autopilot", "px4", "--drop", "0.1", "--seed", "4"];
    let mock = Mock::start(Transport::UdpOut, &flags);
    let r = link::blocking::upload_and_verify(&mock.url, &m, &defaults(), &Silent)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(r.verified);
    assert_stored(&mock.stored(), &m);
}

#[test]
fn a_read_back_at_a_hundred_milliseconds_round_trip_fills_the_window() {
    // 50 ms each way; the mission is already on the vehicle, so only the read-back is timed.
    let m = numbered(500, 0);
    let mock = Mock::start_with(Transport::UdpOut, &["--delay-ms", "50"], Some(&m));
    let t0 = Instant::now();
    let got =
        link::blocking::download(&mock.url, &defaults(), &Silent).unwrap_or_else(|e| panic!("{e}"));
    eprintln!(
        "500 items at 100 ms round trip: read-back {:?}",
        t0.elapsed()
    );
    assert_eq!(got.items.len(), 500);
    link::verify_for(mavplan::mission::Vehicle::Copter, &m, &got)
        .unwrap_or_else(|e| panic!("{e:?}"));
}
