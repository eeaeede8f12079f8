//! The zones hold what they stand for, checked by brute force on a fine grid of the exact field:
//! every point where f ≥ level lies inside an exclusion polygon, at least the margin from its
//! edge; every point where one hazard alone reaches the level lies inside its circle by the
//! margin; the inclusion buffer keeps within its width of the route and holds the route.

use mavplan::fence::zones::{hazard_circles, level_radius, route_buffer, superlevel_polygons};
use mavplan::fence::Zone;
use mavplan::risk::{Field, Shape, Source};
use mavplan_testkit::frame::zurich;
use mavplan_testkit::paper;

type P = [f64; 2];

fn seg_dist(p: P, a: P, b: P) -> f64 {
    let (ax, ay) = (b[0] - a[0], b[1] - a[1]);
    let l2 = ax * ax + ay * ay;
    let t = if l2 == 0.0 {
        0.0
    } else {
        (((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / l2).clamp(0.0, 1.0)
    };
    (p[0] - a[0] - t * ax).hypot(p[1] - a[1] - t * ay)
}

/// Winding number of the ring round `p` (non-zero: inside).
fn winding(p: P, ring: &[P]) -> i32 {
    let mut w = 0;
    for k in 0..ring.len() {
        let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1]);
        if a[1] <= p[1] && b[1] > p[1] && cross > 0.0 {
            w += 1;
        } else if a[1] > p[1] && b[1] <= p[1] && cross < 0.0 {
            w -= 1;
        }
    }
    w
}

fn edge_dist(p: P, ring: &[P]) -> f64 {
    (0..ring.len())
        .map(|k| seg_dist(p, ring[k], ring[(k + 1) % ring.len()]))
        .fold(f64::INFINITY, f64::min)
}

/// The paper's route as a polyline, metres.
fn route_m() -> Vec<P> {
    vec![
        [-300.0, -400.0],
        [200.0, -450.0],
        [450.0, -100.0],
        [300.0, 300.0],
    ]
}

#[test]
fn exclusion_polygons_hold_the_superlevel_set_with_the_margin() {
    let field = paper::field();
    let frame = zurich(paper::UNIT_M);
    for (level, margin, budget) in [
        (0.8, 10.0, 20),
        (1.5, 0.0, 8),
        (1.5, 50.0, 60),
        (3.0, 5.0, 12),
    ] {
        let polys = superlevel_polygons(&field, &frame, &route_m(), level, margin, budget).unwrap();
        assert!(!polys.is_empty());
        for ring in &polys {
            assert!(ring.len() >= 3 && ring.len() <= budget, "{}", ring.len());
            // Its corners stand outside the set.
            for v in ring {
                assert!(
                    field.exact_value([v[0] / 100.0, v[1] / 100.0]) < level,
                    "{v:?}"
                );
            }
        }
        let (mut inside, mut worst) = (0, f64::INFINITY);
        for i in 0..=500 {
            for j in 0..=500 {
                let p = [-600.0 + 2.4 * i as f64, -600.0 + 2.4 * j as f64];
                if field.exact_value([p[0] / 100.0, p[1] / 100.0]) < level {
                    continue;
                }
                inside += 1;
                let held = polys
                    .iter()
                    .filter(|r| winding(p, r) != 0)
                    .map(|r| edge_dist(p, r))
                    .fold(f64::NEG_INFINITY, f64::max);
                worst = worst.min(held);
            }
        }
        assert!(inside > 100, "level {level}: {inside} samples in the set");
        assert!(
            worst >= margin - 1e-6,
            "level {level}: a point of the set lies {worst} m inside its zone (margin {margin})"
        );
    }
}

#[test]
fn hazard_circles_hold_each_hazards_own_level_set() {
    let frame = zurich(1.0);
    let field = Field::new(vec![
        Source::new([0.0, 0.0], 3.0, 1.0, 2e-6, 2e-6, 0.0, Shape::Rational),
        Source::new([800.0, 900.0], 2.0, 1.0, 1e-6, 4e-6, 0.6, Shape::Rational),
        Source::new(
            [-1800.0, 1200.0],
            1.0,
            0.0,
            1e-6,
            1e-6,
            0.0,
            Shape::Gaussian,
        ),
        Source::new([2000.0, 0.0], 0.5, 1.0, 1e-6, 1e-6, 0.0, Shape::Rational),
    ]);
    let names: Vec<String> = (0..4).map(|k| format!("h{k}")).collect();
    let (level, margin) = (0.6, 25.0);
    let circles = hazard_circles(&field, &frame, &names, level, margin);
    // The fourth never reaches 0.6.
    assert_eq!(circles.len(), 3);
    // Closed form for the isotropic rational one: 3 / (1 + 2e-6 r²) = 0.6 → r = 1414.2 m.
    let r0 = ((3.0 / level - 1.0) / 2e-6_f64).sqrt();
    assert!((level_radius(&field.sources[0], level).unwrap() - r0).abs() < 1e-9);
    for (s, c) in field.sources.iter().zip(&circles) {
        let Zone::Circle {
            center, radius_m, ..
        } = c.zone
        else {
            panic!("a circle");
        };
        let (e, n) = frame
            .local
            .latlon_to_map(center.lat_deg(), center.lon_deg());
        assert!((e - s.center[0]).abs() < 0.02 && (n - s.center[1]).abs() < 0.02);
        for i in 0..=400 {
            for j in 0..=400 {
                let p = [
                    s.center[0] - 4000.0 + 20.0 * i as f64,
                    s.center[1] - 4000.0 + 20.0 * j as f64,
                ];
                if s.value(p) >= level {
                    let d = (p[0] - e).hypot(p[1] - n);
                    assert!(d <= f64::from(radius_m) - margin + 0.02, "{p:?}: {d}");
                }
            }
        }
    }
}

#[test]
fn the_inclusion_buffer_stays_within_its_width_and_holds_the_route() {
    let frame = zurich(1.0);
    let route = route_m();
    for (width, budget) in [(150.0, 20), (60.0, 40), (400.0, 8)] {
        let z = route_buffer(&frame, &route, width, budget).unwrap();
        let Zone::Polygon {
            inclusion: true,
            vertices,
        } = z.zone
        else {
            panic!("an inclusion polygon");
        };
        assert!(vertices.len() <= budget);
        let ring: Vec<P> = vertices
            .iter()
            .map(|v| {
                let (e, n) = frame.local.latlon_to_map(v.lat_deg(), v.lon_deg());
                [e, n]
            })
            .collect();
        for v in &ring {
            let d = route
                .windows(2)
                .map(|w| seg_dist(*v, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= width + 0.05,
                "a vertex {d} m from the route (width {width})"
            );
        }
        for w in route.windows(2) {
            for k in 0..=100 {
                let t = k as f64 / 100.0;
                let p = [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                ];
                assert!(
                    winding(p, &ring) != 0,
                    "{p:?} of the route outside the buffer"
                );
            }
        }
    }
}
