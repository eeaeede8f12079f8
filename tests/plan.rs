//! The planner against known answers: the paper's example, closed-form cases, the envelope
//! theorem, and a global lattice search.

use mavplan::plan::pmp::{Problem, Terminal};
use mavplan::plan::seed::Lattice;
use mavplan::plan::{shooting, Plan2d};
use mavplan::risk::{Field, Shape, Source};
use mavplan::spec::{self, MissionSpec};
use mavplan_testkit::fields;
use mavplan_testkit::paper::spec as paper;

/// The paper's mission, its hazard field and its plan.
fn paper_planned() -> (MissionSpec, Field, Plan2d) {
    let spec = paper();
    let field = spec.plan.field.clone();
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    (spec, field, plan)
}

/// The paper's boundary problem for path length `vbar`, the goal reached exactly.
fn paper_problem<'a>(spec: &MissionSpec, field: &'a Field, vbar: f64) -> Problem<'a> {
    Problem {
        field,
        start: spec.plan.start,
        goal: spec.plan.goal,
        vbar,
        terminal: Terminal::Exact,
    }
}

fn mission(body: &str) -> MissionSpec {
    let text = format!("[frame]\norigin = {{ lat = 47.0, lon = 8.0, alt_m = 400.0 }}\n{body}");
    spec::parse(&text, std::path::Path::new("test.toml")).unwrap()
}

#[test]
fn paper_example_finds_the_true_optimum_and_a_monotone_sweep() {
    let spec = paper();
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    assert_eq!(plan.sweep.len(), 64);
    assert!(plan.sweep.iter().all(|r| r.converged), "every V̄ converges");
    let best = plan.best.risk_integral();
    assert!(
        best < 5.75,
        "best ∫f dℓ = {best} (the paper's table reached only 5.865)"
    );
    assert!(
        plan.best.terminal_miss < 1e-6,
        "miss {}",
        plan.best.terminal_miss
    );
    assert!(plan.best.h_drift < 1e-8, "H drift {}", plan.best.h_drift);
    for w in plan.sweep.windows(2) {
        let rise = w[1].vbar_j_aux / w[0].vbar_j_aux - 1.0;
        assert!(
            rise <= 0.005,
            "V̄·J_aux rises by {:.3} % from V̄ = {} to {}",
            100.0 * rise,
            w[0].vbar,
            w[1].vbar
        );
    }
    // The paper's table landed on poorer extremals at these V̄ (Fig. 3): 14.999 and 16.191.
    for (vbar, paper_value) in [(13.543, 14.999), (13.798, 16.191)] {
        let row = plan
            .sweep
            .iter()
            .min_by(|a, b| (a.vbar - vbar).abs().total_cmp(&(b.vbar - vbar).abs()))
            .unwrap();
        assert!(
            row.vbar_j_aux < 0.45 * paper_value,
            "at V̄ = {} we have {}",
            row.vbar,
            row.vbar_j_aux
        );
    }
    // Paper §3.6: the risk in time is T* · J_aux and the speed V̄/T*.
    let t = plan.timing;
    assert!((t.speed_mps * t.flight_time_s - plan.best.vbar * spec.frame.unit_m).abs() < 1e-6);
    assert!((t.risk_over_time - t.flight_time_s * plan.best.j_aux).abs() < 1e-9);
}

#[test]
fn no_hazards_gives_the_straight_line() {
    let spec = mission(
        "[route]\nstart = [-2.0, 1.0]\ngoal = [5.0, -3.0]\n[limits]\npath_length = [1.0, 20.0]\n",
    );
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    let (a, b) = (spec.plan.start, spec.plan.goal);
    let chord = spec.plan.chord();
    assert!((plan.best.vbar - chord).abs() < 1e-12);
    assert_eq!(plan.best.risk_integral(), 0.0);
    for z in &plan.best.states {
        // Distance of each point from the line AB.
        let cross = ((b[0] - a[0]) * (z[1] - a[1]) - (b[1] - a[1]) * (z[0] - a[0])) / chord;
        assert!(cross.abs() < 1e-12);
    }
    assert_eq!(plan.best.states.len(), spec.plan.solver.steps + 1);
}

#[test]
fn hazard_symmetric_about_the_chord_gives_mirror_extremals_of_equal_risk() {
    let field = Field::new(vec![Source::new(
        [0.0, 0.0],
        3.0,
        1.0,
        1.0,
        1.0,
        0.0,
        Shape::Rational,
    )]);
    let (one, two, bulge) = mavplan_testkit::extremals::mirror_extremals(&field);
    assert!(
        bulge.abs() > 1.0,
        "the extremal goes round the hazard (bulge {bulge})"
    );
    assert!(
        (one.j_aux - two.j_aux).abs() < 1e-10 * one.j_aux,
        "{} vs {}",
        one.j_aux,
        two.j_aux
    );
    for (u, v) in one.states.iter().zip(&two.states) {
        assert!(
            (u[0] - v[0]).abs() < 1e-7 && (u[1] + v[1]).abs() < 1e-7,
            "{u:?} vs {v:?}"
        );
    }
    assert!(one.terminal_miss < 1e-9 && two.terminal_miss < 1e-9);
}

