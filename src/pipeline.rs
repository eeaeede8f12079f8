//! The whole pipeline from a checked mission file to its outputs: terrain, 2D plan, 3D path,
//! waypoints, mission items, and the files that show them. Each stage is its module's
//! function; this one only hands data along and decides which failures are the user's input.

use std::path::{Path, PathBuf};
use std::sync::Arc;

mod copter;
mod fence;
mod flown;
mod heights;
pub use fence::{outbound, plan_fence, rally_defaults, route, FenceReport};
pub use flown::{reference, render_flown, render_unplanned};
pub use heights::{dem_heights, height_source, mission_heights, DemHeights, TerrainHeights};

use crate::formats::{self, geojson, svg};
use crate::geo::Geodetic;
use crate::mission::{self, AltFrame, Finish, Home, Mission, Vehicle};
use crate::path3d::{self, Path3d, Path3dError};
use crate::plan::{self, Plan2d, PlanError};
use crate::progress::Progress;
use crate::spec::MissionSpec;
use crate::terrain::ardupilot::VehicleGround;
use crate::terrain::{self, Terrain, TerrainError};
use crate::waypoints::landing::{self, Landing};
use crate::waypoints::terrain_frame::{check_terrain_frame, TerrainFrameReport};
use crate::waypoints::{self, LegReport, Waypoint, WaypointError};

/// ArduCopter's default RTL_ALT, metres (1500 cm, `ArduCopter/Parameters.cpp`).
pub const RTL_ALT_M: f64 = 15.0;
/// ArduCopter's default WPNAV_SPEED_UP, m/s (`libraries/AC_WPNav/AC_WPNav.cpp`).
pub const WPNAV_SPEED_UP_MPS: f64 = 2.5;
/// ArduCopter's default WPNAV_SPEED_DN, m/s.
pub const WPNAV_SPEED_DN_MPS: f64 = 1.5;

/// Why a mission could not be planned.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The terrain section names a file that cannot be used, or the terrain misses the route.
    #[error("{}: terrain: {source}", file.display())]
    Terrain {
        /// The mission file.
        file: PathBuf,
        /// What is wrong with the terrain.
        source: TerrainError,
    },
    /// The terrain has no height under the start or the goal.
    #[error("{}: {key}: {source}", file.display())]
    Route {
        /// The mission file.
        file: PathBuf,
        /// `route.start` or `route.goal`.
        key: &'static str,
        /// What the terrain model says.
        source: TerrainError,
    },
    /// The planner found no extremal.
    #[error("{}: {source}", file.display())]
    Plan {
        /// The mission file.
        file: PathBuf,
        /// Why.
        source: PlanError,
    },
    /// The altitude profile cannot be flown (terrain under the route, fixed altitude too low).
    #[error("{}: {source}", file.display())]
    Path3d {
        /// The mission file.
        file: PathBuf,
        /// Why.
        source: Path3dError,
    },
    /// No straight legs fit the tolerance.
    #[error("{}: {source}", file.display())]
    Waypoints {
        /// The mission file.
        file: PathBuf,
        /// Why.
        source: WaypointError,
    },
    /// The fence or rally points cannot be made, or the mission would breach its own fence.
    #[error("{}: {source}", file.display())]
    Fence {
        /// The mission file.
        file: PathBuf,
        /// Which key, and why.
        source: crate::fence::FenceError,
    },
    /// An output could not be rendered or written.
    #[error("{0}")]
    Output(#[from] formats::FormatError),
}

impl PipelineError {
    /// Whether the user's input is at fault (exit code 2) rather than the planner or the system.
    pub fn is_bad_input(&self) -> bool {
        match self {
            PipelineError::Terrain { .. }
            | PipelineError::Route { .. }
            | PipelineError::Waypoints { .. }
            | PipelineError::Fence { .. } => true,
            PipelineError::Path3d { source, .. } => !matches!(
                source,
                Path3dError::TooShort { .. } | Path3dError::NotFinite { .. }
            ),
            PipelineError::Plan { .. } | PipelineError::Output(_) => false,
        }
    }
}

