#!/usr/bin/env python3
"""Self-test of sitl/mock_vehicle.py, driving it with pymavlink as a ground station would.

Run with the venv Python: ``.venv/bin/python sitl/test_mock.py`` (``-v`` for names).  Every test
starts its own mock on a free loopback port (port 0) and reads the port from the READY line.
Set MOCK_TEST_VERBOSE=1 to see the mock's own log on stderr.  The mock process and the ground
station (pymavlink) are in mock_gcs.py.
"""

import json
import math
import os
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import faults  # noqa: E402
from mock_gcs import (ACCEPTED, ERROR, HOME, INF, INVALID_PARAM1, INVALID_PARAM3,  # noqa: E402
                      INVALID_PARAM4, INVALID_PARAM7, INVALID_SEQUENCE, MOCK, NAN, NO_SPACE,
                      OPERATION_CANCELLED, UNSUPPORTED, Gcs, Mock, expected_readback, f32,
                      mavutil, plan)
from test_fence import FenceRallyTest  # noqa: E402,F401  (run with these tests)


class MockVehicleTest(unittest.TestCase):
    def assert_readback(self, got, expected):
        """Compare MISSION_ITEM_INT messages or JSON dicts with expected_readback() output."""
        self.assertEqual(len(got), len(expected))
        for seq, (g, e) in enumerate(zip(got, expected)):
            g = g if isinstance(g, dict) else g.to_dict()
            where = "item %d" % seq
            self.assertEqual(g["seq"], seq, where)
            self.assertEqual(g["command"], e["command"], where)
            self.assertEqual(g["frame"], e["frame"], where)
            self.assertEqual([g["param%d" % i] for i in range(1, 5)], list(e["p"]), where)
            self.assertEqual((g["x"], g["y"]), (e["x"], e["y"]), where)
            self.assertAlmostEqual(g["z"], e["z"], delta=5e-5, msg=where)
            self.assertEqual((g["autocontinue"], g["mission_type"]), (1, 0), where)

    def test_udp_upload_readback_clear(self):
        mock = Mock(self)
        gcs = Gcs(self, mock.url)
        gcs.hello()
        hb = gcs.recv("HEARTBEAT")
        self.assertEqual((hb.type, hb.autopilot), (mavutil.mavlink.MAV_TYPE_QUADROTOR,
                                                   mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA))
        items = plan(20)
        result, requests = gcs.upload(items)
        self.assertEqual(result, ACCEPTED)
        self.assertEqual(requests, [("MISSION_REQUEST_INT", k) for k in range(20)])
        expected = expected_readback(items)
        self.assert_readback(mock.json(), expected)
        self.assert_readback(gcs.download(), expected)
        ack = gcs.clear()
        self.assertEqual((ack.type, ack.mission_type), (ACCEPTED, 0))
        self.assertEqual(gcs.download(), [])
        self.assertEqual(mock.json(), [])

    def test_tcp_legacy_requests_and_float_items(self):
        mock = Mock(self, "--legacy-requests", transport="--tcp")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(20)
        result, requests = gcs.upload(items, float_items=True)
        self.assertEqual(result, ACCEPTED)
        self.assertEqual(requests, [("MISSION_REQUEST", k) for k in range(20)])
        # A float MISSION_ITEM position goes through single precision: about 4e-6 degrees.
        stored = mock.json()
        for it, st in zip(items[1:], stored[1:]):
            if it["command"] == 16:
                self.assertLessEqual(abs(st["x"] - it["x"]), 40)
                self.assertLessEqual(abs(st["y"] - it["y"]), 40)
        # MISSION_REQUEST is answered with MISSION_ITEM, MISSION_REQUEST_INT with _INT.
        legacy = gcs.download(legacy=True)
        self.assertEqual({m.get_type() for m in legacy}, {"MISSION_ITEM"})
        self.assertAlmostEqual(legacy[0].x, HOME[0], delta=4e-6)
        self.assertAlmostEqual(legacy[5].y, stored[5]["y"] / 1e7, delta=4e-6)
        self.assertEqual({m.get_type() for m in gcs.download()}, {"MISSION_ITEM_INT"})
        # One client at a time; the next one is served once the first hangs up, and the
        # vehicle keeps its mission across clients.
        gcs.conn.close()
        second = Gcs(self, mock.url)
        second.hello()
        self.assertEqual(len(second.download()), 20)

    def test_nack_ends_upload_and_leaves_old_items(self):
        old = plan(30)
        for it in old:
            it["z"] += 1000.0
        tmp = tempfile.mkdtemp(prefix="mockveh-")
        preload = os.path.join(tmp, "old.json")
        with open(preload, "w") as f:
            json.dump([dict(seq=k, frame=it["frame"], command=it["command"],
                            param1=it["p"][0], param2=it["p"][1], param3=it["p"][2],
                            param4=it["p"][3], x=it["x"], y=it["y"], z=it["z"])
                       for k, it in enumerate(old)], f)
        mock = Mock(self, "--preload", preload, "--nack", "MAV_MISSION_INVALID_PARAM1@5")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        new = plan(20)
        result, requests = gcs.upload(new)
        self.assertEqual(result, INVALID_PARAM1)
        self.assertEqual([s for _, s in requests], list(range(6)))
        # Truncated to the new count at once, new items 0..4, the old ones after.
        mixed = expected_readback(new[:5] + old[5:20])
        self.assert_readback(mock.json(), mixed)
        self.assert_readback(gcs.download(), mixed)

    def test_capacity_no_space(self):
        mock = Mock(self, "--capacity", "10", "--nack", "4@2")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        result, requests = gcs.upload(plan(20))
        self.assertEqual((result, requests), (NO_SPACE, []))
        small = plan(10)
        self.assertEqual(gcs.upload(small)[0], NO_SPACE)  # numeric --nack 4@2 = NO_SPACE at 2
        self.assertEqual(len(mock.json()), 2)

    def test_invalid_sequence_resend_and_timeout(self):
        mock = Mock(self, "--request-timeout-ms", "200", "--upload-timeout-ms", "800")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(4)
        gcs.mav.mission_count_send(1, 1, 4, 0)
        first = gcs.recv("MISSION_REQUEST_INT")
        again = gcs.recv("MISSION_REQUEST_INT")  # unanswered: asked again on the vehicle's timer
        self.assertEqual((first.seq, again.seq), (0, 0))
        it = items[1]
        gcs.mav.mission_item_int_send(1, 1, 1, it["frame"], it["command"], 0, 1, *it["p"],
                                      it["x"], it["y"], it["z"], 0)
        self.assertEqual(gcs.recv("MISSION_ACK").type, INVALID_SEQUENCE)
        result, requests = gcs.upload(items)  # a new MISSION_COUNT restarts from seq 0
        self.assertEqual(result, ACCEPTED)
        it = items[3]
        gcs.mav.mission_item_int_send(1, 1, 3, it["frame"], it["command"], 0, 1, *it["p"],
                                      it["x"], it["y"], it["z"], 0)
        self.assertEqual(gcs.recv("MISSION_ACK").type, ACCEPTED)  # repeat of the last item
        gcs.mav.mission_count_send(1, 1, 2, 0)
        self.assertEqual(gcs.recv("MISSION_REQUEST_INT").seq, 0)
        ack = gcs.recv("MISSION_ACK", timeout=5.0)
        self.assertEqual(ack.type, OPERATION_CANCELLED)
        self.assertEqual(len(mock.json()), 2)  # truncated at MISSION_COUNT, never restored

    def test_mission_type_and_targets(self):
        mock = Mock(self)
        gcs = Gcs(self, mock.url)
        gcs.hello()
        gcs.mav.mission_request_list_send(1, 1, 255)  # MAV_MISSION_TYPE_ALL: no protocol
        ack = gcs.recv("MISSION_ACK")
        self.assertEqual((ack.type, ack.mission_type), (UNSUPPORTED, 255))
        gcs.mav.mission_request_list_send(7, 1, 0)  # another vehicle
        gcs.mav.mission_request_list_send(1, 9, 0)  # another component
        self.assertIsNone(gcs.recv(["MISSION_COUNT", "MISSION_ACK"], 0.4))
        gcs.mav.mission_request_list_send(1, 0, 0)  # any component of vehicle 1
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 0)
        gcs.mav.mission_request_int_send(1, 1, 0, 0)  # home is readable even when empty
        home = gcs.recv("MISSION_ITEM_INT")
        self.assertEqual((home.x, home.y), (473977419, 85455939))
        self.assertAlmostEqual(home.z, 488.07, delta=1e-4)

    def test_signing(self):
        mock = Mock(self, "--require-signing", "hunter2")
        good = Gcs(self, mock.url, passphrase="hunter2")
        good.hello()
        hb = good.recv("HEARTBEAT")
        self.assertTrue(hb.get_signed())
        # Unsigned or wrongly signed requests are dropped: no answer, and the mock keeps
        # talking to the signed client (a UDP mock would otherwise follow the latest sender).
        plain = Gcs(self, mock.url)
        wrong = Gcs(self, mock.url, passphrase="hunter3")
        plain.mav.mission_request_list_send(1, 1, 0)
        wrong.mav.mission_request_list_send(1, 1, 0)
        self.assertIsNone(plain.recv(["MISSION_COUNT", "HEARTBEAT"], 1.1))
        self.assertIsNone(wrong.recv(["MISSION_COUNT", "HEARTBEAT"], 0.1))
        self.assertIsNone(good.recv("MISSION_COUNT", 0.1))
        good.mav.mission_request_list_send(1, 1, 0)
        count = good.recv("MISSION_COUNT")
        self.assertEqual(count.count, 0)
        self.assertTrue(count.get_signed())

    def test_silent_after(self):
        mock = Mock(self, "--silent-after", "3")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(10)
        gcs.mav.mission_count_send(1, 1, 10, 0)
        for seq in range(3):
            req = gcs.recv("MISSION_REQUEST_INT")
            self.assertEqual(req.seq, seq)
            it = items[seq]
            gcs.mav.mission_item_int_send(1, 1, seq, it["frame"], it["command"], 0, 1, *it["p"],
                                          it["x"], it["y"], it["z"], 0)
        self.assertIsNone(gcs.recv(["MISSION_REQUEST_INT", "HEARTBEAT", "MISSION_ACK"], 1.2))
        self.assertEqual(len(mock.json()), 3)

    def test_hostile_download(self):
        mock = Mock(self, "--hostile-count", "65535", "--bad-seq", "--wrong-mission-type")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        gcs.mav.mission_request_list_send(1, 1, 0)
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 65535)
        gcs.mav.mission_request_int_send(1, 1, 0, 0)
        item = gcs.recv("MISSION_ITEM_INT")
        self.assertEqual((item.seq, item.mission_type), (1, 1))
        gcs.mav.mission_request_int_send(1, 1, 40000, 0)
        self.assertEqual(gcs.recv("MISSION_ITEM_INT").seq, 40001)
        nan = Mock(self, "--nan-items")
        gcs = Gcs(self, nan.url)
        gcs.hello()
        gcs.mav.mission_request_int_send(1, 1, 0, 0)
        item = gcs.recv("MISSION_ITEM")
        self.assertTrue(math.isnan(item.x) and math.isnan(item.y) and math.isnan(item.z))

    def test_impostor_flood_garbage(self):
        mock = Mock(self, "--other-sysid", "--flood", "60", "--garbage", "0.2", "--seed", "7",
                    "--request-timeout-ms", "150")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        self.assertIsNotNone(gcs.recv("HEARTBEAT", sysid=2))
        self.assertIsNotNone(gcs.recv("ATTITUDE"))
        items = plan(12)
        result, _ = gcs.upload(items, patient=True)
        self.assertEqual(result, ACCEPTED)
        self.assert_readback(mock.json(), expected_readback(items))

    def test_packet_faults_both_ways(self):
        mock = Mock(self, "--drop", "0.15", "--dup", "0.15", "--reorder", "0.15", "--delay-ms", "5",
                    "--jitter-ms", "10", "--seed", "3", "--request-timeout-ms", "150")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(20)
        result, requests = gcs.upload(items, patient=True)
        self.assertEqual(result, ACCEPTED)
        # Lost items and duplicated requests show as requests beyond one per item.
        self.assertGreater(len(requests), len(items))
        self.assert_readback(mock.json(), expected_readback(items))

    def test_udp_send_like_sitl(self):
        mock = Mock(self, transport="--udp-send")
        self.assertEqual(mock.transport, "udp-send")
        gcs = Gcs(self, mock.url)  # udpin on the port the mock sends to
        self.assertIsNotNone(gcs.recv("HEARTBEAT", 3.0))
        result, _ = gcs.upload(plan(5))
        self.assertEqual(result, ACCEPTED)
        self.assertEqual(len(gcs.download()), 5)

    def test_tcp_connect_to_a_listening_ground_station(self):
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
        mock = Mock(self, transport="--tcp-connect", port=str(port))
        self.assertEqual(mock.url, "tcpin:127.0.0.1:%d" % port)
        gcs = Gcs(self, mock.url)  # listens; the mock keeps trying until it connects
        self.assertIsNotNone(gcs.recv("HEARTBEAT", 3.0))
        result, _ = gcs.upload(plan(5))
        self.assertEqual(result, ACCEPTED)
        self.assertEqual(len(gcs.download()), 5)

    def test_pty_is_a_raw_serial_line(self):
        mock = Mock(self, transport="--pty")
        self.assertTrue(mock.url.startswith("/dev/"), mock.url)
        fd = os.open(mock.url, os.O_RDWR | os.O_NOCTTY)
        self.addCleanup(os.close, fd)
        from pymavlink.dialects.v20 import ardupilotmega as mavlink
        mav = mavlink.MAVLink(None, srcSystem=255, srcComponent=190)

        def expect(kind, timeout=3.0):
            deadline = time.time() + timeout
            while time.time() < deadline:
                ready, _, _ = select.select([fd], [], [], 0.1)
                for m in (mav.parse_buffer(os.read(fd, 4096)) if ready else None) or []:
                    if m.get_type() == kind and m.get_srcSystem() == 1:
                        return m
            raise AssertionError("no %s on the pty" % kind)

        expect("HEARTBEAT")
        os.write(fd, mav.mission_request_list_encode(1, 1).pack(mav))
        self.assertEqual(expect("MISSION_COUNT").count, 0)  # raw: nothing echoed or mangled

    def test_exit_on_stdin_eof_and_sigterm(self):
        mock = Mock(self)
        mock.proc.stdin.close()
        self.assertEqual(mock.proc.wait(5), 0)
        other = Mock(self, transport="--tcp")
        other.proc.send_signal(signal.SIGTERM)
        self.assertEqual(other.proc.wait(5), 0)

    def test_bad_command_lines(self):
        for flags in (["--udp", "0", "--nack", "FOO@3"], ["--udp", "0", "--drop", "1.5"],
                      ["--udp", "0", "--tcp", "0"],
                      ["--udp", "0", "--preload", "/nonexistent.json"]):
            run = subprocess.run([sys.executable, MOCK] + flags, stdin=subprocess.DEVNULL,
                                 capture_output=True, timeout=10)
            self.assertEqual(run.returncode, 2, flags)
            self.assertNotIn(b"READY", run.stdout, flags)
        self.assertIn(b"/nonexistent.json", run.stderr)

    def test_fault_streams_are_seeded(self):
        def fates(seed):
            pf = faults.PacketFaults(faults.stream(seed, "out"), drop=0.2, dup=0.1, reorder=0.1,
                                     delay_ms=5, jitter_ms=5)
            return [pf.decide() for _ in range(2000)]
        a, b, c = fates(1), fates(1), fates(2)
        self.assertEqual(a, b)
        self.assertNotEqual(a, c)
        drops = sum(1 for f in a if not f) / len(a)
        dups = sum(1 for f in a if len(f) == 2) / len(a)
        self.assertAlmostEqual(drops, 0.2, delta=0.03)
        self.assertAlmostEqual(dups, 0.8 * 0.1, delta=0.03)
        self.assertTrue(all(0.005 <= d <= 0.010 for f in a for d, _ in f))

    def test_altitude_and_position_like_ardupilot(self):
        # ArduPilot stores altitude as int32 cm from float32 metres * 100 (truncated) and reads
        # back float32 metres; an ALT_INT frame and a plain one are the same in storage.
        mock = Mock(self)
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(4)
        items[2] = dict(command=16, frame=6, p=(0, 0, 0, 0), x=-335000001, y=-1799999999, z=123.456)
        self.assertEqual(gcs.upload(items)[0], ACCEPTED)
        st = mock.json()[2]
        self.assertEqual((st["x"], st["y"], st["frame"]), (-335000001, -1799999999, 3))
        self.assertEqual(st["z"], f32(12345 * f32(0.01)))
        # An item ArduPilot refuses (NaN param1 on a waypoint) ends the upload with its code.
        items[2] = dict(items[2], p=(float("nan"), 0, 0, 0))
        self.assertEqual(gcs.upload(items)[0], INVALID_PARAM1)

    def test_copter_storage_and_strict_repeat_ack(self):
        # What an ArduCopter build keeps: whole-second hold on a waypoint only, LAND's yaw
        # direction as +-1, DO_CHANGE_SPEED without param4; a repeated last item gets ERROR.
        mock = Mock(self, "--dup-last-ack", "MAV_MISSION_ERROR")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(4)  # home, takeoff, speed, RTL
        items[1] = dict(command=16, frame=3, p=(2.7, 5, 6, 7), x=473977419, y=85455939, z=20.0)
        items[2] = dict(command=178, frame=2, p=(1, 14.5, -1, 9), x=0, y=0, z=0.0)
        items.append(dict(command=21, frame=3, p=(0, 0, 0, 0), x=473977419, y=85455939, z=0.0))
        self.assertEqual(gcs.upload(items)[0], ACCEPTED)
        params = [[st["param%d" % i] for i in range(1, 5)] for st in mock.json()]
        self.assertEqual(params[1:], [[2, 0, 0, 0], [1, 14.5, -1, 0], [0, 0, 0, 0], [0, 0, 0, 1]])
        gcs._send_item(items, 4, False)
        self.assertEqual(gcs.recv("MISSION_ACK").type, ERROR)

    def plane_mission(self):
        """A plane's mission with a landing, with the params ArduPlane packs differently."""
        wp = lambda p, k, z: dict(command=16, frame=3, p=p, x=473977419 + 1000 * k,  # noqa: E731
                                  y=85455939 + 700 * k, z=z)
        return [
            dict(command=16, frame=0, p=(0, 0, 0, 0), x=0, y=0, z=0.0),
            dict(command=22, frame=3, p=(15.7, 0, 0, NAN), x=0, y=0, z=30.0),
            dict(command=178, frame=2, p=(0, 18.5, -1, 3), x=0, y=0, z=0.0),
            wp((3, 2.6, 300.5, NAN), 1, 60.0),
            wp((0, 0, 0, NAN), 2, 61.25),
            dict(command=189, frame=2, p=(0, 0, 0, 0), x=473980000, y=85460000, z=12.5),
            wp((0, 0, 0, NAN), 3, 40.0),
            dict(command=21, frame=3, p=(0, 0, 0, NAN), x=473977419, y=85455939, z=-2.5),
            dict(command=21, frame=6, p=(40.9, 0, 0, -2), x=473977419, y=85455939, z=0.0),
            dict(command=20, frame=2, p=(0, 0, 0, 0), x=1, y=2, z=3.0),
        ]

    def test_plane_stores_like_arduplane(self):
        # AP_Mission's APM_BUILD_ArduPlane branch: a waypoint keeps acceptance radius and pass-by
        # distance as bytes and drops hold time and yaw; takeoff pitch and land's abort altitude
        # are whole numbers, land's yaw +-1; DO_LAND_START keeps its location (frame 2 -> 0).
        mock = Mock(self, "--vehicle", "plane")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        hb = gcs.recv("HEARTBEAT")
        self.assertEqual((hb.type, hb.autopilot), (mavutil.mavlink.MAV_TYPE_FIXED_WING,
                                                   mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA))
        items = self.plane_mission()
        self.assertEqual(gcs.upload(items)[0], ACCEPTED)
        expected = [
            (16, 0, [0, 0, 0, 0], round(HOME[0] * 1e7), round(HOME[1] * 1e7), 488.07),
            (22, 3, [15, 0, 0, 0], 0, 0, 30.0),
            (178, 0, [0, 18.5, -1, 0], 0, 0, 0.0),
            (16, 3, [0, 2, 255, 0], 473978419, 85456639, 60.0),
            (16, 3, [0, 0, 0, 0], 473979419, 85457339, 61.25),
            (189, 0, [0, 0, 0, 0], 473980000, 85460000, 12.5),
            (16, 3, [0, 0, 0, 0], 473980419, 85458039, 40.0),
            (21, 3, [0, 0, 0, 1], 473977419, 85455939, -2.5),
            (21, 3, [40, 0, 0, -1], 473977419, 85455939, 0.0),
            (20, 0, [0, 0, 0, 0], 0, 0, 0.0),
        ]
        for got in (mock.json(), [m.to_dict() for m in gcs.download()]):
            rows = [(g["command"], g["frame"], [g["param%d" % i] for i in range(1, 5)], g["x"],
                     g["y"], round(g["z"], 4)) for g in got]
            self.assertEqual(rows, expected)
        # The same waypoint on a copter keeps only the hold time, as whole seconds.
        copter = Mock(self)
        gcs = Gcs(self, copter.url)
        gcs.hello()
        self.assertEqual(gcs.upload(items)[0], ACCEPTED)
        self.assertEqual([copter.json()[3]["param%d" % i] for i in range(1, 5)], [3, 0, 0, 0])

    def test_plane_refuses_nan_where_arduplane_does(self):
        # AP_Mission::sanity_check_params: NaN only in param4 of waypoint, land and takeoff;
        # infinity nowhere; a NaN altitude is INVALID_PARAM7.  The upload ends at the item.
        mock = Mock(self, "--vehicle", "plane")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        for seq, change, result in [
            (2, dict(p=(0, 18.5, NAN, 0)), INVALID_PARAM3),
            (3, dict(p=(NAN, 0, 0, NAN)), INVALID_PARAM1),
            (3, dict(z=NAN), INVALID_PARAM7),
            (3, dict(p=(0, 0, 0, INF)), INVALID_PARAM4),
            (5, dict(p=(NAN, 0, 0, 0)), INVALID_PARAM1),
            (7, dict(p=(0, 0, NAN, NAN)), INVALID_PARAM3),
            (1, dict(p=(15, 0, 0, NAN)), ACCEPTED),
        ]:
            items = self.plane_mission()
            items[seq] = dict(items[seq], **change)
            result_got, requests = gcs.upload(items)
            self.assertEqual(result_got, result, (seq, change))
            last = len(items) - 1 if result == ACCEPTED else seq
            self.assertEqual(requests[-1][1], last, (seq, change))

    def test_exact_params_keep_what_was_sent(self):
        mock = Mock(self, "--vehicle", "plane", "--exact-params")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        self.assertEqual(gcs.upload(self.plane_mission())[0], ACCEPTED)
        params = [[st["param%d" % i] for i in range(1, 5)] for st in mock.json()]
        self.assertEqual(params[3], [3, f32(2.6), 300.5, 0])
        self.assertEqual(params[1], [f32(15.7), 0, 0, 0])
        self.assertEqual(params[7], [0, 0, 0, 0])

    # -- --give-up and --autopilot px4 (download_state.py) ------------------------------------

    def test_give_up_cancels_an_upload_after_n_requests(self):
        # 4x300: re-ask every 300 ms, cancel after 1200 ms without an item, whatever
        # --request-timeout-ms says: the item's request and 3 repeats, then the cancel.
        mock = Mock(self, "--give-up", "4x300", "--request-timeout-ms", "50")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(4)
        gcs.mav.mission_count_send(1, 1, 4, 0)
        self.assertEqual(gcs.recv("MISSION_REQUEST_INT").seq, 0)
        gcs._send_item(items, 0, False)  # the clock restarts at an item
        seen = []
        while True:
            m = gcs.recv(["MISSION_REQUEST_INT", "MISSION_ACK", "STATUSTEXT"], 3.0)
            self.assertIsNotNone(m, seen)
            if m.get_type() == "MISSION_ACK":
                break
            seen.append(m.text if m.get_type() == "STATUSTEXT" else m.seq)
        self.assertEqual((seen, m.type),
                         ([1, 1, 1, 1, "Mission upload timeout"], OPERATION_CANCELLED))
        self.assertEqual(len(mock.json()), 1)  # truncated to 4, item 0 stored, then given up

    def test_give_up_closes_a_download_and_ignores_requests_after(self):
        mock = Mock(self, "--give-up", "3x200")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(5)
        self.assertEqual(gcs.upload(items)[0], ACCEPTED)
        answers = ["MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK", "MISSION_COUNT"]
        gcs.mav.mission_request_int_send(1, 1, 1, 0)  # no download open: no answer at all
        self.assertIsNone(gcs.recv(answers + ["STATUSTEXT"], 0.5))
        gcs.mav.mission_request_list_send(1, 1, 0)
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 5)
        gcs.mav.mission_request_int_send(1, 1, 0, 0)
        self.assertEqual(gcs.recv("MISSION_ITEM_INT").seq, 0)
        gcs.statustext("Operation timeout")  # 600 ms without a request
        for seq in (1, 0):
            gcs.mav.mission_request_int_send(1, 1, seq, 0)
        self.assertIsNone(gcs.recv(answers + ["STATUSTEXT"], 0.5))
        # A new MISSION_REQUEST_LIST opens it again; an ArduPilot one serves any seq.
        gcs.mav.mission_request_list_send(1, 1, 0)
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 5)
        for seq in (3, 1):
            gcs.mav.mission_request_int_send(1, 1, seq, 0)
            self.assertEqual(gcs.recv("MISSION_ITEM_INT").seq, seq)
        self.assert_readback(gcs.download(), expected_readback(items))

    def test_px4_serves_in_order_and_refuses_out_of_order(self):
        mock = Mock(self, "--autopilot", "px4")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        hb = gcs.recv("HEARTBEAT")
        self.assertEqual((hb.type, hb.autopilot), (mavutil.mavlink.MAV_TYPE_QUADROTOR,
                                                   mavutil.mavlink.MAV_AUTOPILOT_PX4))
        # No download open, and we are no transfer's partner yet: PX4 says so, serves nothing.
        gcs.mav.mission_request_int_send(1, 1, 0, 0)
        got = gcs.gather(["MISSION_ITEM_INT", "MISSION_ACK", "STATUSTEXT"], 0.5)
        self.assertEqual([(m.get_type(), m.text) for m in got],
                         [("STATUSTEXT", "WPM: REJ. CMD: partner id mismatch")])
        items = plan(6)
        result, requests = gcs.upload(items)
        self.assertEqual((result, [s for _, s in requests]), (ACCEPTED, list(range(6))))
        gcs.mav.mission_request_int_send(1, 1, 0, 0)  # the partner now, but no download open
        self.assertIsNone(gcs.recv(["MISSION_ITEM_INT", "MISSION_ACK", "STATUSTEXT"], 0.5))
        gcs.mav.mission_request_list_send(1, 1, 0)
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 6)
        for seq in (0, 1, 1, 2):  # the next one, or the last one again
            gcs.mav.mission_request_int_send(1, 1, seq, 0)
            self.assertEqual(gcs.recv("MISSION_ITEM_INT").seq, seq)
        gcs.mav.mission_request_int_send(1, 1, 4, 0)  # skips 3: the download ends
        ack = gcs.with_text(["MISSION_ITEM_INT", "MISSION_ACK"],
                            "WPM: REJ. CMD: Req. WP was unexpected")
        self.assertEqual(ack.type, ERROR)
        gcs.mav.mission_request_int_send(1, 1, 3, 0)  # closed now: ignored silently
        self.assertIsNone(gcs.recv(["MISSION_ITEM_INT", "MISSION_ACK", "STATUSTEXT"], 0.5))
        gcs.mav.mission_request_list_send(1, 1, 0)  # a new download starts from 0 again
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 6)
        gcs.mav.mission_request_int_send(1, 1, 1, 0)
        self.assertEqual(gcs.recv(["MISSION_ITEM_INT", "MISSION_ACK"]).type, ERROR)
        # In order, the whole mission reads back as an ArduPilot one is stored.
        self.assert_readback(gcs.download(), expected_readback(items))

    def test_px4_download_holds_off_an_upload_until_it_ends(self):
        # An open PX4 download refuses MISSION_COUNT (ERROR) and MISSION_CLEAR_ALL (no answer)
        # until the GCS's ACK or the protocol timeout (here --give-up's 3 x 400 ms) ends it.
        mock = Mock(self, "--autopilot", "px4", "--give-up", "3x400")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        gcs.mav.mission_request_list_send(1, 1, 0)
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 0)
        gcs.mav.mission_count_send(1, 1, 4, 0)
        ack = gcs.with_text(["MISSION_ACK", "MISSION_REQUEST_INT"], "WPM: IGN MISSION_COUNT: Busy")
        self.assertEqual(ack.type, ERROR)
        gcs.mav.mission_clear_all_send(1, 1, 0)
        got = gcs.gather(["MISSION_ACK", "STATUSTEXT"], 0.3)
        self.assertEqual([m for m in got if m.get_type() == "MISSION_ACK"], [])
        self.assertIn("WPM: IGN CLEAR CMD: Busy", [getattr(m, "text", None) for m in got])
        gcs.statustext("Operation timeout")
        self.assertEqual(gcs.upload(plan(4))[0], ACCEPTED)
        gcs.mav.mission_request_list_send(1, 1, 0)
        self.assertEqual(gcs.recv("MISSION_COUNT").count, 4)
        gcs.mav.mission_ack_send(1, 1, ACCEPTED, 0)  # the GCS ends it itself
        self.assertEqual(gcs.clear().type, ACCEPTED)
        self.assertEqual(mock.json(), [])

    def test_px4_ignores_an_unexpected_upload_item(self):
        mock = Mock(self, "--autopilot", "px4")
        gcs = Gcs(self, mock.url)
        gcs.hello()
        items = plan(4)
        gcs.mav.mission_count_send(1, 1, 4, 0)
        self.assertEqual(gcs.recv("MISSION_REQUEST_INT").seq, 0)
        gcs._send_item(items, 2, False)  # not the one asked for: no ACK, nothing stored
        self.assertIsNone(gcs.recv("MISSION_ACK", 0.6))
        self.assertEqual(len(mock.json()), 0)
        for seq in range(4):
            gcs._send_item(items, seq, False)
            m = gcs.recv(["MISSION_REQUEST_INT", "MISSION_ACK"])
            while m.get_type() == "MISSION_REQUEST_INT" and m.seq == seq:
                m = gcs.recv(["MISSION_REQUEST_INT", "MISSION_ACK"])  # a 250 ms re-ask
            self.assertEqual(m.get_type(), "MISSION_ACK" if seq == 3 else "MISSION_REQUEST_INT")
            if seq < 3:
                self.assertEqual(m.seq, seq + 1)
        self.assertEqual(m.type, ACCEPTED)
        gcs._send_item(items, 3, False)  # a repeat of the last item: ACCEPTED again
        self.assertEqual(gcs.recv("MISSION_ACK").type, ACCEPTED)
        gcs._send_item(items, 1, False)  # any other item with no upload: ERROR
        ack = gcs.with_text(["MISSION_ACK"], "IGN MISSION_ITEM: No transfer")
        self.assertEqual(ack.type, ERROR)
        self.assert_readback(mock.json(), expected_readback(items))


if __name__ == "__main__":
    unittest.main()
