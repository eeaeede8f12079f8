//! The planner through the far-field approximation against the exact planner.

use crate::plan::{self, Limits, PlanInput, SolverOptions};
use crate::risk::far::tests::scale_like;
use crate::risk::{FarFieldMode, Field};

#[test]
fn a_plan_through_the_approximation_is_as_good_as_the_exact_one() {
    // A seed whose field the exact planner solves at every V̄.
    const SEED: u64 = 7;
    let input = |mode| PlanInput {
        field: Field::new(scale_like(200, SEED, false)),
        start: [-3.0, -4.0],
        goal: [3.0, 3.0],
        limits: Limits {
            path_length: [9.22, 14.56],
            speed_mps: None,
            time_s: None,
        },
        unit_m: 100.0,
        solver: SolverOptions {
            sweep: 16,
            far_field: mode,
            ..SolverOptions::default()
        },
    };
    let silent = &crate::progress::Silent;
    let exact = plan::plan(&input(FarFieldMode::Exact), silent).expect("exact plan");
    let approx = plan::plan(&input(FarFieldMode::Approximate), silent).expect("approximate plan");
    let converged = |p: &plan::Plan2d| p.sweep.iter().map(|r| r.converged).collect::<Vec<_>>();
    println!(
        "converged: exact {:?}, approximate {:?}",
        converged(&exact),
        converged(&approx)
    );
    assert!(exact.sweep.iter().all(|r| r.converged), "{:?}", exact.sweep);
    assert!(
        approx.sweep.iter().all(|r| r.converged),
        "{:?}",
        approx.sweep
    );
    // The reported figure is the exact field's integral along the approximate plan's path.
    let field = Field::new(scale_like(200, SEED, false));
    let along = plan::pmp::simpson_j_aux(
        &approx
            .best
            .states
            .iter()
            .map(|z| field.value([z[0], z[1]]))
            .collect::<Vec<_>>(),
    ) * approx.best.vbar;
    assert_eq!(approx.best.risk_integral(), along);
    // So are the sweep's, row by row.
    for (r, e) in approx.sweep.iter().zip(&approx.extremals) {
        let fs: Vec<f64> = e.states.iter().map(|z| field.value([z[0], z[1]])).collect();
        assert_eq!(
            r.vbar_j_aux,
            plan::pmp::simpson_j_aux(&fs) * e.vbar,
            "V̄ {}",
            r.vbar
        );
    }
    let (a, e) = (approx.best.risk_integral(), exact.best.risk_integral());
    println!(
        "∫ f dℓ: approximate {a:.8}, exact {e:.8}, {:+.2e}",
        (a - e) / e
    );
    assert!((a - e).abs() <= 1e-3 * e, "{a} vs {e}");
}
