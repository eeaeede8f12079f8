//! The JSON summary of `mavplan plan --json` (docs/formats.md) and the table a person reads.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::fence::Zone;
use crate::fidelity::Fidelity;
use crate::flight::Ending;
use crate::mission::{AltFrame, MissionKind, Vehicle};
use crate::path3d::AltitudeMode;
use crate::pipeline::Planned;
use crate::plan::{SweepRow, Timing};
use crate::waypoints::landing::Touchdown;
use crate::waypoints::terrain_frame::TerrainFrameReport;

/// `path`: the chosen 2D path.
#[derive(Debug, Clone, Serialize)]
pub struct PathSummary {
    /// V̄*, map units.
    pub length: f64,
    /// V̄* in metres.
    pub length_m: f64,
    /// V̄* · J_aux = ∫ f dℓ along the path, map units.
    pub risk_integral: f64,
    /// |x(1) − B|, map units.
    pub terminal_miss: f64,
    /// How many points the path has.
    pub points: usize,
    /// Drift of the Hamiltonian along the extremal (a check of the integration).
    pub hamiltonian_drift: f64,
    /// ψ(0), the costate the shooting found.
    pub costate0: [f64; 2],
}

/// `altitude`: the 3D path and the legs the autopilot flies.
#[derive(Debug, Clone, Serialize)]
pub struct AltitudeSummary {
    /// "terrain" or "fixed".
    pub mode: AltitudeMode,
    /// Least height above the terrain model over the straight legs, sampled densely, metres.
    pub min_clearance_m: f64,
    /// Steepest flight-path angle of any leg, degrees.
    pub max_climb_deg: f64,
    /// The legs' 3D length, metres.
    pub legs_length_m: f64,
    /// ∫ f dℓ along the legs (map units), to compare with `path.risk_integral`.
    pub legs_risk_integral: f64,
    /// Flight time along the smooth 3D path at the planned speed, seconds.
    pub flight_time_3d_s: f64,
    /// Highest planned altitude, metres AMSL.
    pub max_alt_amsl_m: f64,
    /// Least height above the terrain of the straight transit from home (at the takeoff
    /// altitude) to the first waypoint; null when the route starts at home.
    pub transit_clearance_m: Option<f64>,
    /// For a terrain-frame mission: the legs as the vehicle flies them over the terrain it
    /// is served (absent for the other frames).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub terrain_frame: Option<TerrainFrameSummary>,
}

/// `altitude.terrain_frame`: the legs of a terrain-frame mission as the vehicle flies them,
/// its height above its own terrain (the DEM served on its grid) between the waypoints'
/// heights above terrain.
#[derive(Debug, Clone, Serialize)]
pub struct TerrainFrameSummary {
    /// The vehicle's terrain grid spacing (TERRAIN_SPACING), metres.
    pub spacing_m: u16,
    /// Least height above the terrain model along the legs as flown, metres (null when the
    /// vehicle has no terrain at home).
    pub min_clearance_m: f64,
    /// The leg where it is least (0: from the first waypoint to the second).
    pub min_clearance_leg: usize,
    /// Largest difference between the vehicle's terrain and the model along the legs, metres.
    pub max_ground_error_m: f64,
    /// The vehicle's terrain at home minus the model's there, metres.
    pub home_ground_error_m: f64,
    /// The first place where the vehicle would have no terrain; null when it has it all.
    pub uncovered: Option<Uncovered>,
}

/// Where a vehicle would have no terrain data.
#[derive(Debug, Clone, Serialize)]
pub struct Uncovered {
    /// The leg (null: at home).
    pub leg: Option<usize>,
    /// Metres east of the origin.
    pub east_m: f64,
    /// Metres north of the origin.
    pub north_m: f64,
}

impl From<&TerrainFrameReport> for TerrainFrameSummary {
    fn from(r: &TerrainFrameReport) -> Self {
        TerrainFrameSummary {
            spacing_m: r.spacing_m,
            min_clearance_m: r.min_clearance_m,
            min_clearance_leg: r.min_clearance_leg,
            max_ground_error_m: r.max_ground_error_m,
            home_ground_error_m: r.home_ground_error_m,
            uncovered: r.uncovered.map(|(leg, [east_m, north_m])| Uncovered {
                leg,
                east_m,
                north_m,
            }),
        }
    }
}

