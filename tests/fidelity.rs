//! End to end without a vehicle: a synthetic flight that flies the planned legs of the paper's
//! example exactly at the planned times, judged against its plan, and its files.

use mavplan::fidelity::{self, Fidelity};
use mavplan::flight::{Ending, Event, EventKind, Flight, TrackPoint};
use mavplan::pipeline::{self, Planned};
use mavplan::progress::Silent;
use mavplan::summary::Summary;
use mavplan::{flight, spec};
use mavplan_testkit::repo;

/// The vehicle's clock when the route begins: the flight watch records boot time.
const BOOT_S: f64 = 250.0;

fn planned(name: &str) -> Planned {
    let spec = spec::load(&repo().join("missions").join(format!("{name}.toml"))).unwrap();
    pipeline::plan_mission(spec, &Silent).unwrap()
}

/// A flight along the straight legs of `p` at the planned times (a point every `step_s` and
/// one at every waypoint), after a climb from home, then a straight transit home at the goal's
/// altitude and a descent to land.
fn synthetic(p: &Planned, step_s: f64) -> Flight {
    let frame = &p.spec.frame;
    let home = p.home;
    let seqs = p.waypoint_seqs();
    let mut track = Vec::new();
    let mut events = Vec::new();
    let point = |t: f64, en: [f64; 2], alt: f64, seq: usize, armed: bool| {
        let (lat_deg, lon_deg) = frame.local.map_to_latlon(en[0], en[1]);
        TrackPoint {
            t_s: t,
            lat_deg,
            lon_deg,
            alt_amsl_m: alt,
            rel_alt_m: alt - home.alt_m,
            seq: Some(seq as u16),
            armed,
        }
    };
    let w0 = &p.waypoints[0];
    let start = [w0.east_m, w0.north_m];
    // On the ground, then armed, a climb of 20 s to the first waypoint's altitude.
    track.push(point(BOOT_S - 30.0, start, home.alt_m, 1, false));
    events.push(Event {
        t_s: Some(BOOT_S - 30.0),
        kind: EventKind::Mode {
            number: flight::mode::copter::GUIDED,
            name: "GUIDED".into(),
        },
    });
    for k in 0..=20 {
        let alt = home.alt_m + (w0.alt_amsl_m - home.alt_m) * f64::from(k) / 20.0;
        track.push(point(BOOT_S - 20.0 + f64::from(k), start, alt, 1, true));
    }
    events.push(Event {
        t_s: Some(BOOT_S),
        kind: EventKind::Reached {
            seq: seqs[0] as u16,
        },
    });
    // The legs, at the planned times.
    for (k, leg) in p.waypoints.windows(2).enumerate() {
        let (a, b) = (&leg[0], &leg[1]);
        let n = ((b.t_s - a.t_s) / step_s).ceil().max(1.0) as usize;
        for i in 1..=n {
            let s = i as f64 / n as f64;
            let en = [
                a.east_m + s * (b.east_m - a.east_m),
                a.north_m + s * (b.north_m - a.north_m),
            ];
            let alt = a.alt_amsl_m + s * (b.alt_amsl_m - a.alt_amsl_m);
            let t = BOOT_S + a.t_s + s * (b.t_s - a.t_s) - w0.t_s;
            track.push(point(t, en, alt, seqs[k + 1], true));
        }
        events.push(Event {
            t_s: Some(track.last().unwrap().t_s),
            kind: EventKind::Reached {
                seq: seqs[k + 1] as u16,
            },
        });
    }
    // Home at the goal's altitude, and down.
    let goal = p.waypoints.last().unwrap();
    let rtl = seqs.last().unwrap() + 1;
    let home_en = frame.local.geodetic_to_enu(home);
    let (t0, from) = (track.last().unwrap().t_s, [goal.east_m, goal.north_m]);
    for k in 1..=60 {
        let s = f64::from(k) / 60.0;
        let en = [
            from[0] + s * (home_en[0] - from[0]),
            from[1] + s * (home_en[1] - from[1]),
        ];
        track.push(point(t0 + f64::from(k), en, goal.alt_amsl_m, rtl, true));
    }
    let hover = goal.alt_amsl_m;
    for k in 1..=20 {
        let alt = hover + (home.alt_m - hover) * f64::from(k) / 20.0;
        let en = [home_en[0], home_en[1]];
        track.push(point(t0 + 60.0 + f64::from(k), en, alt, rtl, k < 20));
    }
    Flight {
        vehicle: Some(mavplan::mission::Vehicle::Copter),
        track,
        events,
        ending: Ending::Landed,
    }
}

