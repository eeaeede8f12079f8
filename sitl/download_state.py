"""The vehicle's side of a mission download, for a vehicle that keeps one (PX4, or ``--give-up``).

ArduPilot serves downloads without a state: any MISSION_REQUEST(_INT) is answered at any time.
PX4 (PX4-Autopilot, src/modules/mavlink/mavlink_mission.cpp, ``MavlinkMissionManager``) keeps one:

- ``handle_mission_request_list``: MISSION_REQUEST_LIST enters MAVLINK_WPM_STATE_SENDLIST with
  ``_transfer_seq`` = 0 and the requester as partner; one from another partner while a download
  is open and not yet complete is refused with STATUSTEXT "Mission download request ignored,
  already active"; a complete one (``_transfer_seq == count``) may be restarted by anyone.
- ``send``: a state other than idle with no message received for
  MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT (5 s, mavlink_mission.h) goes idle with STATUSTEXT
  "Operation timeout".
- ``handle_mission_request_both``: in SENDLIST a request for ``_transfer_seq`` (below the count)
  is served and advances it, a request for ``_transfer_seq - 1`` is served again, any other
  ends the download with MISSION_ACK(ERROR) and STATUSTEXT "WPM: REJ. CMD: Req. WP was
  unexpected"; in idle a request is ignored silently; during an upload it gets STATUSTEXT
  "WPM: REJ. CMD: Busy"; from anyone but the partner, "WPM: REJ. CMD: partner id mismatch".
- ``handle_mission_ack``: the partner's MISSION_ACK ends the download (idle).

``in_order=True`` is all of that (``--autopilot px4``).  ``in_order=False`` (``--give-up`` on an
ArduPilot vehicle) keeps only the gate: a REQUEST_LIST opens the download, ``timeout_s`` without
a request (or the GCS's ACK) closes it, and while closed requests are ignored silently; what an
open download serves stays ArduPilot's.
"""

PX4_PROTOCOL_TIMEOUT_S = 5.0  # MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT (mavlink_mission.h)
PX4_RETRY_TIMEOUT_S = 0.25  # MAVLINK_MISSION_RETRY_TIMEOUT_DEFAULT: PX4 re-asks an upload item

SERVE = "serve"  # answer the request as the vehicle answers it
IGNORE = "ignore"  # send nothing (a STATUSTEXT at most)
REFUSE = "refuse"  # MISSION_ACK(ERROR), then STATUSTEXT UNEXPECTED; the download has ended

UNEXPECTED = "WPM: REJ. CMD: Req. WP was unexpected"  # follows the ERROR of a REFUSE

SEVERITY_CRITICAL = 2  # PX4's send_statustext_critical
SEVERITY_INFO = 6


class DownloadState:
    """Open or closed download; ``statustext(severity, text)`` and ``log(text)`` report."""

    def __init__(self, timeout_s, in_order, log, statustext):
        self.timeout_s = timeout_s
        self.in_order = in_order
        self.log = log
        self.statustext = statustext
        self.open = False
        self.partner = None  # PX4's _transfer_partner: the last to open a download or upload
        self.next = 0  # PX4's _transfer_seq: the next seq expected
        self.count = 0
        self.last_receive = 0.0

    def list_requested(self, sender, count, now, uploading):
        """A MISSION_REQUEST_LIST; True when the vehicle answers it with MISSION_COUNT."""
        if self.in_order:
            if uploading:
                self.log("MISSION_REQUEST_LIST during an upload: ignored (PX4)")
                self.statustext(SEVERITY_INFO, "Mission download request ignored, already active")
                return False
            if self.open and self.next < self.count and sender != self.partner:
                self.log("MISSION_REQUEST_LIST from %d/%d during a download by %d/%d: ignored"
                         % (sender + self.partner))
                self.statustext(SEVERITY_INFO, "Mission download request ignored, already active")
                return False
        self.log("download opened (%d items); closes after %.0f ms without a request"
                 % (count, self.timeout_s * 1000))
        self.open = True
        self.partner = sender
        self.next = 0
        self.count = count
        self.last_receive = now
        return True

    def request(self, sender, seq, now, uploading):
        """A MISSION_REQUEST(_INT) for ``seq``: SERVE, IGNORE or REFUSE."""
        if not self.in_order:
            if not self.open:
                self.log("request %d with no download open: ignored" % seq)
                return IGNORE
            self.last_receive = now
            return SERVE
        if sender != self.partner:
            self.log("request %d from %d/%d, not the partner: ignored" % ((seq,) + sender))
            self.statustext(SEVERITY_CRITICAL, "WPM: REJ. CMD: partner id mismatch")
            return IGNORE
        if uploading:
            self.log("request %d during an upload: ignored (PX4)" % seq)
            self.statustext(SEVERITY_CRITICAL, "WPM: REJ. CMD: Busy")
            return IGNORE
        if not self.open:
            self.log("request %d with no download open: ignored" % seq)
            return IGNORE
        self.last_receive = now
        if seq == self.next and self.next < self.count:
            self.next += 1
            return SERVE
        if seq == self.next - 1:
            return SERVE
        self.log("request %d while expecting %d: download ends, MISSION_ACK ERROR"
                 % (seq, self.next))
        self.open = False
        return REFUSE

    def gcs_ack(self, sender):
        """The GCS's MISSION_ACK ends its download."""
        if self.open and (sender == self.partner or not self.in_order):
            self.log("GCS acknowledged the download: closed")
            self.open = False

    def upload_started(self, sender):
        """An upload makes its sender the partner, as PX4's handle_mission_count does."""
        self.partner = sender

    def busy(self):
        """True while a PX4 download is open: MISSION_COUNT and MISSION_CLEAR_ALL are refused."""
        return self.in_order and self.open

    def next_due(self):
        """When tick() has something to do, or None."""
        return self.last_receive + self.timeout_s if self.open else None

    def tick(self, now):
        """Close an open download that heard nothing for ``timeout_s``."""
        if self.open and now - self.last_receive > self.timeout_s:
            self.open = False
            self.log("no download message for %.0f ms: download closed (Operation timeout)"
                     % (self.timeout_s * 1000))
            self.statustext(SEVERITY_CRITICAL, "Operation timeout")
