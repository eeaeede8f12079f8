"""How near a mission's legs come to its geofence's zones, computed independently of mavplan
from the .plan file it wrote: its own WGS-84 tangent plane at home, its own point-in-polygon and
distance code, and each leg sampled every SPACING metres (so a clearance is found to within
SPACING / 2).

Usage: fence_clearance.py MISSION.plan [SPACING [TOLERANCE]]

The route is home, every positioned item (MAV_CMD < 100, not at 0, 0), and, when the mission
ends in RTL, where ArduCopter's RTL goes at its defaults (AP_Rally: the nearest rally point if it
is within RALLY_LIMIT_KM = 0.3 km and nearer than home, RALLY_INCL_HOME = 1; else home).

Prints JSON: {"zones": [{"kind", "least_m", "leg"}], "route": [names]}; "least_m" is the
least distance of any leg to the zone's edge on the side it asks, negative when a leg crosses
to the wrong side (then minus the deepest sample's distance), "leg" the first leg (1-based)
where the least is found, "first" the first leg (1-based, null if none) whose least is below
TOLERANCE (default 3 m): where the vehicle would first breach.
"""
import json
import math
import sys

A = 6378137.0
F = 1 / 298.257223563
E2 = F * (2 - F)


def ecef(lat, lon, h=0.0):
    la, lo = math.radians(lat), math.radians(lon)
    n = A / math.sqrt(1 - E2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
            (n * (1 - E2) + h) * math.sin(la))


class Plane:
    """East and north metres on the tangent plane at an origin."""

    def __init__(self, lat, lon):
        self.o = ecef(lat, lon)
        la, lo = math.radians(lat), math.radians(lon)
        self.e = (-math.sin(lo), math.cos(lo), 0.0)
        self.n = (-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la))

    def __call__(self, lat, lon):
        p = ecef(lat, lon)
        d = [p[i] - self.o[i] for i in range(3)]
        return (sum(d[i] * self.e[i] for i in range(3)), sum(d[i] * self.n[i] for i in range(3)))


def seg_dist(p, a, b):
    ax, ay = b[0] - a[0], b[1] - a[1]
    l2 = ax * ax + ay * ay
    t = 0.0 if l2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * ax + (p[1] - a[1]) * ay) / l2))
    return math.hypot(p[0] - a[0] - t * ax, p[1] - a[1] - t * ay)


def in_ring(p, ring):
    odd = False
    for i in range(len(ring)):
        (x1, y1), (x2, y2) = ring[i], ring[(i + 1) % len(ring)]
        if (y1 > p[1]) != (y2 > p[1]) and p[0] < x1 + (p[1] - y1) / (y2 - y1) * (x2 - x1):
            odd = not odd
    return odd


def side_distance(p, zone):
    """Distance to the zone's edge, positive on the side the zone asks."""
    if zone["circle"]:
        c, r = zone["center"], zone["radius"]
        d = math.hypot(p[0] - c[0], p[1] - c[1]) - r
        inside, edge = d < 0, abs(d)
    else:
        ring = zone["ring"]
        inside = in_ring(p, ring)
        edge = min(seg_dist(p, ring[i], ring[(i + 1) % len(ring)]) for i in range(len(ring)))
    return edge if inside == zone["inclusion"] else -edge


def main():
    plan = json.load(open(sys.argv[1]))
    spacing = float(sys.argv[2]) if len(sys.argv) > 2 else 0.5
    tolerance = float(sys.argv[3]) if len(sys.argv) > 3 else 3.0
    home = plan["mission"]["plannedHomePosition"]
    to_m = Plane(home[0], home[1])
    route = [(to_m(home[0], home[1]), "home")]
    items = plan["mission"]["items"]
    for k, it in enumerate(items):
        p = it["params"]
        if it["command"] < 100 and (p[4] or p[5]):
            route.append((to_m(p[4], p[5]), "item %d" % (k + 1)))
    rally = [to_m(p[0], p[1]) for p in plan["rallyPoints"]["points"]]
    if items and items[-1]["command"] == 20:
        last, h = route[-1][0], route[0][0]
        near = sorted((math.hypot(r[0] - last[0], r[1] - last[1]), k) for k, r in enumerate(rally))
        if near and near[0][0] <= 300.0 and near[0][0] < math.hypot(h[0] - last[0], h[1] - last[1]):
            route.append((rally[near[0][1]], "rally point %d (RTL)" % (near[0][1] + 1)))
        else:
            route.append((h, "home (RTL)"))
    zones = []
    for poly in plan["geoFence"]["polygons"]:
        zones.append({"circle": False, "inclusion": poly["inclusion"],
                      "ring": [to_m(v[0], v[1]) for v in poly["polygon"]]})
    for c in plan["geoFence"]["circles"]:
        zones.append({"circle": True, "inclusion": c["inclusion"],
                      "center": to_m(*c["circle"]["center"]), "radius": c["circle"]["radius"]})
    out = []
    for z in zones:
        best, first = (math.inf, 0), None
        for leg in range(len(route) - 1):
            a, b = route[leg][0], route[leg + 1][0]
            n = max(1, math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / spacing))
            samples = [side_distance((a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n), z)
                       for k in range(n + 1)]
            wrong = [s for s in samples if s < 0]
            least = min(wrong) if wrong else min(samples)
            if least < tolerance and first is None:
                first = leg + 1
            if least < best[0]:
                best = (least, leg + 1)
        out.append({"kind": ("inclusion " if z["inclusion"] else "exclusion ")
                    + ("circle" if z["circle"] else "polygon"), "least_m": best[0], "leg": best[1],
                    "first": first})
    print(json.dumps({"zones": out, "route": [name for _, name in route]}))


main()
