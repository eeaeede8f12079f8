//! The planner's mirror-symmetry check: for a field symmetric about the chord from (−4, 0) to
//! (4, 0), the extremal of V̄ = 10 shot from a lattice path and the one shot from that path's
//! mirror image must be mirror images of equal risk. Shared by the analytic and the raster
//! variants of the test, which differ only in the field and their tolerances.

use mavplan::plan::pmp::{Extremal, Problem, Terminal};
use mavplan::plan::seed::{guess_from_path, Lattice};
use mavplan::plan::shooting;
use mavplan::risk::Field;

/// The two extremals (from the lattice geodesic at λ = 0.1 and from its mirror image) and the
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
