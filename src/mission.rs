//! MAVLink mission items: the list an autopilot flies, in ArduPilot's conventions.
//!
//! Item 0 is always home (ArduPilot overwrites it, but it must be sent). Positions are kept
//! as `i32` degrees × 10⁷, the precision of `MISSION_ITEM_INT`, so that every file format and
//! the link carry exactly the same numbers.

/// MAV_CMD numbers used by mavplan (MAVLink common.xml).
pub mod cmd {
    /// MAV_CMD_NAV_WAYPOINT: fly to a position.
    pub const NAV_WAYPOINT: u16 = 16;
    /// MAV_CMD_NAV_RETURN_TO_LAUNCH: fly home (no position).
    pub const NAV_RETURN_TO_LAUNCH: u16 = 20;
    /// MAV_CMD_NAV_LAND: land at a position (0, 0: here).
    pub const NAV_LAND: u16 = 21;
    /// MAV_CMD_NAV_TAKEOFF: climb to an altitude.
    pub const NAV_TAKEOFF: u16 = 22;
    /// MAV_CMD_DO_CHANGE_SPEED: p1 speed type (0 air, 1 ground), p2 speed m/s.
    pub const DO_CHANGE_SPEED: u16 = 178;
    /// MAV_CMD_DO_LAND_START: marks where a landing sequence begins (ArduPlane's RTL_AUTOLAND).
    pub const DO_LAND_START: u16 = 189;
    /// MAV_CMD_NAV_FENCE_RETURN_POINT: where ArduPlane flies on a fence breach.
    pub const NAV_FENCE_RETURN_POINT: u16 = 5000;
    /// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION: p1 the polygon's vertex count.
    pub const NAV_FENCE_POLYGON_VERTEX_INCLUSION: u16 = 5001;
    /// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION: p1 the polygon's vertex count.
    pub const NAV_FENCE_POLYGON_VERTEX_EXCLUSION: u16 = 5002;
    /// MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION: p1 the radius in metres.
    pub const NAV_FENCE_CIRCLE_INCLUSION: u16 = 5003;
    /// MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION: p1 the radius in metres.
    pub const NAV_FENCE_CIRCLE_EXCLUSION: u16 = 5004;
    /// MAV_CMD_NAV_RALLY_POINT: a rally point (altitude in the item's frame).
    pub const NAV_RALLY_POINT: u16 = 5100;
}

/// MAV_FRAME numbers used by mavplan.
pub mod frame {
    /// MAV_FRAME_GLOBAL: altitude above mean sea level.
    pub const GLOBAL: u8 = 0;
    /// MAV_FRAME_MISSION: for commands without a position.
    pub const MISSION: u8 = 2;
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT: altitude above home.
    pub const GLOBAL_RELATIVE_ALT: u8 = 3;
    /// MAV_FRAME_GLOBAL_INT (synonym of GLOBAL).
    pub const GLOBAL_INT: u8 = 5;
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT_INT (synonym of GLOBAL_RELATIVE_ALT).
    pub const GLOBAL_RELATIVE_ALT_INT: u8 = 6;
    /// MAV_FRAME_GLOBAL_TERRAIN_ALT: altitude above the terrain.
    pub const GLOBAL_TERRAIN_ALT: u8 = 10;
    /// MAV_FRAME_GLOBAL_TERRAIN_ALT_INT (synonym of GLOBAL_TERRAIN_ALT).
    pub const GLOBAL_TERRAIN_ALT_INT: u8 = 11;

    /// The plain frame a vehicle reads a frame back as (6→3, 11→10, 5→0).
    pub fn canonical(f: u8) -> u8 {
        match f {
            GLOBAL_INT => GLOBAL,
            GLOBAL_RELATIVE_ALT_INT => GLOBAL_RELATIVE_ALT,
            GLOBAL_TERRAIN_ALT_INT => GLOBAL_TERRAIN_ALT,
            other => other,
        }
    }
}

/// The kind of vehicle a mission is for; decides .plan's `vehicleType` and the finish.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Vehicle {
    /// Multirotor (MAV_TYPE_QUADROTOR = 2).
    #[default]
    Copter,
    /// Fixed wing (MAV_TYPE_FIXED_WING = 1).
    Plane,
}

impl Vehicle {
    /// The MAV_TYPE number QGroundControl writes as `vehicleType`.
    pub fn mav_type(self) -> u8 {
        match self {
            Vehicle::Copter => 2,
            Vehicle::Plane => 1,
        }
    }
}

