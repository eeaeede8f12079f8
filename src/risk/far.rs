//! The far-field approximation of a field of many sources (docs/math.md, "Many hazards"): the
//! planner's cost independent of the number of sources.
//!
//! Over a box (the planner's domain) the field is split per source into a part evaluated
//! exactly and a part interpolated once by a tensor-product cubic B-spline of spacing h:
//!
//! - a *wide* source (its own width ≥ [`WIDE_CELLS`] · h) goes wholly into the spline: it is
//!   smooth at the scale of h, and its share of the error has the a-priori bound of
//!   [`FarField::error_bound`];
//! - a *narrow* source is split by a C² partition of unity fᵢ = fᵢ wᵢ + fᵢ (1 − wᵢ), wᵢ = 1 within
//!   [`NEAR_CELLS`]·h / 2 of its centre and 0 beyond [`NEAR_CELLS`]·h: the peak fᵢ wᵢ is
//!   evaluated exactly (found through a bucket grid, O(1) per point), the smooth rest goes into
//!   the spline.
//!
//! The spline is Schoenberg's quasi-interpolant (coefficients (−F₋₁ + 8F₀ − F₊₁)/6 in x, then in
//! y): local, exact for cubics, C² everywhere. A coarse level around the box catches the trial
//! paths of Newton that leave it; each level is blended into the next across a band by a C²
//! weight, the coarse one into the exact field, so the whole is C².

use std::sync::Arc;

use serde::Deserialize;

use super::{Jet, Shape, Source};

mod level;
use level::Level;

/// Whether the planner evaluates the field exactly or through the far-field approximation
/// (mission file `solver.far_field`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum FarFieldMode {
    /// Approximate from [`AUTO_MIN_SOURCES`] sources on, exact below.
    #[default]
    Auto,
    /// Always exact (Σ over every source at every point).
    Exact,
    /// Always approximate.
    Approximate,
}

impl FarFieldMode {
    /// Whether a field of `n` sources is approximated in this mode.
    pub fn approximates(self, n: usize) -> bool {
        match self {
            FarFieldMode::Auto => n >= AUTO_MIN_SOURCES,
            FarFieldMode::Exact => false,
            FarFieldMode::Approximate => n > 0,
        }
    }
}

/// The source count from which `auto` approximates: below it the exact planner is as fast
/// (docs/benchmarks.md, "Planner vs hazards", the crossover).
pub const AUTO_MIN_SOURCES: usize = 8;

/// Spline nodes along the longer side of the domain.
pub const GRID: usize = 160;

/// A source at least this many grid spacings wide goes wholly into the spline.
pub const WIDE_CELLS: f64 = 4.0;

/// The radius of a narrow source's exact part, grid spacings.
pub const NEAR_CELLS: f64 = 16.0;

/// The width of the band where the spline blends into the exact field, grid spacings.
const BAND_CELLS: f64 = 3.0;

/// The sharp constant K of ‖g − Qg‖∞ ≤ K h⁴ ‖g⁗‖∞ for the 1D cubic quasi-interpolant Q
/// (35/1152: sup over x of ∫ |Peano kernel|, computed on a fine grid; docs/math.md).
pub const PEANO_K0: f64 = 35.0 / 1152.0;

/// The far-field approximation of one field over one domain box: a fine level over the box
/// and a coarse one ([`COARSE_SPACING`] times wider spacing, [`COARSE_SPAN`] times the box)
/// around it for the trial paths of Newton that leave the box.
#[derive(Debug, Clone, PartialEq)]
pub struct FarField {
    fine: Level,
    coarse: Level,
    /// The narrow sources (their exact peaks) and the radius of their exact part.
    near: Vec<Source>,
    radius: f64,
    /// Buckets of cell `radius` over the narrow centres: indices into `near`.
    buckets: Vec<Vec<u32>>,
    bucket_origin: [f64; 2],
    bnx: usize,
    bny: usize,
    /// Per source: whether it is narrow (split), for [`Self::error_bound`].
    narrow: Vec<bool>,
}

/// The coarse level's spacing, in fine spacings.
pub const COARSE_SPACING: f64 = 4.0;

