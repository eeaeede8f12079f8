"""A kinematic flight model of an ArduCopter or ArduPlane vehicle, for the mock (``--fly``).

Sans-IO like mission_server.py: fed commands (``handle``) and simulated time (``advance``), it
sends MAVLink messages through ``out.send(msg)``: COMMAND_ACK, STATUSTEXT, GLOBAL_POSITION_INT
(5 Hz of simulated time), MISSION_CURRENT (on change and at 1 Hz), MISSION_ITEM_REACHED.  It
flies the mission held in a mission_store.MissionStore as ArduPilot's AUTO mode does (a point
mass with ArduPilot's speed, acceleration and radius parameters), and plays a pilot on demand.
Every rule it follows and where ArduPilot has it are listed in sitl/README.md, "Flight".
"""

import math

import fence_geo
import flight_params as fp
from flight_nav import Nav

POSITION_PERIOD_S = 0.2  # GLOBAL_POSITION_INT at 5 Hz
CURRENT_PERIOD_S = 1.0  # MISSION_CURRENT at 1 Hz
TERRAIN_UPDATE_S = 0.1  # AP_Terrain::update at 10 Hz (the vehicles' scheduler tables)
TERRAIN_STREAM_S = 1.0  # SRn_EXTRA3, which carries TERRAIN_REPORT and TERRAIN_REQUEST
MAX_STEP_S = 0.05  # physics sub-step
FENCE_PERIOD_S = 0.04  # Copter::fence_checks_async at 25 Hz
FENCE_GIVE_UP_M = 100.0  # AC_FENCE_GIVE_UP_DISTANCE: farther out, LAND instead of RTL
FENCE_ALT_MAX, FENCE_CIRCLE, FENCE_POLYGON = 1, 2, 4  # FENCE_TYPE bits (AC_FENCE_TYPE_*)
FENCE_NAMES = ("Max Alt", "Circle", "Polygon")  # AC_Fence::get_fence_names
SEVERITY_NOTICE = 5

MAV_CMD_NAV_TAKEOFF = 22
MAV_CMD_DO_SET_MODE = 176
MAV_CMD_MISSION_START = 300
MAV_CMD_COMPONENT_ARM_DISARM = 400
SET_MODE_MSG_ID = 11  # ArduPilot acks the SET_MODE message with this as "command"
ACCEPTED, DENIED, FAILED, UNSUPPORTED = 0, 2, 4, 3
FORCE_ARM, FORCE_DISARM = 2989, 21196  # GCS_Common.cpp magic_force_arm/disarm_value
MODE_FLAG_CUSTOM = 1
MODE_FLAG_ARMED = 128
STATE_STANDBY, STATE_ACTIVE = 3, 4
SEVERITY_CRITICAL, SEVERITY_WARNING, SEVERITY_INFO = 2, 4, 6
# MISSION_CURRENT mission_state (MISSION_STATE enum)
NO_MISSION, NOT_STARTED, ACTIVE, PAUSED, COMPLETE = 1, 2, 3, 4, 5


class Options:
    """What the flight model is told from the command line."""

    def __init__(self, **kw):
        self.vehicle = "copter"
        self.params = None
        self.ekf_delay_s = 5.0
        self.refuse_arm = None
        self.operator_arm_s = None
        self.operator_mode = None  # (seq, mode name, seconds)
        self.silent_at_item = None
        self.terrain = None  # a terrain.Terrain, or None: no terrain protocol at all
        for k, v in kw.items():
            if not hasattr(self, k):
                raise TypeError("unknown option %s" % k)
            setattr(self, k, v)
        if self.params is None:
            self.params = fp.defaults(self.vehicle)


