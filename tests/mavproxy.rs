//! mavplan behind MAVProxy, as ArduPilot SITL users run it: mock vehicle ← MAVProxy
//! (`--daemon`, its `wp` module loaded) → `--out=udp:127.0.0.1:P` ← `mavplan --connect
//! udpin:127.0.0.1:P`. MAVProxy forwards everything both ways and talks to the vehicle itself
//! (docs/mavlink.md, "MAVProxy in the path").

use std::path::Path;
use std::time::Duration;

use mavplan::mission::Mission;
use mavplan_testkit::mavproxy::{MavProxy, MAVPROXY_ID};
use mavplan_testkit::missions::numbered;
use mavplan_testkit::mock::{Mock, StoredItem, Transport};

/// Writes `mission` as `NAME.waypoints` in `dir` and returns its path.
fn waypoints(dir: &Path, name: &str, mission: &Mission) -> String {
    let path = dir.join(format!("{name}.waypoints"));
    mavplan::formats::wpl::write(&path, &mission.items).expect("writing the mission");
    path.display().to_string()
}

/// Runs the `mavplan` binary with `args` and `--connect url` in `dir`.
fn mavplan(url: &str, args: &[&str], dir: &Path) -> (i32, String, String) {
    let mut all = args.to_vec();
    all.extend(["--connect", url]);
    mavplan_testkit::run(env!("CARGO_BIN_EXE_mavplan"), &all, dir)
}

/// Panics unless the vehicle stores `mission`: as many items, and every item after home with its
/// command and position (the rest is as ArduPilot packs it, checked by mavplan's own read-back).
fn assert_stored(stored: &[StoredItem], mission: &Mission) {
    assert_eq!(stored.len(), mission.items.len());
    for (s, m) in stored.iter().zip(&mission.items).skip(1) {
        assert_eq!(
            (s.command, s.x, s.y),
            (m.command, i64::from(m.lat_e7), i64::from(m.lon_e7)),
            "item {}",
            s.seq
        );
    }
}

