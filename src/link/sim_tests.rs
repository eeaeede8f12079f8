//! The machines with mavplan's default timers over simulated links ([`super::sim`]): loopback,
//! a 57,600-baud radio and a satellite-like link, clean and lossy; a vehicle that gives up
//! early; a vehicle that serves downloads only in order. Times are virtual: these assert what
//! the protocol does, the benchmarks measure what the real link does.

use std::time::Duration;

use super::download::{Download, DEFAULT_WINDOW};
use super::machine::{Timing, Transfer};
use super::sim::{Path, Server, Sim};
use super::testkit::{adaptive, mission, same_mission, VEHICLE};
use super::upload::Upload;
use super::LinkError;
use crate::mission::{Mission, Vehicle};

const S: fn(u64) -> Duration = Duration::from_secs;

/// An upload of `m` and a read-back with `window`, the estimate carried from one to the other
/// as the session carries it: (upload time, read-back time, the mission read back).
fn upload_and_read_back(
    sim: &mut Sim,
    m: &Mission,
    timing: Timing,
    window: usize,
) -> Result<(Duration, Duration, Mission), LinkError> {
    let mut up = Upload::new(m, VEHICLE, timing).unwrap();
    let (r, t_up) = sim.run(&mut up, S(3600));
    // As `upload_and_verify`: a lost final ACK is settled by the read-back.
    if let Err(e) = r {
        if !e.upload_may_be_complete() {
            return Err(e);
        }
    }
    let mut down = Download::new(VEHICLE, Vehicle::Copter, timing, 10_000).windowed(window);
    down.seed_rtt(up.rtt());
    let (got, t_down) = sim.run(&mut down, S(3600));
    Ok((t_up, t_down, got?))
}

#[test]
fn the_defaults_work_on_loopback_a_radio_and_a_satellite_link() {
    let m = mission(200);
    for (name, path) in [
        ("loopback", Path::loopback()),
        ("radio", Path::radio()),
        ("satellite", Path::satellite()),
    ] {
        for (loss, dup) in [(0.0, 0.0), (0.05, 0.05), (0.2, 0.05)] {
            let mut sim = Sim::new(path.lossy(loss, dup), 7);
            let (t_up, t_down, got) =
                upload_and_read_back(&mut sim, &m, adaptive(), DEFAULT_WINDOW)
                    .unwrap_or_else(|e| panic!("{name} at {loss} loss: {e}"));
            assert!(
                same_mission(&got, &m),
                "{name} at {loss} loss read back another mission"
            );
            assert_eq!(sim.vehicle.uploads_completed, 1, "{name}");
            eprintln!("{name:9} loss {loss:4}: upload {t_up:?}, read-back {t_down:?}");
        }
    }
}

#[test]
fn five_hundred_items_through_twenty_percent_loss_take_seconds_not_minutes() {
    // Loopback, 20 % loss and 5 % duplication each way: the acceptance figure is 30 s for
    // upload and read-back; the fixed 1500 ms timer of before took over 600 s.
    let m = mission(500);
    let mut sim = Sim::new(Path::loopback().lossy(0.2, 0.05), 1);
    let (t_up, t_down, got) =
        upload_and_read_back(&mut sim, &m, adaptive(), DEFAULT_WINDOW).unwrap();
    assert!(same_mission(&got, &m));
    assert!(t_up + t_down < S(30), "{t_up:?} + {t_down:?}");
    // The fixed timer, with patience enough not to fail (with 5 retries it fails one run in a
    // few: six losses in a row of p = 0.36 among a thousand exchanges).
    let fixed = Timing {
        floor: adaptive().timeout,
        retries: 30,
        ..adaptive()
    };
    let mut sim = Sim::new(Path::loopback().lossy(0.2, 0.05), 1);
    let (f_up, f_down, _) = upload_and_read_back(&mut sim, &m, fixed, 1).unwrap();
    eprintln!("adaptive {:?}, fixed {:?}", t_up + t_down, f_up + f_down);
    assert!((f_up + f_down) > (t_up + t_down) * 10);
}

#[test]
fn a_clean_radio_reads_back_five_hundred_items_in_seconds_with_the_window() {
    // 100 ms round trips: one request at a time is ~50 s; the window fills the radio.
    let m = mission(500);
    let mut sim = Sim::new(Path::radio(), 3);
    let (_, windowed, got) =
        upload_and_read_back(&mut sim, &m, adaptive(), DEFAULT_WINDOW).unwrap();
    assert!(same_mission(&got, &m));
    let mut sim = Sim::new(Path::radio(), 3);
    let (_, one_by_one, _) = upload_and_read_back(&mut sim, &m, adaptive(), 1).unwrap();
    eprintln!("read-back: windowed {windowed:?}, one at a time {one_by_one:?}");
    assert!(windowed < S(10), "{windowed:?}");
    assert!(one_by_one > windowed * 4, "{one_by_one:?} vs {windowed:?}");
}

#[test]
fn a_vehicle_that_gives_up_after_five_times_half_a_second_still_gets_verified() {
    let m = mission(300);
    for seed in 1..=5 {
        let mut sim = Sim::new(Path::loopback().lossy(0.2, 0.05), seed);
        sim.vehicle = Server::ardupilot(sim.now).giving_up(5, Duration::from_millis(500));
        let (_, _, got) = upload_and_read_back(&mut sim, &m, adaptive(), DEFAULT_WINDOW)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert!(same_mission(&got, &m), "seed {seed}");
        assert_eq!(sim.vehicle.downloads_abandoned, 0, "seed {seed}");
    }
    // The fixed 1500 ms timer of before lost this vehicle: two lost requests in a row are
    // 3 s of silence, and it had closed the download after 2.5 s.
    let fixed = Timing {
        floor: adaptive().timeout,
        ..adaptive()
    };
    let failures = (1..=5)
        .filter(|&seed| {
            let mut sim = Sim::new(Path::loopback().lossy(0.2, 0.05), seed);
            sim.vehicle = Server::ardupilot(sim.now).giving_up(5, Duration::from_millis(500));
            upload_and_read_back(&mut sim, &m, fixed, 1).is_err()
        })
        .count();
    assert!(failures >= 4, "{failures} of 5");
}

#[test]
fn an_in_order_vehicle_reads_back_one_at_a_time_and_a_window_would_break_it() {
    let m = mission(100);
    let mut sim = Sim::new(Path::radio().lossy(0.05, 0.0), 4);
    sim.vehicle = Server::ardupilot(sim.now).in_order();
    let (_, _, got) = upload_and_read_back(&mut sim, &m, adaptive(), 1).unwrap();
    assert!(same_mission(&got, &m));
    // PX4's rule ends a download at the first request ahead of the next seq: this is why
    // mavplan keeps a window only for ArduPilot.
    let mut sim = Sim::new(Path::radio(), 4);
    sim.vehicle = Server::ardupilot(sim.now).in_order();
    assert!(upload_and_read_back(&mut sim, &m, adaptive(), DEFAULT_WINDOW).is_err());
}
