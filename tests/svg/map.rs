//! The risk contour map: structure, one scale on both axes, contour geometry, kilometre
//! maps, a map without hazards, a raster risk map's contours, and the map of the planned paper
//! mission.

use super::*;

/// The colour bar beside the plot: each band's fill, lowest first, and the levels between
/// the bands, lowest first (band k + 1 lies above level k).
fn colour_bar(doc: &Document) -> (Vec<String>, Vec<f64>) {
    let f = frame(doc);
    let mut swatches: Vec<(f64, String)> = elements(doc, "rect")
        .into_iter()
        .filter(|r| num(*r, "x") > f.r && r.attribute("fill").is_some_and(|c| c != "none"))
        .map(|r| (num(r, "y"), r.attribute("fill").unwrap().to_uppercase()))
        .collect();
    swatches.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut levels: Vec<(f64, f64)> = labels(doc)
        .into_iter()
        .filter(|l| l.x > f.r)
        .filter_map(|l| Some((l.y, l.text.parse::<f64>().ok()?)))
        .collect();
    levels.sort_by(|a, b| b.0.total_cmp(&a.0));
    (
        swatches.into_iter().map(|s| s.1).collect(),
        levels.into_iter().map(|l| l.1).collect(),
    )
}

/// The contour polygons in the plot, each with the band of the colour bar it is filled with.
fn contours<'a, 'i>(doc: &'a Document<'i>, bands: &[String]) -> Vec<(Node<'a, 'i>, usize)> {
    in_plot(elements(doc, "polygon"), frame(doc), None)
        .into_iter()
        .filter_map(|p| {
            let fill = p.attribute("fill")?.to_uppercase();
            Some((p, bands.iter().position(|b| *b == fill)?))
        })
        .collect()
}

/// Asserts `p` is within `tol` pixels of `q` on each axis.
fn near(p: (f64, f64), q: (f64, f64), tol: f64, what: &str) {
    assert!(
        (p.0 - q.0).abs() <= tol && (p.1 - q.1).abs() <= tol,
        "{what}: drawn at {p:?}, the axes say {q:?}"
    );
}