/// One mission item, as MISSION_ITEM_INT carries it (the sequence number is its index).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionItem {
    /// MAV_CMD number.
    pub command: u16,
    /// MAV_FRAME number.
    pub frame: u8,
    /// Whether this is the current item (only home, in files).
    pub current: bool,
    /// Whether the vehicle goes on to the next item by itself.
    pub autocontinue: bool,
    /// Command parameters 1–4 (NaN where the command leaves one unused).
    pub params: [f32; 4],
    /// Latitude, degrees × 10⁷.
    pub lat_e7: i32,
    /// Longitude, degrees × 10⁷.
    pub lon_e7: i32,
    /// Altitude in metres, in the item's frame.
    pub alt_m: f32,
}

impl MissionItem {
    /// An item that is not current and continues by itself, as every item mavplan writes but
    /// home (which is current).
    pub fn new(
        command: u16,
        frame: u8,
        params: [f32; 4],
        lat_e7: i32,
        lon_e7: i32,
        alt_m: f32,
    ) -> MissionItem {
        MissionItem {
            command,
            frame,
            current: false,
            autocontinue: true,
            params,
            lat_e7,
            lon_e7,
            alt_m,
        }
    }

    /// Latitude in degrees.
    pub fn lat_deg(&self) -> f64 {
        self.lat_e7 as f64 * 1e-7
    }
    /// Longitude in degrees.
    pub fn lon_deg(&self) -> f64 {
        self.lon_e7 as f64 * 1e-7
    }
}

/// Degrees to degrees × 10⁷, rounded to the nearest (the wire's precision, about 1.1 cm).
pub fn deg_to_e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

/// A whole mission: `items[0]` is home; the fence and rally points travel with it (each is its
/// own list on the vehicle, transferred with its own `mission_type`: [`MissionKind`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    /// What flies it.
    pub vehicle: Vehicle,
    /// Home first, then the items the vehicle flies.
    pub items: Vec<MissionItem>,
    /// The geofence (empty: none).
    pub fence: Geofence,
    /// The rally points (empty: none).
    pub rally: Vec<RallyPoint>,
}

impl Mission {
    /// A mission of `items` without fence or rally points.
    pub fn new(vehicle: Vehicle, items: Vec<MissionItem>) -> Mission {
        Mission {
            vehicle,
            items,
            fence: Geofence::default(),
            rally: Vec::new(),
        }
    }

    /// The list of `kind` as MAVLink items, in upload order: the mission's items (home first),
    /// or the fence or rally points encoded by [`fence_items`] and [`rally_items`].
    pub fn items_of(&self, kind: MissionKind) -> Vec<MissionItem> {
        match kind {
            MissionKind::Mission => self.items.clone(),
            MissionKind::Fence => fence_items(&self.fence),
            MissionKind::Rally => rally_items(&self.rally),
        }
    }
}

/// The three lists a vehicle keeps, each transferred on its own with `mission_type` set: the
/// flight plan, the geofence, the rally points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MissionKind {
    /// MAV_MISSION_TYPE_MISSION: the flight plan (item 0 is home).
    Mission,
    /// MAV_MISSION_TYPE_FENCE: the geofence (no home item).
    Fence,
    /// MAV_MISSION_TYPE_RALLY: the rally points (no home item).
    Rally,
}

impl MissionKind {
    /// All three, in the order mavplan uploads them.
    pub const ALL: [MissionKind; 3] =
        [MissionKind::Mission, MissionKind::Fence, MissionKind::Rally];

    /// "mission", "fence" or "rally", as the command line and messages name it.
    pub fn name(self) -> &'static str {
        match self {
            MissionKind::Mission => "mission",
            MissionKind::Fence => "fence",
            MissionKind::Rally => "rally",
        }
    }

    /// The kind named `name` ("mission", "fence", "rally").
    pub fn from_name(name: &str) -> Option<MissionKind> {
        MissionKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

pub mod fence;
pub use fence::{fence_from_items, fence_items, rally_from_items, rally_items};

use crate::fence::{Geofence, RallyPoint};

use crate::geo::Geodetic;
use crate::waypoints::landing::Touchdown;
use crate::waypoints::Waypoint;

/// `mission.frame`: the altitude frame of the uploaded items.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AltFrame {
    /// Above home (MAV_FRAME_GLOBAL_RELATIVE_ALT = 3).
    #[default]
    Relative,
    /// Above mean sea level (MAV_FRAME_GLOBAL = 0).
    Amsl,
    /// Above the terrain (MAV_FRAME_GLOBAL_TERRAIN_ALT = 10).
    Terrain,
}

