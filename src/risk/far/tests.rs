use super::*;
use crate::risk::Field;

/// A small deterministic generator (SplitMix64), so that the fields are the same every run.
pub(crate) struct Rng(pub(crate) u64);
impl Rng {
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// `n` sources like the scale bench's (rational, a = 8 / n, b ∈ [0.5, 1.5), c, d ∈ [0.5, 2)
/// over the 10 × 10 box), every third Gaussian when `gaussians`.
pub(crate) fn scale_like(n: usize, seed: u64, gaussians: bool) -> Vec<Source> {
    let mut r = Rng(seed);
    (0..n)
        .map(|i| {
            let center = [r.uniform(-5.0, 5.0), r.uniform(-5.0, 5.0)];
            let (b, c, d) = (
                r.uniform(0.5, 1.5),
                r.uniform(0.5, 2.0),
                r.uniform(0.5, 2.0),
            );
            let rot = r.uniform(0.0, 180.0);
            let shape = if gaussians && i % 3 == 0 {
                Shape::Gaussian
            } else {
                Shape::Rational
            };
            Source::new(center, 8.0 / n as f64, b, c, d, rot, shape)
        })
        .collect()
}

/// A few narrow sources (far narrower than the grid's spacing) among wide ones.
fn mixed(seed: u64) -> Vec<Source> {
    let mut s = scale_like(40, seed, true);
    s.push(Source::new(
        [0.3, -0.2],
        0.5,
        0.02,
        4.0,
        9.0,
        20.0,
        Shape::Rational,
    ));
    s.push(Source::new(
        [-2.0, 1.5],
        0.4,
        1.0,
        60.0,
        25.0,
        -35.0,
        Shape::Gaussian,
    ));
    s.push(Source::new(
        [2.2, 2.0],
        0.3,
        0.05,
        3.0,
        3.0,
        0.0,
        Shape::Rational,
    ));
    s
}

const DOMAIN: [[f64; 2]; 2] = [[-6.0, -6.5], [6.5, 6.0]];

#[test]
fn jet_matches_central_differences_inside_the_domain_and_across_the_band() {
    let field = Field::new(mixed(11)).approximated(DOMAIN);
    let h = 1e-5;
    let mut r = Rng(5);
    // Inside, in the fine level's band, in the coarse level and in its band, and beyond.
    let mut pts: Vec<[f64; 2]> = (0..60)
        .map(|_| [r.uniform(-6.5, 7.0), r.uniform(-7.0, 6.5)])
        .collect();
    pts.extend((0..30).map(|_| [r.uniform(-20.0, 20.0), r.uniform(-20.0, 20.0)]));
    let pts: Vec<[f64; 2]> = pts
        .into_iter()
        .chain([[0.3, -0.2], [0.3 + 0.9, -0.2], [-6.1, 0.0], [6.6, 6.1]])
        .chain([[19.0, 0.0], [19.5, 3.0], [-19.3, -18.9]])
        .collect();
    for p in pts {
        let j = field.jet(p);
        let at = |dx: f64, dy: f64| field.jet([p[0] + dx, p[1] + dy]);
        let fd_g = [
            (at(h, 0.0).f - at(-h, 0.0).f) / (2.0 * h),
            (at(0.0, h).f - at(0.0, -h).f) / (2.0 * h),
        ];
        let fd_h = [
            (at(h, 0.0).grad[0] - at(-h, 0.0).grad[0]) / (2.0 * h),
            (at(0.0, h).grad[0] - at(0.0, -h).grad[0]) / (2.0 * h),
            (at(h, 0.0).grad[1] - at(-h, 0.0).grad[1]) / (2.0 * h),
            (at(0.0, h).grad[1] - at(0.0, -h).grad[1]) / (2.0 * h),
        ];
        let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-5 * scale;
        let gs = j.grad[0].abs().max(j.grad[1].abs()).max(1.0);
        let hs = j.hess.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        assert!(
            close(j.grad[0], fd_g[0], gs) && close(j.grad[1], fd_g[1], gs),
            "grad at {p:?}: {:?} vs {fd_g:?}",
            j.grad
        );
        assert!(
            close(j.hess[0], fd_h[0], hs)
                && close(j.hess[1], fd_h[1], hs)
                && close(j.hess[1], fd_h[2], hs)
                && close(j.hess[2], fd_h[3], hs),
            "hess at {p:?}: {:?} vs {fd_h:?}",
            j.hess
        );
        assert_eq!(field.value(p), j.f);
    }
}

#[test]
fn value_gradient_and_hessian_are_continuous_across_cells_bumps_and_band() {
    let sources = mixed(12);
    let far = FarField::build(&sources, DOMAIN);
    let h = far.spacing();
    let eps = 1e-9;
    let mut r = Rng(8);
    // Cell edges (x = origin + k h), the bump's two radii around a narrow source, the domain's
    // edge and the band's outer edge.
    let mut pts: Vec<([f64; 2], [f64; 2])> = (0..40)
        .map(|k| {
            let x = far.fine.origin[0] + (8 + 3 * k) as f64 * h;
            ([x, r.uniform(-5.0, 5.0)], [1.0, 0.0])
        })
        .collect();
    let c = [0.3, -0.2];
    for rho in [0.5, 1.0] {
        pts.push(([c[0] + rho * far.radius, c[1]], [1.0, 0.0]));
    }
    pts.push(([DOMAIN[1][0], 1.0], [1.0, 0.0]));
    pts.push(([DOMAIN[1][0] + BAND_CELLS * h, 1.0], [1.0, 0.0]));
    pts.push(([0.7, DOMAIN[0][1]], [0.0, 1.0]));
    // The coarse level's cell edges, its edge and its band's outer edge.
    let (hc, co) = (far.coarse.h, far.coarse.origin);
    pts.extend((0..10).map(|k| ([co[0] + (4 + k) as f64 * hc, -9.0], [1.0, 0.0])));
    pts.push(([far.coarse.domain[1][0], 2.0], [1.0, 0.0]));
    pts.push(([far.coarse.domain[1][0] + BAND_CELLS * hc, 2.0], [1.0, 0.0]));
    for (p, e) in pts {
        let a = far.jet(&sources, [p[0] - eps * e[0], p[1] - eps * e[1]]);
        let b = far.jet(&sources, [p[0] + eps * e[0], p[1] + eps * e[1]]);
        // A jump would be O(1) in the scale of each quantity; continuity leaves O(eps · next).
        let scale = 1.0 / (h * h);
        assert!((a.f - b.f).abs() < 1e-7, "f jumps at {p:?}");
        for k in 0..2 {
            assert!((a.grad[k] - b.grad[k]).abs() < 1e-6, "∇f jumps at {p:?}");
        }
        for k in 0..3 {
            assert!(
                (a.hess[k] - b.hess[k]).abs() < 1e-6 * scale,
                "Hessian jumps at {p:?}: {:?} vs {:?}",
                a.hess,
                b.hess
            );
        }
    }
}

/// Max over a dense sample of the domain of |approx − exact| for f and |∇f|, and max f.
fn measured(sources: &[Source], far: &FarField, n: usize) -> (f64, f64, f64, bool) {
    let [lo, hi] = DOMAIN;
    let (mut ef, mut eg, mut fmax, mut within) = (0.0f64, 0.0f64, 0.0f64, true);
    for j in 0..=n {
        for i in 0..=n {
            let p = [
                lo[0] + (hi[0] - lo[0]) * (i as f64 + 0.37) / (n + 1) as f64,
                lo[1] + (hi[1] - lo[1]) * (j as f64 + 0.61) / (n + 1) as f64,
            ];
            let (a, e) = (far.jet(sources, p), exact_jet(sources, p));
            let err = (a.f - e.f).abs();
            within &= err <= far.error_bound(sources, p);
            ef = ef.max(err);
            eg = eg.max((a.grad[0] - e.grad[0]).hypot(a.grad[1] - e.grad[1]));
            fmax = fmax.max(e.f);
        }
    }
    (ef, eg, fmax, within)
}

#[test]
fn measured_error_stays_within_the_a_priori_bound_on_random_fields() {
    for (n, seed, gaussians) in [(10, 1, false), (100, 2, true), (1000, 3, false)] {
        let sources = scale_like(n, seed, gaussians);
        let far = FarField::build(&sources, DOMAIN);
        assert_eq!(far.narrow_count(), 0, "the scale fields are wide");
        let (ef, eg, fmax, within) = measured(&sources, &far, 150);
        let worst_bound = (0..=20)
            .flat_map(|i| (0..=20).map(move |j| [-6.0 + 0.6 * i as f64, -6.5 + 0.6 * j as f64]))
            .map(|p| far.error_bound(&sources, p))
            .fold(0.0f64, f64::max);
        println!(
            "{n} sources: max |Δf| {ef:.2e} ({:.2e} of max f {fmax:.3}), max |Δ∇f| {eg:.2e}, \
             bound up to {worst_bound:.2e}",
            ef / fmax
        );
        assert!(
            within,
            "{n} sources: the measured error exceeds the bound somewhere"
        );
        assert!(ef < 5e-4 * fmax, "{n} sources: {ef:e} of {fmax}");
    }
}

#[test]
fn narrow_sources_are_split_and_stay_accurate() {
    let sources = mixed(13);
    let far = FarField::build(&sources, DOMAIN);
    assert_eq!(far.narrow_count(), 3);
    let (ef, eg, fmax, _) = measured(&sources, &far, 150);
    println!("mixed: max |Δf| {ef:.2e} of max f {fmax:.3}, max |Δ∇f| {eg:.2e}");
    assert!(ef < 1e-4 * fmax, "{ef:e} of {fmax}");
}

#[test]
fn one_narrow_source_is_exact_in_its_core() {
    let s = Source::new([0.4, -0.3], 2.0, 0.01, 5.0, 8.0, 30.0, Shape::Rational);
    let field = Field::new(vec![s.clone()]).approximated(DOMAIN);
    let far = field.far_field().expect("approximated");
    assert_eq!(far.narrow_count(), 1);
    // Within r/2 − 3h√2 of the centre every node the spline reads is in the core, where the far
    // part is exactly 0, so the value is the source's own.
    let reach = 0.5 * far.radius - 3.0 * far.spacing() * 2f64.sqrt();
    for k in 0..16 {
        let t = k as f64 * std::f64::consts::TAU / 16.0;
        let p = [0.4 + 0.9 * reach * t.cos(), -0.3 + 0.9 * reach * t.sin()];
        assert_eq!(field.value(p), s.value(p), "at {p:?}");
        assert_eq!(field.jet(p), s.jet(p), "at {p:?}");
    }
}

#[test]
fn beyond_the_coarse_level_the_field_is_exact_and_integrals_always_are() {
    let sources = mixed(14);
    let exact = Field::new(sources.clone());
    let field = exact.approximated(DOMAIN);
    for p in [[25.0, 0.0], [0.0, -22.0], [-21.0, 21.0]] {
        assert_eq!(field.value(p), exact.value(p));
        assert_eq!(field.jet(p), exact.jet(p));
    }
    let path = [[-3.0, -4.0], [0.0, 1.0], [3.0, 3.0]];
    assert_eq!(field.path_integral(&path), exact.path_integral(&path));
}

#[test]
fn modes_choose_as_documented() {
    assert!(!FarFieldMode::Auto.approximates(AUTO_MIN_SOURCES - 1));
    assert!(FarFieldMode::Auto.approximates(AUTO_MIN_SOURCES));
    assert!(!FarFieldMode::Exact.approximates(100_000));
    assert!(FarFieldMode::Approximate.approximates(1));
    assert!(!FarFieldMode::Approximate.approximates(0));
}
