//! The terrain profile under the 2D path and the altitude profile over it.

use crate::geo::MapFrame;
use crate::terrain::Terrain;

use super::Path3dError;

/// The longest step between two profile samples, metres: fine enough that the terrain between
/// samples cannot hide a ridge the clearance would miss (a DEM cell is 30 m or more).
pub const PROFILE_STEP_M: f64 = 2.0;

/// Points along the 2D path, never farther apart than [`PROFILE_STEP_M`], with every point of
/// the path itself kept; each consecutive pair lies on one straight segment of the path.
pub(crate) struct Samples {
    /// Map units.
    pub map: Vec<[f64; 2]>,
    /// Metres east, north.
    pub metres: Vec<[f64; 2]>,
    /// Horizontal distance from the start, metres.
    pub dist_m: Vec<f64>,
}

/// Cut the path into samples; zero-length segments (repeated points) are dropped.
pub(crate) fn sample(path: &[[f64; 2]], frame: &MapFrame) -> Result<Samples, Path3dError> {
    for (index, p) in path.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(Path3dError::NotFinite { index, point: *p });
        }
    }
    let mut s = Samples {
        map: Vec::with_capacity(path.len()),
        metres: Vec::with_capacity(path.len()),
        dist_m: Vec::with_capacity(path.len()),
    };
    let Some(&first) = path.first() else {
        return Err(Path3dError::TooShort {
            points: 0,
            length_m: 0.0,
        });
    };
    s.map.push(first);
    s.metres.push(frame.to_metres(first));
    s.dist_m.push(0.0);
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (am, bm) = (frame.to_metres(a), frame.to_metres(b));
        let len = (bm[0] - am[0]).hypot(bm[1] - am[1]);
        if len == 0.0 {
            continue;
        }
        let n = (len / PROFILE_STEP_M).ceil().max(1.0) as usize;
        let d0 = *s.dist_m.last().expect("one sample at least");
        for k in 1..=n {
            let u = k as f64 / n as f64;
            let p = if k == n {
                b
            } else {
                [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])]
            };
            s.map.push(p);
            s.metres.push(frame.to_metres(p));
            s.dist_m.push(d0 + u * len);
        }
    }
    if s.map.len() < 2 {
        return Err(Path3dError::TooShort {
            points: path.len(),
            length_m: 0.0,
        });
    }
    Ok(s)
}

/// The terrain height (m AMSL) at every sample; an error names where along the route it is.
pub(crate) fn terrain_profile(s: &Samples, terrain: &dyn Terrain) -> Result<Vec<f64>, Path3dError> {
    s.metres
        .iter()
        .zip(&s.dist_m)
        .map(|(m, &dist_m)| {
            terrain
                .height_m(m[0], m[1])
                .map_err(|source| Path3dError::Terrain {
                    dist_m,
                    east_m: m[0],
                    north_m: m[1],
                    source,
                })
        })
        .collect()
}

/// The lowest altitudes z with z[i] ≥ floor[i] and |z[i+1] − z[i]| ≤ k (ℓ[i+1] − ℓ[i]):
/// z[i] = maxⱼ (floor[j] − k |ℓ[i] − ℓ[j]|), the upper envelope of downward cones of slope k
/// set on every floor point. A forward pass carries every cone to the right, a backward pass
/// to the left, so the envelope costs O(n) rather than O(n²).
pub fn climb_envelope(dist_m: &[f64], floor: &[f64], k: f64) -> Vec<f64> {
    let mut z = floor.to_vec();
    for i in 1..z.len() {
        z[i] = z[i].max(z[i - 1] - k * (dist_m[i] - dist_m[i - 1]));
    }
    for i in (0..z.len().saturating_sub(1)).rev() {
        z[i] = z[i].max(z[i + 1] - k * (dist_m[i + 1] - dist_m[i]));
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The envelope by its definition, O(n²).
    fn brute(dist: &[f64], floor: &[f64], k: f64) -> Vec<f64> {
        dist.iter()
            .map(|&li| {
                dist.iter()
                    .zip(floor)
                    .map(|(&lj, &fj)| fj - k * (li - lj).abs())
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect()
    }

    #[test]
    fn envelope_equals_brute_force_on_rough_ground() {
        // Uneven spacing and a floor with spikes, cliffs and a deep hole.
        let mut dist = vec![0.0];
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 1..1500 {
            let last = *dist.last().unwrap();
            dist.push(last + 0.2 + 2.0 * rnd());
        }
        let floor: Vec<f64> = dist
            .iter()
            .enumerate()
            .map(|(i, &l)| {
                let base = 500.0 + 40.0 * (l / 180.0).sin() + 15.0 * (l / 37.0).cos();
                match i {
                    300 => base + 120.0,
                    700..=760 => base - 200.0,
                    1100..=1130 => base + 60.0,
                    _ => base + 5.0 * rnd(),
                }
            })
            .collect();
        for deg in [2.0f64, 12.0, 45.0, 80.0] {
            let k = deg.to_radians().tan();
            let fast = climb_envelope(&dist, &floor, k);
            let slow = brute(&dist, &floor, k);
            for i in 0..dist.len() {
                assert!((fast[i] - slow[i]).abs() < 1e-9, "{deg}° at {i}");
                assert!(fast[i] >= floor[i]);
            }
            for i in 1..dist.len() {
                let slope = (fast[i] - fast[i - 1]).abs() / (dist[i] - dist[i - 1]);
                assert!(slope <= k * (1.0 + 1e-12) + 1e-12, "{deg}°: slope {slope}");
            }
        }
    }
}
