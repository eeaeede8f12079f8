//! The 2D planner: the path of least integral risk ∫ f dℓ between A and B among the admissible
//! lengths, by the maximum principle (paper §3), and the flight's speed and time (§3.6).
//!
//! [`pmp`] is the boundary problem for one V̄, [`shooting`] solves it, [`seed`] gives it a
//! global initial guess,
//! [`sweep`] enumerates V̄ in parallel; [`plan`] puts them together and picks V̄*.

pub mod chord;
pub mod pmp;
pub mod seed;
pub mod shooting;
pub mod sweep;

#[cfg(test)]
mod far_tests;

use crate::progress::Progress;
use crate::risk::{FarFieldMode, Field};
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

/// [`test_field`] sampled every 0.05 map units over −6..6 as a raster risk map: the planner's
/// unit tests run on both.
#[cfg(test)]
pub(crate) fn test_raster_field() -> crate::risk::Field {
    use crate::risk::raster::{Cells, IndexMap};
    use crate::risk::{Field, Outside, RiskMap};
    let (analytic, h, n) = (test_field(), 0.05, 241);
    let values = (0..n * n)
        .map(|k| analytic.value([-6.0 + h * (k % n) as f64, 6.0 - h * (k / n) as f64]))
        .collect();
    let cells = Cells {
        ncols: n,
        nrows: n,
        values,
    };
    let index = IndexMap::aligned([-6.0, 6.0], [h, h]);
    let map = RiskMap::new("test".into(), cells, index, Outside::Edge, 0.0).unwrap();
    Field::with_maps(Vec::new(), vec![map])
}

/// The cruise speed assumed when the mission gives only `limits.path_length`.
pub const DEFAULT_SPEED_MPS: f64 = 10.0;

/// The paper's terminal-penalty weight k when `solver.method = "penalty"` gives none.
pub const DEFAULT_PENALTY_K: f64 = 1000.0;

/// The admissible flight: path lengths V̄ and, when known, the speed and time limits from which
/// they follow (paper §3.6 recovers T* and V from V̄*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Admissible path lengths V̄ (map units), already clipped below by the straight line.
    pub path_length: [f64; 2],
    /// Speed limits [V_min, V_max] in m/s, when given.
    pub speed_mps: Option<[f64; 2]>,
    /// Flight-time limits [T_min, T_max] in seconds, when given.
    pub time_s: Option<[f64; 2]>,
}

/// How the V̄ sweep and each boundary problem are solved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverOptions {
    /// How many V̄ values are enumerated over the admissible range (paper §3.5).
    pub sweep: usize,
    /// RK4 steps along s ∈ [0, 1] for the reported extremal (its `points` − 1).
    pub steps: usize,
    /// How the boundary problem of paper §3.4 is closed: exactly, or by the paper's penalty.
    pub terminal: Terminal,
    /// Lattice nodes along the longer side of the box for the global initial guess.
    pub lattice: usize,
    /// Whether the field is evaluated exactly or through [`crate::risk::far`] while solving.
    pub far_field: FarFieldMode,
}

impl Default for SolverOptions {
    /// 64 V̄ values, 2000 steps, the exact terminal condition, an 81-node lattice, the far
    /// field approximated automatically.
    fn default() -> Self {
        SolverOptions {
            sweep: 64,
            steps: 2000,
            terminal: Terminal::Exact,
            lattice: 81,
            far_field: FarFieldMode::Auto,
        }
    }
}

/// Everything the planner needs: the field, the route, the limits and how to solve.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanInput {
    /// The hazard field f = Σ fᵢ, map units.
    pub field: Field,
    /// Start A, map units.
    pub start: [f64; 2],
    /// Goal B, map units.
    pub goal: [f64; 2],
    /// The admissible path lengths and, when given, speed and time limits.
    pub limits: Limits,
    /// Metres per map unit (for the flight's speed and time).
    pub unit_m: f64,
    /// How to solve.
    pub solver: SolverOptions,
}

impl PlanInput {
    /// The straight-line distance |B − A| in map units.
    pub fn chord(&self) -> f64 {
        (self.goal[0] - self.start[0]).hypot(self.goal[1] - self.start[1])
    }

    /// The box that holds every admissible path, with a margin: the bounding box of the ellipse
    /// |p − A| + |p − B| ≤ V̄_max (widened like the seed lattice's), 5 % wider on each side.
    pub fn domain(&self) -> [[f64; 2]; 2] {
        let chord = self.chord();
        let a = 0.5 * self.limits.path_length[1].max(chord * 1.0001) * 1.02;
        let b = (a * a - 0.25 * chord * chord).max(0.0).sqrt();
        let th = (self.goal[1] - self.start[1]).atan2(self.goal[0] - self.start[0]);
        let wx = (a * a * th.cos().powi(2) + b * b * th.sin().powi(2)).sqrt() * 1.05;
        let wy = (a * a * th.sin().powi(2) + b * b * th.cos().powi(2)).sqrt() * 1.05;
        let c = [
            0.5 * (self.start[0] + self.goal[0]),
            0.5 * (self.start[1] + self.goal[1]),
        ];
        [[c[0] - wx, c[1] - wy], [c[0] + wx, c[1] + wy]]
    }

