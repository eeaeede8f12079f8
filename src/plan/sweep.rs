//! The V̄ sweep (paper §3.5): the boundary problem for every admissible V̄, in parallel.
//!
//! The paper's own table jumps between corridors because each V̄ was shot from a local guess.
//! Here every V̄ first tries the lattice geodesics whose lengths are nearest (the corridors
//! Dijkstra found globally), at a coarse step; then continuation passes hand each V̄'s best
//! solution to its neighbours until no V̄ improves, so neighbouring V̄ end up on the best branch
//! any of them found; only then is each polished at the fine step.

use crate::progress::Progress;
use rayon::prelude::*;

use super::chord;
use super::pmp::{self, Extremal, PmpError, Problem, Terminal};
use super::seed::{guess_from_path, smooth, Lattice, LatticePath};
use super::shooting::{self, Coarse};
use crate::risk::Field;

/// V̄ up to this many chords also start from the linearised extremal near the chord.
pub const NEAR_CHORD: f64 = 1.05;

/// Segments of the multiple-shooting stage.
pub const SEGMENTS: usize = 8;

/// The relative error of J_aux the sweep's rows are polished to (estimated, RK4).
pub const J_AUX_TOL: f64 = 1e-8;

/// The task name the sweep reports its progress under.
pub const SWEEP_TASK: &str = "sweeping V̄";

/// What the sweep needs besides the V̄ values.
#[derive(Debug, Clone, Copy)]
pub struct SweepInput<'a> {
    /// The hazard field.
    pub field: &'a Field,
    /// A.
    pub start: [f64; 2],
    /// B.
    pub goal: [f64; 2],
    /// Exact or penalised terminal condition.
    pub terminal: Terminal,
    /// RK4 steps of the reported extremals.
    pub steps: usize,
    /// Lattice nodes along the longer side.
    pub lattice: usize,
}

/// The lattice geodesics for a spread of λ, refined until every target length has a geodesic
/// within `tol` of it or the λ bracket around it has closed (a jump between corridors).
pub fn lattice_family(lat: &Lattice, targets: &[f64], tol: f64) -> Vec<LatticePath> {
    // μ = λ + f_min > 0 spans six decades of the field's scale.
    let scale = lat.f_mean.max(1e-12);
    let lambda = |mu: f64| mu - lat.f_min;
    let mut mus: Vec<f64> = (0..14)
        .map(|i| scale * 10f64.powf(-3.0 + 6.0 * i as f64 / 13.0))
        .collect();
    let mut family: Vec<(f64, LatticePath)> = mus
        .par_iter()
        .filter_map(|&mu| lat.geodesic(lambda(mu)).map(|p| (mu, p)))
        .collect();
    for _round in 0..5 {
        family.sort_by(|a, b| a.0.total_cmp(&b.0));
        mus.clear();
        // Lengths fall as μ grows; bisect (geometrically) the brackets that hold a target far
        // from both of its ends.
        for w in family.windows(2) {
            let (long, short) = (&w[0].1, &w[1].1);
            let needed = targets.iter().any(|&t| {
                t <= long.length
                    && t >= short.length
                    && (long.length - t).min(t - short.length) > tol
            });
            if needed && w[1].0 / w[0].0 > 1.0 + 1e-6 {
                mus.push((w[0].0 * w[1].0).sqrt());
            }
        }
        if mus.is_empty() {
            break;
        }
        let more: Vec<(f64, LatticePath)> = mus
            .par_iter()
            .filter_map(|&mu| lat.geodesic(lambda(mu)).map(|p| (mu, p)))
            .collect();
        family.extend(more);
    }
    family.sort_by(|a, b| a.0.total_cmp(&b.0));
    family.into_iter().map(|(_, p)| p).collect()
}

/// The lattice paths to try for length `vbar`: the nearest longer and shorter ones.
fn nearest(lengths: &[f64], vbar: f64) -> Vec<usize> {
    let by_len = |a: &&usize, b: &&usize| lengths[**a].total_cmp(&lengths[**b]);
    let idx: Vec<usize> = (0..lengths.len()).collect();
    let longer = idx.iter().filter(|&&k| lengths[k] >= vbar).min_by(by_len);
    let shorter = idx.iter().filter(|&&k| lengths[k] < vbar).max_by(by_len);
    longer.into_iter().chain(shorter).copied().collect()
}

