#!/usr/bin/env python3
"""Self-test of the mock's flight model (``--fly``): pymavlink flies the mock as a ground station.

Each test starts its own mock on a free loopback port (mock_gcs.Mock) with a high --speedup,
uploads a short mission, arms and starts it, and checks what comes back: the COMMAND_ACKs and
STATUSTEXTs of arming, the items reached in order, the positions (GLOBAL_POSITION_INT) against
the waypoints and the speed limits, the landing and disarm.
"""

import math
import os
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mock_gcs import HOME, MOCK, Gcs, Mock  # noqa: E402
from test_fence import FenceFlightTest  # noqa: E402,F401  (run with these tests)

ARM, SET_MODE, START = 400, 176, 300
ACCEPTED, FAILED = 0, 4
COPTER_GUIDED, COPTER_AUTO, COPTER_LOITER = 4, 3, 5
PLANE_AUTO = 10
SPEEDUP = "40"
M_PER_DEG = 0.011131884502145034 * 1e7


def offset(north, east):
    """(x, y) deg*1e7 of a point ``north``, ``east`` metres from HOME."""
    lat = HOME[0] + north / M_PER_DEG
    lon = HOME[1] + east / (M_PER_DEG * math.cos(math.radians(HOME[0])))
    return int(round(lat * 1e7)), int(round(lon * 1e7))


def item(command, x=0, y=0, z=0.0, frame=3, p=(0, 0, 0, 0)):
    return dict(command=command, frame=frame, p=p, x=x, y=y, z=z)


def copter_mission():
    """Takeoff to 20 m, 8 m/s, a level 120 m leg, a steep leg (+40 m in 60 m), back, RTL."""
    home = item(16, *offset(0, 0), z=HOME[2], frame=0)
    return [home, item(22, z=20.0), item(178, p=(1, 8.0, -1, 0)),
            item(16, *offset(120, 0), z=20.0), item(16, *offset(120, 60), z=60.0),
            item(16, *offset(0, 60), z=30.0), item(20)]


def local(m):
    """North, east, up (m) of a GLOBAL_POSITION_INT relative to HOME."""
    north = (m.lat / 1e7 - HOME[0]) * M_PER_DEG
    east = (m.lon / 1e7 - HOME[1]) * M_PER_DEG * math.cos(math.radians(HOME[0]))
    return north, east, m.relative_alt / 1000.0


class Flyer(Gcs):
    """A ground station that also commands and records a flight."""

    def command(self, command, *params, wait=True):
        params = list(params) + [0] * (7 - len(params))
        self.mav.command_long_send(1, 1, command, 0, *params)
        return self.recv("COMMAND_ACK", 5.0) if wait else None

    def ack_with_text(self, command, params, text):
        params = list(params) + [0] * (7 - len(params))
        self.mav.command_long_send(1, 1, command, 0, *params)
        return self.with_text(["COMMAND_ACK"], text, 5.0)

    def wait_armable(self):
        """Arm in GUIDED once the position estimate exists (simulated 5 s, a moment here)."""
        self.assert_ok(self.command(SET_MODE, 1, COPTER_GUIDED))
        deadline = time.time() + 10
        while time.time() < deadline:
            ack = self.command(ARM, 1)
            if ack is not None and ack.result == ACCEPTED:
                return
            time.sleep(0.05)
        raise AssertionError("never armable")

    @staticmethod
    def assert_ok(ack):
        if ack is None or ack.result != ACCEPTED:
            raise AssertionError("command refused: %r" % ack)

    def record(self, until, timeout=40.0):
        """Every position, reached item and heartbeat until ``until(log)`` holds."""
        log = {"pos": [], "reached": [], "hb": [], "text": []}
        deadline = time.time() + timeout
        while time.time() < deadline:
            m = self.recv(["GLOBAL_POSITION_INT", "MISSION_ITEM_REACHED", "HEARTBEAT",
                           "STATUSTEXT"], 2.0)
            if m is None:
                continue
            kind = m.get_type()
            if kind == "GLOBAL_POSITION_INT":
                log["pos"].append(m)
            elif kind == "MISSION_ITEM_REACHED":
                log["reached"].append((m.seq, log["pos"][-1] if log["pos"] else None))
            elif kind == "HEARTBEAT":
                log["hb"].append(m)
            else:
                log["text"].append(m.text)
            if until(log):
                return log
        raise AssertionError("flight did not finish: reached %s"
                             % [s for s, _ in log["reached"]])


def disarmed_after(log):
    return any(hb.base_mode & 128 for hb in log["hb"]) and not log["hb"][-1].base_mode & 128


