//! The seed for path lengths just above the chord |B − A| (docs/math.md, "Near the chord").
//!
//! The lattice of [`super::seed`] cannot resolve these: its 16-neighbour zig-zag is a few per
//! cent longer than the smooth path it follows, so its shortest corridors are about as long as
//! such a V̄ or longer, and every λ beyond some value gives the same shortest lattice path, so
//! the λ it reports for it (hence |ψ| = (λ + f)/V̄) can be orders of magnitude off; Newton
//! started from a costate that far off stalls.
//!
//! Near the chord the extremal is a small offset y(t) from it (t along the chord, y along its
//! left normal). Expanding ∫ (f + λ) √(1 + y′²) dt to second order in y, its Euler–Lagrange
//! equation is linear (the Jacobi equation of the straight line):
//!
//!   ((λ + f₀) y′)′ − f_nn y = f_n,  y(0) = y(L) = 0,
//!
//! with f₀, f_n, f_nn the field, its normal derivative and its normal curvature on the chord.
//! λ is chosen so that the path is V̄ long. Where the forcing f_n vanishes (a hazard centred on
//! the chord, symmetric) the straight line is itself an extremal and the short paths around the
//! hazard branch off it where the operator turns singular (the path buckles): there λ is that
//! eigenvalue and y its eigenfunction, scaled to the length.

use crate::risk::Field;

/// Intervals of the grid along the chord.
const INTERVALS: usize = 256;

/// The linearised problem on the chord's grid.
struct Jacobi {
    h: f64,
    /// f₀, f_n, f_nn at the grid points 0..=INTERVALS.
    f0: Vec<f64>,
    f_n: Vec<f64>,
    f_nn: Vec<f64>,
    /// min f₀: λ + f₀ must stay positive (|ψ| > 0), so λ = μ − min f₀ with μ > 0.
    f_min: f64,
}

impl Jacobi {
    /// Solves ((μ − f_min + f₀) y′)′ − f_nn y = rhs for the interior y (y₀ = y_N = 0) by the
    /// Thomas algorithm; None when the operator is not negative definite (a pivot ≥ 0: μ is at
    /// or below the buckling eigenvalue, where the linearised path is not the short one).
    fn solve(&self, mu: f64, rhs: &[f64]) -> Option<Vec<f64>> {
        let n = INTERVALS;
        let a = |i: usize| mu - self.f_min + 0.5 * (self.f0[i] + self.f0[i + 1]);
        let h2 = self.h * self.h;
        // Forward elimination over the interior points 1..n−1.
        let mut diag = vec![0.0; n];
        let mut r = vec![0.0; n];
        for i in 1..n {
            let (lo, hi) = (a(i - 1) / h2, a(i) / h2);
            let mut d = -(lo + hi) - self.f_nn[i];
            let mut ri = rhs[i];
            if i > 1 {
                let m = lo / diag[i - 1];
                d -= m * lo;
                ri -= m * r[i - 1];
            }
            if d.is_nan() || d >= 0.0 {
                return None;
            }
            diag[i] = d;
            r[i] = ri;
        }
        let mut y = vec![0.0; n + 1];
        for i in (1..n).rev() {
            let up = if i + 1 < n { a(i) / h2 * y[i + 1] } else { 0.0 };
            y[i] = (r[i] - up) / diag[i];
        }
        y.iter().all(|v| v.is_finite()).then_some(y)
    }

    /// The length of the path y over the chord.
    fn length(&self, y: &[f64]) -> f64 {
        y.windows(2).map(|w| self.h.hypot(w[1] - w[0])).sum()
    }
}

/// Paths from A to B of length `vbar` (a little above the chord), each with its multiplier λ,
/// from the linearised extremal: one where the field pushes the path off the chord, the two
/// mirror branches where it does not; none when the linearisation gives none (V̄ too long for
/// it, or no definite range of λ).
pub fn near_chord(
    field: &Field,
    start: [f64; 2],
    goal: [f64; 2],
    vbar: f64,
) -> Vec<(Vec<[f64; 2]>, f64)> {
    linearised(field, start, goal, vbar).unwrap_or_default()
}