/// What the vehicle does after the last waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Finish {
    /// MAV_CMD_NAV_RETURN_TO_LAUNCH.
    #[default]
    Rtl,
    /// MAV_CMD_NAV_LAND at the goal.
    Land,
    /// Nothing: the vehicle loiters or holds at the goal.
    None,
}

/// Where item 0 (home) is, and so what "relative" altitudes are above.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Home {
    /// The map's origin, at its altitude.
    #[default]
    Origin,
    /// The route's start, on the terrain there: the vehicle takes off where the route begins.
    Start,
}

/// How waypoints become mission items.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ItemOptions {
    /// Altitude frame of the items.
    pub frame: AltFrame,
    /// Takeoff altitude above home, metres (0: no takeoff item).
    pub takeoff_alt_m: f64,
    /// The last item.
    pub finish: Finish,
    /// What flies it.
    pub vehicle: Vehicle,
    /// Where the vehicle is launched.
    pub home: Home,
    /// The steepest flight-path angle the vehicle may fly, degrees (`altitude.max_climb_deg`):
    /// a plane's takeoff pitch stays within it.
    pub climb_limit_deg: f64,
}

impl Default for ItemOptions {
    /// Relative altitudes, a 30 m takeoff, RTL at the end, a copter launched at the origin.
    fn default() -> Self {
        ItemOptions {
            frame: AltFrame::Relative,
            takeoff_alt_m: 30.0,
            finish: Finish::Rtl,
            vehicle: Vehicle::Copter,
            home: Home::Origin,
            climb_limit_deg: 12.0,
        }
    }
}

/// The MAV_FRAME of the items' altitudes for `mission.frame`: relative 3, amsl 0, terrain 10
/// (the plain frames, as ArduPilot reads them back).
pub fn alt_frame(f: AltFrame) -> u8 {
    match f {
        AltFrame::Relative => frame::GLOBAL_RELATIVE_ALT,
        AltFrame::Amsl => frame::GLOBAL,
        AltFrame::Terrain => frame::GLOBAL_TERRAIN_ALT,
    }
}

/// ArduPlane's minimum takeoff pitch written into NAV_TAKEOFF's p1 for planes, degrees
/// (QGroundControl's and Mission Planner's default; ArduCopter ignores p1).
pub const PLANE_TAKEOFF_PITCH_DEG: f32 = 15.0;

/// A plane's least takeoff pitch, NAV_TAKEOFF's p1: [`PLANE_TAKEOFF_PITCH_DEG`], or the climb
/// limit when that is lower, in whole degrees as ArduPlane stores it (`AP_Mission` keeps p1 as an
/// integer), at least 1° (0 would mean ArduPlane's default of 4°).
pub fn plane_takeoff_pitch_deg(climb_limit_deg: f64) -> f32 {
    (climb_limit_deg.floor() as f32).clamp(1.0, PLANE_TAKEOFF_PITCH_DEG)
}

/// MAV_CMD_DO_CHANGE_SPEED's speed type for `vehicle`: ArduPlane takes type 0 as its target
/// airspeed and type 1 only as a *minimum* ground speed (`Plane::do_change_speed`), ArduCopter
/// takes 0 and 1 alike as its horizontal speed (`ModeAuto::do_change_speed`); QGroundControl
/// folds the item into a waypoint's speed setting only with 0 for fixed wings, 1 for multirotors.
pub fn speed_type(vehicle: Vehicle) -> f32 {
    match vehicle {
        Vehicle::Copter => 1.0,
        Vehicle::Plane => 0.0,
    }
}

