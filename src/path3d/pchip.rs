//! Monotone piecewise-cubic Hermite interpolation (PCHIP) of altitude against horizontal distance.
//!
//! Why PCHIP and not the paper's single Lagrange polynomial (§4.4): a polynomial through
//! thousands of profile points rings (Runge), dipping below the clearance envelope between its
//! nodes. PCHIP (Fritsch & Carlson 1980, with the weighted harmonic-mean node slopes of
//! Fritsch & Butland 1984 that SciPy's `PchipInterpolator` uses) is C¹, reproduces the data at
//! the nodes and is monotone on every interval, so between two nodes it never leaves the range
//! of their two altitudes: no overshoot above a crest, no dip into a valley.

/// A C¹ monotone cubic through (x[k], y[k]), x strictly increasing.
#[derive(Debug, Clone, PartialEq)]
pub struct Pchip {
    x: Vec<f64>,
    y: Vec<f64>,
    /// dy/dx at every node.
    d: Vec<f64>,
}

/// 5-point Gauss–Legendre nodes on [0, 1] and their weights (exact for degree-9 polynomials).
const GAUSS5: [(f64, f64); 5] = [
    (0.046_910_077_030_668, 0.118_463_442_528_094_5),
    (0.230_765_344_947_158_5, 0.239_314_335_249_683_2),
    (0.5, 0.284_444_444_444_444_4),
    (0.769_234_655_052_841_5, 0.239_314_335_249_683_2),
    (0.953_089_922_969_332, 0.118_463_442_528_094_5),
];

