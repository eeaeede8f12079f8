//! The boundary problem of the maximum principle for one V̄ (paper §3.4): the canonical system,
//! its variational equations, and the extremal they trace.
//!
//! State z = (x, y, ψx, ψy) on s ∈ [0, 1]:
//!   x' = V̄ ψ/|ψ|        (3.3 closed by the optimal control 3.6: the heading points along ψ)
//!   ψ' = ∇f(x)          (3.5)
//! with x(0) = A and either x(1) = B (exact) or ψ(1) = −k (x(1) − B) (the paper's penalty).
//! H = V̄|ψ| − f is constant along an extremal; its drift measures the integration error.
//!
//! The variational equations Φ' = (∂F/∂z) Φ give Newton its Jacobian in [`super::shooting`].

use nalgebra::{Matrix2, Matrix4, Vector4};

use crate::risk::Field;

/// How the terminal condition is imposed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Terminal {
    /// x(1) = B.
    Exact,
    /// ψ(1) = −k (x(1) − B), the paper's penalised criterion.
    Penalty(f64),
}

/// The fixed data of one boundary problem.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    /// The hazard field.
    pub field: &'a Field,
    /// Start A.
    pub start: [f64; 2],
    /// Goal B.
    pub goal: [f64; 2],
    /// The modified speed V̄, i.e. the path length (map units).
    pub vbar: f64,
    /// How x(1) is tied to B.
    pub terminal: Terminal,
}

/// One state z = (x, y, ψx, ψy).
pub type State = [f64; 4];
/// A 4 × 4 matrix: the sensitivity Φ.
pub type Mat4 = Matrix4<f64>;

/// Why an integration or a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PmpError {
    /// |ψ| reached zero: the heading is undefined (the extremal is singular there).
    #[error("the costate vanished at s = {0:.4}; the heading is undefined")]
    CostateVanished(f64),
    /// Newton did not bring the residual down.
    #[error("Newton stalled with residual {0:.3e}")]
    Stalled(f64),
    /// A state became NaN or infinite.
    #[error("the integration blew up")]
    BlewUp,
    /// Neither a lattice corridor nor a neighbouring V̄ gave a coarse extremal to polish.
    #[error("no lattice corridor or neighbouring V̄ gave a coarse solution to start from")]
    NoCoarseSolution,
}

/// An integrated segment: end state, sensitivity Φ = ∂z(s1)/∂z(s0), ∫ f ds, H range.
#[derive(Debug, Clone)]
pub struct Segment {
    /// z at the end.
    pub end: State,
    /// Φ (only when asked for; the identity otherwise).
    pub phi: Mat4,
    /// ∫ f ds over the segment (J_aux's share).
    pub j: f64,
    /// Least and greatest H seen.
    pub h_range: [f64; 2],
}

/// F(z) and, with `VAR`, (∂F/∂z) Φ; f and H = V̄|ψ| − f at z. Generic over `VAR` so that a
/// plain integration carries no matrix work at all.
#[inline(always)]
fn rhs<const VAR: bool>(
    field: &Field,
    vbar: f64,
    z: &Vector4<f64>,
    phi: &Mat4,
) -> Result<(Vector4<f64>, Mat4, f64, f64), ()> {
    // The Hessian only for the variational equations.
    let (f, grad, hess) = if VAR {
        let jet = field.jet([z[0], z[1]]);
        (jet.f, jet.grad, jet.hess)
    } else {
        let (f, grad) = field.gradient([z[0], z[1]]);
        (f, grad, [0.0; 3])
    };
    let n = (z[2] * z[2] + z[3] * z[3]).sqrt();
    if n < 1e-300 || !n.is_finite() {
        return Err(());
    }
    let (ux, uy) = (z[2] / n, z[3] / n);
    let dz = Vector4::new(vbar * ux, vbar * uy, grad[0], grad[1]);
    let mut dphi = Mat4::zeros();
    if VAR {
        // ∂F/∂z = [[0, P], [Hess f, 0]] with P = ∂x'/∂ψ = V̄ (I − u uᵀ) / |ψ|, so Φ's top rows
        // change with its bottom rows and vice versa (the zero blocks are not multiplied).
        let s = vbar / n;
        let p = Matrix2::new(
            s * (1.0 - ux * ux),
            -s * ux * uy,
            -s * ux * uy,
            s * (1.0 - uy * uy),
        );
        let hess = Matrix2::new(hess[0], hess[1], hess[1], hess[2]);
        dphi.fixed_rows_mut::<2>(0)
            .copy_from(&(p * phi.fixed_rows::<2>(2)));
        dphi.fixed_rows_mut::<2>(2)
            .copy_from(&(hess * phi.fixed_rows::<2>(0)));
    }
    Ok((dz, dphi, f, vbar * n - f))
}

