#!/usr/bin/env python3
"""A mock ArduPilot vehicle for the MAVLink mission protocol, with faults on demand.

It speaks MAVLink 2 (ardupilotmega dialect) over one transport, sends HEARTBEAT at 1 Hz as an
ArduCopter quadrotor (``--vehicle plane``: as an ArduPlane fixed wing, storing items as that build
does), and serves mission upload, download and clear the way ArduPilot does (see
mission_server.py and mission_store.py), or with ``--autopilot px4`` by PX4's transfer rules
(download_state.py); ``--give-up`` makes its side of a transfer end early.  Faults (drop,
duplicate, delay, reorder, NACK, capacity, silence, signing) and hostile behaviours (absurd
counts, wrong seqs, wrong mission types, NaN items, an impostor system, floods, garbage bytes) are
injected per packet from a seeded random stream.  As soon as it listens it prints exactly one line, ``READY <transport> 127.0.0.1:<port>``
(``READY pty <path>`` for ``--pty``), on stdout.  Run with ``--help`` for the flags; sitl/README.md describes them all.
"""

import hashlib
import heapq
import itertools
import os
import select
import signal
import sys
import time

os.environ["MAVLINK20"] = "1"  # before pymavlink is imported: MAVLink 2 framing
os.environ["MAVLINK_DIALECT"] = "ardupilotmega"
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from pymavlink.dialects.v20 import ardupilotmega as mavlink  # noqa: E402

import faults  # noqa: E402
import fence_store  # noqa: E402
import flight  # noqa: E402
import mission_server  # noqa: E402
import mission_store  # noqa: E402
import param_server  # noqa: E402
import terrain  # noqa: E402
import terrain_check  # noqa: E402
from mock_args import parse_args  # noqa: E402
from transports import Pty, TcpConnect, TcpListen, UdpListen, UdpSend  # noqa: E402

HEARTBEAT_PERIOD_S = 1.0
SIGNING_EPOCH = 1420070400  # MAVLink signing timestamps count 10 us units from 2015-01-01
IMPOSTOR_SYSID = 2


class Log:
    """Stderr log with seconds since start, active with ``--verbose``."""

    def __init__(self, verbose):
        self.verbose = verbose
        self.t0 = time.monotonic()

    def __call__(self, text):
        if self.verbose:
            sys.stderr.write("[mock %7.3f] %s\n" % (time.monotonic() - self.t0, text))
            sys.stderr.flush()


class Timers:
    """A small timer queue for the single-threaded event loop."""

    def __init__(self):
        self.heap = []
        self.counter = itertools.count()

    def at(self, when, fn):
        """Run ``fn()`` at monotonic time ``when``."""
        heapq.heappush(self.heap, (when, next(self.counter), fn))

    def next_due(self):
        """Monotonic time of the earliest timer, or None."""
        return self.heap[0][0] if self.heap else None

    def run_due(self, now):
        """Run every timer due by ``now`` (timers added meanwhile wait for the next call)."""
        due = []
        while self.heap and self.heap[0][0] <= now:
            due.append(heapq.heappop(self.heap)[2])
        for fn in due:
            fn()


# -- the link: encoding, signing, faults --------------------------------------------------------


def new_mav(sysid, compid, key, sign):
    """A pymavlink MAVLink object; with ``key`` it signs (``sign``) or checks signatures."""
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    mav.robust_parsing = True
    if key is not None:
        mav.signing.secret_key = key
        mav.signing.sign_outgoing = sign
        mav.signing.allow_unsigned_callback = None  # unsigned packets are rejected
        mav.signing.timestamp = signing_now()
    return mav


def signing_now():
    """The current MAVLink signing timestamp (10 us units since 2015-01-01)."""
    return int((max(time.time(), SIGNING_EPOCH) - SIGNING_EPOCH) * 1e5)


