//! The pictures (map, altitude profile, V̄ sweep): each parses as XML, has its title, axis
//! labels, legend and data elements, puts the data where the axes say (read back from the
//! picture's own tick marks), keeps one scale on both axes of the map, and refuses bad input.
//!
//! Set `MAVPLAN_SVG_DIR` to a folder to keep the pictures drawn here for a look.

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

// ---------------------------------------------------------------- the map

#[test]
fn map_has_title_axes_legend_contours_and_every_path_point() {
    let field = paper_field();
    let input = paper_map(&field);
    let svg = map_svg(&input).unwrap();
    keep("paper-fig2-map.svg", &svg);
    let doc = parse(&svg);

    assert!(text_of(one(&doc, "title")).contains("paper-fig2"));
    assert_eq!(text_of(one(&doc, "axis-label-x")), "east of origin (m)");
    assert_eq!(text_of(one(&doc, "axis-label-y")), "north of origin (m)");
    let legend = text_of(one(&doc, "legend"));
    for words in [
        "planned path",
        "other V̄ extremals (5)",
        "waypoints (17)",
        "hazard centre",
    ] {
        assert!(legend.contains(words), "legend lacks {words:?}: {legend}");
    }
    // The legend's ∫f dℓ is the path's, computed independently with composite Simpson.
    let path = paper_path();
    let mut integral = 0.0;
    for w in path.windows(2) {
        let mid = [(w[0][0] + w[1][0]) / 2.0, (w[0][1] + w[1][1]) / 2.0];
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        integral += len * (field.value(w[0]) + 4.0 * field.value(mid) + field.value(w[1])) / 6.0;
    }
    let shown: f64 = legend
        .split("∫f dℓ = ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (shown - integral).abs() <= 0.005 * integral,
        "legend says {shown}, Simpson gives {integral}"
    );

    // Contour regions at increasing levels, as many as the colour bar lists.
    let contours = with_class(&doc, "contour");
    assert!(contours.len() >= 8, "{} contour paths", contours.len());
    let levels: Vec<f64> = contours.iter().map(|c| num(*c, "data-level")).collect();
    assert!(levels.windows(2).all(|w| w[1] > w[0]), "{levels:?}");
    assert_eq!(with_class(&doc, "level-label").len(), levels.len());

    // The route keeps every point; the family is drawn, one polyline per extremal.
    assert_eq!(points(one(&doc, "route")).len(), input.path.len());
    assert_eq!(with_class(&doc, "extremal").len(), 5);
    assert_eq!(with_class(&doc, "waypoint").len(), input.waypoints.len());
    assert_eq!(with_class(&doc, "hazard").len(), 4);
    let labels: Vec<String> = with_class(&doc, "hazard-label")
        .into_iter()
        .map(text_of)
        .collect();
    assert_eq!(labels, ["radar A", "radar B", "threat C", "threat D"]);
    assert!(text_of(one(&doc, "start-label")).contains("start"));
    assert!(text_of(one(&doc, "goal-label")).contains("goal"));

    // Text is text, in the picture's own font stack: no font files needed.
    assert!(doc
        .root_element()
        .attribute("font-family")
        .unwrap()
        .contains("sans-serif"));
    // The legend and colour bar stand beside the plot, never over the paths.
    let (_, _, right, _) = frame(&doc);
    for n in with_class(&doc, "legend-text") {
        assert!(num(n, "x") > right, "legend text at x = {}", num(n, "x"));
    }
}