#[test]
fn map_has_title_axes_legend_contours_and_every_mark() {
    let field = paper_field();
    let input = paper_map(&field);
    let svg = map_svg(&input).unwrap();
    keep("paper-fig2-map.svg", &svg);
    let doc = parse(&svg);
    let f = frame(&doc);

    assert!(label(&doc, "paper-fig2 — risk map").bold);
    let x_title = label(&doc, "east of origin (m)");
    assert!(x_title.y > f.b && !x_title.rotated);
    let y_title = label(&doc, "north of origin (m)");
    assert!(y_title.x < f.l && y_title.rotated);
    // The legend stands beside the plot, never over the paths.
    for words in [
        "planned path",
        "∫f dℓ = ",
        "other V̄ extremals (5)",
        "waypoints (17)",
        "hazard centre",
        "start A",
        "goal B",
    ] {
        let found = labels_with(&doc, words);
        assert_eq!(found.len(), 1, "legend line {words:?}: {found:?}");
        assert!(found[0].x > f.r, "{words:?} at x = {}", found[0].x);
    }
    // The legend's ∫f dℓ is the path's, computed independently with composite Simpson.
    let path = paper_path();
    let mut integral = 0.0;
    for w in path.windows(2) {
        let mid = [(w[0][0] + w[1][0]) / 2.0, (w[0][1] + w[1][1]) / 2.0];
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        integral += len * (field.value(w[0]) + 4.0 * field.value(mid) + field.value(w[1])) / 6.0;
    }
    let shown: f64 = labels_with(&doc, "∫f dℓ = ")[0]
        .text
        .split("∫f dℓ = ")
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (shown - integral).abs() <= 0.005 * integral,
        "legend says {shown}, Simpson gives {integral}"
    );

    // Contours at increasing levels, each level's region filled with its band of the colour
    // bar (band 0, below the lowest level, is the plot's background).
    let (bands, levels) = colour_bar(&doc);
    assert!(levels.len() >= 8, "{levels:?}");
    assert!(levels.windows(2).all(|w| w[1] > w[0]), "{levels:?}");
    assert_eq!(bands.len(), levels.len() + 1);
    let drawn: Vec<usize> = contours(&doc, &bands).iter().map(|c| c.1).collect();
    for band in 1..bands.len() {
        assert!(drawn.contains(&band), "no contour region in band {band}");
    }
    assert!(!drawn.contains(&0), "the paper's field has no holes");

    // The route and the family, one polyline each; the markers.
    assert_eq!(
        in_plot(coloured(&doc, "polyline", "stroke", BLUE), f, None).len(),
        1
    );
    assert_eq!(
        in_plot(coloured(&doc, "polyline", "stroke", FAMILY), f, None).len(),
        5
    );
    assert_eq!(
        in_plot(coloured(&doc, "circle", "fill", WHITE), f, None).len(),
        input.waypoints.len()
    );
    // Two ink arms per hazard cross (over two white ones).
    let arms = in_plot(coloured(&doc, "line", "stroke", INK), f, None);
    assert_eq!(arms.len(), 2 * input.hazards.len());
    assert_eq!(
        in_plot(coloured(&doc, "polygon", "fill", GREEN), f, None).len(),
        1
    );
    assert_eq!(
        in_plot(coloured(&doc, "polygon", "fill", PURPLE), f, None).len(),
        1
    );
    // Labels inside the plot: the hazards' names in order, then the scale bar's length.
    let inside: Vec<Label> = labels(&doc)
        .into_iter()
        .filter(|l| f.contains((l.x, l.y)))
        .collect();
    let names: Vec<&str> = inside
        .iter()
        .filter(|l| !l.bold)
        .map(|l| l.text.as_str())
        .collect();
    assert_eq!(
        names,
        ["radar A", "radar B", "threat C", "threat D", "100 m"]
    );
    let bold: Vec<&str> = inside
        .iter()
        .filter(|l| l.bold)
        .map(|l| l.text.as_str())
        .collect();
    assert_eq!(bold, ["A (start)", "B (goal)"]);

    // Text is text, in a sans-serif font stack: no font files, images or styles needed.
    for t in elements(&doc, "text") {
        assert!(t
            .attribute("font-family")
            .is_some_and(|f| f.contains("DejaVu Sans") && f.ends_with("sans-serif")));
    }
    for tag in ["image", "style", "font", "font-face"] {
        assert!(elements(&doc, tag).is_empty(), "a <{tag}> element");
    }
}

#[test]
fn map_has_one_scale_on_both_axes_and_puts_everything_where_the_axes_say() {
    let field = paper_field();
    let input = paper_map(&field);
    let svg = map_svg(&input).unwrap();
    let doc = parse(&svg);
    let f = frame(&doc);
    let (x, y) = (axis(&doc, true), axis(&doc, false));
    // Pixels per metre the same both ways (y grows downward in SVG), to the pixel: the ticks
    // are rounded to whole pixels, which may tilt each fit by a pixel over its ticks' span.
    assert!(x.k > 0.0 && y.k < 0.0);
    assert!(
        (x.k + y.k).abs() <= x.k * (1.0 / x.span_px + 1.0 / y.span_px),
        "{} px/m east, {} px/m north",
        x.k,
        -y.k
    );
    // Map units (100 m) → where the axes put them, pixels.
    let at = |q: [f64; 2]| (x.px(q[0] * 100.0), y.px(q[1] * 100.0));

    // The route: every vertex drawn is a point of the path, and every point of the path is
    // within the simplification's half pixel of the line drawn (plus the pixel of rounding).
    let route = points(in_plot(coloured(&doc, "polyline", "stroke", BLUE), f, None)[0]);
    assert!(route.len() >= 10 && route.len() < input.path.len());
    for p in &route {
        let closest = input
            .path
            .iter()
            .map(|q| (at(*q).0 - p.0).hypot(at(*q).1 - p.1))
            .fold(f64::INFINITY, f64::min);
        assert!(
            closest <= 1.5,
            "route vertex {p:?} is {closest} px off the path"
        );
    }
    for q in &input.path {
        let d = distance_to(at(*q), &route);
        assert!(d <= 2.0, "path point {q:?} is {d} px off the drawn route");
    }
    near(route[0], at(A), 1.0, "route start");
    near(route[route.len() - 1], at(B), 1.0, "route end");
    for p in &route {
        assert!(f.contains(*p), "{p:?} outside the frame");
    }

    let arms = in_plot(coloured(&doc, "line", "stroke", INK), f, None);
    for (pair, (name, c)) in arms.chunks(2).zip(&input.hazards) {
        near(centre_of_line(pair[0]), at(*c), 1.0, name);
        near(centre_of_line(pair[1]), at(*c), 1.0, name);
    }
    let start = in_plot(coloured(&doc, "polygon", "fill", GREEN), f, None)[0];
    near(centre_of_polygon(start), at(A), 1.0, "start");
    let goal = in_plot(coloured(&doc, "polygon", "fill", PURPLE), f, None)[0];
    near(centre_of_polygon(goal), at(B), 1.0, "goal");
    let waypoints = in_plot(coloured(&doc, "circle", "fill", WHITE), f, None);
    for (w, q) in waypoints.iter().zip(&input.waypoints) {
        near((num(*w, "cx"), num(*w, "cy")), at(*q), 1.0, "waypoint");
    }

    // The scale bar is as long as it says, to the pixel it is rounded to.
    let len_m: f64 = labels(&doc)
        .into_iter()
        .filter(|l| f.contains((l.x, l.y)))
        .find_map(|l| l.text.strip_suffix(" m")?.parse().ok())
        .expect("a scale bar label in metres");
    let bar = scale_bar(&doc);
    assert!(
        ((bar.r - bar.l) - len_m * x.k).abs() <= 1.0,
        "{} px for {len_m} m",
        bar.r - bar.l
    );
}

