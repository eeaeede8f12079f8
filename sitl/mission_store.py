"""How an ArduPilot autopilot stores mission items, for the mock vehicle.

ArduPilot (AP_Mission) does not keep the MAVLink item it was sent: it converts it into its own
packed command (``mavlink_int_to_mission_cmd``) and converts that back on readback
(``mission_cmd_to_mavlink_int``).  This module reproduces the parts of that round trip that a
ground station can see:

- frames come back as their plain twins (6 -> 3, 11 -> 10, 5 -> 0; 2 -> 0 for positions),
- commands without a position (RTL, DO_CHANGE_SPEED, ...) come back in frame 0 at 0, 0, 0,
- latitude and longitude are int32 deg * 1e7; a float MISSION_ITEM position is multiplied by
  1e7 in single precision, as ArduPilot does,
- altitude is kept as int32 centimetres (float32 metres * 100, truncated) and read back as
  float32 metres,
- autocontinue reads back as 1, current as 0,
- item 0 reads back as the vehicle's home, whatever was uploaded there,
- params as the build packs them (``ardupilot_params``): an ArduPlane build (``vehicle`` "plane")
  and every other build ("copter") differ only in NAV_WAYPOINT; with ``exact_params`` every
  param is kept as float32 instead (a vehicle that stores what it is sent).

It also validates items the way AP_Mission does before storing them (NaN params, latitude and
longitude ranges, altitude, frames, unknown commands) and writes the store as JSON atomically.
"""

import json
import math
import os
import struct

# MAV_MISSION_RESULT values (common.xml), named here so the module needs no dialect import.
ACCEPTED = 0
ERROR = 1
UNSUPPORTED_FRAME = 2
UNSUPPORTED = 3
INVALID = 5
INVALID_PARAM1 = 6
INVALID_PARAM5_X = 10
INVALID_PARAM6_Y = 11
INVALID_PARAM7 = 12

# Commands that AP_Mission stores with a location (AP_Mission::stored_in_location).
POSITIONED = {16, 17, 18, 19, 21, 22, 30, 31, 82, 92, 179, 189, 191, 201, 84, 85, 94}
# Commands AP_Mission accepts that carry no location: their x, y, z read back as 0.
POSITIONLESS = {20, 93, 112, 114, 115, 177, 178, 181, 182, 183, 184, 202, 203, 205, 206, 207,
                208, 210, 211, 212, 213, 214, 215, 218, 222, 223, 3000, 42600}
KNOWN_COMMANDS = POSITIONED | POSITIONLESS
# Commands whose x and y are not a position (MISSION_ITEM passes them through unscaled).
XY_NOT_POSITION = {202, 203, 1000, 42703}

# Frames accepted for a positioned command, mapped to the frame it reads back in.
FRAME_READBACK = {0: 0, 2: 0, 5: 0, 3: 3, 6: 3, 10: 10, 11: 10}

# Which params may be NaN per command (AP_Mission::sanity_check_params): bit i = param i+1.
NAN_ALLOWED = {16: 0b1000, 21: 0b1000, 22: 0b1000, 84: 0b1000, 85: 0b1100}

LOCATION_ALT_MAX_M = 83000  # ArduPilot's Location limit: |alt| must stay below this.

HOME_COMMAND = 16  # NAV_WAYPOINT, the command ArduPilot reports for item 0


