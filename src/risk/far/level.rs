//! One level of the far-field spline: the grid, its quasi-interpolant's coefficients from the
//! sources' far parts at the nodes, and the spline's value, gradient and Hessian.

use rayon::prelude::*;

use super::{bump, smootherstep, Jet, Shape, Source, BAND_CELLS};

/// One level of the spline: a grid of spacing h whose interpolant is used in `domain` and
/// blended out across a band around it.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Level {
    /// The box where this level alone is used: [lo, hi].
    pub(super) domain: [[f64; 2]; 2],
    /// Grid spacing h.
    pub(super) h: f64,
    /// First node.
    pub(super) origin: [f64; 2],
    nx: usize,
    /// B-spline coefficients, row-major (y outer); only indices 1..n−2 are meaningful.
    coef: Vec<f64>,
}

/// Uniform cubic B-spline weights of the four coefficients around t ∈ [0, 1), and their first
/// and second derivatives in t.
#[inline]
fn basis(t: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (t2, u) = (t * t, 1.0 - t);
    (
        [
            u * u * u / 6.0,
            (3.0 * t2 * t - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t2 * t + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t2 * t / 6.0,
        ],
        [
            -0.5 * u * u,
            1.5 * t2 - 2.0 * t,
            -1.5 * t2 + t + 0.5,
            0.5 * t2,
        ],
        [u, 3.0 * t - 2.0, 1.0 - 3.0 * t, t],
    )
}

impl Level {
    /// The grid over `domain` (with its band and the stencil's nodes) of spacing `h`, its
    /// coefficients from the far part of `sources` at the nodes.
    pub(super) fn new(
        sources: &[Source],
        narrow: &[bool],
        radius: f64,
        domain: [[f64; 2]; 2],
        h: f64,
    ) -> Level {
        let [lo, hi] = domain;
        // Valid spline points need coefficients j−1..j+2, each from nodes j−1..j+1: two nodes
        // before the band and three after.
        let pad = BAND_CELLS * h + 2.0 * h;
        let origin = [lo[0] - pad, lo[1] - pad];
        let nodes = |w: f64| ((w + 2.0 * BAND_CELLS * h) / h).ceil() as usize + 6;
        let (nx, ny) = (nodes(hi[0] - lo[0]), nodes(hi[1] - lo[1]));
        let values = node_values(sources, narrow, radius, origin, h, nx, ny);
        // Quasi-interpolation in x, then in y (the two commute).
        let mut cx = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 1..nx - 1 {
                let k = j * nx + i;
                cx[k] = (8.0 * values[k] - values[k - 1] - values[k + 1]) / 6.0;
            }
        }
        let mut coef = vec![0.0; nx * ny];
        for j in 1..ny - 1 {
            for i in 0..nx {
                let k = j * nx + i;
                coef[k] = (8.0 * cx[k] - cx[k - nx] - cx[k + nx]) / 6.0;
            }
        }
        Level {
            domain,
            h,
            origin,
            nx,
            coef,
        }
    }

    /// Whether p lies where this level's blend weight is > 0.
    pub(super) fn covers(&self, p: [f64; 2]) -> bool {
        let band = BAND_CELLS * self.h;
        let [lo, hi] = self.domain;
        p[0] > lo[0] - band && p[0] < hi[0] + band && p[1] > lo[1] - band && p[1] < hi[1] + band
    }

    /// The blend weight β (1 in the domain, 0 beyond the band, C² between) and its jet.
    pub(super) fn blend(&self, p: [f64; 2]) -> Jet {
        let band = BAND_CELLS * self.h;
        let side = |x: f64, lo: f64, hi: f64| {
            // 1 on [lo, hi], falling to 0 across a band on either side.
            if x < lo {
                let (s, s1, s2) = smootherstep(1.0 - (lo - x) / band);
                (s, s1 / band, s2 / (band * band))
            } else if x > hi {
                let (s, s1, s2) = smootherstep(1.0 - (x - hi) / band);
                (s, -s1 / band, s2 / (band * band))
            } else {
                (1.0, 0.0, 0.0)
            }
        };
        let [lo, hi] = self.domain;
        let (a, a1, a2) = side(p[0], lo[0], hi[0]);
        let (b, b1, b2) = side(p[1], lo[1], hi[1]);
        Jet {
            f: a * b,
            grad: [a1 * b, a * b1],
            hess: [a2 * b, a1 * b1, a * b2],
        }
    }

    /// The cell of p and its offsets in it.
    #[inline]
    fn cell(&self, p: [f64; 2]) -> (usize, usize, f64, f64) {
        let u = (p[0] - self.origin[0]) / self.h;
        let v = (p[1] - self.origin[1]) / self.h;
        let (i, j) = (u.floor(), v.floor());
        (i as usize - 1, j as usize - 1, u - i, v - j)
    }

    /// The spline's jet at p (p within `covers`).
    pub(super) fn jet(&self, p: [f64; 2]) -> Jet {
        let (i, j, tx, ty) = self.cell(p);
        let (bx, dbx, ddbx) = basis(tx);
        let (by, dby, ddby) = basis(ty);
        let mut out = [0.0; 6];
        for (b, row) in (j..j + 4).enumerate() {
            let c = &self.coef[row * self.nx + i..row * self.nx + i + 4];
            let mut r = [0.0; 3];
            for a in 0..4 {
                r[0] += c[a] * bx[a];
                r[1] += c[a] * dbx[a];
                r[2] += c[a] * ddbx[a];
            }
            out[0] += r[0] * by[b];
            out[1] += r[1] * by[b];
            out[2] += r[0] * dby[b];
            out[3] += r[2] * by[b];
            out[4] += r[1] * dby[b];
            out[5] += r[0] * ddby[b];
        }
        let (g, g2) = (1.0 / self.h, 1.0 / (self.h * self.h));
        Jet {
            f: out[0],
            grad: [out[1] * g, out[2] * g],
            hess: [out[3] * g2, out[4] * g2, out[5] * g2],
        }
    }

    /// The spline's value at p (p within `covers`): [`Self::jet`]'s `f`, by the same sums.
    pub(super) fn value(&self, p: [f64; 2]) -> f64 {
        let (i, j, tx, ty) = self.cell(p);
        let (bx, by) = (basis(tx).0, basis(ty).0);
        let mut f = 0.0;
        for (b, row) in (j..j + 4).enumerate() {
            let c = &self.coef[row * self.nx + i..row * self.nx + i + 4];
            let mut r = 0.0;
            for a in 0..4 {
                r += c[a] * bx[a];
            }
            f += r * by[b];
        }
        f
    }
}

