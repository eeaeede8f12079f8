//! The link against sitl/mock_vehicle.py: uploads that verify through loss, duplication,
//! delay and reordering over every transport (UDP both ways, TCP both ways, a serial line on a
//! pseudo-terminal); refusals, silence, signing, downloads, clears, and
//! hostile vehicles. Each test starts its own mock on free loopback ports.
//!
//! Under loss the tests use 25 ms timeouts (and a mock that re-asks after 20 ms) with many
//! retries: the protocol's behaviour is the same as with the 1500 ms defaults, only faster.

use std::sync::Mutex;
use std::time::Duration;

use mavlink::dialects::common::MavMissionResult;
use mavplan::link::{self, LinkError, LinkOptions};
use mavplan::mission::Mission;
use mavplan::progress::{Progress, Silent};
use mavplan_testkit::missions::{e7, numbered};
use mavplan_testkit::mock::{self, assert_stored, opts, Mock, Transport};
use mavplan_testkit::ZURICH;

/// A mission shaped like mavplan's: home, takeoff, speed, `n - 4` waypoints, RTL.
fn mission(n: usize) -> Mission {
    numbered(n, 0)
}

/// Options for lossy links: short timeouts, and enough retries that a run of bad luck on one
/// item (each try fails with p = 1 − 0.8² = 0.36) does not end the transfer.
fn lossy_opts() -> LinkOptions {
    opts(25, 60)
}

/// The mock's fault flags for 20 % loss and 5 % duplication both ways, re-asking after 20 ms.
fn lossy(seed: &str) -> Vec<&str> {
    vec![
        "--drop",
        "0.2",
        "--dup",
        "0.05",
        "--seed",
        seed,
        "--request-timeout-ms",
        "20",
    ]
}

fn upload_verifies(
    transport: Transport,
    flags: &[&str],
    n: usize,
    o: &LinkOptions,
) -> link::UploadReport {
    let m = mission(n);
    let mock = Mock::start(transport, flags);
    let report = link::blocking::upload_and_verify(&mock.url, &m, o, &Silent)
        .unwrap_or_else(|e| panic!("{transport:?} {flags:?}: {e}"));
    assert!(report.verified);
    assert_eq!((report.items, report.target), (n, (1, 1)));
    assert_stored(&mock.stored(), &m);
    eprintln!("{transport:?} {flags:?}: {report:?}");
    report
}

// -- uploads that verify --------------------------------------------------------------------

#[test]
fn clean_upload_over_udpout_stores_exactly_the_mission() {
    // A fixed 150 ms timer: on a clean link nothing goes twice. (The adaptive timer may probe
    // once when a loaded machine delays an answer beyond SRTT + 4·RTTVAR; tests/link_speed.rs
    // runs the defaults.)
    let fixed = LinkOptions {
        min_timeout: Duration::from_millis(150),
        ..opts(150, 5)
    };
    let r = upload_verifies(Transport::UdpOut, &[], 500, &fixed);
    assert_eq!((r.stats.count_sends, r.stats.item_sends), (1, 500));
    assert!(r.confirmed);
}

#[test]
fn clean_upload_over_udpin_stores_exactly_the_mission() {
    upload_verifies(Transport::UdpIn, &[], 150, &opts(150, 5));
}

#[test]
fn clean_upload_over_tcp_stores_exactly_the_mission() {
    upload_verifies(Transport::Tcp, &[], 150, &opts(150, 5));
}

#[test]
fn clean_upload_over_tcpin_stores_exactly_the_mission() {
    // mavplan listens; the mock connects once it does, as a vehicle's telemetry client would.
    upload_verifies(Transport::TcpIn, &[], 150, &opts(150, 5));
}

#[test]
fn upload_verifies_over_a_serial_line_through_loss_and_duplication_seed_7() {
    // A pseudo-terminal stands in for the cable: the bytes go through the tty layer and the
    // `mavlink` crate's serial transport as they would to a radio on /dev/ttyUSB0.
    upload_verifies(Transport::Serial, &lossy("7"), 500, &lossy_opts());
}

#[test]
fn upload_verifies_through_loss_and_duplication_udpout_seed_1() {
    let r = upload_verifies(Transport::UdpOut, &lossy("1"), 500, &lossy_opts());
    assert!(
        r.stats.timeouts > 0 && r.stats.item_sends > 500,
        "the faults were real: {r:?}"
    );
}

