//! The legs of a terrain-frame mission as the vehicle flies them.
//!
//! With items in MAV_FRAME_GLOBAL_TERRAIN_ALT the autopilot does not fly the straight AMSL
//! leg that [`super::check_legs`] checks. ArduCopter's waypoint controller moves its target
//! along the straight line between the two waypoints' heights *above terrain* and adds the
//! terrain offset under the vehicle at every step (`AC_WPNav::advance_wp_target_along_track`,
//! `get_terrain_offset`), and that offset is the vehicle's own terrain relative to home's
//! (`AP_Terrain::height_above_terrain` = altitude above home − (terrain here − terrain at
//! home), `height_terrain_difference_home`). So at a fraction u of the leg from a to b the
//! vehicle is at
//!
//! ```text
//! z(u) = home_amsl + V(p) − V(home) + h_a + u·(h_b − h_a)
//! ```
//!
//! above mean sea level, V the terrain it was served ([`crate::terrain::ardupilot::VehicleGround`]:
//! the mission's DEM on its grid, rounded to the metre, interpolated bilinearly) and h the
//! items' heights above the DEM. A vehicle arms on the ground, so home_amsl = DEM(home), and
//! its clearance over the real ground is
//!
//! ```text
//! z(u) − DEM(p) = h_a + u·(h_b − h_a) + [V(p) − DEM(p)] − [V(home) − DEM(home)].
//! ```

use super::{leg_samples, Waypoint};
use crate::terrain::{Terrain, TerrainError};

/// The legs of a terrain-frame mission, checked as the vehicle flies them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerrainFrameReport {
    /// The vehicle's terrain grid spacing, metres (its TERRAIN_SPACING).
    pub spacing_m: u16,
    /// Least height above the mission's terrain model along the legs as flown, metres
    /// (NaN when the vehicle has no terrain at home).
    pub min_clearance_m: f64,
    /// The leg where it is least (0: from the first waypoint to the second).
    pub min_clearance_leg: usize,
    /// Where it is least, metres east of the origin.
    pub min_clearance_east_m: f64,
    /// Where it is least, metres north of the origin.
    pub min_clearance_north_m: f64,
    /// Largest |vehicle's terrain − terrain model| at the legs' samples, metres: how far the
    /// served grid is from the ground it stands for.
    pub max_ground_error_m: f64,
    /// The vehicle's terrain at home minus the model's there, metres (what every height
    /// above terrain is measured against).
    pub home_ground_error_m: f64,
    /// The first place along the legs where the vehicle would have no terrain (a grid square
    /// with a corner outside the model): the leg and (east, north) metres; for home, no leg.
    pub uncovered: Option<(Option<usize>, [f64; 2])>,
}

/// Check the legs between `waypoints` as a vehicle flies them in the terrain frame over
/// `vehicle` (its terrain), against the real `ground`, launched from the ground at `home`
/// (metres east, north). Samples as [`leg_samples`].
pub fn check_terrain_frame(
    waypoints: &[Waypoint],
    ground: &dyn Terrain,
    vehicle: &dyn Terrain,
    spacing_m: u16,
    home: [f64; 2],
) -> Result<TerrainFrameReport, TerrainError> {
    let mut r = TerrainFrameReport {
        spacing_m,
        min_clearance_m: f64::NAN,
        min_clearance_leg: 0,
        min_clearance_east_m: f64::NAN,
        min_clearance_north_m: f64::NAN,
        max_ground_error_m: 0.0,
        home_ground_error_m: f64::NAN,
        uncovered: None,
    };
    let Ok(home_vehicle) = vehicle.height_m(home[0], home[1]) else {
        r.uncovered = Some((None, [home[0], home[1]]));
        return Ok(r);
    };
    r.home_ground_error_m = home_vehicle - ground.height_m(home[0], home[1])?;
    let mut least = f64::INFINITY;
    for (leg, w) in waypoints.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        // The third coordinate runs from h_a to h_b: the height above terrain the target has.
        let ends = (
            [a.east_m, a.north_m, a.alt_terrain_m],
            [b.east_m, b.north_m, b.alt_terrain_m],
        );
        for (e, n, h) in leg_samples(ends.0, ends.1) {
            let model = ground.height_m(e, n)?;
            let Ok(v) = vehicle.height_m(e, n) else {
                r.uncovered.get_or_insert((Some(leg), [e, n]));
                continue;
            };
            r.max_ground_error_m = r.max_ground_error_m.max((v - model).abs());
            let c = h + (v - model) - r.home_ground_error_m;
            if c < least {
                least = c;
                r.min_clearance_m = c;
                r.min_clearance_leg = leg;
                r.min_clearance_east_m = e;
                r.min_clearance_north_m = n;
            }
        }
    }
    Ok(r)
}

