"""The mock vehicle's command line: every flag of mock_vehicle.py and its checks (sitl/README.md
describes them all)."""

import argparse
import os
import sys

os.environ["MAVLINK20"] = "1"  # before pymavlink is imported: MAVLink 2 framing
os.environ["MAVLINK_DIALECT"] = "ardupilotmega"

from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

import flight_params  # noqa: E402

DESCRIPTION = "A mock ArduPilot vehicle for the MAVLink mission protocol, with faults on demand."

RESULT_NAMES = {e.name: v for v, e in mavlink.enums["MAV_MISSION_RESULT"].items()
                if e.name != "MAV_MISSION_RESULT_ENUM_END"}


def mission_result(text):
    """A MAV_MISSION_RESULT given as a number or a name (with or without MAV_MISSION_)."""
    text = text.strip()
    if text.isdigit():
        value = int(text)
        if value not in RESULT_NAMES.values():
            raise argparse.ArgumentTypeError("%s is not a MAV_MISSION_RESULT (0..15)" % text)
        return value
    name = text.upper()
    if not name.startswith("MAV_MISSION_"):
        name = "MAV_MISSION_" + name
    if name not in RESULT_NAMES:
        raise argparse.ArgumentTypeError(
            "unknown MAV_MISSION_RESULT %r; use a number or one of %s"
            % (text, ", ".join(sorted(RESULT_NAMES))))
    return RESULT_NAMES[name]


def nack_rule(text):
    """``CODE@SEQ`` -> (code, seq)."""
    code, sep, seq = text.rpartition("@")
    if not sep or not seq.strip().isdigit():
        raise argparse.ArgumentTypeError(
            "--nack wants CODE@SEQ, e.g. MAV_MISSION_NO_SPACE@3, got %r" % text)
    return mission_result(code), int(seq)


def probability(text):
    value = float(text)
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError("a probability must be within 0..1, got %s" % text)
    return value


def port(text):
    value = int(text)
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(
            "a port must be within 0..65535 (0: pick a free one), got %s" % text)
    return value


def non_negative(text):
    value = float(text)
    if value < 0:
        raise argparse.ArgumentTypeError("must not be negative, got %s" % text)
    return value


def count(text):
    value = int(text)
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError("must be within 0..65535, got %s" % text)
    return value


def give_up(text):
    """``NxT`` -> (N, T ms): re-ask every T ms, give a transfer up after N x T ms."""
    n, sep, t = text.lower().partition("x")
    try:
        n, t = int(n), float(t)
    except ValueError:
        n = t = None
    if not sep or n is None or n < 1 or not 0 < t < 1e9:
        raise argparse.ArgumentTypeError(
            "--give-up wants NxT, N >= 1 tries and T > 0 ms, e.g. 5x500, got %r" % text)
    return (n, t)


def home(text):
    parts = text.split(",")
    try:
        lat, lon, alt = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            "--home wants LAT,LON,ALT in degrees and metres AMSL, got %r" % text) from None
    if not (abs(lat) <= 90 and abs(lon) <= 180):
        raise argparse.ArgumentTypeError("--home latitude/longitude out of range: %r" % text)
    return (lat, lon, alt)


def speedup(text):
    value = float(text)
    if not 1.0 <= value < 1e6:
        raise argparse.ArgumentTypeError("--speedup must be at least 1, got %s" % text)
    return value


def operator_mode(text):
    """``SEQ:MODE:SECONDS`` -> (seq, mode name, seconds)."""
    parts = text.split(":")
    try:
        seq, mode, seconds = int(parts[0]), parts[1].upper(), float(parts[2])
    except (ValueError, IndexError):
        seq = mode = seconds = None
    if len(parts) != 3 or seq is None or seq < 0 or not mode or not 0 <= seconds < 1e9:
        raise argparse.ArgumentTypeError(
            "--operator-mode wants SEQ:MODE:SECONDS, e.g. 3:LOITER:20, got %r" % text)
    return (seq, mode, seconds)


# Flight flags and their defaults: any of them changed needs --fly.
FLIGHT_DEFAULTS = {"speedup": 1.0, "ekf-delay": 5.0, "param": [], "refuse-arm": None,
                   "operator-arm": None, "operator-mode": None, "silent-at-item": None,
                   "terrain-request": False, "terrain-spacing": 100, "terrain-dem": None,
                   "terrain-log": None}


