#!/usr/bin/env python3
"""Self-test of the mock's fence and rally lists (mission types 1, 2), its parameters and its
fence in flight; test_mock.py and test_flight.py run these classes with their own.

The expected readbacks are written from ArduPilot's rules (sitl/README.md, "Fence and rally
points") independently of fence_store.py.
"""

import json
import math
import os
import sys
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mock_gcs import ACCEPTED, ERROR, HOME, NAN, NO_SPACE, Gcs, Mock, f32  # noqa: E402

FENCE, RALLY = 1, 2
UNSUPPORTED_FRAME, UNSUPPORTED, INVALID_PARAM1, INVALID_PARAM7 = 2, 3, 6, 12
INVALID_SEQUENCE = 13
M_PER_DEG = 0.011131884502145034 * 1e7


def at(north, east):
    """(x, y) deg*1e7 of a point ``north``, ``east`` metres from HOME."""
    return (int(round((HOME[0] + north / M_PER_DEG) * 1e7)),
            int(round((HOME[1] + east / (M_PER_DEG * math.cos(math.radians(HOME[0])))) * 1e7)))


def fitem(command, p1, north, east, frame=0):
    x, y = at(north, east)
    return dict(command=command, frame=frame, p=(p1, 0, 0, 0), x=x, y=y, z=0.0)


def fence_plan():
    """An inclusion square, an exclusion triangle, two circles, a return point."""
    square = [fitem(5001, 4, n, e) for n, e in ((-300, -300), (-300, 300), (300, 300), (300, -300))]
    triangle = [fitem(5002, 3, n, e) for n, e in ((100, 100), (150, 100), (100, 150))]
    return square + triangle + [fitem(5003, 250.3, 0, 0, frame=3), fitem(5004, 20.25, -50, 0),
                                fitem(5000, 0, 10, 10)]


def rally_plan():
    return [dict(command=5100, frame=frame, p=(0, 0, 0, 0), x=at(n, e)[0], y=at(n, e)[1], z=z)
            for frame, n, e, z in ((3, 60, 20, 30.7), (6, -40, 0, 45.0), (3, 0, 80, -5.9))]


def fence_readback(items):
    return [dict(seq=k, frame=0, command=it["command"], current=0, autocontinue=0,
                 param1=float(int(it["p"][0])) if it["command"] in (5001, 5002) else
                 (0.0 if it["command"] == 5000 else f32(it["p"][0])),
                 param2=0.0, param3=0.0, param4=0.0, x=it["x"], y=it["y"], z=0.0,
                 mission_type=FENCE) for k, it in enumerate(items)]


def rally_readback(items):
    return [dict(seq=k, frame=3, command=5100, current=0, autocontinue=0, param1=0.0,
                 param2=0.0, param3=0.0, param4=0.0, x=it["x"], y=it["y"],
                 z=float(math.trunc(it["z"])), mission_type=RALLY) for k, it in enumerate(items)]


def as_dicts(messages):
    keys = ("seq", "frame", "command", "current", "autocontinue", "param1", "param2", "param3",
            "param4", "x", "y", "z", "mission_type")
    return [{k: m.to_dict()[k] for k in keys} for m in messages]


def side_store(mock, kind):
    with open(mock.store[:-5] + ".%s.json" % kind) as f:
        return json.load(f)


