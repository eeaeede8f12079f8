//! Scale (docs/benchmarks.md): how time and memory grow with the number of hazards, of mission items and of
//! SRTM tiles along a route.
//!
//! - **Planner vs hazards**: `plan()` between the paper's A and B over seeded random sets of 10,
//!   100 and 1,000 rational hazards (a = 8 / N each, so Σa = 8 as in the paper's four, spread
//!   over the 10 × 10 map box), with `solver.sweep = 16` (not the default 64) so the
//!   1,000-hazard case stays bearable. Random fields of different N are different problems, so
//!   Newton and the continuation do different amounts of work; to see the cost of the hazards
//!   alone, the same 10-hazard field is also planned written as 100 and 1,000 sources (each
//!   hazard split into identical copies: the same field, the same work, N times the terms).
//!   These are planned with the exact field (`solver.far_field = "exact"`); the same random
//!   fields of 10 to 10,000 hazards are planned again through the far-field approximation
//!   (`approx`), and the end of the group prints each approximate plan's ∫ f dℓ (exact field)
//!   against the exact planner's. `MAVPLAN_SCALE_PLAN=approx:1000,random:1000` picks cases.
//! - **Upload vs items**: 500, 1,000 and 5,000 items to the pymavlink mock over clean loopback
//!   UDP, without `--store` (the store rewrites its whole JSON file per item), timed from
//!   MISSION_COUNT to MISSION_ACK.
//! - **Terrain across four SRTM tiles**: four 1″ tiles (3601², 26 MB each) loaded as a folder,
//!   profiled along a route inside one tile and along one that tours all four.
//! - **Memory**: each case runs once more in a child process of its own (this binary, started
//!   with `MAVPLAN_SCALE_MEMORY=<case>`), so that no heap left over from another case hides or
//!   inflates it: the peak resident set (VmHWM, reset through `/proc/self/clear_refs` once the
//!   inputs are built) above the resident set before the run, and what is still resident while
//!   the result lives. For the planner at 10, 100 and 1,000 hazards, the tiles, and a 5,000-item
//!   mission written as `.waypoints` and `.plan` and read back.
//!
//! Each case prints its median and per-unit cost at the end of its group.
//!
//! `cargo bench --bench scale` (pymavlink: `MAVPLAN_PYTHON`, else `.venv`, made on first use)

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, BenchmarkId, Criterion, SamplingMode};
use mavplan::formats::{qgc, wpl};
use mavplan::risk::FarFieldMode;
use mavplan::spec::MissionSpec;
use mavplan::terrain::{self, Terrain, TerrainSpec};
use mavplan_testkit::mock::{Mock, Transport};
use mavplan_testkit::paper::PATH_LENGTH;
use mavplan_testkit::samples::{self, Samples};
use mavplan_testkit::scale;

/// The seed of the random hazard sets (the one `tests/scale.rs` also plans).
const SEED: u64 = 6;
/// V̄ values per plan here (the default is 64).
const SWEEP: usize = 16;

// -- measuring ------------------------------------------------------------------------------

/// A `kB` line of `/proc/self/status` (`VmRSS`, `VmHWM`).
fn status_kb(key: &str) -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or_else(|| panic!("no {key} in /proc/self/status"))
}

/// The environment variable that makes this binary measure one case's memory and exit.
const MEMORY_CASE: &str = "MAVPLAN_SCALE_MEMORY";
/// The folder of the four 1″ tiles, for a terrain case.
const MEMORY_DEM: &str = "MAVPLAN_SCALE_DEM";

/// What one run of a case cost in memory, kB.
struct Memory {
    /// VmRSS before the run (inputs built).
    before: u64,
    /// VmHWM after: the peak during the run (of the whole child when it could not be reset).
    peak: u64,
    /// VmRSS after, the result still alive.
    after: u64,
    /// Whether the peak was reset to the current RSS before the run (Linux ≥ 4.0).
    reset: bool,
}