fn assess(p: &Planned, f: &Flight) -> Fidelity {
    fidelity::assess(f, &pipeline::reference(p)).unwrap()
}

#[test]
fn flying_the_legs_at_the_planned_times_matches_the_plan() {
    let p = planned("paper-fig2");
    let fl = synthetic(&p, 0.5);
    let f = assess(&p, &fl);
    let ratio = f.risk_ratio.unwrap();
    // The legs cut the smooth path's corners: their ∫ f dℓ is the summary's legs figure.
    assert!((ratio - 1.0).abs() < 0.01, "risk ratio {ratio}");
    assert!(
        (f.risk_flown.unwrap() - p.legs.risk).abs() < 1e-4 * p.legs.risk,
        "{} vs legs {}",
        f.risk_flown.unwrap(),
        p.legs.risk
    );
    let tol = p.spec.legs.tolerance_m;
    assert!(f.cross_track_max_m.unwrap() <= tol, "{f:?}");
    assert!(f.cross_track_p95_m.unwrap() <= f.cross_track_max_m.unwrap());
    assert!(f.route_complete && f.route_start_reached);
    assert_eq!(f.waypoints_reached, p.waypoints.len());
    for (a, w) in f.arrivals.iter().zip(&p.waypoints) {
        let planned = w.t_s - p.waypoints[0].t_s;
        assert!((a.planned_s - planned).abs() < 1e-9);
        assert!((a.flown_s.unwrap() - planned).abs() < 1e-6, "{a:?}");
        assert!(a.miss_m.unwrap() < 0.01, "{a:?}");
    }
    assert!((f.route_time_s.unwrap() - f.planned_route_time_s).abs() < 1e-6);
    assert_eq!(f.flight_time_s, p.plan.timing.flight_time_s);
    // The legs keep the clearance the plan reports, sampled the same way within a metre.
    let route = f.min_height_route_m.unwrap();
    assert!((route - p.legs.min_clearance_m).abs() < 1.0, "{route}");
    assert!(route >= f.height_floor_m);
    // The whole flight includes the climb: its least height is just above the 1 m threshold.
    assert!(f.min_height_flight_m.unwrap() < route);
    assert_eq!(f.modes.len(), 1);
    // Along-path distances run from 0 to the path's length over the route.
    let length_m = p.plan.best.vbar * p.spec.frame.unit_m;
    let on: Vec<f64> = f
        .points
        .iter()
        .filter(|q| q.on_route)
        .map(|q| q.along_m)
        .collect();
    assert!(on[0] < 1.0 && (on[on.len() - 1] - length_m).abs() < 1.0);
}

