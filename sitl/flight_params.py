"""Vehicle parameters and flight-mode numbers of the mock's flight model (sitl/flight.py).

Names, units and defaults are ArduPilot's (sitl/README.md, "Flight", cites where each comes
from).  ``parse_params`` turns ``--param NAME=VALUE`` flags into a dict of every parameter the
model reads, in ArduPilot's units; an older name (``TRIM_ARSPD_CM``, ``LIM_ROLL_CD``,
``RTL_ALTITUDE``) is converted to the one the model reads.
"""

# ArduCopter Mode::Number (ArduCopter/mode.h): the modes the model knows.
COPTER_MODES = {"STABILIZE": 0, "ACRO": 1, "ALT_HOLD": 2, "AUTO": 3, "GUIDED": 4, "LOITER": 5,
                "RTL": 6, "CIRCLE": 7, "LAND": 9, "POSHOLD": 16, "BRAKE": 17}
# ArduPlane Mode::Number (ArduPlane/mode.h).
PLANE_MODES = {"MANUAL": 0, "CIRCLE": 1, "STABILIZE": 2, "TRAINING": 3, "ACRO": 4, "FBWA": 5,
               "FBWB": 6, "CRUISE": 7, "AUTO": 10, "RTL": 11, "LOITER": 12, "TAKEOFF": 13,
               "GUIDED": 15}

COPTER_PARAMS = {
    "WPNAV_SPEED": 1000.0,     # cm/s, AC_WPNav.cpp WPNAV_WP_SPEED
    "WPNAV_SPEED_UP": 250.0,   # cm/s
    "WPNAV_SPEED_DN": 150.0,   # cm/s
    "WPNAV_ACCEL": 250.0,      # cm/s/s
    "WPNAV_ACCEL_Z": 100.0,    # cm/s/s
    "WPNAV_RADIUS": 200.0,     # cm
    "RTL_ALT": 1500.0,         # cm above home
    "RTL_SPEED": 0.0,          # cm/s, 0 = WPNAV_SPEED
    "RTL_LOIT_TIME": 5000.0,   # ms hovering above home before the descent
    "LAND_SPEED": 50.0,        # cm/s below LAND_ALT_LOW
    "LAND_SPEED_HIGH": 0.0,    # cm/s above LAND_ALT_LOW, 0 = WPNAV_SPEED_DN
    "LAND_ALT_LOW": 1000.0,    # cm
}

PLANE_PARAMS = {
    "WP_RADIUS": 90.0,         # m
    "WP_LOITER_RAD": 60.0,     # m
    "AIRSPEED_CRUISE": 12.0,   # m/s (TRIM_ARSPD_CM, cm/s, before Plane 4.5)
    "ALT_HOLD_RTL": 10000.0,   # cm above home (RTL_ALTITUDE, m, in newer builds)
    "TECS_CLMB_MAX": 5.0,      # m/s
    "TECS_SINK_MAX": 5.0,      # m/s
    "ROLL_LIMIT_DEG": 45.0,    # deg (LIM_ROLL_CD, cdeg, before Plane 4.5)
    "TKOFF_ALT": 50.0,         # m, TAKEOFF mode's altitude
    "NAVL1_PERIOD": 17.0,      # s, the L1 controller's period (AP_L1_Control var_info)
    "NAVL1_DAMPING": 0.75,     # the L1 controller's damping
}

# AC_Fence::var_info and AP_Rally::var_info defaults (ArduCopter / ArduPlane builds).
FENCE_PARAMS = {
    "copter": {"FENCE_ENABLE": 0.0, "FENCE_TYPE": 7.0, "FENCE_ACTION": 1.0,
               "FENCE_ALT_MAX": 100.0, "FENCE_RADIUS": 300.0, "FENCE_MARGIN": 2.0,
               "RALLY_LIMIT_KM": 0.3, "RALLY_INCL_HOME": 1.0},
    "plane": {"FENCE_ENABLE": 0.0, "FENCE_TYPE": 4.0, "FENCE_ACTION": 1.0,
              "FENCE_ALT_MAX": 100.0, "FENCE_RADIUS": 300.0, "FENCE_MARGIN": 2.0,
              "RALLY_LIMIT_KM": 5.0, "RALLY_INCL_HOME": 0.0},
}
# Parameters kept as integers (AP_Int8): PARAM_VALUE says MAV_PARAM_TYPE_INT8 for them; every
# other parameter of the model is reported as a float (MAV_PARAM_TYPE_REAL32).
INT8_PARAMS = ("FENCE_ENABLE", "FENCE_TYPE", "FENCE_ACTION", "RALLY_INCL_HOME", "RALLY_TOTAL")

# Older (or newer) names and how they convert to the name the model reads.
ALIASES = {
    "plane": {"TRIM_ARSPD_CM": ("AIRSPEED_CRUISE", 0.01), "LIM_ROLL_CD": ("ROLL_LIMIT_DEG", 0.01),
              "RTL_ALTITUDE": ("ALT_HOLD_RTL", 100.0)},
    "copter": {},
}


def defaults(vehicle):
    """A fresh dict of the vehicle's parameters at ArduPilot's defaults."""
    params = dict(COPTER_PARAMS if vehicle == "copter" else PLANE_PARAMS)
    params.update(FENCE_PARAMS[vehicle])
    return params


def parse_params(vehicle, assignments):
    """Defaults overridden by ``NAME=VALUE`` strings; ValueError names a bad or unknown one."""
    params = defaults(vehicle)
    aliases = ALIASES[vehicle]
    for text in assignments:
        name, sep, value = text.partition("=")
        name = name.strip().upper()
        try:
            number = float(value)
        except ValueError:
            number = None
        if not sep or number is None or number != number:
            raise ValueError("--param wants NAME=VALUE with a number, e.g. WPNAV_SPEED=500, "
                             "got %r" % text)
        if name in aliases:
            name, scale = aliases[name]
            number *= scale
        if name not in params:
            raise ValueError("--param %s: not a parameter of the %s flight model; known: %s"
                             % (name, vehicle, ", ".join(sorted(list(params) + list(aliases)))))
        params[name] = number
    return params


def modes(vehicle):
    """Mode name -> ArduPilot mode number for the vehicle."""
    return COPTER_MODES if vehicle == "copter" else PLANE_MODES


def mode_number(vehicle, name):
    """ArduPilot's number of mode ``name``; ValueError for a mode the model does not know."""
    table = modes(vehicle)
    if name.upper() not in table:
        raise ValueError("unknown %s mode %r; known: %s" % (vehicle, name, ", ".join(table)))
    return table[name.upper()]


def mode_name(vehicle, number):
    """The name of mode ``number`` (``MODE(n)`` for one the model does not know)."""
    for name, value in modes(vehicle).items():
        if value == number:
            return name
    return "MODE(%d)" % number
