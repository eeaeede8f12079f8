#!/usr/bin/env python3
"""Self-test of sitl/mock_vehicle.py, driving it with pymavlink as a ground station would.

Run with the venv Python: ``.venv/bin/python sitl/test_mock.py`` (``-v`` for names).  Every test
starts its own mock on a free loopback port (port 0) and reads the port from the READY line.
Set MOCK_TEST_VERBOSE=1 to see the mock's own log on stderr.
"""

import hashlib
import json
import math
import os
import select
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import unittest

os.environ["MAVLINK20"] = "1"
os.environ["MAVLINK_DIALECT"] = "ardupilotmega"
from pymavlink import mavutil  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import faults  # noqa: E402

MOCK = os.path.join(HERE, "mock_vehicle.py")
HOME = (47.3977419, 8.5455939, 488.07)

# MAV_MISSION_RESULT values, spelled out so the test does not trust the mock's tables.
ACCEPTED, ERROR, NO_SPACE, INVALID_PARAM1 = 0, 1, 4, 6
INVALID_PARAM3, INVALID_PARAM4, INVALID_PARAM7 = 8, 9, 12
INVALID_SEQUENCE, OPERATION_CANCELLED, UNSUPPORTED = 13, 15, 3
NAN, INF = float("nan"), float("inf")


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def plan(n=20):
    """A mission like mavplan's of ``n`` >= 4 items: home, takeoff, speed, waypoints, RTL."""
    items = [dict(command=16, frame=0, p=(0, 0, 0, 0), x=10000000, y=20000000, z=5.0)]
    items.append(dict(command=22, frame=3, p=(0, 0, 0, 0), x=0, y=0, z=30.0))
    items.append(dict(command=178, frame=2, p=(1, 14.5, -1, 0), x=0, y=0, z=0.0))
    frames = (6, 11, 5, 3, 10, 0)
    for k in range(3, n - 1):
        items.append(dict(command=16, frame=frames[k % len(frames)], p=(0, 0, 0, 0),
                          x=473977419 + 1234 * k, y=85455939 - 987 * k, z=40.25 + k))
    items.append(dict(command=20, frame=2, p=(0, 0, 0, 0), x=5, y=6, z=7.0))
    return items


def expected_readback(items, home=HOME):
    """What ArduPilot reads back, computed independently of the mock's code."""
    plain = {0: 0, 2: 0, 3: 3, 5: 0, 6: 3, 10: 10, 11: 10}
    out = []
    for seq, it in enumerate(items):
        if seq == 0:
            out.append(dict(command=16, frame=0, p=(0, 0, 0, 0), x=round(home[0] * 1e7),
                            y=round(home[1] * 1e7), z=round(home[2] * 100) / 100))
        elif it["command"] in (20, 178):
            out.append(dict(command=it["command"], frame=0, p=it["p"], x=0, y=0, z=0.0))
        else:
            out.append(dict(command=it["command"], frame=plain[it["frame"]], p=it["p"], x=it["x"],
                            y=it["y"], z=round(it["z"] * 100) / 100))
    return out


class Mock:
    """One mock_vehicle.py process; ``url`` is the pymavlink URL that reaches it."""

    def __init__(self, test, *flags, transport="--udp", port="0"):
        self.tmp = tempfile.mkdtemp(prefix="mockveh-")
        self.store = os.path.join(self.tmp, "store.json")
        where = [] if transport == "--pty" else [port]
        cmd = [sys.executable, MOCK, transport] + where + ["--store", self.store,
               "--home", "%r,%r,%r" % HOME, "--exit-on-stdin-eof"] + list(flags)
        verbose = bool(os.environ.get("MOCK_TEST_VERBOSE"))
        if verbose:
            cmd.append("--verbose")
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=None if verbose else subprocess.DEVNULL)
        test.addCleanup(self.stop)
        ready, _, _ = select.select([self.proc.stdout], [], [], 10.0)
        line = self.proc.stdout.readline().decode() if ready else ""
        parts = line.split()
        if len(parts) != 3 or parts[0] != "READY":
            raise AssertionError("mock did not print READY: %r" % line)
        self.transport, self.addr = parts[1], parts[2]
        if self.transport == "pty":
            self.port, self.url = None, self.addr
            return
        self.port = int(self.addr.rsplit(":", 1)[1])
        scheme = {"udp": "udpout:", "tcp": "tcp:", "udp-send": "udpin:",
                  "tcp-connect": "tcpin:"}[self.transport]
        self.url = scheme + self.addr

    def json(self):
        with open(self.store) as f:
            return json.load(f)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for stream in (self.proc.stdin, self.proc.stdout):
            stream.close()