#[test]
fn upload_and_download_through_mavproxy_are_verified() {
    let dir = tempfile::tempdir().unwrap();
    let mock = Mock::start(Transport::UdpOut, &[]);
    let proxy = MavProxy::start(&mock.url, &[]);
    let mission = numbered(80, 0);
    let file = waypoints(dir.path(), "m", &mission);

    let (code, stdout, stderr) = mavplan(&proxy.url, &["upload", &file], dir.path());
    assert_eq!(code, 0, "{stderr}\nMAVProxy:\n{}", proxy.output());
    assert!(
        stdout.contains("uploaded the mission (80 items) to vehicle 1:1")
            && stdout.contains("read back and verified"),
        "{stdout}"
    );
    assert_stored(&mock.stored(), &mission);

    let (code, stdout, stderr) = mavplan(
        &proxy.url,
        &["download", "-o", "back.waypoints"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("downloaded mission (80 items)"), "{stdout}");
    let back = mavplan::formats::read_mission(&dir.path().join("back.waypoints")).unwrap();
    mavplan::link::verify(&mission, &back).unwrap_or_else(|m| panic!("{m:?}"));
}

/// MAVProxy's `wp list`, repeated ten times a second (`repeat add 0.1 wp list`, its misc module),
/// keeps a second ground station's mission traffic on the link all through mavplan's upload and
/// read-back: requests from MAVProxy (255:230), which the vehicle answers to MAVProxy — with
/// MISSION_ACK(DENIED) while mavplan's upload runs, with the count and items while mavplan
/// reads back — and which MAVProxy forwards to mavplan too. mavplan must act only on what is
/// addressed to it (255:190).
#[test]
fn mavproxy_listing_the_mission_meanwhile_does_not_disturb_mavplan() {
    let dir = tempfile::tempdir().unwrap();
    let before = numbered(300, 0);
    let mock = Mock::start_logged(Transport::UdpOut, &[], Some(&before));
    // The target given, so that the `wp list` of the first turn, before the vehicle's
    // HEARTBEAT, already asks vehicle 1:1 (MAVProxy keeps its list per target system).
    let proxy = MavProxy::start(
        &mock.url,
        &[
            "--target-system",
            "1",
            "--target-component",
            "1",
            "--cmd",
            "repeat add 0.1 wp list",
        ],
    );
    // MAVProxy's own download is under way before mavplan starts.
    proxy.wait_for("Requesting 300 waypoints", Duration::from_secs(30));

    let mission = numbered(300, 5_000);
    let file = waypoints(dir.path(), "m", &mission);
    let (code, stdout, stderr) = mavplan(&proxy.url, &["upload", &file], dir.path());
    assert_eq!(code, 0, "{stderr}\nMAVProxy:\n{}", proxy.output());
    assert!(stdout.contains("read back and verified"), "{stdout}");
    assert_stored(&mock.stored(), &mission);

    // The two ground stations did share the link: between mavplan's first and last mission
    // message the vehicle heard MAVProxy's and answered it.
    let log = mock.log();
    let lines: Vec<&str> = log.lines().collect();
    let ours = |l: &&str| l.contains("] <- MISSION_") && l.contains(" from 255/190");
    let first = lines
        .iter()
        .position(ours)
        .expect("mavplan's messages in the log");
    let last = lines.iter().rposition(ours).unwrap();
    let window = &lines[first..=last];
    let from_proxy = format!(" from {}/{}", MAVPROXY_ID.0, MAVPROXY_ID.1);
    let to_proxy = format!(
        "target_system : {}, target_component : {}",
        MAVPROXY_ID.0, MAVPROXY_ID.1
    );
    let heard = window.iter().filter(|l| l.contains(&from_proxy)).count();
    let answered = window
        .iter()
        .filter(|l| l.contains("] -> MISSION_") && l.contains(&to_proxy))
        .count();
    assert!(
        heard > 0 && answered > 0,
        "MAVProxy's mission traffic did not overlap mavplan's ({heard} heard, {answered} answered)"
    );
    let denied = window
        .iter()
        .filter(|l| l.contains(&to_proxy) && l.contains("MISSION_ACK") && l.contains("type : 14,"))
        .count();
    assert!(
        denied > 0,
        "the vehicle refused none of MAVProxy's requests during mavplan's upload"
    );
}

#[test]
fn five_hundred_items_through_mavproxy_and_twenty_percent_loss_are_verified() {
    // 20 % loss and 5 % duplication each way between the vehicle and MAVProxy, mavplan's
    // default timers: the acceptance case of docs/mavlink.md, with a router in the path.
    let dir = tempfile::tempdir().unwrap();
    let mock = Mock::start(
        Transport::UdpOut,
        &["--drop", "0.2", "--dup", "0.05", "--seed", "3"],
    );
    let proxy = MavProxy::start(&mock.url, &[]);
    let mission = numbered(500, 0);
    let file = waypoints(dir.path(), "m", &mission);
    let t0 = std::time::Instant::now();
    let (code, stdout, stderr) = mavplan(&proxy.url, &["upload", &file], dir.path());
    eprintln!("through MAVProxy, 20 % loss: {:?}: {stdout}", t0.elapsed());
    assert_eq!(code, 0, "{stderr}\nMAVProxy:\n{}", proxy.output());
    assert!(stdout.contains("read back and verified"), "{stdout}");
    assert_stored(&mock.stored(), &mission);
}

/// MAVProxy as a second ground station reads back what mavplan uploaded: its `fence` and
/// `rally` modules (MissionItemProtocol over mission types 1 and 2) download the vehicle's
/// lists, every second, and save them as QGC WPL 110 files (`fence save`, `rally save`).
#[test]
fn mavproxy_reads_the_fence_and_rally_points_mavplan_uploaded() {
    let dir = tempfile::tempdir().unwrap();
    let (text, _) = mavplan_testkit::missions::fenced("paper-fig2");
    let toml = dir.path().join("paper-fig2.toml");
    std::fs::write(&toml, &text).unwrap();
    let planned = mavplan::pipeline::plan_mission(
        mavplan::spec::parse(&text, &toml).unwrap(),
        &mavplan::progress::Silent,
    )
    .unwrap();
    let (fence, rally) = (
        mavplan::mission::fence_items(&planned.mission.fence),
        mavplan::mission::rally_items(&planned.mission.rally),
    );
    let mock = Mock::start(Transport::UdpOut, &[]);
    let (f, r) = (dir.path().join("f.txt"), dir.path().join("r.txt"));
    let saves = format!(
        "repeat add 1 fence save {}; repeat add 1 rally save {}",
        f.display(),
        r.display()
    );
    let proxy = MavProxy::start(&mock.url, &["--cmd", &saves]);
    let (code, stdout, stderr) = mavplan(
        &proxy.url,
        &["upload", toml.to_str().unwrap(), "--out", "out"],
        dir.path(),
    );
    assert_eq!(code, 0, "{stderr}\nMAVProxy:\n{}", proxy.output());
    assert!(stdout.contains("uploaded the fence"), "{stdout}");
    proxy.wait_for(
        &format!("Saved {} fence items", fence.len()),
        Duration::from_secs(30),
    );
    proxy.wait_for(
        &format!("Saved {} rally items", rally.len()),
        Duration::from_secs(30),
    );
    for (file, sent) in [(&f, &fence), (&r, &rally)] {
        let saved = std::fs::read_to_string(file).unwrap();
        let rows: Vec<Vec<f64>> = saved
            .lines()
            .skip(1)
            .map(|l| l.split('\t').map(|v| v.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), sent.len(), "{saved}");
        for (row, item) in rows.iter().zip(sent) {
            // seq, current, frame, command, p1..p4, lat, lon, alt, autocontinue
            assert_eq!(
                (row[2] as u8, row[3] as u16, row[4] as f32),
                (item.frame, item.command, item.params[0]),
                "{saved}"
            );
            // MAVProxy writes 6 decimals.
            assert!((row[8] - item.lat_deg()).abs() < 6e-7, "{saved}");
            assert!((row[9] - item.lon_deg()).abs() < 6e-7, "{saved}");
            assert_eq!(row[10] as f32, item.alt_m);
        }
    }
}