/// A planned mission: every stage's result.
pub struct Planned {
    /// The mission file, checked.
    pub spec: MissionSpec,
    /// The ground under it (shared: the link's terrain server answers from it too,
    /// [`height_source`]).
    pub terrain: Arc<dyn Terrain>,
    /// The 2D plan and its V̄ sweep.
    pub plan: Plan2d,
    /// The terrain-following 3D path at constant speed.
    pub path: Path3d,
    /// The waypoints whose legs the autopilot flies.
    pub waypoints: Vec<Waypoint>,
    /// Those legs, checked against the terrain.
    pub legs: LegReport,
    /// The MAVLink mission items.
    pub mission: Mission,
    /// Where a plane that lands touches down, and the glide on from the goal to it.
    pub landing: Option<Landing>,
    /// Home (item 0): where relative altitudes are measured from.
    pub home: Geodetic,
    /// The straight transit from home at takeoff altitude to the first waypoint, when home is
    /// not the start: its least height above the terrain, metres.
    pub transit_clearance_m: Option<f64>,
    /// For `mission.frame = "terrain"`: the legs as the vehicle flies them over the terrain
    /// it is served (at `mission.terrain_spacing_m`).
    pub terrain_frame: Option<TerrainFrameReport>,
    /// The fence and rally points' figures (`mission.fence`, `mission.rally`), if the file asks
    /// for either.
    pub fence: Option<FenceReport>,
}

impl Planned {
    /// What the user should know before flying this plan (one sentence each).
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let floor = self.spec.altitude.clearance_m - self.spec.legs.tolerance_m;
        if let Some(c) = self.transit_clearance_m.filter(|&c| c < floor) {
            out.push(format!(
                "the straight transit from home (takeoff to {:.0} m) to the first waypoint passes only {c:.1} m above the terrain (the legs keep {floor:.1} m): put route.start at home or raise mission.takeoff_alt_m",
                self.spec.items.takeoff_alt_m
            ));
        }
        if let Some(t) = &self.terrain_frame {
            out.extend(t.warnings(floor));
        }
        out.extend(self.fence_storage());
        if self.spec.items.vehicle == Vehicle::Copter {
            out.extend(self.copter_vertical_speeds());
            if let Some(c) = self.copter_return_clearance_m().filter(|&c| c < floor) {
                let warning = match self.copter_return_rally() {
                    None => format!(
                        "the return home (RTL: ArduCopter flies straight home at the goal's altitude or {RTL_ALT_M:.0} m above home, RTL_ALT's default, whichever is higher) passes only {c:.1} m above the terrain (the legs keep {floor:.1} m): raise RTL_ALT on the vehicle, or finish with \"land\""
                    ),
                    Some(k) => format!(
                        "the return to rally point {} (RTL: ArduCopter flies straight to the nearest rally point at the highest of the goal's altitude, the rally point's and {RTL_ALT_M:.0} m above home, RTL_ALT's default) passes only {c:.1} m above the terrain (the legs keep {floor:.1} m): raise the rally point's alt_m or RTL_ALT on the vehicle",
                        k + 1
                    ),
                };
                out.push(warning);
            }
        }
        out
    }

    /// The mission item number of each waypoint, in order (home, item 0, is none of them).
    pub fn waypoint_seqs(&self) -> Vec<usize> {
        self.mission
            .items
            .iter()
            .enumerate()
            .skip(1)
            .filter(|(_, i)| i.command == mission::cmd::NAV_WAYPOINT)
            .map(|(seq, _)| seq)
            .collect()
    }
}

