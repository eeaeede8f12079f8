//! The 2D planner: the path of least integral risk ∫ f dℓ between A and B among the admissible
//! lengths, by the maximum principle (paper §3), and the flight's speed and time (§3.6).
//!
//! [`pmp`] is the boundary problem for one V̄, [`shooting`] solves it, [`seed`] gives it a
//! global initial guess,
//! [`sweep`] enumerates V̄ in parallel; [`plan`] puts them together and picks V̄*.

pub mod pmp;
pub mod seed;
pub mod shooting;
pub mod sweep;

use crate::progress::Progress;
use crate::spec::{Method, MissionSpec};
use pmp::{Extremal, Terminal};

/// The unit tests' field: the paper's rational source and a rotated Gaussian beside it, so that
/// the gradients and curvatures have every term.
#[cfg(test)]
pub(crate) fn test_field() -> crate::risk::Field {
    use crate::risk::{Field, Shape, Source};
    Field::new(vec![
        Source::new([-1.3, -1.3], 4.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
        Source::new([1.0, 0.5], 1.5, 0.5, 2.0, 0.5, 40.0, Shape::Gaussian),
    ])
}

/// The cruise speed assumed when the mission gives only `limits.path_length`.
pub const DEFAULT_SPEED_MPS: f64 = 10.0;

/// One row of the V̄ sweep (the paper's Fig. 3).
#[derive(Debug, Clone, serde::Serialize)]
pub struct SweepRow {
    /// V̄, map units.
    pub vbar: f64,
    /// J_aux = ∫₀¹ f ds (NaN when not converged).
    pub j_aux: f64,
    /// V̄ · J_aux = ∫ f dℓ.
    pub vbar_j_aux: f64,
    /// Whether the boundary problem was solved.
    pub converged: bool,
    /// |x(1) − B|, map units.
    pub terminal_miss: f64,
    /// Drift of the Hamiltonian along the extremal.
    pub hamiltonian_drift: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Why not, when not converged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The flight that follows from V̄* (paper §3.6).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Timing {
    /// V = V̄* / T*, m/s.
    pub speed_mps: f64,
    /// T*, seconds.
    pub flight_time_s: f64,
    /// J = T* · J_aux = ∫ f dt, seconds × risk rate.
    pub risk: f64,
}

/// The planner's answer.
#[derive(Debug, Clone)]
pub struct Plan2d {
    /// The extremal of least risk.
    pub best: Extremal,
    /// Every V̄ tried, in increasing order.
    pub sweep: Vec<SweepRow>,
    /// All converged extremals (for the map's faint family of paths, paper Fig. 2).
    pub extremals: Vec<Extremal>,
    /// Speed, time and risk of the flight.
    pub timing: Timing,
}

/// Why planning failed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum PlanError {
    /// No V̄ of the sweep gave an extremal.
    #[error("no admissible path length gave a solution of the boundary problem ({tried} V̄ values tried, first failure: {first}); widen limits.path_length or raise solver.sweep")]
    NoExtremal {
        /// How many V̄ were tried.
        tried: usize,
        /// The first failure's reason.
        first: String,
    },
}

/// The V̄ values of the sweep: `n` evenly over the admissible range.
pub fn vbar_grid(range: [f64; 2], n: usize) -> Vec<f64> {
    if n == 1 || range[1] <= range[0] {
        return vec![range[1]];
    }
    (0..n)
        .map(|i| range[0] + (range[1] - range[0]) * i as f64 / (n - 1) as f64)
        .collect()
}

/// T* and V for a path of `length_m` metres (paper §3.6): the least admissible time, i.e. the
/// greatest admissible speed.
pub fn timing(spec: &MissionSpec, length_m: f64, j_aux: f64) -> Timing {
    let l = &spec.limits;
    let (speed, time) = match (l.speed_mps, l.time_s) {
        (Some(v), Some(t)) => {
            let time = t[0].max(length_m / v[1]).min(t[1]);
            (length_m / time, time)
        }
        (Some(v), None) => (v[1], length_m / v[1]),
        _ => (DEFAULT_SPEED_MPS, length_m / DEFAULT_SPEED_MPS),
    };
    Timing {
        speed_mps: speed,
        flight_time_s: time,
        risk: time * j_aux,
    }
}

/// The largest miss |x(1) − B| (map units) of a solution of the exact boundary problem.
pub const MAX_MISS: f64 = 1e-6;

/// Whether an extremal is a solution: a finite risk integral and miss, and for the exact
/// problem a miss of at most [`MAX_MISS`]; else why not.
fn usable(e: &Extremal, exact: bool) -> Result<(), String> {
    if !(e.risk_integral().is_finite() && e.terminal_miss.is_finite()) {
        return Err(format!(
            "the risk integral ({}) or the miss ({}) is not a finite number: the hazard field is \
             too large for 64-bit arithmetic (use a smaller hazard a)",
            e.risk_integral(),
            e.terminal_miss
        ));
    }
    if exact && e.terminal_miss > MAX_MISS {
        return Err(format!(
            "the path misses the goal by {:e} map units: the coordinates are too large for the \
             solver's precision (move frame.origin near the route or use a larger frame.unit_m)",
            e.terminal_miss
        ));
    }
    Ok(())
}

/// Plans the mission's 2D path: sweeps V̄ over the admissible range and keeps the least
/// V̄ · J_aux (the shortest V̄ among ties). `progress` follows the sweep ([`sweep::SWEEP_TASK`]).
pub fn plan(spec: &MissionSpec, progress: &dyn Progress) -> Result<Plan2d, PlanError> {
    let field = spec.field();
    let vbars = vbar_grid(spec.limits.path_length, spec.solver.sweep);
    let terminal = match spec.solver.method {
        Method::Exact => Terminal::Exact,
        Method::Penalty => Terminal::Penalty(spec.solver.k),
    };
    // The sweep compares V̄ at a quarter of the steps (J_aux is good to ~1e-9 there: RK4 with
    // smooth fields); the chosen V̄ is solved again at the full step count.
    let sweep_steps = (spec.solver.steps / 4).max(128);
    let input = sweep::SweepInput {
        field: &field,
        start: spec.start,
        goal: spec.goal,
        terminal,
        steps: sweep_steps,
        lattice: spec.solver.lattice,
    };
    let results = if field.is_empty() {
        // f ≡ 0: every path is optimal and none is a normal extremal; fly the straight line.
        let p = pmp::Problem {
            field: &field,
            start: spec.start,
            goal: spec.goal,
            vbar: spec.chord(),
            terminal,
        };
        vec![Ok(pmp::straight(&p, spec.solver.steps))]
    } else {
        let rows = sweep::run(&input, &vbars, progress);
        progress.finish(sweep::SWEEP_TASK);
        rows
    };
    // An extremal whose risk or miss is not a number (a field near overflow), or that misses
    // the goal of the exact problem (coordinates beyond the solver's precision), solved nothing.
    let exact = terminal == Terminal::Exact;
    let results: Vec<Result<Extremal, String>> = results
        .into_iter()
        .map(|r| match r {
            Ok(e) => usable(&e, exact).map(|()| e),
            Err(e) => Err(e.to_string()),
        })
        .collect();
    let sweep: Vec<SweepRow> = results
        .iter()
        .zip(if field.is_empty() {
            vec![spec.chord()]
        } else {
            vbars.clone()
        })
        .map(|(r, v)| match r {
            Ok(e) => SweepRow {
                vbar: v,
                j_aux: e.j_aux,
                vbar_j_aux: e.risk_integral(),
                converged: true,
                terminal_miss: e.terminal_miss,
                hamiltonian_drift: e.h_drift,
                iterations: e.iterations,
                error: None,
            },
            Err(err) => SweepRow {
                vbar: v,
                j_aux: f64::NAN,
                vbar_j_aux: f64::NAN,
                converged: false,
                terminal_miss: f64::NAN,
                hamiltonian_drift: f64::NAN,
                iterations: 0,
                error: Some(err.clone()),
            },
        })
        .collect();
    let extremals: Vec<Extremal> = results
        .iter()
        .filter_map(|r| r.as_ref().ok().cloned())
        .collect();
    let best = extremals
        .iter()
        .min_by(|a, b| {
            let (ra, rb) = (a.risk_integral(), b.risk_integral());
            if (ra - rb).abs() <= 1e-12 * ra.abs().max(rb.abs()) {
                a.vbar.total_cmp(&b.vbar)
            } else {
                ra.total_cmp(&rb)
            }
        })
        .cloned()
        .ok_or_else(|| PlanError::NoExtremal {
            tried: sweep.len(),
            first: sweep
                .iter()
                .find_map(|r| r.error.clone())
                .unwrap_or_default(),
        })?;
    let best = if field.is_empty() || best.states.len() == spec.solver.steps + 1 {
        best
    } else {
        let p = pmp::Problem {
            field: &field,
            start: spec.start,
            goal: spec.goal,
            vbar: best.vbar,
            terminal,
        };
        if best.h_drift == 0.0 && best.vbar <= spec.chord() * (1.0 + 1e-9) {
            pmp::straight(&p, spec.solver.steps)
        } else {
            shooting::refine(&p, &best, sweep::SEGMENTS, spec.solver.steps).map_err(|e| {
                PlanError::NoExtremal {
                    tried: 1,
                    first: format!("the chosen V̄ = {} did not refine: {e}", best.vbar),
                }
            })?
        }
    };
    if let Err(why) = usable(&best, exact) {
        return Err(PlanError::NoExtremal {
            tried: 1,
            first: format!("the chosen V̄ = {} after refining: {why}", best.vbar),
        });
    }
    let timing = timing(spec, best.vbar * spec.frame.unit_m, best.j_aux);
    if ![timing.speed_mps, timing.flight_time_s, timing.risk]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(PlanError::NoExtremal {
            tried: 1,
            first: format!(
                "the flight's speed ({} m/s), time ({} s) or risk T·J_aux ({}) is not a finite \
                 number: the limits or the hazard field are too large for 64-bit arithmetic",
                timing.speed_mps, timing.flight_time_s, timing.risk
            ),
        });
    }
    Ok(Plan2d {
        best,
        sweep,
        extremals,
        timing,
    })
}
