//! Regular latitude/longitude grids (SRTM, ESRI ASCII, GeoTIFF) with bilinear interpolation,
//! and the adapter that puts one or several of them under the mission's map.
//!
//! A grid holds samples at the nodes of a regular lattice in degrees, row 0 the northernmost,
//! as every one of these formats stores them. Heights between nodes are bilinear in latitude
//! and longitude, so a height field that is affine in (lat, lon) is reproduced exactly.

use std::sync::OnceLock;

use super::{Terrain, TerrainError};
use crate::geo::{LocalFrame, MapFrame};

/// A height sample type stored in a grid file (kept as stored to save memory: a 1″ SRTM tile
/// is 26 MB as `i16`, twice that as `f32`).
pub trait Sample: Copy + PartialEq + Send + Sync + 'static {
    /// The height in metres.
    fn to_f64(self) -> f64;
    /// Whether this is a NaN (always a void, whatever the NODATA value).
    fn is_nan(self) -> bool {
        false
    }
}

impl Sample for i16 {
    fn to_f64(self) -> f64 {
        self.into()
    }
}
impl Sample for u16 {
    fn to_f64(self) -> f64 {
        self.into()
    }
}
impl Sample for i32 {
    fn to_f64(self) -> f64 {
        self.into()
    }
}
impl Sample for f32 {
    fn to_f64(self) -> f64 {
        self.into()
    }
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
}
impl Sample for f64 {
    fn to_f64(self) -> f64 {
        self
    }
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
}

/// A latitude/longitude rectangle, degrees, edges included.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLonBox {
    /// Southern edge, degrees north.
    pub south: f64,
    /// Northern edge, degrees north.
    pub north: f64,
    /// Western edge, degrees east.
    pub west: f64,
    /// Eastern edge, degrees east.
    pub east: f64,
}

/// Slack for points on a box edge, degrees (about 0.1 mm): a query exactly on a tile edge
/// must not fall between two tiles through rounding in the map projection.
const EDGE_DEG: f64 = 1e-9;

/// The least bilinear weight at which a void corner spoils a point (below: rounding).
const VOID_WEIGHT: f64 = 1e-9;

impl LatLonBox {
    /// Whether (lat, lon) lies in the box (longitudes also one turn east, for boxes past 180°).
    #[inline]
    pub fn contains(&self, lat: f64, lon: f64) -> bool {
        let lon = if lon < self.west - EDGE_DEG {
            lon + 360.0
        } else {
            lon
        };
        lat >= self.south - EDGE_DEG
            && lat <= self.north + EDGE_DEG
            && lon >= self.west - EDGE_DEG
            && lon <= self.east + EDGE_DEG
    }

    /// "lat 47.0000..48.0000, lon 8.0000..9.0000", for messages.
    pub fn describe(&self) -> String {
        format!(
            "lat {:.4}..{:.4}, lon {:.4}..{:.4}",
            self.south, self.north, self.west, self.east
        )
    }
}

/// Why a lat/lon model gave no height.
#[derive(Debug, Clone, PartialEq)]
pub enum Miss {
    /// The point is outside the model.
    Outside,
    /// A sample that the point depends on is a void (NODATA).
    Void,
    /// The model's file could not be read (a tile loaded on first use).
    Failed(TerrainError),
}

/// A height model in latitude and longitude: one grid, or an SRTM tile read on first use.
pub trait Surface: Send + Sync {
    /// Height AMSL in metres at (lat, lon), degrees.
    fn lookup(&self, lat: f64, lon: f64) -> Result<f64, Miss>;
    /// What the model covers.
    fn bounds(&self) -> LatLonBox;
    /// The model's name for messages ("SRTM N47E008.hgt").
    fn name(&self) -> &str;
    /// The lattice and its samples (row-major, row 0 north, voids NaN) when the model is one
    /// grid in memory, for `[[risk_map]]`, which splines the samples themselves.
    fn samples(&self) -> Option<(Lattice, Vec<f64>)> {
        None
    }
}