#[test]
fn map_has_one_scale_on_both_axes_and_puts_everything_where_the_axes_say() {
    let field = paper_field();
    let input = paper_map(&field);
    let svg = map_svg(&input).unwrap();
    let doc = parse(&svg);
    let (kx, x0) = axis_map(&doc, "tick-x");
    let (ky, y0) = axis_map(&doc, "tick-y");
    // Pixels per metre the same both ways (y grows downward in SVG).
    assert!(kx > 0.0 && ky < 0.0);
    // Pixel positions are written to 0.01 px: equal to 1e-4 over the plot.
    assert!(
        (kx + ky).abs() < 1e-4 * kx,
        "{kx} px/m east, {} px/m north",
        -ky
    );
    let to_m = |p: (f64, f64)| ((p.0 - x0) / kx, (p.1 - y0) / ky);
    let close = |p: (f64, f64), q: [f64; 2]| {
        let e = (p.0 - q[0] * 100.0).hypot(p.1 - q[1] * 100.0);
        assert!(e < 0.05, "{p:?} vs {q:?} × 100 m: {e} m off");
    };
    let route = points(one(&doc, "route"));
    for (p, q) in route.iter().zip(&input.path) {
        close(to_m(*p), *q);
    }
    for (h, (_, c)) in with_class(&doc, "hazard").iter().zip(&input.hazards) {
        close(to_m(translate(*h)), *c);
    }
    close(to_m(translate(one(&doc, "start"))), A);
    close(to_m(translate(one(&doc, "goal"))), B);
    for (w, q) in with_class(&doc, "waypoint").iter().zip(&input.waypoints) {
        close(to_m((num(*w, "cx"), num(*w, "cy"))), *q);
    }
    // Everything is inside the frame.
    let (l, t, r, b) = frame(&doc);
    for p in &route {
        assert!(
            p.0 > l && p.0 < r && p.1 > t && p.1 < b,
            "{p:?} outside the frame"
        );
    }
    // The scale bar is as long as it says.
    let bar = one(&doc, "scale-bar-bar");
    let len_m = num(bar, "data-length-m");
    assert!((num(bar, "width") - len_m * kx).abs() < 0.02);
    assert_eq!(text_of(one(&doc, "scale-bar-label")), format!("{len_m} m"));
}

