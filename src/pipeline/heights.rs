//! The bridge from a planned mission's terrain model to the link's terrain server: heights
//! under latitudes and longitudes, through the mission's map frame.

use std::sync::Arc;

use super::Planned;
use crate::geo::MapFrame;
use crate::link::HeightSource;
use crate::terrain::ardupilot::height_at_latlon;
use crate::terrain::grid::Surface;
use crate::terrain::Terrain;

/// A mission's terrain model seen from the world: a latitude and longitude become the map
/// point under them (the frame's tangent plane, metres east and north of the origin), and the
/// model's height there is the answer; a point the model does not cover (or a void) has none.
pub struct TerrainHeights {
    /// The height model.
    pub terrain: Arc<dyn Terrain>,
    /// Where the model's map is in the world.
    pub frame: MapFrame,
}

impl HeightSource for TerrainHeights {
    fn height_amsl(&self, lat_deg: f64, lon_deg: f64) -> Option<f64> {
        height_at_latlon(self.terrain.as_ref(), &self.frame, lat_deg, lon_deg)
    }
}

/// The height source for the terrain server of a planned mission: its own terrain model.
pub fn height_source(planned: &Planned) -> Arc<dyn HeightSource> {
    Arc::new(TerrainHeights {
        terrain: planned.terrain.clone(),
        frame: planned.spec.frame,
    })
}

/// The height source of a checked mission without planning it: its terrain model, loaded.
pub fn mission_heights(
    spec: &crate::spec::MissionSpec,
) -> Result<Arc<dyn HeightSource>, super::PipelineError> {
    let origin = spec.frame.local.origin();
    let terrain = crate::terrain::load(&spec.terrain, &spec.frame, origin.alt_m, spec.dir())
        .map_err(|source| super::PipelineError::Terrain {
            file: spec.file.clone(),
            source,
        })?;
    Ok(Arc::new(TerrainHeights {
        terrain: Arc::from(terrain),
        frame: spec.frame,
    }))
}

/// A DEM's grids seen from the world, without a mission: each latitude and longitude is
/// answered by the first grid that has a height there.
pub struct DemHeights {
    /// The grids, in the order tried.
    pub grids: Vec<Box<dyn Surface>>,
}

impl HeightSource for DemHeights {
    fn height_amsl(&self, lat_deg: f64, lon_deg: f64) -> Option<f64> {
        if !(lat_deg.is_finite() && lon_deg.is_finite()) {
            return None;
        }
        self.grids
            .iter()
            .find_map(|g| g.lookup(lat_deg, lon_deg).ok())
            .filter(|h| h.is_finite())
    }
}

/// The height source of a DEM file or a folder of tiles on its own (`mavplan terrain
/// --terrain`): its grids in their own latitudes and longitudes.
pub fn dem_heights(path: &std::path::Path) -> Result<Arc<dyn HeightSource>, super::PipelineError> {
    let grids = crate::terrain::surfaces(path).map_err(|source| super::PipelineError::Terrain {
        file: path.to_path_buf(),
        source,
    })?;
    Ok(Arc::new(DemHeights { grids }))
}