/// Whether two node sets trace the same corridor: no node further from its twin than a quarter
/// of a segment. Newton from one would land on the other, so the solve can be skipped.
fn same_branch(a: &[pmp::State], b: &[pmp::State], vbar: f64) -> bool {
    let limit = 0.25 * vbar / a.len() as f64;
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]) < limit)
}

fn better(a: &Option<Coarse>, b: &Coarse) -> bool {
    a.as_ref().is_none_or(|a| b.j_aux < a.j_aux * (1.0 - 1e-9))
}

/// Solves the boundary problem for every V̄ in `vbars`; `progress` hears of each polished
/// extremal as it comes in. Three stages: seed each V̄ from its nearest lattice corridors,
/// continue between neighbours until nothing improves, polish at the fine step.
pub fn run(
    input: &SweepInput,
    vbars: &[f64],
    progress: &dyn Progress,
) -> Vec<Result<Extremal, PmpError>> {
    let sweep = Sweep::new(input, vbars);
    let mut best = sweep.seed_from_corridors();
    sweep.continue_between_neighbours(&mut best);
    sweep.polish(&best, progress)
}

/// The data all three stages share.
struct Sweep<'a> {
    input: &'a SweepInput<'a>,
    vbars: &'a [f64],
    chord: f64,
}

impl<'a> Sweep<'a> {
    fn new(input: &'a SweepInput<'a>, vbars: &'a [f64]) -> Self {
        let chord = (input.goal[0] - input.start[0]).hypot(input.goal[1] - input.start[1]);
        Sweep {
            input,
            vbars,
            chord,
        }
    }