    /// The boundary problem for path length `vbar` at this input's ends and terminal condition.
    fn problem(&self, vbar: f64) -> pmp::Problem<'_> {
        pmp::Problem {
            field: &self.field,
            start: self.start,
            goal: self.goal,
            vbar,
            terminal: self.solver.terminal,
        }
    }
}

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
    /// J = T* · J_aux = ∫ f dt, the risk accumulated over the flight's time (seconds × rate);
    /// not ∫ f dℓ, which is the path's `risk_integral`.
    #[serde(rename = "risk")]
    pub risk_over_time: f64,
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
    /// The chosen V̄ solved at the sweep's step but not at the full step count.
    #[error("the sweep's best V̄ = {vbar} did not solve again at the full solver.steps: {reason}; try another solver.steps")]
    RefineFailed {
        /// The chosen V̄.
        vbar: f64,
        /// Why the full-step solve failed.
        reason: String,
    },
    /// The refined extremal of the chosen V̄ is not a solution (not finite, or missing B).
    #[error("the sweep's best V̄ = {vbar}, solved again at the full solver.steps, is not a solution: {reason}")]
    RefinedUnusable {
        /// The chosen V̄.
        vbar: f64,
        /// What is wrong with it.
        reason: String,
    },
    /// The speed, time or risk over time of the chosen flight is not a finite number.
    #[error("the flight's speed ({speed_mps} m/s), time ({flight_time_s} s) or risk T·J_aux ({risk_over_time}) is not a finite number: the limits or the hazard field are too large for 64-bit arithmetic")]
    TimingNotFinite {
        /// V, m/s.
        speed_mps: f64,
        /// T*, s.
        flight_time_s: f64,
        /// T* · J_aux.
        risk_over_time: f64,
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
pub fn timing(limits: &Limits, length_m: f64, j_aux: f64) -> Timing {
    let (speed, time) = match (limits.speed_mps, limits.time_s) {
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
        risk_over_time: time * j_aux,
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

/// Plans the 2D path: sweeps V̄ over the admissible range and keeps the least V̄ · J_aux (the
/// shortest V̄ among ties), solved again at the full step count, with its flight's timing.
/// `progress` follows the sweep ([`sweep::SWEEP_TASK`]).
///
/// With `solver.far_field` approximating (many sources), the sweep and the refinement solve
/// with the far-field approximation over [`PlanInput::domain`]; every converged extremal's
/// J_aux (its sweep row's too) and the chosen one's are then integrated again with the exact
/// field, so that every reported ∫ f dℓ is exact.
pub fn plan(input: &PlanInput, progress: &dyn Progress) -> Result<Plan2d, PlanError> {
    let with_far;
    let work = if input
        .solver
        .far_field
        .approximates(input.field.sources.len())
    {
        with_far = PlanInput {
            field: input.field.approximated(input.domain()),
            ..input.clone()
        };
        &with_far
    } else {
        input
    };
    let approximated = work.field.far_field().is_some();
    let (mut sweep, mut extremals) = sweep_rows(work, progress);
    if approximated {
        exact_j_aux(&input.field, &mut extremals);
        // The rows of the converged V̄ are the extremals', in order.
        for (r, e) in sweep.iter_mut().filter(|r| r.converged).zip(&extremals) {
            r.j_aux = e.j_aux;
            r.vbar_j_aux = e.risk_integral();
        }
    }
    let chosen = choose(&extremals, &sweep)?;
    let mut best = refine(work, chosen)?;
    if approximated {
        exact_j_aux(&input.field, std::slice::from_mut(&mut best));
    }
    let timing = timing(&input.limits, best.vbar * input.unit_m, best.j_aux);
    if ![
        timing.speed_mps,
        timing.flight_time_s,
        timing.risk_over_time,
    ]
    .iter()
    .all(|v| v.is_finite())
    {
        return Err(PlanError::TimingNotFinite {
            speed_mps: timing.speed_mps,
            flight_time_s: timing.flight_time_s,
            risk_over_time: timing.risk_over_time,
        });
    }
    Ok(Plan2d {
        best,
        sweep,
        extremals,
        timing,
    })
}

/// J_aux of each extremal integrated again with the exact field (Simpson on its states): N
/// values at each state, so in parallel.
fn exact_j_aux(field: &Field, extremals: &mut [Extremal]) {
    use rayon::prelude::*;
    for e in extremals.iter_mut() {
        let fs: Vec<f64> = e
            .states
            .par_iter()
            .map(|z| field.exact_value([z[0], z[1]]))
            .collect();
        e.j_aux = pmp::simpson_j_aux(&fs);
    }
}

/// The sweep's rows and its usable extremals. An extremal whose risk or miss is not a number (a
/// field near overflow), or that misses the goal of the exact problem (coordinates beyond the
/// solver's precision), solved nothing.
fn sweep_rows(input: &PlanInput, progress: &dyn Progress) -> (Vec<SweepRow>, Vec<Extremal>) {
    let exact = input.solver.terminal == Terminal::Exact;
    let (vbars, results) = if input.field.is_empty() {
        // f ≡ 0: every path is optimal and none is a normal extremal; fly the straight line.
        let chord = input.chord();
        let straight = pmp::straight(&input.problem(chord), input.solver.steps);
        (vec![chord], vec![Ok(straight)])
    } else {
        let vbars = vbar_grid(input.limits.path_length, input.solver.sweep);
        // The sweep compares V̄ at an eighth of the steps, twice that for a row whose RK4
        // error estimate is above 1e-8 of its J_aux (`sweep::J_AUX_TOL`); the chosen V̄ is
        // solved again at the full step count. At least 256, so that the coarse stage (a
        // quarter of the sweep's step, `shooting::coarse_steps`) keeps 8 steps per segment and
        // the estimate, which compares the two, always has two step sizes to compare.
        let sweep_input = sweep::SweepInput {
            field: &input.field,
            start: input.start,
            goal: input.goal,
            terminal: input.solver.terminal,
            steps: (input.solver.steps / 8).max(256),
            lattice: input.solver.lattice,
        };
        let results = sweep::run(&sweep_input, &vbars, progress);
        progress.finish(sweep::SWEEP_TASK);
        (vbars, results)
    };
    let mut rows = Vec::with_capacity(vbars.len());
    let mut extremals = Vec::new();
    for (v, r) in vbars.into_iter().zip(results) {
        match r
            .map_err(|e| e.to_string())
            .and_then(|e| usable(&e, exact).map(|()| e))
        {
            Ok(e) => {
                rows.push(SweepRow {
                    vbar: v,
                    j_aux: e.j_aux,
                    vbar_j_aux: e.risk_integral(),
                    converged: true,
                    terminal_miss: e.terminal_miss,
                    hamiltonian_drift: e.h_drift,
                    iterations: e.iterations,
                    error: None,
                });
                extremals.push(e);
            }
            Err(err) => rows.push(SweepRow {
                vbar: v,
                j_aux: f64::NAN,
                vbar_j_aux: f64::NAN,
                converged: false,
                terminal_miss: f64::NAN,
                hamiltonian_drift: f64::NAN,
                iterations: 0,
                error: Some(err),
            }),
        }
    }
    (rows, extremals)
}

/// The extremal of least ∫ f dℓ; among values equal to 1e-12, the shortest V̄.
fn choose<'a>(extremals: &'a [Extremal], rows: &[SweepRow]) -> Result<&'a Extremal, PlanError> {
    extremals
        .iter()
        .min_by(|a, b| {
            let (ra, rb) = (a.risk_integral(), b.risk_integral());
            if (ra - rb).abs() <= 1e-12 * ra.abs().max(rb.abs()) {
                a.vbar.total_cmp(&b.vbar)
            } else {
                ra.total_cmp(&rb)
            }
        })
        .ok_or_else(|| PlanError::NoExtremal {
            tried: rows.len(),
            first: rows
                .iter()
                .find_map(|r| r.error.clone())
                .unwrap_or_default(),
        })
}

/// The chosen extremal at the full step count, checked again.
fn refine(input: &PlanInput, chosen: &Extremal) -> Result<Extremal, PlanError> {
    let steps = input.solver.steps;
    let best = if input.field.is_empty() || chosen.states.len() == steps + 1 {
        chosen.clone()
    } else {
        let p = input.problem(chosen.vbar);
        if chosen.h_drift == 0.0 && chosen.vbar <= input.chord() * (1.0 + 1e-9) {
            pmp::straight(&p, steps)
        } else {
            shooting::refine(&p, chosen, sweep::SEGMENTS, steps).map_err(|e| {
                PlanError::RefineFailed {
                    vbar: chosen.vbar,
                    reason: e.to_string(),
                }
            })?
        }
    };
    usable(&best, input.solver.terminal == Terminal::Exact).map_err(|reason| {
        PlanError::RefinedUnusable {
            vbar: best.vbar,
            reason,
        }
    })?;
    Ok(best)
}
