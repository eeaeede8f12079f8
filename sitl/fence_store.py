"""How ArduPilot stores the geofence and the rally points (mission types 1 and 2), for the mock.

Each store has the interface mission_server.MissionServer drives (``truncate`` at MISSION_COUNT,
``check`` and ``put`` per item, ``complete`` after the last one, ``clear``, ``readback``), so that
the mission protocol runs unchanged per type.  The rules and their sources (sitl/README.md,
"Fence and rally points"):

- fence (MissionItemProtocol_Fence, AC_PolyFence_loader): an upload goes to a buffer; the stored
  fence changes only when the whole list passes ``write_fence`` after the last item (a failed
  upload leaves the old fence).  Items read back in frame 0 with z 0, params [p1, 0, 0, 0] and
  autocontinue 0; a circle's radius is stored as a float32.
- rally (MissionItemProtocol_Rally, AP_Rally): MISSION_COUNT truncates, each item is written at
  once (a failed upload leaves a mix), the altitude is an int16 of whole metres; items read back
  in frame 3.
"""

import math

import mission_store as ms

ACCEPTED, ERROR, UNSUPPORTED_FRAME, UNSUPPORTED = 0, 1, 2, 3
INVALID_PARAM1, INVALID_PARAM5_X, INVALID_PARAM6_Y, INVALID_PARAM7 = 6, 10, 11, 12
SEVERITY_WARNING, SEVERITY_INFO = 4, 6

MISSION_TYPE_FENCE, MISSION_TYPE_RALLY = 1, 2
FENCE_RETURN_POINT = 5000
FENCE_POLYGON_INCLUSION, FENCE_POLYGON_EXCLUSION = 5001, 5002
FENCE_CIRCLE_INCLUSION, FENCE_CIRCLE_EXCLUSION = 5003, 5004
RALLY_POINT = 5100
POLYGONS = (FENCE_POLYGON_INCLUSION, FENCE_POLYGON_EXCLUSION)
CIRCLES = (FENCE_CIRCLE_INCLUSION, FENCE_CIRCLE_EXCLUSION)
# AC_PolyFenceType, the numbers validate_fence's messages print
POLY_TYPE = {FENCE_POLYGON_INCLUSION: 98, FENCE_POLYGON_EXCLUSION: 97, FENCE_RETURN_POINT: 95,
             FENCE_CIRCLE_EXCLUSION: 93, FENCE_CIRCLE_INCLUSION: 92}
# convert_MISSION_ITEM_INT_to_AC_PolyFenceItem: the global frames, plain, relative and terrain
FENCE_FRAMES = (0, 5, 3, 6, 10, 11)
RALLY_FRAMES = (3, 6)  # convert_MISSION_ITEM_INT_to_RallyLocation (ArduPilot 4.5/4.6)

# StorageManager.cpp layouts (16 kB and larger boards, SITL): bytes of StorageFence and
# StorageRally per vehicle; AC_PolyFence_loader::max_items = size / 8 (sizeof(Vector2l)),
# AP_Rally::get_rally_max = size / 15 (sizeof(RallyLocation)).
FENCE_STORAGE = {"copter": 48 + 256 + 256, "plane": 160 + 256 + 256}
RALLY_STORAGE = {"copter": 90 + 300 + 300, "plane": 150 + 300 + 300}
RALLY_LOCATION_SIZE = 15


def store_path(path, kind):
    """Where ``--store FILE`` keeps ``kind`` ("fence", "rally"): FILE without ".json", then
    ".fence.json" / ".rally.json"; None without a store."""
    if not path:
        return None
    base = path[:-5] if path.endswith(".json") else path
    return "%s.%s.json" % (base, kind)


def _check_latlng(x, y):
    return abs(x) <= 900000000 and abs(y) <= 1800000000


def fence_item(item):
    """(result, stored item) of MissionItemProtocol_Fence::convert_MISSION_ITEM_INT_to_
    AC_PolyFenceItem: the frame, a finite param1, a vertex count 0..255, a known command."""
    if item["frame"] not in FENCE_FRAMES:
        return UNSUPPORTED_FRAME, None
    p1 = item["param1"]
    if not math.isfinite(p1):
        return INVALID_PARAM1, None
    command = item["command"]
    if command in POLYGONS:
        if p1 < 0 or p1 > 255:
            return INVALID_PARAM1, None
        p1 = float(int(p1))  # static_cast<uint8_t>
    elif command in CIRCLES:
        p1 = ms.f32(p1)  # AC_PolyFenceItem::radius is a float, stored as one
    elif command == FENCE_RETURN_POINT:
        p1 = 0.0
    else:
        return UNSUPPORTED, None
    # get_item_as_mission_item: a designated initializer, so everything else reads back 0
    return ACCEPTED, {"seq": int(item["seq"]), "frame": 0, "command": command, "current": 0,
                      "autocontinue": 0, "param1": p1, "param2": 0.0, "param3": 0.0,
                      "param4": 0.0, "x": int(item["x"]), "y": int(item["y"]), "z": 0.0,
                      "mission_type": MISSION_TYPE_FENCE}


