//! Shooting on the boundary problem of [`super::pmp`]: Newton on the variational equations.
//!
//! The unknown ψ(0) is found by Newton's method with the Jacobian from Φ. For robustness the
//! first solve is a multiple-shooting one (Bock): the path is cut into segments whose starting
//! states are unknowns too, seeded from a lattice path, which widens Newton's basin from a
//! sliver around one ψ(0) to the whole corridor. The answer is then polished by plain single
//! shooting on ψ(0) at the fine step, so that one integration from A reaches B.

use nalgebra::{DMatrix, DVector, Matrix2, Matrix2x4, Matrix4x2, Vector2, Vector4};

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
/// Residual, the segments' sensitivities (when asked for) and J_aux of the multiple-shooting
/// system.
struct MsEval {
    residual: DVector<f64>,
    /// Φ of each segment: the Jacobian's blocks ([`MsEval::newton_step`], [`MsEval::dense`],
    /// [`MsEval::condensed`]).
    phis: Option<Vec<Mat4>>,
    j_aux: f64,
}

fn ms_residual(
    p: &Problem,
    nodes: &[State],
    steps_per_seg: usize,
    jac: bool,
) -> Result<MsEval, PmpError> {
    let m = nodes.len();
    let mut r = DVector::zeros(2 + 4 * (m - 1));
    let mut phis = Vec::with_capacity(if jac { m } else { 0 });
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
        if jac {
            phis.push(seg.phi);
        }
        if k + 1 < m {
            for i in 0..4 {
                r[4 * k + i] = seg.end[i] - nodes[k + 1][i];
            }
        } else {
            let t = terminal_residual(p, &seg.end);
            r[4 * k] = t[0];
            r[4 * k + 1] = t[1];
        }
    }
    Ok(MsEval {
        residual: r,
        phis: jac.then_some(phis),
        j_aux,
    })
}

impl MsEval {
    /// The terminal residual's derivative with respect to ψ(0) through every segment (Φ
    /// chained from A): the single-shooting Jacobian at this step.
    fn condensed(&self, p: &Problem) -> Option<Matrix2<f64>> {
        let chain = self
            .phis
            .as_ref()?
            .iter()
            .fold(Mat4::identity(), |c, phi| phi * c);
        Some(shooting_jacobian(p, &chain))
    }

    /// The Newton step δ of J δ = r by condensing (Bock): row block k says
    /// Φ_k δz_k − δz_{k+1} = r_k, so every node's correction is affine in δψ(0),
    /// δz_k = A_k δψ(0) + b_k, and the terminal rows fix δψ(0) through the 2 × 2 single-shooting
    /// Jacobian. The same solution as a dense LU of the 30 × 30 system, in a tenth of the
    /// work; `None` where that Jacobian is singular (and so is J).
    fn newton_step(&self, p: &Problem) -> Option<DVector<f64>> {
        let (phis, r) = (self.phis.as_ref()?, &self.residual);
        let m = phis.len();
        let block = |k: usize| Vector4::new(r[4 * k], r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]);
        // Node 0 moves only in ψ.
        let mut affine = vec![(
            Matrix4x2::new(0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0),
            Vector4::zeros(),
        )];
        for (k, phi) in phis.iter().enumerate().take(m - 1) {
            let (a, b) = affine[k];
            affine.push((phi * a, phi * b - block(k)));
        }
        let rows = terminal_rows(p, &phis[m - 1]);
        let (a, b) = affine[m - 1];
        let rhs = Vector2::new(r[4 * (m - 1)], r[4 * (m - 1) + 1]) - rows * b;
        let dpsi = (rows * a).lu().solve(&rhs)?;
        let mut delta = DVector::zeros(r.len());
        delta[0] = dpsi[0];
        delta[1] = dpsi[1];
        for (k, (a, b)) in affine.iter().enumerate().skip(1) {
            let dz = a * dpsi + b;
            delta.rows_mut(2 + 4 * (k - 1), 4).copy_from(&dz);
        }
        delta.iter().all(|v| v.is_finite()).then_some(delta)
    }

    /// The whole Jacobian J of the system, for the Levenberg–Marquardt steps.
    fn dense(&self, p: &Problem) -> DMatrix<f64> {
        let phis = self.phis.as_ref().expect("asked for the sensitivities");
        let m = phis.len();
        let n = self.residual.len();
        let mut j = DMatrix::zeros(n, n);
        for (k, phi) in phis.iter().enumerate() {
            // Column offset of node k's unknowns; node 0 only has ψ (columns 0..2 ↔ state rows 2..4).
            let (col, first) = if k == 0 { (0, 2) } else { (2 + 4 * (k - 1), 0) };
            if k + 1 < m {
                j.view_mut((4 * k, col), (4, 4 - first))
                    .copy_from(&phi.columns(first, 4 - first));
                j.view_mut((4 * k, 2 + 4 * k), (4, 4)).fill_diagonal(-1.0);
            } else {
                let rows = terminal_rows(p, phi);
                j.view_mut((4 * k, col), (2, 4 - first))
                    .copy_from(&rows.columns(first, 4 - first));
            }
        }
        j
    }
}