/// The far part Σ fᵢ (1 − wᵢ) (wᵢ = 0 for a wide source) at the nodes of an nx × ny grid,
/// row-major, rows in parallel. The wide rational sources, the bulk, go through a loop along
/// the row that the compiler vectorises (q is a quadratic in x along a row).
fn node_values(
    sources: &[Source],
    narrow: &[bool],
    radius: f64,
    origin: [f64; 2],
    h: f64,
    nx: usize,
    ny: usize,
) -> Vec<f64> {
    let xs: Vec<f64> = (0..nx).map(|i| origin[0] + i as f64 * h).collect();
    let mut values = vec![0.0; nx * ny];
    values.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
        let y = origin[1] + j as f64 * h;
        for (s, &n) in sources.iter().zip(narrow) {
            if !n && s.shape == Shape::Rational {
                // q = ½ dᵀ M d = k2 dx² + k1 dx + k0 along the row.
                let dy = y - s.center[1];
                let (k2, k1, k0) = (0.5 * s.m[0], s.m[1] * dy, s.b + 0.5 * s.m[2] * dy * dy);
                let (a, cx) = (s.a, s.center[0]);
                for (v, &x) in row.iter_mut().zip(&xs) {
                    let dx = x - cx;
                    *v += a / (k0 + dx * (k1 + k2 * dx));
                }
            } else {
                for (v, &x) in row.iter_mut().zip(&xs) {
                    let p = [x, y];
                    let w = if n { bump(s.center, radius, p).f } else { 0.0 };
                    *v += s.value(p) * (1.0 - w);
                }
            }
        }
    });
    values
}