/// The scale bar: the unfilled ink rectangle inside the frame.
fn scale_bar(doc: &Document) -> Box4 {
    let f = frame(doc);
    let bars: Vec<Box4> = elements(doc, "rect")
        .into_iter()
        .filter(|r| r.attribute("fill") == Some("none") && is(*r, "stroke", INK))
        .map(Box4::of)
        .filter(|b| b.l > f.l && b.r < f.r)
        .collect();
    assert_eq!(bars.len(), 1, "{bars:?}");
    bars[0]
}

/// f = 4 / (1 + r²) round (0.5, −0.5).
fn round_hazard() -> Field {
    Field::new(vec![Source::new(
        [0.5, -0.5],
        4.0,
        1.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )])
}

#[test]
fn map_contour_of_a_round_hazard_is_a_circle_of_the_right_radius() {
    round_contours(&round_hazard(), "round-map.svg");
}

#[test]
fn map_contour_of_a_round_hazard_on_a_raster_is_the_same_circle() {
    // The same hazard as a raster risk map of 1 m cells (0.02 map units), drawn from
    // `Field::value` like any other field.
    let map = mavplan_testkit::raster::sampled(
        &round_hazard(),
        [-5.0, -5.0],
        [5.0, 5.0],
        [501, 501],
        mavplan::risk::Outside::Edge,
    );
    round_contours(
        &Field::with_maps(Vec::new(), vec![map]),
        "round-raster-map.svg",
    );
}