/// Plans a checked mission from terrain to mission items; `progress` follows the V̄ sweep.
pub fn plan_mission(spec: MissionSpec, progress: &dyn Progress) -> Result<Planned, PipelineError> {
    let file = spec.file.clone();
    let origin = spec.frame.local.origin();
    // Terrain first: a missing DEM should not cost a sweep.
    let terrain =
        terrain::load(&spec.terrain, &spec.frame, origin.alt_m, spec.dir()).map_err(|source| {
            PipelineError::Terrain {
                file: file.clone(),
                source,
            }
        })?;
    // Both ends must be on the terrain model before a sweep is spent on the route.
    let mut ground_m = [0.0; 2];
    for (g, (key, p)) in ground_m.iter_mut().zip([
        ("route.start", spec.plan.start),
        ("route.goal", spec.plan.goal),
    ]) {
        let m = spec.frame.to_metres(p);
        *g = terrain
            .height_m(m[0], m[1])
            .map_err(|source| PipelineError::Route {
                file: file.clone(),
                key,
                source,
            })?;
    }
    // Home: the origin at its altitude, or the start on the terrain there.
    let (home, home_map, home_terrain_m) = match spec.items.home {
        Home::Origin => {
            let under = terrain
                .height_m(0.0, 0.0)
                .map_err(|source| PipelineError::Terrain {
                    file: file.clone(),
                    source,
                })?;
            (origin, [0.0, 0.0], under)
        }
        Home::Start => {
            let (lat_deg, lon_deg) = spec.frame.to_latlon(spec.plan.start);
            let at = Geodetic {
                lat_deg,
                lon_deg,
                alt_m: ground_m[0],
            };
            (at, spec.frame.to_metres(spec.plan.start), ground_m[0])
        }
    };
    let plan = plan::plan(&spec.plan, progress).map_err(|source| PipelineError::Plan {
        file: file.clone(),
        source,
    })?;
    let path = path3d::build(
        &plan.best.points(),
        &spec.frame,
        terrain.as_ref(),
        &spec.altitude,
        plan.timing.speed_mps,
    )
    .map_err(|source| PipelineError::Path3d {
        file: file.clone(),
        source,
    })?;
    let waypoints = waypoints::select(&path, terrain.as_ref(), &spec.legs).map_err(|source| {
        PipelineError::Waypoints {
            file: file.clone(),
            source,
        }
    })?;
    let legs = waypoints::check_legs(&waypoints, terrain.as_ref(), &spec.plan.field).map_err(
        |source| PipelineError::Terrain {
            file: file.clone(),
            source,
        },
    )?;
    // A plane lands by gliding on from the goal; a copter descends at it.
    let landing = match (spec.items.finish, spec.items.vehicle) {
        (Finish::Land, Vehicle::Plane) => Some(
            landing::touchdown(
                &waypoints,
                terrain.as_ref(),
                &spec.frame,
                spec.altitude.clearance_m,
                spec.legs.tolerance_m,
                spec.altitude.max_climb_deg,
            )
            .map_err(|source| PipelineError::Waypoints {
                file: file.clone(),
                source,
            })?,
        ),
        _ => None,
    };
    let mut mission = mission::build(
        home,
        home_terrain_m,
        &waypoints,
        plan.timing.speed_mps,
        &spec.items,
        landing.as_ref().map(|l| &l.touchdown),
    );
    let fence = plan_fence(&spec, &mut mission, terrain.as_ref()).map_err(|source| {
        PipelineError::Fence {
            file: file.clone(),
            source,
        }
    })?;
    let transit_clearance_m =
        transit_clearance(&spec, terrain.as_ref(), home, home_map, &waypoints[0]).map_err(
            |source| PipelineError::Terrain {
                file: file.clone(),
                source,
            },
        )?;
    let terrain_frame = (spec.items.frame == AltFrame::Terrain)
        .then(|| {
            let vehicle = VehicleGround::new(terrain.as_ref(), &spec.frame, spec.terrain_spacing_m);
            check_terrain_frame(
                &waypoints,
                terrain.as_ref(),
                &vehicle,
                vehicle.spacing(),
                home_map,
            )
        })
        .transpose()
        .map_err(|source| PipelineError::Terrain {
            file: file.clone(),
            source,
        })?;
    Ok(Planned {
        spec,
        terrain: Arc::from(terrain),
        plan,
        path,
        waypoints,
        legs,
        mission,
        landing,
        home,
        transit_clearance_m,
        terrain_frame,
        fence,
    })
}

/// Least height above the terrain of the straight line from home, at the takeoff altitude, to
/// the first waypoint; `None` when the first waypoint is at home.
fn transit_clearance(
    spec: &MissionSpec,
    terrain: &dyn Terrain,
    home: Geodetic,
    home_map: [f64; 2],
    first: &Waypoint,
) -> Result<Option<f64>, TerrainError> {
    let apart = (first.east_m - home_map[0]).hypot(first.north_m - home_map[1]);
    if apart <= spec.legs.tolerance_m {
        return Ok(None);
    }
    let home = [
        home_map[0],
        home_map[1],
        home.alt_m + spec.items.takeoff_alt_m,
    ];
    let first = [first.east_m, first.north_m, first.alt_amsl_m];
    waypoints::line_clearance(terrain, home, first, 1).map(Some)
}

