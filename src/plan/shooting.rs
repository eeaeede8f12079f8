//! Shooting on the boundary problem of [`super::pmp`]: Newton on the variational equations.
//!
//! The unknown ψ(0) is found by Newton's method with the Jacobian from Φ. For robustness the
//! first solve is a multiple-shooting one (Bock): the path is cut into segments whose starting
//! states are unknowns too, seeded from a lattice path, which widens Newton's basin from a
//! sliver around one ψ(0) to the whole corridor. The answer is then polished by plain single
//! shooting on ψ(0) at the fine step, so that one integration from A reaches B.

use nalgebra::{DMatrix, DVector, Matrix2x4, Vector2};

use super::pmp::{finish, integrate, Extremal, Mat4, PmpError, Problem, State, Terminal};

/// Starting guesses for multiple shooting: the states at s = k / M, k = 0..M (z[0] holds A).
#[derive(Debug, Clone)]
pub struct Guess {
    /// Node states; node 0's position must be A.
    pub nodes: Vec<State>,
}

fn terminal_residual(p: &Problem, end: &State) -> [f64; 2] {
    match p.terminal {
        Terminal::Exact => [end[0] - p.goal[0], end[1] - p.goal[1]],
        Terminal::Penalty(k) => [
            end[2] + k * (end[0] - p.goal[0]),
            end[3] + k * (end[1] - p.goal[1]),
        ],
    }
}

/// The rows of the terminal residual's Jacobian with respect to the segment's start state.
fn terminal_rows(p: &Problem, phi: &Mat4) -> Matrix2x4<f64> {
    match p.terminal {
        Terminal::Exact => phi.fixed_rows::<2>(0).into_owned(),
        Terminal::Penalty(k) => phi.fixed_rows::<2>(2) + phi.fixed_rows::<2>(0) * k,
    }
}

/// Unknowns: ψ(0) (2), then the full states of nodes 1..M (4 each).
/// Residual, Jacobian (when asked for) and J_aux of the multiple-shooting system.
type MsEval = (DVector<f64>, Option<DMatrix<f64>>, f64);

fn ms_residual(
    p: &Problem,
    nodes: &[State],
    steps_per_seg: usize,
    jac: bool,
) -> Result<MsEval, PmpError> {
    let m = nodes.len();
    let n = 2 + 4 * (m - 1);
    let mut r = DVector::zeros(n);
    let mut jm = if jac {
        Some(DMatrix::zeros(n, n))
    } else {
        None
    };
    let mut j_aux = 0.0;
    for k in 0..m {
        let s0 = k as f64 / m as f64;
        let seg = integrate(
            p.field,
            p.vbar,
            nodes[k],
            (s0, s0 + 1.0 / m as f64),
            steps_per_seg,
            jac,
            None,
        )?;
        j_aux += seg.j;
        // Column offset of node k's unknowns; node 0 only has ψ (columns 0..2 ↔ state rows 2..4).
        let (col, first) = if k == 0 { (0, 2) } else { (2 + 4 * (k - 1), 0) };
        if k + 1 < m {
            let row = 4 * k;
            for i in 0..4 {
                r[row + i] = seg.end[i] - nodes[k + 1][i];
            }
            if let Some(j) = jm.as_mut() {
                j.view_mut((row, col), (4, 4 - first))
                    .copy_from(&seg.phi.columns(first, 4 - first));
                j.view_mut((row, 2 + 4 * k), (4, 4)).fill_diagonal(-1.0);
            }
        } else {
            let row = 4 * (m - 1);
            let t = terminal_residual(p, &seg.end);
            r[row] = t[0];
            r[row + 1] = t[1];
            if let Some(j) = jm.as_mut() {
                let rows = terminal_rows(p, &seg.phi);
                j.view_mut((row, col), (2, 4 - first))
                    .copy_from(&rows.columns(first, 4 - first));
            }
        }
    }
    Ok((r, jm, j_aux))
}

fn apply(nodes: &[State], delta: &DVector<f64>, alpha: f64) -> Vec<State> {
    let mut out = nodes.to_vec();
    out[0][2] -= alpha * delta[0];
    out[0][3] -= alpha * delta[1];
    for k in 1..nodes.len() {
        for i in 0..4 {
            out[k][i] -= alpha * delta[2 + 4 * (k - 1) + i];
        }
    }
    out
}

