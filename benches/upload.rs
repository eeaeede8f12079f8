//! The 500-item mission upload on a clean loopback link, timed from MISSION_COUNT to the
//! vehicle's MISSION_ACK: mavplan's [`mavplan::link::Session::upload`] against a plain pymavlink loop
//! (`benches/pymavlink_upload.py`) uploading the same items to the same mock vehicle in the same
//! run. The mock runs without `--store`, so it writes no file per item. Prints both medians.
//!
//! `MAVPLAN_PYTHON=/path/to/venv/bin/python cargo bench --bench upload`

#[path = "../tests/support/mock.rs"]
mod mock;
#[path = "common/samples.rs"]
mod samples;
#[path = "../tests/support/mod.rs"]
mod support;

use std::process::Command;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use mavplan::progress::Silent;
use mock::{Mock, Transport};
use samples::Samples;

const ITEMS: usize = 500;
/// pymavlink uploads, half before and half after mavplan's, so that both see the same machine.
const PYMAVLINK_RUNS: usize = 30;

fn median_ms(mut v: Vec<f64>) -> f64 {
    assert!(!v.is_empty());
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Per-upload milliseconds of `runs` pymavlink uploads of the mission in `json` to `url`.
fn pymavlink_runs(url: &str, json: &std::path::Path, runs: usize) -> Vec<f64> {
    let out = Command::new(support::python())
        .arg(support::repo().join("benches/pymavlink_upload.py"))
        .arg(url)
        .arg(json)
        .arg(runs.to_string())
        .output()
        .expect("cannot run benches/pymavlink_upload.py");
    assert!(
        out.status.success(),
        "pymavlink_upload.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.strip_prefix("RUN "))
        .map(|ms| ms.trim().parse().expect("RUN <ms>"))
        .collect()
}

fn bench_upload(c: &mut Criterion) {
    let mission = mock::sample_mission(ITEMS, 0);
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
    let (n_ours, n_base) = (ours.len(), baseline.len());
    let m_base = median_ms(baseline);
    println!(
        "upload of {ITEMS} items, MISSION_COUNT to ACK, clean loopback UDP: \
         mavplan median {m_ours:.1} ms ({n_ours} uploads), pymavlink median {m_base:.1} ms \
         ({n_base} uploads): mavplan/pymavlink = {:.2}",
        m_ours / m_base
    );
}

criterion_group!(benches, bench_upload);
criterion_main!(benches);
