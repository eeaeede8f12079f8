"""The least clearance of a terrain-frame mission as an ArduPilot vehicle flies it, computed
independently of mavplan: the vehicle's terrain from the mock's own AP_Terrain model
(sitl/terrain.py: calculate_grid_info, the grid points' places, height_amsl's bilinear
interpolation) over the DEM as sitl/terrain_check.py reads it, the heights rounded to the
metre as served, and the legs read from the .waypoints file mavplan wrote.

Usage: terrain_frame_flown.py DEM.asc MISSION.waypoints SPACING

Along each leg between NAV_WAYPOINT items (frame 10), at every metre, the vehicle is at
home + V(p) - V(home) + h (AP_Terrain::height_above_terrain; h runs linearly from one item's
height above terrain to the next's, AC_WPNav), home on the ground (the DEM there). Prints JSON:
min_clearance_m, min_clearance_leg, max_ground_error_m, home_ground_error_m, samples.
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "sitl"))
import terrain  # noqa: E402  (the mock's AP_Terrain)
from terrain_check import AscDem  # noqa: E402


def served(h):
    """TERRAIN_DATA's int16: to the nearest metre, halves away from zero."""
    return math.floor(h + 0.5) if h >= 0 else -math.floor(-h + 0.5)


def vehicle_height(dem, lat, lon, spacing):
    info = terrain.grid_info(int(round(lat * 1e7)), int(round(lon * 1e7)), spacing)
    x, y = info["idx_x"], info["idx_y"]
    h = {}
    for dx in (0, 1):
        for dy in (0, 1):
            plat, plon = terrain.point_location(info, x + dx, y + dy, spacing)
            g = dem.height(plat, plon)
            if g is None:
                return None
            h[dx, dy] = served(g)
    fx, fy = info["frac_x"], info["frac_y"]
    avg1 = (1 - fx) * h[0, 0] + fx * h[1, 0]
    avg2 = (1 - fx) * h[0, 1] + fx * h[1, 1]
    return (1 - fy) * avg1 + fy * avg2


def main():
    dem_path, wpl, spacing = sys.argv[1], sys.argv[2], int(sys.argv[3])
    dem = AscDem(dem_path)
    rows = [line.split("\t") for line in open(wpl).read().splitlines()[1:] if line.strip()]
    home = (float(rows[0][8]), float(rows[0][9]))
    legs = [(float(r[8]), float(r[9]), float(r[10])) for r in rows
            if int(r[3]) == terrain.NAV_WAYPOINT and int(r[2]) == 10]
    home_err = vehicle_height(dem, *home, spacing) - dem.height(*home)
    least, leg_at, worst, samples = math.inf, None, 0.0, 0
    for k, (a, b) in enumerate(zip(legs, legs[1:])):
        north = (b[0] - a[0]) * 1e7 * terrain.LSF
        east = (b[1] - a[1]) * 1e7 * terrain.LSF * math.cos(math.radians(a[0]))
        n = max(int(math.ceil(math.hypot(north, east))) + 1, 16)
        for q in range(n):
            u = q / (n - 1)
            lat, lon = a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])
            v, g = vehicle_height(dem, lat, lon, spacing), dem.height(lat, lon)
            worst = max(worst, abs(v - g))
            c = a[2] + u * (b[2] - a[2]) + (v - g) - home_err
            samples += 1
            if c < least:
                least, leg_at = c, k
    print(json.dumps(dict(min_clearance_m=least, min_clearance_leg=leg_at,
                          max_ground_error_m=worst, home_ground_error_m=home_err,
                          samples=samples)))


main()
