//! Terrain height models behind one trait: analytic bumps, regular grids (SRTM `.hgt`,
//! ESRI `.asc`, GeoTIFF) and scattered points triangulated with Delaunay (paper §4.1–4.3).
//!
//! Every model answers in the mission's map: heights are metres above mean sea level under a
//! map point given in metres east and north of the origin.

use std::path::PathBuf;

use serde::Deserialize;

use crate::geo::MapFrame;
use crate::risk::{Shape, Source};

/// Why a height could not be given.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TerrainError {
    /// The point lies outside every loaded tile or grid.
    #[error("terrain does not cover {east_m:.1} m east, {north_m:.1} m north (lat {lat_deg:.6}, lon {lon_deg:.6}): {what}")]
    NotCovered {
        /// Metres east of the origin.
        east_m: f64,
        /// Metres north of the origin.
        north_m: f64,
        /// Latitude of the point.
        lat_deg: f64,
        /// Longitude of the point.
        lon_deg: f64,
        /// Which model, and what it covers.
        what: String,
    },
    /// The model has no height there (an SRTM void, an ESRI NODATA cell).
    #[error("terrain has a void at lat {lat_deg:.6}, lon {lon_deg:.6} in {what}")]
    Void {
        /// Latitude of the point.
        lat_deg: f64,
        /// Longitude of the point.
        lon_deg: f64,
        /// Which file.
        what: String,
    },
    /// A terrain file is missing, truncated or malformed.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong with it, and what to do.
        message: String,
    },
}

/// A height model of the ground under the mission.
pub trait Terrain: Send + Sync {
    /// Height above mean sea level (metres) under the map point `east_m`, `north_m` (metres
    /// from the origin).
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError>;

    /// A short description for messages and summaries ("SRTM N47E008.hgt", "flat at 488 m").
    fn describe(&self) -> String;
}

/// `[[terrain.bump]]`: an analytic relief term of the same form as a hazard, height in map units.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BumpSpec {
    /// Centre, map units.
    pub center: [f64; 2],
    /// Peak scale a (height at the centre is a / b for the rational shape).
    pub a: f64,
    /// b > 0 for the rational shape.
    #[serde(default = "one")]
    pub b: f64,
    /// Inverse width along the rotated u axis.
    #[serde(default = "one")]
    pub c: f64,
    /// Inverse width along the rotated v axis.
    #[serde(default = "one")]
    pub d: f64,
    /// Rotation of the axes, degrees.
    #[serde(default)]
    pub rotation_deg: f64,
    /// "rational" (default) or "gaussian".
    #[serde(default)]
    pub shape: Shape,
}

fn one() -> f64 {
    1.0
}

/// The `[terrain]` table of a mission file.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// A DEM file (.hgt, .asc, .tif, .csv/.xyz) or a folder of SRTM tiles, relative to the
    /// mission file.
    pub file: Option<PathBuf>,
    /// Several DEM files (SRTM tiles along a long route).
    #[serde(default)]
    pub files: Vec<PathBuf>,
    /// Analytic relief added on top of the base height (the origin's altitude when no file).
    #[serde(default)]
    pub bump: Vec<BumpSpec>,
}

/// Flat ground plus analytic bumps: h = alt₀ + unit_m · Σ bumpᵢ(x, y), x, y in map units.
#[derive(Debug, Clone)]
pub struct Analytic {
    base_m: f64,
    unit_m: f64,
    bumps: Vec<Source>,
}

impl Analytic {
    /// Flat ground at `base_m` AMSL with the given bumps (heights in map units of `frame`).
    pub fn new(frame: &MapFrame, base_m: f64, bumps: Vec<Source>) -> Self {
        Analytic {
            base_m,
            unit_m: frame.unit_m,
            bumps,
        }
    }
}

impl Terrain for Analytic {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
        let p = [east_m / self.unit_m, north_m / self.unit_m];
        Ok(self.base_m + self.unit_m * self.bumps.iter().map(|b| b.value(p)).sum::<f64>())
    }

    fn describe(&self) -> String {
        if self.bumps.is_empty() {
            format!("flat at {:.1} m AMSL", self.base_m)
        } else {
            format!(
                "{} analytic bumps over {:.1} m AMSL",
                self.bumps.len(),
                self.base_m
            )
        }
    }
}
