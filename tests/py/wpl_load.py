"""Load a .waypoints file with pymavlink's mavwp.MAVWPLoader and print its items as JSON.

Usage: wpl_load.py FILE

For each item: the values mavwp holds after parsing the text (Python floats), and the values a
MISSION_ITEM carries after pymavlink packs and decodes it (the float32 the vehicle would get),
given as IEEE-754 bit patterns so that the Rust test can compare them exactly. NaN is null.
"""
import json
import math
import struct
import sys

from pymavlink import mavutil, mavwp


def plain(v):
    return None if math.isnan(v) else v


def bits(v):
    return struct.unpack("<I", struct.pack("<f", v))[0]


def main():
    loader = mavwp.MAVWPLoader()
    count = loader.load(sys.argv[1])
    mav = mavutil.mavlink.MAVLink(None, srcSystem=255)
    out = []
    for i in range(count):
        w = loader.wp(i)
        wire = mav.decode(bytearray(w.pack(mav)))
        floats = [wire.param1, wire.param2, wire.param3, wire.param4, wire.z]
        out.append({
            "seq": w.seq,
            "current": w.current,
            "frame": w.frame,
            "command": w.command,
            "autocontinue": w.autocontinue,
            "params": [plain(w.param1), plain(w.param2), plain(w.param3), plain(w.param4)],
            "x": w.x,
            "y": w.y,
            "z": plain(w.z),
            "wire_bits": [bits(v) for v in floats],
        })
    json.dump({"count": count, "items": out}, sys.stdout)


if __name__ == "__main__":
    main()