/// Integrates the canonical system from `z0` over `[s0, s1]` with `n` RK4 steps, optionally with
/// the variational equations, pushing every state into `record` when given.
pub fn integrate(
    field: &Field,
    vbar: f64,
    z0: State,
    span: (f64, f64),
    n: usize,
    variational: bool,
    record: Option<&mut Vec<State>>,
) -> Result<Segment, PmpError> {
    if variational {
        integrate_with::<true>(field, vbar, z0, span, n, record)
    } else {
        integrate_with::<false>(field, vbar, z0, span, n, record)
    }
}

fn integrate_with<const VAR: bool>(
    field: &Field,
    vbar: f64,
    z0: State,
    (s0, s1): (f64, f64),
    n: usize,
    mut record: Option<&mut Vec<State>>,
) -> Result<Segment, PmpError> {
    let h = (s1 - s0) / n as f64;
    let mut z = Vector4::from(z0);
    let mut phi = Mat4::identity();
    let mut j = 0.0;
    let mut h_range = [f64::INFINITY, f64::NEG_INFINITY];
    if let Some(r) = record.as_deref_mut() {
        r.push(z0);
    }
    // Φ's stages, formed only with the variational equations.
    let stage = |phi: &Mat4, p: &Mat4, t: f64| if VAR { phi + p * t } else { *phi };
    for i in 0..n {
        let s = s0 + i as f64 * h;
        let fail = |_| PmpError::CostateVanished(s);
        let (k1, p1, f1, h1) = rhs::<VAR>(field, vbar, &z, &phi).map_err(fail)?;
        let (k2, p2, f2, _) = rhs::<VAR>(
            field,
            vbar,
            &(z + k1 * (h / 2.0)),
            &stage(&phi, &p1, h / 2.0),
        )
        .map_err(fail)?;
        let (k3, p3, f3, _) = rhs::<VAR>(
            field,
            vbar,
            &(z + k2 * (h / 2.0)),
            &stage(&phi, &p2, h / 2.0),
        )
        .map_err(fail)?;
        let (k4, p4, f4, _) =
            rhs::<VAR>(field, vbar, &(z + k3 * h), &stage(&phi, &p3, h)).map_err(fail)?;
        h_range = [h_range[0].min(h1), h_range[1].max(h1)];
        z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        if VAR {
            phi += (p1 + p2 * 2.0 + p3 * 2.0 + p4) * (h / 6.0);
        }
        j += h / 6.0 * (f1 + 2.0 * f2 + 2.0 * f3 + f4);
        if !z.iter().all(|v| v.is_finite()) {
            return Err(PmpError::BlewUp);
        }
        if let Some(r) = record.as_deref_mut() {
            r.push(z.into());
        }
    }
    let (_, _, _, h_end) =
        rhs::<false>(field, vbar, &z, &phi).map_err(|_| PmpError::CostateVanished(s1))?;
    h_range = [h_range[0].min(h_end), h_range[1].max(h_end)];
    Ok(Segment {
        end: z.into(),
        phi,
        j,
        h_range,
    })
}

/// A converged extremal of the boundary problem for one V̄.
#[derive(Debug, Clone)]
pub struct Extremal {
    /// V̄ (the path length).
    pub vbar: f64,
    /// The costate at the start, ψ(0).
    pub psi0: [f64; 2],
    /// States at s = i / steps, i = 0..=steps.
    pub states: Vec<State>,
    /// J_aux = ∫₀¹ f ds.
    pub j_aux: f64,
    /// |x(1) − B|.
    pub terminal_miss: f64,
    /// max H − min H along the extremal.
    pub h_drift: f64,
    /// The (constant) Hamiltonian, the multiplier of the length constraint.
    pub hamiltonian: f64,
    /// Newton iterations spent (multiple and single shooting together).
    pub iterations: usize,
    /// The single-shooting Jacobian ∂(terminal residual)/∂ψ(0) last used to reach it, when
    /// shooting found it: the first Newton step of a solve at another step count.
    pub jacobian: Option<nalgebra::Matrix2<f64>>,
}

impl Extremal {
    /// V̄ · J_aux = ∫ f dℓ, the paper's criterion.
    pub fn risk_integral(&self) -> f64 {
        self.vbar * self.j_aux
    }

    /// The path as points (x, y).
    pub fn points(&self) -> Vec<[f64; 2]> {
        self.states.iter().map(|z| [z[0], z[1]]).collect()
    }
}