/// The single-shooting Jacobian ∂(terminal residual)/∂ψ(0) from the sensitivity Φ over [0, 1].
fn shooting_jacobian(p: &Problem, phi: &Mat4) -> Matrix2<f64> {
    terminal_rows(p, phi).fixed_columns::<2>(2).into_owned()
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
/// A borrowed single-shooting Jacobian is kept, updated by Broyden, while each step cuts the
/// residual at least this much; a slower step integrates the variational equations instead.
const BROYDEN_RATIO: f64 = 0.1;
/// Damping increases tried per Levenberg–Marquardt step (μ grows 4× each: 4⁸ ≈ 6.6e4).
const LM_TRIALS: usize = 8;

/// When a Newton trial is integrated with the variational equations. They add the Hessian and
/// Φ's products to every step and serve only the next Newton step, so a trial that Newton's
/// quadratic rate says will land on the solution is integrated without them: the next residual
/// is predicted as the current one times the last step's ratio (conservative in the quadratic
/// regime, where the ratios shrink). A trial predicted so but accepted short of the tolerance
/// has its Jacobian integrated afterwards. `last_ratio` starts at 1 (nothing known), or at 0 when the start is a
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
/// the converged nodes with J_aux along them and the iterations spent.
pub fn multiple_shooting(
    p: &Problem,
    guess: &Guess,
    steps_per_seg: usize,
    tol: f64,
    max_iter: usize,
) -> Result<Coarse, PmpError> {
    let mut nodes = guess.nodes.clone();
    nodes[0][0] = p.start[0];
    nodes[0][1] = p.start[1];
    // The system linearised at the current nodes (its residual always the current one).
    let mut lin = ms_residual(p, &nodes, steps_per_seg, true)?;
    let mut j_aux = lin.j_aux;
    let mut norm = lin.residual.norm();
    let mut mu = 1e-3;
    let mut reuse = JacobianReuse { last_ratio: 1.0 };
    // Trials carry their Jacobian when integrated with it, so an accepted trial is not
    // integrated twice.
    let trial_eval = |trial: &[State], jac: bool| match ms_residual(p, trial, steps_per_seg, jac) {
        Ok(e) if e.residual.norm().is_finite() => Some(e),
        _ => None,
    };
    let done = |nodes: Vec<State>, iterations, j_aux, jacobian| Coarse {
        nodes,
        j_aux,
        iterations,
        jacobian,
    };
    // A solve whose residual stays flat (under 1 % progress in three iterations) or has not
    // fallen tenfold in STALL_WINDOW has found a valley of the residual, not a root: give up
    // rather than pay for the remaining iterations (a stalled solve cost ~50 good ones).
    let mut history = vec![norm];
    for it in 0..max_iter {
        if norm < tol {
            return Ok(done(nodes, it, j_aux, lin.condensed(p)));
        }
        let flat = it >= 3 && norm > 0.99 * history[it - 3];
        if flat || (it >= STALL_WINDOW && norm > 0.1 * history[it - STALL_WINDOW]) {
            return Err(PmpError::Stalled(norm));
        }
        let jac = reuse.trial_needs_jacobian(norm, tol);
        let mut accepted = None;
        if let Some(delta) = lin.newton_step(p) {
            let mut alpha = 1.0;
            while alpha >= 0.25 {
                let trial = apply(&nodes, &delta, alpha);
                if let Some(e) = trial_eval(&trial, jac) {
                    if e.residual.norm() < (1.0 - 0.25 * alpha) * norm {
                        accepted = Some((trial, e));
                        break;
                    }
                }
                alpha *= 0.5;
            }
        }
        if accepted.is_none() {
            // Levenberg–Marquardt: (JᵀJ + μ diag JᵀJ) δ = Jᵀ r, μ raised until the step helps.
            let jm = lin.dense(p);
            let jtj = jm.transpose() * &jm;
            let jtr = jm.transpose() * &lin.residual;
            for _ in 0..LM_TRIALS {
                let mut a = jtj.clone();
                for i in 0..a.nrows() {
                    a[(i, i)] += mu * jtj[(i, i)].max(1e-12);
                }
                if let Some(delta) = a.lu().solve(&jtr) {
                    let trial = apply(&nodes, &delta, 1.0);
                    if let Some(e) = trial_eval(&trial, true) {
                        if e.residual.norm() < norm {
                            mu = (mu / 3.0).max(1e-9);
                            accepted = Some((trial, e));
                            break;
                        }
                    }
                }
                mu *= 4.0;
            }
        }
        let Some((next, mut e)) = accepted else {
            return Err(PmpError::Stalled(norm));
        };
        let next_norm = e.residual.norm();
        reuse.accepted(norm, next_norm);
        if e.phis.is_none() && next_norm >= tol {
            e = ms_residual(p, &next, steps_per_seg, true)?;
        }
        j_aux = e.j_aux;
        if e.phis.is_some() {
            lin = e;
        } else {
            // Converged: only the residual is read again.
            lin.residual = e.residual;
        }
        nodes = next;
        norm = next_norm;
        history.push(norm);
    }
    if norm < tol {
        Ok(done(nodes, max_iter, j_aux, lin.condensed(p)))
    } else {
        Err(PmpError::Stalled(norm))
    }
}

/// A single-shooting solution.
#[derive(Debug, Clone)]
pub struct Shot {
    /// The iterations spent.
    pub iterations: usize,
    /// The states of the final integration, ψ(0) the first one's costate.
    pub states: Vec<State>,
    /// The Jacobian ∂(terminal residual)/∂ψ(0) last used.
    pub jacobian: Matrix2<f64>,
}

/// Broyden's rank-one update of a Jacobian `jac` after a step `ds` that changed the residual by
/// `dr`: the least change (in the Frobenius norm) that makes it agree with the secant,
/// J′ ds = dr, leaving it as it was across ds.
fn broyden(jac: &Matrix2<f64>, ds: &Vector2<f64>, dr: &Vector2<f64>) -> Matrix2<f64> {
    jac + (dr - jac * ds) * ds.transpose() / ds.norm_squared()
}

/// Single shooting on ψ(0): Newton on x(1) = B (or the penalty condition) with the 2 × 2
/// Jacobian from the variational equations; `steps` RK4 steps over [0, 1].
///
/// `jacobian`, when given, is that Jacobian from a solution of the same problem at another
/// step (the coarse one, or the sweep's): ψ(0) is then already nearly the root, and the first
/// step is taken with it, every integration plain, as a chord step. While each step cuts the
/// residual at least tenfold the Jacobian is kept, corrected by Broyden's rank-one update to
/// the step just taken; a slower step integrates the variational equations, and a step that
/// leads nowhere integrates them and starts again ([`JacobianReuse`]).
pub fn single_shooting(
    p: &Problem,
    psi0: [f64; 2],
    steps: usize,
    tol: f64,
    max_iter: usize,
    jacobian: Option<Matrix2<f64>>,
) -> Result<Shot, PmpError> {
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
    let norm = |r: &[f64; 2]| r[0].hypot(r[1]);
    let mut psi = psi0;
    let (mut r, phi, mut states) = eval(psi, jacobian.is_none())?;
    let mut jac = jacobian.unwrap_or_else(|| shooting_jacobian(p, &phi));
    // Whether `jac` was integrated at `psi` (not borrowed from another step).
    let mut fresh = jacobian.is_none();
    let mut reuse = JacobianReuse {
        last_ratio: if fresh { 1.0 } else { 0.0 },
    };
    let mut it = 0;
    loop {
        if norm(&r) < tol {
            return Ok(Shot {
                iterations: it,
                states,
                jacobian: jac,
            });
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
            if !fresh {
                // The borrowed Jacobian led nowhere: integrate this step's own and try again.
                jac = shooting_jacobian(p, &eval(psi, true)?.1);
                fresh = true;
                reuse.last_ratio = 1.0;
                continue;
            }
            // Rounding sets a floor under the residual; a floor this low is convergence.
            return if norm(&r) < 1e3 * tol {
                Ok(Shot {
                    iterations: it,
                    states,
                    jacobian: jac,
                })
            } else {
                Err(PmpError::Stalled(norm(&r)))
            };
        };
        let ratio = norm(&tr) / norm(&r);
        reuse.accepted(norm(&r), norm(&tr));
        if with_jacobian {
            jac = shooting_jacobian(p, &tphi);
            fresh = true;
        } else if norm(&tr) >= tol {
            if !fresh && ratio < BROYDEN_RATIO {
                // A borrowed Jacobian that is working: Broyden's rank-one update makes it
                // agree with the step just taken, and the next step stays plain.
                let ds = Vector2::new(trial[0] - psi[0], trial[1] - psi[1]);
                let dr = Vector2::new(tr[0] - r[0], tr[1] - r[1]);
                jac = broyden(&jac, &ds, &dr);
                reuse.last_ratio = 0.0;
            } else {
                jac = shooting_jacobian(p, &eval(trial, true)?.1);
                fresh = true;
            }
        }
        (psi, r, states) = (trial, tr, tstates);
        it += 1;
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
    /// The single-shooting Jacobian ∂(terminal residual)/∂ψ(0) at this step, when known: the
    /// polish's first Newton step ([`single_shooting`]).
    pub jacobian: Option<Matrix2<f64>>,
}

/// RK4 steps per segment for the coarse stage, for `steps` fine steps over M segments: a
/// quarter of them, at least 8 per segment. (16 per segment at least, as before, cost twice
/// the coarse stage's integrations on the paper's case for the same Newton iterations; the
/// polish's first steps then close the larger gap to the fine step, see [`single_shooting`].)
pub fn coarse_steps(steps: usize, segments: usize) -> usize {
    (steps / 4).max(8 * segments) / segments
}

/// Multiple shooting at the coarse step from a guess.
pub fn solve_coarse(p: &Problem, guess: &Guess, steps: usize) -> Result<Coarse, PmpError> {
    let per = coarse_steps(steps, guess.nodes.len());
    multiple_shooting(p, guess, per, 1e-9, 40)
}

/// Polishes a coarse solution at `steps` RK4 steps: single shooting on ψ(0) (one integration
/// from A must land on B), falling back to multiple shooting at the fine step when a single
/// integration is too sensitive; then records the extremal.
pub fn polish(p: &Problem, coarse: &Coarse, steps: usize) -> Result<Extremal, PmpError> {
    let nodes = &coarse.nodes;
    let m = nodes.len();
    let fine_tol = 1e-11;
    let psi0 = [nodes[0][2], nodes[0][3]];
    let (states, it, jacobian) =
        match single_shooting(p, psi0, steps, fine_tol, 12, coarse.jacobian) {
            Ok(shot) => (shot.states, shot.iterations, Some(shot.jacobian)),
            Err(_) => {
                let per = steps.div_ceil(m);
                let fine = multiple_shooting(
                    p,
                    &Guess {
                        nodes: nodes.clone(),
                    },
                    per,
                    fine_tol,
                    12,
                )?;
                let mut states = Vec::with_capacity(per * m + 1);
                for (k, z) in fine.nodes.iter().enumerate() {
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
                (states, fine.iterations, fine.jacobian)
            }
        };
    let mut e = finish(p, states, coarse.iterations + it)?;
    e.jacobian = jacobian;
    Ok(e)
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
            jacobian: e.jacobian,
        },
        steps,
    )
}

/// Solves the boundary problem from a multiple-shooting guess: coarse, then polished.
pub fn solve(p: &Problem, guess: &Guess, steps: usize) -> Result<Extremal, PmpError> {
    polish(p, &solve_coarse(p, guess, steps)?, steps)
}

#[cfg(test)]
mod tests;