class FenceRallyTest(unittest.TestCase):
    def vehicle(self, *flags):
        mock = Mock(self, *flags)
        gcs = Gcs(self, mock.url)
        gcs.hello()
        return mock, gcs

    def test_fence_upload_reads_back_as_ardupilot_stores_it(self):
        mock, gcs = self.vehicle()
        items = fence_plan()
        result, requests = gcs.upload(items, mission_type=FENCE)
        self.assertEqual(result, ACCEPTED)
        self.assertEqual(requests, [("MISSION_REQUEST_INT", k) for k in range(len(items))])
        expected = fence_readback(items)
        self.assertEqual(as_dicts(gcs.download(mission_type=FENCE)), expected)
        self.assertEqual(side_store(mock, "fence"), expected)
        self.assertEqual(mock.json(), [])  # the mission is another list
        self.assertEqual(gcs.download(), [])
        # a seq past the end: MISSION_COUNT, then MISSION_ACK(INVALID_SEQUENCE)
        gcs.mav.mission_request_int_send(1, 1, len(items), FENCE)
        self.assertEqual(gcs.recv("MISSION_COUNT").count, len(items))
        ack = gcs.recv("MISSION_ACK")
        self.assertEqual((ack.type, ack.mission_type), (INVALID_SEQUENCE, FENCE))

    def test_fence_items_refused_and_fences_refused_at_the_end(self):
        mock, gcs = self.vehicle()
        good = fence_plan()
        self.assertEqual(gcs.upload(good, mission_type=FENCE)[0], ACCEPTED)
        stored = side_store(mock, "fence")
        bad_items = [(dict(good[0], frame=4), UNSUPPORTED_FRAME),
                     (dict(good[0], p=(NAN, 0, 0, 0)), INVALID_PARAM1),
                     (dict(good[0], p=(256, 0, 0, 0)), INVALID_PARAM1),
                     (dict(good[0], command=16), UNSUPPORTED)]
        for item, code in bad_items:
            result, requests = gcs.upload([item] + good[1:], mission_type=FENCE)
            self.assertEqual((result, len(requests)), (code, 1), item)
        square = good[:4]
        whole = [([dict(it, p=(2, 0, 0, 0)) for it in square[:2]], "Invalid vertex count (2)"),
                 (square[:3] + [dict(square[3], p=(3, 0, 0, 0))],
                  "Unexpected vertex count want=4 got=3"),
                 (square[:3], "Incorrect item count"),
                 (square[:3] + [good[7]], "Received incorrect type (want=98 got=92)"),
                 ([dict(good[7], p=(0, 0, 0, 0))], "Non-positive circle radius"),
                 ([good[9], good[9]], "Multiple return points"),
                 # 70 items fit the count (max_items 560 / 8) but not the storage: 566 bytes
                 ([dict(square[0], p=(70, 0, 0, 0))] * 70, "Fence exceeds storage size")]
        for items, text in whole:
            result, _ = gcs.upload(items, mission_type=FENCE)
            self.assertEqual(result, ERROR, text)
        self.assertEqual(side_store(mock, "fence"), stored)  # the old fence stays
        self.assertEqual(as_dicts(gcs.download(mission_type=FENCE)), stored)
        result, _ = gcs.upload([good[9]] * 71, mission_type=FENCE)
        self.assertEqual(result, NO_SPACE)
        gcs.mav.mission_count_send(1, 1, 2, FENCE)  # the texts ArduPilot sends
        for it in square[:2]:
            gcs.recv("MISSION_REQUEST_INT")
            gcs.mav.mission_item_int_send(1, 1, square.index(it), 0, 5001, 0, 1, 2, 0, 0, 0,
                                          it["x"], it["y"], 0, FENCE)
        gcs.statustext("Invalid vertex count (2)")
        gcs.statustext("Fence validation failed")

    def test_rally_points_store_whole_metres_and_refuse_like_ardupilot(self):
        mock, gcs = self.vehicle()
        items = rally_plan()
        self.assertEqual(gcs.upload(items, mission_type=RALLY)[0], ACCEPTED)
        expected = rally_readback(items)
        self.assertEqual(as_dicts(gcs.download(mission_type=RALLY)), expected)
        self.assertEqual(side_store(mock, "rally"), expected)
        gcs.mav.param_request_read_send(1, 1, b"RALLY_TOTAL", -1)
        self.assertEqual(gcs.recv("PARAM_VALUE").param_value, 3.0)
        for item, code in ((dict(items[0], command=16), UNSUPPORTED),
                           (dict(items[0], frame=0), UNSUPPORTED_FRAME),
                           (dict(items[0], z=40000.0), INVALID_PARAM7)):
            result, requests = gcs.upload([items[2], item], mission_type=RALLY)
            self.assertEqual((result, len(requests)), (code, 2))
        # truncated to 2 at MISSION_COUNT, item 0 replaced at once: a mix stays
        self.assertEqual(side_store(mock, "rally"),
                         [dict(expected[2], seq=0), expected[1]])
        self.assertEqual(gcs.upload(items * 16, mission_type=RALLY)[0], NO_SPACE)  # 48 > 46
        ack = gcs.clear(RALLY)
        self.assertEqual((ack.type, ack.mission_type), (ACCEPTED, RALLY))
        self.assertEqual(side_store(mock, "rally"), [])

    def test_clear_is_per_type_and_type_all_is_unsupported(self):
        mock, gcs = self.vehicle()
        self.assertEqual(gcs.upload(fence_plan(), mission_type=FENCE)[0], ACCEPTED)
        self.assertEqual(gcs.upload(rally_plan(), mission_type=RALLY)[0], ACCEPTED)
        gcs.mav.mission_clear_all_send(1, 1, 255)
        ack = gcs.recv("MISSION_ACK")
        self.assertEqual((ack.type, ack.mission_type), (UNSUPPORTED, 255))
        self.assertEqual(gcs.clear(FENCE).type, ACCEPTED)
        self.assertEqual(side_store(mock, "fence"), [])
        self.assertEqual(len(side_store(mock, "rally")), 3)
        self.assertEqual(gcs.download(mission_type=FENCE), [])

    def test_params_set_read_unknown_and_dropped_replies(self):
        _, gcs = self.vehicle("--drop-param-values", "2")
        gcs.mav.param_request_read_send(1, 1, b"FENCE_TYPE", -1)  # lost
        gcs.mav.param_set_send(1, 1, b"FENCE_ENABLE", 1.0, 2)  # lost
        self.assertIsNone(gcs.recv("PARAM_VALUE", 0.5))
        gcs.mav.param_request_read_send(1, 1, b"FENCE_TYPE", -1)
        m = gcs.recv("PARAM_VALUE")
        self.assertEqual((m.param_id, m.param_value, m.param_type), ("FENCE_TYPE", 7.0, 2))
        gcs.mav.param_request_read_send(1, 1, b"FENCE_ENABLE", -1)
        self.assertEqual(gcs.recv("PARAM_VALUE").param_value, 1.0)  # the lost set was applied
        gcs.mav.param_set_send(1, 1, b"FENCE_ACTION", 0.995, 2)  # 0.995 + 0.01, truncated
        self.assertEqual(gcs.recv("PARAM_VALUE").param_value, 1.0)
        gcs.mav.param_set_send(1, 1, b"FENCE_MARGIN", 3.3, 9)
        m = gcs.recv("PARAM_VALUE")
        self.assertEqual((m.param_value, m.param_type), (f32(3.3), 9))
        gcs.mav.param_set_send(1, 1, b"NO_SUCH_PARAM", 1.0, 9)
        gcs.mav.param_request_read_send(1, 1, b"NO_SUCH_PARAM", -1)
        gcs.mav.param_set_send(1, 1, b"FENCE_RADIUS", NAN, 9)
        self.assertIsNone(gcs.recv("PARAM_VALUE", 0.5))


