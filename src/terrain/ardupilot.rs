//! The ground as an ArduPilot vehicle knows it: the heights a ground station serves it on its
//! terrain grid ([`grid`]: `libraries/AP_Terrain`'s layout), and [`VehicleGround`], the height
//! model the vehicle interpolates from them (`AP_Terrain::height_amsl`).
//!
//! One rule makes a served height, [`served_height`]: the link's terrain server sends it and
//! [`VehicleGround`] reads it back, so what the planner checks a terrain-frame mission against
//! is exactly what the vehicle is given.

pub mod grid;

use crate::geo::MapFrame;

use super::{Terrain, TerrainError};
use grid::{grid_info, place, point_latlon};

/// The height (metres AMSL) a TERRAIN_DATA carries for a point whose model height is `h`:
/// rounded to the metre, and none beyond int16 or for a non-finite height.
pub fn served_height(h: f64) -> Option<i16> {
    let h = h.round();
    (h.is_finite() && (f64::from(i16::MIN)..=f64::from(i16::MAX)).contains(&h)).then_some(h as i16)
}

/// The model's height at a latitude and longitude (degrees), through the map frame: `None`
/// where the model has none (outside it, a void) or the result is not finite.
pub fn height_at_latlon(
    terrain: &dyn Terrain,
    frame: &MapFrame,
    lat_deg: f64,
    lon_deg: f64,
) -> Option<f64> {
    if !(lat_deg.is_finite() && lon_deg.is_finite()) {
        return None;
    }
    let (east_m, north_m) = frame.local.latlon_to_map(lat_deg, lon_deg);
    terrain
        .height_m(east_m, north_m)
        .ok()
        .filter(|h| h.is_finite())
}

/// The terrain a vehicle with `TERRAIN_SPACING` = `spacing` holds once it has been served
/// from `ground`: the grid points of its blocks at the served heights (rounded to the metre),
/// interpolated bilinearly inside the grid square as `AP_Terrain::height_amsl` does
/// (`calculate_grid_info`, then h00…h11 weighted by frac_x north and frac_y east). A square
/// with any corner the ground model does not cover has no height: the vehicle would have no
/// data there.
pub struct VehicleGround<'a> {
    ground: &'a dyn Terrain,
    frame: &'a MapFrame,
    spacing: u16,
}

impl<'a> VehicleGround<'a> {
    /// The vehicle's view of `ground` (in the mission's map `frame`) at grid `spacing` metres
    /// (ArduPilot's TERRAIN_SPACING, at least 1).
    pub fn new(ground: &'a dyn Terrain, frame: &'a MapFrame, spacing: u16) -> Self {
        VehicleGround {
            ground,
            frame,
            spacing: spacing.max(1),
        }
    }

    /// The grid spacing, metres.
    pub fn spacing(&self) -> u16 {
        self.spacing
    }

    /// The served height of grid point (x north, y east) of the block at `p`.
    fn point(&self, p: grid::Place, x: u32, y: u32) -> Option<f64> {
        let (lat, lon) = point_latlon(p, self.spacing, x, y)?;
        served_height(height_at_latlon(self.ground, self.frame, lat, lon)?).map(f64::from)
    }
}

impl Terrain for VehicleGround<'_> {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
        let (lat_deg, lon_deg) = self.frame.local.map_to_latlon(east_m, north_m);
        let missing = || TerrainError::NotCovered {
            east_m,
            north_m,
            lat_deg,
            lon_deg,
            what: self.describe(),
        };
        // The vehicle's position is in 1e-7 degrees.
        let (lat_e7, lon_e7) = ((lat_deg * 1e7).round(), (lon_deg * 1e7).round());
        if !(lat_e7.abs() <= 9e8 && lon_e7.abs() <= 1.8e9) {
            return Err(missing());
        }
        let info = grid_info(lat_e7 as i32, lon_e7 as i32, self.spacing).ok_or_else(missing)?;
        let p = place(info.block).map_err(|_| missing())?;
        let (x, y) = (info.idx_x, info.idx_y);
        let h = |dx, dy| self.point(p, x + dx, y + dy).ok_or_else(missing);
        let (h00, h01, h10, h11) = (h(0, 0)?, h(0, 1)?, h(1, 0)?, h(1, 1)?);
        let avg1 = (1.0 - info.frac_x) * h00 + info.frac_x * h10;
        let avg2 = (1.0 - info.frac_x) * h01 + info.frac_x * h11;
        Ok((1.0 - info.frac_y) * avg1 + info.frac_y * avg2)
    }

    fn describe(&self) -> String {
        format!(
            "{} as served on the vehicle's {} m terrain grid",
            self.ground.describe(),
            self.spacing
        )
    }
}

#[cfg(test)]
mod tests;
