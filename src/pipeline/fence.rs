//! The fence stage: the mission's route as the vehicle flies it, the zones made from the plan
//! and checked against that route, and the rally points placed and checked.

use crate::fence::check::{self as fence_check, Route, ZoneClearance};
use crate::fence::rally::{self, RallyCheck};
use crate::fence::{self, FenceError, LatLonE7, RallyPoint};
use crate::mission::{Finish, Mission, MissionItem, Vehicle};
use crate::spec::MissionSpec;
use crate::terrain::Terrain;

/// What the fence stage made and found.
#[derive(Debug, Clone, PartialEq)]
pub struct FenceReport {
    /// One label per zone of `mission.fence`, what it stands for.
    pub labels: Vec<String>,
    /// Each zone's least clearance along the route.
    pub zones: Vec<ZoneClearance>,
    /// Each rally point's terrain and fence figures, in `mission.rally`'s order.
    pub rally: Vec<RallyCheck>,
    /// How many rally points were picked (they follow the user's).
    pub picked: usize,
    /// The route checked: home, the positioned items, and where RTL goes.
    pub route: Route,
}

/// ArduPilot's defaults of RALLY_LIMIT_KM and RALLY_INCL_HOME (`AP_Rally.cpp`,
/// `RALLY_LIMIT_KM_DEFAULT`, `RALLY_INCLUDE_HOME_DEFAULT`): a copter takes a rally point within
/// 0.3 km if it is nearer than home, a plane the nearest within 5 km.
pub fn rally_defaults(vehicle: Vehicle) -> (f64, bool) {
    match vehicle {
        Vehicle::Copter => (0.3, true),
        Vehicle::Plane => (5.0, false),
    }
}

fn at(i: &MissionItem) -> LatLonE7 {
    LatLonE7 {
        lat_e7: i.lat_e7,
        lon_e7: i.lon_e7,
    }
}

/// The positions the vehicle flies through before it returns: home, then every item with a
/// position (a navigation command, MAV_CMD < 100, not at 0, 0: takeoff and land-here stay put).
pub fn outbound(mission: &Mission) -> Route {
    let mut points = vec![(at(&mission.items[0]), "home".to_string())];
    for (seq, item) in mission.items.iter().enumerate().skip(1) {
        if item.command < 100 && (item.lat_e7 != 0 || item.lon_e7 != 0) {
            points.push((at(item), format!("item {seq}")));
        }
    }
    Route { points }
}

/// `outbound` with the return RTL flies when the mission ends in RTL: to the rally point
/// ArduPilot picks ([`rally::rtl_destination`], at the vehicle's defaults), else home.
pub fn route(mission: &Mission, finish: Finish) -> Route {
    let frame = crate::geo::MapFrame {
        local: crate::geo::LocalFrame::new(crate::geo::Geodetic {
            lat_deg: mission.items[0].lat_deg(),
            lon_deg: mission.items[0].lon_deg(),
            alt_m: 0.0,
        }),
        unit_m: 1.0,
    };
    let mut r = outbound(mission);
    if finish == Finish::Rtl {
        let m = |p| fence_check::metres(&frame, p);
        let rally: Vec<(LatLonE7, [f64; 2])> = mission
            .rally
            .iter()
            .map(|p| (p.position, m(p.position)))
            .collect();
        let last = m(r.points.last().map_or(at(&mission.items[0]), |p| p.0));
        let (limit_km, incl_home) = rally_defaults(mission.vehicle);
        let home = at(&mission.items[0]);
        r.points.push(
            match rally::rtl_destination(last, m(home), &rally, limit_km, incl_home) {
                Some(k) => (rally[k].0, format!("rally point {} (RTL)", k + 1)),
                None => (home, "home (RTL)".to_string()),
            },
        );
    }
    r
}

/// Adds the fence and rally points of `spec` to `mission`, checked against its route; `None`
/// when the file asks for neither.
pub fn plan_fence(
    spec: &MissionSpec,
    mission: &mut Mission,
    terrain: &dyn Terrain,
) -> Result<Option<FenceReport>, FenceError> {
    if spec.fence.is_none() && spec.rally.points.is_empty() {
        return Ok(None);
    }
    let frame = &spec.frame;
    let metres = |r: &Route| -> Vec<[f64; 2]> {
        r.points
            .iter()
            .map(|(p, _)| fence_check::metres(frame, *p))
            .collect()
    };
    let out_m = metres(&outbound(mission));
    let fenced = match &spec.fence {
        Some(opts) => fence::build(opts, &spec.plan.field, frame, &spec.hazard_names, &out_m)?,
        None => fence::Fenced::default(),
    };
    let home_alt_m = f64::from(mission.items[0].alt_m);
    let clearance_m = spec.altitude.clearance_m;
    let tolerance_m = spec.legs.tolerance_m;
    // The user's points; an altitude left out is the clearance over the terrain there.
    let mut points = Vec::with_capacity(spec.rally.points.len() + spec.rally.pick);
    for (i, (at, alt)) in spec.rally.points.iter().enumerate() {
        let alt_m = match alt {
            Some(a) => *a,
            None => {
                let p = fence_check::metres(frame, *at);
                let ground = terrain
                    .height_m(p[0], p[1])
                    .map_err(|e| FenceError::new(&format!("rally[{i}].at"), e.to_string()))?;
                (ground + clearance_m - home_alt_m).ceil()
            }
        };
        points.push(RallyPoint {
            position: *at,
            alt_m: alt_m as f32,
        });
    }
    // Picked points must also fit inside the inclusion buffer, made after them.
    let buffer = spec.fence.as_ref().and_then(|f| f.inclusion_buffer_m);
    let reach_m = buffer.map_or(spec.rally.reach_m, |b| spec.rally.reach_m.min(0.8 * b));
    let ground = rally::Ground {
        field: &spec.plan.field,
        terrain,
        frame,
        home_alt_m,
        clearance_m,
        tolerance_m,
    };
    let picked = rally::pick(spec.rally.pick, &out_m, reach_m, &fenced.fence, &ground);
    // A picked point the final fence (with the buffer round the return to it) would not hold
    // is dropped, and the return and the buffer made again.
    let user = points;
    let mut picked = picked;
    let (route, fenced) = loop {
        mission.rally = user.iter().chain(&picked).copied().collect();
        let route = route(mission, spec.items.finish);
        let full = match &spec.fence {
            Some(opts) => fence::buffer(fenced.clone(), opts, frame, &metres(&route))?,
            None => fenced.clone(),
        };
        let fits = |p: &RallyPoint| {
            rally::check(std::slice::from_ref(p), &full.fence, &full.labels, &ground).is_ok()
        };
        let before = picked.len();
        picked.retain(fits);
        if picked.len() == before {
            break (route, full);
        }
    };
    let n_picked = picked.len();
    let zones = fence_check::check(&fenced.fence, &fenced.labels, &route, frame, tolerance_m)?;
    fence_check::check_return_point(&fenced.fence, &fenced.labels, frame, tolerance_m)?;
    let rally = rally::check(&mission.rally, &fenced.fence, &fenced.labels, &ground)?;
    mission.fence = fenced.fence;
    Ok(Some(FenceReport {
        labels: fenced.labels,
        zones,
        rally,
        picked: n_picked,
        route,
    }))
}