class Link:
    """Moves messages between the mission server and the transport, applying the faults."""

    def __init__(self, args, transport, timers, log):
        self.args = args
        self.transport = transport
        self.timers = timers
        self.log = log
        self.key = (hashlib.sha256(args.require_signing.encode("utf-8")).digest()
                    if args.require_signing is not None else None)
        self.encoders = {
            "main": new_mav(args.sysid, args.compid, self.key, True),
            "other": new_mav(IMPOSTOR_SYSID, args.compid, self.key, True),
        }
        self.reset_parser()
        fault_args = dict(drop=args.drop, dup=args.dup, delay_ms=args.delay_ms,
                          jitter_ms=args.jitter_ms, reorder=args.reorder)
        self.faults_out = (faults.PacketFaults(faults.stream(args.seed, "out"), **fault_args)
                           if args.fault_dir in ("out", "both") else None)
        self.faults_in = (faults.PacketFaults(faults.stream(args.seed, "in"), **fault_args)
                          if args.fault_dir in ("in", "both") else None)
        # Heartbeats go out on a timer: their own stream, so that the mission packets' faults
        # stay reproducible from --seed whatever the timing.
        self.faults_heartbeat = (faults.PacketFaults(faults.stream(args.seed, "heartbeat"),
                                                     drop=args.drop)
                                 if args.drop_heartbeats and self.faults_out is not None else None)
        # The flight model's telemetry has a stream of its own too (drop, dup, delay, reorder).
        self.faults_telemetry = (faults.PacketFaults(faults.stream(args.seed, "telemetry"),
                                                     **fault_args)
                                 if args.fault_dir in ("out", "both") else None)
        self.garbage = faults.Garbage(faults.stream(args.seed, "garbage"), args.garbage)
        self.silent = False
        self.held_out = None
        self.held_in = None
        self.handler = None
        self.on_new_peer = None

    def reset_parser(self):
        """Fresh parse state (a new TCP client starts a new byte stream)."""
        self.parser = new_mav(0, 0, self.key, False)

    def go_silent(self, reason=None):
        """Stop sending anything, heartbeats included, for good (``--silent-after``)."""
        if not self.silent:
            self.log("going silent (%s)" % (reason or "--silent-after %d reached"
                                            % self.args.silent_after))
        self.silent = True

    # -- outgoing

    def send(self, msg, source="main", telemetry=False):
        """Queue ``msg`` from the vehicle (or the impostor) through the outgoing faults;
        ``telemetry`` (the flight model's messages) draws from the telemetry stream."""
        if self.silent or not self.transport.has_peer():
            return
        encoder = self.encoders[source]
        if self.key is not None:
            encoder.signing.timestamp = max(encoder.signing.timestamp, signing_now())
        packet = msg.pack(encoder)
        encoder.seq = (encoder.seq + 1) % 256
        kind = msg.get_type()
        if telemetry:
            copies = (self.faults_telemetry.decide() if self.faults_telemetry is not None
                      else [(0.0, False)])
        elif kind.startswith("MISSION_") and self.faults_out is not None:
            copies = self.faults_out.decide()
        elif kind == "HEARTBEAT" and self.faults_heartbeat is not None:
            copies = [] if self.faults_heartbeat.drops() else [(0.0, False)]
        else:
            copies = [(0.0, False)]
        if kind.startswith("MISSION_") or (telemetry and kind != "GLOBAL_POSITION_INT"):
            self.log("-> %s%s%s" % ("[sysid %d] " % IMPOSTOR_SYSID if source == "other" else "",
                                    msg, self._fate(copies)))
        for delay, hold in copies:
            if delay > 0:
                self.timers.at(time.monotonic() + delay,
                               lambda p=packet, h=hold: self._transmit(p, h))
            else:
                self._transmit(packet, hold)

    @staticmethod
    def _fate(copies):
        if not copies:
            return "  [dropped]"
        notes = []
        if len(copies) > 1:
            notes.append("duplicated")
        if copies[0][1]:
            notes.append("held for reorder")
        if copies[0][0] > 0:
            notes.append("delayed %.0f ms" % (copies[0][0] * 1000))
        return "  [%s]" % ", ".join(notes) if notes else ""

    def _transmit(self, packet, hold):
        if self.silent:
            return
        if hold:
            if self.held_out is not None:
                self._write(self.held_out)
            self.held_out = packet
            return
        self._write(packet)
        if self.held_out is not None:
            held, self.held_out = self.held_out, None
            self._write(held)

    def _write(self, packet):
        noise = self.garbage.before(packet)
        if noise is not None:
            self.transport.write(noise)
        self.transport.write(packet)

    # -- incoming

    def receive(self, data):
        """Parse bytes from the transport and deliver good messages through the incoming faults."""
        if not data:
            return
        good = []
        for msg in self.parser.parse_buffer(data) or []:
            if msg.get_type() == "BAD_DATA":
                self.log("<- bad data (%s)" % getattr(msg, "reason", "?"))
                continue
            good.append(msg)
        # The sender becomes the peer before its messages are served, so that the answer to a
        # new sender's first packet (MAVProxy's MISSION_REQUEST_LIST from --cmd, sent before
        # any heartbeat) goes to it, not to the previous peer or nowhere.
        if good and self.transport.accept_peer() and self.on_new_peer is not None:
            self.on_new_peer()
        for msg in good:
            self._deliver(msg)

    def _deliver(self, msg):
        kind = msg.get_type()
        if not kind.startswith("MISSION_") or self.faults_in is None:
            copies = [(0.0, False)]
        else:
            copies = self.faults_in.decide()
        if kind.startswith("MISSION_"):
            self.log("<- %s from %d/%d%s" % (msg, msg.get_srcSystem(), msg.get_srcComponent(),
                                              self._fate(copies)))
        for delay, hold in copies:
            if delay > 0:
                self.timers.at(time.monotonic() + delay, lambda m=msg, h=hold: self._process(m, h))
            else:
                self._process(msg, hold)

    def _process(self, msg, hold):
        if hold:
            if self.held_in is not None:
                self.handler(self.held_in)
            self.held_in = msg
            return
        self.handler(msg)
        if self.held_in is not None:
            held, self.held_in = self.held_in, None
            self.handler(held)


