//! The hazard field f(x, y) of paper §1: a sum of independent sources, each rational
//! (eq. 1.1 with rotation) or Gaussian, with analytic gradient and Hessian.
//!
//! The planner needs the gradient for the costate equations (3.5) and the Hessian for their
//! variational equations (Newton's Jacobian), so all three come from one pass.

use std::sync::Arc;

use serde::Deserialize;

pub mod far;
pub mod level_set;
pub mod raster;

pub use far::{FarField, FarFieldMode};
pub use raster::{Outside, RiskMap};

/// The radial profile of a source: f = g(q), q = c u² + d v².
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    /// g(q) = a / (b + q): paper eq. (1.1), physically realistic decay.
    #[default]
    Rational,
    /// g(q) = a exp(−q / 2): the Gaussian threat of paper ref. [3].
    Gaussian,
}

/// One hazard source (or terrain bump): f = g(q), q = (p − centre)ᵀ Rᵀ K R (p − centre).
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Centre (map units).
    pub center: [f64; 2],
    /// Intensity a.
    pub a: f64,
    /// Offset b (> 0 for the rational shape: no singularity at the centre).
    pub b: f64,
    /// Inverse squared width along u.
    pub c: f64,
    /// Inverse squared width along v.
    pub d: f64,
    /// Rotation φ of the (u, v) axes, radians.
    pub rotation: f64,
    /// Radial profile.
    pub shape: Shape,
    // Derived: R = [[cos, sin], [-sin, cos]], M = Hess q = 2 Rᵀ K R (symmetric); `aligned`
    // when R is the identity (no rotation: the usual radar site), so `quad` skips it.
    cos: f64,
    sin: f64,
    m: [f64; 3],
    aligned: bool,
}

/// Value, gradient and Hessian [∂xx, ∂xy, ∂yy] of a field at a point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Jet {
    /// f
    pub f: f64,
    /// ∇f
    pub grad: [f64; 2],
    /// Hessian, symmetric: [f_xx, f_xy, f_yy].
    pub hess: [f64; 3],
}

impl std::ops::AddAssign for Jet {
    /// The jet of a sum of fields is the sum of their jets.
    fn add_assign(&mut self, k: Jet) {
        self.f += k.f;
        self.grad[0] += k.grad[0];
        self.grad[1] += k.grad[1];
        self.hess[0] += k.hess[0];
        self.hess[1] += k.hess[1];
        self.hess[2] += k.hess[2];
    }
}

impl Source {
    /// A source with the paper's parameters; `rotation_deg` in degrees.
    pub fn new(
        center: [f64; 2],
        a: f64,
        b: f64,
        c: f64,
        d: f64,
        rotation_deg: f64,
        shape: Shape,
    ) -> Self {
        let rotation = rotation_deg.to_radians();
        let (sin, cos) = rotation.sin_cos();
        // M = 2 Rᵀ K R with R = [[cos, sin], [-sin, cos]].
        let m = [
            2.0 * (c * cos * cos + d * sin * sin),
            2.0 * (c - d) * cos * sin,
            2.0 * (c * sin * sin + d * cos * cos),
        ];
        Source {
            center,
            a,
            b,
            c,
            d,
            rotation,
            shape,
            cos,
            sin,
            m,
            aligned: sin == 0.0 && cos == 1.0,
        }
    }

    /// q and its gradient at p.
    #[inline]
    fn quad(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let (dx, dy) = (p[0] - self.center[0], p[1] - self.center[1]);
        if self.aligned {
            // R = I: the same values as the rotation below computes with cos = 1, sin = 0.
            let (ku, kv) = (2.0 * self.c * dx, 2.0 * self.d * dy);
            return (self.c * dx * dx + self.d * dy * dy, [ku, kv]);
        }
        let u = self.cos * dx + self.sin * dy;
        let v = -self.sin * dx + self.cos * dy;
        let q = self.c * u * u + self.d * v * v;
        // ∇q = 2 Rᵀ K (u, v)
        let (ku, kv) = (2.0 * self.c * u, 2.0 * self.d * v);
        (
            q,
            [self.cos * ku - self.sin * kv, self.sin * ku + self.cos * kv],
        )
    }

