"""The vehicle side of the MAVLink mission protocol, as ArduPilot's MissionItemProtocol runs it.

A state machine fed with decoded messages and clock ticks; it answers through ``out``, an object
with ``send(msg, source="main")`` (source "other" is the impostor of ``other_sysid``).  It knows
nothing of sockets or faults (mock_vehicle.py adds those), so its behaviour is the autopilot's:

Upload (GCS -> vehicle): MISSION_COUNT truncates the stored mission at once, then the vehicle
asks MISSION_REQUEST_INT (or MISSION_REQUEST with ``legacy_requests``) for each seq, re-asks the
current seq every ``request_timeout_s`` and cancels the upload (MISSION_ACK OPERATION_CANCELLED)
when no item arrived for ``upload_timeout_s`` (ArduPilot: 1 s and 8 s).  An item of another seq
gets MISSION_ACK(INVALID_SEQUENCE) and the transfer goes on; an item that fails validation (or a
``nacks`` entry) gets MISSION_ACK(error) and ends the upload, leaving a partial mission.  The last
item gets MISSION_ACK(ACCEPTED); a repeat of it afterwards gets MISSION_ACK(``dup_last_ack``).

Download: MISSION_REQUEST_LIST -> MISSION_COUNT; MISSION_REQUEST_INT(seq) -> MISSION_ITEM_INT,
MISSION_REQUEST(seq) -> MISSION_ITEM (float position); seq 0 is always the home position; a seq
past the end gets MISSION_COUNT(real count) and MISSION_ACK(ERROR).  Clear: MISSION_CLEAR_ALL ->
MISSION_ACK(ACCEPTED).  Only mission_type 0 is served (others: MISSION_ACK(UNSUPPORTED)).

With ``download_timeout_s`` the vehicle keeps a download state (download_state.py): a
MISSION_REQUEST_LIST opens a download, ``download_timeout_s`` without a request closes it, and
requests while it is closed are ignored.  ``autopilot="px4"`` adds PX4's rules
(PX4-Autopilot, src/modules/mavlink/mavlink_mission.cpp): requests served strictly in order,
an unexpected item seq ignored silently, a download always kept (5 s unless told otherwise).

Hostile options (a broken or malicious vehicle; see docs/bad-input.md) change what download
answers: ``hostile_count``, ``bad_seq``, ``wrong_mission_type``, ``nan_items``; ``other_sysid``
makes ``out`` also carry confusing mission traffic from an impostor (source "other").
"""

import download_state as ds
import mission_store as ms

MISSION_REQUEST_TIMEOUT_S = 1.0  # ArduPilot: wp_recv_timeout_ms = 1000 + stream slowdown
MISSION_UPLOAD_TIMEOUT_S = 8.0  # ArduPilot: MissionItemProtocol::upload_timeout_ms = 8000

ACCEPTED = 0
ERROR = 1
UNSUPPORTED = 3
NO_SPACE = 4
INVALID_SEQUENCE = 13
DENIED = 14
OPERATION_CANCELLED = 15

MISSION_TYPE_MISSION = 0
SEVERITY_WARNING = 4
SEVERITY_INFO = 6


class Options:
    """Behaviour switches of the mission server (filled from the command line)."""

    def __init__(self, **kw):
        self.sysid = 1
        self.compid = 1
        self.legacy_requests = False
        self.request_timeout_s = MISSION_REQUEST_TIMEOUT_S
        self.upload_timeout_s = MISSION_UPLOAD_TIMEOUT_S
        self.capacity = None
        self.nacks = {}
        self.dup_last_ack = ACCEPTED
        self.silent_after = None
        self.hostile_count = None
        self.bad_seq = False
        self.wrong_mission_type = False
        self.nan_items = False
        self.other_sysid = False
        self.autopilot = "ardupilot"  # "px4": PX4's download and item-sequence rules
        self.download_timeout_s = None  # a download state closing after this long (None: none)
        for k, v in kw.items():
            if not hasattr(self, k):
                raise TypeError("unknown option %s" % k)
            setattr(self, k, v)


