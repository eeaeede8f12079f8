//! Raster risk maps (`[[risk_map]]`): a hazard rate given cell by cell (people per km², say),
//! turned into a C² field of the map so that the planner's costate and variational equations
//! (which need ∇f and the Hessian) hold across it.
//!
//! The field is the cubic B-spline whose coefficients are the (optionally Gaussian-smoothed,
//! scaled) cells: f(u, v) = Σᵢⱼ cᵢⱼ B₃(u − j) B₃(v − i), with (u, v) the fractional column and
//! row. This is the approximating, not the interpolating, spline: its basis functions are
//! non-negative and sum to one, so f is a local weighted mean of the cells: never negative,
//! never above the largest cell, no ringing beside a town's edge (an interpolating spline
//! undershoots below zero next to a step). At a cell centre f = (c₋ + 4c + c₊)/6 along each
//! axis: it differs from the cell by at most 5/9 of the largest difference to its eight
//! neighbours, and by h²/6 ∇²c + O(h⁴) where the raster is smooth.
//!
//! Beyond the raster the coefficients continue by the `outside` rule: `Edge` repeats the
//! outermost coefficient (f is constant along the normal from one cell past the outer
//! samples), `Zero` continues with zeros (f tapers along the B-spline to exactly 0 two cells
//! past the outermost, padded, coefficient). Any coefficient sequence gives a C² spline, so
//! both rules keep f C² everywhere.
//!
//! The raster's lattice is regular in latitude and longitude, which the tangent-plane map bends
//! slightly; (u, v) is a cubic polynomial of the map point ([`IndexMap`], fitted to the exact
//! conversion by the mission-file check), so the composition is C² with analytic derivatives,
//! and evaluation is O(1): two polynomials and 4 × 4 coefficients.

use serde::Deserialize;

use super::Jet;

/// How points outside a raster count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outside {
    /// The nearest edge value, continued outward: leaving the raster gains nothing unless its
    /// edge is itself low (the default, so that the planner does not take the raster's extent
    /// for a safe region).
    #[default]
    Edge,
    /// Zero rate, reached by a smooth taper over two cells past the edge.
    Zero,
}

/// The cubic polynomial from a map point to a raster's fractional column u and row v.
#[derive(Debug, Clone, PartialEq)]
pub struct IndexMap {
    /// Expansion point (map units).
    centre: [f64; 2],
    /// Coefficients of u and v on 1, x, y, x², xy, y², x³, x²y, xy², y³ (x, y from `centre`).
    u: [f64; 10],
    v: [f64; 10],
}

/// A polynomial's value, gradient and Hessian [xx, xy, yy].
type Poly2 = (f64, [f64; 2], [f64; 3]);

impl IndexMap {
    /// The affine map of a raster aligned with the map: cell (0, 0) at `north_west`, columns
    /// `spacing[0]` apart going east, rows `spacing[1]` apart going south.
    pub fn aligned(north_west: [f64; 2], spacing: [f64; 2]) -> Self {
        let mut u = [0.0; 10];
        let mut v = [0.0; 10];
        u[1] = 1.0 / spacing[0];
        v[2] = -1.0 / spacing[1];
        IndexMap {
            centre: north_west,
            u,
            v,
        }
    }

    /// A least-squares fit of `index` (map point → (u, v)) over `bbox` = [[x0, y0], [x1, y1]],
    /// with its largest error in cells over the box.
    pub fn fit(bbox: [[f64; 2]; 2], index: impl Fn([f64; 2]) -> [f64; 2]) -> (Self, f64) {
        let centre = [
            0.5 * (bbox[0][0] + bbox[1][0]),
            0.5 * (bbox[0][1] + bbox[1][1]),
        ];
        let half = 0.5 * (bbox[1][0] - bbox[0][0]).max(bbox[1][1] - bbox[0][1]);
        let at = |n: usize, i: usize, lo: f64, hi: f64| lo + (hi - lo) * i as f64 / n as f64;
        // Normal equations in coordinates scaled to [-1, 1], where the monomials are well
        // conditioned.
        let (mut ata, mut atu, mut atv) = ([[0.0; 10]; 10], [0.0; 10], [0.0; 10]);
        let n = 12;
        for i in 0..=n {
            for j in 0..=n {
                let p = [
                    at(n, i, bbox[0][0], bbox[1][0]),
                    at(n, j, bbox[0][1], bbox[1][1]),
                ];
                let m = monomials([(p[0] - centre[0]) / half, (p[1] - centre[1]) / half]);
                let [u, v] = index(p);
                for a in 0..10 {
                    for b in 0..10 {
                        ata[a][b] += m[a] * m[b];
                    }
                    atu[a] += m[a] * u;
                    atv[a] += m[a] * v;
                }
            }
        }
        let (mut u, mut v) = (solve10(ata, atu), solve10(ata, atv));
        // Back to map units: the coefficient of a degree-k monomial divides by halfᵏ.
        for (k, deg) in [0, 1, 1, 2, 2, 2, 3, 3, 3, 3].into_iter().enumerate() {
            let s = half.powi(deg);
            u[k] /= s;
            v[k] /= s;
        }
        let map = IndexMap { centre, u, v };
        let mut worst = 0.0f64;
        let n = 20;
        for i in 0..=n {
            for j in 0..=n {
                let p = [
                    at(n, i, bbox[0][0], bbox[1][0]),
                    at(n, j, bbox[0][1], bbox[1][1]),
                ];
                let [u, v] = index(p);
                let (pu, pv) = (map.eval(p, true).0, map.eval(p, false).0);
                worst = worst.max((pu - u).abs()).max((pv - v).abs());
            }
        }
        (map, worst)
    }

