//! The altitude profile and the V̄ sweep.

use super::*;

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
    // J_aux is set with a subscript; the plain label is the element's aria-label.
    let y_label = one(&doc, "axis-label-y");
    assert_eq!(y_label.attribute("aria-label"), Some("V̄·J_aux = ∫f dℓ"));
    assert_eq!(text_of(y_label), "V̄·Jaux = ∫f dℓ");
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
