//! The pictures (map, altitude profile, V̄ sweep): each parses as XML, has its title, axis
//! labels, legend and data elements, puts the data where the axes say (read back from the
//! picture's own tick marks), keeps one scale on both axes of the map, and refuses bad input.
//!
//! Set `MAVPLAN_SVG_DIR` to a folder to keep the pictures drawn here for a look.

#[path = "svg/map.rs"]
mod map;
#[path = "svg/plots.rs"]
mod plots;
#[path = "svg/refusals.rs"]
mod refusals;

use std::path::Path;

use mavplan::formats::svg::{
    map_svg, profile_svg, sweep_svg, MapInput, ProfileInput, SvgError, SweepInput,
};
use mavplan::plan::SweepRow;
use mavplan::risk::{Field, Shape, Source};
use roxmltree::{Document, Node};

// ---------------------------------------------------------------- test data

/// The paper's hazards, eq. (2.2).
fn paper_field() -> Field {
    Field::new(vec![
        Source::new([-1.3, -1.3], 4.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
        Source::new([1.9, 1.6], 2.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
        Source::new([0.4, 0.1], 1.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
        Source::new([0.6, 0.1], 1.0, 0.5, 1.0, 1.0, 0.0, Shape::Rational),
    ])
}

fn paper_hazards() -> Vec<(String, [f64; 2])> {
    vec![
        ("radar A".into(), [-1.3, -1.3]),
        ("radar B".into(), [1.9, 1.6]),
        ("threat C".into(), [0.4, 0.1]),
        ("threat D".into(), [0.6, 0.1]),
    ]
}

const A: [f64; 2] = [-3.0, -4.0];
const B: [f64; 2] = [3.0, 3.0];

/// A cubic Bézier from A to B with inner control points p1, p2, as `n` points.
fn bezier(p1: [f64; 2], p2: [f64; 2], n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            let s = 1.0 - t;
            let w = [s * s * s, 3.0 * s * s * t, 3.0 * s * t * t, t * t * t];
            [
                w[0] * A[0] + w[1] * p1[0] + w[2] * p2[0] + w[3] * B[0],
                w[0] * A[1] + w[1] * p1[1] + w[2] * p2[1] + w[3] * B[1],
            ]
        })
        .collect()
}

/// The extremals of a sweep, from nearly straight (t = 0) to a wide detour (t = 1) round the
/// south-east of all hazards, as the planner finds for this mission.
fn detour(t: f64) -> Vec<[f64; 2]> {
    bezier(
        [-1.5 + 2.5 * t, -2.2 - 4.3 * t],
        [1.5 + 5.0 * t, 1.2 - 2.2 * t],
        2001,
    )
}

/// The chosen path: round the big hazard well to its south-east, 2001 points as the planner
/// gives.
fn paper_path() -> Vec<[f64; 2]> {
    detour(0.9)
}

/// Five other extremals of the sweep.
fn paper_family() -> Vec<Vec<[f64; 2]>> {
    (0..5).map(|k| detour(k as f64 / 4.0)).collect()
}

fn paper_map<'a>(field: &'a Field) -> MapInput<'a> {
    let path = paper_path();
    let waypoints = path.iter().step_by(125).copied().collect();
    MapInput {
        name: "paper-fig2".into(),
        unit_m: 100.0,
        field,
        hazards: paper_hazards(),
        path,
        family: paper_family(),
        waypoints,
        start: A,
        goal: B,
    }
}

/// A route over two hills and a valley, the lowest altitude that keeps 60 m clearance and a
/// 12° climb limit, and waypoints every ~150 m on it.
fn hilly_profile() -> ProfileInput {
    let n = 1457;
    let distance_m: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let terrain_m: Vec<f64> = distance_m
        .iter()
        .map(|&d| {
            488.0
                + 70.0 * (-((d - 420.0) / 140.0).powi(2)).exp()
                + 110.0 * (-((d - 1050.0) / 180.0).powi(2)).exp()
                - 25.0 * (-((d - 720.0) / 90.0).powi(2)).exp()
                + 6.0 * (d / 37.0).sin()
        })
        .collect();
    let clearance_m = 60.0;
    let slope = 12f64.to_radians().tan();
    let mut altitude_m: Vec<f64> = terrain_m.iter().map(|t| t + clearance_m).collect();
    for i in 1..n {
        altitude_m[i] = altitude_m[i].max(altitude_m[i - 1] - slope);
    }
    for i in (0..n - 1).rev() {
        altitude_m[i] = altitude_m[i].max(altitude_m[i + 1] - slope);
    }
    let waypoints = (0..n)
        .step_by(150)
        .chain([n - 1])
        .map(|i| (distance_m[i], altitude_m[i]))
        .collect();
    ProfileInput {
        name: "paper-fig2".into(),
        distance_m,
        terrain_m,
        altitude_m,
        clearance_m,
        tolerance_m: 3.0,
        waypoints,
    }
}