class Gcs:
    """A pymavlink ground station (sysid 255) that talks only to vehicle 1/1."""

    def __init__(self, test, url, passphrase=None):
        self.conn = mavutil.mavlink_connection(url, source_system=255, source_component=190,
                                               dialect="ardupilotmega")
        test.addCleanup(self.conn.close)
        if passphrase is not None:
            key = hashlib.sha256(passphrase.encode()).digest()
            self.conn.setup_signing(key, sign_outgoing=True)
        self.mav = self.conn.mav

    def hello(self, timeout=3.0):
        """Make ourselves known (udpout needs a first packet) and wait for a vehicle heartbeat."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            self.mav.heartbeat_send(6, 8, 0, 0, 0)
            if self.recv("HEARTBEAT", 0.5) is not None:
                return
        raise AssertionError("no heartbeat from the mock")

    def recv(self, types, timeout=3.0, sysid=1):
        """Next message of ``types`` from ``sysid`` within ``timeout`` s, else None."""
        deadline = time.time() + timeout
        while True:
            left = deadline - time.time()
            if left <= 0:
                return None
            m = self.conn.recv_match(type=types, blocking=True, timeout=left)
            if m is not None and m.get_srcSystem() == sysid:
                return m

    def upload(self, items, float_items=False, patient=False):
        """Upload ``items``; returns (ack result, [(request type, seq)]).

        MISSION_ACK(INVALID_SEQUENCE) keeps the transfer going, as ArduPilot means it to.
        ``patient`` also resends MISSION_COUNT until the first request arrives and the last item
        sent when the vehicle falls quiet, as a robust client must on a faulty link.
        """
        self.mav.mission_count_send(1, 1, len(items), 0)
        requests = []
        deadline = time.time() + 20.0
        while time.time() < deadline:
            m = self.recv(["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"],
                          0.3 if patient else 3.0)
            if m is None:
                if not patient:
                    raise AssertionError("upload stalled after %r" % requests[-3:])
                if not requests:
                    self.mav.mission_count_send(1, 1, len(items), 0)
                else:
                    self._send_item(items, requests[-1][1], float_items)
                continue
            if m.get_type() == "MISSION_ACK":
                if m.type == INVALID_SEQUENCE:
                    continue
                if patient and m.type == ACCEPTED and (not requests
                                                       or requests[-1][1] != len(items) - 1):
                    continue  # a stray ACK (duplicate, or from a restarted attempt)
                return m.type, requests
            requests.append((m.get_type(), m.seq))
            self._send_item(items, m.seq, float_items)
        raise AssertionError("upload did not finish in 20 s: %d requests" % len(requests))

    def _send_item(self, items, seq, float_items):
        it = items[seq]
        if float_items:
            self.mav.mission_item_send(1, 1, seq, it["frame"], it["command"], 0, 1, *it["p"],
                                       it["x"] / 1e7, it["y"] / 1e7, it["z"], 0)
        else:
            self.mav.mission_item_int_send(1, 1, seq, it["frame"], it["command"], 0, 1, *it["p"],
                                           it["x"], it["y"], it["z"], 0)

    def download(self, legacy=False):
        """Download the mission; returns the item messages in seq order."""
        self.mav.mission_request_list_send(1, 1, 0)
        count = self.recv("MISSION_COUNT")
        if count is None:
            raise AssertionError("no MISSION_COUNT")
        items = []
        for seq in range(count.count):
            if legacy:
                self.mav.mission_request_send(1, 1, seq, 0)
            else:
                self.mav.mission_request_int_send(1, 1, seq, 0)
            m = self.recv(["MISSION_ITEM", "MISSION_ITEM_INT"])
            if m is None:
                raise AssertionError("no item %d" % seq)
            items.append(m)
        self.mav.mission_ack_send(1, 1, ACCEPTED, 0)
        return items

    def clear(self):
        self.mav.mission_clear_all_send(1, 1, 0)
        return self.recv("MISSION_ACK")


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
        gcs.mav.mission_request_list_send(1, 1, 1)  # fence
        ack = gcs.recv("MISSION_ACK")
        self.assertEqual((ack.type, ack.mission_type), (UNSUPPORTED, 1))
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

if __name__ == "__main__":
    unittest.main()