def validate_fence(items):
    """AC_PolyFence_loader::validate_fence: None, or the STATUSTEXT it fails with."""
    expecting, left, orig = None, 0, 0
    seen_return = False
    for it in items:
        command = it["command"]
        if command in POLYGONS:
            count = int(it["param1"])
            if count < 3:
                return "Invalid vertex count (%u)" % count
            if left == 0:
                left, orig, expecting = count, count, command
            elif command != expecting:
                return "Received incorrect vertex type (want=%u got=%u)" % (
                    POLY_TYPE[expecting], POLY_TYPE[command])
            elif count != orig:
                return "Unexpected vertex count want=%u got=%u" % (orig, count)
            left -= 1
        else:
            if left:
                return "Received incorrect type (want=%u got=%u)" % (
                    POLY_TYPE[expecting], POLY_TYPE[command])
            if command in CIRCLES and not it["param1"] > 0:
                return "Non-positive circle radius"
            if command == FENCE_RETURN_POINT:
                if seen_return:
                    return "Multiple return points"
                seen_return = True
        if not _check_latlng(it["x"], it["y"]):
            return "Bad lat or lon"
    if left:
        return "Incorrect item count"
    return None


def fence_storage_required(items):
    """AC_PolyFence_loader::fence_storage_space_required: bytes the fence takes."""
    size, i = 4, 0  # the format header
    while i < len(items):
        size += 1  # the type byte
        command = items[i]["command"]
        if command in POLYGONS:
            count = int(items[i]["param1"])
            size += 1 + 8 * count
            i += count - 1
        elif command in CIRCLES:
            size += 12
        else:
            size += 8
        i += 1
    return size


class FenceStore:
    """The stored fence (``items``, as read back) and the upload buffer of MissionItemProtocol_Fence."""

    mission_type = MISSION_TYPE_FENCE
    timeout_text = "Fence upload timeout"

    def __init__(self, path=None, vehicle="copter"):
        self.path = path
        self.size = FENCE_STORAGE[vehicle]
        self.max_items = self.size // 8
        self.items = []
        self.pending = []

    def __len__(self):
        return len(self.items)

    def truncate(self, count):
        """MISSION_COUNT: a fresh buffer of ``count`` items; the stored fence is not touched."""
        self.pending = [None] * count

    def check(self, item):
        return fence_item(item)[0]

    def put(self, item):
        result, stored = fence_item(item)
        if result == ACCEPTED:
            self.pending[stored["seq"]] = stored
        return result

    def complete(self):
        """After the last item: write_fence, (result, [(severity, STATUSTEXT)])."""
        return self._write(self.pending)

    def _write(self, items):
        problem = validate_fence(items)
        if problem is not None:
            return ERROR, [(SEVERITY_WARNING, problem), (SEVERITY_WARNING, "Fence validation failed")]
        if fence_storage_required(items) > self.size:
            return ERROR, [(SEVERITY_WARNING, "Fence exceeds storage size")]
        self.items = [dict(it) for it in items]
        self.save()
        return ACCEPTED, []

    def clear(self):
        """MISSION_CLEAR_ALL: write_fence(nullptr, 0)."""
        self._write([])

    def readback(self, seq):
        """The item for ``seq``, or None (MissionItemProtocol_Fence::get_item: INVALID_SEQUENCE)."""
        return dict(self.items[seq]) if seq < len(self.items) else None

    def save(self):
        ms.write_json_atomic(self.path, self.items)


def rally_item(item):
    """(result, stored item) of convert_MISSION_ITEM_INT_to_RallyLocation."""
    if item["command"] != RALLY_POINT:
        return UNSUPPORTED, None
    if item["frame"] not in RALLY_FRAMES:
        return UNSUPPORTED_FRAME, None
    if abs(item["x"]) > 900000000:
        return INVALID_PARAM5_X, None
    if abs(item["y"]) > 1800000000:
        return INVALID_PARAM6_Y, None
    z = item["z"]
    if z < -32768 or z > 32767:  # NaN passes this test in ArduPilot too
        return INVALID_PARAM7, None
    alt = 0 if math.isnan(z) else int(z)  # RallyLocation::alt is an int16_t of metres
    return ACCEPTED, {"seq": int(item["seq"]), "frame": 3, "command": RALLY_POINT, "current": 0,
                      "autocontinue": 0, "param1": 0.0, "param2": 0.0, "param3": 0.0,
                      "param4": 0.0, "x": int(item["x"]), "y": int(item["y"]), "z": float(alt),
                      "mission_type": MISSION_TYPE_RALLY}


class RallyStore:
    """The stored rally points (AP_Rally), written item by item as they arrive."""

    mission_type = MISSION_TYPE_RALLY
    timeout_text = "Rally upload timeout"

    def __init__(self, path=None, vehicle="copter"):
        self.path = path
        self.max_items = min(255, RALLY_STORAGE[vehicle] // RALLY_LOCATION_SIZE)
        self.items = []

    def __len__(self):
        return len(self.items)

    def truncate(self, count):
        """AP_Rally::truncate: only ever shrinks RALLY_TOTAL."""
        if count < len(self.items):
            del self.items[count:]
            self.save()

    def check(self, item):
        return rally_item(item)[0]

    def put(self, item):
        """replace_item / append_item: set_rally_point_with_index or append (ERROR when full)."""
        result, stored = rally_item(item)
        if result != ACCEPTED:
            return result
        seq = stored["seq"]
        if seq < len(self.items):
            self.items[seq] = stored
        elif seq == len(self.items) and seq < self.max_items:
            self.items.append(stored)
        else:
            return ERROR
        self.save()
        return ACCEPTED

    def complete(self):
        return ACCEPTED, []

    def clear(self):
        self.truncate(0)

    def readback(self, seq):
        """get_rally_point_with_index: none past RALLY_TOTAL, and none at lat = lon = 0."""
        if seq >= len(self.items):
            return None
        item = self.items[seq]
        if item["x"] == 0 and item["y"] == 0:
            return None
        return dict(item)

    def save(self):
        ms.write_json_atomic(self.path, self.items)