    /// u (or v when `!u`) with its gradient and Hessian at p.
    #[inline]
    fn eval(&self, p: [f64; 2], u: bool) -> Poly2 {
        let k = if u { &self.u } else { &self.v };
        let (x, y) = (p[0] - self.centre[0], p[1] - self.centre[1]);
        let f = k[0]
            + x * (k[1] + x * (k[3] + x * k[6]))
            + y * (k[2] + y * (k[5] + y * k[9]))
            + x * y * (k[4] + x * k[7] + y * k[8]);
        let gx = k[1]
            + 2.0 * k[3] * x
            + k[4] * y
            + 3.0 * k[6] * x * x
            + 2.0 * k[7] * x * y
            + k[8] * y * y;
        let gy = k[2]
            + k[4] * x
            + 2.0 * k[5] * y
            + k[7] * x * x
            + 2.0 * k[8] * x * y
            + 3.0 * k[9] * y * y;
        let hxx = 2.0 * k[3] + 6.0 * k[6] * x + 2.0 * k[7] * y;
        let hxy = k[4] + 2.0 * k[7] * x + 2.0 * k[8] * y;
        let hyy = 2.0 * k[5] + 2.0 * k[8] * x + 6.0 * k[9] * y;
        (f, [gx, gy], [hxx, hxy, hyy])
    }

    /// The map units spanned by one column and by one row at p (the Jacobian's inverse).
    fn cell_size(&self, p: [f64; 2]) -> [f64; 2] {
        let (gu, gv) = (self.eval(p, true).1, self.eval(p, false).1);
        let det = gu[0] * gv[1] - gu[1] * gv[0];
        // Columns of the inverse Jacobian: the map step of one column, of one row.
        [
            gv[1].hypot(gv[0]) / det.abs(),
            gu[1].hypot(gu[0]) / det.abs(),
        ]
    }
}

fn monomials([x, y]: [f64; 2]) -> [f64; 10] {
    [
        1.0,
        x,
        y,
        x * x,
        x * y,
        y * y,
        x * x * x,
        x * x * y,
        x * y * y,
        y * y * y,
    ]
}

/// Gaussian elimination with partial pivoting on a 10 × 10 system.
fn solve10(mut a: [[f64; 10]; 10], mut b: [f64; 10]) -> [f64; 10] {
    for c in 0..10 {
        let p = (c..10)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap_or(c);
        a.swap(c, p);
        b.swap(c, p);
        let pivot = a[c];
        for r in c + 1..10 {
            let m = a[r][c] / pivot[c];
            for (x, p) in a[r][c..].iter_mut().zip(&pivot[c..]) {
                *x -= m * p;
            }
            b[r] -= m * b[c];
        }
    }
    let mut x = [0.0; 10];
    for r in (0..10).rev() {
        let s: f64 = (r + 1..10).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// A raster's cells in the planner's units: row-major, row 0 the northernmost, each finite and
/// ≥ 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Cells {
    /// Columns (west to east).
    pub ncols: usize,
    /// Rows (north to south).
    pub nrows: usize,
    /// The rates, `ncols × nrows`.
    pub values: Vec<f64>,
}

/// A raster risk map: the C² cubic B-spline of its cells under the map.
#[derive(Clone, PartialEq)]
pub struct RiskMap {
    /// The raster's name, for messages.
    pub name: String,
    /// The coefficients, row-major, `rows × cols`, the raster's cell (0, 0) at (pad_r, pad_c).
    coef: Vec<f64>,
    cols: usize,
    rows: usize,
    pad: [usize; 2],
    outside: Outside,
    index: IndexMap,
    max: f64,
}

impl std::fmt::Debug for RiskMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The coefficients are a million numbers; say what the map is instead.
        f.debug_struct("RiskMap")
            .field("name", &self.name)
            .field("cols", &self.cols)
            .field("rows", &self.rows)
            .field("outside", &self.outside)
            .field("max", &self.max)
            .finish_non_exhaustive()
    }
}