def terrain_spacing(text):
    value = int(text)
    if not 1 <= value <= 32767:  # TERRAIN_SPACING is an AP_Int16 of metres
        raise argparse.ArgumentTypeError("--terrain-spacing must be within 1..32767 m, got %s"
                                         % text)
    return value


def parse_args(argv):
    p = argparse.ArgumentParser(description=DESCRIPTION,
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    t = p.add_mutually_exclusive_group(required=True)
    t.add_argument("--udp", type=port, metavar="PORT",
                   help="listen on 127.0.0.1:PORT, reply to the latest sender (client: udpout)")
    t.add_argument("--udp-send", type=port, metavar="PORT",
                   help="send to 127.0.0.1:PORT like SITL to 14550 (client: udpin)")
    t.add_argument("--tcp", type=port, metavar="PORT",
                   help="listen on 127.0.0.1:PORT, one client at a time (client: tcpout)")
    t.add_argument("--tcp-connect", type=port, metavar="PORT",
                   help="connect to 127.0.0.1:PORT, retrying until it listens (client: tcpin)")
    t.add_argument("--pty", action="store_true",
                   help="a pseudo-terminal as a serial line; READY shows its path (client: serial)")
    v = p.add_argument_group("vehicle")
    v.add_argument("--sysid", type=int, default=1)
    v.add_argument("--compid", type=int, default=1)
    v.add_argument("--home", type=home, default=(0.0, 0.0, 0.0), metavar="LAT,LON,ALT",
                   help="home that item 0 reads back as (0,0,0: SITL before home is set)")
    v.add_argument("--store", metavar="FILE", help="write the mission as JSON after every change")
    v.add_argument("--preload", metavar="FILE", help="start with this JSON mission")
    v.add_argument("--legacy-requests", action="store_true",
                   help="ask for items with MISSION_REQUEST instead of MISSION_REQUEST_INT")
    v.add_argument("--autopilot", choices=("ardupilot", "px4"), default="ardupilot",
                   help="HEARTBEAT autopilot (ARDUPILOTMEGA or PX4) and whose transfer rules: "
                        "px4 keeps a download state, serves requests strictly in order (another "
                        "seq ends the download with MISSION_ACK ERROR), ignores an upload item "
                        "of an unexpected seq, and times out after 5 s, re-asking every 250 ms")
    v.add_argument("--request-timeout-ms", type=non_negative, metavar="N",
                   help="re-ask the current upload item after N ms; unset: the autopilot's "
                        "(ArduPilot 1000, PX4 250)")
    v.add_argument("--upload-timeout-ms", type=non_negative, metavar="N",
                   help="cancel an upload when no item came for N ms; unset: the autopilot's "
                        "(ArduPilot 8000, PX4 5000)")
    v.add_argument("--give-up", type=give_up, metavar="NxT",
                   help="a vehicle whose side of a transfer ends early: re-ask an upload item "
                        "every T ms and cancel the upload after N*T ms without one; keep a "
                        "download state that closes after N*T ms without a request (requests "
                        "while closed are ignored). Overrides --request-timeout-ms and "
                        "--upload-timeout-ms")
    v.add_argument("--dup-last-ack", type=mission_result, default=0, metavar="CODE",
                   help="answer to a repeat of the last item after the upload ended "
                        "(real ArduPilot: MAV_MISSION_ERROR)")
    v.add_argument("--vehicle", choices=("copter", "plane"), default="copter",
                   help="HEARTBEAT MAV_TYPE (QUADROTOR or FIXED_WING) and the build whose "
                        "storage rules the mission follows")
    v.add_argument("--exact-params", action="store_true",
                   help="keep every param as float32 instead of as ArduPilot packs it")
    f = p.add_argument_group("faults")
    f.add_argument("--fault-dir", choices=("in", "out", "both"), default="both")
    f.add_argument("--drop", type=probability, default=0.0, metavar="P")
    f.add_argument("--dup", type=probability, default=0.0, metavar="P")
    f.add_argument("--delay-ms", type=non_negative, default=0.0, metavar="N")
    f.add_argument("--jitter-ms", type=non_negative, default=0.0, metavar="N")
    f.add_argument("--reorder", type=probability, default=0.0, metavar="P")
    f.add_argument("--drop-heartbeats", action="store_true", help="let --drop hit heartbeats too")
    f.add_argument("--nack", type=nack_rule, action="append", default=[], metavar="CODE@SEQ",
                   help="answer item SEQ with MISSION_ACK(CODE) and end the upload (repeatable)")
    f.add_argument("--capacity", type=count, metavar="N",
                   help="MISSION_COUNT above N gets MISSION_ACK(NO_SPACE)")
    f.add_argument("--drop-param-values", type=count, default=0, metavar="N",
                   help="lose the first N PARAM_VALUE replies (to PARAM_SET, PARAM_REQUEST_READ "
                        "or PARAM_REQUEST_LIST)")
    f.add_argument("--silent-after", type=count, metavar="N",
                   help="send nothing at all once N mission items were received")
    f.add_argument("--require-signing", metavar="PASSPHRASE",
                   help="MAVLink 2 signing, key SHA-256(PASSPHRASE); unsigned input is dropped")
    f.add_argument("--seed", default="0", metavar="S", help="seed of every random decision")
    h = p.add_argument_group("hostile vehicle")
    h.add_argument("--hostile-count", type=count, metavar="N",
                   help="answer MISSION_REQUEST_LIST with MISSION_COUNT N")
    h.add_argument("--bad-seq", action="store_true",
                   help="download: answer request k with the item numbered k+1")
    h.add_argument("--wrong-mission-type", action="store_true",
                   help="download: items carry mission_type 1")
    h.add_argument("--nan-items", action="store_true",
                   help="download: MISSION_ITEM with NaN x, y, z")
    h.add_argument("--other-sysid", action="store_true",
                   help="sysid 2 also sends heartbeats and misleading mission traffic")
    h.add_argument("--flood", type=non_negative, default=0.0, metavar="N",
                   help="N unrelated messages a second")
    h.add_argument("--garbage", type=probability, default=0.0, metavar="P",
                   help="random bytes or cut frames before an outgoing packet")
    g = p.add_argument_group("flight (sitl/flight.py; all need --fly)")
    g.add_argument("--fly", action="store_true",
                   help="a kinematic flight model: arm, fly the mission, send telemetry")
    g.add_argument("--speedup", type=speedup, default=1.0, metavar="N",
                   help="simulated flight time runs N times wall time (N >= 1)")
    g.add_argument("--ekf-delay", type=non_negative, default=5.0, metavar="S",
                   help="simulated seconds before a position estimate exists (arming refused)")
    g.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a vehicle parameter, ArduPilot's name and units (repeatable)")
    g.add_argument("--refuse-arm", metavar="TEXT",
                   help="refuse every ARM with COMMAND_ACK FAILED and STATUSTEXT 'Arm: TEXT'")
    g.add_argument("--operator-arm", type=non_negative, metavar="S",
                   help="S simulated seconds after a mission is stored and the position estimate "
                        "exists, arm and start the mission as a pilot would")
    g.add_argument("--operator-mode", type=operator_mode, metavar="SEQ:MODE:SECONDS",
                   help="when item SEQ is reached switch to MODE for SECONDS, then back to AUTO")
    g.add_argument("--silent-at-item", type=count, metavar="SEQ",
                   help="when item SEQ is reached, send nothing ever again")
    g.add_argument("--terrain-request", action="store_true",
                   help="ask the ground station for terrain as AP_Terrain does, whatever the "
                        "mission (without it: only once a mission has a terrain-frame item)")
    g.add_argument("--terrain-spacing", type=terrain_spacing, default=100, metavar="M",
                   help="TERRAIN_SPACING: metres between grid points")
    g.add_argument("--terrain-dem", metavar="FILE.asc",
                   help="check every served terrain height against this ESRI ASCII grid")
    g.add_argument("--terrain-log", metavar="FILE",
                   help="write a JSON summary of the terrain exchange after every change")
    p.add_argument("--verbose", action="store_true", help="log every mission message to stderr")
    p.add_argument("--exit-on-stdin-eof", action="store_true", help="exit when stdin closes")
    args = p.parse_args(argv)
    for flag in ("sysid", "compid"):
        if not 1 <= getattr(args, flag) <= 255:
            p.error("--%s must be within 1..255" % flag)
    flight_flags = [name for name, default in FLIGHT_DEFAULTS.items()
                    if getattr(args, name.replace("-", "_")) != default]
    if flight_flags and not args.fly:
        p.error("--%s needs --fly" % flight_flags[0])
    if args.fly and args.autopilot == "px4":
        p.error("--fly models ArduPilot only; it cannot be used with --autopilot px4")
    try:
        args.params = flight_params.parse_params(args.vehicle, args.param)
        if args.operator_mode is not None:
            flight_params.mode_number(args.vehicle, args.operator_mode[1])
    except ValueError as e:
        p.error(str(e))
    return args