impl Memory {
    fn show(&self) -> String {
        let mb = |kb: u64| kb as f64 / 1024.0;
        format!(
            "peak +{:.1} MB, held +{:.1} MB (RSS {:.1} → peak {:.1} → {:.1} MB{})",
            mb(self.peak.saturating_sub(self.before)),
            mb(self.after.saturating_sub(self.before)),
            mb(self.before),
            mb(self.peak),
            mb(self.after),
            if self.reset {
                ""
            } else {
                "; VmHWM not reset: the peak includes building the inputs"
            }
        )
    }
}

/// In the child: run `f` once (its inputs already built) and print its memory for the parent.
fn report_memory<T>(f: impl FnOnce() -> T) {
    // "5" resets VmHWM to the current RSS (proc(5), clear_refs).
    let reset = std::fs::write("/proc/self/clear_refs", "5").is_ok();
    let before = status_kb("VmRSS");
    let out = black_box(f());
    let (peak, after) = (status_kb("VmHWM"), status_kb("VmRSS"));
    drop(out);
    println!("MEMORY {before} {peak} {after} {}", u8::from(reset));
}

/// In the parent: run `case` in a child process and read back its [`report_memory`] line.
fn child_memory(case: &str, dem: Option<&std::path::Path>) -> Memory {
    let mut cmd = std::process::Command::new(std::env::current_exe().expect("this bench"));
    cmd.env(MEMORY_CASE, case);
    if let Some(d) = dem {
        cmd.env(MEMORY_DEM, d);
    }
    let out = cmd.output().expect("cannot start the memory child");
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("MEMORY "))
        .unwrap_or_else(|| {
            panic!(
                "memory case {case} printed no MEMORY line: {}",
                String::from_utf8_lossy(&out.stderr)
            )
        });
    let v: Vec<u64> = line
        .split_whitespace()
        .map(|x| x.parse().expect("MEMORY numbers"))
        .collect();
    Memory {
        before: v[0],
        peak: v[1],
        after: v[2],
        reset: v[3] == 1,
    }
}

/// The child's side: build the inputs of `case`, then [`report_memory`] its run.
fn memory_case(case: &str) {
    let parts: Vec<&str> = case.split(':').collect();
    match parts.as_slice() {
        ["plan", kind, n] => {
            let n: usize = n.parse().expect("a hazard count");
            let spec = planner_case(kind, n);
            report_memory(|| plan_once(&spec));
        }
        ["terrain", route, step] => {
            let dem = std::env::var_os(MEMORY_DEM).expect("the tiles' folder");
            let dem = std::path::PathBuf::from(dem);
            let pts = route_points(route, step.parse().expect("a step in metres"));
            let frame = scale::corner_frame();
            let spec = TerrainSpec {
                file: Some(dem.clone()),
                ..TerrainSpec::default()
            };
            report_memory(|| {
                let t = terrain::load(&spec, &frame, 500.0, &dem).expect("the four tiles");
                let sum = profile(&*t, &pts);
                (t, sum)
            });
        }
        ["mission"] => report_memory(mission_round_trip),
        _ => panic!("unknown memory case {case}"),
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// A group for cases that take up to seconds: 10 samples, flat sampling (the same iteration
/// count in every sample), next to no warm-up; each case sets its measurement time from one
/// timed run so that the samples are one or two iterations each.
fn slow_group<'a>(
    c: &'a mut Criterion,
    name: &str,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(samples::ONE_WARM_UP_CALL);
    g
}

// -- planner vs hazards ---------------------------------------------------------------------

fn plan_once(spec: &MissionSpec) -> mavplan::plan::Plan2d {
    mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).expect("the hazard set plans")
}

/// How the sweep went: converged count, the best V̄ and its ∫ f dℓ and miss, every failure.
fn sweep_summary(plan: &mavplan::plan::Plan2d) -> String {
    let converged = plan.sweep.iter().filter(|r| r.converged).count();
    let failures: Vec<String> = plan
        .sweep
        .iter()
        .filter_map(|r| r.error.as_ref().map(|e| format!("V̄ {:.3}: {e}", r.vbar)))
        .collect();
    format!(
        "{converged}/{} V̄ converged, best V̄ {:.3}, ∫f dℓ {:.5}, miss {:.1e}{}",
        plan.sweep.len(),
        plan.best.vbar,
        plan.best.risk_integral(),
        plan.best.terminal_miss,
        if failures.is_empty() {
            String::new()
        } else {
            format!("; failed: {}", failures.join("; "))
        }
    )
}