# -- the vehicle ----------------------------------------------------------------------------------


class Vehicle:
    """Ties transport, link, mission server, heartbeats and floods into one event loop."""

    # HEARTBEAT per kind: MAV_TYPE (ArduPlane without a quadplane reports FIXED_WING) and a
    # base_mode for custom_mode 0, the mode each boots in (Copter STABILIZE, Plane MANUAL).
    HEARTBEATS = {
        "copter": dict(type=mavlink.MAV_TYPE_QUADROTOR,
                       base_mode=(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                                  | mavlink.MAV_MODE_FLAG_STABILIZE_ENABLED
                                  | mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED)),
        "plane": dict(type=mavlink.MAV_TYPE_FIXED_WING,
                      base_mode=(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                                 | mavlink.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED)),
    }

    def __init__(self, args):
        self.args = args
        autopilot = (mavlink.MAV_AUTOPILOT_PX4 if args.autopilot == "px4"
                     else mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA)
        self.heartbeat_fields = dict(self.HEARTBEATS[args.vehicle], autopilot=autopilot,
                                     custom_mode=0, system_status=mavlink.MAV_STATE_STANDBY,
                                     mavlink_version=3)
        self.log = Log(args.verbose)
        self.timers = Timers()
        self.running = True
        self.t0 = time.monotonic()
        if args.udp is not None:
            self.transport = UdpListen(args.udp)
        elif args.udp_send is not None:
            self.transport = UdpSend(args.udp_send)
        elif args.tcp is not None:
            self.transport = TcpListen(args.tcp, self._new_client)
        elif args.tcp_connect is not None:
            self.transport = TcpConnect(args.tcp_connect, self._new_client)
        else:
            self.transport = Pty()
        self.link = Link(args, self.transport, self.timers, self.log)
        self.store = mission_store.MissionStore(args.home, args.store, plane=args.vehicle == "plane",
                                                 exact_params=args.exact_params)
        if args.preload:
            self.store.load(args.preload)
        else:
            self.store.save()
        request_s, upload_s, download_s = mission_server.timeouts(
            args.autopilot, args.give_up, args.request_timeout_ms, args.upload_timeout_ms)
        self.timer_note = "re-ask %.0f ms, upload timeout %.0f ms, download %s" % (
            request_s * 1000, upload_s * 1000,
            "stateless" if download_s is None else "closes after %.0f ms" % (download_s * 1000))
        options = mission_server.Options(
            sysid=args.sysid, compid=args.compid, legacy_requests=args.legacy_requests,
            request_timeout_s=request_s, upload_timeout_s=upload_s,
            download_timeout_s=download_s, autopilot=args.autopilot, capacity=args.capacity,
            nacks=dict((seq, code) for code, seq in args.nack), dup_last_ack=args.dup_last_ack,
            silent_after=args.silent_after, hostile_count=args.hostile_count,
            bad_seq=args.bad_seq, wrong_mission_type=args.wrong_mission_type,
            nan_items=args.nan_items, other_sysid=args.other_sysid)
        mission = mission_server.MissionServer(self.link.encoders["main"], self.store,
                                               self.link, options, self.log,
                                               on_silent=self.link.go_silent)
        # Fence and rally: their own stores and transfer states; the faults and hostile
        # behaviours of the options act on the mission type only.
        self.fence = fence_store.FenceStore(fence_store.store_path(args.store, "fence"),
                                            args.vehicle)
        self.rally = fence_store.RallyStore(fence_store.store_path(args.store, "rally"),
                                            args.vehicle)
        plain = dict(sysid=args.sysid, compid=args.compid, legacy_requests=args.legacy_requests,
                     request_timeout_s=request_s, upload_timeout_s=upload_s,
                     dup_last_ack=args.dup_last_ack)
        others = [mission_server.MissionServer(self.link.encoders["main"], store, self.link,
                                               mission_server.Options(**plain), self.log)
                  for store in (self.fence, self.rally)]
        for store in (self.fence, self.rally):
            store.save()
        self.server = mission_server.Protocols([mission] + others)
        self.params = param_server.ParamServer(self.link.encoders["main"], self.link,
                                               args, self.fence, self.rally, self.log)
        self.terrain_check = None
        self.flight = self._new_flight(args) if args.fly else None
        self.link.handler = self._handle
        self.link.on_new_peer = self._send_heartbeats  # greet a new UDP client at once
        if args.silent_after == 0:
            self.link.go_silent()  # a vehicle that never says anything
        self.flood_index = 0
        self.timers.at(time.monotonic(), self._heartbeat)
        if args.flood:
            self.timers.at(time.monotonic() + 1.0 / args.flood, self._flood)

    def _new_flight(self, args):
        """The flight model (``--fly``), its telemetry sent through the telemetry faults."""
        link = self.link

        class Telemetry:
            def send(self, msg):
                link.send(msg, telemetry=True)

        try:
            dem = terrain_check.AscDem(args.terrain_dem) if args.terrain_dem else None
        except OSError as e:
            raise ValueError("--terrain-dem: %s" % e) from None
        if dem is not None or args.terrain_log is not None:
            self.terrain_check = terrain_check.Check(dem, args.terrain_log, self.log)
            self.terrain_check.write(force=True)
        # Always there with --fly: it stays silent until --terrain-request or a terrain mission.
        client = terrain.Terrain(self.link.encoders["main"], Telemetry(), args.terrain_spacing,
                                 always=args.terrain_request, check=self.terrain_check,
                                 log=self.log)
        options = flight.Options(vehicle=args.vehicle, params=args.params,
                                 ekf_delay_s=args.ekf_delay, refuse_arm=args.refuse_arm,
                                 operator_arm_s=args.operator_arm,
                                 operator_mode=args.operator_mode,
                                 silent_at_item=args.silent_at_item, terrain=client)
        return flight.Flight(self.link.encoders["main"], self.store, args.home, Telemetry(),
                             options, self.log, on_silent=self.link.go_silent,
                             on_state_change=self._send_heartbeats,
                             mission_ready=lambda: len(self.store) > 1
                             and not self.server.mission.receiving,
                             fence=self.fence, rally=self.rally)

    def _sim_now(self, now):
        """Simulated flight time: --speedup times the wall time since the start."""
        return (now - self.t0) * self.args.speedup

    def _handle(self, msg):
        now = time.monotonic()
        if self.flight is not None:
            # the world catches up first, so replies follow every earlier position report
            self.flight.advance(self._sim_now(now))
            self.flight.handle(msg, self.args.sysid, self.args.compid)
        self.server.handle(msg, now)
        self.params.handle(msg)

    def _new_client(self):
        self.log("TCP client connected")
        self.link.reset_parser()
        self._send_heartbeats()

    def _heartbeat(self):
        self._send_heartbeats()
        self.timers.at(time.monotonic() + HEARTBEAT_PERIOD_S, self._heartbeat)

    def _send_heartbeats(self):
        mav = self.link.encoders["main"]
        if self.flight is not None:
            state = self.flight.heartbeat()
            self.heartbeat_fields.update(
                custom_mode=state["custom_mode"], system_status=state["system_status"],
                base_mode=self.HEARTBEATS[self.args.vehicle]["base_mode"]
                | state["base_mode_flags"])
        self.link.send(mav.heartbeat_encode(**self.heartbeat_fields))
        if self.args.other_sysid:
            self.link.send(mav.heartbeat_encode(**self.heartbeat_fields), "other")

    def _flood(self):
        """Send one unrelated message; ``--flood N`` schedules N a second."""
        mav = self.link.encoders["main"]
        ms = int((time.monotonic() - self.t0) * 1000) & 0xFFFFFFFF
        k = self.flood_index
        self.flood_index += 1
        kind = k % 4
        if kind == 0:
            msg = mav.attitude_encode(ms, 0.01 * (k % 50), -0.02, 1.5, 0.0, 0.0, 0.0)
        elif kind == 1:
            msg = mav.sys_status_encode(0, 0, 0, 250, 12600, 1000, 87, 0, 0, 0, 0, 0, 0)
        elif kind == 2:
            msg = mav.statustext_encode(mavlink.MAV_SEVERITY_INFO, b"mock flood %d" % k)
        else:
            msg = mav.global_position_int_encode(ms, 0, 0, 0, 0, 0, 0, 0, 0)
        self.link.send(msg)
        self.timers.at(time.monotonic() + 1.0 / self.args.flood, self._flood)

    def stop(self, *_):
        """Signal handler: leave the loop and exit cleanly."""
        self.running = False

    def run(self):
        """Announce READY, then serve until a signal, or stdin closing with --exit-on-stdin-eof."""
        sys.stdout.write("READY %s %s\n" % (self.transport.name, self.transport.address))
        sys.stdout.flush()
        self.log("%s %s %d/%d, home %s, %d stored items"
                 % (self.args.autopilot, self.args.vehicle, self.args.sysid, self.args.compid,
                    self.args.home, len(self.store)))
        self.log(self.timer_note)
        stdin = sys.stdin.fileno() if self.args.exit_on_stdin_eof else None
        while self.running:
            now = time.monotonic()
            timeout = 0.05 if self.flight is None else 0.02  # the flight steps >= 50 Hz
            due = self.timers.next_due()
            if due is not None:
                timeout = min(timeout, max(0.0, due - now))
            due = self.server.next_due()
            if due is not None:
                # Its timeouts are strict (>): wake just after the deadline, and a 0 ms
                # --request-timeout-ms re-asks once a millisecond rather than in a busy loop.
                timeout = min(timeout, max(0.001, due - now + 0.0005))
            fds = list(self.transport.fds()) + ([stdin] if stdin is not None else [])
            try:
                readable, _, _ = select.select(fds, [], [], timeout)
            except InterruptedError:
                continue
            for fd in readable:
                if fd == stdin:
                    if not os.read(stdin, 4096):
                        self.log("stdin closed: exiting")
                        self.running = False
                    continue
                self.link.receive(self.transport.readable(fd))
            now = time.monotonic()
            self.timers.run_due(now)
            self.server.tick(now)
            if self.flight is not None:
                self.flight.advance(self._sim_now(now))
            if self.terrain_check is not None:
                self.terrain_check.flush()
        if self.flight is not None and self.terrain_check is not None:
            self.terrain_check.write(force=True)
        self.transport.close()


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        vehicle = Vehicle(args)
    except ValueError as e:
        sys.stderr.write("mock_vehicle: %s\n" % e)
        return 2
    except OSError as e:
        sys.stderr.write("mock_vehicle: cannot open the transport: %s\n" % e)
        return 1
    signal.signal(signal.SIGTERM, vehicle.stop)
    signal.signal(signal.SIGINT, vehicle.stop)
    vehicle.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