/// The coarse level's box, in half-widths of the fine one (same centre).
pub const COARSE_SPAN: f64 = 3.0;

/// A source's width: the distance over which it changes by O(1) along its narrow axis.
fn width(s: &Source) -> f64 {
    let k = s.c.max(s.d);
    match s.shape {
        Shape::Rational => (s.b / k).sqrt(),
        Shape::Gaussian => 1.0 / k.sqrt(),
    }
}

/// The smootherstep S(x) = 6x⁵ − 15x⁴ + 10x³ on [0, 1] (C²: S', S'' vanish at both ends) and
/// its first two derivatives.
fn smootherstep(x: f64) -> (f64, f64, f64) {
    if x <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if x >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let x2 = x * x;
        (
            x2 * x * (10.0 + x * (-15.0 + 6.0 * x)),
            30.0 * x2 * (1.0 - x) * (1.0 - x),
            60.0 * x * (1.0 - x) * (1.0 - 2.0 * x),
        )
    }
}

/// The weight w of a narrow source's exact part at p and its gradient and Hessian: 1 within
/// r/2 of the centre, 0 beyond r, a smootherstep of the distance between.
fn bump(center: [f64; 2], r: f64, p: [f64; 2]) -> Jet {
    let (dx, dy) = (p[0] - center[0], p[1] - center[1]);
    let dist = dx.hypot(dy);
    let rho = dist / r;
    if rho <= 0.5 {
        return Jet {
            f: 1.0,
            ..Jet::default()
        };
    }
    if rho >= 1.0 {
        return Jet::default();
    }
    let (s, s1, s2) = smootherstep(2.0 * rho - 1.0);
    // w = 1 − S(2ρ − 1): w' = −2 S', w'' = −4 S'' in ρ; ∇ρ = n / r, Hess ρ = (I − n nᵀ) / (r |d|).
    let (w1, w2) = (-2.0 * s1, -4.0 * s2);
    let n = [dx / dist, dy / dist];
    let g = [n[0] / r, n[1] / r];
    let k = 1.0 / (r * dist);
    Jet {
        f: 1.0 - s,
        grad: [w1 * g[0], w1 * g[1]],
        hess: [
            w2 * g[0] * g[0] + w1 * k * (1.0 - n[0] * n[0]),
            w2 * g[0] * g[1] - w1 * k * n[0] * n[1],
            w2 * g[1] * g[1] + w1 * k * (1.0 - n[1] * n[1]),
        ],
    }
}

/// The product of two jets (value, gradient, Hessian of f·w).
fn product(f: &Jet, w: &Jet) -> Jet {
    Jet {
        f: f.f * w.f,
        grad: [
            f.grad[0] * w.f + f.f * w.grad[0],
            f.grad[1] * w.f + f.f * w.grad[1],
        ],
        hess: [
            f.hess[0] * w.f + f.f * w.hess[0] + 2.0 * f.grad[0] * w.grad[0],
            f.hess[1] * w.f + f.f * w.hess[1] + f.grad[0] * w.grad[1] + f.grad[1] * w.grad[0],
            f.hess[2] * w.f + f.f * w.hess[2] + 2.0 * f.grad[1] * w.grad[1],
        ],
    }
}

impl FarField {
    /// The approximation of Σ `sources` over `domain` ([lo, hi]) with [`GRID`] nodes along its
    /// longer side. Costs one value of every source at every node (in parallel).
    pub fn build(sources: &[Source], domain: [[f64; 2]; 2]) -> Arc<FarField> {
        Self::build_with(sources, domain, GRID)
    }