impl RiskMap {
    /// The spline of `cells` placed by `index`, smoothed first by a Gaussian of standard
    /// deviation `smoothing` map units (0: none). Fails when the cells are too few, not finite
    /// or negative (naming the cell).
    pub fn new(
        name: String,
        cells: Cells,
        index: IndexMap,
        outside: Outside,
        smoothing: f64,
    ) -> Result<Self, String> {
        let Cells {
            ncols,
            nrows,
            values,
        } = cells;
        if ncols < 2 || nrows < 2 || values.len() != ncols * nrows {
            return Err(format!(
                "a risk map needs at least 2 × 2 cells and {ncols} × {nrows} values, not {}",
                values.len()
            ));
        }
        if let Some(i) = values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(format!(
                "the cell at row {}, column {} (from the north-west corner, counting from 0) is \
                 {}: a hazard rate must be a finite number ≥ 0",
                i / ncols,
                i % ncols,
                values[i]
            ));
        }
        // σ in cells along each axis, at the raster's middle.
        let mid = [(ncols - 1) as f64 / 2.0, (nrows - 1) as f64 / 2.0];
        let size = index.cell_size(index.map_point(mid));
        let sigma = [smoothing / size[0], smoothing / size[1]];
        let radius = sigma.map(|s| (3.0 * s).ceil() as usize);
        // Under `Zero` the smoothing spreads mass past the edge: keep room for it.
        let pad = match outside {
            Outside::Zero => radius,
            Outside::Edge => [0, 0],
        };
        let (cols, rows) = (ncols + 2 * pad[0], nrows + 2 * pad[1]);
        let mut coef = vec![0.0; cols * rows];
        for r in 0..nrows {
            let to = (r + pad[1]) * cols + pad[0];
            coef[to..to + ncols].copy_from_slice(&values[r * ncols..(r + 1) * ncols]);
        }
        let clamp = outside == Outside::Edge;
        blur(&mut coef, cols, rows, sigma[0], true, clamp);
        blur(&mut coef, cols, rows, sigma[1], false, clamp);
        let max = coef.iter().fold(0.0f64, |m, &c| m.max(c));
        Ok(RiskMap {
            name,
            coef,
            cols,
            rows,
            pad,
            outside,
            index,
            max,
        })
    }

    /// The largest value the field takes (the largest coefficient: f is their weighted mean).
    pub fn max(&self) -> f64 {
        self.max
    }

    /// How the field continues past the raster.
    pub fn outside(&self) -> Outside {
        self.outside
    }

    /// f at p.
    #[inline]
    pub fn value(&self, p: [f64; 2]) -> f64 {
        self.jet(p).f
    }

    /// f, ∇f and the Hessian at p: the spline's derivatives in (u, v) by the chain rule
    /// through the index polynomial.
    pub fn jet(&self, p: [f64; 2]) -> Jet {
        let (u, gu, hu) = self.index.eval(p, true);
        let (v, gv, hv) = self.index.eval(p, false);
        let (u, v) = (u + self.pad[0] as f64, v + self.pad[1] as f64);
        let (cols, rows) = (self.cols as f64, self.rows as f64);
        if u.is_nan() || v.is_nan() {
            let nan = f64::NAN;
            return Jet {
                f: nan,
                grad: [nan; 2],
                hess: [nan; 3],
            };
        }
        let (u, v) = match self.outside {
            // All four coefficients along an axis are zero here.
            Outside::Zero if u <= -2.0 || v <= -2.0 || u >= cols + 1.0 || v >= rows + 1.0 => {
                return Jet::default()
            }
            Outside::Zero => (u, v),
            // Past one cell beyond the outer coefficient f is constant along that axis; moving
            // the point in changes nothing there but keeps the cell index small.
            Outside::Edge => (u.clamp(-1.5, cols + 0.5), v.clamp(-1.5, rows + 0.5)),
        };
        let (i, j) = (u.floor(), v.floor());
        let (wu, wv) = (weights(u - i), weights(v - j));
        let (i, j) = (i as isize - 1, j as isize - 1);
        let mut c = [[0.0; 4]; 4];
        let inside = i >= 0 && j >= 0 && i + 3 < self.cols as isize && j + 3 < self.rows as isize;
        for (b, row) in c.iter_mut().enumerate() {
            for (a, x) in row.iter_mut().enumerate() {
                *x = if inside {
                    self.coef[(j as usize + b) * self.cols + i as usize + a]
                } else {
                    self.coef_at(j + b as isize, i + a as isize)
                };
            }
        }
        // s and its derivatives in (u, v): Σ c[b][a] · wu(a) · wv(b) with each factor's k-th
        // derivative.
        let sum = |du: usize, dv: usize| {
            let mut s = 0.0;
            for (b, row) in c.iter().enumerate() {
                let inner: f64 = row.iter().zip(&wu[du]).map(|(x, w)| x * w).sum();
                s += inner * wv[dv][b];
            }
            s
        };
        let (s, su, sv) = (sum(0, 0), sum(1, 0), sum(0, 1));
        let (suu, suv, svv) = (sum(2, 0), sum(1, 1), sum(0, 2));
        Jet {
            f: s,
            grad: [su * gu[0] + sv * gv[0], su * gu[1] + sv * gv[1]],
            hess: [
                suu * gu[0] * gu[0]
                    + 2.0 * suv * gu[0] * gv[0]
                    + svv * gv[0] * gv[0]
                    + su * hu[0]
                    + sv * hv[0],
                suu * gu[0] * gu[1]
                    + suv * (gu[0] * gv[1] + gu[1] * gv[0])
                    + svv * gv[0] * gv[1]
                    + su * hu[1]
                    + sv * hv[1],
                suu * gu[1] * gu[1]
                    + 2.0 * suv * gu[1] * gv[1]
                    + svv * gv[1] * gv[1]
                    + su * hu[2]
                    + sv * hv[2],
            ],
        }
    }

    /// The coefficient at (row, column) of the padded array, continued by the outside rule.
    fn coef_at(&self, r: isize, c: isize) -> f64 {
        let (rows, cols) = (self.rows as isize, self.cols as isize);
        if (0..rows).contains(&r) && (0..cols).contains(&c) {
            return self.coef[r as usize * self.cols + c as usize];
        }
        match self.outside {
            Outside::Zero => 0.0,
            Outside::Edge => {
                self.coef[r.clamp(0, rows - 1) as usize * self.cols + c.clamp(0, cols - 1) as usize]
            }
        }
    }
}

