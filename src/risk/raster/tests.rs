use super::*;

/// A deterministic pseudo-random number in [0, 1).
fn rand(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

fn cells(ncols: usize, nrows: usize, seed: u64) -> Cells {
    let mut s = seed;
    Cells {
        ncols,
        nrows,
        values: (0..ncols * nrows).map(|_| 3.0 * rand(&mut s)).collect(),
    }
}

/// 9 × 7 random cells 0.5 map units apart, the north-west cell at (-2, 1.5).
fn aligned(outside: Outside, smoothing: f64) -> RiskMap {
    let index = IndexMap::aligned([-2.0, 1.5], [0.5, 0.5]);
    RiskMap::new("t".into(), cells(9, 7, 7), index, outside, smoothing).unwrap()
}

/// 12 × 10 cells placed by a curved (cubic) index map, so that every chain-rule term counts,
/// as the fit to a geographic lattice does.
fn curved(outside: Outside) -> RiskMap {
    let bbox = [[-40.0, -30.0], [30.0, 40.0]];
    let (index, worst) = IndexMap::fit(bbox, |p| {
        let (x, y) = (p[0] / 6.0, p[1] / 7.0);
        [
            5.0 + x + 0.004 * y * y + 1e-4 * x * x * y,
            4.5 - y + 0.003 * x * y - 2e-4 * x * x * x,
        ]
    });
    assert!(worst < 1e-9, "a cubic fits itself: {worst}");
    RiskMap::new("g".into(), cells(12, 10, 3), index, outside, 0.0).unwrap()
}

/// Largest relative error of the jet against central differences of value and gradient.
fn derivative_error(m: &RiskMap, p: [f64; 2], h: f64) -> f64 {
    let j = m.jet(p);
    let d = |f: &dyn Fn([f64; 2]) -> f64, k: usize| {
        let (mut a, mut b) = (p, p);
        a[k] += h;
        b[k] -= h;
        (f(a) - f(b)) / (2.0 * h)
    };
    let gx = |q: [f64; 2]| m.jet(q).grad[0];
    let gy = |q: [f64; 2]| m.jet(q).grad[1];
    let val = |q: [f64; 2]| m.value(q);
    let pairs = [
        (j.grad[0], d(&val, 0)),
        (j.grad[1], d(&val, 1)),
        (j.hess[0], d(&gx, 0)),
        (j.hess[1], d(&gx, 1)),
        (j.hess[1], d(&gy, 0)),
        (j.hess[2], d(&gy, 1)),
    ];
    let scale = pairs
        .iter()
        .fold(1.0f64, |s, (a, _)| s.max(a.abs()))
        .max(m.max());
    pairs
        .iter()
        .map(|(a, b)| (a - b).abs() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn value_gradient_and_hessian_match_central_differences() {
    let mut s = 11;
    let mut worst = 0.0f64;
    for m in [
        aligned(Outside::Edge, 0.0),
        aligned(Outside::Zero, 0.0),
        aligned(Outside::Zero, 0.6),
    ] {
        for _ in 0..300 {
            // Inside, across the edge and well outside.
            let p = [-4.0 + 10.0 * rand(&mut s), -4.5 + 9.0 * rand(&mut s)];
            worst = worst.max(derivative_error(&m, p, 1e-5));
        }
    }
    for m in [curved(Outside::Edge), curved(Outside::Zero)] {
        for _ in 0..300 {
            let p = [-45.0 + 70.0 * rand(&mut s), -30.0 + 70.0 * rand(&mut s)];
            worst = worst.max(derivative_error(&m, p, 1e-4));
        }
    }
    eprintln!("largest relative derivative error {worst:e}");
    assert!(worst < 1e-6, "largest relative derivative error {worst:e}");
}

#[test]
fn at_a_cell_centre_the_field_is_the_one_four_one_mean() {
    let c = cells(9, 7, 7);
    let m = aligned(Outside::Edge, 0.0);
    let at = |r: usize, k: usize| c.values[r * 9 + k];
    for r in 1..6 {
        for k in 1..8 {
            let w = [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0];
            let mut mean = 0.0;
            let mut spread = 0.0f64;
            for (b, wb) in w.iter().enumerate() {
                for (a, wa) in w.iter().enumerate() {
                    mean += wa * wb * at(r + b - 1, k + a - 1);
                    spread = spread.max((at(r + b - 1, k + a - 1) - at(r, k)).abs());
                }
            }
            let f = m.value([-2.0 + 0.5 * k as f64, 1.5 - 0.5 * r as f64]);
            assert!((f - mean).abs() < 1e-12, "cell ({r}, {k}): {f} vs {mean}");
            // The documented bound.
            assert!((f - at(r, k)).abs() <= 5.0 / 9.0 * spread + 1e-12);
        }
    }
}

#[test]
fn the_field_is_c2_across_cell_boundaries_and_the_raster_edge() {
    let eps = 1e-7;
    for m in [aligned(Outside::Edge, 0.0), aligned(Outside::Zero, 0.0)] {
        // Column lines from two cells west of the raster to two east (x = -3 .. 3), at
        // a few heights, crossed from west to east; and row lines crossed north to south.
        for k in -2..=10 {
            for &y in &[-2.2, 0.3, 1.5, 2.6] {
                let x = -2.0 + 0.5 * k as f64;
                let (a, b) = (m.jet([x - eps, y]), m.jet([x + eps, y]));
                let (c, d) = (m.jet([y - 0.3, x - eps]), m.jet([y - 0.3, x + eps]));
                for (l, r) in [(a, b), (c, d)] {
                    let jumps = [
                        l.f - r.f,
                        l.grad[0] - r.grad[0],
                        l.grad[1] - r.grad[1],
                        l.hess[0] - r.hess[0],
                        l.hess[1] - r.hess[1],
                        l.hess[2] - r.hess[2],
                    ];
                    // A jump in the Hessian would be O(1); continuity leaves O(eps · f''').
                    assert!(
                        jumps.iter().all(|j| j.abs() < 1e-4),
                        "jump at x = {x}, y = {y}: {jumps:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_constant_raster_is_a_constant_field() {
    let flat = Cells {
        ncols: 5,
        nrows: 4,
        values: vec![2.5; 20],
    };
    let index = IndexMap::aligned([0.0, 0.0], [1.0, 1.0]);
    let m = RiskMap::new("c".into(), flat.clone(), index.clone(), Outside::Edge, 0.7).unwrap();
    let mut s = 5;
    for _ in 0..200 {
        let p = [-20.0 + 45.0 * rand(&mut s), -25.0 + 45.0 * rand(&mut s)];
        let j = m.jet(p);
        assert!((j.f - 2.5).abs() < 1e-12, "f({p:?}) = {}", j.f);
        assert!(j.grad.iter().chain(&j.hess).all(|d| d.abs() < 1e-12));
    }
    // Under `Zero`, constant well inside.
    let z = RiskMap::new("z".into(), flat, index, Outside::Zero, 0.0).unwrap();
    assert!((z.value([2.0, -1.5]) - 2.5).abs() < 1e-12);
}

#[test]
fn outside_zero_tapers_to_nothing_and_edge_continues_the_edge() {
    let z = aligned(Outside::Zero, 0.0);
    // The raster spans x -2 .. 2, y -1.5 .. 1.5; two cells (1 unit) past it f is 0.
    for p in [
        [3.0, 0.0],
        [-3.0001, 0.2],
        [0.0, 2.5],
        [0.4, -2.5001],
        [50.0, -80.0],
    ] {
        assert_eq!(z.jet(p), Jet::default(), "at {p:?}");
    }
    assert!(z.value([2.5, 0.0]) > 0.0 && z.value([2.0, 0.0]) > z.value([2.5, 0.0]));
    let e = aligned(Outside::Edge, 0.0);
    // One cell past the east edge f no longer changes eastward: it is the edge's.
    for &y in &[-3.0, -0.8, 0.1, 1.2, 4.0] {
        let at_edge = e.jet([2.5, y]);
        for x in [2.7, 5.0, 1e6] {
            let far = e.jet([x, y]);
            assert!((far.f - at_edge.f).abs() < 1e-12 && far.grad[0].abs() < 1e-12);
            assert!((far.grad[1] - at_edge.grad[1]).abs() < 1e-9);
        }
    }
    // And the values are within the cells' range: a weighted mean.
    let mut s = 9;
    for _ in 0..500 {
        let p = [-6.0 + 12.0 * rand(&mut s), -6.0 + 12.0 * rand(&mut s)];
        let f = e.value(p);
        assert!((0.0..=3.0).contains(&f) && f <= e.max() + 1e-12, "{f}");
        assert!(z.value(p) >= 0.0);
    }
}

#[test]
fn smoothing_keeps_the_mass_and_lowers_the_peak() {
    // One hot cell: a Gaussian of σ = 2 cells spreads it; under `Zero` nothing is lost.
    let mut values = vec![0.0; 15 * 15];
    values[7 * 15 + 7] = 1.0;
    let index = IndexMap::aligned([0.0, 0.0], [1.0, 1.0]);
    let one = |smoothing| {
        let c = Cells {
            ncols: 15,
            nrows: 15,
            values: values.clone(),
        };
        RiskMap::new("s".into(), c, index.clone(), Outside::Zero, smoothing).unwrap()
    };
    let (sharp, smooth) = (one(0.0), one(2.0));
    let mass = |m: &RiskMap| {
        let mut s = 0.0;
        for i in -60..=220 {
            for j in -220..=60 {
                s += m.value([i as f64 * 0.1, j as f64 * 0.1]) * 0.01;
            }
        }
        s
    };
    assert!((mass(&sharp) - 1.0).abs() < 1e-6, "{}", mass(&sharp));
    assert!((mass(&smooth) - 1.0).abs() < 1e-6, "{}", mass(&smooth));
    let peak = smooth.value([7.0, -7.0]);
    // The Gaussian's peak, 1/(2πσ²) = 0.0398, a little lower after the spline's own blur.
    assert!(peak < 0.04 && peak > 0.03, "{peak}");
}

#[test]
fn bad_cells_are_refused_by_row_and_column() {
    let index = IndexMap::aligned([0.0, 0.0], [1.0, 1.0]);
    let mut c = cells(4, 3, 1);
    c.values[6] = -0.5;
    let e = RiskMap::new("b".into(), c.clone(), index.clone(), Outside::Edge, 0.0).unwrap_err();
    assert!(e.contains("row 1, column 2") && e.contains("-0.5"), "{e}");
    c.values[6] = f64::INFINITY;
    let e = RiskMap::new("b".into(), c, index, Outside::Edge, 0.0).unwrap_err();
    assert!(e.contains("row 1, column 2") && e.contains("inf"), "{e}");
}