/// The mission items that fly `waypoints` (ArduPilot conventions: docs/mavlink.md and
/// docs/math.md, "Mission items").
///
/// - 0: home — NAV_WAYPOINT at `home` (lat, lon, alt AMSL), frame 0, current.
/// - NAV_TAKEOFF when `takeoff_alt_m > 0`, to `takeoff_alt_m` above home given in the mission
///   frame (AMSL: home + takeoff; terrain: home + takeoff − `home_terrain_m`, the terrain model
///   under home), position 0, 0 ("here" for both ArduCopter and ArduPlane); p1 the plane's
///   least climb pitch in whole degrees (ArduPlane stores it as an integer).
/// - NAV_WAYPOINT per waypoint, altitude in the mission frame (relative: above home; amsl;
///   terrain: above the terrain model): p1 hold 0 s, p2 acceptance radius 0 (the vehicle's
///   default), p3 pass-through 0, p4 yaw NaN (heading unchanged: the vehicle's own yaw
///   behaviour).
/// - DO_CHANGE_SPEED right after the first waypoint (the start of the planned route, where the
///   planned speed begins; a plane's takeoff is over by then, and QGroundControl folds the item
///   into that waypoint): frame 2, p1 = [`speed_type`], p2 = `speed_mps`, p3 = −1 (throttle
///   unchanged), p4 = 0 (absolute).
/// - finish: RTL with frame 0 and position 0, 0, 0 (ArduPilot stores RTL with a location and
///   reads it back in frame 0, so this is what a verify compares); or a landing: NAV_LAND at the
///   goal (a copter: it descends there) or, given `touchdown`, DO_LAND_START before the last
///   waypoint (the marker RTL_AUTOLAND jumps to, at that waypoint's position) and NAV_LAND at the
///   touchdown (a plane glides from the last waypoint to it); NAV_LAND's altitude is the ground's
///   height in the mission frame, p4 yaw NaN; or nothing.
///
/// Parameters a command does not use are 0, as ArduPilot reads them back and pymavlink writes
/// them; NaN only where MAVLink defines it as "unchanged" (the yaw p4 of takeoff, waypoint and
/// land). Every item has autocontinue set.
pub fn build(
    home: Geodetic,
    home_terrain_m: f64,
    waypoints: &[Waypoint],
    speed_mps: f64,
    options: &ItemOptions,
    touchdown: Option<&Touchdown>,
) -> Mission {
    let frame_no = alt_frame(options.frame);
    let item = |command, frame, params, lat_e7, lon_e7, alt_m: f64| {
        MissionItem::new(command, frame, params, lat_e7, lon_e7, alt_m as f32)
    };
    // An altitude AMSL with `terrain_m` the ground under it, in the mission frame.
    let in_frame = |amsl: f64, terrain_m: f64| match options.frame {
        AltFrame::Relative => amsl - home.alt_m,
        AltFrame::Amsl => amsl,
        AltFrame::Terrain => amsl - terrain_m,
    };
    let mut items = vec![MissionItem {
        current: true,
        ..item(
            cmd::NAV_WAYPOINT,
            frame::GLOBAL,
            [0.0; 4],
            deg_to_e7(home.lat_deg),
            deg_to_e7(home.lon_deg),
            home.alt_m,
        )
    }];
    if options.takeoff_alt_m > 0.0 {
        let alt = in_frame(home.alt_m + options.takeoff_alt_m, home_terrain_m);
        let pitch = match options.vehicle {
            Vehicle::Copter => 0.0,
            Vehicle::Plane => plane_takeoff_pitch_deg(options.climb_limit_deg),
        };
        items.push(item(
            cmd::NAV_TAKEOFF,
            frame_no,
            [pitch, 0.0, 0.0, f32::NAN],
            0,
            0,
            alt,
        ));
    }
    let speed = item(
        cmd::DO_CHANGE_SPEED,
        frame::MISSION,
        [speed_type(options.vehicle), speed_mps as f32, -1.0, 0.0],
        0,
        0,
        0.0,
    );
    // A touchdown after a glide is only for a landing.
    let glide_to = touchdown.filter(|_| options.finish == Finish::Land);
    for (k, w) in waypoints.iter().enumerate() {
        let at = |command| {
            item(
                command,
                frame_no,
                [0.0; 4],
                deg_to_e7(w.lat_deg),
                deg_to_e7(w.lon_deg),
                in_frame(w.alt_amsl_m, w.alt_amsl_m - w.alt_terrain_m),
            )
        };
        if glide_to.is_some() && k + 1 == waypoints.len() {
            items.push(at(cmd::DO_LAND_START));
        }
        items.push(MissionItem {
            params: [0.0, 0.0, 0.0, f32::NAN],
            ..at(cmd::NAV_WAYPOINT)
        });
        if k == 0 {
            items.push(speed);
        }
    }
    if waypoints.is_empty() {
        items.push(speed);
    }
    match options.finish {
        Finish::Rtl => items.push(item(
            cmd::NAV_RETURN_TO_LAUNCH,
            frame::GLOBAL,
            [0.0; 4],
            0,
            0,
            0.0,
        )),
        Finish::Land => {
            // After the glide (a plane), at the goal (a copter), on the ground there; without
            // waypoints, position 0, 0: land where the vehicle is.
            let (lat_e7, lon_e7, alt) = match (glide_to, waypoints.last()) {
                (Some(t), _) => (
                    deg_to_e7(t.lat_deg),
                    deg_to_e7(t.lon_deg),
                    in_frame(t.ground_m, t.ground_m),
                ),
                (None, Some(goal)) => {
                    let ground = goal.alt_amsl_m - goal.alt_terrain_m;
                    (
                        deg_to_e7(goal.lat_deg),
                        deg_to_e7(goal.lon_deg),
                        in_frame(ground, ground),
                    )
                }
                (None, None) => (0, 0, 0.0),
            };
            items.push(item(
                cmd::NAV_LAND,
                frame_no,
                [0.0, 0.0, 0.0, f32::NAN],
                lat_e7,
                lon_e7,
                alt,
            ));
        }
        Finish::None => {}
    }
    Mission::new(options.vehicle, items)
}