fn linearised(
    field: &Field,
    start: [f64; 2],
    goal: [f64; 2],
    vbar: f64,
) -> Option<Vec<(Vec<[f64; 2]>, f64)>> {
    let (dx, dy) = (goal[0] - start[0], goal[1] - start[1]);
    let chord = dx.hypot(dy);
    if vbar.is_nan() || vbar <= chord {
        return None;
    }
    let (e, nrm) = ([dx / chord, dy / chord], [-dy / chord, dx / chord]);
    let h = chord / INTERVALS as f64;
    let at = |i: usize| {
        let t = i as f64 * h;
        [start[0] + t * e[0], start[1] + t * e[1]]
    };
    let to_points = |y: &[f64]| -> Vec<[f64; 2]> {
        y.iter()
            .enumerate()
            .map(|(i, &yi)| {
                let p = at(i);
                [p[0] + yi * nrm[0], p[1] + yi * nrm[1]]
            })
            .collect()
    };
    let jets: Vec<_> = (0..=INTERVALS).map(|i| field.jet(at(i))).collect();
    let f0: Vec<f64> = jets.iter().map(|j| j.f).collect();
    let jac = Jacobi {
        h,
        f_min: f0.iter().cloned().fold(f64::INFINITY, f64::min),
        f_n: jets
            .iter()
            .map(|j| j.grad[0] * nrm[0] + j.grad[1] * nrm[1])
            .collect(),
        f_nn: jets
            .iter()
            .map(|j| {
                j.hess[0] * nrm[0] * nrm[0]
                    + 2.0 * j.hess[1] * nrm[0] * nrm[1]
                    + j.hess[2] * nrm[1] * nrm[1]
            })
            .collect(),
        f0,
    };
    if !jac.f_min.is_finite() {
        return None;
    }
    // Whether the forced path for μ is at least V̄ long; μ at or below buckling counts as long
    // (the branch that starts on the straight line lies above it).
    let long = |mu: f64| -> bool {
        jac.solve(mu, &jac.f_n)
            .is_none_or(|y| jac.length(&y) >= vbar)
    };
    // μ spans the field's scale from far above (y ~ 1/μ: nearly straight) down.
    let scale = jac.f0.iter().cloned().fold(0.0, f64::max).max(1e-12);
    let mut hi = scale;
    let mut tries = 0;
    while long(hi) {
        hi *= 4.0;
        tries += 1;
        if tries > 60 {
            return None;
        }
    }
    let mut lo = hi / 4.0;
    while !long(lo) {
        hi = lo;
        lo /= 4.0;
        if lo < 1e-12 * scale {
            // No μ > 0 makes the forced path this long: V̄ is beyond the linearisation.
            return None;
        }
    }
    for _ in 0..80 {
        let mid = (lo * hi).sqrt();
        if long(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mu = hi;
    let y = jac.solve(mu, &jac.f_n)?;
    // The buckling mode φ at μ, by inverse iteration. The path is y = αφ + r; the branch on
    // the far side of the mode is r + cφ with c of the other sign. Where the forcing has no
    // part along φ (a hazard centred on the chord: y ≈ 0), these are the two mirror paths.
    let mut mode: Vec<f64> = (0..=INTERVALS)
        .map(|i| (std::f64::consts::PI * i as f64 / INTERVALS as f64).sin())
        .collect();
    for _ in 0..3 {
        mode = jac.solve(mu, &mode)?;
        let norm = mode.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm.is_nan() || norm == 0.0 {
            return None;
        }
        mode.iter_mut().for_each(|v| *v /= norm);
    }
    let alpha: f64 = y.iter().zip(&mode).map(|(a, b)| a * b).sum();
    let rest: Vec<f64> = y.iter().zip(&mode).map(|(a, b)| a - alpha * b).collect();
    let with = |c: f64| -> Vec<f64> { rest.iter().zip(&mode).map(|(a, b)| a + c * b).collect() };
    let mut paths = Vec::with_capacity(2);
    // The forced path itself when the bisection brought it to length V̄, then the other side.
    let forced_side = if alpha < 0.0 { -1.0 } else { 1.0 };
    for sign in [forced_side, -forced_side] {
        if sign == forced_side && jac.length(&y) >= chord + 0.5 * (vbar - chord) {
            paths.push(y.clone());
            continue;
        }
        // The mode has unit 2-norm over the grid, so its peak is about √(2/N): |c| = L √N
        // puts the path about a chord off the line, far longer than any V̄ near the chord.
        let (mut c_lo, mut c_hi) = (0.0, sign * chord * (INTERVALS as f64).sqrt());
        if jac.length(&with(c_hi)) < vbar {
            continue;
        }
        for _ in 0..100 {
            let mid = 0.5 * (c_lo + c_hi);
            if jac.length(&with(mid)) < vbar {
                c_lo = mid;
            } else {
                c_hi = mid;
            }
        }
        paths.push(with(c_hi));
    }
    Some(
        paths
            .into_iter()
            .map(|y| (to_points(&y), mu - jac.f_min))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::pmp::{Problem, Terminal};
    use crate::plan::seed::guess_from_path;
    use crate::plan::shooting;
    use crate::risk::Shape;
    use crate::risk::Source;

    fn length(points: &[[f64; 2]]) -> f64 {
        points
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
            .sum()
    }

    #[test]
    fn a_hazard_centred_on_the_chord_gives_two_mirror_paths_of_the_length() {
        let field = Field::new(vec![Source::new(
            [0.0, 0.0],
            3.0,
            1.0,
            1.0,
            1.0,
            0.0,
            Shape::Rational,
        )]);
        let (a, b, vbar) = ([-4.0, 0.0], [4.0, 0.0], 8.04);
        let paths = near_chord(&field, a, b, vbar);
        assert_eq!(paths.len(), 2);
        let peak = |p: &[[f64; 2]]| {
            p.iter()
                .map(|q| q[1])
                .fold(0.0f64, |m, y| if y.abs() > m.abs() { y } else { m })
        };
        let (one, two) = (&paths[0], &paths[1]);
        assert!((length(&one.0) - vbar).abs() < 1e-9 && (length(&two.0) - vbar).abs() < 1e-9);
        assert!(peak(&one.0) * peak(&two.0) < 0.0, "one on each side");
        assert!((peak(&one.0) + peak(&two.0)).abs() < 1e-9 * peak(&one.0).abs());
        assert_eq!(one.1, two.1);
    }

    #[test]
    fn the_linearised_multiplier_is_the_limit_of_the_extremals_hamiltonian() {
        // Near the chord the extremal is the linearised one: H → λ as V̄ → |B − A|, and the
        // seed converges in a few Newton steps.
        let field = crate::plan::test_field();
        let (a, b): ([f64; 2], [f64; 2]) = ([-3.0, -4.0], [3.0, 3.0]);
        let chord = (b[0] - a[0]).hypot(b[1] - a[1]);
        let mut gaps = Vec::new();
        for eps in [4e-3, 1e-3, 2.5e-4] {
            let vbar = chord * (1.0 + eps);
            let p = Problem {
                field: &field,
                start: a,
                goal: b,
                vbar,
                terminal: Terminal::Exact,
            };
            let (path, lambda) = near_chord(&field, a, b, vbar).swap_remove(0);
            let e = shooting::solve(&p, &guess_from_path(&field, &path, lambda, vbar, 8), 2000)
                .unwrap();
            assert!(e.terminal_miss < 1e-9, "miss {}", e.terminal_miss);
            gaps.push((e.hamiltonian - lambda).abs() / lambda.abs());
        }
        assert!(gaps[2] < 0.02, "H vs λ: {gaps:?}");
        assert!(gaps[2] < gaps[1] && gaps[1] < gaps[0], "H → λ: {gaps:?}");
    }
}