/// Iterations over which a multiple-shooting solve must cut its residual tenfold (5 gave up on a
/// nearly straight V̄ that converges slowly at first).
const STALL_WINDOW: usize = 6;
/// Damping increases tried per Levenberg–Marquardt step (μ grows 4× each: 4⁸ ≈ 6.6e4).
const LM_TRIALS: usize = 8;

/// When a Newton trial is integrated with the variational equations. They double the cost of
/// an integration and serve only the next step, so a trial that Newton's quadratic rate says
/// will land on the solution is integrated without them: the next residual is predicted as
/// the current one times the last step's ratio (conservative in the quadratic regime, where the
/// ratios shrink). A trial predicted so but accepted short of the tolerance has its Jacobian
/// integrated afterwards. `last_ratio` starts at 1 (nothing known), or at 0 when the start is a
/// converged solution at another step (the polish).
#[derive(Debug, Clone, Copy)]
struct JacobianReuse {
    last_ratio: f64,
}

impl JacobianReuse {
    /// Whether a trial from residual `norm` is integrated with the variational equations.
    fn trial_needs_jacobian(self, norm: f64, tol: f64) -> bool {
        norm * self.last_ratio >= tol
    }

    /// Records an accepted step from residual `before` to `after`.
    fn accepted(&mut self, before: f64, after: f64) {
        self.last_ratio = after / before;
    }
}

/// Newton on the multiple-shooting system, damped by a line search, with Levenberg–Marquardt
/// steps where the Newton direction leads nowhere (a seed far from the extremal, a costate
/// about to flip), the variational equations integrated as [`JacobianReuse`] asks; returns
/// the converged nodes, the iterations spent and J_aux along them.
pub fn multiple_shooting(
    p: &Problem,
    guess: &Guess,
    steps_per_seg: usize,
    tol: f64,
    max_iter: usize,
) -> Result<(Vec<State>, usize, f64), PmpError> {
    let mut nodes = guess.nodes.clone();
    nodes[0][0] = p.start[0];
    nodes[0][1] = p.start[1];
    let (mut r, jm, mut j_aux) = ms_residual(p, &nodes, steps_per_seg, true)?;
    let mut jm = jm.expect("asked for the Jacobian");
    let mut norm = r.norm();
    let mut mu = 1e-3;
    let mut reuse = JacobianReuse { last_ratio: 1.0 };
    // Trials carry their Jacobian when integrated with it, so an accepted trial is not
    // integrated twice.
    let trial_eval = |trial: &[State], jac: bool| match ms_residual(p, trial, steps_per_seg, jac) {
        Ok((tr, tj, ta)) if tr.norm().is_finite() => Some((tr, tj, ta)),
        _ => None,
    };
    // A solve whose residual stays flat (under 1 % progress in three iterations) or has not
    // fallen tenfold in STALL_WINDOW has found a valley of the residual, not a root: give up
    // rather than pay for the remaining iterations (a stalled solve cost ~50 good ones).
    let mut history = vec![norm];
    for it in 0..max_iter {
        if norm < tol {
            return Ok((nodes, it, j_aux));
        }
        let flat = it >= 3 && norm > 0.99 * history[it - 3];
        if flat || (it >= STALL_WINDOW && norm > 0.1 * history[it - STALL_WINDOW]) {
            return Err(PmpError::Stalled(norm));
        }
        let jac = reuse.trial_needs_jacobian(norm, tol);
        let mut accepted = None;
        if let Some(delta) = jm.clone().lu().solve(&r) {
            let mut alpha = 1.0;
            while alpha >= 0.25 {
                let trial = apply(&nodes, &delta, alpha);
                if let Some((tr, tj, ta)) = trial_eval(&trial, jac) {
                    if tr.norm() < (1.0 - 0.25 * alpha) * norm {
                        accepted = Some((trial, tr, tj, ta));
                        break;
                    }
                }
                alpha *= 0.5;
            }
        }
        if accepted.is_none() {
            // Levenberg–Marquardt: (JᵀJ + μ diag JᵀJ) δ = Jᵀ r, μ raised until the step helps.
            let jtj = jm.transpose() * &jm;
            let jtr = jm.transpose() * &r;
            for _ in 0..LM_TRIALS {
                let mut a = jtj.clone();
                for i in 0..a.nrows() {
                    a[(i, i)] += mu * jtj[(i, i)].max(1e-12);
                }
                if let Some(delta) = a.lu().solve(&jtr) {
                    let trial = apply(&nodes, &delta, 1.0);
                    if let Some((tr, tj, ta)) = trial_eval(&trial, true) {
                        if tr.norm() < norm {
                            mu = (mu / 3.0).max(1e-9);
                            accepted = Some((trial, tr, tj, ta));
                            break;
                        }
                    }
                }
                mu *= 4.0;
            }
        }
        let Some((next, nr, nj, na)) = accepted else {
            return Err(PmpError::Stalled(norm));
        };
        let next_norm = nr.norm();
        reuse.accepted(norm, next_norm);
        match nj {
            Some(nj) => jm = nj,
            None if next_norm >= tol => {
                let (_, fresh, _) = ms_residual(p, &next, steps_per_seg, true)?;
                jm = fresh.expect("asked for the Jacobian");
            }
            None => {}
        }
        nodes = next;
        r = nr;
        j_aux = na;
        norm = next_norm;
        history.push(norm);
    }
    if norm < tol {
        Ok((nodes, max_iter, j_aux))
    } else {
        Err(PmpError::Stalled(norm))
    }
}