/// `mission`: what is uploaded.
#[derive(Debug, Clone, Serialize)]
pub struct MissionSummary {
    /// Mission items, home included.
    pub items: usize,
    /// NAV_WAYPOINT items.
    pub waypoints: usize,
    /// The altitude frame.
    pub frame: AltFrame,
    /// What flies it: `"copter"` or `"plane"`.
    pub vehicle: Vehicle,
    /// A plane's landing after the route: the touchdown and the glide to it (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub landing: Option<Touchdown>,
}

/// `fence`: the geofence and rally points uploaded with the mission.
#[derive(Debug, Clone, Serialize)]
pub struct FenceSummary {
    /// FENCE-type items (one per polygon vertex, one per circle, the return point).
    pub items: usize,
    /// Each zone, in upload order.
    pub zones: Vec<ZoneSummary>,
    /// The rally points, the user's then the picked ones.
    pub rally: Vec<RallySummary>,
    /// Where the route ends: "home (RTL)", "rally point 2 (RTL)", or the last item.
    pub route_end: String,
}

/// One zone and how near the route comes to its edge.
#[derive(Debug, Clone, Serialize)]
pub struct ZoneSummary {
    /// "exclusion polygon", "inclusion circle", ...
    pub kind: String,
    /// What it stands for ("f ≥ 1.5 round radar A, radar B").
    pub label: String,
    /// Vertices of a polygon (0 for a circle).
    pub vertices: usize,
    /// The least clearance of any leg from its edge, on the side it asks, metres.
    pub least_clearance_m: f64,
    /// The leg where that is least ("item 3 → item 4").
    pub leg: String,
}

/// One rally point.
#[derive(Debug, Clone, Serialize)]
pub struct RallySummary {
    /// Latitude, degrees.
    pub lat: f64,
    /// Longitude, degrees.
    pub lon: f64,
    /// Altitude above home, metres.
    pub alt_m: f32,
    /// Height above the terrain, metres.
    pub clearance_m: f64,
    /// Least distance to a zone's edge on the side it asks, metres (null: no zones).
    pub fence_m: Option<f64>,
    /// The hazard rate there.
    pub f: f64,
    /// Whether mavplan picked it (else the file gave it).
    pub picked: bool,
}

impl FenceSummary {
    fn of(planned: &Planned) -> Option<FenceSummary> {
        let r = planned.fence.as_ref()?;
        let m = &planned.mission;
        let user = m.rally.len() - r.picked;
        Some(FenceSummary {
            items: m.items_of(MissionKind::Fence).len(),
            zones: m
                .fence
                .zones
                .iter()
                .zip(&r.zones)
                .map(|(z, c)| ZoneSummary {
                    kind: z.kind().to_string(),
                    label: r.labels.get(c.zone).cloned().unwrap_or_default(),
                    vertices: match z {
                        Zone::Polygon { vertices, .. } => vertices.len(),
                        Zone::Circle { .. } => 0,
                    },
                    least_clearance_m: c.least_m,
                    leg: c.leg.1.clone(),
                })
                .collect(),
            rally: m
                .rally
                .iter()
                .zip(&r.rally)
                .enumerate()
                .map(|(i, (p, c))| RallySummary {
                    lat: p.position.lat_deg(),
                    lon: p.position.lon_deg(),
                    alt_m: p.alt_m,
                    clearance_m: c.clearance_m,
                    fence_m: c.fence_m.is_finite().then_some(c.fence_m),
                    f: c.f,
                    picked: i >= user,
                })
                .collect(),
            route_end: r
                .route
                .points
                .last()
                .map(|p| p.1.clone())
                .unwrap_or_default(),
        })
    }
}

/// The whole summary.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The mission's name.
    pub name: String,
    /// The chosen path.
    pub path: PathSummary,
    /// Speed, time, risk.
    pub timing: Timing,
    /// Every V̄ tried.
    pub sweep: Vec<SweepRow>,
    /// The 3D path and its legs.
    pub altitude: AltitudeSummary,
    /// The mission items.
    pub mission: MissionSummary,
    /// The geofence and rally points, if the mission file asks for either (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fence: Option<FenceSummary>,
    /// The files written, by kind (`waypoints`, `plan`, `geojson`, `map_svg`, ...).
    pub outputs: BTreeMap<String, String>,
    /// How faithfully a flight followed the plan, when one was flown (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fidelity: Option<Fidelity>,
}