def timeouts(autopilot, give_up=None, request_ms=None, upload_ms=None):
    """(request, upload, download) timeouts in s; download None: no download state.

    ``give_up`` = (N, T ms) decides all three; otherwise the autopilot's own timers, where
    ``request_ms`` and ``upload_ms``, when given, replace the upload ones.
    """
    if give_up is not None:
        n, t = give_up
        return t / 1000.0, n * t / 1000.0, n * t / 1000.0
    if autopilot == "px4":
        request, upload = ds.PX4_RETRY_TIMEOUT_S, ds.PX4_PROTOCOL_TIMEOUT_S
        download = ds.PX4_PROTOCOL_TIMEOUT_S
    else:
        request, upload, download = MISSION_REQUEST_TIMEOUT_S, MISSION_UPLOAD_TIMEOUT_S, None
    if request_ms is not None:
        request = request_ms / 1000.0
    if upload_ms is not None:
        upload = upload_ms / 1000.0
    return request, upload, download


class MissionServer:
    """ArduPilot's mission protocol on one vehicle; see the module text for the behaviour."""

    def __init__(self, mav, store, out, options, log, on_silent=None):
        self.mav = mav  # pymavlink MAVLink object, used only to build messages
        self.store = store  # mission_store.MissionStore, fence_store.FenceStore or RallyStore
        self.mtype = store.mission_type
        self.out = out
        self.opt = options
        self.log = log
        self.on_silent = on_silent
        self.receiving = False
        self.request_i = 0
        self.request_last = 0
        self.dest = (0, 0)
        self.last_receive = 0.0
        self.last_request = 0.0
        self.last_upload = None  # (dest, last seq) of the last completed upload
        self.items_received = 0
        self.px4 = options.autopilot == "px4"
        self.download = None
        timeout = options.download_timeout_s
        if timeout is None and self.px4:
            timeout = ds.PX4_PROTOCOL_TIMEOUT_S  # PX4 always has its download state
        if timeout is not None:
            self.download = ds.DownloadState(timeout, self.px4, log, self._statustext)

    # -- message entry point ------------------------------------------------------------------

    def handle(self, msg, now):
        """Process one decoded message addressed to anyone; ignores those not for us."""
        if not self._for_us(msg):
            return
        handler = {
            "MISSION_COUNT": self._on_count,
            "MISSION_ITEM_INT": self._on_item,
            "MISSION_ITEM": self._on_item,
            "MISSION_REQUEST_LIST": self._on_request_list,
            "MISSION_REQUEST_INT": self._on_request,
            "MISSION_REQUEST": self._on_request,
            "MISSION_CLEAR_ALL": self._on_clear,
            "MISSION_ACK": self._on_gcs_ack,
        }.get(msg.get_type())
        if handler is not None:
            handler(msg, now)

    def tick(self, now):
        """Re-ask the current item, or cancel a stalled upload, as ArduPilot's update() does."""
        if self.download is not None:
            self.download.tick(now)
        if not self.receiving:
            return
        if now - self.last_receive > self.opt.upload_timeout_s:
            self.receiving = False
            self.log("upload timed out waiting for item %d: MISSION_ACK OPERATION_CANCELLED"
                     % self.request_i)
            self._statustext(SEVERITY_WARNING, self.store.timeout_text)
            self._ack_to(self.dest, OPERATION_CANCELLED)
        elif now - self.last_request > self.opt.request_timeout_s:
            self.log("no item %d yet: asking again" % self.request_i)
            self._send_request(now)

    def next_due(self):
        """When tick() has something to do next, or None (so that timers fire on time)."""
        due = [self.download.next_due()] if self.download is not None else []
        if self.receiving:
            due += [self.last_receive + self.opt.upload_timeout_s,
                    self.last_request + self.opt.request_timeout_s]
        due = [d for d in due if d is not None]
        return min(due) if due else None

    # -- upload -------------------------------------------------------------------------------

    def _on_count(self, msg, now):
        sender = self._sender(msg)
        if self.receiving and sender != self.dest:
            self.log("MISSION_COUNT from %d/%d during an upload by %d/%d: DENIED"
                     % (sender + self.dest))
            self._ack(msg, DENIED)
            return
        if self.download is not None and self.download.busy():
            self.log("MISSION_COUNT during a download: MISSION_ACK ERROR (PX4)")
            self._statustext(ds.SEVERITY_CRITICAL, "WPM: IGN MISSION_COUNT: Busy")
            self._ack(msg, ERROR)
            return
        self.receiving = False
        limit = self.opt.capacity if self.mtype == MISSION_TYPE_MISSION else self.store.max_items
        if limit is not None and msg.count > limit:
            self.log("MISSION_COUNT %d > capacity %d: NO_SPACE" % (msg.count, limit))
            self._statustext(SEVERITY_WARNING, "Only %u items are supported" % limit)
            self._ack(msg, NO_SPACE)
            return
        self.store.truncate(msg.count)
        self.last_upload = None
        if msg.count == 0:
            result = ACCEPTED
            if self.mtype != MISSION_TYPE_MISSION:  # transfer_is_complete: the fence is written
                result = self._complete(quiet=True)
            self.log("MISSION_COUNT 0: type %d emptied, MISSION_ACK %d" % (self.mtype, result))
            self._ack(msg, result)
            return
        self.log("MISSION_COUNT %d from %d/%d: store truncated to %d items"
                 % (msg.count, sender[0], sender[1], len(self.store)))
        self.receiving = True
        if self.download is not None:
            self.download.upload_started(sender)
        self.request_i = 0
        self.request_last = msg.count - 1
        self.dest = sender
        self.last_receive = now
        self._send_request(now)

    def _on_item(self, msg, now):
        sender = self._sender(msg)
        self.items_received += 1
        if self.opt.silent_after is not None and self.items_received >= self.opt.silent_after:
            if self.on_silent is not None:
                self.on_silent()
        item = self._item_fields(msg)
        if item is None:
            return
        if not self.receiving:
            if self.last_upload == (sender, msg.seq):
                self.log("repeat of the last item %d: MISSION_ACK %d again"
                         % (msg.seq, self.opt.dup_last_ack))
                self._ack(msg, self.opt.dup_last_ack)
            else:
                self.log("item %d with no upload in progress: MISSION_ACK ERROR" % msg.seq)
                if self.px4:
                    self._statustext(ds.SEVERITY_CRITICAL, "IGN MISSION_ITEM: No transfer")
                self._ack(msg, ERROR)
            return
        if msg.seq != self.request_i and self.px4:
            # PX4 counts it as traffic (its timeout restarts) but neither stores nor answers it.
            self.log("item %d while asking for %d: ignored (PX4)" % (msg.seq, self.request_i))
            self.last_receive = now
            return
        if msg.seq != self.request_i:
            self.log("item %d while asking for %d: MISSION_ACK INVALID_SEQUENCE"
                     % (msg.seq, self.request_i))
            self._ack(msg, INVALID_SEQUENCE)
            return
        if sender != self.dest:
            self._ack(msg, DENIED)
            return
        result = self.opt.nacks.get(msg.seq)
        if result is not None:
            self.log("item %d: injected MISSION_ACK %d, upload ends" % (msg.seq, result))
        else:
            result = self.store.check(item)
            if result == ACCEPTED:
                result = self.store.put(item)
            if result != ACCEPTED:
                self.log("item %d refused: MISSION_ACK %d, upload ends" % (msg.seq, result))
        if result != ACCEPTED:
            self.receiving = False
            self._ack(msg, result)
            return
        self.last_receive = now
        self.request_i += 1
        if self.request_i > self.request_last:
            self.receiving = False
            self.last_upload = (sender, msg.seq)
            result = self._complete()
            self.log("upload complete: %d items, MISSION_ACK %d" % (len(self.store), result))
            self._ack(msg, result)
            return
        self._send_request(now)

    def _complete(self, quiet=False):
        """MissionItemProtocol::complete: the store's verdict on the whole list and its texts
        (``quiet``: a count of 0, where the mission sends none)."""
        result, texts = self.store.complete()
        for severity, text in texts:
            if not quiet or result != ACCEPTED:
                self._statustext(severity, text)
        return result

    def _item_fields(self, msg):
        """MISSION_ITEM_INT fields of an item; converts a float MISSION_ITEM as ArduPilot does."""
        item = {k: getattr(msg, k) for k in ("seq", "frame", "command", "current", "autocontinue",
                                              "param1", "param2", "param3", "param4", "z")}
        if msg.get_type() == "MISSION_ITEM":
            result, x, y = ms.mission_item_to_int(msg.x, msg.y, msg.command)
            if result != ACCEPTED:
                self.log("MISSION_ITEM %d has an invalid position: MISSION_ACK %d"
                         % (msg.seq, result))
                self._ack(msg, result)
                return None
            item["x"], item["y"] = x, y
        else:
            item["x"], item["y"] = msg.x, msg.y
        return item

    def _send_request(self, now):
        self.last_request = now
        seq, (sysid, compid) = self.request_i, self.dest
        if self.opt.legacy_requests:
            msg = self.mav.mission_request_encode(sysid, compid, seq, self.mtype)
        else:
            msg = self.mav.mission_request_int_encode(sysid, compid, seq, self.mtype)
        self._impostor_request()
        self.out.send(msg)

    # -- download and clear -------------------------------------------------------------------

    def _on_request_list(self, msg, now):
        if self.receiving and not self.px4:
            self._ack(msg, DENIED)
            return
        count = len(self.store) if self.opt.hostile_count is None else self.opt.hostile_count
        sysid, compid = self._sender(msg)
        if self.download is not None and not self.download.list_requested(
                (sysid, compid), count, now, self.receiving):
            return
        self.log("MISSION_REQUEST_LIST: MISSION_COUNT %d" % count)
        reply = self.mav.mission_count_encode(sysid, compid, count, self.mtype)
        if self.opt.other_sysid:
            self.out.send(self.mav.mission_count_encode(sysid, compid, count + 3, 0), "other")
        self.out.send(reply)

    def _on_request(self, msg, now):
        legacy = msg.get_type() == "MISSION_REQUEST"
        if self.download is not None:
            verdict = self.download.request(self._sender(msg), msg.seq, now, self.receiving)
            if verdict == ds.IGNORE:
                return
            if verdict == ds.REFUSE:
                self._ack(msg, ERROR)
                self._statustext(ds.SEVERITY_CRITICAL, ds.UNEXPECTED)
                return
        # ArduPilot refuses MISSION_REQUEST_INT during an upload, but not MISSION_REQUEST.
        if self.receiving and not legacy:
            self._ack(msg, DENIED)
            return
        seq = msg.seq
        if self.mtype != MISSION_TYPE_MISSION:
            item = self.store.readback(seq)
            if item is None:  # get_item: INVALID_SEQUENCE, with a count to educate the GCS
                sysid, compid = self._sender(msg)
                self.out.send(self.mav.mission_count_encode(sysid, compid, len(self.store),
                                                            self.mtype))
                self._ack(msg, INVALID_SEQUENCE)
                return
        elif seq != 0 and seq >= len(self.store):
            if self.opt.hostile_count is not None and seq < self.opt.hostile_count:
                item = self._fabricated_item(seq)
            else:
                self.log("request for item %d of %d: MISSION_COUNT and MISSION_ACK ERROR"
                         % (seq, len(self.store)))
                sysid, compid = self._sender(msg)
                self.out.send(self.mav.mission_count_encode(sysid, compid, len(self.store), 0))
                self._ack(msg, ERROR)
                return
        else:
            item = self.store.readback(seq)
        self._send_item(msg, item, legacy)

    def _send_item(self, request, item, legacy):
        sysid, compid = self._sender(request)
        item = dict(item)
        if self.opt.bad_seq:
            item["seq"] = request.seq + 1
        if self.opt.wrong_mission_type:
            item["mission_type"] = 1
        self.log("request %d: sending item seq %d command %d%s"
                 % (request.seq, item["seq"], item["command"],
                    " as MISSION_ITEM" if legacy or self.opt.nan_items else ""))
        if self.opt.other_sysid:
            fake = dict(item, x=item["x"] + 1000000, y=item["y"] - 1000000, z=item["z"] + 100.0)
            self.out.send(self._item_msg(sysid, compid, fake, legacy), "other")
        self.out.send(self._item_msg(sysid, compid, item, legacy))

    def _item_msg(self, sysid, compid, item, legacy):
        p = (item["param1"], item["param2"], item["param3"], item["param4"])
        head = (sysid, compid, item["seq"], item["frame"], item["command"], item["current"],
                item["autocontinue"]) + p
        if self.opt.nan_items:
            nan = float("nan")
            return self.mav.mission_item_encode(*head, nan, nan, nan, item["mission_type"])
        if legacy:
            x, y = ms.int_to_mission_item_xy(item["x"], item["y"], item["command"])
            return self.mav.mission_item_encode(*head, x, y, item["z"], item["mission_type"])
        return self.mav.mission_item_int_encode(*head, item["x"], item["y"], item["z"],
                                                item["mission_type"])

    def _fabricated_item(self, seq):
        """An item the hostile vehicle invents for a seq beyond its real mission."""
        base = self.store.readback(0)
        return dict(base, seq=seq, frame=3, command=16, x=base["x"] + 1000 * seq,
                    y=base["y"] + 1000 * seq, z=ms.f32(20.0 + seq % 100))

    def _on_clear(self, msg, now):
        if self.receiving:
            self._ack(msg, ERROR)
            return
        if self.download is not None and self.download.busy():
            self.log("MISSION_CLEAR_ALL during a download: ignored (PX4)")
            self._statustext(ds.SEVERITY_CRITICAL, "WPM: IGN CLEAR CMD: Busy")
            return
        self.store.clear()
        self.last_upload = None
        self.log("MISSION_CLEAR_ALL: type %d emptied" % self.mtype)
        self._ack(msg, ACCEPTED)

    def _on_gcs_ack(self, msg, now):
        self.log("GCS MISSION_ACK type %d" % msg.type)
        if self.download is not None:
            self.download.gcs_ack(self._sender(msg))

    # -- helpers ------------------------------------------------------------------------------

    def _for_us(self, msg):
        ts = getattr(msg, "target_system", None)
        if ts is None:
            return True
        if ts not in (0, self.opt.sysid):
            return False
        tc = getattr(msg, "target_component", 0)
        return tc in (0, self.opt.compid)

    @staticmethod
    def _sender(msg):
        return (msg.get_srcSystem(), msg.get_srcComponent())

    def _ack(self, msg, result, mission_type=None):
        self._ack_to(self._sender(msg), result, mission_type)

    def _ack_to(self, dest, result, mission_type=None):
        mission_type = self.mtype if mission_type is None else mission_type
        if self.opt.other_sysid:
            fake = ERROR if result == ACCEPTED else ACCEPTED
            self.out.send(self.mav.mission_ack_encode(dest[0], dest[1], fake, mission_type),
                          "other")
        self.out.send(self.mav.mission_ack_encode(dest[0], dest[1], result, mission_type))

    def _impostor_request(self):
        if not self.opt.other_sysid:
            return
        sysid, compid = self.dest
        fake_seq = self.request_i + 1
        if self.opt.legacy_requests:
            fake = self.mav.mission_request_encode(sysid, compid, fake_seq, 0)
        else:
            fake = self.mav.mission_request_int_encode(sysid, compid, fake_seq, 0)
        self.out.send(fake, "other")

    def _statustext(self, severity, text):
        self.out.send(self.mav.statustext_encode(severity, text.encode()))


