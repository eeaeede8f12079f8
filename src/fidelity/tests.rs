//! The fidelity figures against independent computations: closed-form integrals, known offsets,
//! analytic terrain, hand-made event logs.

use super::*;
use crate::flight::{Event, EventKind, TrackPoint};
use crate::geo::{Geodetic, LocalFrame};
use crate::risk::{Shape, Source};
use crate::terrain::Analytic;

const UNIT_M: f64 = 10.0;
const BASE_M: f64 = 400.0;

fn frame() -> MapFrame {
    MapFrame {
        local: LocalFrame::new(Geodetic {
            lat_deg: 47.4,
            lon_deg: 8.5,
            alt_m: BASE_M,
        }),
        unit_m: UNIT_M,
    }
}

/// A track point at map point `p` (map units), time `t`, `alt` metres AMSL, armed, flying to
/// `seq`.
fn at(p: [f64; 2], t: f64, alt: f64, seq: u16) -> TrackPoint {
    let (lat_deg, lon_deg) = frame().to_latlon(p);
    TrackPoint {
        t_s: t,
        lat_deg,
        lon_deg,
        alt_amsl_m: alt,
        rel_alt_m: alt - BASE_M,
        seq: Some(seq),
        armed: true,
    }
}

fn reached(t: f64, seq: u16) -> Event {
    Event {
        t_s: Some(t),
        kind: EventKind::Reached { seq },
    }
}

fn flight(track: Vec<TrackPoint>, events: Vec<Event>) -> Flight {
    Flight {
        vehicle: None,
        track,
        events,
        ending: Ending::Landed,
    }
}

fn wp(seq: u16, t_s: f64, map: [f64; 2]) -> RouteWaypoint {
    RouteWaypoint { seq, t_s, map }
}

fn reference<'a>(field: &'a Field, terrain: &'a Analytic, path: Vec<[f64; 2]>) -> Reference<'a> {
    let (a, b) = (path[0], path[path.len() - 1]);
    let len = (b[0] - a[0]).hypot(b[1] - a[1]) * UNIT_M;
    Reference {
        frame: frame(),
        field,
        terrain,
        risk_planned: field.path_integral(&path),
        route: vec![wp(1, 0.0, a), wp(2, len / 10.0, b)],
        path,
        flight_time_s: len / 10.0,
        clearance_m: 60.0,
        tolerance_m: 3.0,
        home: a,
    }
}

fn flat() -> Analytic {
    Analytic::new(&frame(), BASE_M, Vec::new())
}

/// Points along the x axis from `x0` to `x1` at `y`, every `dx` map units (the last at `x1`).
fn line(x0: f64, x1: f64, y: f64, dx: f64) -> Vec<[f64; 2]> {
    let n = ((x1 - x0) / dx).ceil() as usize;
    (0..=n).map(|k| [(x0 + k as f64 * dx).min(x1), y]).collect()
}

/// A flight along `pts` at 10 m/s, 60 m above the base, reaching seq 1 at the first point and
/// seq 2 at the last.
fn straight_flight(pts: &[[f64; 2]]) -> Flight {
    let mut t = 0.0;
    let mut track = Vec::new();
    for (k, &p) in pts.iter().enumerate() {
        if k > 0 {
            let q = pts[k - 1];
            t += (p[0] - q[0]).hypot(p[1] - q[1]) * UNIT_M / 10.0;
        }
        track.push(at(p, t, BASE_M + 60.0, if k == 0 { 1 } else { 2 }));
    }
    let end = t;
    flight(track, vec![reached(0.0, 1), reached(end, 2)])
}

