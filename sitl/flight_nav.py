"""The mission executor and the point-mass motion of the mock's flight model (sitl/flight.py).

``Nav`` keeps position (north, east, up in metres from the local origin), velocity and heading,
runs the stored mission the way AP_Mission does (the next nav command, the do commands before
it, MISSION_ITEM_REACHED when a command completes) and moves the vehicle toward its current
target: a copter as a point mass with bounded horizontal and vertical speeds and acceleration, a
plane at constant airspeed with a bank-limited turn rate and bounded climb and sink.  The
rules and their sources are in sitl/README.md, "Flight".
"""

import math

GRAVITY = 9.80665
NAV_TAKEOFF, NAV_WAYPOINT, NAV_RTL, NAV_LAND = 22, 16, 20, 21
NAV_LOITER_UNLIM, NAV_LOITER_TIME = 17, 19
DO_CHANGE_SPEED = 178
NAV_LAST = 95  # AP_Mission::is_nav_cmd: ids up to MAV_CMD_NAV_LAST are nav commands
# AP_Mission::Mission_Command::type(): the names "Mission: N <type>" reports
TYPE_NAMES = {16: "WP", 17: "LoitUnlim", 18: "LoitTurns", 19: "LoitTime", 20: "RTL",
              21: "Land", 22: "Takeoff", 177: "Jump", 178: "ChangeSpeed", 189: "LandStart"}
INFO = 6
HOLD_MODES = ("STABILIZE", "ACRO", "ALT_HOLD", "GUIDED", "LOITER", "CIRCLE", "POSHOLD", "BRAKE")


POS_P = 1.0  # PSC_POSXY_P and PSC_POSZ_P, ArduCopter's defaults


def _sqrt_controller(error, p, accel, dt):
    """AP_Math's sqrt_controller for a non-negative ``error``: ``p * error`` within
    accel / p² of the target, sqrt(2 accel (error - accel / 2p²)) beyond; never more than
    closes the error in one step."""
    linear = accel / (p * p)
    if error > linear:
        out = math.sqrt(2.0 * accel * (error - linear / 2.0))
    else:
        out = error * p
    return min(out, error / dt) if dt > 0 else out


def _limit(vec, length):
    norm = math.hypot(*vec)
    if norm <= length or norm == 0:
        return vec
    return tuple(c * length / norm for c in vec)


