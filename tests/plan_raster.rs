//! The planner over raster risk maps (`[[risk_map]]`): the paper's field sampled on a raster
//! plans as the field itself, mirror symmetry, the envelope theorem, and the global lattice on
//! a raster with point sources; the bundled population mission plans with every V̄.

use mavplan::plan::seed::Lattice;
use mavplan::plan::sweep::lattice_family;
use mavplan::risk::{Field, Outside, Shape, Source};
use mavplan_testkit::paper::spec as paper;
use mavplan_testkit::raster::{city, sampled};

/// The paper's field on 601 × 601 cells 0.02 map units apart over −6..6.
fn paper_raster() -> Field {
    let field = paper().plan.field;
    let map = sampled(&field, [-6.0, -6.0], [6.0, 6.0], [601, 601], Outside::Edge);
    Field::with_maps(Vec::new(), vec![map])
}

#[test]
fn the_papers_field_on_a_raster_plans_as_the_field_itself() {
    let spec = paper();
    let analytic = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    let mut input = spec.plan.clone();
    input.field = paper_raster();
    let raster = mavplan::plan::plan(&input, &mavplan::progress::Silent).unwrap();
    assert!(
        raster.sweep.iter().all(|r| r.converged),
        "every V̄ converges"
    );
    let (a, r) = (analytic.best.risk_integral(), raster.best.risk_integral());
    // The spline smooths by h²/6 ∇²f: a few parts in 10⁴ here.
    assert!((r - a).abs() < 2e-3 * a, "raster {r} vs analytic {a}");
    // Its path, flown through the analytic field, is as good as the analytic optimum.
    let through = spec.plan.field.path_integral(&raster.best.points());
    assert!(through < a * (1.0 + 2e-3), "{through} vs {a}");
    for row in &raster.sweep {
        assert!(row.j_aux.is_finite() && row.terminal_miss < 1e-6 && row.hamiltonian_drift < 1e-5);
    }
}

#[test]
fn a_mirror_symmetric_raster_gives_mirror_extremals_of_equal_risk() {
    // One rational hazard on the chord, on a raster whose rows are symmetric about y = 0.
    let hazard = Field::new(vec![Source::new(
        [0.0, 0.0],
        3.0,
        1.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    let field = Field::with_maps(
        Vec::new(),
        vec![sampled(
            &hazard,
            [-7.0, -5.0],
            [7.0, 5.0],
            [351, 251],
            Outside::Edge,
        )],
    );
    let (one, two, bulge) = mavplan_testkit::extremals::mirror_extremals(&field);
    assert!(bulge.abs() > 1.0, "the extremal goes round (bulge {bulge})");
    assert!((one.j_aux - two.j_aux).abs() < 1e-9 * one.j_aux);
    for (u, v) in one.states.iter().zip(&two.states) {
        assert!(
            (u[0] - v[0]).abs() < 1e-6 && (u[1] + v[1]).abs() < 1e-6,
            "{u:?} vs {v:?}"
        );
    }
}

#[test]
fn on_a_raster_the_sweep_slope_is_minus_the_hamiltonian() {
    let spec = paper();
    let field = paper_raster();
    let mut input = spec.plan.clone();
    input.field = field.clone();
    input.solver.sweep = 16;
    let plan = mavplan::plan::plan(&input, &mavplan::progress::Silent).unwrap();
    let (slope, h) =
        mavplan_testkit::extremals::envelope_slope(&field, input.start, input.goal, &plan);
    assert!(
        (slope + h).abs() < 1e-4 * h.abs(),
        "dR/dV̄ = {slope}, H = {h}"
    );
}

#[test]
fn the_global_lattice_finds_nothing_better_on_a_raster_with_point_sources() {
    // The benchmark's city (districts on a raster and ten point sources), on 300 × 300 cells
    // and on the benchmark's own 1000 × 1000.
    // Dijkstra on a lattice 4× finer than the planner's, on the exact raster field, for a
    // spread of multipliers λ, is a global search: every lattice path no longer than the
    // longest admissible V̄ is admissible, so none may have less risk than the sweep's best.
    // (The Lagrangian comparison of tests/plan.rs does not apply here: at the best's λ the
    // lattice's unconstrained optimum is a detour of 1.4 V̄_max.)
    for n in [300, 1000] {
        global_lattice_check(&city(n, 16));
    }
}

fn global_lattice_check(input: &mavplan::plan::PlanInput) {
    let plan = mavplan::plan::plan(input, &mavplan::progress::Silent).unwrap();
    assert!(plan.sweep.iter().all(|r| r.converged), "every V̄ converges");
    let field = &input.field;
    let longest = input.limits.path_length[1];
    let lat = Lattice::new(field, input.start, input.goal, longest * 1.05, 321);
    let targets = mavplan::plan::vbar_grid(input.limits.path_length, 16);
    let family = lattice_family(&lat, &targets, 0.01);
    let best = plan.best.risk_integral();
    let admissible: Vec<f64> = family
        .iter()
        .filter(|lp| lp.length <= longest)
        .map(|lp| field.path_integral(&lp.points))
        .collect();
    assert!(
        admissible.len() >= 8,
        "{} admissible lattice paths",
        admissible.len()
    );
    let lowest = admissible.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        lowest >= best * (1.0 - 1e-6),
        "lattice {lowest} vs best {best}"
    );
    // And the lattice's best is in the same corridor: within its staircase bias.
    assert!(lowest < best * 1.1, "lattice {lowest} vs best {best}");
}

#[test]
fn the_population_mission_plans_every_path_length() {
    let spec =
        mavplan::spec::load(&mavplan_testkit::repo().join("missions/zurich-population.toml"))
            .unwrap();
    assert_eq!(spec.plan.field.maps.len(), 1);
    assert_eq!(spec.plan.field.sources.len(), 1);
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    for row in &plan.sweep {
        assert!(row.converged, "{row:?}");
        let numbers = [
            row.vbar,
            row.j_aux,
            row.vbar_j_aux,
            row.terminal_miss,
            row.hamiltonian_drift,
        ];
        assert!(numbers.iter().all(|v| v.is_finite()), "{row:?}");
    }
    // The town on the chord (7 per metre at its peak) is flown round, not over.
    let peak = plan
        .best
        .points()
        .iter()
        .map(|p| spec.plan.field.value(*p))
        .fold(0.0, f64::max);
    assert!(peak < 2.0, "the path meets f = {peak}");
}