#[test]
fn upload_verifies_through_loss_and_duplication_udpin_seed_2() {
    upload_verifies(Transport::UdpIn, &lossy("2"), 500, &lossy_opts());
}

#[test]
fn upload_verifies_through_loss_with_ardupilots_error_for_a_repeated_last_item_seed_3() {
    // Real ArduPilot answers a repeat of the last item with ERROR once the upload is over: a
    // lost final ACK must then be settled by the read-back, not reported as a refusal.
    let mut flags = lossy("3");
    flags.extend(["--dup-last-ack", "1"]);
    upload_verifies(Transport::Tcp, &flags, 500, &lossy_opts());
}

#[test]
fn upload_verifies_with_legacy_mission_requests_through_loss() {
    let mut flags = lossy("4");
    flags.push("--legacy-requests");
    flags[1] = "0.1";
    upload_verifies(Transport::UdpOut, &flags, 500, &lossy_opts());
}

#[test]
fn upload_verifies_through_delay_jitter_and_reordering_over_tcp() {
    let flags = [
        "--delay-ms",
        "2",
        "--jitter-ms",
        "4",
        "--reorder",
        "0.1",
        "--dup",
        "0.05",
        "--seed",
        "5",
        "--request-timeout-ms",
        "20",
    ];
    upload_verifies(Transport::Tcp, &flags, 500, &lossy_opts());
}

#[test]
fn upload_verifies_against_a_vehicle_that_keeps_params_as_sent() {
    // Not ArduPilot's packing: every param kept as a float (a read-back equal to what was
    // sent is never wrong).
    upload_verifies(Transport::UdpOut, &["--exact-params"], 60, &opts(150, 5));
}

/// A [`Progress`] that writes down every report, in order.
#[derive(Default)]
struct Recorder(Mutex<Vec<Report>>);

#[derive(Debug, Clone, PartialEq)]
enum Report {
    Update {
        task: String,
        done: usize,
        total: usize,
    },
    Finish(String),
}

impl Progress for Recorder {
    fn update(&self, task: &str, done: usize, total: usize) {
        let task = task.to_string();
        self.0
            .lock()
            .unwrap()
            .push(Report::Update { task, done, total });
    }
    fn finish(&self, task: &str) {
        self.0
            .lock()
            .unwrap()
            .push(Report::Finish(task.to_string()));
    }
}

#[test]
fn upload_and_verify_reports_each_task_up_to_the_item_count_and_finishes_it() {
    let n = 120;
    let m = mission(n);
    // Loss and duplication make the vehicle repeat itself: progress must still only grow.
    let mock = Mock::start(Transport::UdpOut, &lossy("8"));
    let recorder = Recorder::default();
    let report = link::blocking::upload_and_verify(&mock.url, &m, &lossy_opts(), &recorder)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(report.verified);
    let reports = recorder.0.into_inner().unwrap();
    // Each task's reports, then its finish, the upload's before the read-back's.
    let mut rest = &reports[..];
    for task in ["upload", "read-back"] {
        let end = rest
            .iter()
            .position(|r| *r == Report::Finish(task.to_string()))
            .unwrap_or_else(|| panic!("{task} never finished; the last report: {:?}", rest.last()));
        let mut last = 0;
        for r in &rest[..end] {
            match r {
                Report::Update {
                    task: t,
                    done,
                    total,
                } if t == task => {
                    assert_eq!(*total, n, "{task}: {r:?}");
                    assert!(*done >= last && *done <= n, "{task} went back: {r:?}");
                    last = *done;
                }
                other => panic!("{task}: a report of something else meanwhile: {other:?}"),
            }
        }
        assert_eq!(last, n, "{task} ended short of the item count");
        rest = &rest[end + 1..];
    }
    assert!(rest.is_empty(), "reports after the read-back: {rest:?}");
}

