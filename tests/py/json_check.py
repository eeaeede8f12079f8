"""Check that a file mavplan wrote is strict JSON of the expected structure, with Python's own
json module (an independent parser); print a summary as JSON.

Usage: json_check.py (geojson | plan) FILE

Refuses NaN / Infinity tokens (not JSON, though Python's json would otherwise accept them).
Exits non-zero with a message on the first structural problem.
"""
import json
import sys


def refuse_constant(name):
    raise ValueError("non-JSON constant %s" % name)


def fail(msg):
    sys.stderr.write(msg + "\n")
    sys.exit(1)


def check_position(pos, where):
    if not (isinstance(pos, list) and len(pos) == 2 and all(isinstance(v, (int, float)) for v in pos)):
        fail("%s: position %r is not [lon, lat]" % (where, pos))
    lon, lat = pos
    if not (-180 <= lon <= 180 and -90 <= lat <= 90):
        fail("%s: position %r out of range" % (where, pos))


def geojson(doc):
    if doc.get("type") != "FeatureCollection":
        fail("type is %r" % doc.get("type"))
    kinds = {}
    for i, f in enumerate(doc["features"]):
        where = "features[%d]" % i
        if f.get("type") != "Feature":
            fail(where + ": not a Feature")
        g = f["geometry"]
        kind = f["properties"]["kind"]
        kinds[kind] = kinds.get(kind, 0) + 1
        if g["type"] == "LineString":
            if len(g["coordinates"]) < 2:
                fail(where + ": LineString with < 2 positions")
            for j, p in enumerate(g["coordinates"]):
                check_position(p, "%s.coordinates[%d]" % (where, j))
        elif g["type"] == "Point":
            check_position(g["coordinates"], where)
        elif g["type"] == "Polygon":
            # RFC 7946 3.1.6: linear rings of >= 4 positions, closed; the exterior ring
            # counter-clockwise.
            for r, ring in enumerate(g["coordinates"]):
                w = "%s.coordinates[%d]" % (where, r)
                if len(ring) < 4 or ring[0] != ring[-1]:
                    fail(w + ": not a closed ring of >= 4 positions")
                for j, q in enumerate(ring):
                    check_position(q, "%s[%d]" % (w, j))
                area = sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(ring, ring[1:]))
                if r == 0 and area <= 0:
                    fail(w + ": the exterior ring is not counter-clockwise")
        else:
            fail(where + ": unexpected geometry " + g["type"])
    first_path = next(f for f in doc["features"] if f["properties"]["kind"] == "path")
    return {"kinds": kinds, "name": doc.get("name"),
            "path_first": first_path["geometry"]["coordinates"][0]}


def plan(doc):
    for key, want in (("fileType", "Plan"), ("version", 1)):
        if doc.get(key) != want:
            fail("%s is %r" % (key, doc.get(key)))
    mission = doc["mission"]
    if mission.get("version") != 2:
        fail("mission.version is %r" % mission.get("version"))
    for i, it in enumerate(mission["items"]):
        if it.get("type") != "SimpleItem" or len(it["params"]) != 7:
            fail("mission.items[%d] malformed" % i)
        if not isinstance(it["autoContinue"], bool):
            fail("mission.items[%d].autoContinue not a bool" % i)
    return {"items": len(mission["items"]),
            "home": mission["plannedHomePosition"],
            "commands": [it["command"] for it in mission["items"]],
            "vehicleType": mission["vehicleType"],
            "firmwareType": mission["firmwareType"],
            "fence": [len(doc["geoFence"]["circles"]), len(doc["geoFence"]["polygons"])],
            "rally": len(doc["rallyPoints"]["points"])}


def main():
    kind, path = sys.argv[1], sys.argv[2]
    with open(path) as f:
        doc = json.load(f, parse_constant=refuse_constant)
    json.dump({"geojson": geojson, "plan": plan}[kind](doc), sys.stdout)


if __name__ == "__main__":
    main()
