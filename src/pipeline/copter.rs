//! How ArduPilot takes what the mission says, where it differs from the items' names: the
//! return of a finishing RTL (to home or the rally point it picks), the vertical speeds of
//! steep legs, the room its fence storage has; the planned mission's warnings come from these.

use super::{route, Planned, RTL_ALT_M, WPNAV_SPEED_DN_MPS, WPNAV_SPEED_UP_MPS};
use crate::mission::Finish;
use crate::waypoints;

impl Planned {
    /// Least height above the terrain of the way ArduCopter returns from the goal after a
    /// finishing RTL (`ArduCopter/mode_rtl.cpp`, `compute_return_target`: the return altitude
    /// is the highest of the current one, RTL_ALT above home and the rally point's, flown
    /// straight home or to the rally point AP_Rally picks; the RTL cone and a changed RTL_ALT
    /// left out), metres; `None` without an RTL or off the terrain model.
    pub fn copter_return_clearance_m(&self) -> Option<f64> {
        let goal = self.waypoints.last()?;
        if self.spec.items.finish != Finish::Rtl {
            return None;
        }
        // To the rally point ArduPilot picks, if any (`ModeRTL::compute_return_target`: the
        // return altitude is at least the rally point's above home, ignored when negative).
        let (to, floor_m) = match self.copter_return_rally() {
            Some(k) => {
                let r = &self.mission.rally[k];
                (
                    (r.position.lat_deg(), r.position.lon_deg()),
                    f64::from(r.alt_m).max(0.0),
                )
            }
            None => ((self.home.lat_deg, self.home.lon_deg), 0.0),
        };
        let to = self.spec.frame.local.latlon_to_map(to.0, to.1);
        let alt = goal
            .alt_amsl_m
            .max(self.home.alt_m + RTL_ALT_M)
            .max(self.home.alt_m + floor_m);
        let (from, to) = ([goal.east_m, goal.north_m, alt], [to.0, to.1, alt]);
        waypoints::line_clearance(self.terrain.as_ref(), from, to, 0).ok()
    }

    /// The rally point (index in `mission.rally`) a finishing RTL flies to, as the fence
    /// stage's route says ([`route`]); `None` for home.
    pub fn copter_return_rally(&self) -> Option<usize> {
        let end = route(&self.mission, self.spec.items.finish).points.pop()?;
        end.1
            .strip_prefix("rally point ")
            .and(self.mission.rally.iter().position(|r| r.position == end.0))
    }

    /// ArduCopter flies a leg at the commanded horizontal speed but climbs at most at
    /// WPNAV_SPEED_UP (default 2.5 m/s) and sinks at most at WPNAV_SPEED_DN (1.5 m/s)
    /// (`AC_WPNav`: the S-curve's kinematic limits), so a steeper leg is flown slower than
    /// planned: say what the legs need.
    pub(super) fn copter_vertical_speeds(&self) -> Option<String> {
        let v = self.plan.timing.speed_mps;
        let (mut up, mut down) = (0.0f64, 0.0f64);
        for w in self.waypoints.windows(2) {
            let h = (w[1].east_m - w[0].east_m).hypot(w[1].north_m - w[0].north_m);
            if h > 0.0 {
                let rate = v * (w[1].alt_amsl_m - w[0].alt_amsl_m) / h;
                up = up.max(rate);
                down = down.max(-rate);
            }
        }
        let cms = |r: f64| (r * 100.0 / 50.0).ceil() * 50.0; // the parameters' 50 cm/s steps
        (up > WPNAV_SPEED_UP_MPS || down > WPNAV_SPEED_DN_MPS).then(|| {
            format!(
                "at {v:.1} m/s the legs climb at up to {up:.1} m/s and sink at up to {down:.1} m/s; ArduCopter's defaults (WPNAV_SPEED_UP 250, WPNAV_SPEED_DN 150 cm/s) would fly them slower than planned: set WPNAV_SPEED_UP to at least {:.0} and WPNAV_SPEED_DN to at least {:.0} cm/s",
                cms(up).max(250.0),
                cms(down).max(150.0)
            )
        })
    }

    /// When the fence would not fit ArduPilot's fence storage, what to do: the layout of boards
    /// of 16 kB and more and SITL (`libraries/StorageManager/StorageManager.cpp`: 560 bytes
    /// for a copter, 672 for a plane; `AC_PolyFence_loader::max_items` is that over 8, the
    /// bytes of a point), which the mock vehicle keeps too.
    pub(super) fn fence_storage(&self) -> Option<String> {
        let fence = &self.mission.fence;
        if fence.is_empty() {
            return None;
        }
        let (vehicle, room) = match self.mission.vehicle {
            crate::mission::Vehicle::Copter => ("ArduCopter", 560),
            crate::mission::Vehicle::Plane => ("ArduPlane", 672),
        };
        let (bytes, items) = (
            crate::fence::storage_bytes(fence),
            self.mission
                .items_of(crate::mission::MissionKind::Fence)
                .len(),
        );
        (bytes > room || items > room / 8).then(|| {
            format!(
                "the fence takes {bytes} bytes of fence storage in {items} items; {vehicle} keeps {room} bytes ({} items) on boards of 16 kB and more and in SITL, so its upload would fail (\"Fence exceeds storage size\"): lower fence.max_vertices or make fewer zones",
                room / 8
            )
        })
    }
}
