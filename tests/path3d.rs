//! The 3D path, its waypoints and its mission items, end to end on synthetic 2D paths over
//! analytic terrain, with every leg checked again here by an independent dense walk.

use mavplan::geo::MapFrame;
use mavplan::mission::{self, cmd};
use mavplan::mission::{AltFrame, Finish, Home, ItemOptions};
use mavplan::path3d::{self, Path3d};
use mavplan::path3d::{AltitudeMode, AltitudeOptions};
use mavplan::risk::{Field, Shape, Source};
use mavplan::terrain::{Analytic, Terrain};
use mavplan::waypoints::LegLimits;
use mavplan::waypoints::{self, Waypoint};
use mavplan_testkit::relief::{hills, s_curve};
use mavplan_testkit::zurich;

const UNIT_M: f64 = 100.0;

fn frame() -> MapFrame {
    zurich(UNIT_M)
}

fn hazards() -> Field {
    Field::new(vec![
        Source::new([8.0, 0.0], 4.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
        Source::new([22.0, -1.0], 2.0, 0.5, 1.0, 2.0, 30.0, Shape::Rational),
        Source::new([30.0, 2.0], 1.0, 1.0, 0.5, 0.5, 0.0, Shape::Gaussian),
    ])
}

/// `n` points equally spaced in arc length along the curve `f(u)`, u ∈ [0, 1] (what the 2D
/// planner delivers).
fn equal_arc(n: usize, f: impl Fn(f64) -> [f64; 2]) -> Vec<[f64; 2]> {
    let fine = 200 * n;
    let pts: Vec<[f64; 2]> = (0..=fine).map(|i| f(i as f64 / fine as f64)).collect();
    let mut cum = vec![0.0];
    for w in pts.windows(2) {
        cum.push(cum.last().unwrap() + (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]));
    }
    let total = *cum.last().unwrap();
    let mut out = Vec::with_capacity(n);
    let mut k = 0;
    for i in 0..n {
        let s = total * i as f64 / (n - 1) as f64;
        while k + 1 < fine && cum[k + 1] < s {
            k += 1;
        }
        let u = ((s - cum[k]) / (cum[k + 1] - cum[k])).clamp(0.0, 1.0);
        out.push([
            pts[k][0] + u * (pts[k + 1][0] - pts[k][0]),
            pts[k][1] + u * (pts[k + 1][1] - pts[k][1]),
        ]);
    }
    out
}

/// About 5 km of S-curves (radius down to ~190 m) through the hills.
fn curvy() -> Vec<[f64; 2]> {
    equal_arc(2001, s_curve)
}

fn altitude() -> AltitudeOptions {
    AltitudeOptions {
        mode: AltitudeMode::Terrain,
        clearance_m: 60.0,
        max_climb_deg: 12.0,
        alt_m: None,
    }
}

fn wp_spec() -> LegLimits {
    LegLimits {
        tolerance_m: 3.0,
        max_spacing_m: 250.0,
    }
}

/// Distance from p to the segment a–b in the plane, and where along it (0..1) the foot is.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, f64) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let u = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
    let (fx, fy) = (a[0] + u * dx, a[1] + u * dy);
    ((p[0] - fx).hypot(p[1] - fy), u)
}

/// Walk every leg at 0.25 m: clearance against the model, distance of the smooth curve from
/// the leg, length and climb. Returns the least clearance and the largest deviations.
fn independent_check(
    p: &Path3d,
    wps: &[Waypoint],
    terrain: &dyn Terrain,
    spec: &LegLimits,
) -> (f64, f64, f64) {
    let (mut min_clear, mut max_h, mut max_v) = (f64::INFINITY, 0.0f64, 0.0f64);
    let step = 0.25;
    for w in wps.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let (pa, pb) = ([a.east_m, a.north_m], [b.east_m, b.north_m]);
        let lh = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
        let len = lh.hypot(b.alt_amsl_m - a.alt_amsl_m);
        assert!(len <= spec.max_spacing_m * (1.0 + 1e-9), "leg of {len} m");
        let climb = (b.alt_amsl_m - a.alt_amsl_m).abs().atan2(lh).to_degrees();
        assert!(climb <= p.climb_limit_deg + 1e-9, "leg climbs {climb}°");
        let n = (lh / step).ceil() as usize;
        for q in 0..=n {
            let u = q as f64 / n as f64;
            let (e, no) = (pa[0] + u * (pb[0] - pa[0]), pa[1] + u * (pb[1] - pa[1]));
            let z = a.alt_amsl_m + u * (b.alt_amsl_m - a.alt_amsl_m);
            min_clear = min_clear.min(z - terrain.height_m(e, no).unwrap());
        }
        let m = ((b.dist_m - a.dist_m) / step).ceil() as usize;
        for q in 0..=m {
            let c = p.at(a.dist_m + (b.dist_m - a.dist_m) * q as f64 / m as f64);
            let (dh, u) = to_segment([c.east_m, c.north_m], pa, pb);
            let dv = (c.alt_m - (a.alt_amsl_m + u * (b.alt_amsl_m - a.alt_amsl_m))).abs();
            max_h = max_h.max(dh);
            max_v = max_v.max(dv);
        }
    }
    (min_clear, max_h, max_v)
}