impl IndexMap {
    /// The map point at fractional column and row `uv`, by Newton on the polynomial (for the
    /// cell size at the raster's middle).
    pub fn map_point(&self, uv: [f64; 2]) -> [f64; 2] {
        let mut p = self.centre;
        for _ in 0..30 {
            let (u, gu, _) = self.eval(p, true);
            let (v, gv, _) = self.eval(p, false);
            let (du, dv) = (uv[0] - u, uv[1] - v);
            let det = gu[0] * gv[1] - gu[1] * gv[0];
            p[0] += (gv[1] * du - gu[1] * dv) / det;
            p[1] += (-gv[0] * du + gu[0] * dv) / det;
            if du.abs().max(dv.abs()) < 1e-12 {
                break;
            }
        }
        p
    }
}

/// The cubic B-spline's four weights at fraction t of a cell (for the coefficients at
/// offsets −1, 0, 1, 2), and their first and second derivatives.
#[inline]
fn weights(t: f64) -> [[f64; 4]; 3] {
    let (t2, t3, s) = (t * t, t * t * t, 1.0 - t);
    [
        [
            s * s * s / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ],
        [
            -0.5 * s * s,
            1.5 * t2 - 2.0 * t,
            -1.5 * t2 + t + 0.5,
            0.5 * t2,
        ],
        [s, 3.0 * t - 2.0, 1.0 - 3.0 * t, t],
    ]
}

/// A separable Gaussian of σ `sigma` cells along rows (`along_rows`) or columns, in place;
/// past the array the cells are the edge cell's (`clamp`) or zero.
fn blur(data: &mut [f64], cols: usize, rows: usize, sigma: f64, along_rows: bool, clamp: bool) {
    if sigma.is_nan() || sigma <= 0.0 {
        return;
    }
    let radius = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-radius..=radius)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let total: f64 = kernel.iter().sum();
    let kernel: Vec<f64> = kernel.iter().map(|k| k / total).collect();
    let (n, lines) = if along_rows {
        (cols, rows)
    } else {
        (rows, cols)
    };
    let at = |line: usize, k: usize| {
        if along_rows {
            line * cols + k
        } else {
            k * cols + line
        }
    };
    let mut buf = vec![0.0; n];
    for line in 0..lines {
        for (k, out) in buf.iter_mut().enumerate() {
            let mut s = 0.0;
            for (o, w) in kernel.iter().enumerate() {
                let q = k as isize + o as isize - radius;
                let q = if clamp {
                    q.clamp(0, n as isize - 1)
                } else if q < 0 || q >= n as isize {
                    continue;
                } else {
                    q
                };
                s += w * data[at(line, q as usize)];
            }
            *out = s;
        }
        for (k, v) in buf.iter().enumerate() {
            data[at(line, k)] = *v;
        }
    }
}

#[cfg(test)]
mod tests;