/// Single shooting on ψ(0): Newton on x(1) = B (or the penalty condition) with the 2 × 2
/// Jacobian from the variational equations; `steps` RK4 steps over [0, 1]. Returns ψ(0), the
/// iterations and the states of the final integration. `converged_elsewhere` says that ψ(0)
/// solves the problem at another step (the polish), so that Newton's first step is expected to
/// be its last ([`JacobianReuse`]).
pub fn single_shooting(
    p: &Problem,
    psi0: [f64; 2],
    steps: usize,
    tol: f64,
    max_iter: usize,
    converged_elsewhere: bool,
) -> Result<([f64; 2], usize, Vec<State>), PmpError> {
    let eval = |psi: [f64; 2], jac: bool| -> Result<([f64; 2], Mat4, Vec<State>), PmpError> {
        let mut states = Vec::with_capacity(steps + 1);
        let seg = integrate(
            p.field,
            p.vbar,
            [p.start[0], p.start[1], psi[0], psi[1]],
            (0.0, 1.0),
            steps,
            jac,
            Some(&mut states),
        )?;
        Ok((terminal_residual(p, &seg.end), seg.phi, states))
    };
    // The 2 × 2 Jacobian of the residual with respect to ψ(0).
    let jacobian = |phi: &Mat4| terminal_rows(p, phi).fixed_columns::<2>(2).into_owned();
    let norm = |r: &[f64; 2]| r[0].hypot(r[1]);
    let mut reuse = JacobianReuse {
        last_ratio: if converged_elsewhere { 0.0 } else { 1.0 },
    };
    let mut psi = psi0;
    let (mut r, phi, mut states) = eval(psi, true)?;
    let mut jac = jacobian(&phi);
    for it in 0..=max_iter {
        if norm(&r) < tol {
            return Ok((psi, it, states));
        }
        if it == max_iter {
            break;
        }
        let det = jac.determinant();
        let inverse = jac.try_inverse().filter(|_| det.is_finite());
        let Some(inverse) = inverse else {
            return Err(PmpError::Stalled(norm(&r)));
        };
        let step = inverse * Vector2::from(r);
        let with_jacobian = reuse.trial_needs_jacobian(norm(&r), tol);
        let mut alpha = 1.0;
        let accepted = loop {
            let trial = [psi[0] - alpha * step[0], psi[1] - alpha * step[1]];
            if let Ok((tr, tphi, tstates)) = eval(trial, with_jacobian) {
                if norm(&tr) < (1.0 - 0.25 * alpha) * norm(&r) {
                    break Some((trial, tr, tphi, tstates));
                }
            }
            alpha *= 0.5;
            if alpha < 1.0 / 64.0 {
                break None;
            }
        };
        let Some((trial, tr, tphi, tstates)) = accepted else {
            // Rounding sets a floor under the residual; a floor this low is convergence.
            return if norm(&r) < 1e3 * tol {
                Ok((psi, it, states))
            } else {
                Err(PmpError::Stalled(norm(&r)))
            };
        };
        reuse.accepted(norm(&r), norm(&tr));
        if with_jacobian {
            jac = jacobian(&tphi);
        } else if norm(&tr) >= tol {
            jac = jacobian(&eval(trial, true)?.1);
        }
        (psi, r, states) = (trial, tr, tstates);
    }
    Err(PmpError::Stalled(norm(&r)))
}