#[test]
fn curvy_route_legs_hold_every_criterion() {
    let f = frame();
    let t = hills(&f);
    let route = curvy();
    let p = path3d::build(&route, &f, &t, &altitude(), 14.0).unwrap();
    let spec = wp_spec();
    let wps = waypoints::select(&p, &t, &spec).unwrap();
    let field = hazards();
    let report = waypoints::check_legs(&wps, &t, &field).unwrap();
    let smooth_risk = field.path_integral(&route);
    eprintln!(
        "curvy: {:.0} m horizontal, {:.0} m 3D, {:.1} s at 14 m/s, {} samples, {} waypoints; \
         legs: min clearance {:.2} m, max climb {:.2}°, \
         longest {:.1} m; smooth max climb {:.2}°; risk legs {:.5} vs path {:.5}",
        p.horizontal_length_m,
        p.length_m,
        p.flight_time_s,
        p.points.len(),
        wps.len(),
        report.min_clearance_m,
        report.max_climb_deg,
        report.longest_leg_m,
        p.max_climb_deg,
        report.risk,
        smooth_risk,
    );
    assert!((4500.0..5500.0).contains(&p.horizontal_length_m));
    // The profile keeps the clearance exactly where it binds, and the climb limit binds too.
    assert!((p.min_clearance_m - 60.0).abs() < 1e-9);
    assert!(p.profile_max_climb_deg > p.profile_limit_deg - 1e-6);
    // First and last waypoints at start and goal.
    let (first, last) = (wps[0], *wps.last().unwrap());
    assert_eq!((first.index, first.map), (0, route[0]));
    assert_eq!(last.map, *route.last().unwrap());
    assert_eq!(last.index, p.points.len() - 1);
    assert!((last.t_s - p.flight_time_s).abs() < 1e-9);
    // Each waypoint's numbers against the model and the frame, independently.
    for w in &wps {
        let (lat, lon) = f.to_latlon(w.map);
        assert!((w.lat_deg - lat).abs() < 1e-12 && (w.lon_deg - lon).abs() < 1e-12);
        let h = t.height_m(w.east_m, w.north_m).unwrap();
        assert!((w.alt_terrain_m - (w.alt_amsl_m - h)).abs() < 1e-9);
        assert!(w.alt_terrain_m >= 60.0 - 1e-9);
    }
    for w in wps.windows(2) {
        assert!(w[1].t_s > w[0].t_s && w[1].index > w[0].index);
    }
    // Every leg, walked again at 0.25 m.
    let (min_clear, max_h, max_v) = independent_check(&p, &wps, &t, &spec);
    eprintln!("independent: min clearance {min_clear:.3} m, off path {max_h:.3} m horizontally, {max_v:.3} m vertically");
    assert!(min_clear >= 60.0 - 3.0 - 1e-3, "{min_clear}");
    assert!(
        max_h <= 3.0 + 1e-3 && max_v <= 3.0 + 1e-3,
        "{max_h} {max_v}"
    );
    // The report agrees with the walk, and flies the planned risk within 1 %.
    assert!((report.min_clearance_m - min_clear).abs() < 0.01);
    assert!(report.max_climb_deg <= 12.0 + 1e-9);
    assert_eq!(report.legs, wps.len() - 1);
    assert!((report.risk - smooth_risk).abs() <= 0.01 * smooth_risk);
    // The greedy choice is tight: dropping any inner waypoint breaks a criterion.
    for k in 1..wps.len() - 1 {
        let fault =
            waypoints::leg_fault(&p, &t, &spec, wps[k - 1].index, wps[k + 1].index).unwrap();
        assert!(fault.is_some(), "waypoint {k} could go");
    }
}