    /// [`Self::build`] with `grid` nodes along the longer side.
    pub fn build_with(sources: &[Source], domain: [[f64; 2]; 2], grid: usize) -> Arc<FarField> {
        let [lo, hi] = domain;
        let side = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9);
        let h = side / (grid.max(8) - 1) as f64;
        let radius = NEAR_CELLS * h;
        let narrow: Vec<bool> = sources.iter().map(|s| width(s) < WIDE_CELLS * h).collect();
        let fine = Level::new(sources, &narrow, radius, domain, h);
        let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let half = [
            COARSE_SPAN * 0.5 * (hi[0] - lo[0]),
            COARSE_SPAN * 0.5 * (hi[1] - lo[1]),
        ];
        let outer = [
            [c[0] - half[0], c[1] - half[1]],
            [c[0] + half[0], c[1] + half[1]],
        ];
        let coarse = Level::new(sources, &narrow, radius, outer, COARSE_SPACING * h);
        let near: Vec<Source> = sources
            .iter()
            .zip(&narrow)
            .filter(|(_, &n)| n)
            .map(|(s, _)| s.clone())
            .collect();
        // Only a narrow source whose exact part reaches the coarse level's box needs a bucket.
        let reach = BAND_CELLS * COARSE_SPACING * h + radius;
        let bucket_origin = [outer[0][0] - reach, outer[0][1] - reach];
        let span = |w: f64| ((w + 2.0 * reach) / radius).ceil() as usize + 1;
        let (bnx, bny) = (span(2.0 * half[0]), span(2.0 * half[1]));
        let mut buckets = vec![Vec::new(); bnx * bny];
        for (k, s) in near.iter().enumerate() {
            let bi = ((s.center[0] - bucket_origin[0]) / radius).floor();
            let bj = ((s.center[1] - bucket_origin[1]) / radius).floor();
            if bi >= 0.0 && bj >= 0.0 && (bi as usize) < bnx && (bj as usize) < bny {
                buckets[bj as usize * bnx + bi as usize].push(k as u32);
            }
        }
        Arc::new(FarField {
            fine,
            coarse,
            near,
            radius,
            buckets,
            bucket_origin,
            bnx,
            bny,
            narrow,
        })
    }

    /// The fine grid's spacing h.
    pub fn spacing(&self) -> f64 {
        self.fine.h
    }

    /// How many sources are split (narrow) rather than wholly in the spline.
    pub fn narrow_count(&self) -> usize {
        self.near.len()
    }

    /// Calls `f` with every narrow source in the 3 × 3 buckets around p.
    #[inline]
    fn each_near(&self, p: [f64; 2], mut f: impl FnMut(&Source)) {
        let bi = ((p[0] - self.bucket_origin[0]) / self.radius).floor() as isize;
        let bj = ((p[1] - self.bucket_origin[1]) / self.radius).floor() as isize;
        for cj in bj - 1..=bj + 1 {
            for ci in bi - 1..=bi + 1 {
                if ci < 0 || cj < 0 || ci as usize >= self.bnx || cj as usize >= self.bny {
                    continue;
                }
                for &k in &self.buckets[cj as usize * self.bnx + ci as usize] {
                    f(&self.near[k as usize]);
                }
            }
        }
    }

    /// Σ of the narrow sources' exact parts fᵢ wᵢ at p.
    fn near_jet(&self, p: [f64; 2]) -> Jet {
        let mut j = Jet::default();
        if self.near.is_empty() {
            return j;
        }
        self.each_near(p, |s| {
            let w = bump(s.center, self.radius, p);
            if w.f != 0.0 {
                j += product(&s.jet(p), &w);
            }
        });
        j
    }

    /// Σ of the narrow sources' exact parts fᵢ wᵢ at p (the value only).
    fn near_value(&self, p: [f64; 2]) -> f64 {
        if self.near.is_empty() {
            return 0.0;
        }
        let mut f = 0.0;
        self.each_near(p, |s| {
            let w = bump(s.center, self.radius, p).f;
            if w != 0.0 {
                f += s.value(p) * w;
            }
        });
        f
    }

    /// The approximate jet of Σ `sources` (the ones it was built from) at p: the fine level
    /// blended into the coarse one, the coarse one into the exact field.
    pub fn jet(&self, sources: &[Source], p: [f64; 2]) -> Jet {
        if !self.coarse.covers(p) {
            return exact_jet(sources, p);
        }
        let near = self.near_jet(p);
        let with_near = |mut a: Jet| {
            a += near;
            a
        };
        let fine = self.fine.covers(p).then(|| self.fine.blend(p));
        if fine.is_some_and(|b| b.f == 1.0) {
            return with_near(self.fine.jet(p));
        }
        let mut out = with_near(self.coarse.jet(p));
        let beta = self.coarse.blend(p);
        if beta.f != 1.0 {
            out = blend(&exact_jet(sources, p), &out, &beta);
        }
        if let Some(beta) = fine {
            out = blend(&out, &with_near(self.fine.jet(p)), &beta);
        }
        out
    }

    /// The approximate value of Σ `sources` at p ([`Self::jet`]'s `f`).
    pub fn value(&self, sources: &[Source], p: [f64; 2]) -> f64 {
        if !self.coarse.covers(p) {
            return sources.iter().map(|s| s.value(p)).sum();
        }
        if self.fine.covers(p) && self.fine.blend(p).f == 1.0 {
            return self.fine.value(p) + self.near_value(p);
        }
        // The bands: rare (trial paths of Newton); the jet's code path keeps them equal.
        self.jet(sources, p).f
    }

    /// An a-priori bound of |f_approx − f| at p within the domain, for the wide sources (the
    /// narrow ones' far parts are not covered: their error is measured, docs/math.md):
    /// (1 + 5/3) K h⁴ Σᵢ Dᵢ, Dᵢ a bound of |∂⁴fᵢ/∂x⁴| and |∂⁴fᵢ/∂y⁴| over the square p ± 3h
    /// that the spline's value at p depends on.
    pub fn error_bound(&self, sources: &[Source], p: [f64; 2]) -> f64 {
        let reach = 3.0 * self.fine.h;
        let d4: f64 = sources
            .iter()
            .zip(&self.narrow)
            .filter(|(_, &n)| !n)
            .map(|(s, _)| {
                // Least q over the square: q ≥ min(c, d) |p − centre|².
                let dx = ((p[0] - s.center[0]).abs() - reach).max(0.0);
                let dy = ((p[1] - s.center[1]).abs() - reach).max(0.0);
                fourth_derivative_bound(s, s.c.min(s.d) * (dx * dx + dy * dy))
            })
            .sum();
        (1.0 + 5.0 / 3.0) * PEANO_K0 * self.fine.h.powi(4) * d4
    }
}