#[cfg(test)]
mod build_tests {
    use super::*;

    fn home() -> Geodetic {
        Geodetic {
            lat_deg: 47.397742,
            lon_deg: 8.545594,
            alt_m: 488.0,
        }
    }

    /// Two waypoints over terrain that is 20 m above home's altitude at the second one.
    fn waypoints() -> Vec<Waypoint> {
        let w = |index, lat_deg, lon_deg, amsl: f64, terrain: f64| Waypoint {
            index,
            map: [0.0, 0.0],
            east_m: 0.0,
            north_m: 0.0,
            lat_deg,
            lon_deg,
            alt_amsl_m: amsl,
            alt_terrain_m: amsl - terrain,
            dist_m: 0.0,
            t_s: 0.0,
        };
        vec![
            w(0, 47.3977, 8.5456, 548.0, 488.0),
            w(9, 47.40123456789, 8.55123456789, 568.5, 508.0),
        ]
    }

    fn options(
        frame: AltFrame,
        takeoff_alt_m: f64,
        finish: Finish,
        vehicle: Vehicle,
    ) -> ItemOptions {
        ItemOptions {
            frame,
            takeoff_alt_m,
            finish,
            vehicle,
            home: Home::Origin,
            climb_limit_deg: 12.0,
        }
    }