/// The mission of a planner case: `random` (exact field), `approx` (the same fields through
/// the far-field approximation) or `split` (exact).
fn planner_case(kind: &str, n: usize) -> MissionSpec {
    let (mut spec, mode) = match kind {
        "random" => (scale::hazard_mission(n, SEED, SWEEP), FarFieldMode::Exact),
        "approx" => (
            scale::hazard_mission(n, SEED, SWEEP),
            FarFieldMode::Approximate,
        ),
        _ => (
            scale::split_hazard_mission(10, n / 10, SEED, SWEEP),
            FarFieldMode::Exact,
        ),
    };
    spec.plan.solver.far_field = mode;
    spec
}

/// The planner cases to run: `MAVPLAN_SCALE_PLAN=kind:n,kind:n` picks some (for a quick look),
/// else all. 10,000 exact sources would take about a minute per plan: measured once by hand
/// (docs/benchmarks.md), not here.
fn planner_cases() -> Vec<(&'static str, usize)> {
    let all = [
        ("random", 10),
        ("random", 100),
        ("random", 1000),
        ("approx", 10),
        ("approx", 100),
        ("approx", 1000),
        ("approx", 10_000),
        ("split", 10),
        ("split", 100),
        ("split", 1000),
    ];
    match std::env::var("MAVPLAN_SCALE_PLAN") {
        Ok(pick) => pick
            .split(',')
            .map(|c| {
                let (k, n) = c.split_once(':').expect("kind:n");
                let kind = all
                    .iter()
                    .find(|(a, _)| *a == k)
                    .expect("random, approx or split")
                    .0;
                (kind, n.parse().expect("a hazard count"))
            })
            .collect(),
        Err(_) => all.to_vec(),
    }
}

fn bench_planner(c: &mut Criterion) {
    let cases: Vec<(&str, usize, MissionSpec)> = planner_cases()
        .into_iter()
        .map(|(kind, n)| (kind, n, planner_case(kind, n)))
        .collect();
    let mut report = Vec::new();
    let mut risks = Vec::new();
    for (kind, n, spec) in &cases {
        let t = Instant::now();
        let plan = plan_once(spec);
        let once = t.elapsed();
        let summary = sweep_summary(&plan);
        risks.push((*kind, *n, plan.best.risk_integral()));
        let mut g = slow_group(c, &format!("scale/plan/{kind}"));
        g.measurement_time(once.mul_f64(13.0));
        let samples = Samples::new();
        g.bench_with_input(BenchmarkId::from_parameter(n), spec, |b, spec| {
            b.iter_custom(|iters| {
                samples.record(iters, || {
                    let t = Instant::now();
                    black_box(plan_once(spec));
                    t.elapsed()
                })
            })
        });
        g.finish();
        let Some(med) = samples.median() else {
            continue;
        };
        let mem = child_memory(&format!("plan:{kind}:{n}"), None);
        report.push((kind, *n, med, mem, summary));
    }
    println!(
        "\nplanner, {SWEEP} V̄ over [{}, {}], A = (−3, −4), B = (3, 3), seed {SEED} \
         (random: exact field; approx: the same fields through the far-field approximation; \
         split: the random 10-hazard field written as N sources, exact):",
        PATH_LENGTH[0], PATH_LENGTH[1]
    );
    for (kind, n, med, mem, summary) in &report {
        println!(
            "  {kind:>6} {n:>5} hazards: median {:9.1} ms, {:7.3} ms per hazard; {}; {summary}",
            ms(*med),
            ms(*med) / *n as f64,
            mem.show()
        );
    }
    // The approximation's answer, evaluated with the exact field, against the exact planner's.
    for &(_, n, approx) in risks.iter().filter(|r| r.0 == "approx") {
        if let Some(&(_, _, exact)) = risks.iter().find(|r| r.0 == "random" && r.1 == n) {
            println!(
                "  {n:>5} hazards: ∫f dℓ approx {approx:.9} vs exact {exact:.9}: {:+.2e} relative",
                (approx - exact) / exact
            );
        }
    }
}

// -- upload vs items ------------------------------------------------------------------------

