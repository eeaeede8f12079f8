//! The ground and route of the 3D path tests and benchmark: analytic hills of 40–150 m, some
//! narrow, on flat ground at the [`ZURICH`] origin's altitude, and about 5 km of S-curves
//! through them (radius down to ~190 m).

use mavplan::geo::MapFrame;
use mavplan::risk::{Shape, Source};
use mavplan::terrain::Analytic;

use crate::frame::ZURICH;

/// The hills, in map units of `f` (meant for 100 m).
pub fn hills(f: &MapFrame) -> Analytic {
    Analytic::new(
        f,
        ZURICH.alt_m,
        vec![
            Source::new([5.0, 1.0], 1.5, 1.0, 0.8, 0.8, 0.0, Shape::Rational),
            Source::new([12.0, -2.0], 1.0, 1.0, 6.0, 0.5, 35.0, Shape::Rational),
            Source::new([19.0, 2.5], 1.2, 1.0, 3.0, 3.0, 0.0, Shape::Gaussian),
            Source::new([27.0, 0.0], 0.4, 1.0, 20.0, 0.2, 80.0, Shape::Rational),
            Source::new([33.0, -1.5], 0.9, 1.0, 1.5, 1.5, 0.0, Shape::Gaussian),
        ],
    )
}

/// The S-curve at parameter u ∈ [0, 1], map units: 37 east, swinging 3 north and south.
pub fn s_curve(u: f64) -> [f64; 2] {
    let x = 37.0 * u;
    [x, 3.0 * (std::f64::consts::TAU * x / 15.0).sin()]
}
