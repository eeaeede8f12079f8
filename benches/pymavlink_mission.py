#!/usr/bin/env python3
"""The baseline peer of benches/link_bench.py: a pymavlink mission client with retries, written
the way MAVProxy's wp module and pymavlink's mavwp users write one.

Upload: MISSION_COUNT, then answer every MISSION_REQUEST(_INT) with its MISSION_ITEM_INT (repeats
too), until MISSION_ACK(ACCEPTED) after the last item; when nothing comes for TIMEOUT seconds,
send MISSION_COUNT again if no request came yet, else the last item again (a vehicle that lost
it asks again itself; one whose final ACK was lost answers a repeat of the last item with the
ACK). MISSION_ACK(INVALID_SEQUENCE) (an item sent twice) is ignored; any other refusal fails.
Download: MISSION_REQUEST_LIST until MISSION_COUNT, then MISSION_REQUEST_INT for each seq in
turn, asking again after TIMEOUT, then MISSION_ACK(ACCEPTED). Upload-verify: both, then the
read-back compared with what was sent (command, position, altitude to 1 cm, after home).
Gives up after TRIES silent timeouts in a row.

    pymavlink_mission.py URL upload|download|upload-verify MISSION.json [TIMEOUT_S]

Prints ``TIME <seconds>`` (from the first mission message to the end, the connection and
Python's start left out) and ``ITEMS <n>``; exits 1 with a message on failure.
"""

import json
import os
import sys
import time

os.environ["MAVLINK20"] = "1"  # before pymavlink is imported: MAVLink 2 framing

from pymavlink import mavutil  # noqa: E402

ME = (255, 190)
TRIES = 10
ACCEPTED, INVALID_SEQUENCE = 0, 13


def connect(url):
    conn = mavutil.mavlink_connection(url, source_system=ME[0], source_component=ME[1],
                                      dialect="common")
    deadline = time.time() + 5.0
    while True:  # udpout: the vehicle hears us first, then answers with its heartbeat
        conn.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS,
                                mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        hb = conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if hb is not None and hb.type != mavutil.mavlink.MAV_TYPE_GCS:
            return conn, (hb.get_srcSystem(), hb.get_srcComponent())
        if time.time() > deadline:
            sys.exit("pymavlink_mission: no HEARTBEAT from %s" % url)


def for_me(msg):
    return (getattr(msg, "target_system", 0) in (0, ME[0])
            and getattr(msg, "target_component", 0) in (0, ME[1]))


def recv(conn, kinds, timeout):
    """The next message of ``kinds`` addressed to us, or None after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while True:
        left = deadline - time.monotonic()
        if left <= 0:
            return None
        msg = conn.recv_match(type=kinds, blocking=True, timeout=left)
        if msg is not None and for_me(msg):
            return msg


def send_item(conn, target, seq, it):
    conn.mav.mission_item_int_send(
        target[0], target[1], seq, it["frame"], it["command"], it["current"],
        it["autocontinue"], it["param1"], it["param2"], it["param3"], it["param4"],
        it["x"], it["y"], it["z"], 0)


def upload(conn, target, items, timeout):
    n = len(items)
    conn.mav.mission_count_send(target[0], target[1], n, 0)
    last, silent = None, 0
    while True:
        msg = recv(conn, ["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"], timeout)
        if msg is None:
            silent += 1
            if silent >= TRIES:
                sys.exit("pymavlink_mission: upload: %d timeouts in a row" % silent)
            if last is None:
                conn.mav.mission_count_send(target[0], target[1], n, 0)
            else:
                send_item(conn, target, last, items[last])
            continue
        silent = 0
        if msg.get_type() == "MISSION_ACK":
            if msg.type == ACCEPTED and last == n - 1:
                return
            if msg.type not in (ACCEPTED, INVALID_SEQUENCE):
                sys.exit("pymavlink_mission: upload refused: MISSION_ACK %d" % msg.type)
            continue
        if msg.mission_type != 0 or msg.seq >= n:
            continue
        send_item(conn, target, msg.seq, items[msg.seq])
        last = msg.seq


def download(conn, target, timeout):
    count = None
    for _ in range(TRIES):
        conn.mav.mission_request_list_send(target[0], target[1], 0)
        msg = recv(conn, ["MISSION_COUNT"], timeout)
        if msg is not None and msg.mission_type == 0:
            count = msg.count
            break
    if count is None:
        sys.exit("pymavlink_mission: download: no MISSION_COUNT")
    got = []
    for seq in range(count):
        for _ in range(TRIES):
            conn.mav.mission_request_int_send(target[0], target[1], seq, 0)
            deadline = time.monotonic() + timeout
            item = None
            while item is None and time.monotonic() < deadline:
                msg = recv(conn, ["MISSION_ITEM_INT"], deadline - time.monotonic())
                if msg is not None and msg.seq == seq and msg.mission_type == 0:
                    item = msg
            if item is not None:
                got.append(item)
                break
        else:
            sys.exit("pymavlink_mission: download: no item %d" % seq)
    conn.mav.mission_ack_send(target[0], target[1], ACCEPTED, 0)
    return got


def verify(items, got):
    if len(got) != len(items):
        sys.exit("pymavlink_mission: read back %d items, sent %d" % (len(got), len(items)))
    for it, m in list(zip(items, got))[1:]:
        if (m.command, m.x, m.y) != (it["command"], it["x"], it["y"]) or abs(m.z - it["z"]) > 0.01:
            sys.exit("pymavlink_mission: item %d reads back as %s" % (m.seq, m))


def main(url, op, mission_path, timeout):
    with open(mission_path, encoding="utf-8") as f:
        items = json.load(f)
    conn, target = connect(url)
    t0 = time.perf_counter()
    if op in ("upload", "upload-verify"):
        upload(conn, target, items, timeout)
    n = len(items)
    if op in ("download", "upload-verify"):
        got = download(conn, target, timeout)
        n = len(got)
        if op == "upload-verify":
            verify(items, got)
    print("TIME %.6f" % (time.perf_counter() - t0))
    print("ITEMS %d" % n, flush=True)


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5) or sys.argv[2] not in ("upload", "download", "upload-verify"):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4]) if len(sys.argv) == 5 else 1.0)