#[test]
fn map_contour_of_a_round_hazard_is_a_circle_of_the_right_radius() {
    // f = 4 / (1 + r²): the contour f = L is the circle r = sqrt(4 / L − 1) map units.
    let field = Field::new(vec![Source::new(
        [0.5, -0.5],
        4.0,
        1.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    let input = MapInput {
        name: "round".into(),
        unit_m: 50.0,
        field: &field,
        hazards: vec![("H".into(), [0.5, -0.5])],
        path: vec![[-3.0, -3.0], [3.0, 2.0]],
        family: vec![],
        waypoints: vec![],
        start: [-3.0, -3.0],
        goal: [3.0, 2.0],
    };
    let svg = map_svg(&input).unwrap();
    keep("round-map.svg", &svg);
    let doc = parse(&svg);
    let (kx, x0) = axis_map(&doc, "tick-x");
    let (ky, y0) = axis_map(&doc, "tick-y");
    let mut checked = 0;
    for c in with_class(&doc, "contour") {
        let level = num(c, "data-level");
        let r = (4.0 / level - 1.0).sqrt() * 50.0;
        let d = c.attribute("d").unwrap();
        // Rings whose circle lies well inside the map (the others are cut by its edge).
        if r > 120.0 {
            continue;
        }
        for pair in d.split(['M', 'L', 'Z']).filter(|s| !s.is_empty()) {
            let (x, y) = pair.split_once(',').unwrap();
            let (e, n) = (
                (x.parse::<f64>().unwrap() - x0) / kx,
                (y.parse::<f64>().unwrap() - y0) / ky,
            );
            let got = (e - 25.0).hypot(n + 25.0);
            // The grid is about 2 m a cell; simplification adds 0.3 px.
            assert!(
                (got - r).abs() < 2.5,
                "level {level}: radius {got} m, expected {r} m"
            );
        }
        checked += 1;
    }
    assert!(checked >= 4, "{checked} circles checked");
}

#[test]
fn map_of_the_planned_paper_mission() {
    let spec = mavplan::spec::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("missions/paper-fig2.toml"),
    )
    .unwrap();
    let plan = mavplan::plan::plan(&spec, &|_, _| {}).unwrap();
    let field = spec.field();
    let path = plan.best.points();
    let input = MapInput {
        name: spec.name.clone(),
        unit_m: spec.frame.unit_m,
        field: &field,
        hazards: spec
            .hazards
            .iter()
            .map(|h| (h.name.clone(), h.source.center))
            .collect(),
        path: path.clone(),
        family: plan
            .extremals
            .iter()
            .filter(|e| e.vbar != plan.best.vbar)
            .map(|e| e.points())
            .collect(),
        waypoints: path.iter().step_by(100).copied().collect(),
        start: spec.start,
        goal: spec.goal,
    };
    let svg = map_svg(&input).unwrap();
    keep("planned-map.svg", &svg);
    let doc = parse(&svg);
    assert_eq!(points(one(&doc, "route")).len(), path.len());
    assert_eq!(with_class(&doc, "extremal").len(), input.family.len());
    // Drawn family paths are simplified but still run from A to B.
    let (kx, x0) = axis_map(&doc, "tick-x");
    let (ky, y0) = axis_map(&doc, "tick-y");
    for e in with_class(&doc, "extremal") {
        let p = points(e);
        let (first, last) = (p[0], p[p.len() - 1]);
        let a = ((first.0 - x0) / kx, (first.1 - y0) / ky);
        let b = ((last.0 - x0) / kx, (last.1 - y0) / ky);
        assert!((a.0 + 300.0).hypot(a.1 + 400.0) < 0.05, "{a:?}");
        assert!((b.0 - 300.0).hypot(b.1 - 300.0) < 0.05, "{b:?}");
        assert!(p.len() < 2001, "family paths are simplified: {}", p.len());
    }
    let sweep = sweep_svg(&SweepInput {
        name: spec.name.clone(),
        rows: &plan.sweep,
        best_vbar: plan.best.vbar,
    })
    .unwrap();
    keep("planned-sweep.svg", &sweep);
    parse(&sweep);
}

// ---------------------------------------------------------------- the profile

#[test]
fn profile_has_terrain_band_altitude_and_waypoints_where_the_axes_say() {
    let input = hilly_profile();
    let svg = profile_svg(&input).unwrap();
    keep("paper-fig2-profile.svg", &svg);
    let doc = parse(&svg);
    assert!(text_of(one(&doc, "title")).contains("paper-fig2"));
    assert_eq!(
        text_of(one(&doc, "axis-label-x")),
        "distance along the route (m)"
    );
    assert_eq!(text_of(one(&doc, "axis-label-y")), "altitude AMSL (m)");
    let legend = text_of(one(&doc, "legend"));
    for words in [
        "terrain",
        "clearance band, 57–60 m above terrain",
        "planned altitude",
        "11 waypoints",
    ] {
        assert!(legend.contains(words), "legend lacks {words:?}: {legend}");
    }
    one(&doc, "terrain");
    one(&doc, "clearance-band");
    let (kx, x0) = axis_map(&doc, "tick-x");
    let (ky, y0) = axis_map(&doc, "tick-y");
    let altitude = points(one(&doc, "altitude"));
    assert_eq!(altitude.len(), input.distance_m.len());
    for ((p, d), a) in altitude
        .iter()
        .zip(&input.distance_m)
        .zip(&input.altitude_m)
    {
        assert!(((p.0 - x0) / kx - d).abs() < 0.05);
        assert!(((p.1 - y0) / ky - a).abs() < 0.05);
    }
    let wps = with_class(&doc, "waypoint");
    assert_eq!(wps.len(), input.waypoints.len());
    for (w, (d, a)) in wps.iter().zip(&input.waypoints) {
        assert!(((num(*w, "cx") - x0) / kx - d).abs() < 0.05);
        assert!(((num(*w, "cy") - y0) / ky - a).abs() < 0.05);
    }
    assert_eq!(points(one(&doc, "legs")).len(), input.waypoints.len());
    // The band's top is terrain + clearance at the highest terrain point.
    let band = points(one(&doc, "clearance-band"));
    let top = band
        .iter()
        .map(|p| (p.1 - y0) / ky)
        .fold(f64::NEG_INFINITY, f64::max);
    let expect = input
        .terrain_m
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
        + 60.0;
    assert!((top - expect).abs() < 0.1, "{top} vs {expect}");
    // The note gives the least height of the altitude above the terrain (here the clearance).
    assert!(
        text_of(one(&doc, "subtitle")).contains("terrain: 60 m (clearance 60 m, tolerance 3 m)")
    );
}

#[test]
fn profile_in_kilometres_when_long() {
    let mut input = hilly_profile();
    for d in &mut input.distance_m {
        *d *= 10.0;
    }
    for w in &mut input.waypoints {
        w.0 *= 10.0;
    }
    let doc_text = profile_svg(&input).unwrap();
    let doc = parse(&doc_text);
    assert_eq!(
        text_of(one(&doc, "axis-label-x")),
        "distance along the route (km)"
    );
    // Tick values stay in metres; labels print kilometres.
    let labels: Vec<String> = with_class(&doc, "tick-label-x")
        .into_iter()
        .map(text_of)
        .collect();
    let values: Vec<f64> = with_class(&doc, "tick-x")
        .iter()
        .map(|t| num(*t, "data-value"))
        .collect();
    for (l, v) in labels.iter().zip(&values) {
        assert!(
            (l.parse::<f64>().unwrap() - v / 1000.0).abs() < 1e-9,
            "{l} vs {v}"
        );
    }
}

// ---------------------------------------------------------------- the sweep

#[test]
fn sweep_marks_converged_failed_and_chosen_rows() {
    let rows = sweep_rows();
    let best = rows
        .iter()
        .filter(|r| r.converged)
        .min_by(|a, b| a.vbar_j_aux.total_cmp(&b.vbar_j_aux))
        .unwrap()
        .vbar;
    let svg = sweep_svg(&SweepInput {
        name: "paper-fig2".into(),
        rows: &rows,
        best_vbar: best,
    })
    .unwrap();
    keep("paper-fig2-sweep.svg", &svg);
    let doc = parse(&svg);
    assert!(text_of(one(&doc, "title")).contains("paper-fig2"));
    assert_eq!(text_of(one(&doc, "axis-label-x")), "V̄ (map units)");
    assert_eq!(text_of(one(&doc, "axis-label-y")), "V̄·J_aux = ∫f dℓ");
    let legend = text_of(one(&doc, "legend"));
    assert!(legend.contains("not converged (1)"), "{legend}");
    assert!(legend.contains("chosen V̄*"), "{legend}");

    let (kx, x0) = axis_map(&doc, "tick-x");
    let (ky, y0) = axis_map(&doc, "tick-y");
    let pts = with_class(&doc, "point");
    assert_eq!(pts.len(), 63);
    for (p, r) in pts.iter().zip(rows.iter().filter(|r| r.converged)) {
        let (x, y) = translate(*p);
        assert!(((x - x0) / kx - r.vbar).abs() < 1e-3);
        assert!(((y - y0) / ky - r.vbar_j_aux).abs() < 1e-3);
    }
    let misses = with_class(&doc, "miss");
    assert_eq!(misses.len(), 1);
    let (mx, my) = translate(misses[0]);
    assert!(((mx - x0) / kx - rows[20].vbar).abs() < 1e-3);
    // At the axis: below every converged point.
    let (_, _, _, bottom) = frame(&doc);
    assert!(my < bottom && pts.iter().all(|p| translate(*p).1 < my));
    // The line breaks where the row failed: two runs, 20 and 43 rows.
    let runs: Vec<usize> = with_class(&doc, "sweep-line")
        .into_iter()
        .map(|l| points(l).len())
        .collect();
    assert_eq!(runs, [20, 43]);
    let chosen = one(&doc, "best");
    assert_eq!(num(chosen, "data-vbar"), best);
    assert!(((num(chosen, "cx") - x0) / kx - best).abs() < 1e-3);
    assert!(text_of(one(&doc, "best-label")).contains("14.56"));
}

// ---------------------------------------------------------------- refusals

fn refuses<T: std::fmt::Debug>(r: Result<T, SvgError>, what: &str) {
    match r {
        Err(e) => assert!(e.what.contains(what), "error {e} should name {what}"),
        Ok(v) => panic!("accepted bad input ({what}): {v:?}"),
    }
}

#[test]
fn bad_map_input_is_an_error_not_a_panic() {
    let field = paper_field();
    let mut m = paper_map(&field);
    m.path.clear();
    refuses(map_svg(&m), "map.path");
    let mut m = paper_map(&field);
    m.path.truncate(1);
    refuses(map_svg(&m), "map.path");
    let mut m = paper_map(&field);
    m.path[7][1] = f64::NAN;
    refuses(map_svg(&m), "map.path[7]");
    let mut m = paper_map(&field);
    m.family[2][3][0] = f64::INFINITY;
    refuses(map_svg(&m), "map.family[2][3]");
    let mut m = paper_map(&field);
    m.waypoints[0][0] = f64::NAN;
    refuses(map_svg(&m), "map.waypoints[0]");
    let mut m = paper_map(&field);
    m.unit_m = 0.0;
    refuses(map_svg(&m), "map.unit_m");
    let mut m = paper_map(&field);
    m.goal = [f64::NAN, 0.0];
    refuses(map_svg(&m), "map.goal");
    let nan_field = Field::new(vec![Source::new(
        [0.0, 0.0],
        f64::NAN,
        1.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    refuses(map_svg(&paper_map(&nan_field)), "map.field");
    // f = 1/(0 + r²) is infinite at a centre that falls on a grid node.
    let singular = Field::new(vec![Source::new(
        [0.0, 0.0],
        1.0,
        0.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    let m = MapInput {
        path: vec![[-1.0, -1.0], [1.0, 1.0]],
        start: [-1.0, -1.0],
        goal: [1.0, 1.0],
        hazards: vec![],
        family: vec![],
        waypoints: vec![],
        ..paper_map(&singular)
    };
    refuses(map_svg(&m), "map.field");
    let m = MapInput {
        path: vec![[1.0, 1.0], [1.0, 1.0]],
        start: [1.0, 1.0],
        goal: [1.0, 1.0],
        hazards: vec![],
        family: vec![],
        waypoints: vec![],
        ..paper_map(&field)
    };
    refuses(map_svg(&m), "map.path");
}

#[test]
fn bad_profile_input_is_an_error_not_a_panic() {
    let mut p = hilly_profile();
    p.distance_m.truncate(1);
    p.terrain_m.truncate(1);
    p.altitude_m.truncate(1);
    refuses(profile_svg(&p), "profile.distance_m");
    let mut p = hilly_profile();
    p.terrain_m.pop();
    refuses(profile_svg(&p), "profile.terrain_m");
    let mut p = hilly_profile();
    p.altitude_m[100] = f64::NAN;
    refuses(profile_svg(&p), "profile.altitude_m[100]");
    let mut p = hilly_profile();
    p.distance_m.swap(10, 11);
    refuses(profile_svg(&p), "profile.distance_m[11]");
    let mut p = hilly_profile();
    p.clearance_m = -1.0;
    refuses(profile_svg(&p), "profile.clearance_m");
    let mut p = hilly_profile();
    p.tolerance_m = f64::NAN;
    refuses(profile_svg(&p), "profile.tolerance_m");
    let mut p = hilly_profile();
    p.waypoints[2].1 = f64::INFINITY;
    refuses(profile_svg(&p), "profile.waypoints[2]");
    // Flat terrain and one altitude: drawable (no zero-height axis).
    let flat = ProfileInput {
        name: "flat".into(),
        distance_m: vec![0.0, 500.0],
        terrain_m: vec![400.0, 400.0],
        altitude_m: vec![460.0, 460.0],
        clearance_m: 60.0,
        tolerance_m: 0.0,
        waypoints: vec![],
    };
    parse(&profile_svg(&flat).unwrap());
}

#[test]
fn bad_sweep_input_is_an_error_not_a_panic() {
    let rows = sweep_rows();
    refuses(
        sweep_svg(&SweepInput {
            name: "x".into(),
            rows: &[],
            best_vbar: 10.0,
        }),
        "sweep.rows",
    );
    let failed: Vec<SweepRow> = rows
        .iter()
        .cloned()
        .map(|mut r| {
            r.converged = false;
            r
        })
        .collect();
    refuses(
        sweep_svg(&SweepInput {
            name: "x".into(),
            rows: &failed,
            best_vbar: 10.0,
        }),
        "sweep.rows",
    );
    let mut bad = rows.clone();
    bad[5].vbar = f64::NAN;
    refuses(
        sweep_svg(&SweepInput {
            name: "x".into(),
            rows: &bad,
            best_vbar: 10.0,
        }),
        "sweep.rows[5].vbar",
    );
    let mut bad = rows.clone();
    bad[6].vbar_j_aux = f64::NAN;
    refuses(
        sweep_svg(&SweepInput {
            name: "x".into(),
            rows: &bad,
            best_vbar: 10.0,
        }),
        "sweep.rows[6].vbar_j_aux",
    );
    refuses(
        sweep_svg(&SweepInput {
            name: "x".into(),
            rows: &rows,
            best_vbar: f64::NAN,
        }),
        "sweep.best_vbar",
    );
    // A single converged row: drawable.
    parse(
        &sweep_svg(&SweepInput {
            name: "one".into(),
            rows: &rows[..1],
            best_vbar: rows[0].vbar,
        })
        .unwrap(),
    );
}
