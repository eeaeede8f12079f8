"""The parameter protocol of the mock vehicle: PARAM_SET, PARAM_REQUEST_READ, PARAM_REQUEST_LIST.

It serves the parameters of flight_params.py (the flight model's, and the fence's and rally
points'), from the same dict the flight model reads, so that a PARAM_SET changes what the
vehicle does.  As ArduPilot's GCS_MAVLINK::handle_param_set (4.5/4.6): an unknown name, or a
NaN or infinite value, gets no answer at all; a known one is set (an integer parameter as
AP_Param::set_float converts it: 0.01 toward the sign added, clamped, truncated) and answered
with PARAM_VALUE holding what was stored.  RALLY_TOTAL reads the rally store's count.
``--drop-param-values N`` loses the first N PARAM_VALUE replies (a lossy link for retries).
"""

import math

import flight_params as fp
import mission_store as ms

PARAM_TYPE_INT8, PARAM_TYPE_REAL32 = 2, 9
INDEX_NONE = 65535  # param_index -1 on the wire


class ParamServer:
    """Answers parameter messages addressed to this vehicle; see the module text."""

    def __init__(self, mav, out, args, fence, rally, log):
        self.mav = mav
        self.out = out
        self.params = args.params  # shared with the flight model
        self.sysid, self.compid = args.sysid, args.compid
        self.rally = rally
        self.fence = fence
        self.log = log
        self.drop_left = args.drop_param_values

    def names(self):
        return sorted(self.params) + ["RALLY_TOTAL"]

    def value(self, name):
        if name == "RALLY_TOTAL":
            return float(len(self.rally))
        return self.params[name]

    def handle(self, msg):
        kind = msg.get_type()
        if kind not in ("PARAM_SET", "PARAM_REQUEST_READ", "PARAM_REQUEST_LIST"):
            return
        if msg.target_system not in (0, self.sysid) or msg.target_component not in (0, self.compid):
            return
        if kind == "PARAM_REQUEST_LIST":
            names = self.names()
            for index, name in enumerate(names):
                self._send(name, index)
            return
        if kind == "PARAM_REQUEST_READ":
            names = self.names()
            if msg.param_index >= 0:
                if msg.param_index >= len(names):
                    return
                self._send(names[msg.param_index], msg.param_index)
                return
            name = msg.param_id
            if name not in names:
                self.log("PARAM_REQUEST_READ %s: no such parameter, no answer" % name)
                return
            self._send(name, INDEX_NONE)
            return
        name, value = msg.param_id, msg.param_value
        if name not in self.params or not math.isfinite(value):
            self.log("PARAM_SET %s=%r: unknown or not finite, no answer" % (name, value))
            return
        if name in fp.INT8_PARAMS:
            value = set_int(value, -128, 127)
        else:
            value = ms.f32(value)  # AP_Float
        self.params[name] = value
        self.log("PARAM_SET %s=%r" % (name, value))
        self._send(name, INDEX_NONE)

    def _send(self, name, index):
        value = self.value(name)
        kind = PARAM_TYPE_INT8 if name in fp.INT8_PARAMS else PARAM_TYPE_REAL32
        if self.drop_left > 0:
            self.drop_left -= 1
            self.log("PARAM_VALUE %s dropped (--drop-param-values)" % name)
            return
        self.out.send(self.mav.param_value_encode(name.encode(), value, kind,
                                                  len(self.names()), index))


def set_int(value, lo, hi):
    """AP_Param::set_float for an integer parameter: add 0.01 toward the value's sign, clamp,
    then the C conversion (truncation)."""
    value += 0.01 if value >= 0 else -0.01
    return float(int(max(lo, min(hi, value))))