/// The lattice of a grid: where its samples are, in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    /// Samples per row (west to east).
    pub ncols: usize,
    /// Rows (north to south).
    pub nrows: usize,
    /// Latitude of row 0's samples (the northernmost), degrees.
    pub lat_north: f64,
    /// Longitude of column 0's samples (the westernmost), degrees.
    pub lon_west: f64,
    /// Row spacing, degrees (> 0; rows run south).
    pub dlat: f64,
    /// Column spacing, degrees (> 0).
    pub dlon: f64,
    /// How far past the outer samples, in cells, the grid still answers with the edge value:
    /// 0 for grids whose outer samples are the edges (SRTM), ½ for cell-registered grids
    /// (ESRI `xllcorner`, GeoTIFF PixelIsArea), whose declared extent is half a cell wider.
    pub margin: f64,
}

/// A regular lat/lon grid of heights with bilinear interpolation.
#[derive(Debug, Clone)]
pub struct GeoGrid<T> {
    name: String,
    at: Lattice,
    nodata: Option<T>,
    values: Vec<T>,
    bounds: LatLonBox,
}

impl<T: Sample> GeoGrid<T> {
    /// A grid named `name` (for messages) with `values` row-major, row 0 north, and `nodata`
    /// marking voids. Fails with a message when the lattice is not usable.
    pub fn new(
        name: String,
        at: Lattice,
        nodata: Option<T>,
        values: Vec<T>,
    ) -> Result<Self, String> {
        if at.ncols < 2 || at.nrows < 2 {
            return Err(format!(
                "the grid is {}×{} samples; interpolation needs at least 2×2",
                at.ncols, at.nrows
            ));
        }
        if values.len() != at.ncols * at.nrows {
            return Err(format!(
                "the grid should have {}×{} = {} samples but has {}",
                at.ncols,
                at.nrows,
                at.ncols * at.nrows,
                values.len()
            ));
        }
        // An infinite sample is no height, and would make every height beside it infinite.
        if let Some(i) = values
            .iter()
            .position(|&v| v.to_f64().is_infinite() && nodata != Some(v))
        {
            return Err(format!(
                "the sample at row {}, column {} is {}, not a height; mark voids with NODATA \
                 instead",
                i / at.ncols,
                i % at.ncols,
                values[i].to_f64()
            ));
        }
        let spacing_ok = |d: f64| d.is_finite() && d > 0.0;
        if !spacing_ok(at.dlat) || !spacing_ok(at.dlon) {
            return Err(format!(
                "the cell size ({} × {} degrees) must be positive and finite",
                at.dlon, at.dlat
            ));
        }
        let bounds = LatLonBox {
            north: at.lat_north + at.margin * at.dlat,
            south: at.lat_north - (at.nrows as f64 - 1.0 + at.margin) * at.dlat,
            west: at.lon_west - at.margin * at.dlon,
            east: at.lon_west + (at.ncols as f64 - 1.0 + at.margin) * at.dlon,
        };
        let finite = [bounds.north, bounds.south, bounds.west, bounds.east]
            .iter()
            .all(|v| v.is_finite());
        if !finite
            || bounds.south < -90.0 - 1e-6
            || bounds.north > 90.0 + 1e-6
            || bounds.west < -180.0 - 1e-6
            || bounds.east > 360.0 + 1e-6
        {
            return Err(format!(
                "the grid would span {}, which is not latitude/longitude in degrees: only \
                 geographic (WGS-84 lat/lon) grids are read; reproject with \
                 `gdalwarp -t_srs EPSG:4326`",
                bounds.describe()
            ));
        }
        Ok(GeoGrid {
            name,
            at,
            nodata,
            values,
            bounds,
        })
    }

    /// The lattice.
    pub fn lattice(&self) -> &Lattice {
        &self.at
    }

    /// The sample in row `row` (0 = north), column `col` (0 = west), or `None` for a void.
    pub fn sample(&self, row: usize, col: usize) -> Option<f64> {
        let v = self.values[row * self.at.ncols + col];
        (!self.is_void(v)).then(|| v.to_f64())
    }

    #[inline]
    fn is_void(&self, v: T) -> bool {
        v.is_nan() || self.nodata == Some(v)
    }
}