#[test]
fn a_refused_upload_still_finishes_its_task() {
    let mock = Mock::start(Transport::UdpOut, &["--nack", "MAV_MISSION_ERROR@3"]);
    let recorder = Recorder::default();
    link::blocking::upload(&mock.url, &mission(10), &opts(150, 5), &recorder).unwrap_err();
    let reports = recorder.0.into_inner().unwrap();
    let (last, updates) = reports.split_last().expect("the upload reported nothing");
    assert_eq!(*last, Report::Finish("upload".to_string()));
    // Items 0 to 3 were asked for; the vehicle refused item 3 when it came.
    assert!(
        matches!(updates.last(), Some(Report::Update { task, done: 4, total: 10 }) if task == "upload"),
        "{updates:?}"
    );
}

// -- refusals and silence ----------------------------------------------------------------------

#[test]
fn nack_names_the_item_and_result_and_leaves_old_items_behind() {
    let old = numbered(20, 5_000_000);
    let m = mission(500);
    let mock = Mock::start_with(
        Transport::UdpOut,
        &["--nack", "MAV_MISSION_UNSUPPORTED_FRAME@7"],
        Some(&old),
    );
    let err = link::blocking::upload(&mock.url, &m, &opts(150, 5), &Silent).unwrap_err();
    match err.cause() {
        LinkError::Rejected { seq, result, .. } => {
            assert_eq!(*seq, Some(7));
            assert_eq!(*result, MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME);
        }
        other => panic!("not a refusal: {other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("item 7") && text.contains("MAV_MISSION_UNSUPPORTED_FRAME"),
        "{text}"
    );
    assert!(text.contains("partial"), "{text}");
    // ArduPilot keeps what it had beyond the refused item: new items 1..=6, then old ones.
    let stored = mock.stored();
    assert_eq!(stored.len(), 20);
    assert_eq!(stored[6].x, i64::from(m.items[6].lat_e7));
    assert_eq!(stored[7].x, i64::from(old.items[7].lat_e7));
}

#[test]
fn a_mission_beyond_the_vehicles_capacity_gets_no_space_and_changes_nothing() {
    let old = numbered(20, 5);
    let mock = Mock::start_with(Transport::UdpOut, &["--capacity", "100"], Some(&old));
    let before = mock.stored();
    let err = link::blocking::upload(&mock.url, &mission(500), &opts(150, 5), &Silent).unwrap_err();
    assert!(matches!(
        err.cause(),
        LinkError::Rejected {
            seq: None,
            result: MavMissionResult::MAV_MISSION_NO_SPACE,
            ..
        }
    ));
    let text = err.to_string();
    assert!(
        text.contains("MAV_MISSION_NO_SPACE") && text.contains("unchanged"),
        "{text}"
    );
    assert_eq!(mock.stored(), before, "the vehicle kept its mission");
}

#[test]
fn a_vehicle_going_silent_mid_upload_gives_a_timeout_that_says_partial() {
    let mock = Mock::start(Transport::UdpOut, &["--silent-after", "50"]);
    let o = opts(80, 3);
    let started = std::time::Instant::now();
    let err = link::blocking::upload(&mock.url, &mission(500), &o, &Silent).unwrap_err();
    eprintln!("silent vehicle: error after {:?}: {err}", started.elapsed());
    // Patience is (3 + 1) × 80 ms without progress, however many probes the adaptive timer
    // sent meanwhile.
    assert!(
        matches!(err.cause(), LinkError::Timeout { waited, .. } if *waited == Duration::from_millis(320)),
        "{err}"
    );
    assert!(
        matches!(
            err,
            LinkError::UploadIncomplete {
                sent: 50,
                count: 500,
                ..
            }
        ),
        "{err}"
    );
    let text = err.to_string();
    assert!(
        text.contains("item 50") && text.contains("partial"),
        "{text}"
    );
    assert_eq!(mock.stored().len(), 50);
}

// -- signing -------------------------------------------------------------------------------------

#[test]
fn the_right_signing_key_gets_through() {
    let m = mission(40);
    let mock = Mock::start(Transport::UdpOut, &["--require-signing", "correct horse"]);
    let o = LinkOptions {
        signing_key: Some(link::key_from_passphrase("correct horse")),
        ..opts(150, 5)
    };
    link::blocking::upload_and_verify(&mock.url, &m, &o, &Silent).unwrap();
    assert_stored(&mock.stored(), &m);
}

#[test]
fn a_wrong_signing_key_or_none_gets_nothing_through() {
    let old = mission(10);
    let mock = Mock::start_with(
        Transport::UdpOut,
        &["--require-signing", "correct horse"],
        Some(&old),
    );
    let before = mock.stored();
    let quick = LinkOptions {
        connect_timeout: Duration::from_millis(1500),
        ..opts(60, 2)
    };
    // Without a target mavplan must hear the vehicle, and its signed heartbeats do not pass.
    for key in [Some(link::key_from_passphrase("battery staple")), None] {
        let o = LinkOptions {
            signing_key: key,
            ..quick.clone()
        };
        let err = link::blocking::clear(&mock.url, &o).unwrap_err();
        assert!(matches!(err, LinkError::NoVehicle { .. }), "{err}");
    }
    // With the target given, the vehicle drops what we send: no answer, and nothing changes.
    let o = LinkOptions {
        signing_key: Some(link::key_from_passphrase("battery staple")),
        target: Some((1, 1)),
        ..quick
    };
    let err = link::blocking::upload(&mock.url, &mission(30), &o, &Silent).unwrap_err();
    assert!(matches!(err.cause(), LinkError::Timeout { .. }), "{err}");
    assert_eq!(mock.stored(), before);
}

// -- download and clear ------------------------------------------------------------------------

#[test]
fn download_reads_the_vehicles_mission_as_it_stored_it() {
    let m = mission(120);
    let mock = Mock::start_with(Transport::UdpOut, &[], Some(&m));
    let got = link::blocking::download(&mock.url, &opts(150, 5), &Silent).unwrap();
    let stored = mock.stored();
    assert_eq!(got.items.len(), stored.len());
    // Item 0 reads back as the vehicle's home.
    let home = &got.items[0];
    assert_eq!(
        (home.lat_e7, home.lon_e7, home.alt_m),
        (e7(ZURICH.lat_deg), e7(ZURICH.lon_deg), ZURICH.alt_m as f32)
    );
    for (k, (g, s)) in got.items.iter().zip(&stored).enumerate().skip(1) {
        assert_eq!((g.command, g.frame), (s.command, s.frame), "item {k}");
        assert_eq!(
            (i64::from(g.lat_e7), i64::from(g.lon_e7)),
            (s.x, s.y),
            "item {k}"
        );
        // serde_json's default float parsing may be one ulp off; the wire carries f32.
        assert_eq!(g.alt_m, s.z as f32, "item {k}");
        assert_eq!(
            g.params,
            [s.param1, s.param2, s.param3, s.param4].map(|p| p as f32),
            "item {k}"
        );
    }
    assert_eq!(link::verify(&m, &got), Ok(()));
}

#[test]
fn download_through_loss_and_duplication() {
    let m = mission(200);
    let mock = Mock::start_with(Transport::UdpIn, &lossy("6"), Some(&m));
    let got = link::blocking::download(&mock.url, &lossy_opts(), &Silent).unwrap();
    assert_eq!(got.items.len(), 200);
    assert_eq!(link::verify(&m, &got), Ok(()));
}

#[test]
fn download_over_a_serial_line_and_over_tcpin() {
    let m = mission(150);
    for (transport, flags) in [
        (Transport::Serial, lossy("8")),
        (Transport::TcpIn, Vec::new()),
    ] {
        let mock = Mock::start_with(transport, &flags, Some(&m));
        let o = if flags.is_empty() {
            opts(150, 5)
        } else {
            lossy_opts()
        };
        let got = link::blocking::download(&mock.url, &o, &Silent)
            .unwrap_or_else(|e| panic!("{transport:?}: {e}"));
        assert_eq!(got.items.len(), 150, "{transport:?}");
        assert_eq!(link::verify(&m, &got), Ok(()), "{transport:?}");
    }
}

#[test]
fn clear_empties_the_mission() {
    let mock = Mock::start_with(
        Transport::Tcp,
        &["--drop", "0.3", "--seed", "7"],
        Some(&mission(30)),
    );
    link::blocking::clear(&mock.url, &lossy_opts()).unwrap();
    assert!(mock.stored().is_empty());
    let got = link::blocking::download(&mock.url, &lossy_opts(), &Silent).unwrap();
    assert!(got.items.is_empty());
}

// -- hostile vehicles ------------------------------------------------------------------------------

#[test]
fn hostile_count_is_refused_at_once() {
    let mock = Mock::start(Transport::UdpOut, &["--hostile-count", "65535"]);
    let err = link::blocking::download(&mock.url, &opts(150, 5), &Silent).unwrap_err();
    assert!(
        matches!(err, LinkError::TooManyItems { count: 65535, .. }),
        "{err}"
    );
}

#[test]
fn items_with_the_wrong_seq_never_pass_for_the_one_asked() {
    let mock = Mock::start_with(Transport::UdpOut, &["--bad-seq"], Some(&mission(20)));
    let err = link::blocking::download(&mock.url, &opts(60, 2), &Silent).unwrap_err();
    assert!(matches!(err, LinkError::Timeout { .. }), "{err}");
    // Each item comes labelled one more than asked: the one labelled 1 never passes for item
    // 0 (with the window, items labelled 1–3 were asked for too, and are kept as themselves),
    // so item 0 never arrives.
    let text = err.to_string();
    assert!(
        text.contains("item 0 of 20") && text.contains("instead"),
        "{err}"
    );
}

#[test]
fn items_of_the_wrong_mission_type_are_rejected() {
    let mock = Mock::start_with(
        Transport::UdpOut,
        &["--wrong-mission-type"],
        Some(&mission(20)),
    );
    let err = link::blocking::download(&mock.url, &opts(150, 5), &Silent).unwrap_err();
    assert!(matches!(err, LinkError::BadItem { seq: 0, .. }), "{err}");
    assert!(err.to_string().contains("FENCE"), "{err}");
}

#[test]
fn items_with_nan_positions_are_rejected() {
    let mock = Mock::start_with(Transport::UdpOut, &["--nan-items"], Some(&mission(20)));
    let err = link::blocking::download(&mock.url, &opts(150, 5), &Silent).unwrap_err();
    assert!(matches!(err, LinkError::BadItem { seq: 0, .. }), "{err}");
    assert!(err.to_string().contains("NaN"), "{err}");
}

#[test]
fn an_impostor_a_flood_and_garbage_do_not_disturb_the_upload() {
    let flags = [
        "--other-sysid",
        "--flood",
        "300",
        "--garbage",
        "0.05",
        "--seed",
        "8",
    ];
    upload_verifies(Transport::UdpOut, &flags, 200, &opts(150, 5));
}

// -- connecting ----------------------------------------------------------------------------------

#[test]
fn a_bad_url_is_refused_before_any_io() {
    let err = link::blocking::download("udp:127.0.0.1:14550", &LinkOptions::default(), &Silent)
        .unwrap_err();
    assert!(matches!(err, LinkError::BadUrl { .. }));
    assert!(err.to_string().contains("udpin:HOST:PORT"), "{err}");
}

#[test]
fn nothing_listening_is_a_connect_error_or_no_vehicle() {
    let port = mock::free_tcp_port();
    let err = link::blocking::clear(&format!("tcpout:127.0.0.1:{port}"), &opts(50, 1)).unwrap_err();
    assert!(matches!(err, LinkError::Connect { .. }), "{err}");

    let port = std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let o = LinkOptions {
        connect_timeout: Duration::from_millis(300),
        ..opts(50, 1)
    };
    let err = link::blocking::clear(&format!("udpout:127.0.0.1:{port}"), &o).unwrap_err();
    assert!(matches!(err, LinkError::NoVehicle { .. }), "{err}");
    assert!(err.to_string().contains("HEARTBEAT"), "{err}");

    // Listening with nobody to connect ends after the connect timeout, saying so.
    let port = mock::free_tcp_port();
    let err = link::blocking::clear(&format!("tcpin:127.0.0.1:{port}"), &o).unwrap_err();
    assert!(matches!(err, LinkError::NoVehicle { .. }), "{err}");
    assert!(err.to_string().contains("no TCP client connected"), "{err}");

    // A serial port that is not there is a connect error that names it.
    let err = link::blocking::clear("serial:/dev/mavplan-no-such-port:57600", &o).unwrap_err();
    assert!(matches!(err, LinkError::Connect { .. }), "{err}");
    assert!(
        err.to_string().contains("/dev/mavplan-no-such-port"),
        "{err}"
    );
}
