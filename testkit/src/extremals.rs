//! Checks of the planner's extremals shared by the analytic and the raster variants of its
//! tests (which differ only in the field and their tolerances): mirror symmetry, and the
//! envelope theorem.

use mavplan::plan::pmp::{Extremal, Problem, Terminal};
use mavplan::plan::seed::{guess_from_path, Lattice};
use mavplan::plan::{shooting, Plan2d};
use mavplan::risk::Field;

/// For a field symmetric about the chord from (−4, 0) to (4, 0), the extremal of V̄ = 10 shot
/// from a lattice path and the one shot from that path's mirror image must be mirror images
/// of equal risk. The two extremals (from the lattice geodesic at λ = 0.1 and from its mirror image) and the
/// first one's largest offset from the chord (its bulge, signed).
pub fn mirror_extremals(field: &Field) -> (Extremal, Extremal, f64) {
    let p = Problem {
        field,
        start: [-4.0, 0.0],
        goal: [4.0, 0.0],
        vbar: 10.0,
        terminal: Terminal::Exact,
    };
    let lat = Lattice::new(field, p.start, p.goal, 10.0, 81);
    let lp = lat.geodesic(0.1).unwrap();
    let mirrored: Vec<[f64; 2]> = lp.points.iter().map(|q| [q[0], -q[1]]).collect();
    let one = shooting::solve(&p, &guess_from_path(field, &lp.points, 0.1, 10.0, 8), 2000).unwrap();
    let two = shooting::solve(&p, &guess_from_path(field, &mirrored, 0.1, 10.0, 8), 2000).unwrap();
    let bulge = one
        .states
        .iter()
        .map(|z| z[1])
        .fold(0.0f64, |m, y| if y.abs() > m.abs() { y } else { m });
    (one, two, bulge)
}

/// The envelope theorem: the least ∫ f dℓ over paths of length V̄ has derivative −λ = −H.
/// For the sweep's extremal nearest V̄ = 12, re-solved at 4000 steps on `field` from A to B
/// (`start`, `goal`) at V̄ ± 1e-3: the central difference of its risk, and its H.
pub fn envelope_slope(field: &Field, start: [f64; 2], goal: [f64; 2], plan: &Plan2d) -> (f64, f64) {
    let e = plan
        .extremals
        .iter()
        .min_by(|a, b| (a.vbar - 12.0).abs().total_cmp(&(b.vbar - 12.0).abs()))
        .unwrap();
    let at = |vbar: f64| {
        let p = Problem {
            field,
            start,
            goal,
            vbar,
            terminal: Terminal::Exact,
        };
        shooting::refine(&p, e, 8, 4000).unwrap()
    };
    let (d, mid) = (1e-3, at(e.vbar));
    let slope = (at(e.vbar + d).risk_integral() - at(e.vbar - d).risk_integral()) / (2.0 * d);
    (slope, mid.hamiltonian)
}