impl<T: Sample> Surface for GeoGrid<T> {
    #[inline]
    fn lookup(&self, lat: f64, lon: f64) -> Result<f64, Miss> {
        if !self.bounds.contains(lat, lon) {
            return Err(Miss::Outside);
        }
        let at = &self.at;
        let lon = if lon < self.bounds.west - EDGE_DEG {
            lon + 360.0
        } else {
            lon
        };
        // Fractional column and row; within the margin the edge sample answers.
        let last_c = (at.ncols - 1) as f64;
        let last_r = (at.nrows - 1) as f64;
        let x = ((lon - at.lon_west) / at.dlon).clamp(0.0, last_c);
        let y = ((at.lat_north - lat) / at.dlat).clamp(0.0, last_r);
        let c = (x.floor() as usize).min(at.ncols - 2);
        let r = (y.floor() as usize).min(at.nrows - 2);
        let (tx, ty) = (x - c as f64, y - r as f64);
        let i = r * at.ncols + c;
        let corners = [
            (self.values[i], (1.0 - tx) * (1.0 - ty)),
            (self.values[i + 1], tx * (1.0 - ty)),
            (self.values[i + at.ncols], (1.0 - tx) * ty),
            (self.values[i + at.ncols + 1], tx * ty),
        ];
        let (mut h, mut sum) = (0.0, 0.0);
        for (v, w) in corners {
            if self.is_void(v) {
                // A void counts only where it has weight: a point on a good sample or edge
                // next to a void still has a height, even when the map projection's rounding
                // leaves the void a weight of 1e-12.
                if w > VOID_WEIGHT {
                    return Err(Miss::Void);
                }
            } else {
                h += w * v.to_f64();
                sum += w;
            }
        }
        Ok(h / sum)
    }

    fn bounds(&self) -> LatLonBox {
        self.bounds
    }

    fn name(&self) -> &str {
        &self.name
    }

    fn samples(&self) -> Option<(Lattice, Vec<f64>)> {
        let values = self
            .values
            .iter()
            .map(|&v| {
                if self.is_void(v) {
                    f64::NAN
                } else {
                    v.to_f64()
                }
            })
            .collect();
        Some((self.at, values))
    }
}

/// A surface read from its file the first time a point needs it, so that a folder of many
/// SRTM tiles costs only the tiles that the route crosses. Its name and bounds are known
/// (and its file checked) up front.
pub struct Deferred<S> {
    name: String,
    bounds: LatLonBox,
    read: Box<dyn Fn() -> Result<S, TerrainError> + Send + Sync>,
    cell: OnceLock<Result<S, TerrainError>>,
}

impl<S: Surface> Deferred<S> {
    /// A surface named `name` covering `bounds`, read by `read` on first use.
    pub fn new(
        name: String,
        bounds: LatLonBox,
        read: Box<dyn Fn() -> Result<S, TerrainError> + Send + Sync>,
    ) -> Self {
        Deferred {
            name,
            bounds,
            read,
            cell: OnceLock::new(),
        }
    }
}

impl<S: Surface> Surface for Deferred<S> {
    fn lookup(&self, lat: f64, lon: f64) -> Result<f64, Miss> {
        match self.cell.get_or_init(|| (self.read)()) {
            Ok(s) => s.lookup(lat, lon),
            Err(e) => Err(Miss::Failed(e.clone())),
        }
    }

    fn bounds(&self) -> LatLonBox {
        self.bounds
    }

    fn name(&self) -> &str {
        &self.name
    }
}

/// One or several lat/lon surfaces under the mission's map: a map point is turned into
/// latitude and longitude and answered by the first surface that covers it.
pub struct GridTerrain {
    frame: LocalFrame,
    tiles: Vec<Box<dyn Surface>>,
    what: String,
    coverage: String,
}

impl GridTerrain {
    /// The surfaces `tiles` (tried in order) under `frame`; `what` names them for
    /// [`Terrain::describe`] ("SRTM N47E008.hgt", "3 SRTM tiles from dem/").
    pub fn new(frame: &MapFrame, tiles: Vec<Box<dyn Surface>>, what: String) -> Self {
        let coverage = if tiles.is_empty() {
            format!("{what} covers nothing")
        } else if tiles.len() <= 4 {
            let each: Vec<String> = tiles
                .iter()
                .map(|t| format!("{} covers {}", t.name(), t.bounds().describe()))
                .collect();
            each.join("; ")
        } else {
            let b = tiles.iter().map(|t| t.bounds()).fold(
                LatLonBox {
                    south: f64::INFINITY,
                    north: f64::NEG_INFINITY,
                    west: f64::INFINITY,
                    east: f64::NEG_INFINITY,
                },
                |a, b| LatLonBox {
                    south: a.south.min(b.south),
                    north: a.north.max(b.north),
                    west: a.west.min(b.west),
                    east: a.east.max(b.east),
                },
            );
            format!(
                "{what}: {} tiles within {} (with gaps where a tile is missing)",
                tiles.len(),
                b.describe()
            )
        };
        GridTerrain {
            frame: frame.local,
            tiles,
            what,
            coverage,
        }
    }
}

