//! Terrain height models behind one trait: analytic bumps, regular grids (SRTM `.hgt`,
//! ESRI `.asc`, GeoTIFF) and scattered points triangulated with Delaunay (paper §4.1–4.3).
//!
//! Every model answers in the mission's map: heights are metres above mean sea level under a
//! map point given in metres east and north of the origin. [`load`] builds the model that a
//! mission's `[terrain]` table asks for:
//!
//! - no file: flat at the origin's altitude;
//! - `file = "N47E008.hgt"`: an SRTM tile ([`srtm`]); `"dem.asc"`: an ESRI ASCII grid ([`asc`]);
//!   `"dem.tif"`: a single-band geographic GeoTIFF ([`geotiff`]); `"points.csv"` or `".xyz"`:
//!   scattered points on a Delaunay triangulation ([`tin`], the paper's §4);
//! - `file = "dem/"` (a folder) or `files = [...]`: several grids (SRTM tiles along a long
//!   route), each point answered by the tile that covers it; SRTM tiles are checked now and
//!   read when the route first needs them;
//! - `[[terrain.bump]]`: analytic relief added on top of any of these.
//!
//! Grids are interpolated bilinearly in latitude and longitude, point sets barycentrically.

pub mod ardupilot;
pub mod asc;
pub mod geotiff;
pub mod grid;
pub mod srtm;
pub mod tin;

use std::path::{Path, PathBuf};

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
    #[error("terrain has a void (no data) at {east_m:.1} m east, {north_m:.1} m north (lat {lat_deg:.6}, lon {lon_deg:.6}) in {what}: fill the voids (e.g. `gdal_fillnodata.py`) or use a void-filled DEM")]
    Void {
        /// Metres east of the origin.
        east_m: f64,
        /// Metres north of the origin.
        north_m: f64,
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
    /// The `[terrain]` table asks for something impossible.
    #[error("{key}: {message}")]
    Spec {
        /// The key (`terrain.files`, `terrain.bump[1].b`).
        key: String,
        /// What is wrong, and what to write instead.
        message: String,
    },
}

/// A [`TerrainError::File`] for `path`.
pub(crate) fn file_error(path: &Path, message: String) -> TerrainError {
    TerrainError::File {
        path: path.to_path_buf(),
        message,
    }
}

/// A [`TerrainError::File`] for a file that could not be opened or read.
pub(crate) fn read_error(path: &Path, e: &std::io::Error) -> TerrainError {
    let message = match e.kind() {
        std::io::ErrorKind::NotFound => {
            "not found (paths in [terrain] are relative to the mission file's folder)".to_string()
        }
        std::io::ErrorKind::InvalidData => {
            format!("is not a text file ({e}); check the file's type")
        }
        _ => format!("cannot be read: {e}"),
    };
    file_error(path, message)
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
    /// A DEM file (.hgt, .asc, .tif, .csv/.xyz) or a folder of grid tiles (its .hgt, .asc,
    /// .tif files), relative to the mission file's folder.
    pub file: Option<PathBuf>,
    /// Several grid files or folders (SRTM tiles along a long route); not with `file`.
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

/// A file model with analytic bumps on top: h = ground(x, y) + unit_m · Σ bumpᵢ(x, y).
pub struct Layered {
    ground: Box<dyn Terrain>,
    relief: Analytic,
}

impl Layered {
    /// `ground` with the bumps of `relief` (an [`Analytic`] on a zero base) added.
    pub fn new(ground: Box<dyn Terrain>, relief: Analytic) -> Self {
        Layered { ground, relief }
    }
}

impl Terrain for Layered {
    fn height_m(&self, east_m: f64, north_m: f64) -> Result<f64, TerrainError> {
        Ok(self.ground.height_m(east_m, north_m)? + self.relief.height_m(east_m, north_m)?)
    }

    fn describe(&self) -> String {
        format!(
            "{} + {} analytic bumps",
            self.ground.describe(),
            self.relief.bumps.len()
        )
    }
}

/// The bumps of a `[terrain]` table as height terms, each number checked.
pub fn bumps(spec: &TerrainSpec) -> Result<Vec<Source>, TerrainError> {
    spec.bump
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let bad = |k: &str, m: &str| TerrainError::Spec {
                key: format!("terrain.bump[{i}].{k}"),
                message: m.to_string(),
            };
            for (k, v) in [
                ("center", b.center[0]),
                ("center", b.center[1]),
                ("a", b.a),
                ("b", b.b),
                ("c", b.c),
                ("d", b.d),
                ("rotation_deg", b.rotation_deg),
            ] {
                if !v.is_finite() {
                    return Err(bad(k, "must be a finite number"));
                }
            }
            if b.c < 0.0 || b.d < 0.0 {
                let k = if b.c < 0.0 { "c" } else { "d" };
                return Err(bad(k, "must be ≥ 0 (it is an inverse width)"));
            }
            if b.shape == Shape::Rational && b.b <= 0.0 {
                return Err(bad(
                    "b",
                    "must be > 0 for the rational shape a / (b + c u² + d v²)",
                ));
            }
            Ok(Source::new(
                b.center,
                b.a,
                b.b,
                b.c,
                b.d,
                b.rotation_deg,
                b.shape,
            ))
        })
        .collect()
}

/// Grid files that a folder holds, by extension, sorted by name.
const GRID_EXTENSIONS: [&str; 4] = ["hgt", "asc", "tif", "tiff"];

fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// The grid files of a folder, sorted by name.
fn folder_tiles(dir: &Path) -> Result<Vec<PathBuf>, TerrainError> {
    let entries = std::fs::read_dir(dir).map_err(|e| read_error(dir, &e))?;
    let mut tiles = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| read_error(dir, &e))?.path();
        if path.is_file() && GRID_EXTENSIONS.contains(&extension(&path).as_str()) {
            tiles.push(path);
        }
    }
    tiles.sort();
    if tiles.is_empty() {
        return Err(file_error(
            dir,
            "the folder holds no DEM tiles (.hgt, .asc, .tif); point sets (.csv, .xyz) must be \
             given alone as `file`"
                .into(),
        ));
    }
    Ok(tiles)
}

/// One grid of a mosaic: SRTM tiles are read on first use, other grids now.
fn tile(path: &Path) -> Result<Box<dyn grid::Surface>, TerrainError> {
    if !path.exists() {
        return Err(read_error(
            path,
            &std::io::Error::from(std::io::ErrorKind::NotFound),
        ));
    }
    match extension(path).as_str() {
        "hgt" => srtm::defer_hgt(path),
        "asc" => Ok(Box::new(asc::read_asc(path)?)),
        "tif" | "tiff" => geotiff::read_tif(path),
        "csv" | "xyz" => Err(file_error(
            path,
            "a point set is triangulated in a mission's map: it cannot be one of several \
             tiles, nor served without its mission (give it alone as `file`)"
                .into(),
        )),
        _ => Err(unknown_type(path)),
    }
}

/// The grids of a DEM file or a folder of tiles in their own latitudes and longitudes, with
/// no map: what a vehicle can be served from without a mission. Point sets (.csv, .xyz) are
/// triangulated in a mission's map and are refused here.
pub fn surfaces(path: &Path) -> Result<Vec<Box<dyn grid::Surface>>, TerrainError> {
    if path.is_dir() {
        return folder_tiles(path)?.iter().map(|p| tile(p)).collect();
    }
    tile(path).map(|t| vec![t])
}

fn unknown_type(path: &Path) -> TerrainError {
    let ext = extension(path);
    let message = if ["zip", "gz", "bz2", "xz", "7z"].contains(&ext.as_str()) {
        "is compressed: unpack it first (SRTM tiles come as N47E008.hgt.zip)".to_string()
    } else {
        format!(
            "has an unknown terrain type `.{ext}`: use an SRTM .hgt tile, an ESRI ASCII .asc \
             grid, a GeoTIFF .tif, a .csv/.xyz point set, or a folder of tiles"
        )
    };
    file_error(path, message)
}

fn mosaic(
    frame: &MapFrame,
    paths: &[PathBuf],
    what: String,
) -> Result<Box<dyn Terrain>, TerrainError> {
    let tiles = paths
        .iter()
        .map(|p| tile(p))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Box::new(grid::GridTerrain::new(frame, tiles, what)))
}

/// The model of one `file`: a grid, a point set, or a folder of tiles.
fn open_file(path: &Path, frame: &MapFrame) -> Result<Box<dyn Terrain>, TerrainError> {
    if path.is_dir() {
        let tiles = folder_tiles(path)?;
        let what = format!("{} DEM tiles from {}", tiles.len(), path.display());
        return mosaic(frame, &tiles, what);
    }
    if !path.exists() {
        return Err(read_error(
            path,
            &std::io::Error::from(std::io::ErrorKind::NotFound),
        ));
    }
    let single = |s: Box<dyn grid::Surface>| -> Box<dyn Terrain> {
        let what = s.name().to_string();
        Box::new(grid::GridTerrain::new(frame, vec![s], what))
    };
    match extension(path).as_str() {
        "hgt" => Ok(single(Box::new(srtm::read_hgt(path)?))),
        "asc" => Ok(single(Box::new(asc::read_asc(path)?))),
        "tif" | "tiff" => Ok(single(geotiff::read_tif(path)?)),
        "csv" | "xyz" => Ok(Box::new(tin::Tin::read(path, frame)?)),
        _ => Err(unknown_type(path)),
    }
}

/// The terrain model that `spec` asks for, under the map of `frame`: a DEM file or tiles
/// (paths relative to `mission_dir`, the mission file's folder) or flat ground at
/// `base_alt_m` (the origin's altitude AMSL), with the bumps added on top.
pub fn load(
    spec: &TerrainSpec,
    frame: &MapFrame,
    base_alt_m: f64,
    mission_dir: &Path,
) -> Result<Box<dyn Terrain>, TerrainError> {
    let bumps = bumps(spec)?;
    let ground = match (&spec.file, spec.files.as_slice()) {
        (Some(_), [_, ..]) => {
            return Err(TerrainError::Spec {
                key: "terrain.files".into(),
                message: "give either `file` (one DEM or a folder) or `files` (a list of \
                          tiles), not both"
                    .into(),
            })
        }
        (Some(f), []) => Some(open_file(&mission_dir.join(f), frame)?),
        (None, []) => None,
        (None, files) => {
            let mut paths = Vec::new();
            for f in files {
                let p = mission_dir.join(f);
                if p.is_dir() {
                    paths.extend(folder_tiles(&p)?);
                } else {
                    paths.push(p);
                }
            }
            let what = format!("{} DEM tiles", paths.len());
            Some(mosaic(frame, &paths, what)?)
        }
    };
    Ok(match ground {
        None => Box::new(Analytic::new(frame, base_alt_m, bumps)),
        Some(g) if bumps.is_empty() => g,
        Some(g) => Box::new(Layered::new(g, Analytic::new(frame, 0.0, bumps))),
    })
}
