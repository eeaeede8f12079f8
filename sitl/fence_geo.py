"""Where the flying mock stands against its stored fence (AC_PolyFence_loader::breached).

Zones come from the fence store's items (polygons grouped by their vertex count, circles with
their float radius) in the flight model's local north/east metres; a point is outside an
inclusion polygon or inside an exclusion one by the even-odd rule (ArduPilot's
Polygon_outside), outside an inclusion circle when farther than its radius, inside an exclusion
circle when nearer.  Inclusion zones intersect (FENCE_OPTIONS bit 1, their union, is not
modelled).
"""

import math

import fence_store as fs


def zones(items, to_neu):
    """[(command, [(n, e), ...] or ((n, e), radius))] of the stored fence; ``to_neu(lat, lon)``."""
    out, i = [], 0
    while i < len(items):
        it = items[i]
        command = it["command"]
        if command in fs.POLYGONS:
            count = int(it["param1"])
            out.append((command, [to_neu(p["x"] / 1e7, p["y"] / 1e7) for p in items[i:i + count]]))
            i += count
            continue
        if command in fs.CIRCLES:
            out.append((command, (to_neu(it["x"] / 1e7, it["y"] / 1e7), it["param1"])))
        i += 1
    return out


def _inside(point, polygon):
    n, e = point
    inside = False
    for k in range(len(polygon)):
        (n1, e1), (n2, e2) = polygon[k - 1], polygon[k]
        if (e1 > e) != (e2 > e) and n < (n2 - n1) * (e - e1) / (e2 - e1) + n1:
            inside = not inside
    return inside


def _edge_distance(point, polygon):
    best = float("inf")
    for k in range(len(polygon)):
        (n1, e1), (n2, e2) = polygon[k - 1], polygon[k]
        dn, de = n2 - n1, e2 - e1
        length2 = dn * dn + de * de
        t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((point[0] - n1) * dn
                                                        + (point[1] - e1) * de) / length2))
        best = min(best, math.hypot(point[0] - (n1 + t * dn), point[1] - (e1 + t * de)))
    return best


def breach(point, fence_zones):
    """None inside the fence, else how far (m) past the boundary of the worst zone."""
    worst = None
    for command, shape in fence_zones:
        if command in fs.POLYGONS:
            inside = _inside(point, shape)
            if inside == (command == fs.FENCE_POLYGON_INCLUSION):
                continue
            past = _edge_distance(point, shape)
        else:
            (cn, ce), radius = shape
            d = math.hypot(point[0] - cn, point[1] - ce)
            past = d - radius if command == fs.FENCE_CIRCLE_INCLUSION else radius - d
            if past <= 0:
                continue
        worst = past if worst is None else max(worst, past)
    return worst
