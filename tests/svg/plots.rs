//! The altitude profile and the V̄ sweep.

use super::*;

/// The plot's frame and legend box of a chart, after checking its `[title, x title, y title]`
/// (bold; under the frame; rotated) and that every one of `entries` is in the legend.
fn titled_with_legend(doc: &Document, [title, x, y]: [&str; 3], entries: &[&str]) -> (Box4, Box4) {
    let f = frame(doc);
    let legend = grey_box(doc).expect("a legend box");
    assert!(label(doc, title).bold);
    assert!(label(doc, x).y > f.b);
    assert!(label(doc, y).rotated);
    for words in entries {
        let l = label(doc, words);
        assert!(legend.contains((l.x, l.y)), "{words:?} outside the legend");
    }
    (f, legend)
}

#[test]
fn profile_has_terrain_band_altitude_and_waypoints_where_the_axes_say() {
    let input = hilly_profile();
    let svg = profile_svg(&input).unwrap();
    keep("paper-fig2-profile.svg", &svg);
    let doc = parse(&svg);
    let (f, legend) = titled_with_legend(
        &doc,
        [
            "paper-fig2 — altitude profile",
            "distance along the route (m)",
            "altitude AMSL (m)",
        ],
        &[
            "terrain",
            "clearance band, 57–60 m above terrain",
            "planned altitude",
            "11 waypoints, straight legs",
        ],
    );
    let (x, y) = (axis(&doc, true), axis(&doc, false));
    let at = |d: f64, a: f64| (x.px(d), y.px(a));
    assert_eq!(
        in_plot(coloured(&doc, "polygon", "fill", TERRAIN), f, Some(legend)).len(),
        1
    );

    // The planned altitude: every vertex drawn is a sample, and every sample is within the
    // simplification's half pixel of the line (plus the pixel of rounding).
    let lines = in_plot(coloured(&doc, "polyline", "stroke", BLUE), f, Some(legend));
    assert_eq!(lines.len(), 1);
    let altitude = points(lines[0]);
    assert!(altitude.len() >= 10 && altitude.len() < input.distance_m.len());
    let samples: Vec<(f64, f64)> = input
        .distance_m
        .iter()
        .zip(&input.altitude_m)
        .map(|(&d, &a)| at(d, a))
        .collect();
    for p in &altitude {
        let closest = samples
            .iter()
            .map(|q| (q.0 - p.0).hypot(q.1 - p.1))
            .fold(f64::INFINITY, f64::min);
        assert!(
            closest <= 1.5,
            "vertex {p:?} is {closest} px off the samples"
        );
    }
    for q in &samples {
        assert!(
            distance_to(*q, &altitude) <= 2.0,
            "sample {q:?} off the line"
        );
    }

    // Waypoints: vermillion dots (each on a white one), where the axes say.
    let dots = in_plot(
        coloured(&doc, "circle", "fill", VERMILLION),
        f,
        Some(legend),
    );
    assert_eq!(dots.len(), input.waypoints.len());
    for (w, &(d, a)) in dots.iter().zip(&input.waypoints) {
        let (px, py) = (num(*w, "cx"), num(*w, "cy"));
        let q = at(d, a);
        assert!((px - q.0).abs() <= 1.0 && (py - q.1).abs() <= 1.0, "{d} m");
    }
    // The legs between them: dashes, every one on the straight lines between waypoints.
    let wps: Vec<(f64, f64)> = input.waypoints.iter().map(|&(d, a)| at(d, a)).collect();
    let dashes = in_plot(
        coloured(&doc, "polyline", "stroke", VERMILLION),
        f,
        Some(legend),
    );
    assert!(
        dashes.len() > input.waypoints.len(),
        "{} dashes",
        dashes.len()
    );
    for dash in dashes {
        for p in points(dash) {
            assert!(distance_to(p, &wps) <= 1.5, "dash point {p:?} off the legs");
        }
    }
    // The band's top is terrain + clearance at the highest terrain point.
    let band = in_plot(coloured(&doc, "polygon", "fill", GREEN), f, Some(legend));
    assert_eq!(band.len(), 1);
    let top = points(band[0])
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let expect = input
        .terrain_m
        .iter()
        .cloned()
        .fold(f64::NEG_INFINITY, f64::max)
        + 60.0;
    assert!((top - y.px(expect)).abs() <= 1.0, "{top} px vs {expect} m");
    // The band and the legend box leave each other alone: the data stays below the legend.
    assert!(altitude.iter().all(|p| p.1 > legend.b));
    // The note gives the least height of the altitude above the terrain (here the clearance).
    assert_eq!(
        labels_with(&doc, "terrain: 60 m (clearance 60 m, tolerance 3 m)").len(),
        1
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
    let svg = profile_svg(&input).unwrap();
    let doc = parse(&svg);
    let f = frame(&doc);
    label(&doc, "distance along the route (km)");
    // The tick labels are kilometres: the waypoints (metres) land where they say.
    let (x, y) = (axis(&doc, true), axis(&doc, false));
    let dots = in_plot(
        coloured(&doc, "circle", "fill", VERMILLION),
        f,
        grey_box(&doc),
    );
    assert_eq!(dots.len(), input.waypoints.len());
    for (w, &(d, a)) in dots.iter().zip(&input.waypoints) {
        assert!((num(*w, "cx") - x.px(d / 1000.0)).abs() <= 1.0, "{d} m");
        assert!((num(*w, "cy") - y.px(a)).abs() <= 1.0, "{a} m");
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
    // J_aux with Unicode subscripts, as plain text.
    let (f, legend) = titled_with_legend(
        &doc,
        ["paper-fig2 — V̄ sweep", "V̄ (map units)", "V̄·Jₐᵤₓ = ∫f dℓ"],
        &[
            "converged extremal",
            "not converged (1), at the axis",
            "chosen V̄*",
        ],
    );

    let (x, y) = (axis(&doc, true), axis(&doc, false));
    // The dots: blue on white rims, one per converged row, where the axes say.
    let dots = in_plot(coloured(&doc, "circle", "fill", BLUE), f, Some(legend));
    assert_eq!(dots.len(), 63);
    for (p, r) in dots.iter().zip(rows.iter().filter(|r| r.converged)) {
        assert!((num(*p, "cx") - x.px(r.vbar)).abs() <= 1.0, "V̄ {}", r.vbar);
        assert!(
            (num(*p, "cy") - y.px(r.vbar_j_aux)).abs() <= 1.0,
            "V̄ {}",
            r.vbar
        );
    }
    // The row that failed: a cross at its V̄, at the axis below every converged point.
    let arms = in_plot(
        coloured(&doc, "line", "stroke", VERMILLION),
        f,
        Some(legend),
    );
    assert_eq!(arms.len(), 2, "one cross");
    let (mx, my) = centre_of_line(arms[0]);
    assert!((mx - x.px(rows[20].vbar)).abs() <= 1.0);
    assert!(my < f.b && dots.iter().all(|p| num(*p, "cy") < my));
    // The line breaks where the row failed: two runs, 20 and 43 rows.
    let runs: Vec<usize> = in_plot(coloured(&doc, "polyline", "stroke", BLUE), f, Some(legend))
        .into_iter()
        .map(|l| points(l).len())
        .collect();
    assert_eq!(runs, [20, 43]);
    // The chosen row: an orange ring on its dot, and its label.
    let rings: Vec<Node> = in_plot(coloured(&doc, "circle", "stroke", ORANGE), f, Some(legend));
    assert_eq!(rings.len(), 1);
    assert!((num(rings[0], "cx") - x.px(best)).abs() <= 1.0);
    assert_eq!(labels_with(&doc, "V̄* = 14.56, ∫f dℓ = 5.70").len(), 1);
}