impl Pchip {
    /// The interpolant of the nodes; `x` must be strictly increasing and as long as `y`
    /// (at least two nodes).
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Self {
        assert!(
            x.len() == y.len() && x.len() >= 2,
            "PCHIP needs two or more nodes"
        );
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let delta: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
        let mut d = vec![0.0; n];
        if n == 2 {
            d[0] = delta[0];
            d[1] = delta[0];
        } else {
            for k in 1..n - 1 {
                let (a, b) = (delta[k - 1], delta[k]);
                // A local extremum or a flat side: slope 0 keeps both intervals monotone.
                if a * b > 0.0 {
                    let w1 = 2.0 * h[k] + h[k - 1];
                    let w2 = h[k] + 2.0 * h[k - 1];
                    d[k] = (w1 + w2) / (w1 / a + w2 / b);
                }
            }
            d[0] = end_slope(h[0], h[1], delta[0], delta[1]);
            d[n - 1] = end_slope(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
        }
        Pchip { x, y, d }
    }

    /// The nodes' abscissae.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The slope dy/dx at every node.
    pub fn slopes(&self) -> &[f64] {
        &self.d
    }

    /// The interval k with x[k] ≤ x ≤ x[k + 1] (clamped to the ends).
    pub fn interval(&self, x: f64) -> usize {
        let n = self.x.len();
        match self.x.partition_point(|&xk| xk <= x) {
            0 => 0,
            i if i >= n => n - 2,
            i => i - 1,
        }
    }

    /// Value and slope at `x` (extrapolating the end cubics outside the nodes).
    pub fn eval(&self, x: f64) -> (f64, f64) {
        self.eval_in(self.interval(x), x)
    }

    /// Value and slope at `x` on the cubic of interval `k`.
    pub fn eval_in(&self, k: usize, x: f64) -> (f64, f64) {
        let h = self.x[k + 1] - self.x[k];
        let t = (x - self.x[k]) / h;
        let (y0, y1, m0, m1) = (self.y[k], self.y[k + 1], h * self.d[k], h * self.d[k + 1]);
        let (t2, t3) = (t * t, t * t * t);
        let y = (2.0 * t3 - 3.0 * t2 + 1.0) * y0
            + (t3 - 2.0 * t2 + t) * m0
            + (-2.0 * t3 + 3.0 * t2) * y1
            + (t3 - t2) * m1;
        (y, self.slope_coeffs(k).eval(t))
    }

    /// dy/dx on interval k as a quadratic in the local parameter t ∈ [0, 1].
    fn slope_coeffs(&self, k: usize) -> Quadratic {
        let h = self.x[k + 1] - self.x[k];
        let (y0, y1, m0, m1) = (self.y[k], self.y[k + 1], h * self.d[k], h * self.d[k + 1]);
        Quadratic {
            a: (6.0 * (y0 - y1) + 3.0 * (m0 + m1)) / h,
            b: (6.0 * (y1 - y0) - 4.0 * m0 - 2.0 * m1) / h,
            c: m0 / h,
        }
    }

    /// The largest |dy/dx| on interval k, exactly (the slope is a quadratic in t).
    pub fn max_abs_slope_in(&self, k: usize) -> f64 {
        let q = self.slope_coeffs(k);
        let mut m = q.eval(0.0).abs().max(q.eval(1.0).abs());
        if q.a != 0.0 {
            let t = -q.b / (2.0 * q.a);
            if t > 0.0 && t < 1.0 {
                m = m.max(q.eval(t).abs());
            }
        }
        m
    }

    /// The arc length ∫ √(1 + y′²) dx over interval k from x[k] to `x` (Gauss–Legendre on the
    /// smooth integrand: error far below a millimetre for the slopes a flight path has).
    pub fn arc_in(&self, k: usize, x: f64) -> f64 {
        let h = self.x[k + 1] - self.x[k];
        let tau = (x - self.x[k]) / h;
        let q = self.slope_coeffs(k);
        let sum: f64 = GAUSS5
            .iter()
            .map(|&(g, w)| w * (1.0 + q.eval(g * tau).powi(2)).sqrt())
            .sum();
        sum * tau * h
    }
}

/// a t² + b t + c.
#[derive(Debug, Clone, Copy)]
struct Quadratic {
    a: f64,
    b: f64,
    c: f64,
}

impl Quadratic {
    fn eval(self, t: f64) -> f64 {
        (self.a * t + self.b) * t + self.c
    }
}

/// The one-sided three-point end slope, limited so that the end interval stays monotone
/// (SciPy's `_edge_case`).
fn end_slope(h0: f64, h1: f64, delta0: f64, delta1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * delta0 - h0 * delta1) / (h0 + h1);
    if d.signum() != delta0.signum() || delta0 == 0.0 {
        0.0
    } else if delta0.signum() != delta1.signum() && d.abs() > 3.0 * delta0.abs() {
        3.0 * delta0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_nodes_and_lines() {
        let x: Vec<f64> = (0..8)
            .map(|k| k as f64 * 1.5 + (k * k) as f64 * 0.1)
            .collect();
        let y: Vec<f64> = x.iter().map(|&x| 3.0 - 0.25 * x).collect();
        let p = Pchip::new(x.clone(), y.clone());
        for (xk, yk) in x.iter().zip(&y) {
            assert!((p.eval(*xk).0 - yk).abs() < 1e-12);
        }
        // A straight line is reproduced exactly, slope included.
        for i in 0..100 {
            let xi = i as f64 * 0.1;
            let (v, s) = p.eval(xi);
            assert!((v - (3.0 - 0.25 * xi)).abs() < 1e-12 && (s + 0.25).abs() < 1e-12);
        }
    }

    #[test]
    fn never_leaves_the_range_of_an_interval() {
        // A step and a spike: a cubic spline would ring on both.
        let x: Vec<f64> = (0..20).map(|k| k as f64).collect();
        let y: Vec<f64> = (0..20)
            .map(|k| match k {
                0..=6 => 0.0,
                7..=12 => 10.0,
                13 => 30.0,
                _ => 2.0,
            })
            .collect();
        let p = Pchip::new(x.clone(), y.clone());
        for k in 0..19 {
            let (lo, hi) = (y[k].min(y[k + 1]), y[k].max(y[k + 1]));
            let mut prev = y[k];
            for j in 0..=200 {
                let xi = x[k] + j as f64 / 200.0;
                let v = p.eval_in(k, xi).0;
                assert!(v >= lo - 1e-12 && v <= hi + 1e-12, "interval {k}: {v}");
                // Monotone within the interval, in the direction of the data.
                assert!((v - prev) * (y[k + 1] - y[k]) >= -1e-12);
                prev = v;
            }
        }
    }

    #[test]
    fn slope_is_continuous_and_exact_max_matches_sampling() {
        let x: Vec<f64> = (0..30).map(|k| k as f64 * 2.0).collect();
        let y: Vec<f64> = x.iter().map(|&x| (x / 7.0).sin() * 20.0).collect();
        let p = Pchip::new(x.clone(), y);
        for (k, &xk) in x.iter().enumerate().take(29).skip(1) {
            let left = p.eval_in(k - 1, xk).1;
            let right = p.eval_in(k, xk).1;
            assert!((left - right).abs() < 1e-12, "C1 at node {k}");
        }
        for (k, &xk) in x.iter().enumerate().take(29) {
            let sampled = (0..=1000)
                .map(|j| p.eval_in(k, xk + 2.0 * j as f64 / 1000.0).1.abs())
                .fold(0.0, f64::max);
            let exact = p.max_abs_slope_in(k);
            assert!(exact >= sampled - 1e-12 && exact - sampled < 1e-5);
        }
    }

    #[test]
    fn arc_length_matches_fine_chords() {
        let x: Vec<f64> = (0..10).map(|k| k as f64 * 3.0).collect();
        let y: Vec<f64> = x.iter().map(|&x| 0.02 * x * x).collect();
        let p = Pchip::new(x, y);
        for k in 0..9 {
            let n = 20_000;
            let mut chords = 0.0;
            let mut prev = p.eval_in(k, 3.0 * k as f64).0;
            for j in 1..=n {
                let xi = 3.0 * k as f64 + 3.0 * j as f64 / n as f64;
                let v = p.eval_in(k, xi).0;
                chords += (3.0 / n as f64).hypot(v - prev);
                prev = v;
            }
            let arc = p.arc_in(k, 3.0 * (k + 1) as f64);
            assert!((arc - chords).abs() < 1e-7, "{arc} vs {chords}");
        }
    }
}
