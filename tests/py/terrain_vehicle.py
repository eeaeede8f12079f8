"""Plays an ArduPilot vehicle asking a ground station for terrain, for tests/terrain_serve.rs.

usage: terrain_vehicle.py PORT SPACING LAT,LON [LAT,LON ...]

Listens on udpin 127.0.0.1:PORT (prints READY once bound), sends HEARTBEAT every second, and
once it hears a ground station asks for the grid block under each location the way
AP_Terrain does (calculate_grid_info; TERRAIN_REQUEST with the missing bits, again every 2 s,
TerrainGCS.cpp send_request), files each TERRAIN_DATA as handle_terrain_data does, and sends
TERRAIN_REPORT with its pending and loaded counts. It ends 3 s after its last new sub-block
(or after 30 s) and prints JSON: per block its corner, spacing, bitmap and the 28 x 32 heights.
"""

import json
import os
import sys
import time

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

LSF = 0.011131884502145034
LSF_INV = 89.83204953368922


def longitude_scale(lat_e7):
    import math
    return max(math.cos(math.radians(lat_e7 * 1e-7)), 0.01)


def cdiv(a, b):
    """C integer division (truncates toward zero)."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


def offset(lat, lng, north, east):
    """Location::offset_latlng."""
    dlat = int(north * LSF_INV)
    dlng = int((east * LSF_INV) / longitude_scale(lat + cdiv(dlat, 2)))
    return lat + dlat, lng + dlng


def grid_corner(lat, lon, s):
    """AP_Terrain::calculate_grid_info: the SW corner of the block holding (lat, lon)."""
    ref_lat = cdiv(lat - 9999999 if lat < 0 else lat, 10**7) * 10**7
    ref_lon = cdiv(lon - 9999999 if lon < 0 else lon, 10**7) * 10**7
    north = (lat - ref_lat) * LSF
    east = (lon - ref_lon) * LSF * longitude_scale(cdiv(ref_lat + lat, 2))
    gx = int(north / s) // 24
    gy = int(east / s) // 28
    return offset(ref_lat, ref_lon, gx * 24 * s, gy * 28 * s)


def main():
    port = int(sys.argv[1])
    spacing = int(sys.argv[2])
    blocks = {}
    for arg in sys.argv[3:]:
        lat, lon = (float(v) for v in arg.split(","))
        corner = grid_corner(round(lat * 1e7), round(lon * 1e7), spacing)
        blocks[corner] = {"bitmap": 0, "height": [[None] * 32 for _ in range(28)]}
    conn = mavutil.mavlink_connection(
        f"udpin:127.0.0.1:{port}", source_system=1, source_component=1)
    print("READY", flush=True)
    start = time.time()
    heard = False
    last_heartbeat = last_request = 0.0
    last_new = time.time()
    while time.time() - start < 30 and time.time() - last_new < 3 + (0 if heard else 27):
        now = time.time()
        if now - last_heartbeat >= 1:
            last_heartbeat = now
            conn.mav.heartbeat_send(
                mavutil.mavlink.MAV_TYPE_QUADROTOR, mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA,
                0, 0, mavutil.mavlink.MAV_STATE_STANDBY)
        if heard and now - last_request >= 2:
            last_request = now
            loaded = sum(bin(b["bitmap"]).count("1") for b in blocks.values())
            pending = 56 * len(blocks) - loaded
            conn.mav.terrain_report_send(0, 0, 0, 0.0, 0.0, pending, loaded)
            for (lat, lon), b in blocks.items():
                missing = ((1 << 56) - 1) & ~b["bitmap"]
                if missing:
                    conn.mav.terrain_request_send(lat, lon, spacing, missing)
        msg = conn.recv_match(blocking=True, timeout=0.05)
        if msg is None:
            continue
        if msg.get_type() == "HEARTBEAT" and msg.get_srcSystem() == 255 and not heard:
            heard = True
            last_new = time.time()
        if msg.get_type() == "TERRAIN_DATA":
            b = blocks.get((msg.lat, msg.lon))
            if b is None or msg.grid_spacing != spacing or msg.gridbit >= 56:
                continue
            x0 = (msg.gridbit // 8) * 4
            y0 = (msg.gridbit % 8) * 4
            for x in range(4):
                for y in range(4):
                    b["height"][x0 + x][y0 + y] = msg.data[x * 4 + y]
            if not b["bitmap"] & (1 << msg.gridbit):
                last_new = time.time()
            b["bitmap"] |= 1 << msg.gridbit
    loaded = sum(bin(b["bitmap"]).count("1") for b in blocks.values())
    conn.mav.terrain_report_send(0, 0, 0, 0.0, 0.0, 56 * len(blocks) - loaded, loaded)
    time.sleep(0.3)
    print(json.dumps({"blocks": [
        {"lat": lat, "lon": lon, "spacing": spacing, "bitmap": b["bitmap"], "height": b["height"]}
        for (lat, lon), b in blocks.items()]}), flush=True)


if __name__ == "__main__":
    main()