#[test]
fn the_flown_files_and_the_summary_carry_the_figures() {
    let p = planned("paper-fig2");
    let fl = synthetic(&p, 0.5);
    let f = assess(&p, &fl);
    let out = std::path::Path::new("out");
    let files = pipeline::render_flown(&p, &fl, &f, out).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|(path, _)| path.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "paper-fig2-flown.csv",
            "paper-fig2-flown.geojson",
            "paper-fig2-flown-map.svg",
            "paper-fig2-flown-profile.svg"
        ]
    );
    let text = |i: usize| String::from_utf8(files[i].1.clone()).unwrap();
    let csv = text(0);
    assert_eq!(csv.lines().count(), fl.track.len() + 1);
    let on_route = csv.lines().skip(1).filter(|l| l.ends_with(",1")).count();
    assert_eq!(on_route, f.route_points);
    let geo: serde_json::Value = serde_json::from_str(&text(1)).unwrap();
    let features = geo["features"].as_array().unwrap();
    assert_eq!(features.len(), 1 + p.waypoints.len());
    let track = &features[0];
    assert_eq!(
        track["geometry"]["coordinates"].as_array().unwrap().len(),
        fl.track.len()
    );
    assert_eq!(track["properties"]["route_complete"], true);
    assert_eq!(track["properties"]["risk_ratio"], f.risk_ratio.unwrap());
    for i in [2, 3] {
        let svg = text(i);
        roxmltree::Document::parse(&svg).unwrap();
        assert!(svg.contains("flown"), "{}", names[i]);
        assert!(svg.contains("planned"), "{}", names[i]);
    }
    if let Ok(dir) = std::env::var("MAVPLAN_FLOWN_OUT") {
        for (path, bytes) in &files {
            std::fs::write(
                std::path::Path::new(&dir).join(path.file_name().unwrap()),
                bytes,
            )
            .unwrap();
        }
    }

    let plain = Summary::new(&p, &[]);
    let json = serde_json::to_value(&plain).unwrap();
    assert!(json.get("fidelity").is_none());
    let with = plain.with_fidelity(f);
    let json = serde_json::to_value(&with).unwrap();
    let fid = &json["fidelity"];
    for key in [
        "risk_flown",
        "risk_planned",
        "risk_ratio",
        "cross_track_max_m",
        "cross_track_p95_m",
        "min_height_route_m",
        "min_height_flight_m",
        "route_time_s",
        "planned_route_time_s",
        "flight_time_s",
        "route_complete",
    ] {
        assert!(!fid[key].is_null(), "{key}");
    }
    assert_eq!(fid["arrivals"].as_array().unwrap().len(), p.waypoints.len());
    assert_eq!(fid["ending"]["reason"], "landed");
    let report = with.report();
    assert!(report.contains("16/16 waypoints reached"), "{report}");
    assert!(report.contains("vs planned 5.69836"), "{report}");
    if std::env::var("MAVPLAN_FLOWN_OUT").is_ok() {
        println!("{report}");
    }
}

#[test]
fn a_flight_cut_short_reports_the_route_not_completed() {
    let p = planned("paper-fig2");
    let mut fl = synthetic(&p, 0.5);
    // The link is lost halfway along the route.
    let half = p.waypoints[p.waypoints.len() / 2].t_s + BOOT_S;
    fl.track.retain(|q| q.t_s <= half);
    fl.events.retain(|e| e.t_s.is_some_and(|t| t <= half));
    fl.ending = Ending::LinkLost { silent_s: 10.0 };
    let f = assess(&p, &fl);
    assert!(!f.route_complete);
    assert!(f.waypoints_reached < p.waypoints.len() && f.waypoints_reached > 1);
    assert!(f.risk_ratio.unwrap() < 1.0);
    assert!(f.arrivals.last().unwrap().flown_s.is_none());
    let report = Summary::new(&p, &[]).with_fidelity(f).report();
    assert!(report.contains("route not completed"), "{report}");
    assert!(report.contains("link lost"), "{report}");
}

#[test]
fn a_flight_over_a_dem_matches_its_plan() {
    let p = planned("zurich-dem");
    let fl = synthetic(&p, 0.5);
    let f = assess(&p, &fl);
    let ratio = f.risk_ratio.unwrap();
    assert!((ratio - 1.0).abs() < 0.01, "risk ratio {ratio}");
    assert!(
        f.cross_track_max_m.unwrap() <= p.spec.legs.tolerance_m,
        "{f:?}"
    );
    let route = f.min_height_route_m.unwrap();
    assert!(
        (route - p.legs.min_clearance_m).abs() < 1.0,
        "{route} vs {}",
        p.legs.min_clearance_m
    );
    assert!(f.route_complete && f.waypoints_reached == p.waypoints.len());
    if let Ok(dir) = std::env::var("MAVPLAN_FLOWN_OUT") {
        let files = pipeline::render_flown(&p, &fl, &f, std::path::Path::new(&dir)).unwrap();
        for (path, bytes) in &files {
            std::fs::write(path, bytes).unwrap();
        }
        println!("{}", Summary::new(&p, &[]).with_fidelity(f).report());
    }
}