/// 64 rows over V̄ ∈ [9.22, 14.56], falling monotonely from 21 to 5.7; row 20 failed.
fn sweep_rows() -> Vec<SweepRow> {
    (0..64)
        .map(|i| {
            let vbar = 9.22 + (14.56 - 9.22) * i as f64 / 63.0;
            let x = (vbar - 9.22) / (14.56 - 9.22);
            let value = 5.7 + 15.3 * ((-4.0 * x).exp() - x * (-4.0f64).exp());
            let converged = i != 20;
            SweepRow {
                vbar,
                j_aux: if converged { value / vbar } else { f64::NAN },
                vbar_j_aux: if converged { value } else { f64::NAN },
                converged,
                terminal_miss: if converged { 1e-12 } else { f64::NAN },
                hamiltonian_drift: 1e-9,
                iterations: 6,
                error: (!converged).then(|| "Newton did not converge".to_string()),
            }
        })
        .collect()
}

/// Keeps a picture for a look when `MAVPLAN_SVG_DIR` says where.
fn keep(name: &str, svg: &str) {
    if let Some(dir) = std::env::var_os("MAVPLAN_SVG_DIR") {
        std::fs::write(Path::new(&dir).join(name), svg).unwrap();
    }
}

// ---------------------------------------------------------------- reading the picture

fn parse(svg: &str) -> Document<'_> {
    let doc = Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    doc
}

fn with_class<'a, 'i>(doc: &'a Document<'i>, class: &str) -> Vec<Node<'a, 'i>> {
    doc.descendants()
        .filter(|n| {
            n.attribute("class")
                .is_some_and(|c| c.split_whitespace().any(|k| k == class))
        })
        .collect()
}

fn one<'a, 'i>(doc: &'a Document<'i>, class: &str) -> Node<'a, 'i> {
    let nodes = with_class(doc, class);
    assert_eq!(nodes.len(), 1, "exactly one element of class {class}");
    nodes[0]
}

fn text_of(n: Node) -> String {
    n.descendants()
        .filter(|t| t.is_text())
        .filter_map(|t| t.text())
        .collect()
}

fn num(n: Node, attr: &str) -> f64 {
    n.attribute(attr)
        .unwrap_or_else(|| panic!("no {attr} on {n:?}"))
        .parse()
        .unwrap()
}

fn points(n: Node) -> Vec<(f64, f64)> {
    n.attribute("points")
        .unwrap()
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

fn translate(n: Node) -> (f64, f64) {
    let t = n.attribute("transform").unwrap();
    let inner = t
        .strip_prefix("translate(")
        .and_then(|s| s.strip_suffix(')'))
        .unwrap();
    let mut it = inner.split_whitespace().map(|v| v.parse::<f64>().unwrap());
    (it.next().unwrap(), it.next().unwrap())
}

/// The picture's own pixel ↔ data map of one axis, by least squares through its tick marks:
/// (pixels per data unit, pixel of data 0).
fn axis_map(doc: &Document, class: &str) -> (f64, f64) {
    let ticks: Vec<(f64, f64)> = with_class(doc, class)
        .iter()
        .map(|t| {
            let px = if class == "tick-x" {
                num(*t, "x1")
            } else {
                num(*t, "y1")
            };
            (num(*t, "data-value"), px)
        })
        .collect();
    assert!(ticks.len() >= 3, "{class}: {} ticks", ticks.len());
    let n = ticks.len() as f64;
    let (mv, mp) = (
        ticks.iter().map(|t| t.0).sum::<f64>() / n,
        ticks.iter().map(|t| t.1).sum::<f64>() / n,
    );
    let slope = ticks.iter().map(|t| (t.0 - mv) * (t.1 - mp)).sum::<f64>()
        / ticks.iter().map(|t| (t.0 - mv).powi(2)).sum::<f64>();
    for t in &ticks {
        assert!(
            (mp + slope * (t.0 - mv) - t.1).abs() < 0.02,
            "{class}: ticks not on one line"
        );
    }
    (slope, mp - slope * mv)
}

fn frame(doc: &Document) -> (f64, f64, f64, f64) {
    let f = one(doc, "frame");
    let (x, y) = (num(f, "x"), num(f, "y"));
    (x, y, x + num(f, "width"), y + num(f, "height"))
}
