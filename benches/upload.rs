//! The 500-item mission upload on a clean loopback link, timed from MISSION_COUNT to the
//! vehicle's MISSION_ACK: mavplan's [`mavplan::link::Session::upload`] against a plain pymavlink loop
//! (`benches/pymavlink_upload.py`) uploading the same items to the same mock vehicle in the same
//! run. The mock runs without `--store`, so it writes no file per item. Prints both medians.
//!
//! `cargo bench --bench upload` (pymavlink: `MAVPLAN_PYTHON`, else `.venv`, made on first use)

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use mavplan::progress::Silent;
use mavplan_testkit::missions::numbered;
use mavplan_testkit::mock::{self, Mock, Transport};
use mavplan_testkit::samples::{self, median, Samples};
use mavplan_testkit::{python_output, repo};

const ITEMS: usize = 500;
/// pymavlink uploads, half before and half after mavplan's, so that both see the same machine.
const PYMAVLINK_RUNS: usize = 30;

/// The times of `runs` pymavlink uploads of the mission in `json` to `url`, as the script
/// measured them (`RUN <ms>` lines).
fn pymavlink_runs(url: &str, json: &std::path::Path, runs: usize) -> Vec<Duration> {
    let script = repo().join("benches/pymavlink_upload.py");
    let runs = runs.to_string();
    let out = python_output([
        script.as_os_str(),
        url.as_ref(),
        json.as_os_str(),
        runs.as_ref(),
    ]);
    out.lines()
        .filter_map(|l| l.strip_prefix("RUN "))
        .map(|ms| Duration::from_secs_f64(ms.trim().parse::<f64>().expect("RUN <ms>") / 1e3))
        .collect()
}

fn bench_upload(c: &mut Criterion) {
    let mission = numbered(ITEMS, 0);
    let vehicle = Mock::start_unstored(Transport::UdpOut, &[]);
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("mission.json");
    mock::write_store(&json, &mission);

    let mut baseline = pymavlink_runs(&vehicle.url, &json, PYMAVLINK_RUNS / 2);

    let (runtime, mut session) = vehicle.session();
    // Uploads before the measured ones warm up the link and the mock; criterion's own warm-up
    // is one call, which `Samples` leaves out, so the median holds measured uploads only.
    for _ in 0..5 {
        runtime
            .block_on(session.upload(&mission, &Silent))
            .expect("clean upload");
    }
    let ours = Samples::new();
    let mut group = c.benchmark_group("upload");
    group
        .sample_size(20)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(samples::ONE_WARM_UP_CALL)
        .measurement_time(Duration::from_secs(15));
    group.bench_function("mavplan_500_items_count_to_ack", |b| {
        b.iter_custom(|iters| {
            ours.record(iters, || {
                runtime
                    .block_on(session.upload(&mission, &Silent))
                    .expect("clean upload")
                    .elapsed
            })
        })
    });
    group.finish();
    drop(session);

    baseline.extend(pymavlink_runs(
        &vehicle.url,
        &json,
        PYMAVLINK_RUNS - PYMAVLINK_RUNS / 2,
    ));
    let Some(m_ours) = ours.median() else { return };
    let m_ours = m_ours.as_secs_f64() * 1e3;
    let (n_ours, n_base) = (ours.kept(), baseline.len());
    let m_base = median(&baseline).as_secs_f64() * 1e3;
    println!(
        "upload of {ITEMS} items, MISSION_COUNT to ACK, clean loopback UDP: \
         mavplan median {m_ours:.1} ms ({n_ours} uploads), pymavlink median {m_base:.1} ms \
         ({n_base} uploads): mavplan/pymavlink = {:.2}",
        m_ours / m_base
    );
}

criterion_group!(benches, bench_upload);
criterion_main!(benches);