def f32(value):
    """Round a Python float to IEEE single precision, as a float field on the wire is."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


def c_int(value, lo, hi):
    """Convert like a C float-to-integer cast (truncation toward zero), clamped to [lo, hi]."""
    if math.isnan(value):
        return 0
    return max(lo, min(hi, int(value)))


def mission_item_to_int(x, y, command):
    """Turn a float MISSION_ITEM position into ArduPilot's int32 deg*1e7 (single precision).

    Returns (result, x_int, y_int); result is a MAV_MISSION_RESULT, ACCEPTED when the latitude
    and longitude are in range (AP_Mission::convert_MISSION_ITEM_to_MISSION_ITEM_INT).
    """
    if command in XY_NOT_POSITION:
        return ACCEPTED, c_int(x, -2**31, 2**31 - 1), c_int(y, -2**31, 2**31 - 1)
    if not (abs(x) <= 90.0):  # also catches NaN
        return INVALID_PARAM5_X, 0, 0
    if not (abs(y) <= 180.0):
        return INVALID_PARAM6_Y, 0, 0
    xi = c_int(f32(f32(x) * f32(1.0e7)), -2**31, 2**31 - 1)
    yi = c_int(f32(f32(y) * f32(1.0e7)), -2**31, 2**31 - 1)
    return ACCEPTED, xi, yi


def int_to_mission_item_xy(x, y, command):
    """The float x, y ArduPilot puts in a MISSION_ITEM it sends for a stored int position."""
    if command in XY_NOT_POSITION:
        return float(x), float(y)
    return f32(x * f32(1.0e-7)), f32(y * f32(1.0e-7))


def check_item(item):
    """Validate an item (dict with MISSION_ITEM_INT fields) as AP_Mission does.

    Returns a MAV_MISSION_RESULT: ACCEPTED, or the error ArduPilot answers the item with.
    """
    command = item["command"]
    if command in (0, 1):
        return INVALID
    if command not in KNOWN_COMMANDS:
        return UNSUPPORTED
    nan_ok = NAN_ALLOWED.get(command, 0)
    for i in range(4):
        p = item["param%d" % (i + 1)]
        if math.isinf(p) or (math.isnan(p) and not nan_ok & (1 << i)):
            return INVALID_PARAM1 + i
    if command in POSITIONED:
        if abs(item["x"]) > 900000000:
            return INVALID_PARAM5_X
        if abs(item["y"]) > 1800000000:
            return INVALID_PARAM6_Y
        z = item["z"]
        if math.isnan(z) or abs(z) >= LOCATION_ALT_MAX_M:
            return INVALID_PARAM7
        if item["frame"] not in FRAME_READBACK:
            return UNSUPPORTED_FRAME
    return ACCEPTED


def _param(value):
    """A param as ArduPilot reads it back when it keeps it: float32, NaN stored as 0."""
    return 0.0 if math.isnan(value) else f32(value)


FLT_EPSILON = 1.1920929e-07  # C's FLT_EPSILON, for AP_Math's is_negative()


def _u16(v):
    """C's float-to-uint16_t conversion (truncation); out of range is undefined in C: clamped."""
    return float(c_int(v, 0, 65535))


def ardupilot_params(command, p, plane):
    """Params 1-4 as an ArduPilot build packs and unpacks them; ``plane``: an ArduPlane build.

    AP_Mission::mavlink_int_to_mission_cmd stores each command in a 15-byte record, and
    mission_cmd_to_mavlink_int starts the readback from zeroed params and fills only what was
    stored.  Modelled: the commands a mavplan mission holds (16, 20, 21, 22, 178, 189) and the
    common 17, 19, 177; any other command keeps its params as float32 (NaN as 0).
    """
    if command == 16:  # NAV_WAYPOINT
        if plane:  # acceptance radius and pass-by distance, one byte each; hold and yaw dropped
            return [0.0, min(255.0, _u16(p[1])), min(255.0, _u16(p[2])), 0.0]
        return [_u16(p[0]), 0.0, 0.0, 0.0]  # other builds: only the hold time, whole seconds
    if command == 17:  # LOITER_UNLIM: radius and direction
        r = _u16(abs(p[2])) if not math.isnan(p[2]) else 0.0
        return [0.0, 0.0, -r if p[2] < 0 else r, 0.0]
    if command == 19:  # LOITER_TIME: seconds, direction, xtrack flag
        return [_u16(p[0]), 0.0, -1.0 if p[2] < 0 else 1.0, 1.0 if p[3] > 0 else 0.0]
    if command in (20, 189):  # RTL, DO_LAND_START: nothing (DO_LAND_START keeps its location)
        return [0.0, 0.0, 0.0, 0.0]
    if command == 21:  # NAV_LAND: abort altitude; yaw kept only as the loiter_ccw flag
        return [_u16(p[0]), 0.0, 0.0, -1.0 if p[3] <= -FLT_EPSILON else 1.0]
    if command == 22:  # NAV_TAKEOFF: minimum pitch, whole degrees
        return [_u16(p[0]), 0.0, 0.0, 0.0]
    if command == 177:  # DO_JUMP: target (uint16) and repeat count (int16)
        return [_u16(p[0]), float(c_int(p[1], -32768, 32767)), 0.0, 0.0]
    if command == 178:  # DO_CHANGE_SPEED: type (uint8), speed and throttle (float); no param4
        return [float(c_int(p[0], 0, 255)), _param(p[1]), _param(p[2]), 0.0]
    return [_param(v) for v in p]