    /// g(q), g'(q), g''(q).
    #[inline]
    fn profile(&self, q: f64) -> (f64, f64, f64) {
        match self.shape {
            Shape::Rational => {
                let r = 1.0 / (self.b + q);
                let g = self.a * r;
                (g, -g * r, 2.0 * g * r * r)
            }
            Shape::Gaussian => {
                let g = self.a * (-0.5 * q).exp();
                (g, -0.5 * g, 0.25 * g)
            }
        }
    }

    /// f at p.
    #[inline]
    pub fn value(&self, p: [f64; 2]) -> f64 {
        self.profile(self.quad(p).0).0
    }

    /// f and ∇f at p, equal to [`Source::jet`]'s: all the state equations need.
    #[inline(always)]
    pub fn gradient(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let (q, gq) = self.quad(p);
        let (g, g1, _) = self.profile(q);
        (g, [times(g1, gq[0]), times(g1, gq[1])])
    }

    /// f, ∇f and the Hessian at p.
    #[inline(always)]
    pub fn jet(&self, p: [f64; 2]) -> Jet {
        let (q, gq) = self.quad(p);
        let (g, g1, g2) = self.profile(q);
        if g1 != 0.0 && g2 != 0.0 && gq[0].is_finite() && gq[1].is_finite() {
            // The usual case, products as they are (the guarded form below gives the same).
            let (h0, h1) = (g2 * gq[0], g2 * gq[1]);
            return Jet {
                f: g,
                grad: [g1 * gq[0], g1 * gq[1]],
                hess: [
                    h0 * gq[0] + g1 * self.m[0],
                    h0 * gq[1] + g1 * self.m[1],
                    h1 * gq[1] + g1 * self.m[2],
                ],
            };
        }
        // Far from a narrow source g' and g'' underflow to 0 while ∇q (or q) overflows; the
        // products vanish there, where 0 · ∞ would make them NaN.
        Jet {
            f: g,
            grad: [times(g1, gq[0]), times(g1, gq[1])],
            hess: [
                times(times(g2, gq[0]), gq[0]) + times(g1, self.m[0]),
                times(times(g2, gq[0]), gq[1]) + times(g1, self.m[1]),
                times(times(g2, gq[1]), gq[1]) + times(g1, self.m[2]),
            ],
        }
    }
}

/// g · x, taken as 0 where the profile's derivative g has underflowed to 0 (x may then be
/// infinite, and 0 · ∞ would be NaN).
#[inline(always)]
fn times(g: f64, x: f64) -> f64 {
    if g == 0.0 {
        0.0
    } else {
        g * x
    }
}

/// The total hazard rate f = Σ fᵢ (paper §1.1: independent sources), sources and raster maps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Field {
    /// The sources.
    pub sources: Vec<Source>,
    /// Raster risk maps (`[[risk_map]]`), each a C² spline added to the sources.
    pub maps: Vec<RiskMap>,
    /// When set, `value` and `jet` come from this approximation of Σ `sources` ([`far`]);
    /// the integrals stay exact.
    far: Option<Arc<FarField>>,
}

impl Field {
    /// A field of the given sources, evaluated exactly.
    pub fn new(sources: Vec<Source>) -> Self {
        Field {
            sources,
            maps: Vec::new(),
            far: None,
        }
    }

    /// A field of the given sources and raster risk maps.
    pub fn with_maps(sources: Vec<Source>, maps: Vec<RiskMap>) -> Self {
        Field {
            maps,
            ..Field::new(sources)
        }
    }