/// A bound of every directional fourth derivative of a source where its q ≥ `q_min`: along a
/// unit direction f(t) is g(α s² + β) with α ≤ max(c, d) and α s² + β = q. Rational:
/// (a/B) φ(σ), φ = 1/(1 + σ²), |φ⁗| ≤ 120/(1 + σ²)³, so |f⁗| ≤ 120 a α² / (b + q)³. Gaussian:
/// a α² e^{−q/2} |He₄(σ)| with |He₄(σ)| ≤ (σ² + 3)² ≤ (q + 3)², whose product with e^{−q/2}
/// falls for q ≥ 1.
pub fn fourth_derivative_bound(s: &Source, q_min: f64) -> f64 {
    let k = s.c.max(s.d);
    match s.shape {
        Shape::Rational => 120.0 * s.a.abs() * k * k / (s.b + q_min).powi(3),
        Shape::Gaussian => {
            let q = q_min.max(1.0);
            s.a.abs() * k * k * (q + 3.0).powi(2) * (-0.5 * q).exp()
        }
    }
}

/// Σ of every source's jet at p.
pub(super) fn exact_jet(sources: &[Source], p: [f64; 2]) -> Jet {
    let mut j = Jet::default();
    for s in sources {
        j += s.jet(p);
    }
    j
}

/// β A + (1 − β) E = E + β (A − E), as jets.
fn blend(e: &Jet, a: &Jet, beta: &Jet) -> Jet {
    let mut d = *a;
    sub(&mut d, e);
    let mut out = *e;
    out += product(&d, beta);
    out
}

fn sub(j: &mut Jet, k: &Jet) {
    j.f -= k.f;
    j.grad[0] -= k.grad[0];
    j.grad[1] -= k.grad[1];
    j.hess[0] -= k.hess[0];
    j.hess[1] -= k.hess[1];
    j.hess[2] -= k.hess[2];
}

#[cfg(test)]
pub(crate) mod tests;