#[test]
fn risk_through_a_rational_centre_is_the_arctangent() {
    // f = a / (b + x²) on the x axis: ∫_{−L}^{L} f dx = 2 a / √b · atan(L / √b).
    let (a, b, l) = (3.0, 0.5, 4.0);
    let field = Field::new(vec![Source::new(
        [0.0, 0.0],
        a,
        b,
        1.0,
        2.0,
        0.0,
        Shape::Rational,
    )]);
    let exact = 2.0 * a / b.sqrt() * (l / b.sqrt()).atan();
    let terrain = flat();
    let r = reference(&field, &terrain, vec![[-l, 0.0], [l, 0.0]]);
    // Track points 3.7 m apart: none falls on the centre.
    let fl = straight_flight(&line(-l, l, 0.0, 0.37));
    let fid = assess(&fl, &r).unwrap();
    let flown = fid.risk_flown.unwrap();
    assert!((flown - exact).abs() < 1e-7 * exact, "{flown} vs {exact}");
    assert!((fid.risk_planned - exact).abs() < 1e-8 * exact);
    assert!((fid.risk_ratio.unwrap() - 1.0).abs() < 1e-7);
    assert!(fid.cross_track_max_m.unwrap() < 1e-6);
    assert!(fid.route_complete && fid.route_start_reached);
    assert_eq!(fid.route_points, fl.track.len());
}

#[test]
fn risk_along_matches_an_independent_quadrature_off_centre() {
    // A rotated, anisotropic source crossed off centre: against 200 000 midpoint panels.
    let field = Field::new(vec![Source::new(
        [0.4, -0.3],
        2.0,
        1.0,
        3.0,
        0.5,
        35.0,
        Shape::Rational,
    )]);
    let (p, q): ([f64; 2], [f64; 2]) = ([-3.0, 1.0], [2.5, -1.5]);
    let n = 200_000;
    let len = (q[0] - p[0]).hypot(q[1] - p[1]);
    let mid: f64 = (0..n)
        .map(|k| {
            let t = (k as f64 + 0.5) / n as f64;
            field.value([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])])
        })
        .sum::<f64>()
        * len
        / n as f64;
    let ours = risk_along(&field, &[p, q], 0.01);
    assert!((ours - mid).abs() < 1e-9 * mid, "{ours} vs {mid}");
}

#[test]
fn cross_track_of_an_offset_track_is_the_offset() {
    let field = Field::default();
    let terrain = flat();
    let r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    // 3.5 m north of the path all along.
    let fid = assess(&straight_flight(&line(0.0, 10.0, 0.35, 0.5)), &r).unwrap();
    assert!((fid.cross_track_max_m.unwrap() - 3.5).abs() < 1e-6);
    assert!((fid.cross_track_p95_m.unwrap() - 3.5).abs() < 1e-6);
    // Twenty points 0.1, 0.2, … 2.0 m off: the max is 2.0, the nearest-rank 95th percentile 1.9.
    let pts: Vec<[f64; 2]> = (1..=20)
        .map(|k| {
            [
                k as f64 * 0.4,
                if k % 2 == 0 { 1.0 } else { -1.0 } * k as f64 * 0.01,
            ]
        })
        .collect();
    let fid = assess(&straight_flight(&pts), &r).unwrap();
    assert!((fid.cross_track_max_m.unwrap() - 2.0).abs() < 1e-6);
    assert!((fid.cross_track_p95_m.unwrap() - 1.9).abs() < 1e-6);
    // Along-path distance: the projection of each point onto the path, in metres.
    for (p, fit) in pts.iter().zip(&fid.points) {
        assert!((fit.along_m - p[0] * UNIT_M).abs() < 1e-6);
    }
}

#[test]
fn least_height_is_found_between_track_points() {
    // A rational bump at x = 5 (map units): peak height 10 · 2 / 0.5 = 40 m above the base.
    let bump = Source::new([5.0, 0.0], 2.0, 0.5, 1.0, 1.0, 0.0, Shape::Rational);
    let terrain = Analytic::new(&frame(), BASE_M, vec![bump]);
    let field = Field::default();
    let r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    // Track points only at the ends, 100 m apart; the 5 m samples put one on the peak.
    let fl = straight_flight(&[[0.0, 0.0], [10.0, 0.0]]);
    let fid = assess(&fl, &r).unwrap();
    let peak = BASE_M + UNIT_M * 2.0 / 0.5;
    assert!((fid.min_height_route_m.unwrap() - (BASE_M + 60.0 - peak)).abs() < 1e-9);
    assert!((fid.points[0].terrain_m.unwrap() - (BASE_M + UNIT_M * 2.0 / 25.5)).abs() < 1e-9);
    assert!((fid.points[0].height_m.unwrap() - (60.0 - UNIT_M * 2.0 / 25.5)).abs() < 1e-9);
    assert_eq!(fid.height_floor_m, 57.0);
    assert_eq!(fid.terrain_missing, 0);
}