    fn problem(&self, vbar: f64) -> Problem<'a> {
        Problem {
            field: self.input.field,
            start: self.input.start,
            goal: self.input.goal,
            vbar,
            terminal: self.input.terminal,
        }
    }

    /// The straight line is the only path of the chord's length: nothing to solve.
    fn is_straight(&self, vbar: f64) -> bool {
        vbar <= self.chord * (1.0 + 1e-9)
    }

    /// Stage 1: each V̄ from its nearest lattice corridors, coarse.
    fn seed_from_corridors(&self) -> Vec<Option<Coarse>> {
        let (input, vbars) = (self.input, self.vbars);
        let longest = vbars.iter().cloned().fold(self.chord, f64::max);
        let lat = Lattice::new(input.field, input.start, input.goal, longest, input.lattice);
        let spacing = if vbars.len() > 1 {
            (vbars[vbars.len() - 1] - vbars[0]) / (vbars.len() - 1) as f64
        } else {
            0.0
        };
        let tol = (0.5 * spacing).max(0.01 * longest);
        let family: Vec<(LatticePath, Vec<[f64; 2]>)> = lattice_family(&lat, vbars, tol)
            .into_par_iter()
            .map(|p| {
                let s = smooth(&p.points, 400, 1.5 * lat.spacing());
                (p, s)
            })
            .collect();
        let lengths: Vec<f64> = family.iter().map(|f| f.0.length).collect();
        vbars
            .par_iter()
            .map(|&v| {
                if self.is_straight(v) {
                    return None;
                }
                let p = self.problem(v);
                let mut best: Option<Coarse> = None;
                let mut tried: Vec<shooting::Guess> = Vec::new();
                for k in nearest(&lengths, v) {
                    let (lp, smooth) = &family[k];
                    let guess = guess_from_path(input.field, smooth, lp.lambda, v, SEGMENTS);
                    if tried.iter().any(|g| same_branch(&g.nodes, &guess.nodes, v)) {
                        continue;
                    }
                    tried.push(guess.clone());
                    if let Ok(c) = shooting::solve_coarse(&p, &guess, input.steps) {
                        if better(&best, &c) {
                            best = Some(c);
                        }
                    }
                }
                // Where no corridor converged, the linearised extremal near the chord (a
                // stalled solve costs many good ones, so not where a corridor already did:
                // continuation carries the better branch between neighbours).
                if best.is_none() {
                    best = self
                        .near_chord(v)
                        .iter()
                        .filter_map(|g| shooting::solve_coarse(&p, g, input.steps).ok())
                        .min_by(|a, b| a.j_aux.total_cmp(&b.j_aux));
                }
                best
            })
            .collect()
    }

    /// For a V̄ just above the chord, the linearised extremals of [`chord::near_chord`]: the
    /// lattice's zig-zag is about as long as such a path, so its corridors are no guide there.
    fn near_chord(&self, vbar: f64) -> Vec<shooting::Guess> {
        let input = self.input;
        if vbar > self.chord * NEAR_CHORD {
            return Vec::new();
        }
        chord::near_chord(input.field, input.start, input.goal, vbar)
            .into_iter()
            .map(|(path, lambda)| guess_from_path(input.field, &path, lambda, vbar, SEGMENTS))
            .collect()
    }

    /// Stage 2: continuation between neighbours until nothing improves.
    fn continue_between_neighbours(&self, best: &mut [Option<Coarse>]) {
        let vbars = self.vbars;
        let mut changed: Vec<bool> = vec![true; vbars.len()];
        for _pass in 0..(2 * vbars.len()).min(64) {
            let updates: Vec<Option<Coarse>> = (0..vbars.len())
                .into_par_iter()
                .map(|i| self.improve_from_neighbours(i, best, &changed))
                .collect();
            changed = updates.iter().map(Option::is_some).collect();
            if !changed.iter().any(|&c| c) {
                break;
            }
            for (b, u) in best.iter_mut().zip(updates) {
                if let Some(u) = u {
                    *b = Some(u);
                }
            }
        }
    }

    /// V̄ number `i` shot from its neighbours' solutions that changed in the last pass, when
    /// one of them gives a better extremal than it has.
    fn improve_from_neighbours(
        &self,
        i: usize,
        best: &[Option<Coarse>],
        changed: &[bool],
    ) -> Option<Coarse> {
        let vbars = self.vbars;
        if self.is_straight(vbars[i]) {
            return None;
        }
        let p = self.problem(vbars[i]);
        let mut mine = best[i].clone();
        let mut improved = None;
        for j in [i.wrapping_sub(1), i + 1] {
            if j >= vbars.len() || !changed[j] {
                continue;
            }
            let Some(nb) = &best[j] else { continue };
            if mine
                .as_ref()
                .is_some_and(|m| same_branch(&m.nodes, &nb.nodes, vbars[i]))
            {
                continue;
            }
            // Same geometry, new length: |ψ| ∝ 1/V̄ at fixed H.
            let scale = vbars[j] / vbars[i];
            let nodes = nb
                .nodes
                .iter()
                .map(|z| [z[0], z[1], z[2] * scale, z[3] * scale])
                .collect();
            if let Ok(c) = shooting::solve_coarse(&p, &shooting::Guess { nodes }, self.input.steps)
            {
                if better(&mine, &c) {
                    mine = Some(c.clone());
                    improved = Some(c);
                }
            }
        }
        improved
    }

    /// One V̄ polished at the sweep's step, and again at twice that where the RK4 error
    /// estimate of its J_aux is above [`J_AUX_TOL`]. RK4's global error falls as N⁻⁴, so the
    /// coarse solution's J_aux (at N_c steps) and the polished one (at N) estimate the latter's
    /// error as |J(N) − J(N_c)| / ((N/N_c)⁴ − 1) (Richardson).
    fn polish_one(&self, p: &Problem, c: &Coarse) -> Result<Extremal, PmpError> {
        let steps = self.input.steps;
        let e = shooting::polish(p, c, steps)?;
        let n_c = (shooting::coarse_steps(steps, c.nodes.len()) * c.nodes.len()) as f64;
        let ratio = (steps as f64 / n_c).powi(4) - 1.0;
        let error = (e.j_aux - c.j_aux).abs() / ratio.max(1.0);
        if error <= J_AUX_TOL * e.j_aux.abs() {
            return Ok(e);
        }
        shooting::polish(p, c, 2 * steps)
    }

    /// Stage 3: polish every V̄ at the fine step.
    fn polish(
        &self,
        best: &[Option<Coarse>],
        progress: &dyn Progress,
    ) -> Vec<Result<Extremal, PmpError>> {
        let done = std::sync::atomic::AtomicUsize::new(0);
        self.vbars
            .par_iter()
            .zip(best.par_iter())
            .map(|(&v, c)| {
                let p = self.problem(v);
                let r = if self.is_straight(v) {
                    Ok(pmp::straight(&p, self.input.steps))
                } else {
                    match c {
                        Some(c) => self.polish_one(&p, c),
                        None => Err(PmpError::NoCoarseSolution),
                    }
                };
                progress.update(
                    SWEEP_TASK,
                    done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                    self.vbars.len(),
                );
                r
            })
            .collect()
    }
}