impl Summary {
    /// The summary of a planned mission whose files went to `outputs`.
    pub fn new(planned: &Planned, outputs: &[std::path::PathBuf]) -> Self {
        let (spec, plan) = (&planned.spec, &planned.plan);
        let b = &plan.best;
        Summary {
            name: spec.name.clone(),
            path: PathSummary {
                length: b.vbar,
                length_m: b.vbar * spec.frame.unit_m,
                risk_integral: b.risk_integral(),
                terminal_miss: b.terminal_miss,
                points: b.states.len(),
                hamiltonian_drift: b.h_drift,
                costate0: b.psi0,
            },
            timing: plan.timing,
            sweep: plan.sweep.clone(),
            altitude: AltitudeSummary {
                mode: spec.altitude.mode,
                min_clearance_m: planned.legs.min_clearance_m,
                max_climb_deg: planned.legs.max_climb_deg,
                legs_length_m: planned.legs.length_m,
                legs_risk_integral: planned.legs.risk,
                flight_time_3d_s: planned.path.flight_time_s,
                max_alt_amsl_m: planned
                    .path
                    .points
                    .iter()
                    .map(|p| p.alt_m)
                    .fold(f64::NEG_INFINITY, f64::max),
                transit_clearance_m: planned.transit_clearance_m,
                terrain_frame: planned.terrain_frame.as_ref().map(Into::into),
            },
            mission: MissionSummary {
                items: planned.mission.items.len(),
                waypoints: planned.waypoint_seqs().len(),
                frame: spec.items.frame,
                vehicle: spec.items.vehicle,
                landing: planned.landing.as_ref().map(|l| l.touchdown),
            },
            fence: FenceSummary::of(planned),
            outputs: outputs
                .iter()
                .map(|p| (output_kind(&spec.name, p), p.display().to_string()))
                .collect(),
            fidelity: None,
        }
    }

    /// The same summary with the fidelity report of a flight of the plan.
    pub fn with_fidelity(mut self, fidelity: Fidelity) -> Self {
        self.fidelity = Some(fidelity);
        self
    }

    /// The sweep table as the paper prints it (Fig. 3), marking V̄*.
    pub fn sweep_table(&self) -> String {
        let mut out = String::from("      V̄        J_aux     V̄·J_aux   miss       H drift\n");
        for r in &self.sweep {
            let mark = if r.vbar == self.path.length {
                " ◀ best"
            } else {
                ""
            };
            if r.converged {
                out += &format!(
                    "  {:>8.3}  {:>9.5}  {:>9.5}   {:<9.1e}  {:<9.1e}{mark}\n",
                    r.vbar, r.j_aux, r.vbar_j_aux, r.terminal_miss, r.hamiltonian_drift
                );
            } else {
                out += &format!(
                    "  {:>8.3}  not converged: {}\n",
                    r.vbar,
                    r.error.as_deref().unwrap_or("?")
                );
            }
        }
        out
    }
}

/// `waypoints`, `plan`, `geojson`, `map_svg`, ... from `NAME.waypoints`, `NAME-map.svg`, ...
fn output_kind(name: &str, path: &std::path::Path) -> String {
    let file = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let rest = file.strip_prefix(name).unwrap_or(&file);
    let rest = rest.trim_start_matches('-');
    match rest.rsplit_once('.') {
        Some(("", ext)) => ext.to_string(),
        Some((stem, ext)) => format!("{}_{ext}", stem.trim_start_matches('.').replace('-', "_")),
        None => rest.to_string(),
    }
}