/// The files of a planned mission, rendered: (path under `out`, bytes). Nothing is written.
pub fn render(planned: &Planned, out: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>, PipelineError> {
    let files = std::sync::Mutex::new(Vec::new());
    let order = render_each(planned, out, &|path, bytes| {
        files
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((path, bytes));
        Ok(())
    })?;
    let mut files = files.into_inner().unwrap_or_else(|e| e.into_inner());
    files.sort_by_key(|(path, _)| order.iter().position(|p| p == path));
    Ok(files)
}

/// What receives each rendered file (its path under `out` and its bytes) as soon as it is drawn,
/// from whichever thread drew it: [`formats::Staging::put`], for one.
pub type FileSink<'a> = dyn Fn(PathBuf, Vec<u8>) -> Result<(), formats::FormatError> + Sync + 'a;

/// Renders the files of a planned mission in parallel, handing each to `sink` as it is done, so
/// that writing the first overlaps drawing the last; returns their paths in a fixed order. On an
/// error the files already handed over stay with the sink (a staging discards them).
pub fn render_each(
    planned: &Planned,
    out: &Path,
    sink: &FileSink,
) -> Result<Vec<PathBuf>, PipelineError> {
    use formats::FormatError;
    use rayon::prelude::*;
    let name = &planned.spec.name;
    let at = |ext: &str| out.join(format!("{name}{ext}"));
    type Job<'a> = Box<dyn Fn(PathBuf) -> Result<Vec<u8>, FormatError> + Sync + 'a>;
    let svg_error = |e: svg::SvgError, path| FormatError::Svg { path, source: e };
    // The map is by far the heaviest, so it goes first and the rest share the other core.
    let jobs: Vec<(&str, Job)> = vec![
        (
            "-map.svg",
            Box::new(|path| {
                svg::map_svg(&map_input(planned))
                    .map(String::into_bytes)
                    .map_err(|e| svg_error(e, path))
            }),
        ),
        (
            "-profile.svg",
            Box::new(|path| {
                svg::profile_svg(&profile_input(planned))
                    .map(String::into_bytes)
                    .map_err(|e| svg_error(e, path))
            }),
        ),
        (
            "-sweep.svg",
            Box::new(|path| {
                let input = svg::SweepInput {
                    name: name.clone(),
                    rows: &planned.plan.sweep,
                    best_vbar: planned.plan.best.vbar,
                };
                svg::sweep_svg(&input)
                    .map(String::into_bytes)
                    .map_err(|e| svg_error(e, path))
            }),
        ),
        (
            ".waypoints",
            Box::new(|_| Ok(formats::wpl::to_string(&planned.mission.items).into_bytes())),
        ),
        (
            ".plan",
            Box::new(|path| {
                formats::qgc::to_string(&planned.mission)
                    .map(String::into_bytes)
                    .map_err(|source| FormatError::Plan { path, source })
            }),
        ),
        (
            ".geojson",
            Box::new(|path| {
                geojson::to_string(&geojson_input(planned))
                    .map(String::into_bytes)
                    .map_err(|source| FormatError::GeoJson { path, source })
            }),
        ),
        (
            "-control.csv",
            Box::new(|_| Ok(formats::control::to_string(&control_rows(planned)).into_bytes())),
        ),
    ];
    let paths = jobs
        .par_iter()
        .with_max_len(1)
        .map(|(ext, job)| {
            let path = at(ext);
            let bytes = job(path.clone())?;
            sink(path.clone(), bytes)?;
            Ok(path)
        })
        .collect::<Result<Vec<_>, FormatError>>()?;
    Ok(paths)
}

/// The risk map (paper Figs. 1–2): the field, the chosen path, the other V̄ extremals faintly.
fn map_input(p: &Planned) -> svg::MapInput<'_> {
    let best = p.plan.best.vbar;
    svg::MapInput {
        name: p.spec.name.clone(),
        unit_m: p.spec.frame.unit_m,
        field: &p.spec.plan.field,
        hazards: p
            .spec
            .hazard_names
            .iter()
            .zip(&p.spec.plan.field.sources)
            .map(|(name, s)| (name.clone(), s.center))
            .collect(),
        path: p.plan.best.points(),
        family: p
            .plan
            .extremals
            .iter()
            .filter(|e| e.vbar != best)
            .map(|e| e.points())
            .collect(),
        waypoints: p.waypoints.iter().map(|w| w.map).collect(),
        start: p.spec.plan.start,
        goal: p.spec.plan.goal,
        flown: None,
        fence: svg::MapFence::new(&p.mission.fence, &p.mission.rally, &p.spec.frame),
    }
}