class FlightTest(unittest.TestCase):
    def fly_mock(self, *flags):
        mock = Mock(self, "--fly", "--speedup", SPEEDUP, *flags)
        gcs = Flyer(self, mock.url)
        gcs.hello()
        return mock, gcs

    def test_arming_waits_for_the_position_estimate_and_not_in_auto(self):
        _, gcs = self.fly_mock("--ekf-delay", "100")  # 2.5 s of wall time at 40x
        ack = gcs.ack_with_text(ARM, [1], "Arm: Need Position Estimate")
        self.assertEqual(ack.result, FAILED)
        self.assertEqual((ack.command, ack.target_system, ack.target_component), (ARM, 255, 190))
        deadline = time.time() + 10
        while time.time() < deadline:  # simulated time passes the estimate's delay
            pos = gcs.recv("GLOBAL_POSITION_INT", 2.0)
            if pos is not None and pos.time_boot_ms > 100000:
                break
        self.assertEqual(local(pos)[2], 0.0)  # on the ground at home
        gcs.assert_ok(gcs.command(SET_MODE, 1, COPTER_AUTO))  # disarmed: any mode
        ack = gcs.ack_with_text(ARM, [1], "Arm: AUTO mode not armable")
        self.assertEqual(ack.result, FAILED)
        gcs.assert_ok(gcs.command(SET_MODE, 1, COPTER_GUIDED))
        gcs.assert_ok(gcs.command(ARM, 1))
        hb = gcs.recv("HEARTBEAT", 3.0)
        self.assertTrue(hb.base_mode & 128)
        self.assertEqual((hb.custom_mode, hb.system_status), (COPTER_GUIDED, 4))
        gcs.assert_ok(gcs.command(ARM, 0))  # on the ground a GCS may disarm

    def test_a_copter_mission_flies_lands_and_disarms(self):
        _, gcs = self.fly_mock("--ekf-delay", "1")
        items = copter_mission()
        self.assertEqual(gcs.upload(items)[0], ACCEPTED)
        gcs.wait_armable()
        gcs.assert_ok(gcs.command(START))
        log = gcs.record(disarmed_after)
        seqs = [s for s, _ in log["reached"]]
        self.assertEqual(seqs, [1, 2, 3, 4, 5, 6])
        for seq, pos in log["reached"]:
            if items[seq]["command"] == 16:  # within WPNAV_RADIUS (2 m) + one report (0.2 s)
                target = local_of(items[seq])
                self.assertLess(dist(local(pos), target), 2.0 + 8.0 * 0.2 + 0.5, seq)
        after = gcs.gather("GLOBAL_POSITION_INT", 0.5)  # reports after the disarm
        self.assertGreater(len(after), 3)
        last = local(after[-1])
        self.assertLess(math.hypot(last[0], last[1]), 0.5)
        self.assertLess(abs(last[2]), 0.05)
        self.assertIn("Reached command #3", log["text"])
        self.assertIn("Mission: 2 ChangeSpeed", log["text"])
        times = [p.time_boot_ms for p in log["pos"]]
        self.assertEqual(times, sorted(times))
        # the level leg (3 -> 4 is north at 20 m): 8 m/s once accelerated
        level = [p for p in log["pos"] if p.vx > 0 and abs(local(p)[2] - 20) < 0.1
                 and 30 < local(p)[0] < 100]
        self.assertGreater(len(level), 10)
        for p in level:
            self.assertAlmostEqual(math.hypot(p.vx, p.vy) / 100.0, 8.0, delta=0.05)
        # the steep leg (east, +40 m in 60 m): held to WPNAV_SPEED_UP, so slower than 8 m/s
        steep = [p for p in log["pos"] if p.vy > 50 and 25 < local(p)[2] < 55]
        self.assertGreater(len(steep), 5)
        for p in steep:
            self.assertLessEqual(-p.vz / 100.0, 2.5 + 0.011)
        # established on the leg (climbing at 2.5 m/s for a second: the corner into the leg
        # keeps cos(turn) of the level leg's speed, shed at WPNAV_ACCEL), so 2.5 * 60 / 40 =
        # 3.75 m/s along it
        up = [-p.vz / 100.0 > 2.49 for p in steep]
        climbing = [p for k, p in enumerate(steep) if k >= 5 and all(up[k - 5:k + 1])]
        # the leg starts at the previous waypoint, passed 2 m off: the second half of the
        # climb, once the vehicle is back on the line
        climbing = climbing[len(climbing) // 2:]
        self.assertGreater(len(climbing), 5)
        for p in climbing:
            self.assertAlmostEqual(math.hypot(p.vx, p.vy) / 100.0, 3.75, delta=0.05)

    def test_operator_arm_and_operator_mode(self):
        _, gcs = self.fly_mock("--ekf-delay", "1", "--operator-arm", "2",
                               "--operator-mode", "3:LOITER:30")
        self.assertEqual(gcs.upload(copter_mission())[0], ACCEPTED)
        modes = []

        def until(log):
            if log["hb"] and (not modes or modes[-1] != log["hb"][-1].custom_mode):
                modes.append(log["hb"][-1].custom_mode)
            return disarmed_after(log)

        log = gcs.record(until)
        self.assertEqual([s for s, _ in log["reached"]], [1, 2, 3, 4, 5, 6])
        self.assertIn(COPTER_LOITER, modes)
        self.assertLess(modes.index(COPTER_GUIDED), modes.index(COPTER_AUTO))
        self.assertEqual(modes[modes.index(COPTER_LOITER) + 1], COPTER_AUTO)
        # while in LOITER it held position near item 3: 30 s is 150 reports
        held = [p for p in log["pos"] if math.hypot(p.vx, p.vy) < 5
                and dist(local(p), local_of(copter_mission()[3])) < 6]
        self.assertGreater(len(held), 100)

    def test_silent_at_item(self):
        _, gcs = self.fly_mock("--ekf-delay", "1", "--operator-arm", "0", "--silent-at-item", "3")
        self.assertEqual(gcs.upload(copter_mission())[0], ACCEPTED)
        log = gcs.record(lambda log: 3 in [s for s, _ in log["reached"]])
        self.assertEqual([s for s, _ in log["reached"]], [1, 2, 3])
        self.assertEqual(gcs.gather(["HEARTBEAT", "GLOBAL_POSITION_INT",
                                     "MISSION_ITEM_REACHED"], 1.5), [])

    def test_refuse_arm(self):
        _, gcs = self.fly_mock("--ekf-delay", "0", "--refuse-arm", "Battery below minimum")
        gcs.assert_ok(gcs.command(SET_MODE, 1, COPTER_GUIDED))
        ack = gcs.ack_with_text(ARM, [1], "Arm: Battery below minimum")
        self.assertEqual(ack.result, FAILED)

    def test_a_plane_mission_loiters_at_home(self):
        _, gcs = self.fly_mock("--vehicle", "plane", "--ekf-delay", "1")
        home = item(16, *offset(0, 0), z=HOME[2], frame=0)
        items = [home, item(22, p=(10, 0, 0, 0), z=40.0), item(16, *offset(400, 0), z=60.0),
                 item(16, *offset(400, 400), z=60.0), item(20)]
        self.assertEqual(gcs.upload(items)[0], ACCEPTED)
        deadline = time.time() + 10
        while gcs.command(ARM, 1).result != ACCEPTED and time.time() < deadline:
            time.sleep(0.05)
        gcs.assert_ok(gcs.command(START))

        def circling(log):
            late = [local(p) for p in log["pos"][-150:]]
            return len(log["pos"]) > 600 and all(math.hypot(n, e) < 130 for n, e, _ in late)

        log = gcs.record(circling, timeout=50)
        self.assertEqual([s for s, _ in log["reached"]], [1, 2, 3])
        self.assertTrue(any(t.startswith("Takeoff complete at") for t in log["text"]))
        late = log["pos"][-150:]
        self.assertTrue(all(abs(local(p)[2] - 100.0) < 3.0 for p in late))
        self.assertTrue(all(abs(math.hypot(p.vx, p.vy) / 100.0 - 12.0) < 0.1 for p in late))
        self.assertTrue(log["hb"][-1].base_mode & 128)  # never lands

    def test_bad_flags(self):
        for flags, word in ((["--fly", "--autopilot", "px4"], "px4"),
                            (["--fly", "--speedup", "0.5"], "speedup"),
                            (["--fly", "--param", "NOPE=1"], "NOPE"),
                            (["--fly", "--param", "WPNAV_SPEED"], "NAME=VALUE"),
                            (["--fly", "--operator-mode", "3:FLYING:5"], "FLYING"),
                            (["--speedup", "10"], "--fly")):
            proc = subprocess.run([sys.executable, MOCK, "--udp", "0"] + flags,
                                  stdin=subprocess.DEVNULL, capture_output=True, timeout=10)
            self.assertEqual(proc.returncode, 2, flags)
            self.assertIn(word, proc.stderr.decode(), flags)


def local_of(it):
    north = (it["x"] / 1e7 - HOME[0]) * M_PER_DEG
    east = (it["y"] / 1e7 - HOME[1]) * M_PER_DEG * math.cos(math.radians(HOME[0]))
    return north, east, it["z"]


def dist(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


if __name__ == "__main__":
    unittest.main()