def stored_form(item, plane=False, exact_params=False):
    """The item as ArduPilot will read it back (without seq-0 home substitution).

    ``item`` has the MISSION_ITEM_INT fields; ``plane``: an ArduPlane build; ``exact_params``:
    keep params as float32.  The result is a JSON-ready dict.
    """
    command = item["command"]
    params = [item["param%d" % (i + 1)] for i in range(4)]
    if exact_params:
        params = [_param(v) for v in params]
    else:
        params = ardupilot_params(command, params, plane)
    if command in POSITIONED:
        frame = FRAME_READBACK[item["frame"]]
        alt_cm = c_int(f32(f32(item["z"]) * f32(100.0)), -2**31, 2**31 - 1)
        x, y, z = int(item["x"]), int(item["y"]), f32(alt_cm * f32(0.01))
    elif command in XY_NOT_POSITION:
        frame, x, y, z = 0, int(item["x"]), int(item["y"]), _param(item["z"])
    else:
        frame, x, y, z = 0, 0, 0, 0.0
    out = {"seq": int(item["seq"]), "frame": frame, "command": command, "current": 0,
           "autocontinue": 1}
    for i, v in enumerate(params):
        out["param%d" % (i + 1)] = v
    out.update({"x": x, "y": y, "z": z, "mission_type": 0})
    return out


def home_item(home):
    """Item 0 as ArduPilot reads it back: NAV_WAYPOINT at home (lat, lon, alt AMSL), frame 0."""
    lat, lon, alt = home
    return {"seq": 0, "frame": 0, "command": HOME_COMMAND, "current": 0, "autocontinue": 1,
            "param1": 0.0, "param2": 0.0, "param3": 0.0, "param4": 0.0,
            "x": int(round(lat * 1e7)), "y": int(round(lon * 1e7)),
            "z": f32(int(round(alt * 100.0)) * f32(0.01)), "mission_type": 0}


ITEM_KEYS = ("seq", "frame", "command", "current", "autocontinue", "param1", "param2", "param3",
             "param4", "x", "y", "z", "mission_type")


def write_json_atomic(path, data):
    """Write ``data`` as JSON to ``path`` atomically (temporary file, then rename); no path: no-op.

    The rename is what readers need (they never see half a file); no fsync, as nothing
    needs the store to survive a crash, and one per item slowed the mock's answers.
    """
    if not path:
        return
    directory = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(directory, ".%s.%d.tmp" % (os.path.basename(path), os.getpid()))
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