impl Summary {
    /// The summary for a person: the sweep table, then the chosen path, the flight and files.
    pub fn report(&self) -> String {
        let t = &self.timing;
        let a = &self.altitude;
        let mut out = self.sweep_table();
        out += &format!(
            "\n{}: V̄* = {:.4} map units ({:.0} m), ∫f dℓ = {:.5} (legs flown: {:.5})\n",
            self.name,
            self.path.length,
            self.path.length_m,
            self.path.risk_integral,
            a.legs_risk_integral
        );
        out += &format!(
            "  speed {:.2} m/s, flight time {:.1} s (3D path {:.1} s), risk ∫f dt = {:.4}\n",
            t.speed_mps, t.flight_time_s, a.flight_time_3d_s, t.risk_over_time
        );
        if self.mission.vehicle == Vehicle::Plane {
            out += "  a plane flies that speed as its airspeed target: the planned ground speed in still air only\n";
        }
        out += &format!(
            "  altitude {}: least clearance over the legs {:.1} m, steepest leg {:.1}°, highest {:.0} m AMSL\n",
            word(&a.mode), a.min_clearance_m, a.max_climb_deg, a.max_alt_amsl_m
        );
        if let Some(t) = &a.terrain_frame {
            out += &format!(
                "  flown in the terrain frame on a {} m grid: least clearance {:.1} m (leg {}), the vehicle's terrain within {:.1} m of the model\n",
                t.spacing_m, t.min_clearance_m, t.min_clearance_leg, t.max_ground_error_m
            );
        }
        out += &format!(
            "  mission: {} items, {} waypoints, frame {}\n",
            self.mission.items,
            self.mission.waypoints,
            word(&self.mission.frame)
        );
        if let Some(l) = &self.mission.landing {
            out += &format!(
                "  landing: a {:.1}° glide from the goal to a touchdown {:.0} m beyond it, on the ground at {:.1} m AMSL\n",
                l.glide_deg, l.glide_m, l.ground_m
            );
        }
        if let Some(f) = &self.fence {
            out += &format!(
                "  fence: {} zones in {} items; the route ends at {}\n",
                f.zones.len(),
                f.items,
                f.route_end
            );
            for z in &f.zones {
                out += &format!(
                    "    {} ({}): the legs keep {:.1} m from its edge (least at {})\n",
                    z.kind, z.label, z.least_clearance_m, z.leg
                );
            }
            for (i, r) in f.rally.iter().enumerate() {
                out += &format!(
                    "    rally point {}{}: {:.7}, {:.7}, {:.0} m above home, {:.1} m above the terrain, f = {:.3}\n",
                    i + 1,
                    if r.picked { " (picked)" } else { "" },
                    r.lat,
                    r.lon,
                    r.alt_m,
                    r.clearance_m,
                    r.f
                );
            }
        }
        if let Some(f) = &self.fidelity {
            out += &fidelity_report(&self.name, f);
        }
        for path in self.outputs.values() {
            out += &format!("  wrote {path}\n");
        }
        out
    }
}

/// The fidelity section of the report: a few lines, the figures against the plan's.
fn fidelity_report(name: &str, f: &Fidelity) -> String {
    let num = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |v| format!("{v:.d$}"));
    let mut out = format!(
        "\n{name} flown: route {}, {}/{} waypoints reached{}\n",
        if f.route_complete {
            "completed"
        } else {
            "not completed"
        },
        f.waypoints_reached,
        f.waypoints_planned,
        if f.route_start_reached || f.route_begin_t_s.is_none() {
            ""
        } else {
            " (the start was not reported reached)"
        }
    );
    match (f.risk_flown, f.risk_ratio) {
        (Some(r), Some(q)) => {
            out += &format!(
                "  risk ∫f dℓ flown {r:.5} vs planned {:.5} ({:+.1} %)\n",
                f.risk_planned,
                (q - 1.0) * 100.0
            )
        }
        _ => out += "  risk: the route was never flown\n",
    }
    if let (Some(max), Some(p95)) = (f.cross_track_max_m, f.cross_track_p95_m) {
        out += &format!("  cross-track from the planned path: max {max:.1} m, 95 % {p95:.1} m\n");
    }
    // Only the route is held to the legs' floor: the whole flight includes take-off and landing.
    let route = match f.min_height_route_m {
        Some(h) if h < f.height_floor_m => {
            format!("{h:.1} m, BELOW the legs' {:.1} m", f.height_floor_m)
        }
        Some(h) => format!("{h:.1} m (the legs keep {:.1} m)", f.height_floor_m),
        None => "–".to_string(),
    };
    out += &format!(
        "  least height above the terrain: route {route}; to and from the route (RTL included) {} m; whole flight, take-off and landing included, {} m\n",
        num(f.min_height_off_route_m, 1),
        num(f.min_height_flight_m, 1),
    );
    out += &format!(
        "  route time {} s vs planned {:.1} s (T* {:.1} s)\n",
        num(f.route_time_s, 1),
        f.planned_route_time_s,
        f.flight_time_s
    );
    let ending = match f.ending {
        Ending::Landed => "landed and disarmed".to_string(),
        Ending::ReachedItem { seq } => format!("reached item {seq}"),
        Ending::Interrupted => "interrupted by the operator".to_string(),
        Ending::LinkLost { silent_s } => format!("link lost ({silent_s:.0} s silent)"),
        Ending::Restarted { last_s, now_s } => {
            format!("the vehicle restarted (its clock went from {last_s:.1} s to {now_s:.1} s)")
        }
    };
    let modes: Vec<&str> = f.modes.iter().map(|m| m.name.as_str()).collect();
    out += &format!(
        "  ending: {ending}{}\n",
        if modes.is_empty() {
            String::new()
        } else {
            format!("; modes {}", modes.join(" → "))
        }
    );
    out
}

/// A setting as the mission file spells it (`terrain`, `relative`).
fn word(v: &impl Serialize) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}