/// The contour f = L of `field` (the round hazard, as sources or a raster) is the circle
/// r = sqrt(4 / L − 1) map units.
fn round_contours(field: &Field, file: &str) {
    let input = MapInput {
        name: "round".into(),
        unit_m: 50.0,
        field,
        hazards: vec![("H".into(), [0.5, -0.5])],
        path: vec![[-3.0, -3.0], [3.0, 2.0]],
        family: vec![],
        waypoints: vec![],
        start: [-3.0, -3.0],
        goal: [3.0, 2.0],
        flown: None,
        fence: Default::default(),
    };
    let svg = map_svg(&input).unwrap();
    keep(file, &svg);
    let doc = parse(&svg);
    let (x, y) = (axis(&doc, true), axis(&doc, false));
    let (bands, levels) = colour_bar(&doc);
    let mut checked = 0;
    for (polygon, band) in contours(&doc, &bands) {
        // A region of one round hazard has no holes: its band lies just above its level.
        assert!(band >= 1);
        let level = levels[band - 1];
        let r = (4.0 / level - 1.0).sqrt() * 50.0;
        // Rings whose circle lies well inside the map (the others are cut by its edge).
        if r > 120.0 {
            continue;
        }
        for (px, py) in points(polygon) {
            let (e, n) = ((px - x.p0) / x.k, (py - y.p0) / y.k);
            let got = (e - 25.0).hypot(n + 25.0);
            // The grid is about 2 m a cell and the ring is simplified to half a pixel; the
            // vertices are rounded to a pixel, and the axes read to a pixel.
            let tol = 2.5 + 1.5 * x.pixel();
            assert!(
                (got - r).abs() < tol,
                "level {level}: radius {got} m, expected {r} m ± {tol}"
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
        flown: None,
        fence: Default::default(),
    };
    let svg = map_svg(&input).unwrap();
    keep("valley-map.svg", &svg);
    let doc = parse(&svg);
    let f = frame(&doc);
    label(&doc, "east of origin (km)");
    label(&doc, "north of origin (km)");
    let (x, y) = (axis(&doc, true), axis(&doc, false));
    assert!((x.k + y.k).abs() <= x.k * (1.0 / x.span_px + 1.0 / y.span_px));
    // The tick labels are kilometres: the waypoints (map units of 100 m) land where they say.
    let waypoints = in_plot(coloured(&doc, "circle", "fill", WHITE), f, None);
    assert_eq!(waypoints.len(), input.waypoints.len());
    for (w, q) in waypoints.iter().zip(&input.waypoints) {
        near(
            (num(*w, "cx"), num(*w, "cy")),
            (x.px(q[0] * 0.1), y.px(q[1] * 0.1)),
            1.0,
            "waypoint",
        );
    }
    label(&doc, "5 km");
    let bar = scale_bar(&doc);
    assert!(((bar.r - bar.l) - 5.0 * x.k).abs() <= 1.0);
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
        flown: None,
        fence: Default::default(),
    };
    let svg = map_svg(&input).unwrap();
    keep("empty-map.svg", &svg);
    let doc = parse(&svg);
    let f = frame(&doc);
    // The only polygons in the plot are the start's and the goal's markers.
    let polygons = in_plot(elements(&doc, "polygon"), f, None);
    assert_eq!(polygons.len(), 2);
    assert!(polygons
        .iter()
        .all(|p| is(*p, "fill", GREEN) || is(*p, "fill", PURPLE)));
    assert_eq!(labels_with(&doc, "no contours").len(), 1);
    assert_eq!(labels_with(&doc, "∫f dℓ = 0").len(), 1);
    let route = in_plot(coloured(&doc, "polyline", "stroke", BLUE), f, None);
    assert_eq!(points(route[0]).len(), 2);
}

#[test]
fn map_of_the_planned_paper_mission() {
    let spec = paper::spec();
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    let field = &spec.plan.field;
    let path = plan.best.points();
    let input = MapInput {
        name: spec.name.clone(),
        unit_m: spec.frame.unit_m,
        field,
        hazards: spec
            .hazard_names
            .iter()
            .zip(&field.sources)
            .map(|(name, s)| (name.clone(), s.center))
            .collect(),
        path: path.clone(),
        family: plan
            .extremals
            .iter()
            .filter(|e| e.vbar != plan.best.vbar)
            .map(|e| e.points())
            .collect(),
        waypoints: path.iter().step_by(100).copied().collect(),
        start: spec.plan.start,
        goal: spec.plan.goal,
        flown: None,
        fence: Default::default(),
    };
    let svg = map_svg(&input).unwrap();
    keep("planned-map.svg", &svg);
    let doc = parse(&svg);
    let f = frame(&doc);
    assert_eq!(
        in_plot(coloured(&doc, "polyline", "stroke", BLUE), f, None).len(),
        1
    );
    // Drawn family paths are simplified but still run from A to B.
    let (x, y) = (axis(&doc, true), axis(&doc, false));
    let at = |m: (f64, f64)| (x.px(m.0), y.px(m.1));
    let family = in_plot(coloured(&doc, "polyline", "stroke", FAMILY), f, None);
    assert_eq!(family.len(), input.family.len());
    for e in family {
        let p = points(e);
        near(p[0], at((-300.0, -400.0)), 1.0, "extremal start");
        near(p[p.len() - 1], at((300.0, 300.0)), 1.0, "extremal end");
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