class FenceFlightTest(unittest.TestCase):
    def test_a_breach_flies_rtl_to_the_nearest_rally_point(self):
        mock = Mock(self, "--fly", "--speedup", "40", "--ekf-delay", "1")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        home = dict(command=16, frame=0, p=(0, 0, 0, 0), x=at(0, 0)[0], y=at(0, 0)[1], z=HOME[2])
        far = at(250, 0)
        mission = [home, dict(command=22, frame=3, p=(0, 0, 0, 0), x=0, y=0, z=20.0),
                   dict(command=16, frame=3, p=(0, 0, 0, 0), x=far[0], y=far[1], z=20.0)]
        self.assertEqual(gcs.upload(mission)[0], ACCEPTED)
        self.assertEqual(gcs.upload([fitem(5003, 100.0, 0, 0)], mission_type=FENCE)[0], ACCEPTED)
        rally = dict(command=5100, frame=3, p=(0, 0, 0, 0), x=at(60, 40)[0], y=at(60, 40)[1],
                     z=20.0)
        self.assertEqual(gcs.upload([rally], mission_type=RALLY)[0], ACCEPTED)
        gcs.mav.param_set_send(1, 1, b"FENCE_ENABLE", 1.0, 2)
        self.assertEqual(gcs.recv("PARAM_VALUE").param_value, 1.0)
        gcs.mav.command_long_send(1, 1, 176, 0, 1, 4, 0, 0, 0, 0, 0)  # GUIDED
        deadline = time.time() + 10
        while time.time() < deadline:
            gcs.mav.command_long_send(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0)
            ack = gcs.recv("COMMAND_ACK", 2.0)
            if ack is not None and ack.command == 400 and ack.result == ACCEPTED:
                break
        gcs.mav.command_long_send(1, 1, 300, 0, 0, 0, 0, 0, 0, 0, 0)  # MISSION_START
        texts, modes, last, armed = [], [], None, True
        deadline = time.time() + 40
        while time.time() < deadline and armed:
            m = gcs.recv(["STATUSTEXT", "HEARTBEAT", "GLOBAL_POSITION_INT"], 2.0)
            if m is None:
                continue
            if m.get_type() == "STATUSTEXT":
                texts.append(m.text)
            elif m.get_type() == "HEARTBEAT":
                modes.append(m.custom_mode)
                armed = bool(m.base_mode & 128) or 6 not in modes
            else:
                last = m
                if "Polygon fence breached" in texts and len(texts) == texts.index(
                        "Polygon fence breached") + 1:
                    north = (m.lat / 1e7 - HOME[0]) * M_PER_DEG
                    self.assertGreater(north, 100.0)  # outside the 100 m circle
                    self.assertLess(north, 105.0)  # caught within a 25 Hz check at 10 m/s
                    texts.append("(position checked)")
        self.assertIn("Polygon fence breached", texts)
        self.assertIn("(position checked)", texts)
        self.assertIn(6, modes)  # RTL in HEARTBEAT custom_mode
        self.assertIn("Fence breach cleared", texts)
        self.assertFalse(armed)
        rn, re = 60.0, 40.0  # landed at the rally point, which is nearer than home
        north = (last.lat / 1e7 - HOME[0]) * M_PER_DEG
        east = (last.lon / 1e7 - HOME[1]) * M_PER_DEG * math.cos(math.radians(HOME[0]))
        self.assertLess(math.hypot(north - rn, east - re), 1.5)
        self.assertLess(last.relative_alt, 100)  # on the ground (mm)


if __name__ == "__main__":
    unittest.main()