#[test]
fn sweep_slope_is_minus_the_hamiltonian() {
    // Envelope theorem: min ∫ f dℓ over paths of length L has derivative −λ, and λ = H.
    let (spec, field, plan) = paper_planned();
    let (slope, h) =
        mavplan_testkit::extremals::envelope_slope(&field, spec.plan.start, spec.plan.goal, &plan);
    assert!(
        (slope + h).abs() < 1e-5 * h.abs(),
        "dR/dV̄ = {slope}, H = {h}"
    );
}

#[test]
fn a_fine_lattice_finds_no_better_corridor() {
    // Dijkstra on a lattice 4× finer than the planner's, for the Lagrangian ∫ (f + H) dℓ of an
    // extremal, is a global search: it must come out in the same corridor and no cheaper than
    // the extremal by more than the lattice's own bias. Checked across the sweep, above
    // V̄ = 10: nearer the chord the lattice has many staircases of equal cost to the straight line.
    let (spec, field, plan) = paper_planned();
    let lat = Lattice::new(
        &field,
        spec.plan.start,
        spec.plan.goal,
        spec.plan.limits.path_length[1] * 1.05,
        321,
    );
    for e in plan
        .extremals
        .iter()
        .filter(|e| e.vbar > 10.0)
        .step_by(6)
        .chain([&plan.best])
    {
        let h = e.hamiltonian;
        let pts = e.points();
        let ours = field.path_integral(&pts) + h * e.vbar;
        let lp = lat.geodesic(h).unwrap();
        let theirs = field.path_integral(&lp.points) + h * lp.length;
        assert!(
            theirs > ours * 0.995,
            "V̄ = {}: lattice {theirs} vs extremal {ours}",
            e.vbar
        );
        let far = lp
            .points
            .iter()
            .map(|q| {
                pts.iter()
                    .map(|p| (p[0] - q[0]).hypot(p[1] - q[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        assert!(
            far < 0.3,
            "V̄ = {}: the lattice path strays {far} from the extremal",
            e.vbar
        );
    }
}

#[test]
fn risk_integral_does_not_depend_on_the_step() {
    let (spec, field, plan) = paper_planned();
    let p = paper_problem(&spec, &field, plan.best.vbar);
    let coarse = shooting::refine(&p, &plan.best, 8, 500).unwrap();
    let fine = shooting::refine(&p, &plan.best, 8, 8000).unwrap();
    assert!((coarse.j_aux - fine.j_aux).abs() < 1e-8 * fine.j_aux);
    // And the polyline through the states, integrated by adaptive quadrature, agrees.
    let poly = field.path_integral(&fine.points());
    assert!(
        (poly - fine.risk_integral()).abs() < 1e-6 * poly,
        "{poly} vs {}",
        fine.risk_integral()
    );
}

#[test]
fn speed_and_time_limits_give_t_star_and_v() {
    let spec = mission(
        "unit_m = 100.0\n[route]\nstart = [-3.0, -4.0]\ngoal = [3.0, 3.0]\n[limits]\nspeed_mps = [10.0, 16.0]\ntime_s = [90.0, 140.0]\n\
         [[hazard]]\ncenter = [-1.3, -1.3]\na = 4.0\n[solver]\nsweep = 16\n",
    );
    // V̄ = V·T over V ∈ [10, 16], T ∈ [90, 140], in map units, clipped below by the chord.
    assert_eq!(spec.plan.limits.path_length, [spec.plan.chord(), 22.4]);
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    let l = plan.best.vbar * 100.0;
    let t = plan.timing;
    let expect_t = (l / 16.0).max(90.0);
    assert!((t.flight_time_s - expect_t).abs() < 1e-9 && (t.speed_mps - l / expect_t).abs() < 1e-9);
    assert!((10.0..=16.0).contains(&t.speed_mps) && (90.0..=140.0).contains(&t.flight_time_s));
}

/// Field 46 of `mavplan_testkit::fields`: three anisotropic, rotated hazards, two of them on the
/// chord. Before the linearised seed near the chord (`plan::chord`), its first V̄ above the
/// chord (1.004 chords) had no coarse solution: its only lattice seed was the shortest corridor
/// with a saturated λ ≈ 1.3e3, where the extremal has λ + f ≈ 46.
const NEAR_CHORD_FIELD: &str = "unit_m = 100.0\n[route]\n\
    start = [-1.6188043535032186, -4.935738247745204]\ngoal = [-0.8568612733518552, -11.09924586061419]\n\
    [limits]\npath_length = [6.210425376033793, 7.796003058025577]\n\
    [[hazard]]\ncenter = [-1.3077060571185628, -8.10729341616875]\na = 0.5808600556428749\n\
    b = 1.730627630430458\nc = 2.5553020106117095\nd = 1.7343360456886558\n\
    rotation_deg = 111.99893439308877\nshape = \"gaussian\"\n\
    [[hazard]]\ncenter = [-0.9667007995189714, -9.498592869705467]\na = 3.244041139046145\n\
    b = 0.4136146661970125\nc = 1.8850034109012155\nd = 0.9245286853794801\n\
    rotation_deg = 29.256619922182562\n\
    [[hazard]]\ncenter = [-1.4997200468200211, -5.899034653914159]\na = 1.8405041912063869\n\
    b = 1.3876092933055586\nc = 0.7371375050934865\nd = 0.39545512484000356\n\
    rotation_deg = 160.15536992752487\n";

#[test]
fn the_first_path_length_above_the_chord_converges() {
    let spec = mission(NEAR_CHORD_FIELD);
    let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
    let chord = spec.plan.chord();
    let first = &plan.sweep[1];
    assert!(first.vbar < 1.005 * chord, "V̄ = {}", first.vbar);
    assert!(first.converged, "{first:?}");
    assert!(first.terminal_miss < 1e-9, "{first:?}");
    assert!(plan.sweep.iter().all(|r| r.converged), "every V̄ converges");
    // The least ∫ f dℓ over paths of length at most V̄ cannot grow with V̄.
    for w in plan.sweep.windows(2) {
        assert!(
            w[1].vbar_j_aux <= w[0].vbar_j_aux,
            "{:?} then {:?}",
            w[0],
            w[1]
        );
    }
}

/// Whether an extremal's costate comes near zero: min |ψ| under a tenth of max |ψ| along it.
fn costate_nearly_vanishes(e: &mavplan::plan::pmp::Extremal) -> bool {
    let norms: Vec<f64> = e.states.iter().map(|z| z[2].hypot(z[3])).collect();
    let (lo, hi) = norms.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &n| {
        (lo.min(n), hi.max(n))
    });
    lo < 0.1 * hi
}

#[test]
fn every_path_length_converges_on_random_fields() {
    // Fields as a new user writes them (3–12 anisotropic, rotated hazards, some on the chord,
    // V̄ up to 1.2–1.8 chords), 64 V̄ each. Every V̄ converges, except in a band where the
    // extremal branch leading into it has a costate about to vanish (H + f → 0 on the path:
    // the heading is undefined there and no regular extremal continues; docs/math.md, "Where
    // no extremal is found"). Field 2 has such a band; field 46 failed near the chord
    // before the linearised seed.
    let mut banded = Vec::new();
    for seed in 0..60 {
        let spec = fields::mission(seed);
        let plan = mavplan::plan::plan(&spec.plan, &mavplan::progress::Silent).unwrap();
        let rows = &plan.sweep;
        let extremal = |vbar: f64| plan.extremals.iter().find(|e| e.vbar == vbar);
        let mut i = 0;
        while i < rows.len() {
            if rows[i].converged {
                i += 1;
                continue;
            }
            let end = (i..rows.len())
                .find(|&j| rows[j].converged)
                .unwrap_or(rows.len());
            let borders = [i.checked_sub(1), (end < rows.len()).then_some(end)];
            let vanishing = borders
                .iter()
                .flatten()
                .filter_map(|&j| extremal(rows[j].vbar))
                .any(costate_nearly_vanishes);
            assert!(
                vanishing,
                "field {seed}: V̄ {}..{} failed ({:?}), and no neighbouring extremal's costate \
                 nearly vanishes\n{}",
                rows[i].vbar,
                rows[end - 1].vbar,
                rows[i].error,
                fields::mission_text(seed)
            );
            banded.push(seed);
            i = end;
        }
    }
    assert!(banded.len() <= 2, "bands in fields {banded:?}");
}

/// The sweep's rows are solved at an eighth of the steps, where their RK4 error estimate
/// allows (`plan::sweep::J_AUX_TOL`): every row's J_aux agrees with the same extremal solved
/// again at the full 2000 steps to within that tolerance (the estimate is honest), and the
/// chosen one is the full-step solution.
#[test]
fn the_sweep_rows_are_as_accurate_as_their_error_estimate_says() {
    let (spec, field, plan) = paper_planned();
    assert_eq!(plan.extremals.len(), 64);
    let mut worst: f64 = 0.0;
    for e in &plan.extremals {
        let p = paper_problem(&spec, &field, e.vbar);
        let full = shooting::refine(&p, e, 8, 2000).unwrap();
        worst = worst.max((e.j_aux - full.j_aux).abs() / full.j_aux);
    }
    eprintln!("worst row against 2000 steps: {worst:e}");
    assert!(worst <= mavplan::plan::sweep::J_AUX_TOL, "{worst:e}");
    // Not trivially: the rows are not the full-step solutions.
    assert!(worst > 1e-12, "{worst:e}");
    assert_eq!(plan.best.states.len(), 2001);
}
