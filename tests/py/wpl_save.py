"""Build a small mission with pymavlink's mavwp and save() it (pymavlink's own .waypoints
writer: tabs, "%f" with 6 decimals, NaN as "nan"); print the items it was given as JSON.

Usage: wpl_save.py FILE
"""
import json
import math
import sys

from pymavlink import mavutil, mavwp

m = mavutil.mavlink
NAN = float("nan")

# (frame, command, current, autocontinue, p1, p2, p3, p4, lat, lon, alt)
ITEMS = [
    (0, 16, 1, 1, 0, 0, 0, 0, 47.3977419, 8.5455938, 488.0),
    (3, 22, 0, 1, 0, 0, 0, 0, 0, 0, 30.0),
    (2, 178, 0, 1, 1, 14.25, -1, 0, 0, 0, 0),
    (3, 16, 0, 1, 0, 0, 0, NAN, 47.3981234, 8.5462345, 61.375),
    (10, 16, 0, 1, 0.5, 0, 0, NAN, -33.8688197, 151.2092955, 60.125),
    (3, 20, 0, 1, 0, 0, 0, 0, 0, 0, 0),
]


def plain(v):
    return None if isinstance(v, float) and math.isnan(v) else v


def main():
    loader = mavwp.MAVWPLoader()
    for seq, (frame, command, current, autocontinue, p1, p2, p3, p4, lat, lon, alt) in enumerate(ITEMS):
        loader.add(m.MAVLink_mission_item_message(
            1, 1, seq, frame, command, current, autocontinue, p1, p2, p3, p4, lat, lon, alt))
    loader.save(sys.argv[1])
    json.dump([
        {"frame": f, "command": c, "current": cur, "autocontinue": ac,
         "params": [plain(p1), plain(p2), plain(p3), plain(p4)],
         "lat": lat, "lon": lon, "alt": alt}
        for (f, c, cur, ac, p1, p2, p3, p4, lat, lon, alt) in ITEMS
    ], sys.stdout)


if __name__ == "__main__":
    main()
