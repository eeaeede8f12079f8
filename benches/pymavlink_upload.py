#!/usr/bin/env python3
"""The baseline for benches/upload.rs: a plain pymavlink mission upload loop.

Uploads the items of a JSON mission (the mock's store format) to a vehicle RUNS times, as
MISSION_COUNT -> answer every MISSION_REQUEST(_INT) with MISSION_ITEM_INT -> MISSION_ACK, and
prints one line ``RUN <milliseconds>`` per upload, timed from MISSION_COUNT to the ACK. No retries:
it is meant for a clean loopback link, and it fails loudly if anything goes missing.

    pymavlink_upload.py URL MISSION.json RUNS
"""

import json
import os
import sys
import time

os.environ["MAVLINK20"] = "1"  # before pymavlink is imported: MAVLink 2 framing

from pymavlink import mavutil  # noqa: E402

TIMEOUT_S = 5.0


def main(url, mission_path, runs):
    with open(mission_path, encoding="utf-8") as f:
        items = json.load(f)
    conn = mavutil.mavlink_connection(url, source_system=255, source_component=190,
                                      dialect="common")
    deadline = time.time() + TIMEOUT_S
    while True:  # udpout: the vehicle hears us first, then answers with its heartbeat
        conn.mav.heartbeat_send(mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID,
                                0, 0, 0)
        if conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5) is not None:
            break
        if time.time() > deadline:
            sys.exit("pymavlink_upload: no HEARTBEAT from %s" % url)
    target = (conn.target_system, conn.target_component)
    kinds = ["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"]
    for _ in range(runs):
        t0 = time.perf_counter()
        conn.mav.mission_count_send(target[0], target[1], len(items), 0)
        while True:
            msg = conn.recv_match(type=kinds, blocking=True, timeout=TIMEOUT_S)
            if msg is None:
                sys.exit("pymavlink_upload: the vehicle went quiet")
            if msg.get_type() == "MISSION_ACK":
                if msg.type != 0:
                    sys.exit("pymavlink_upload: MISSION_ACK %d" % msg.type)
                break
            it = items[msg.seq]
            conn.mav.mission_item_int_send(
                target[0], target[1], msg.seq, it["frame"], it["command"], it["current"],
                it["autocontinue"], it["param1"], it["param2"], it["param3"], it["param4"],
                it["x"], it["y"], it["z"], 0)
        print("RUN %.3f" % ((time.perf_counter() - t0) * 1000.0), flush=True)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