impl Terrain for GridTerrain {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
        let (lat, lon) = self.frame.map_to_latlon(east_m, north_m);
        for tile in &self.tiles {
            if !tile.bounds().contains(lat, lon) {
                continue;
            }
            match tile.lookup(lat, lon) {
                Ok(h) => return Ok(h),
                Err(Miss::Outside) => continue,
                Err(Miss::Void) => {
                    return Err(TerrainError::Void {
                        east_m,
                        north_m,
                        lat_deg: lat,
                        lon_deg: lon,
                        what: tile.name().to_string(),
                    })
                }
                Err(Miss::Failed(e)) => return Err(e),
            }
        }
        Err(TerrainError::NotCovered {
            east_m,
            north_m,
            lat_deg: lat,
            lon_deg: lon,
            what: self.coverage.clone(),
        })
    }

    fn describe(&self) -> String {
        self.what.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(values: Vec<f64>, ncols: usize, margin: f64) -> GeoGrid<f64> {
        let nrows = values.len() / ncols;
        GeoGrid::new(
            "test".into(),
            Lattice {
                ncols,
                nrows,
                lat_north: 10.0,
                lon_west: 20.0,
                dlat: 0.5,
                dlon: 0.25,
                margin,
            },
            Some(-1.0),
            values,
        )
        .unwrap()
    }

    #[test]
    fn bilinear_matches_a_hand_computation() {
        // Row 0 (lat 10) = [0, 10], row 1 (lat 9.5) = [20, 60].
        let g = grid(vec![0.0, 10.0, 20.0, 60.0], 2, 0.0);
        // tx = 0.25, ty = 0.5: 0.375·0 + 0.125·10 + 0.375·20 + 0.125·60 = 16.25.
        let h = g.lookup(9.75, 20.0625).unwrap();
        assert!((h - 16.25).abs() < 1e-12, "{h}");
        assert_eq!(g.lookup(10.0, 20.0).unwrap(), 0.0);
        assert_eq!(g.lookup(9.5, 20.25).unwrap(), 60.0);
        assert_eq!(g.lookup(10.1, 20.0), Err(Miss::Outside));
        assert_eq!(g.lookup(9.75, 20.26), Err(Miss::Outside));
    }

    #[test]
    fn margin_answers_with_the_edge_value() {
        let g = grid(vec![0.0, 10.0, 20.0, 60.0], 2, 0.5);
        assert_eq!(g.bounds().north, 10.25);
        assert_eq!(g.lookup(10.2, 19.9).unwrap(), 0.0);
        assert_eq!(g.lookup(9.3, 20.3).unwrap(), 60.0);
        assert_eq!(g.lookup(10.3, 20.0), Err(Miss::Outside));
    }

    #[test]
    fn a_void_counts_only_where_it_has_weight() {
        let g = grid(vec![0.0, 10.0, -1.0, 30.0, 40.0, 50.0], 3, 0.0);
        assert_eq!(g.lookup(9.75, 20.3), Err(Miss::Void));
        // On the column through (0, 1) and (1, 1): the void at (0, 2) has no weight.
        assert_eq!(g.lookup(9.75, 20.25).unwrap(), 25.0);
        assert_eq!(g.sample(0, 2), None);
        assert_eq!(g.sample(1, 2), Some(50.0));
    }

    #[test]
    fn nan_is_a_void_and_bad_lattices_are_refused() {
        let g = grid(vec![0.0, f64::NAN, 2.0, 3.0], 2, 0.0);
        assert_eq!(g.lookup(9.9, 20.2), Err(Miss::Void));
        let bad = |ncols, nrows, dlat, lat_north| {
            GeoGrid::new(
                "t".into(),
                Lattice {
                    ncols,
                    nrows,
                    lat_north,
                    lon_west: 0.0,
                    dlat,
                    dlon: 1.0,
                    margin: 0.0,
                },
                None,
                vec![0i16; ncols * nrows],
            )
            .unwrap_err()
        };
        assert!(bad(1, 5, 1.0, 10.0).contains("at least 2×2"));
        assert!(bad(2, 2, -1.0, 10.0).contains("positive"));
        assert!(bad(2, 2, 1.0, 1_250_000.0).contains("not latitude/longitude"));
    }
}
