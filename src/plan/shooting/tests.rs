//! Tests of the shooting solvers (kept apart so that `shooting.rs` reads as the solver).

use super::*;
use crate::plan::test_field as field;

#[test]
fn penalty_solution_satisfies_its_transversality_condition() {
    let f = field();
    let k = 50.0;
    let p = Problem {
        field: &f,
        start: [-3.0, -4.0],
        goal: [3.0, 3.0],
        vbar: 11.0,
        terminal: Terminal::Penalty(k),
    };
    let lat = crate::plan::seed::Lattice::new(&f, p.start, p.goal, 11.0, 81);
    let lp = lat.geodesic(0.3).unwrap();
    let g = crate::plan::seed::guess_from_path(&f, &lp.points, 0.3, 11.0, 8);
    let e = solve(&p, &g, 2000).unwrap();
    let end = e.states.last().unwrap();
    // ψ(1) = −k (x(1) − B), so the miss is |ψ(1)| / k.
    assert!((e.terminal_miss - end[2].hypot(end[3]) / k).abs() < 1e-9);
    assert!(
        e.terminal_miss > 1e-5,
        "a penalty solution misses B a little"
    );
}

#[test]
fn a_borrowed_jacobian_serves_the_polish_and_a_wrong_one_is_replaced() {
    let f = field();
    let p = Problem {
        field: &f,
        start: [-3.0, -4.0],
        goal: [3.0, 3.0],
        vbar: 11.0,
        terminal: Terminal::Exact,
    };
    let lat = crate::plan::seed::Lattice::new(&f, p.start, p.goal, 11.0, 81);
    let lp = lat.geodesic(0.3).unwrap();
    let g = crate::plan::seed::guess_from_path(&f, &lp.points, 0.3, 11.0, 8);
    let c = solve_coarse(&p, &g, 256).unwrap();
    let psi0 = [c.nodes[0][2], c.nodes[0][3]];
    let own = single_shooting(&p, psi0, 256, 1e-11, 12, None).unwrap();
    // The coarse solve's Φ chained over its segments is the single-shooting Jacobian at
    // its step: it differs from the fine one by RK4's error.
    let chained = c.jacobian.expect("the coarse solve hands on its Jacobian");
    let scale = own.jacobian.norm();
    assert!(
        (chained - own.jacobian).norm() < 1e-4 * scale,
        "chained {chained} vs integrated {}",
        own.jacobian
    );
    let borrowed = single_shooting(&p, psi0, 256, 1e-11, 12, Some(chained)).unwrap();
    // A Jacobian of the wrong sign points every step uphill: the line search fails and
    // the step's own Jacobian is integrated instead.
    let wrong = single_shooting(&p, psi0, 256, 1e-11, 12, Some(-chained)).unwrap();
    // A Jacobian 5 % off makes each chord step cut the residual about twentyfold: kept,
    // under Broyden's update. One 40 % off cuts it by less than BROYDEN_RATIO: its own
    // Jacobian is integrated after the first step. Both land where Newton does.
    let off = single_shooting(&p, psi0, 256, 1e-11, 12, Some(chained * 1.05)).unwrap();
    let far_off = single_shooting(&p, psi0, 256, 1e-11, 12, Some(chained * 1.4)).unwrap();
    for shot in [&borrowed, &wrong, &off, &far_off] {
        let (a, b) = (shot.states[0], own.states[0]);
        assert!(
            (a[2] - b[2]).hypot(a[3] - b[3]) < 1e-10,
            "ψ(0) {a:?} vs {b:?}"
        );
        let end = shot.states.last().unwrap();
        assert!((end[0] - p.goal[0]).hypot(end[1] - p.goal[1]) < 1e-10);
    }
}

#[test]
fn broydens_update_meets_the_secant_and_keeps_the_rest() {
    let jac = Matrix2::new(2.0, -1.0, 0.5, 3.0);
    let ds = Vector2::new(0.3, -0.7);
    let dr = Vector2::new(1.1, 0.2);
    let updated = broyden(&jac, &ds, &dr);
    assert!((updated * ds - dr).norm() < 1e-14, "the secant J′ ds = dr");
    // Across ds it is the matrix it was.
    let across = Vector2::new(0.7, 0.3);
    assert!((updated * across - jac * across).norm() < 1e-14);
    // A step the Jacobian already predicts changes nothing.
    assert!((broyden(&jac, &ds, &(jac * ds)) - jac).norm() < 1e-15);
}

#[test]
fn the_condensed_newton_step_is_the_dense_systems_solution() {
    // From a lattice seed (far from the extremal, so every block counts), for the exact and
    // the penalised terminal condition: condensing solves the same 30 × 30 system.
    let f = field();
    let lat = crate::plan::seed::Lattice::new(&f, [-3.0, -4.0], [3.0, 3.0], 12.0, 81);
    let lp = lat.geodesic(0.3).unwrap();
    for terminal in [Terminal::Exact, Terminal::Penalty(50.0)] {
        let p = Problem {
            field: &f,
            start: [-3.0, -4.0],
            goal: [3.0, 3.0],
            vbar: 12.0,
            terminal,
        };
        let mut g = crate::plan::seed::guess_from_path(&f, &lp.points, 0.3, 12.0, 8);
        g.nodes[0][0] = p.start[0];
        g.nodes[0][1] = p.start[1];
        let e = ms_residual(&p, &g.nodes, 16, true).unwrap();
        let ours = e.newton_step(&p).unwrap();
        let dense = e.dense(&p).lu().solve(&e.residual).unwrap();
        let scale = dense.norm();
        assert!(
            (&ours - &dense).norm() < 1e-9 * scale,
            "{terminal:?}: condensed {ours} vs dense {dense}"
        );
        assert!(
            e.residual.norm() > 1e-3,
            "the seed is not already a solution"
        );
    }
}