#[test]
fn a_straight_flat_route_needs_only_the_spacing() {
    let f = frame();
    let flat = Analytic::new(&f, 488.0, vec![]);
    let route = equal_arc(2001, |u| [40.0 * u, 30.0 * u]); // 5 km
    let p = path3d::build(&route, &f, &flat, &altitude(), 14.0).unwrap();
    let spec = wp_spec();
    let straight = waypoints::select(&p, &flat, &spec).unwrap();
    let step = p.points[1].dist_m - p.points[0].dist_m;
    // 1.25 m samples divide 250 m: exactly the 20 legs the spacing forces.
    assert!((step - 1.25).abs() < 1e-9, "{step}");
    let fewest = (5000.0f64 / 250.0).ceil() as usize + 1;
    eprintln!("straight flat: {} waypoints", straight.len());
    assert_eq!(straight.len(), fewest);
    // The same route over the hills (gentle along this line: no fewer), and the curvy route
    // over them: more.
    let t = hills(&f);
    let p = path3d::build(&route, &f, &t, &altitude(), 14.0).unwrap();
    let hilly = waypoints::select(&p, &t, &spec).unwrap();
    let p = path3d::build(&curvy(), &f, &t, &altitude(), 14.0).unwrap();
    let curvy = waypoints::select(&p, &t, &spec).unwrap();
    eprintln!(
        "straight hilly: {}, curvy hilly: {}",
        hilly.len(),
        curvy.len()
    );
    assert!(straight.len() <= hilly.len() && hilly.len() < curvy.len());
}

#[test]
fn fixed_altitude_flies_level_legs() {
    let f = frame();
    let t = hills(&f);
    let route = curvy();
    let top = route
        .iter()
        .map(|q| t.height_m(q[0] * UNIT_M, q[1] * UNIT_M).unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    let fixed = AltitudeOptions {
        mode: AltitudeMode::Fixed,
        alt_m: Some(top + 100.0),
        ..altitude()
    };
    let p = path3d::build(&route, &f, &t, &fixed, 14.0).unwrap();
    let spec = wp_spec();
    let wps = waypoints::select(&p, &t, &spec).unwrap();
    let r = waypoints::check_legs(&wps, &t, &Field::default()).unwrap();
    assert!(wps.iter().all(|w| w.alt_amsl_m == top + 100.0));
    assert!(r.max_climb_deg == 0.0 && r.min_clearance_m >= 100.0 - 1e-6 - 3.0);
    let (min_clear, max_h, _) = independent_check(&p, &wps, &t, &spec);
    assert!(min_clear >= 97.0 - 1e-3 && max_h <= 3.0 + 1e-3);
    // Too low: refused, naming the key.
    let low = AltitudeOptions {
        alt_m: Some(top + 10.0),
        ..fixed
    };
    let err = path3d::build(&route, &f, &t, &low, 14.0)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("altitude.alt_m") && err.contains("50.0 m too close"),
        "{err}"
    );
}

#[test]
fn mission_items_fly_the_waypoints() {
    let f = frame();
    let t = hills(&f);
    let p = path3d::build(&curvy(), &f, &t, &altitude(), 14.0).unwrap();
    let wps = waypoints::select(&p, &t, &wp_spec()).unwrap();
    let home = f.local.origin();
    let home_terrain = t.height_m(0.0, 0.0).unwrap();
    for (af, frame_no) in [
        (AltFrame::Relative, 3),
        (AltFrame::Amsl, 0),
        (AltFrame::Terrain, 10),
    ] {
        let spec = ItemOptions {
            frame: af,
            takeoff_alt_m: 30.0,
            finish: Finish::Rtl,
            vehicle: mavplan::mission::Vehicle::Copter,
            home: Home::Origin,
            climb_limit_deg: 12.0,
        };
        let m = mission::build(home, home_terrain, &wps, 14.0, &spec, None);
        assert_eq!(m.items.len(), 3 + wps.len() + 1);
        // Home, takeoff, the first waypoint, the speed, the other waypoints, RTL.
        assert_eq!(m.items[3].command, cmd::DO_CHANGE_SPEED);
        let nav: Vec<_> = m.items[2..3 + wps.len()]
            .iter()
            .filter(|i| i.command == cmd::NAV_WAYPOINT)
            .collect();
        assert_eq!(nav.len(), wps.len());
        for (item, w) in nav.into_iter().zip(&wps) {
            assert_eq!((item.command, item.frame), (cmd::NAV_WAYPOINT, frame_no));
            // Position to the wire's 1e-7°, altitude to f32.
            assert!((item.lat_deg() - w.lat_deg).abs() <= 0.5e-7 + 1e-12);
            assert!((item.lon_deg() - w.lon_deg).abs() <= 0.5e-7 + 1e-12);
            let want = match af {
                AltFrame::Relative => w.alt_amsl_m - home.alt_m,
                AltFrame::Amsl => w.alt_amsl_m,
                AltFrame::Terrain => w.alt_amsl_m - t.height_m(w.east_m, w.north_m).unwrap(),
            };
            assert!((item.alt_m as f64 - want).abs() < 1e-3, "{af:?}");
        }
        assert_eq!(m.items.last().unwrap().command, cmd::NAV_RETURN_TO_LAUNCH);
    }
}