/// The altitude profile over the terrain (paper Fig. 5).
fn profile_input(p: &Planned) -> svg::ProfileInput {
    let pts = &p.path.points;
    svg::ProfileInput {
        name: p.spec.name.clone(),
        distance_m: pts.iter().map(|q| q.dist_m).collect(),
        terrain_m: pts.iter().map(|q| q.terrain_m).collect(),
        altitude_m: pts.iter().map(|q| q.alt_m).collect(),
        clearance_m: p.spec.altitude.clearance_m,
        tolerance_m: p.spec.legs.tolerance_m,
        waypoints: p
            .waypoints
            .iter()
            .map(|w| (w.dist_m, w.alt_amsl_m))
            .collect(),
        glide: match (&p.landing, p.waypoints.last()) {
            (Some(l), Some(goal)) => l
                .glide
                .iter()
                .map(|&[d, ground, alt]| [goal.dist_m + d, ground, alt])
                .collect(),
            _ => Vec::new(),
        },
        flown: None,
    }
}

/// The optimal control in real time (paper §3.6): t = s T*, heading along ψ.
fn control_rows(p: &Planned) -> Vec<formats::control::ControlRow> {
    let states = &p.plan.best.states;
    let n = (states.len() - 1) as f64;
    let t_star = p.plan.timing.flight_time_s;
    states
        .iter()
        .enumerate()
        .map(|(i, z)| {
            let [east_m, north_m] = p.spec.frame.to_metres([z[0], z[1]]);
            let (lat_deg, lon_deg) = p.spec.frame.local.map_to_latlon(east_m, north_m);
            let s = i as f64 / n;
            formats::control::ControlRow {
                t_s: s * t_star,
                s,
                east_m,
                north_m,
                lat_deg,
                lon_deg,
                psi: [z[2], z[3]],
            }
        })
        .collect()
}

fn geojson_input(p: &Planned) -> geojson::GeoJsonInput {
    let frame = &p.spec.frame;
    let seqs = p.waypoint_seqs();
    geojson::GeoJsonInput {
        name: p.spec.name.clone(),
        path: thin(p.path.points.len(), 1000)
            .map(|i| p.path.latlon(i))
            .collect(),
        waypoints: p
            .waypoints
            .iter()
            .enumerate()
            .map(|(k, w)| geojson::WaypointFeature {
                seq: seqs[k],
                lat_deg: w.lat_deg,
                lon_deg: w.lon_deg,
                alt_amsl_m: w.alt_amsl_m,
                alt_rel_m: w.alt_amsl_m - p.home.alt_m,
                time_s: w.t_s,
            })
            .collect(),
        hazards: p
            .spec
            .plan
            .field
            .sources
            .iter()
            .enumerate()
            .map(|(index, s)| {
                let (lat_deg, lon_deg) = frame.to_latlon(s.center);
                geojson::HazardFeature {
                    index,
                    lat_deg,
                    lon_deg,
                    a: s.a,
                    b: s.b,
                    c: s.c,
                    d: s.d,
                    rotation_deg: s.rotation.to_degrees(),
                    shape: s.shape,
                }
            })
            .collect(),
        start: frame.to_latlon(p.spec.plan.start),
        goal: frame.to_latlon(p.spec.plan.goal),
        fence: p.mission.fence.clone(),
        rally: p.mission.rally.clone(),
    }
}

/// About `most` indices spread evenly over `0..n`, the last one always included.
fn thin(n: usize, most: usize) -> impl Iterator<Item = usize> {
    let step = n.div_ceil(most).max(1);
    (0..n).filter(move |i| i % step == 0 || *i == n - 1)
}
