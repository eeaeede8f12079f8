//! The JSON summary of `mavplan plan --json` (DESIGN §4) and the table a person reads.

use serde::Serialize;

use crate::plan::{Plan2d, SweepRow, Timing};
use crate::spec::MissionSpec;

/// `path`: the chosen 2D path.
#[derive(Debug, Clone, Serialize)]
pub struct PathSummary {
    /// V̄*, map units.
    pub length: f64,
    /// V̄* in metres.
    pub length_m: f64,
    /// V̄* · J_aux = ∫ f dℓ along the path, map units.
    pub risk_integral: f64,
    /// |x(1) − B|, map units.
    pub terminal_miss: f64,
    /// How many points the path has.
    pub points: usize,
    /// Drift of the Hamiltonian along the extremal (a check of the integration).
    pub hamiltonian_drift: f64,
    /// ψ(0), the costate the shooting found.
    pub costate0: [f64; 2],
}

/// The whole summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The mission's name.
    pub name: String,
    /// The chosen path.
    pub path: PathSummary,
    /// Speed, time, risk.
    pub timing: Timing,
    /// Every V̄ tried.
    pub sweep: Vec<SweepRow>,
}

impl Summary {
    /// The summary of a 2D plan.
    pub fn new(spec: &MissionSpec, plan: &Plan2d) -> Self {
        let b = &plan.best;
        Summary {
            name: spec.name.clone(),
            path: PathSummary {
                length: b.vbar,
                length_m: b.vbar * spec.frame.unit_m,
                risk_integral: b.risk_integral(),
                terminal_miss: b.terminal_miss,
                points: b.states.len(),
                hamiltonian_drift: b.h_drift,
                costate0: b.psi0,
            },
            timing: plan.timing,
            sweep: plan.sweep.clone(),
        }
    }

    /// The sweep table as the paper prints it (Fig. 3), marking V̄*.
    pub fn sweep_table(&self) -> String {
        let mut out = String::from("      V̄        J_aux     V̄·J_aux   miss       H drift\n");
        for r in &self.sweep {
            let mark = if r.vbar == self.path.length {
                " ◀ best"
            } else {
                ""
            };
            if r.converged {
                out += &format!(
                    "  {:>8.3}  {:>9.5}  {:>9.5}   {:<9.1e}  {:<9.1e}{mark}\n",
                    r.vbar, r.j_aux, r.vbar_j_aux, r.terminal_miss, r.hamiltonian_drift
                );
            } else {
                out += &format!(
                    "  {:>8.3}  not converged: {}\n",
                    r.vbar,
                    r.error.as_deref().unwrap_or("?")
                );
            }
        }
        out
    }
}