// MAVLink's MISSION_COUNT carries a uint16, so no mission can have more than 65,535 items.
// Real autopilots hold far fewer: ArduPilot packs each item into 15 bytes of its parameter/
// mission storage, which leaves room for a few hundred items on small boards and ~700 on a
// Pixhawk-class board with 16 KB FRAM; with BRD_SD_MISSION (up to 64 kB on the microSD card) it
// holds ~4,300. A 5,000-item mission is beyond every ArduPilot board: the vehicle answers
// MISSION_COUNT with MISSION_ACK(NO_SPACE) (the link tests cover that with the mock's
// `--capacity`). The mock has no limit, so this measures mavplan and the protocol alone.

fn bench_upload(c: &mut Criterion) {
    let vehicle = Mock::start_unstored(Transport::UdpOut, &[]);
    let (runtime, mut session) = vehicle.session();
    let mut report = Vec::new();
    let mut g = slow_group(c, "scale/upload");
    for n in [500, 1000, 5000] {
        let mission = scale::long_mission(n);
        let first = runtime
            .block_on(session.upload(&mission, &mavplan::progress::Silent))
            .expect("clean upload");
        g.measurement_time(first.elapsed.mul_f64(13.0).max(Duration::from_secs(2)));
        let samples = Samples::new();
        g.bench_with_input(BenchmarkId::from_parameter(n), &mission, |b, mission| {
            b.iter_custom(|iters| {
                samples.record(iters, || {
                    let r = runtime
                        .block_on(session.upload(mission, &mavplan::progress::Silent))
                        .expect("clean upload");
                    // Every item went and the vehicle confirmed: the default timer may add a
                    // probe when the machine delays an answer, which costs time, not items.
                    assert!(
                        r.confirmed && r.items == n && r.stats.item_sends as usize >= n,
                        "{r:?}"
                    );
                    r.elapsed
                })
            })
        });
        if let Some(med) = samples.median() {
            report.push((n, med));
        }
    }
    g.finish();
    println!("\nupload to the mock, clean loopback UDP, MISSION_COUNT to ACK:");
    for (n, med) in report {
        println!(
            "  {n:>5} items: median {:8.1} ms, {:6.1} µs per item",
            ms(med),
            med.as_secs_f64() * 1e6 / n as f64
        );
    }
}

// -- terrain across four tiles --------------------------------------------------------------

/// The profile points of `route` ("1" or "4" tiles) every `step_m` metres, in map metres.
///
/// One tile: an 80 km diagonal inside N47E008. Four tiles: a straight line meets at most three
/// of the four tiles around a corner (the diagonal 47.5N 8.5E → 48.5N 9.5E runs through the
/// corner itself), so the route tours them: N47E008 → N47E009 → N48E009 → N48E008 (260 km).
fn route_points(route: &str, step_m: f64) -> Vec<[f64; 2]> {
    let frame = scale::corner_frame();
    let corners: &[(f64, f64)] = match route {
        "1" => &[(47.2, 8.2), (47.8, 8.8)],
        "4" => &scale::TOUR,
        _ => panic!("unknown route {route}"),
    };
    let map: Vec<[f64; 2]> = corners
        .iter()
        .map(|&(lat, lon)| frame.from_latlon(lat, lon))
        .collect();
    scale::along(&map, step_m)
}

fn profile(t: &dyn Terrain, pts: &[[f64; 2]]) -> f64 {
    pts.iter()
        .map(|p| t.height_m(p[0], p[1]).expect("the tiles cover the route"))
        .sum()
}