class Flight:
    """The vehicle's flight state and its mission execution; see the module text."""

    def __init__(self, mav, store, configured_home, out, options, log, on_silent=None,
                 on_state_change=None, mission_ready=None, fence=None, rally=None):
        self.mav = mav
        self.store = store
        self.fence = fence  # fence_store.FenceStore (None: no fence)
        self.rally = rally  # fence_store.RallyStore (None: no rally points)
        self.configured_home = configured_home
        self.out = out
        self.opt = options
        self.log = log
        self.on_silent = on_silent
        self.on_state_change = on_state_change
        self.mission_ready = mission_ready or (lambda: len(store) > 1)
        self.copter = options.vehicle == "copter"
        self.modes = fp.modes(options.vehicle)
        self.t = 0.0
        self.mode = 0  # STABILIZE (copter) / MANUAL (plane): what each boots in
        self.armed = False
        self.auto_armed = False
        self.ref = None  # (lat, lon, alt AMSL) of the local frame, fixed at the first arming
        self.nav = Nav(self)
        self.next_position = 0.0
        self.next_current = 0.0
        self.last_current = None
        self.timers = []  # (simulated time, fn)
        self.ready_since = None
        self.operator_armed = False
        self.operator_mode_done = False
        self.terrain = options.terrain
        self.next_terrain_update = 0.0
        self.next_terrain_stream = 0.0
        self.next_fence = 0.0
        self.breaches = 0  # AC_Fence::_breached_fences

    # -- frames -------------------------------------------------------------------------------

    def home_location(self):
        """Where home is before the first arming: --home, or item 0 of a stored mission."""
        if any(self.configured_home) or len(self.store) == 0:
            return self.configured_home
        item0 = self.store.items[0]
        return (item0["x"] / 1e7, item0["y"] / 1e7, item0["z"])

    def frame_ref(self):
        return self.ref if self.ref is not None else self.home_location()

    def to_neu(self, lat, lon, alt_amsl):
        """Local north, east, up (m) of a location, flat earth around the frame's origin."""
        lat0, lon0, alt0 = self.frame_ref()
        # ArduPilot's LOCATION_SCALING_FACTOR: metres per 1e-7 degree of latitude
        scale = 0.011131884502145034 * 1e7
        return ((lat - lat0) * scale, (lon - lon0) * scale * math.cos(math.radians(lat0)),
                alt_amsl - alt0)

    def to_location(self, n, e, u):
        lat0, lon0, alt0 = self.frame_ref()
        scale = 0.011131884502145034 * 1e7
        coslat = max(math.cos(math.radians(lat0)), 1e-9)
        return lat0 + n / scale, lon0 + e / (scale * coslat), alt0 + u

    def item_target(self, item):
        """The local target of a positioned item: its frame's altitude; lat/lon 0 = here."""
        lat0, lon0, alt0 = self.frame_ref()
        if item["frame"] in (0, 5):  # global: AMSL
            u = item["z"] - alt0
        else:  # relative (3, 6) and terrain (10, 11: no terrain here, so relative to home)
            u = self.nav.home[2] + item["z"]
        if item["x"] == 0 and item["y"] == 0:
            return (self.nav.pos[0], self.nav.pos[1], u)
        n, e, _ = self.to_neu(item["x"] / 1e7, item["y"] / 1e7, alt0)
        return (n, e, u)

    # -- time ---------------------------------------------------------------------------------

    def at(self, when, fn):
        """Run ``fn()`` at simulated time ``when``."""
        self.timers.append((when, fn))
        self.timers.sort(key=lambda x: x[0])

    def advance(self, t_target):
        """Step the simulation to ``t_target`` s, sending what happens in time order."""
        while self.t < t_target - 1e-9:
            while self.timers and self.timers[0][0] <= self.t + 1e-9:
                self.timers.pop(0)[1]()
            self._operator_arm()
            if self.t >= self.next_position - 1e-9:
                self._send_position()
                self.next_position += POSITION_PERIOD_S
            if self.t >= self.next_current - 1e-9:
                self.send_mission_current(force=True)
                self.next_current += CURRENT_PERIOD_S
            if self.terrain is not None:
                self._terrain_tick()
            if self.t >= self.next_fence - 1e-9:
                self._fence_tick()
                self.next_fence = max(self.next_fence + FENCE_PERIOD_S, self.t)
            dt = min(MAX_STEP_S, t_target - self.t, self.next_position - self.t,
                     self.next_current - self.t)
            if self.opt.params["FENCE_ENABLE"]:  # else steps as without a fence
                dt = min(dt, self.next_fence - self.t)
            if self.terrain is not None and self.terrain.active:  # else steps as without it
                dt = min(dt, self.next_terrain_update - self.t, self.next_terrain_stream - self.t)
            if self.timers:
                dt = min(dt, max(self.timers[0][0] - self.t, 1e-6))
            dt = max(dt, 1e-6)
            self.nav.step(dt)
            self.t += dt
            self.nav.check()

    # -- fence and rally points ----------------------------------------------------------------

    def _fence_breaches(self):
        """(bitmask of breached FENCE_TYPE fences, metres past the worst) (AC_Fence::check)."""
        p = self.opt.params
        types = int(p["FENCE_TYPE"])
        n, e, u = self.nav.pos
        home = self.nav.home
        hit, past = 0, 0.0
        if types & FENCE_ALT_MAX and u - home[2] >= p["FENCE_ALT_MAX"]:
            hit, past = hit | FENCE_ALT_MAX, max(past, u - home[2] - p["FENCE_ALT_MAX"])
        from_home = math.hypot(n - home[0], e - home[1])
        if types & FENCE_CIRCLE and from_home >= p["FENCE_RADIUS"]:
            hit, past = hit | FENCE_CIRCLE, max(past, from_home - p["FENCE_RADIUS"])
        if types & FENCE_POLYGON and self.fence is not None and len(self.fence):
            zones = fence_geo.zones(self.fence.items, lambda la, lo: self.to_neu(la, lo, 0)[:2])
            worst = fence_geo.breach((n, e), zones)
            if worst is not None:
                hit, past = hit | FENCE_POLYGON, max(past, worst)
        return hit, past

    def _fence_tick(self):
        """Copter::fence_check / Plane::fence_check with FENCE_ACTION 0 (report) or 1 (RTL or
        LAND): a new breach is announced and flown home; its end is announced too."""
        if not self.opt.params["FENCE_ENABLE"] or not self.armed:
            self.breaches = 0
            return
        hit, past = self._fence_breaches()
        new = hit & ~self.breaches
        if self.breaches and not hit and not self.nav.landed:
            self.text(SEVERITY_NOTICE, "Fence breach cleared")
        self.breaches = hit
        if not new:
            return
        if self.nav.landed:
            self.disarm(checks=False)  # ap.land_complete: disarm at once
            return
        self.text(SEVERITY_NOTICE, "%s breached" % fence_names(new))
        self.log("fence breached (%d), %.1f m past" % (new, past))
        if self.opt.params["FENCE_ACTION"] == 0:
            return
        if self.copter and past > FENCE_GIVE_UP_M:
            self.set_mode(self.modes["LAND"], "fence")
        elif not self.set_mode(self.modes["RTL"], "fence") and self.copter:
            self.set_mode(self.modes["LAND"], "fence")

    def rtl_destination(self):
        """Where RTL goes, north/east m: AP_Rally::calc_best_rally_or_home_location — the
        nearest rally point (none at 0, 0) unless all are beyond RALLY_LIMIT_KM, taken over
        home when home is not included (RALLY_INCL_HOME 0) or farther."""
        home = (self.nav.home[0], self.nav.home[1])
        here = (self.nav.pos[0], self.nav.pos[1])
        best = None
        for it in (self.rally.items if self.rally is not None else []):
            if it["x"] == 0 and it["y"] == 0:
                continue
            point = self.to_neu(it["x"] / 1e7, it["y"] / 1e7, 0)[:2]
            d = math.hypot(point[0] - here[0], point[1] - here[1])
            if best is None or d < best[0]:
                best = (d, point)
        p = self.opt.params
        if best is None or (p["RALLY_LIMIT_KM"] > 0 and best[0] > p["RALLY_LIMIT_KM"] * 1000):
            return home
        if not p["RALLY_INCL_HOME"] or best[0] < math.hypot(home[0] - here[0], home[1] - here[1]):
            return best[1]
        return home

    # -- terrain ------------------------------------------------------------------------------

    def terrain_args(self):
        """(now ms, position, home, mission items, altitude above home m) for terrain.py;
        positions as (lat, lon) deg*1e7, None before the position estimate / a home."""
        known = self.t >= self.opt.ekf_delay_s
        lat, lon, _ = self.to_location(*self.nav.pos)
        position = (int(round(lat * 1e7)), int(round(lon * 1e7))) if known else None
        hlat, hlon, _ = self.to_location(*self.nav.home)
        home = (int(round(hlat * 1e7)), int(round(hlon * 1e7)))
        home = home if home != (0, 0) else None
        return (int(round(self.t * 1000)), position, home, self.store.items,
                self.nav.pos[2] - self.nav.home[2])

    def _terrain_tick(self):
        if self.t >= self.next_terrain_update - 1e-9:
            now, position, home, items, _ = self.terrain_args()
            self.terrain.update(now, position, home, items)
            self.next_terrain_update = max(self.next_terrain_update + TERRAIN_UPDATE_S, self.t)
        if self.t >= self.next_terrain_stream - 1e-9:
            now, position, _, _, rel_alt = self.terrain_args()
            self.terrain.stream(now, position, rel_alt)
            self.next_terrain_stream = max(self.next_terrain_stream + TERRAIN_STREAM_S, self.t)

    # -- messages out -------------------------------------------------------------------------

    def text(self, severity, text):
        self.out.send(self.mav.statustext_encode(severity, text.encode()[:50]))

    def _send_position(self):
        n, e, u = self.nav.pos
        vn, ve, vu = self.nav.vel
        lat, lon, alt = self.to_location(n, e, u)
        hdg = int(round(math.degrees(self.nav.heading) * 100)) % 36000
        self.out.send(self.mav.global_position_int_encode(
            int(self.t * 1000) & 0xFFFFFFFF, int(round(lat * 1e7)), int(round(lon * 1e7)),
            int(round(alt * 1000)), int(round((u - self.nav.home[2]) * 1000)),
            int(round(vn * 100)), int(round(ve * 100)), int(round(-vu * 100)), hdg))

    def send_mission_current(self, force=False):
        """MISSION_CURRENT: the current nav item, at 1 Hz and whenever it changes."""
        count = len(self.store)
        seq = self.nav.current_seq()
        if count <= 1:
            state = NO_MISSION
        else:
            state = {"running": ACTIVE, "stopped": PAUSED, "complete": COMPLETE}.get(
                self.nav.mission_state, NOT_STARTED)
        fields = (seq, max(count - 1, 0), state, 1 if self.mode == self.modes["AUTO"] else 2)
        if force or fields != self.last_current:
            self.last_current = fields
            self.out.send(self.mav.mission_current_encode(*fields))

    def item_reached(self, seq):
        """MISSION_ITEM_REACHED, and what the pilot flags do when an item is reached."""
        self.out.send(self.mav.mission_item_reached_encode(seq))
        if self.opt.silent_at_item == seq and self.on_silent is not None:
            self.on_silent("item %d reached (--silent-at-item)" % seq)
        om = self.opt.operator_mode
        if om is not None and om[0] == seq and not self.operator_mode_done:
            self.operator_mode_done = True
            # after this item's successor has started, as a pilot's switch comes later
            self.at(self.t, lambda: self.set_mode(self.modes[om[1]], "pilot"))
            self.at(self.t + om[2], lambda: self.set_mode(self.modes["AUTO"], "pilot"))

    def heartbeat(self):
        """The HEARTBEAT fields the flight state decides."""
        return dict(custom_mode=self.mode,
                    base_mode_flags=(MODE_FLAG_ARMED if self.armed else 0) | MODE_FLAG_CUSTOM,
                    system_status=STATE_ACTIVE if self.armed else STATE_STANDBY)

    def _changed(self):
        if self.on_state_change is not None:
            self.on_state_change()

    # -- commands in --------------------------------------------------------------------------

    def handle(self, msg, sysid, compid):
        """COMMAND_LONG, COMMAND_INT and SET_MODE addressed to this vehicle."""
        kind = msg.get_type()
        if kind in ("TERRAIN_DATA", "TERRAIN_CHECK"):  # these carry no target
            if self.terrain is not None:
                self.terrain.handle(msg, *self.terrain_args())
            return
        if kind in ("SET_MODE", "COMMAND_LONG", "COMMAND_INT"):
            # One line per command heard, whoever it is for: the tests read it to prove that
            # mavplan commands nothing without --arm.
            what = msg.custom_mode if kind == "SET_MODE" else msg.command
            self.log("%s %s from %d/%d" % (kind, what, msg.get_srcSystem(),
                                           msg.get_srcComponent()))
        if kind == "SET_MODE":
            if msg.target_system not in (0, sysid):
                return
            result = self._do_set_mode(msg.base_mode, msg.custom_mode)
            self._ack(msg, SET_MODE_MSG_ID, result)
            return
        if kind not in ("COMMAND_LONG", "COMMAND_INT"):
            return
        if msg.target_system not in (0, sysid) or msg.target_component not in (0, compid):
            return
        p1, p2 = msg.param1, msg.param2
        if msg.command == MAV_CMD_COMPONENT_ARM_DISARM:
            result = self._arm_disarm(p1, p2)
        elif msg.command == MAV_CMD_DO_SET_MODE:
            result = self._do_set_mode(p1, p2)
        elif msg.command == MAV_CMD_MISSION_START:
            result = self._mission_start(p1, p2)
        else:
            result = UNSUPPORTED
        self._ack(msg, msg.command, result)

    def _ack(self, msg, command, result):
        self.out.send(self.mav.command_ack_encode(command, result, 0, 0, msg.get_srcSystem(),
                                                  msg.get_srcComponent()))

    def _arm_disarm(self, p1, p2):
        # GCS_MAVLINK::handle_command_component_arm_disarm
        if p1 == 1:
            if self.armed:
                return ACCEPTED
            return ACCEPTED if self.arm(checks=int(p2) != FORCE_ARM) else FAILED
        if p1 == 0:
            return ACCEPTED if self.disarm(checks=int(p2) != FORCE_DISARM) else FAILED
        return UNSUPPORTED

    def arm(self, checks=True, by_gcs=True):
        """AP_Arming::arm: pre-arm checks, then (unless forced) the arm checks, reported as
        "Arm: ..." since they run from arm()."""
        ok = True
        if self.t < self.opt.ekf_delay_s:  # mandatory, even when forced
            self.text(SEVERITY_CRITICAL, "Arm: Need Position Estimate")
            ok = False
        if checks and self.opt.refuse_arm is not None:
            self.text(SEVERITY_CRITICAL, "Arm: %s" % self.opt.refuse_arm)
            ok = False
        if checks and self.terrain is not None:
            failure = self.terrain.pre_arm_failure(self.store.items)
            if failure is not None:  # AP_Arming::terrain_checks, through check_failed
                self.text(SEVERITY_CRITICAL, "Arm: %s" % failure)
                ok = False
        if ok and checks and self.copter and self.mode in (
                self.modes["AUTO"], self.modes["RTL"], self.modes["LAND"]):
            self.text(SEVERITY_CRITICAL, "Arm: %s mode not armable"
                      % fp.mode_name("copter", self.mode))
            ok = False
        if not ok:
            return False
        if self.ref is None:
            self.ref = self.home_location()
        self.armed = True
        self.auto_armed = False
        self.nav.on_arm()
        if self.copter:
            self.text(SEVERITY_INFO, "Arming motors")  # SITL builds say so
        self.log("armed in %s" % fp.mode_name(self.opt.vehicle, self.mode))
        self._changed()
        if not self.copter and self.mode == self.modes["AUTO"]:
            self.nav.start_or_resume()
        return True

    def disarm(self, checks=True):
        """AP_Arming_Copter::disarm: a GCS may not disarm a flying vehicle unless forced."""
        if not self.armed:
            return True
        if checks and not self.nav.landed:
            return False
        self.armed = False
        self.auto_armed = False
        if self.copter:
            self.text(SEVERITY_INFO, "Disarming motors")
        self.nav.on_disarm()
        self.log("disarmed")
        self._changed()
        return True

    def _do_set_mode(self, base_mode, custom_mode):
        if not int(base_mode) & MODE_FLAG_CUSTOM:
            return UNSUPPORTED
        return ACCEPTED if self.set_mode(int(custom_mode), "gcs") else FAILED

    def set_mode(self, number, reason):
        """Copter::set_mode / Plane::set_mode for the modes the model knows."""
        if number == self.mode:
            return True
        if number not in self.modes.values():
            self.text(SEVERITY_WARNING, "No such mode %u" % number)
            return False
        name = fp.mode_name(self.opt.vehicle, number)
        auto = self.modes["AUTO"]
        if self.copter and number == auto and self.armed:
            # ModeAuto::init: with checks (armed) a mission is needed, and on the ground it
            # must start with a takeoff
            if len(self.store) <= 1:
                self.text(SEVERITY_WARNING, "Mode change to AUTO failed: init failed")
                return False
            if self.nav.landed and not self.nav.starts_with_takeoff():
                self.text(SEVERITY_CRITICAL, "Auto: Missing Takeoff Cmd")
                self.text(SEVERITY_WARNING, "Mode change to AUTO failed: init failed")
                return False
        if self.mode == auto:
            self.nav.stop_mission()  # ModeAuto::exit
        self.mode = number
        self.log("mode %s (%s)" % (name, reason))
        self.nav.enter_mode(name)
        self._changed()
        self.send_mission_current()
        return True

    def _mission_start(self, p1, p2):
        if self.copter:
            # GCS_MAVLINK_Copter::handle_MAV_CMD_MISSION_START
            if p1 != 0 or p2 != 0:
                return DENIED
            if not self.set_mode(self.modes["AUTO"], "gcs"):
                return FAILED
            self.auto_armed = True
            if self.nav.mission_state != "running":
                self.nav.start_or_resume()
            return ACCEPTED
        self.set_mode(self.modes["AUTO"], "gcs")  # Plane: always ACCEPTED
        return ACCEPTED

    def _operator_arm(self):
        """--operator-arm: a pilot arms and starts the mission once it is there."""
        if self.opt.operator_arm_s is None or self.operator_armed:
            return
        if not self.mission_ready():
            self.ready_since = None
            return
        if self.ready_since is None:
            self.ready_since = self.t
        if self.t < max(self.ready_since, self.opt.ekf_delay_s) + self.opt.operator_arm_s:
            return
        self.operator_armed = True
        self.log("operator: arming and starting the mission")
        if self.copter:
            self.set_mode(self.modes["GUIDED"], "pilot")
        if not self.arm(by_gcs=False):
            self.log("operator: arming refused")
            return
        self.set_mode(self.modes["AUTO"], "pilot")
        if self.copter:
            self.auto_armed = True  # the pilot raises the throttle
            if self.nav.mission_state != "running":
                self.nav.start_or_resume()


def fence_names(fences):
    """AC_Fence::get_fence_names: "Polygon fence", "Max Alt and Circle fences", ..."""
    names = [name for bit, name in enumerate(FENCE_NAMES) if fences & (1 << bit)]
    text = names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
    return text + (" fences" if len(names) > 1 else " fence")