#[test]
fn least_height_of_the_flight_counts_only_airborne_points() {
    let field = Field::default();
    let terrain = flat();
    let r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    let mut fl = straight_flight(&line(0.0, 10.0, 0.0, 1.0));
    // On the ground before arming, then a low pass on the way home, then landed.
    let mut ground = at([-1.0, 0.0], -5.0, BASE_M, 0);
    ground.armed = false;
    fl.track.insert(0, ground);
    fl.track.push(at([11.0, 0.0], 11.0, BASE_M + 7.5, 3));
    fl.track.push(at([11.5, 0.0], 12.0, BASE_M + 0.5, 3));
    let fid = assess(&fl, &r).unwrap();
    assert!((fid.min_height_route_m.unwrap() - 60.0).abs() < 1e-9);
    assert!((fid.min_height_flight_m.unwrap() - 7.5).abs() < 1e-9);
    assert!(!fid.points[0].on_route && !fid.points[fl.track.len() - 1].on_route);
}

#[test]
fn arrivals_are_counted_from_the_start_reached() {
    let field = Field::default();
    let terrain = flat();
    let mut r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    r.route = vec![
        wp(2, 1.0, [0.0, 0.0]),
        wp(3, 6.0, [5.0, 0.0]),
        wp(4, 11.0, [10.0, 0.0]),
    ];
    r.flight_time_s = 10.0;
    let track: Vec<TrackPoint> = (0..=14)
        .map(|k| {
            at(
                [(k as f64 - 2.0).clamp(0.0, 10.0), 0.0],
                100.0 + k as f64,
                460.0,
                2,
            )
        })
        .collect();
    let fl = flight(
        track,
        vec![reached(102.0, 2), reached(108.0, 3), reached(113.0, 4)],
    );
    let fid = assess(&fl, &r).unwrap();
    let flown: Vec<Option<f64>> = fid.arrivals.iter().map(|a| a.flown_s).collect();
    let planned: Vec<f64> = fid.arrivals.iter().map(|a| a.planned_s).collect();
    assert_eq!(flown, [Some(0.0), Some(6.0), Some(11.0)]);
    assert_eq!(planned, [0.0, 5.0, 10.0]);
    assert_eq!(fid.route_time_s, Some(11.0));
    assert_eq!(fid.planned_route_time_s, 10.0);
    assert_eq!(fid.flight_time_s, 10.0);
    assert_eq!((fid.waypoints_reached, fid.waypoints_planned), (3, 3));
    // Reached seq 3 at t = 108: the vehicle was at x = 6, 1 map unit past it.
    assert!((fid.arrivals[1].miss_m.unwrap() - UNIT_M).abs() < 1e-6);
    assert_eq!(
        (fid.route_begin_t_s, fid.route_end_t_s),
        (Some(102.0), Some(113.0))
    );
    assert_eq!(fid.route_points, 12);
}

#[test]
fn an_incomplete_route_runs_to_the_end_of_the_track() {
    let field = Field::default();
    let terrain = flat();
    let r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    let mut fl = straight_flight(&line(0.0, 6.0, 0.0, 1.0));
    fl.events.truncate(1);
    fl.ending = Ending::LinkLost { silent_s: 5.0 };
    fl.events.push(Event {
        t_s: Some(3.0),
        kind: EventKind::Mode {
            number: 6,
            name: "RTL".into(),
        },
    });
    let fid = assess(&fl, &r).unwrap();
    assert!(!fid.route_complete);
    assert_eq!(fid.route_time_s, Some(6.0));
    assert_eq!(fid.arrivals[1].flown_s, None);
    assert_eq!(fid.waypoints_reached, 1);
    assert_eq!(fid.ending, Ending::LinkLost { silent_s: 5.0 });
    assert_eq!(
        fid.modes,
        [ModeChange {
            t_s: Some(3.0),
            name: "RTL".into()
        }]
    );
    let json = serde_json::to_value(&fid).unwrap();
    assert_eq!(json["arrivals"][1]["flown_s"], serde_json::Value::Null);
    assert_eq!(json["ending"]["reason"], "link_lost");
    assert!(json.get("points").is_none());
}