fn bench_terrain(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let dem = dir.path().join("dem");
    std::fs::create_dir(&dem).unwrap();
    scale::write_tiles(&dem, 3601);
    let frame = scale::corner_frame();
    let spec = TerrainSpec {
        file: Some("dem/".into()),
        ..TerrainSpec::default()
    };
    let load = || terrain::load(&spec, &frame, 500.0, dir.path()).expect("the four tiles");
    let cases = [("1", 30.0), ("1", 5.0), ("4", 30.0), ("4", 5.0)];
    let mut report = Vec::new();
    let mut g = slow_group(c, "scale/terrain");
    for (route, step) in cases {
        let pts = route_points(route, step);
        let t0 = Instant::now();
        black_box(profile(&*load(), &pts));
        let once = t0.elapsed();
        g.measurement_time(once.mul_f64(13.0).max(Duration::from_secs(2)));
        let samples = Samples::new();
        let id = format!(
            "load + profile, {route} tile(s), every {step} m ({} queries)",
            pts.len()
        );
        g.bench_function(&id, |b| {
            b.iter_custom(|iters| {
                samples.record(iters, || {
                    let t0 = Instant::now();
                    let t = load();
                    black_box(profile(&*t, &pts));
                    t0.elapsed()
                })
            })
        });
        let Some(med) = samples.median() else {
            continue;
        };
        let mem = child_memory(&format!("terrain:{route}:{step}"), Some(&dem));
        report.push((route, step, pts.len(), med, mem));
    }
    // The profile alone, on tiles already read.
    let pts = route_points("4", 5.0);
    let t = load();
    profile(&*t, &pts);
    let samples = Samples::new();
    g.bench_function("profile alone, 4 tiles read, every 5 m", |b| {
        b.iter_custom(|iters| {
            samples.record(iters, || {
                let t0 = Instant::now();
                black_box(profile(&*t, &pts));
                t0.elapsed()
            })
        })
    });
    g.finish();
    println!("\nterrain: four 1″ SRTM tiles (3601², 25.9 MB each) as a folder, load + profile:");
    for (route, step, n, med, mem) in &report {
        println!(
            "  {route} tile(s) touched, every {step:>2} m: {n:>6} queries, median {:7.1} ms \
             ({:5.2} µs per query with the load); {}",
            ms(*med),
            med.as_secs_f64() * 1e6 / *n as f64,
            mem.show()
        );
    }
    let Some(med) = samples.median() else { return };
    println!(
        "  profile alone, 4 tiles read, every  5 m: {:>6} queries, median {:7.1} ms ({:.3} µs \
         per query)",
        pts.len(),
        ms(med),
        med.as_secs_f64() * 1e6 / pts.len() as f64
    );
}

// -- the 5,000-item mission in files --------------------------------------------------------

const MISSION_ITEMS: usize = 5000;

/// A 5,000-item mission built, written as `.waypoints` and `.plan`, and both read back.
fn mission_round_trip() -> (
    mavplan::mission::Mission,
    String,
    String,
    Vec<mavplan::mission::MissionItem>,
    mavplan::mission::Mission,
) {
    let m = scale::long_mission(MISSION_ITEMS);
    let wp = wpl::to_string(&m.items);
    let plan = qgc::to_string(&m).expect("the mission writes as .plan");
    let a = wpl::parse(&wp).expect("reads back");
    let b = qgc::parse(&plan).expect("reads back");
    assert_eq!((a.len(), b.items.len()), (MISSION_ITEMS, MISSION_ITEMS));
    (m, wp, plan, a, b)
}

fn bench_mission_files(c: &mut Criterion) {
    let (m, wp, plan, _, _) = mission_round_trip();
    let mut g = c.benchmark_group("scale/mission-5000");
    g.sample_size(10);
    g.bench_function("build", |b| b.iter(|| scale::long_mission(MISSION_ITEMS)));
    g.bench_function("write .waypoints", |b| b.iter(|| wpl::to_string(&m.items)));
    g.bench_function("write .plan", |b| b.iter(|| qgc::to_string(&m).unwrap()));
    g.bench_function("read .waypoints", |b| b.iter(|| wpl::parse(&wp).unwrap()));
    g.bench_function("read .plan", |b| b.iter(|| qgc::parse(&plan).unwrap()));
    g.finish();
    println!(
        "\n5000-item mission: .waypoints {:.2} MB, .plan {:.2} MB; build + write both + read \
         both back: {}",
        wp.len() as f64 / 1e6,
        plan.len() as f64 / 1e6,
        child_memory("mission", None).show()
    );
}

criterion_group!(
    benches,
    bench_mission_files,
    bench_terrain,
    bench_upload,
    bench_planner
);

fn main() {
    // A child started by `child_memory` measures its one case and leaves criterion alone.
    if let Ok(case) = std::env::var(MEMORY_CASE) {
        memory_case(&case);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