class MissionStore:
    """The vehicle's stored mission: a list of items in stored form, plus its home.

    ``items[k]`` is what ArduPilot would read back for seq k, except item 0, which reads back as
    ``home`` (``readback(0)``).  ``path``, when given, receives the JSON after every change.
    """

    mission_type = 0
    timeout_text = "Mission upload timeout"
    max_items = None  # the mission's limit is --capacity

    def __init__(self, home, path=None, plane=False, exact_params=False):
        self.home = home
        self.path = path
        self.plane = plane
        self.exact_params = exact_params
        self.items = []

    def __len__(self):
        return len(self.items)

    def readback(self, seq):
        """The item ArduPilot sends for seq: home for 0 (even with an empty store)."""
        if seq == 0:
            return home_item(self.home)
        return dict(self.items[seq])

    def truncate(self, count):
        """Drop items at and beyond ``count`` (AP_Mission::truncate, on MISSION_COUNT)."""
        if len(self.items) > count:
            del self.items[count:]
            self.save()

    @staticmethod
    def check(item):
        """AP_Mission's validation of an item (``check_item``)."""
        return check_item(item)

    @staticmethod
    def complete():
        """After the last item: (ACCEPTED, the STATUSTEXT ArduPilot sends)."""
        return ACCEPTED, [(6, "Flight plan received")]

    def clear(self):
        """Empty the mission (MISSION_CLEAR_ALL)."""
        self.items = []
        self.save()

    def put(self, item):
        """Replace (seq < len) or append (seq == len) an accepted item; ERROR beyond the end."""
        seq = item["seq"]
        if seq > len(self.items):
            return ERROR
        stored = stored_form(item, self.plane, self.exact_params)
        if seq == len(self.items):
            self.items.append(stored)
        else:
            self.items[seq] = stored
        self.save()
        return ACCEPTED

    def as_json_list(self):
        """The mission as read back, item 0 as home: what ``--store`` files hold."""
        return [self.readback(k) for k in range(len(self.items))]

    def save(self):
        """Write the JSON store atomically, if a path is set (``write_json_atomic``)."""
        write_json_atomic(self.path, self.as_json_list())

    def load(self, path):
        """Start from a JSON mission (``--preload``); raises ValueError naming file and key."""
        try:
            with open(path, encoding="utf-8") as f:
                data = json.load(f)
        except OSError as e:
            raise ValueError("%s: cannot read preload file: %s" % (path, e.strerror)) from e
        except json.JSONDecodeError as e:
            raise ValueError("%s: not JSON (%s); expected a list of mission items"
                             % (path, e)) from e
        if not isinstance(data, list):
            raise ValueError("%s: expected a JSON list of mission items, got %s"
                             % (path, type(data).__name__))
        items = []
        for k, raw in enumerate(data):
            if not isinstance(raw, dict):
                raise ValueError("%s: item %d is not an object" % (path, k))
            item = {}
            for key in ITEM_KEYS:
                if key not in raw:
                    if key in ("current", "autocontinue", "mission_type"):
                        item[key] = {"autocontinue": 1}.get(key, 0)
                        continue
                    raise ValueError("%s: item %d has no key '%s' (each item needs %s)"
                                     % (path, k, key, ", ".join(ITEM_KEYS)))
                v = raw[key]
                if not isinstance(v, (int, float)) or isinstance(v, bool):
                    raise ValueError("%s: item %d key '%s' must be a number, got %r"
                                     % (path, k, key, v))
                item[key] = v
            if item["seq"] != k:
                raise ValueError("%s: item %d has seq %s; seqs must be 0, 1, 2, ... in order"
                                 % (path, k, item["seq"]))
            unknown = set(raw) - set(ITEM_KEYS)
            if unknown:
                raise ValueError("%s: item %d has unknown key(s) %s"
                                 % (path, k, ", ".join(sorted(unknown))))
            for key in ("seq", "frame", "command", "x", "y", "current", "autocontinue",
                        "mission_type"):
                item[key] = int(item[key])
            for key in ("param1", "param2", "param3", "param4", "z"):
                item[key] = float(item[key])
            if k > 0:
                result = check_item(item)
                if result != ACCEPTED:
                    raise ValueError("%s: item %d would be refused by ArduPilot "
                                     "(MAV_MISSION_RESULT %d)" % (path, k, result))
            items.append(stored_form(item, self.plane, self.exact_params) if k > 0 else dict(item))
        self.items = items
        self.save()