ROUTED = ("MISSION_COUNT", "MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_REQUEST_LIST",
          "MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_CLEAR_ALL", "MISSION_ACK")


class Protocols:
    """ArduPilot's three MissionItemProtocol objects, one MissionServer per mission type, each
    with its own store and transfer state (GCS::get_prot_for_mission_type).  A message of any
    other mission_type — MAV_MISSION_TYPE_ALL (255) included — gets MISSION_ACK(UNSUPPORTED)
    with that type (GCS_MAVLINK::handle_mission_*)."""

    def __init__(self, servers):
        self.servers = {s.mtype: s for s in servers}
        self.mission = self.servers[MISSION_TYPE_MISSION]

    def handle(self, msg, now):
        """Route one decoded message to its type's server."""
        if msg.get_type() not in ROUTED or not self.mission._for_us(msg):
            return
        server = self.servers.get(getattr(msg, "mission_type", MISSION_TYPE_MISSION))
        if server is not None:
            server.handle(msg, now)
        elif msg.get_type() != "MISSION_ACK":
            self.mission._ack(msg, UNSUPPORTED, msg.mission_type)

    def tick(self, now):
        for server in self.servers.values():
            server.tick(now)

    def next_due(self):
        due = [s.next_due() for s in self.servers.values()]
        due = [d for d in due if d is not None]
        return min(due) if due else None
