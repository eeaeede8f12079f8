"""The ground station side of sitl/test_mock.py: a mock process per test, a pymavlink GCS.

``Mock`` starts mock_vehicle.py on a free loopback port (port 0) and reads the port from its
READY line; ``Gcs`` talks to it as a ground station (sysid 255) would.  MOCK_TEST_VERBOSE=1
shows the mock's own log on stderr.
"""

import hashlib
import json
import os
import select
import struct
import subprocess
import sys
import tempfile
import time

os.environ["MAVLINK20"] = "1"
os.environ["MAVLINK_DIALECT"] = "ardupilotmega"
from pymavlink import mavutil  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))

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

    def gather(self, types, window):
        """Every message of ``types`` from the vehicle for ``window`` seconds."""
        deadline = time.time() + window
        got = []
        while True:
            m = self.recv(types, deadline - time.time())
            if m is None:
                return got
            got.append(m)

    def statustext(self, text, timeout=3.0):
        """Wait for the vehicle's STATUSTEXT ``text``; other STATUSTEXTs are passed over."""
        return self.with_text([], text, timeout)

    def with_text(self, types, text, timeout=3.0):
        """The next message of ``types`` (None for none), and a STATUSTEXT ``text`` before or
        after it: the vehicle may send them in either order."""
        deadline = time.time() + timeout
        found, said = (None if types else False), False
        while found is None or not said:
            m = self.recv(list(types) + ["STATUSTEXT"], deadline - time.time())
            if m is None:
                raise AssertionError("no %s with STATUSTEXT %r" % (types or "message", text))
            if m.get_type() != "STATUSTEXT":
                found = m if found is None else found
            elif m.text == text:
                said = True
        return found

    def upload(self, items, float_items=False, patient=False, mission_type=0):
        """Upload ``items``; returns (ack result, [(request type, seq)]).

        MISSION_ACK(INVALID_SEQUENCE) keeps the transfer going, as ArduPilot means it to.
        ``patient`` also resends MISSION_COUNT until the first request arrives and the last item
        sent when the vehicle falls quiet, as a robust client must on a faulty link.
        """
        self.mission_type = mission_type
        self.mav.mission_count_send(1, 1, len(items), mission_type)
        requests = []
        deadline = time.time() + 20.0
        while time.time() < deadline:
            m = self.recv(["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"],
                          0.3 if patient else 3.0)
            if m is None:
                if not patient:
                    raise AssertionError("upload stalled after %r" % requests[-3:])
                if not requests:
                    self.mav.mission_count_send(1, 1, len(items), mission_type)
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
        mtype = getattr(self, "mission_type", 0)
        if float_items:
            self.mav.mission_item_send(1, 1, seq, it["frame"], it["command"], 0, 1, *it["p"],
                                       it["x"] / 1e7, it["y"] / 1e7, it["z"], mtype)
        else:
            self.mav.mission_item_int_send(1, 1, seq, it["frame"], it["command"], 0, 1, *it["p"],
                                           it["x"], it["y"], it["z"], mtype)

    def download(self, legacy=False, mission_type=0):
        """Download a list (the mission unless told); returns the item messages in seq order."""
        self.mav.mission_request_list_send(1, 1, mission_type)
        count = self.recv("MISSION_COUNT")
        if count is None:
            raise AssertionError("no MISSION_COUNT")
        items = []
        for seq in range(count.count):
            if legacy:
                self.mav.mission_request_send(1, 1, seq, mission_type)
            else:
                self.mav.mission_request_int_send(1, 1, seq, mission_type)
            m = self.recv(["MISSION_ITEM", "MISSION_ITEM_INT"])
            if m is None:
                raise AssertionError("no item %d" % seq)
            items.append(m)
        self.mav.mission_ack_send(1, 1, ACCEPTED, mission_type)
        return items

    def clear(self, mission_type=0):
        self.mav.mission_clear_all_send(1, 1, mission_type)
        return self.recv("MISSION_ACK")