    #[test]
    fn items_follow_the_frame_and_the_finish() {
        let wps = waypoints();
        // Terrain under home 3 m below home's altitude (a DEM seldom agrees to the metre).
        let home_terrain = 485.0;
        for (af, fno) in [
            (AltFrame::Relative, 3u8),
            (AltFrame::Amsl, 0),
            (AltFrame::Terrain, 10),
        ] {
            for finish in [Finish::Rtl, Finish::Land, Finish::None] {
                for takeoff in [0.0, 30.0] {
                    let m = build(
                        home(),
                        home_terrain,
                        &wps,
                        14.0,
                        &options(af, takeoff, finish, Vehicle::Copter),
                        None,
                    );
                    let it = &m.items;
                    // Home.
                    assert_eq!((it[0].command, it[0].frame, it[0].current), (16, 0, true));
                    assert_eq!((it[0].lat_e7, it[0].lon_e7), (473977420, 85455940));
                    assert_eq!(it[0].alt_m, 488.0);
                    let mut k = 1;
                    if takeoff > 0.0 {
                        let t = &it[k];
                        assert_eq!((t.command, t.frame, t.lat_e7, t.lon_e7), (22, fno, 0, 0));
                        let want = match af {
                            AltFrame::Relative => 30.0,
                            AltFrame::Amsl => 518.0,
                            AltFrame::Terrain => 33.0,
                        };
                        assert_eq!(t.alt_m, want);
                        assert!(t.params[..3] == [0.0; 3] && t.params[3].is_nan());
                        k += 1;
                    }
                    let alts: [f32; 2] = match af {
                        AltFrame::Relative => [60.0, 80.5],
                        AltFrame::Amsl => [548.0, 568.5],
                        AltFrame::Terrain => [60.0, 60.5],
                    };
                    for (n, (w, alt)) in wps.iter().zip(alts).enumerate() {
                        let p = &it[k];
                        assert_eq!((p.command, p.frame, p.current), (16, fno, false));
                        assert_eq!(p.lat_e7, (w.lat_deg * 1e7).round() as i32);
                        assert_eq!(p.lon_e7, (w.lon_deg * 1e7).round() as i32);
                        assert_eq!(p.alt_m, alt);
                        assert!(p.params[..3] == [0.0; 3] && p.params[3].is_nan());
                        k += 1;
                        // The speed right after the first waypoint, where the route begins.
                        if n == 0 {
                            let s = &it[k];
                            assert_eq!((s.command, s.frame), (178, 2));
                            assert_eq!(s.params, [1.0, 14.0, -1.0, 0.0]);
                            assert_eq!((s.lat_e7, s.lon_e7, s.alt_m), (0, 0, 0.0));
                            k += 1;
                        }
                    }
                    assert_eq!(it[k - 1].lat_e7, 474012346);
                    match finish {
                        Finish::Rtl => {
                            let r = &it[k];
                            assert_eq!(
                                (r.command, r.frame, r.lat_e7, r.lon_e7, r.alt_m),
                                (20, 0, 0, 0, 0.0)
                            );
                            assert_eq!(r.params, [0.0; 4]);
                            k += 1;
                        }
                        Finish::Land => {
                            // At the goal, on the ground (508 m AMSL under it) in the frame.
                            let ground = match af {
                                AltFrame::Relative => 20.0,
                                AltFrame::Amsl => 508.0,
                                AltFrame::Terrain => 0.0,
                            };
                            let l = &it[k];
                            assert_eq!((l.command, l.frame, l.alt_m), (21, fno, ground));
                            assert_eq!((l.lat_e7, l.lon_e7), (it[k - 1].lat_e7, it[k - 1].lon_e7));
                            k += 1;
                        }
                        Finish::None => {}
                    }
                    assert_eq!(it.len(), k, "{af:?} {finish:?} {takeoff}");
                    assert!(it.iter().all(|i| i.autocontinue));
                    assert!(it[1..].iter().all(|i| !i.current));
                    assert_eq!(m.vehicle, Vehicle::Copter);
                }
            }
        }
    }

    #[test]
    fn a_plane_takes_off_with_a_minimum_pitch_flies_airspeed_and_lands_after_a_glide() {
        let wps = waypoints();
        let goal = &wps[1];
        let touchdown = Touchdown {
            east_m: 900.0,
            north_m: 400.0,
            lat_deg: 47.402,
            lon_deg: 8.556,
            ground_m: 503.25,
            glide_m: 650.0,
            glide_deg: 5.7,
        };
        let m = build(
            home(),
            488.0,
            &wps,
            20.0,
            &options(AltFrame::Relative, 50.0, Finish::Land, Vehicle::Plane),
            Some(&touchdown),
        );
        assert_eq!(m.vehicle, Vehicle::Plane);
        let commands: Vec<u16> = m.items.iter().map(|i| i.command).collect();
        // home, takeoff, wp, speed, DO_LAND_START, the goal, NAV_LAND.
        assert_eq!(commands, [16, 22, 16, 178, 189, 16, 21]);
        // Within the 12° climb limit of `options`, in whole degrees.
        assert_eq!(m.items[1].params[0], 12.0);
        assert_eq!(plane_takeoff_pitch_deg(30.0), PLANE_TAKEOFF_PITCH_DEG);
        assert_eq!(plane_takeoff_pitch_deg(7.9), 7.0);
        assert_eq!(plane_takeoff_pitch_deg(0.5), 1.0);
        // Type 0: ArduPlane's target airspeed (type 1 would only set a minimum ground speed).
        assert_eq!(m.items[3].params, [0.0, 20.0, -1.0, 0.0]);
        let start = &m.items[4];
        assert_eq!(
            (start.lat_e7, start.lon_e7),
            (m.items[5].lat_e7, m.items[5].lon_e7)
        );
        assert_eq!(start.alt_m, m.items[5].alt_m);
        assert_eq!(start.params, [0.0; 4]);
        assert_eq!(m.items[5].lat_e7, deg_to_e7(goal.lat_deg));
        let land = &m.items[6];
        assert_eq!(
            (land.lat_e7, land.lon_e7),
            (deg_to_e7(47.402), deg_to_e7(8.556))
        );
        assert_eq!(land.alt_m, (503.25 - 488.0) as f32, "the ground above home");
    }
}