impl TerrainFrameReport {
    /// What the user should know before flying the legs in the terrain frame, given the
    /// clearance the legs keep (`altitude.clearance_m − waypoints.tolerance_m`).
    pub fn warnings(&self, floor_m: f64) -> Vec<String> {
        let mut out = Vec::new();
        let grid = format!(
            "its {} m terrain grid (mission.terrain_spacing_m)",
            self.spacing_m
        );
        match self.uncovered {
            Some((None, _)) => out.push(format!(
                "flown in the terrain frame, the vehicle would have no terrain at home on {grid}: the grid square there reaches beyond the terrain model; extend the DEM or fly mission.frame = \"relative\""
            )),
            Some((Some(leg), [e, n])) => out.push(format!(
                "flown in the terrain frame, the vehicle would have no terrain on leg {leg} at {e:.0} m east, {n:.0} m north on {grid}: the grid square there reaches beyond the terrain model, so it would not arm (or would fail over) there; extend the DEM, set mission.terrain_spacing_m to the vehicle's smaller TERRAIN_SPACING, or fly mission.frame = \"relative\""
            )),
            None => {}
        }
        if self.min_clearance_m < floor_m {
            let c = self.min_clearance_m;
            let passes = if c < 0.0 {
                format!("{:.1} m below", -c)
            } else {
                format!("only {c:.1} m above")
            };
            out.push(format!(
                "flown in the terrain frame over {grid}, leg {} passes {passes} the terrain at {:.0} m east, {:.0} m north (the legs keep {floor_m:.1} m; the vehicle's grid is up to {:.1} m off the DEM): set the vehicle's TERRAIN_SPACING finer and mission.terrain_spacing_m to match, raise altitude.clearance_m, or fly mission.frame = \"relative\"",
                self.min_clearance_leg,
                self.min_clearance_east_m,
                self.min_clearance_north_m,
                self.max_ground_error_m
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ground of `base + k·east`, with a `bump` metres high over |east − at| < 10 m, covered
    /// for east < `edge`.
    struct Ground {
        base: f64,
        k: f64,
        bump: f64,
        at: f64,
        edge: f64,
    }

    impl Terrain for Ground {
        fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
            if east_m >= self.edge {
                return Err(TerrainError::NotCovered {
                    east_m,
                    north_m,
                    lat_deg: 0.0,
                    lon_deg: 0.0,
                    what: "test ground".into(),
                });
            }
            let bump = if (east_m - self.at).abs() < 10.0 {
                self.bump
            } else {
                0.0
            };
            Ok(self.base + self.k * east_m + bump)
        }
        fn describe(&self) -> String {
            "test ground".into()
        }
    }

    fn plain(base: f64) -> Ground {
        Ground {
            base,
            k: 0.05,
            bump: 0.0,
            at: 0.0,
            edge: f64::INFINITY,
        }
    }

    /// Waypoints along the east axis at `east` with heights `h` above the ground.
    fn waypoints(east: &[f64], h: &[f64]) -> Vec<Waypoint> {
        east.iter()
            .zip(h)
            .map(|(&e, &h)| Waypoint {
                index: 0,
                map: [e, 0.0],
                east_m: e,
                north_m: 0.0,
                lat_deg: 0.0,
                lon_deg: 0.0,
                alt_amsl_m: f64::NAN,
                alt_terrain_m: h,
                dist_m: e,
                t_s: 0.0,
            })
            .collect()
    }

    #[test]
    fn a_vehicle_ground_off_by_a_constant_flies_the_heights_above_terrain() {
        // The vehicle's terrain 7 m above the model everywhere: home is off by the same, so
        // the heights above terrain are flown exactly, linear along each leg.
        let wps = waypoints(&[0.0, 100.0, 300.0], &[40.0, 80.0, 60.0]);
        let r = check_terrain_frame(&wps, &plain(400.0), &plain(407.0), 30, [0.0, 0.0]).unwrap();
        assert!((r.min_clearance_m - 40.0).abs() < 1e-9, "{r:?}");
        assert_eq!(r.min_clearance_leg, 0);
        assert!((r.max_ground_error_m - 7.0).abs() < 1e-9);
        assert!((r.home_ground_error_m - 7.0).abs() < 1e-9);
        assert_eq!(r.uncovered, None);
    }

    #[test]
    fn a_ridge_the_vehicle_does_not_know_is_flown_that_much_lower() {
        // A 12 m ridge at 250 m east on the real ground that the vehicle's grid missed: the
        // vehicle flies h there (≈ 65 m) and clears the ridge by h − 12.
        let mut ground = plain(400.0);
        ground.bump = 12.0;
        ground.at = 250.0;
        let wps = waypoints(&[0.0, 100.0, 300.0], &[70.0, 80.0, 60.0]);
        let r = check_terrain_frame(&wps, &ground, &plain(400.0), 30, [0.0, 0.0]).unwrap();
        // At 250 m east, u = 0.75 of the leg from 80 to 60 m: h = 65; the ridge starts at 240
        // (u = 0.7, h = 66) and ends at 260 (u = 0.8, h = 64), the least just before 260.
        assert!((r.min_clearance_m - (64.0 - 12.0)).abs() < 0.2, "{r:?}");
        assert_eq!(r.min_clearance_leg, 1);
        assert!((r.min_clearance_east_m - 260.0).abs() <= 1.0 + 1e-9);
        assert!((r.max_ground_error_m - 12.0).abs() < 1e-9);
        let w = r.warnings(57.0);
        assert_eq!(w.len(), 1);
        assert!(
            w[0].contains("leg 1 passes only 52.") && w[0].contains("30 m terrain grid"),
            "{w:?}"
        );
        assert!(r.warnings(50.0).is_empty());
    }

    #[test]
    fn a_vehicle_high_at_home_flies_every_leg_that_much_lower() {
        // The vehicle's terrain 5 m too high at home only (a bump under home): every height
        // above terrain is flown 5 m lower than planned.
        let mut vehicle = plain(400.0);
        vehicle.bump = 5.0;
        vehicle.at = 0.0;
        let wps = waypoints(&[50.0, 150.0], &[40.0, 40.0]);
        let r = check_terrain_frame(&wps, &plain(400.0), &vehicle, 100, [0.0, 0.0]).unwrap();
        assert!((r.min_clearance_m - 35.0).abs() < 1e-9, "{r:?}");
        assert!((r.home_ground_error_m - 5.0).abs() < 1e-9);
    }

    #[test]
    fn where_the_vehicle_has_no_terrain_is_reported() {
        let mut vehicle = plain(400.0);
        vehicle.edge = 180.0;
        let wps = waypoints(&[0.0, 100.0, 300.0], &[40.0, 80.0, 60.0]);
        let r = check_terrain_frame(&wps, &plain(400.0), &vehicle, 100, [0.0, 0.0]).unwrap();
        let (leg, [e, _]) = r.uncovered.unwrap();
        assert_eq!(leg, Some(1));
        assert!((180.0..181.0).contains(&e), "{e}");
        assert!(
            r.warnings(0.0)[0].contains("no terrain on leg 1 at 180 m east"),
            "{:?}",
            r.warnings(0.0)
        );
        // The covered part is still checked.
        assert!((r.min_clearance_m - 40.0).abs() < 1e-9);

        vehicle.edge = -1.0;
        let r = check_terrain_frame(&wps, &plain(400.0), &vehicle, 100, [0.0, 0.0]).unwrap();
        assert_eq!(r.uncovered, Some((None, [0.0, 0.0])));
        assert!(r.min_clearance_m.is_nan());
        assert!(r.warnings(57.0)[0].contains("no terrain at home"));
    }
}
