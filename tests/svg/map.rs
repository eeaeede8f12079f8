//! The risk contour map: structure, one scale on both axes, contour geometry, kilometre
//! maps, a map without hazards, and the map of the planned paper mission.

use super::*;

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
fn map_of_a_long_narrow_mission_is_in_kilometres_at_one_scale() {
    // 25 km east, 1.5 km north: the box widens to the plot's shape rather than stretching.
    let field = Field::new(vec![Source::new(
        [60.0, 2.0],
        3.0,
        1.0,
        0.02,
        0.5,
        20.0,
        Shape::Gaussian,
    )]);
    let path: Vec<[f64; 2]> = (0..=400)
        .map(|i| {
            let x = i as f64 / 400.0 * 250.0;
            [x, -6.0 * (std::f64::consts::PI * x / 250.0).sin()]
        })
        .collect();
    let input = MapInput {
        name: "valley".into(),
        unit_m: 100.0,
        field: &field,
        hazards: vec![("sam site".into(), [60.0, 2.0])],
        path: path.clone(),
        family: vec![],
        waypoints: path.iter().step_by(40).copied().collect(),
        start: path[0],
        goal: path[400],
    };
    let svg = map_svg(&input).unwrap();
    keep("valley-map.svg", &svg);
    let doc = parse(&svg);
    assert_eq!(text_of(one(&doc, "axis-label-x")), "east of origin (km)");
    let (kx, _) = axis_map(&doc, "tick-x");
    let (ky, _) = axis_map(&doc, "tick-y");
    assert!((kx + ky).abs() < 1e-4 * kx);
    let labels: Vec<f64> = with_class(&doc, "tick-label-x")
        .into_iter()
        .map(|t| text_of(t).replace('−', "-").parse().unwrap())
        .collect();
    let values: Vec<f64> = with_class(&doc, "tick-x")
        .iter()
        .map(|t| num(*t, "data-value"))
        .collect();
    for (l, v) in labels.iter().zip(&values) {
        assert!((l - v / 1000.0).abs() < 1e-9, "{l} km vs {v} m");
    }
    let bar = one(&doc, "scale-bar-bar");
    let len_m = num(bar, "data-length-m");
    assert_eq!(len_m, 5000.0);
    assert!((num(bar, "width") - len_m * kx).abs() < 0.02);
    assert_eq!(text_of(one(&doc, "scale-bar-label")), "5 km");
}

#[test]
fn map_without_hazards_has_no_contours_and_says_so() {
    let field = Field::default();
    let input = MapInput {
        name: "empty".into(),
        unit_m: 1.0,
        field: &field,
        hazards: vec![],
        path: vec![[0.0, 0.0], [300.0, 400.0]],
        family: vec![],
        waypoints: vec![[0.0, 0.0], [150.0, 200.0], [300.0, 400.0]],
        start: [0.0, 0.0],
        goal: [300.0, 400.0],
    };
    let svg = map_svg(&input).unwrap();
    keep("empty-map.svg", &svg);
    let doc = parse(&svg);
    assert!(with_class(&doc, "contour").is_empty());
    assert!(text_of(one(&doc, "colour-bar")).contains("no contours"));
    assert!(text_of(one(&doc, "legend")).contains("∫f dℓ = 0"));
    assert_eq!(points(one(&doc, "route")).len(), 2);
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