#[test]
fn a_start_not_reported_begins_where_the_route_is_flown() {
    let field = Field::default();
    let terrain = flat();
    let r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    let mut fl = straight_flight(&line(0.0, 10.0, 0.0, 1.0));
    fl.track[0].seq = Some(1);
    fl.track[1].seq = Some(1);
    fl.events.remove(0);
    let fid = assess(&fl, &r).unwrap();
    assert!(!fid.route_start_reached && fid.route_complete);
    assert_eq!(fid.route_begin_t_s, Some(fl.track[2].t_s));
    // Never flown towards the route at all: the flight figures remain, the route's are null.
    let mut away = fl.clone();
    away.events.clear();
    for p in &mut away.track {
        p.seq = Some(1);
    }
    let fid = assess(&away, &r).unwrap();
    assert_eq!(fid.risk_flown, None);
    assert_eq!(fid.route_time_s, None);
    assert!((fid.min_height_flight_m.unwrap() - 60.0).abs() < 1e-9);
}

#[test]
fn an_empty_track_cannot_be_assessed() {
    let field = Field::default();
    let terrain = flat();
    let r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    let err = assess(&flight(Vec::new(), Vec::new()), &r).unwrap_err();
    assert_eq!(err, FidelityError::NoPosition { points: 0 });
    assert!(err.to_string().contains("no position report"));
    let mut no_route = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    no_route.route.clear();
    let fl = straight_flight(&[[0.0, 0.0], [1.0, 0.0]]);
    assert!(matches!(
        assess(&fl, &no_route),
        Err(FidelityError::Reference { .. })
    ));
}

#[test]
fn the_way_home_is_judged_off_the_route_and_home_itself_is_not() {
    // Over flat ground at BASE_M: the route at 60 m; then back home at 20 m and a landing.
    let terrain = flat();
    let field = Field::new(Vec::new());
    let r = reference(&field, &terrain, vec![[0.0, 0.0], [10.0, 0.0]]);
    let (a, b) = (r.route[0].map, r.route[1].map);
    let at = |t: f64, m: [f64; 2], h: f64| {
        let (lat_deg, lon_deg) = r.frame.to_latlon(m);
        TrackPoint {
            t_s: t,
            lat_deg,
            lon_deg,
            alt_amsl_m: BASE_M + h,
            rel_alt_m: h,
            seq: None,
            armed: true,
        }
    };
    let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let track = vec![
        at(0.0, a, 2.0),    // the climb at home: not judged off the route
        at(1.0, a, 60.0),   // the start reached
        at(2.0, b, 60.0),   // the goal reached
        at(3.0, mid, 20.0), // the way home, 20 m up
        at(4.0, a, 0.5),    // landed at home
    ];
    let flight = flight(track, vec![reached(1.0, 1), reached(2.0, 2)]);
    let f = assess(&flight, &r).unwrap();
    assert!((f.min_height_route_m.unwrap() - 60.0).abs() < 1e-6);
    // Off the route only the report on the way home counts (the lines to the goal and on
    // to home end at points that are on the route or at home): 20 m.
    let off = f.min_height_off_route_m.unwrap();
    assert!((off - 20.0).abs() < 1e-6, "{off}");
    // The whole airborne flight has the climb at home, 2 m up (the landed report at 0.5 m is
    // not airborne).
    assert!((f.min_height_flight_m.unwrap() - 2.0).abs() < 1e-6);
}