/// The extremal through recorded states: J_aux by Simpson on the uniform s grid (the RK4
/// states are O(h⁴) accurate, so is Simpson), miss and Hamiltonian drift.
pub(crate) fn finish(
    p: &Problem,
    states: Vec<State>,
    iterations: usize,
) -> Result<Extremal, PmpError> {
    let n = states.len() - 1;
    let fs: Vec<f64> = states.iter().map(|z| p.field.value([z[0], z[1]])).collect();
    let hs: Vec<f64> = states
        .iter()
        .zip(&fs)
        .map(|(z, f)| p.vbar * z[2].hypot(z[3]) - f)
        .collect();
    let j_aux = simpson_j_aux(&fs);
    let end = states[n];
    let hmin = hs.iter().cloned().fold(f64::INFINITY, f64::min);
    let hmax = hs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Ok(Extremal {
        vbar: p.vbar,
        psi0: [states[0][2], states[0][3]],
        j_aux,
        terminal_miss: (end[0] - p.goal[0]).hypot(end[1] - p.goal[1]),
        h_drift: hmax - hmin,
        hamiltonian: hs[0],
        iterations,
        states,
        jacobian: None,
    })
}

/// J_aux = ∫₀¹ f ds from f at the n + 1 states of a uniform s grid: Simpson for even n, the
/// trapezoid rule otherwise.
pub(crate) fn simpson_j_aux(fs: &[f64]) -> f64 {
    let n = fs.len() - 1;
    let h = 1.0 / n as f64;
    if n.is_multiple_of(2) {
        let mut s = fs[0] + fs[n];
        for (i, f) in fs.iter().enumerate().take(n).skip(1) {
            s += if i % 2 == 1 { 4.0 * f } else { 2.0 * f };
        }
        s * h / 3.0
    } else {
        fs.windows(2).map(|w| 0.5 * h * (w[0] + w[1])).sum()
    }
}

/// The straight segment A → B: the only admissible path when V̄ equals |B − A|.
pub fn straight(p: &Problem, steps: usize) -> Extremal {
    let (dx, dy) = (p.goal[0] - p.start[0], p.goal[1] - p.start[1]);
    let len = dx.hypot(dy);
    let states: Vec<State> = (0..=steps)
        .map(|i| {
            let t = i as f64 / steps as f64;
            [p.start[0] + t * dx, p.start[1] + t * dy, dx / len, dy / len]
        })
        .collect();
    let j_aux = p.field.path_integral(&[p.start, p.goal]) / len;
    let mut e = finish(p, states, 0).expect("a straight line has states");
    e.j_aux = j_aux;
    e.vbar = len;
    e.h_drift = 0.0;
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::test_field as field;

    #[test]
    fn variational_equations_match_finite_differences_of_the_flow() {
        for f in [field(), crate::plan::test_raster_field()] {
            let z0 = [-3.0, -4.0, 0.05, 0.03];
            let seg = integrate(&f, 12.0, z0, (0.0, 1.0), 4000, true, None).unwrap();
            let h = 1e-7;
            for c in 0..4 {
                let (mut zp, mut zm) = (z0, z0);
                zp[c] += h;
                zm[c] -= h;
                let ep = integrate(&f, 12.0, zp, (0.0, 1.0), 4000, false, None)
                    .unwrap()
                    .end;
                let em = integrate(&f, 12.0, zm, (0.0, 1.0), 4000, false, None)
                    .unwrap()
                    .end;
                for r in 0..4 {
                    let fd = (ep[r] - em[r]) / (2.0 * h);
                    let scale = seg.phi[(r, c)].abs().max(fd.abs()).max(1.0);
                    assert!(
                        (seg.phi[(r, c)] - fd).abs() < 1e-5 * scale,
                        "Φ[{r}][{c}] = {} vs {fd}",
                        seg.phi[(r, c)]
                    );
                }
            }
        }
    }

    #[test]
    fn hamiltonian_is_conserved_along_the_flow() {
        // RK4 is fourth order on the analytic field; on a raster's spline the third derivative
        // jumps at every cell line (here every 8 steps), which costs it about two digits.
        for (f, tol) in [(field(), 1e-9), (crate::plan::test_raster_field(), 1e-7)] {
            let seg = integrate(
                &f,
                12.0,
                [-3.0, -4.0, 0.05, 0.03],
                (0.0, 1.0),
                2000,
                false,
                None,
            )
            .unwrap();
            assert!(seg.h_range[1] - seg.h_range[0] < tol, "{:?}", seg.h_range);
        }
    }
}