    /// The same field with the sources' `value` and `jet` approximated over `domain`
    /// ([lo, hi]) by [`FarField`] (the maps are evaluated as they are: O(1) each);
    /// `segment_integral` and `path_integral` stay exact.
    pub fn approximated(&self, domain: [[f64; 2]; 2]) -> Self {
        Field {
            sources: self.sources.clone(),
            maps: self.maps.clone(),
            far: Some(FarField::build(&self.sources, domain)),
        }
    }

    /// The same field evaluated exactly everywhere.
    pub fn exact(&self) -> Self {
        Field::with_maps(self.sources.clone(), self.maps.clone())
    }

    /// The approximation `value` and `jet` use, if any.
    pub fn far_field(&self) -> Option<&FarField> {
        self.far.as_deref()
    }

    /// f at p, exactly (Σ over every source, and the maps) even when approximated.
    #[inline]
    pub fn exact_value(&self, p: [f64; 2]) -> f64 {
        self.sources.iter().map(|s| s.value(p)).sum::<f64>() + self.maps_value(p)
    }

    /// Σ of the raster maps at p.
    #[inline]
    fn maps_value(&self, p: [f64; 2]) -> f64 {
        self.maps.iter().map(|m| m.value(p)).sum::<f64>()
    }

    /// f, ∇f and the Hessian at p of the sources (approximated when asked for).
    #[inline]
    fn sources_jet(&self, p: [f64; 2]) -> Jet {
        match &self.far {
            Some(far) => far.jet(&self.sources, p),
            None => far::exact_jet(&self.sources, p),
        }
    }

    /// Whether there is no hazard at all (f ≡ 0).
    pub fn is_empty(&self) -> bool {
        self.sources.is_empty() && self.maps.is_empty()
    }

    /// f at p (through the approximation when the field has one).
    #[inline]
    pub fn value(&self, p: [f64; 2]) -> f64 {
        match &self.far {
            Some(far) => far.value(&self.sources, p) + self.maps_value(p),
            None => self.exact_value(p),
        }
    }

    /// f, ∇f and the Hessian at p (through the approximation when the field has one).
    #[inline]
    pub fn jet(&self, p: [f64; 2]) -> Jet {
        let mut j = self.sources_jet(p);
        for m in &self.maps {
            j += m.jet(p);
        }
        j
    }

    /// f and ∇f at p, equal to [`Field::jet`]'s, without the Hessian where that saves work (point
    /// sources evaluated exactly): what the state equations need when their variational
    /// equations are not integrated.
    #[inline]
    pub fn gradient(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        if self.far.is_some() || !self.maps.is_empty() {
            let j = self.jet(p);
            return (j.f, j.grad);
        }
        let (mut f, mut grad) = (0.0, [0.0; 2]);
        for s in &self.sources {
            let (fs, gs) = s.gradient(p);
            f += fs;
            grad[0] += gs[0];
            grad[1] += gs[1];
        }
        (f, grad)
    }

