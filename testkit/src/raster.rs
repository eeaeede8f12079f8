//! Raster risk maps for the planner's tests and benchmarks: a field sampled cell by cell on a
//! map-aligned raster, and a "city" of smooth blobs on a raster with point sources beside it,
//! on the paper's route.

use mavplan::plan::PlanInput;
use mavplan::risk::raster::{Cells, IndexMap};
use mavplan::risk::{Field, Outside, RiskMap, Shape, Source};

use crate::rng::SplitMix64;

/// `field` sampled at the centres of `n[0]` × `n[1]` cells spanning `lo`..`hi` (map units, the
/// outer cells' centres on the box's edges), as a risk map without smoothing.
pub fn sampled(
    field: &Field,
    lo: [f64; 2],
    hi: [f64; 2],
    n: [usize; 2],
    outside: Outside,
) -> RiskMap {
    let spacing = [
        (hi[0] - lo[0]) / (n[0] - 1) as f64,
        (hi[1] - lo[1]) / (n[1] - 1) as f64,
    ];
    let mut values = Vec::with_capacity(n[0] * n[1]);
    for r in 0..n[1] {
        let y = hi[1] - spacing[1] * r as f64;
        for c in 0..n[0] {
            values.push(field.value([lo[0] + spacing[0] * c as f64, y]));
        }
    }
    let cells = Cells {
        ncols: n[0],
        nrows: n[1],
        values,
    };
    let index = IndexMap::aligned([lo[0], hi[1]], spacing);
    RiskMap::new("sampled".into(), cells, index, outside, 0.0).expect("finite, ≥ 0 cells")
}

/// Twelve Gaussian blobs ("districts", widths 0.4–1.2 map units, peaks 0.5–3) between the
/// paper's A = (−3, −4) and B = (3, 3), as one field of sources.
fn districts(seed: u64) -> Field {
    let mut rng = SplitMix64::new(seed);
    Field::new(
        (0..12)
            .map(|_| {
                let w = rng.uniform(0.4, 1.2);
                Source::new(
                    [rng.uniform(-4.0, 4.0), rng.uniform(-5.0, 4.0)],
                    rng.uniform(0.5, 3.0),
                    1.0,
                    1.0 / (w * w),
                    1.0 / (w * w * rng.uniform(0.5, 2.0)),
                    rng.uniform(0.0, 180.0),
                    Shape::Gaussian,
                )
            })
            .collect(),
    )
}

/// The paper's route and V̄ range over a raster of `n` × `n` cells of the districts (spanning
/// −8..8 in both axes, outside `Edge`) plus ten rational point sources, `sweep` V̄.
pub fn city(n: usize, sweep: usize) -> PlanInput {
    let paper = crate::paper::spec().plan;
    let map = sampled(
        &districts(5),
        [-8.0, -8.0],
        [8.0, 8.0],
        [n, n],
        Outside::Edge,
    );
    let mut rng = SplitMix64::new(17);
    let sources = (0..10)
        .map(|_| {
            Source::new(
                [rng.uniform(-4.0, 4.0), rng.uniform(-5.0, 4.0)],
                rng.uniform(0.3, 1.5),
                rng.uniform(0.5, 2.0),
                rng.uniform(0.5, 3.0),
                rng.uniform(0.5, 3.0),
                rng.uniform(0.0, 180.0),
                Shape::Rational,
            )
        })
        .collect();
    let mut input = paper;
    input.field = Field::with_maps(sources, vec![map]);
    input.solver.sweep = sweep;
    input
}