/// A converged multiple-shooting solution at a coarse step: cheap enough to compare corridors
/// and to continue from, before the fine polish.
#[derive(Debug, Clone)]
pub struct Coarse {
    /// Node states at s = k/M.
    pub nodes: Vec<State>,
    /// J_aux at the coarse step.
    pub j_aux: f64,
    /// Newton iterations spent.
    pub iterations: usize,
}

/// RK4 steps per segment for the coarse stage, for `steps` fine steps over M segments.
pub fn coarse_steps(steps: usize, segments: usize) -> usize {
    (steps / 4).max(16 * segments) / segments
}

/// Multiple shooting at the coarse step from a guess.
pub fn solve_coarse(p: &Problem, guess: &Guess, steps: usize) -> Result<Coarse, PmpError> {
    let per = coarse_steps(steps, guess.nodes.len());
    let (nodes, iterations, j_aux) = multiple_shooting(p, guess, per, 1e-9, 40)?;
    Ok(Coarse {
        nodes,
        j_aux,
        iterations,
    })
}

/// Polishes a coarse solution at `steps` RK4 steps: single shooting on ψ(0) (one integration
/// from A must land on B), falling back to multiple shooting at the fine step when a single
/// integration is too sensitive; then records the extremal.
pub fn polish(p: &Problem, coarse: &Coarse, steps: usize) -> Result<Extremal, PmpError> {
    let nodes = &coarse.nodes;
    let m = nodes.len();
    let fine_tol = 1e-11;
    let psi0 = [nodes[0][2], nodes[0][3]];
    let (states, it) = match single_shooting(p, psi0, steps, fine_tol, 12, true) {
        Ok((_, it, states)) => (states, it),
        Err(_) => {
            let per = steps.div_ceil(m);
            let (nodes, it, _) = multiple_shooting(
                p,
                &Guess {
                    nodes: nodes.clone(),
                },
                per,
                fine_tol,
                12,
            )?;
            let mut states = Vec::with_capacity(per * m + 1);
            for (k, z) in nodes.iter().enumerate() {
                let s0 = k as f64 / m as f64;
                let mut seg = Vec::with_capacity(per + 1);
                integrate(
                    p.field,
                    p.vbar,
                    *z,
                    (s0, s0 + 1.0 / m as f64),
                    per,
                    false,
                    Some(&mut seg),
                )?;
                if k > 0 {
                    seg.remove(0);
                }
                states.extend(seg);
            }
            (states, it)
        }
    };
    finish(p, states, coarse.iterations + it)
}

/// Re-solves an extremal at another step count, starting from its own states.
pub fn refine(
    p: &Problem,
    e: &Extremal,
    segments: usize,
    steps: usize,
) -> Result<Extremal, PmpError> {
    let n = e.states.len() - 1;
    let nodes = (0..segments).map(|k| e.states[k * n / segments]).collect();
    polish(
        p,
        &Coarse {
            nodes,
            j_aux: e.j_aux,
            iterations: e.iterations,
        },
        steps,
    )
}

/// Solves the boundary problem from a multiple-shooting guess: coarse, then polished.
pub fn solve(p: &Problem, guess: &Guess, steps: usize) -> Result<Extremal, PmpError> {
    polish(p, &solve_coarse(p, guess, steps)?, steps)
}

#[cfg(test)]
mod tests {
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
}