class Nav:
    """Motion and mission state of the vehicle; ``f`` is the owning flight.Flight."""

    def __init__(self, f):
        self.f = f
        self.p = f.opt.params
        self.pos = [0.0, 0.0, 0.0]
        self.vel = [0.0, 0.0, 0.0]
        self.heading = 0.0
        self.home = (0.0, 0.0, 0.0)
        self.landed = True
        self.mission_state = None  # None (not started), "running", "stopped", "complete"
        self.nav_seq = None
        self.act = {"kind": "ground"}
        self.origin = None  # where the next leg starts: the last destination reached
        self._reset_speeds()

    # -- speeds -------------------------------------------------------------------------------

    def _reset_speeds(self):
        if self.f.copter:
            self.speed_xy = self.p["WPNAV_SPEED"] / 100.0
            self.speed_up = self.p["WPNAV_SPEED_UP"] / 100.0
            self.speed_dn = self.p["WPNAV_SPEED_DN"] / 100.0
        else:
            self.airspeed = self.p["AIRSPEED_CRUISE"]

    # -- mission ------------------------------------------------------------------------------

    def items(self):
        return self.f.store.items

    def current_seq(self):
        return self.nav_seq if self.nav_seq is not None else 0

    def starts_with_takeoff(self):
        """AP_Mission::starts_with_takeoff_cmd: the first nav command is a takeoff."""
        for item in self.items()[1:]:
            if item["command"] <= NAV_LAST:
                return item["command"] == NAV_TAKEOFF
        return False

    def start_or_resume(self):
        """AP_Mission::start_or_resume with MIS_RESTART=0: resume a stopped mission at its
        current nav command (flown afresh from here), else start at item 1."""
        if self.mission_state == "stopped" and self.nav_seq is not None \
                and self.nav_seq < len(self.items()):
            self.mission_state = "running"
            self.origin = None  # resumed: the leg is flown afresh from here
            self._start_nav(self.nav_seq)
            return
        self.mission_state = "running"
        self._reset_speeds()
        self._advance(1)

    def stop_mission(self):
        if self.mission_state == "running":
            self.mission_state = "stopped"

    def _advance(self, seq):
        """Start the do commands from ``seq`` on and the next nav command (AP_Mission's
        advance_current_nav_cmd); the do commands complete at once."""
        items = self.items()
        done = []
        while seq < len(items) and items[seq]["command"] > NAV_LAST:
            self._announce(seq)
            self._do_command(items[seq])
            done.append(seq)
            seq += 1
        if seq < len(items):
            self._start_nav(seq)
        else:
            self.mission_state = "complete"
            self.f.log("mission complete")
            self._hold_here()
        self.f.send_mission_current()
        for k in done:
            self.f.item_reached(k)

    def _announce(self, seq):
        command = self.items()[seq]["command"]
        self.f.text(INFO, "Mission: %u %s" % (seq, TYPE_NAMES.get(command, "?")))

    def _do_command(self, item):
        if item["command"] != DO_CHANGE_SPEED or item["param2"] <= 0:
            return  # DO_LAND_START is a marker; DO_JUMP and the rest are not modelled
        kind, speed = int(item["param1"]), item["param2"]
        if not self.f.copter:
            self.airspeed = speed
        elif kind == 2:
            self.speed_up = speed
        elif kind == 3:
            self.speed_dn = speed
        else:
            self.speed_xy = speed

    def _start_nav(self, seq):
        self.nav_seq = seq
        self._announce(seq)
        item = self.items()[seq]
        command = item["command"]
        here = tuple(self.pos)
        if command == NAV_TAKEOFF:
            target = self.f.item_target(item)
            u = target[2]
            if self.f.copter:
                u = max(u, here[2] + (1.0 if self.landed else 0.0))
            self.act = {"kind": "takeoff", "u": u, "target": (here[0], here[1], u)}
        elif command == NAV_RTL:
            self.act = self._rtl_activity()
        elif command == NAV_LAND and self.f.copter:
            target = self.f.item_target(item)
            self.act = {"kind": "land", "stage": "fly", "ground": target[2],
                        "target": (target[0], target[1], here[2])}
        else:
            target = self.f.item_target(item)
            hold = item["param1"] if command in (NAV_WAYPOINT, NAV_LOITER_TIME) else 0.0
            if command == NAV_LOITER_UNLIM:
                hold = float("inf")
            stop = hold > 0 or not self._next_is_wp(seq)
            start = self.origin if self.origin is not None else here
            self.origin = None
            self.act = {"kind": "wp", "target": target, "start": start, "hold": hold,
                        "since": None, "stop": stop,
                        "corner": 0.0 if stop else self._corner(here, target, seq),
                        "turn_deg": self._turn_deg(start, target, seq)}

    def _next_is_wp(self, seq):
        for item in self.items()[seq + 1:]:
            if item["command"] <= NAV_LAST:
                return item["command"] == NAV_WAYPOINT and item["param1"] <= 0
        return False

    def _turn_deg(self, start, target, seq):
        """The horizontal turn at ``target`` into the next nav item's leg, degrees (180 when
        there is none: the vehicle turns for whatever comes next)."""
        nxt = next((i for i in self.items()[seq + 1:] if i["command"] <= NAV_LAST), None)
        if nxt is None or nxt["command"] != NAV_WAYPOINT:
            return 180.0
        after = self.f.item_target(nxt)
        a = math.atan2(target[1] - start[1], target[0] - start[0])
        b = math.atan2(after[1] - target[1], after[0] - target[0])
        return abs(math.degrees((b - a + math.pi) % (2 * math.pi) - math.pi))

    def _corner(self, here, target, seq):
        """The share of the leg's speed kept through the corner at ``target`` into the next
        waypoint's leg: the cosine of the turn, at least 0. ArduCopter's S-curves slow the
        vehicle for a corner so that the turn stays within WPNAV_ACCEL, and stop it for a
        right angle or more (AC_WPNav::set_wp_destination_next_loc, SCurve); the cosine is
        the mock's simple stand-in for that (a straight on: full speed; a climb into a level
        leg: a stop)."""
        nxt = next((i for i in self.items()[seq + 1:] if i["command"] <= NAV_LAST), None)
        if nxt is None:
            return 0.0
        after = self.f.item_target(nxt)
        a = [t - h for t, h in zip(target, here)]
        b = [n - t for n, t in zip(after, target)]
        na = math.sqrt(sum(c * c for c in a))
        nb = math.sqrt(sum(c * c for c in b))
        if na < 1e-6 or nb < 1e-6:
            return 1.0
        return max(0.0, sum(x * y for x, y in zip(a, b)) / (na * nb))

    def _rtl_activity(self):
        """Copter ModeRTL: climb to RTL_ALT (or stay higher), return, loiter, land.
        Plane: fly home at ALT_HOLD_RTL and loiter there."""
        dest = self.f.rtl_destination()  # home, or the best rally point
        if self.f.copter:
            u = max(self.home[2] + self.p["RTL_ALT"] / 100.0, self.pos[2])
            return {"kind": "rtl", "stage": "climb", "u": u, "dest": dest,
                    "target": (self.pos[0], self.pos[1], u), "since": None}
        u = self.home[2] + self.p["ALT_HOLD_RTL"] / 100.0
        if self.p["ALT_HOLD_RTL"] < 0:
            u = self.pos[2]
        return {"kind": "loiter", "center": dest, "u": u}

    def _hold_here(self):
        if self.f.copter:
            self.act = ({"kind": "ground"} if self.landed
                        else {"kind": "hold", "target": tuple(self.pos)})
        else:
            self.act = {"kind": "loiter", "center": (self.pos[0], self.pos[1]),
                        "u": self.pos[2]}

    def enter_mode(self, name):
        """What a new mode flies (AUTO starts or resumes the mission)."""
        if name == "AUTO":
            self.start_or_resume()
        elif name == "RTL":
            self.act = self._rtl_activity()
        elif name == "LAND" and self.f.copter:
            self.act = {"kind": "land", "stage": "descend", "ground": self.home[2],
                        "target": tuple(self.pos)}
        elif name == "TAKEOFF" and not self.f.copter:
            u = self.home[2] + self.p["TKOFF_ALT"]
            self.act = {"kind": "takeoff", "u": u, "mode": True}
        elif self.f.copter or name in ("LOITER", "GUIDED", "CIRCLE"):
            self._hold_here()
        else:
            self.act = {"kind": "straight", "u": self.pos[2]}

    def on_arm(self):
        self.home = tuple(self.pos)  # home is set where the vehicle arms

    def on_disarm(self):
        self.vel = [0.0, 0.0, 0.0]
        self.mission_state = None  # AP_Mission::reset on disarm
        self.nav_seq = None
        self.act = {"kind": "ground"} if self.landed else self.act
        self.f.send_mission_current()

    # -- completion ---------------------------------------------------------------------------

    def check(self):
        """Has the current activity finished (the nav command verified)?"""
        a = self.act
        kind = a["kind"]
        f = self.f
        if not f.armed:
            return
        if kind == "takeoff":
            if self.f.copter and self.pos[2] >= a["u"] - 1e-3:
                self._nav_done()
            elif not self.f.copter and self.pos[2] > a["u"]:
                f.text(INFO, "Takeoff complete at %.2fm" % (self.pos[2] - self.home[2]))
                if a.get("mode"):
                    self._hold_here()
                else:
                    self._nav_done()
        elif kind == "wp":
            if f.copter:
                self._check_copter_wp(a)
            else:
                self._check_plane_wp(a)
        elif kind == "rtl":
            self._check_rtl(a)
        elif kind == "land" and a["stage"] == "fly" and self._dist(a["target"]) < 0.05:
            a["stage"] = "descend"
        if kind in ("rtl", "land") and self.landed and self.f.armed:
            if self.nav_seq is not None and f.mode == f.modes["AUTO"] \
                    and self.mission_state == "running":
                seq = self.nav_seq
                self.mission_state = "complete"
                self.f.item_reached(seq)
                self.f.send_mission_current()
            self.act = {"kind": "ground"}
            f.disarm(checks=False)  # landed: the land detector disarms

    def _check_copter_wp(self, a):
        radius = self.p["WPNAV_RADIUS"] / 100.0
        if a["since"] is None and self._dist(a["target"]) <= radius:
            a["since"] = self.f.t
        if a["since"] is not None and self.f.t - a["since"] >= a["hold"]:
            # ModeAuto::verify_nav_wp
            self.f.text(INFO, "Reached command #%i" % self.nav_seq)
            self._nav_done()

    def _check_plane_wp(self, a):
        n, e = self.pos[0] - a["target"][0], self.pos[1] - a["target"][1]
        dist = math.hypot(n, e)
        if dist <= self._plane_acceptance(a):
            self.f.text(INFO, "Reached waypoint #%i dist %um" % (self.nav_seq, int(dist)))
            self._nav_done()
            return
        leg = (a["target"][0] - a["start"][0], a["target"][1] - a["start"][1])
        length = math.hypot(*leg)
        if length > 0:
            along = ((self.pos[0] - a["start"][0]) * leg[0]
                     + (self.pos[1] - a["start"][1]) * leg[1]) / length
            if along >= length:  # past the finish line
                self.f.text(INFO, "Passed waypoint #%i dist %um" % (self.nav_seq, int(dist)))
                self._nav_done()

    def _plane_acceptance(self, a):
        """ArduPlane's acceptance distance of a waypoint without its own radius
        (`Plane::verify_nav_wp`: `nav_controller->turn_distance(get_wp_radius(),
        auto_state.next_turn_angle)`): WP_RADIUS, at most the L1 distance
        (`AP_L1_Control::turn_distance`; L1 = damping × period × ground speed / π,
        `update_waypoint`), scaled by the turn into the next leg over 90° (a waypoint passed
        straight on is not reached early). 90° or more with no next leg."""
        speed = math.hypot(self.vel[0], self.vel[1])
        l1 = 0.3183099 * self.p["NAVL1_DAMPING"] * self.p["NAVL1_PERIOD"] * speed
        distance_90 = min(self.p["WP_RADIUS"], l1)
        return distance_90 * min(a.get("turn_deg", 90.0), 90.0) / 90.0

    def _check_rtl(self, a):
        if a["stage"] == "climb" and self.pos[2] >= a["u"] - 1e-3:
            a["stage"] = "return"
            a["target"] = (a["dest"][0], a["dest"][1], a["u"])
        elif a["stage"] == "return" and self._dist(a["target"]) < 0.05:
            a["stage"] = "loiter"
            a["since"] = self.f.t
        elif a["stage"] == "loiter" and self.f.t - a["since"] >= self.p["RTL_LOIT_TIME"] / 1000:
            a["stage"] = "descend"
            a["ground"] = self.home[2]

    def _nav_done(self):
        seq = self.nav_seq
        # The next leg starts at this one's destination, not where the vehicle was when it
        # counted it reached (AC_WPNav::set_wp_destination_next: the origin is the previous
        # destination), so a waypoint passed within WPNAV_RADIUS does not shift the line.
        self.origin = self.act.get("target") if self.act.get("kind") in ("wp", "takeoff") \
            else None
        self.f.item_reached(seq)
        self._advance(seq + 1)

    def _dist(self, target):
        return math.sqrt(sum((t - p) ** 2 for t, p in zip(target, self.pos)))

    # -- motion -------------------------------------------------------------------------------

    def step(self, dt):
        """Move for ``dt`` simulated seconds."""
        f = self.f
        flying_auto = f.mode != f.modes["AUTO"] or not f.copter or f.auto_armed
        if not f.armed or (self.landed and not flying_auto):
            self.vel = [0.0, 0.0, 0.0]
            return
        a = self.act
        kind = a["kind"]
        if kind == "ground":
            self.vel = [0.0, 0.0, 0.0]
            return
        if f.copter:
            self._copter_step(a, kind, dt)
        else:
            self._plane_step(a, kind, dt)
        for i in range(3):
            self.pos[i] += self.vel[i] * dt
        if math.hypot(self.vel[0], self.vel[1]) > 0.5:
            self.heading = math.atan2(self.vel[1], self.vel[0]) % (2 * math.pi)

    def _copter_step(self, a, kind, dt):
        if kind == "takeoff":
            self.landed = False
            self._fly(a["target"], self.speed_xy, True, dt)
        elif kind == "wp":
            self._fly(a["target"], self.speed_xy, a["stop"] or a["since"] is not None, dt,
                      a["start"], corner=a["corner"])
        elif kind == "hold" or (kind == "rtl" and a["stage"] == "loiter"):
            self._fly(a.get("target", tuple(self.pos)), self.speed_xy, True, dt)
        elif kind == "rtl" and a["stage"] in ("climb", "return"):
            rtl_speed = self.p["RTL_SPEED"] or self.p["WPNAV_SPEED"]
            # RTL flies at WPNAV_SPEED_UP/DN of its own: a mission's speed change stays behind
            self.speed_up = self.p["WPNAV_SPEED_UP"] / 100.0
            self._fly(a["target"], rtl_speed / 100.0, True, dt)
        elif kind in ("rtl", "land") and a["stage"] == "fly":
            self._fly(a["target"], self.speed_xy, True, dt)
        elif kind in ("rtl", "land"):
            self._descend(a, dt)

    def _fly(self, target, speed_xy, stop, dt, start=None, corner=0.0):
        """Copter: toward ``target`` along the leg from ``start`` (default: from here) with the
        horizontal speed, climb and descent limited (the along-track speed shrinks so that no
        axis exceeds its limit), braking to a stop at the target when ``stop``, else to the
        share ``corner`` of the leg's speed; a cross-track error is flown off within the same
        limits; each axis' change of velocity is bounded by its acceleration."""
        d = [t - p for t, p in zip(target, self.pos)]
        dist = math.sqrt(sum(c * c for c in d))
        accel = self.p["WPNAV_ACCEL"] / 100.0
        accel_z = self.p["WPNAV_ACCEL_Z"] / 100.0
        leg = [t - s for t, s in zip(target, start)] if start is not None else d
        length = math.sqrt(sum(c * c for c in leg))
        cross = [0.0, 0.0, 0.0]
        if length < 1e-6:
            leg, length = d, dist
        elif start is not None:
            unit = [c / length for c in leg]
            along = sum((p - s) * u for p, s, u in zip(self.pos, start, unit))
            cross = [s + u * along - p for s, u, p in zip(start, unit, self.pos)]
            dist = max(length - along, 0.0)
        if dist < 1e-6 or length < 1e-6:
            want = (0.0, 0.0, 0.0)
        else:
            unit = [c / length for c in leg]
            speed = float("inf")
            horizontal = math.hypot(unit[0], unit[1])
            if horizontal > 1e-9:
                speed = speed_xy / horizontal
            if unit[2] > 1e-9:
                speed = min(speed, self.speed_up / unit[2])
            elif unit[2] < -1e-9:
                speed = min(speed, self.speed_dn / -unit[2])
            brake = accel if horizontal >= abs(unit[2]) else accel_z
            exit_speed = 0.0 if stop else corner * speed
            speed = min(speed, math.sqrt(exit_speed ** 2 + 2 * brake * dist))
            # The cross-track error is flown off as AC_PosControl does, through the square-root
            # controller (AP_Math/control.cpp, sqrt_controller: linear near the line, then the
            # speed from which the acceleration limit stops the vehicle on it), so that the
            # correction does not overshoot the line.
            ch = _sqrt_controller(math.hypot(cross[0], cross[1]), POS_P, accel, dt)
            hn = math.hypot(cross[0], cross[1])
            k = [cross[0] / hn * ch, cross[1] / hn * ch] if hn > 1e-9 else [0.0, 0.0]
            k.append(math.copysign(_sqrt_controller(abs(cross[2]), POS_P, accel_z, dt),
                                   cross[2]))
            want = [c * speed + kk for c, kk in zip(unit, k)]
            if horizontal > 0.1:
                # The climb follows the horizontal progress actually made (the position target
                # moves along the 3D line), not the speed still being reached: otherwise an
                # accelerating vehicle runs ahead vertically and leaves the line.
                progress = (self.vel[0] * unit[0] + self.vel[1] * unit[1]) / horizontal
                want[2] = unit[2] / horizontal * max(progress, 0.0) + k[2]
            want[0], want[1] = _limit((want[0], want[1]), speed_xy)
            want[2] = max(-self.speed_dn, min(self.speed_up, want[2]))
        dist = math.sqrt(sum(c * c for c in d))
        if stop and dist <= max(math.sqrt(sum(v * v for v in self.vel)) * dt, 0.01):
            self.pos = list(target)  # arrived: the next step starts at rest on the target
            self.vel = [0.0, 0.0, 0.0]
            return
        dh = _limit((want[0] - self.vel[0], want[1] - self.vel[1]), accel * dt)
        dz = max(-accel_z * dt, min(accel_z * dt, want[2] - self.vel[2]))
        self.vel = [self.vel[0] + dh[0], self.vel[1] + dh[1], self.vel[2] + dz]

    def _descend(self, a, dt):
        """Mode::land_run_vertical_control: WPNAV_SPEED_DN (or LAND_SPEED_HIGH) above
        LAND_ALT_LOW, LAND_SPEED below, down to the ground (the target's altitude)."""
        height = self.pos[2] - a["ground"]
        high = self.p["LAND_SPEED_HIGH"] / 100.0 or self.p["WPNAV_SPEED_DN"] / 100.0
        low = self.p["LAND_SPEED"] / 100.0
        rate = max(high, low) if height > max(self.p["LAND_ALT_LOW"], 100) / 100.0 else low
        accel = self.p["WPNAV_ACCEL"] / 100.0
        accel_z = self.p["WPNAV_ACCEL_Z"] / 100.0
        tn, te = a["target"][0], a["target"][1]
        dh = (tn - self.pos[0], te - self.pos[1])
        want_h = _limit((dh[0], dh[1]), 1.0)  # hold the spot
        change = _limit((want_h[0] - self.vel[0], want_h[1] - self.vel[1]), accel * dt)
        vz = self.vel[2] + max(-accel_z * dt, min(accel_z * dt, -rate - self.vel[2]))
        self.vel = [self.vel[0] + change[0], self.vel[1] + change[1], vz]
        if height + vz * dt <= 0:
            self.pos[2] = a["ground"]
            self.vel = [0.0, 0.0, 0.0]
            self.landed = True

    def _plane_step(self, a, kind, dt):
        self.landed = False
        if kind == "takeoff":
            target_u, heading = a["u"] + 1.0, self.heading  # climb out on its heading
        elif kind == "wp":
            target_u = a["target"][2]
            heading = math.atan2(a["target"][1] - self.pos[1], a["target"][0] - self.pos[0])
        elif kind == "loiter":
            target_u, heading = a["u"], self._loiter_heading(a["center"])
        else:
            target_u, heading = a["u"], self.heading
        bank = math.radians(self.p["ROLL_LIMIT_DEG"])
        rate = GRAVITY * math.tan(bank) / max(self.airspeed, 1.0)  # coordinated turn
        error = (heading - self.heading + math.pi) % (2 * math.pi) - math.pi
        self.heading = (self.heading + max(-rate * dt, min(rate * dt, error))) % (2 * math.pi)
        climb = max(-self.p["TECS_SINK_MAX"],
                    min(self.p["TECS_CLMB_MAX"], (target_u - self.pos[2]) * 0.5))
        self.vel = [self.airspeed * math.cos(self.heading),
                    self.airspeed * math.sin(self.heading), climb]

    def _loiter_heading(self, center):
        """Clockwise around ``center`` at WP_LOITER_RAD: aim at a point ahead on the circle."""
        radius = self.p["WP_LOITER_RAD"]
        dn, de = self.pos[0] - center[0], self.pos[1] - center[1]
        if math.hypot(dn, de) > 2 * radius:
            return math.atan2(-de, -dn)
        angle = math.atan2(de, dn) + 0.6
        aim = (center[0] + radius * math.cos(angle), center[1] + radius * math.sin(angle))
        return math.atan2(aim[1] - self.pos[1], aim[0] - self.pos[0])