    /// ∫ f dℓ along the segment p → q, by adaptive Simpson to a relative tolerance of about
    /// 1e-10, so that the result does not depend on how a path is cut into segments. Always
    /// with the exact field: this is the figure mavplan reports.
    pub fn segment_integral(&self, p: [f64; 2], q: [f64; 2]) -> f64 {
        let len = (q[0] - p[0]).hypot(q[1] - p[1]);
        if len == 0.0 {
            return 0.0;
        }
        let at = |t: f64| self.exact_value([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        let (fa, fm, fb) = (at(0.0), at(0.5), at(1.0));
        let whole = (fa + 4.0 * fm + fb) / 6.0;
        let scale = whole.abs().max(1e-300);
        len * simpson(&at, 0.0, 1.0, fa, fm, fb, whole, 1e-11 * scale, 40)
    }

    /// ∫ f dℓ along a polyline.
    pub fn path_integral(&self, pts: &[[f64; 2]]) -> f64 {
        pts.windows(2)
            .map(|w| self.segment_integral(w[0], w[1]))
            .sum()
    }
}

#[allow(clippy::too_many_arguments)]
fn simpson(
    f: &dyn Fn(f64) -> f64,
    a: f64,
    b: f64,
    fa: f64,
    fm: f64,
    fb: f64,
    whole: f64,
    tol: f64,
    depth: u32,
) -> f64 {
    let m = 0.5 * (a + b);
    let (lm, rm) = (f(0.5 * (a + m)), f(0.5 * (m + b)));
    let h = b - a;
    let left = h / 12.0 * (fa + 4.0 * lm + fm);
    let right = h / 12.0 * (fm + 4.0 * rm + fb);
    let delta = left + right - whole;
    if !delta.is_finite() {
        // The field overflowed here (or is NaN): no subdivision can bring the error down, and
        // recursing to the full depth would take 2⁴⁰ steps.
        left + right
    } else if depth == 0 || delta.abs() <= 15.0 * tol {
        left + right + delta / 15.0
    } else {
        simpson(f, a, m, fa, lm, fm, left, tol / 2.0, depth - 1)
            + simpson(f, m, b, fm, rm, fb, right, tol / 2.0, depth - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_field() -> Field {
        Field::new(vec![
            Source::new([-1.3, -1.3], 4.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
            Source::new([0.6, 0.1], 1.0, 0.5, 1.0, 2.5, 30.0, Shape::Rational),
            Source::new([1.9, 1.6], 2.0, 1.0, 0.7, 0.3, -65.0, Shape::Gaussian),
        ])
    }

    #[test]
    fn gradient_and_hessian_match_central_differences() {
        let field = sample_field();
        let h = 1e-5;
        for &p in &[
            [0.0, 0.0],
            [-1.0, -2.0],
            [2.2, 1.1],
            [0.61, 0.12],
            [-4.0, 3.0],
        ] {
            let j = field.jet(p);
            let fd_gx = (field.value([p[0] + h, p[1]]) - field.value([p[0] - h, p[1]])) / (2.0 * h);
            let fd_gy = (field.value([p[0], p[1] + h]) - field.value([p[0], p[1] - h])) / (2.0 * h);
            let gx = |q: [f64; 2]| field.jet(q).grad;
            let fxx = (gx([p[0] + h, p[1]])[0] - gx([p[0] - h, p[1]])[0]) / (2.0 * h);
            let fxy = (gx([p[0], p[1] + h])[0] - gx([p[0], p[1] - h])[0]) / (2.0 * h);
            let fyx = (gx([p[0] + h, p[1]])[1] - gx([p[0] - h, p[1]])[1]) / (2.0 * h);
            let fyy = (gx([p[0], p[1] + h])[1] - gx([p[0], p[1] - h])[1]) / (2.0 * h);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1e-3);
            assert!(
                close(j.grad[0], fd_gx) && close(j.grad[1], fd_gy),
                "grad at {p:?}: {:?} vs {fd_gx} {fd_gy}",
                j.grad
            );
            assert!(
                close(j.hess[0], fxx) && close(j.hess[2], fyy),
                "hess at {p:?}"
            );
            assert!(
                close(j.hess[1], fxy) && close(j.hess[1], fyx),
                "hess xy at {p:?}"
            );
        }
    }

    #[test]
    fn paper_equation_2_2_at_a_hazard_centre() {
        // f(-1.3, -1.3) = 4/1 + 2/(1 + 3.2² + 2.9²) + 1/(1 + 1.7² + 1.4²) + 1/(0.5 + 1.4² + 1.9²)
        let field = Field::new(vec![
            Source::new([-1.3, -1.3], 4.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
            Source::new([1.9, 1.6], 2.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
            Source::new([0.4, 0.1], 1.0, 1.0, 1.0, 1.0, 0.0, Shape::Rational),
            Source::new([0.6, 0.1], 1.0, 0.5, 1.0, 1.0, 0.0, Shape::Rational),
        ]);
        let expect = 4.0
            + 2.0 / (1.0 + 3.2f64.powi(2) + 2.9f64.powi(2))
            + 1.0 / (1.0 + 1.7f64.powi(2) + 1.4f64.powi(2))
            + 1.0 / (0.5 + 1.9f64.powi(2) + 1.4f64.powi(2));
        assert!((field.value([-1.3, -1.3]) - expect).abs() < 1e-12);
    }

    #[test]
    fn an_unrotated_source_skips_the_rotation_and_gets_the_same_bits() {
        // `quad` takes a short cut where R = I; through the rotation it must give the same
        // value, gradient and Hessian to the last bit, near the centre and far from it.
        for shape in [Shape::Rational, Shape::Gaussian] {
            let aligned = Source::new([0.6, 0.1], 1.5, 0.5, 1.0, 2.5, 0.0, shape);
            assert!(aligned.aligned);
            let rotated = Source {
                aligned: false,
                ..aligned.clone()
            };
            let mut state = 11u64;
            for k in 0..20_000 {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let scale = [1e-3, 1.0, 30.0][k % 3];
                let x = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale;
                let y = ((state >> 32) as f64 / (1u64 << 32) as f64 - 0.5) * scale;
                let p = [0.6 + x, 0.1 + y];
                let (a, b) = (aligned.jet(p), rotated.jet(p));
                let bits = |j: Jet| {
                    [j.f, j.grad[0], j.grad[1], j.hess[0], j.hess[1], j.hess[2]].map(f64::to_bits)
                };
                assert_eq!(bits(a), bits(b), "{shape:?} at {p:?}");
                assert_eq!(aligned.gradient(p), rotated.gradient(p));
            }
        }
        assert!(!Source::new([0.0; 2], 1.0, 1.0, 1.0, 1.0, 30.0, Shape::Rational).aligned);
    }

    #[test]
    fn rotation_turns_the_axes() {
        // c along u, rotated by 90°: u points north, so the narrow axis is y.
        let s = Source::new([0.0, 0.0], 1.0, 1.0, 4.0, 1.0, 90.0, Shape::Rational);
        assert!((s.value([0.0, 1.0]) - 1.0 / 5.0).abs() < 1e-12);
        assert!((s.value([1.0, 0.0]) - 1.0 / 2.0).abs() < 1e-12);
    }

    #[test]
    fn path_integral_does_not_depend_on_sampling() {
        let field = sample_field();
        let (a, b) = ([-3.0, -4.0], [3.0, 3.0]);
        let coarse = field.path_integral(&[a, b]);
        let fine: Vec<[f64; 2]> = (0..=997)
            .map(|i| {
                let t = i as f64 / 997.0;
                [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            })
            .collect();
        let fine = field.path_integral(&fine);
        assert!((coarse - fine).abs() <= 1e-6 * coarse, "{coarse} vs {fine}");
        // And against an independent composite Simpson with 20 000 panels.
        let n = 20_000;
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let mut s = 0.0;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * field.value([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
        let reference = s * len / (3.0 * n as f64);
        assert!((coarse - reference).abs() <= 1e-9 * reference);
    }

    #[test]
    fn the_gradient_is_the_jets_to_the_last_bit() {
        // The state equations integrate with `gradient` and the variational ones with `jet`:
        // the two must trace the same flow, so they agree exactly, near the sources and far
        // out where a narrow source's derivatives underflow.
        let mut field = sample_field();
        field.sources.push(Source::new(
            [2.0, -1.0],
            3.0,
            1.0,
            400.0,
            900.0,
            15.0,
            Shape::Gaussian,
        ));
        for i in 0..2000 {
            let t = i as f64 * 0.37;
            let r = if i % 2 == 0 {
                0.05 * i as f64
            } else {
                1e3 * i as f64
            };
            let p = [r * t.cos(), r * t.sin()];
            let (f, g) = field.gradient(p);
            let j = field.jet(p);
            assert_eq!(
                (f.to_bits(), g[0].to_bits(), g[1].to_bits()),
                (j.f.to_bits(), j.grad[0].to_bits(), j.grad[1].to_bits()),
                "at {p:?}"
            );
        }
    }
}
