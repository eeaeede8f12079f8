//! Mission upload as a state machine: MISSION_COUNT → the vehicle asks for each item
//! (MISSION_REQUEST_INT, or the deprecated MISSION_REQUEST) → MISSION_ITEM_INT → MISSION_ACK.
//!
//! The rules (docs/mavlink.md gives the protocol and ArduPilot's behaviour behind them):
//! MISSION_COUNT is resent until the first request arrives; every request is answered,
//! duplicates again; a request beyond the count is a protocol error, and so is an ACCEPTED
//! before every item was sent; MISSION_ACK(INVALID_SEQUENCE) keeps the transfer going; any
//! other NACK ends it. A failure says that the vehicle's mission may now be partial, because
//! ArduPilot truncates its stored mission as soon as MISSION_COUNT arrives, unless the vehicle
//! refused the COUNT itself (NO_SPACE, DENIED, UNSUPPORTED before any request), which
//! ArduPilot does before truncating.
//!
//! **Fast recovery.** The vehicle drives an upload and re-asks on its own timer (ArduPilot:
//! 1 s), but mavplan need not wait for it: when the next request is overdue by the adaptive
//! timeout, mavplan sends the newest item again (a probe). If that item was lost, the vehicle
//! takes it and asks for the next. If the vehicle had it, ArduPilot answers
//! MISSION_ACK(INVALID_SEQUENCE) (`MissionItemProtocol::handle_mission_item`: any seq but the
//! one it wants), so the request for the next item was what got lost: mavplan sends that item
//! at once, once per probe. A vehicle that wanted another item answers it INVALID_SEQUENCE too
//! and goes on; PX4 ignores an unexpected item silently (`handle_mission_item_both`), so there
//! the probe just waits for the vehicle's own re-request.

// MISSION_REQUEST and MISSION_ITEM are deprecated, but vehicles still send them (ArduPilot does).
#![allow(deprecated)]

use std::time::Instant;

use mavlink::dialects::common::{
    MavMessage, MavMissionResult, MavMissionType, MISSION_ITEM_INT_DATA,
};

use super::error::{LinkError, Operation};
use super::machine::{Action, Exchange, Tick, Timing, Transfer};
use super::rtt::RttEstimator;
use super::wire::{self, Address};
use crate::mission::{Mission, MissionItem, MissionKind};

/// Counts of what an upload took, for the report and for tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UploadStats {
    /// MISSION_COUNT sends (1 when the first request came at once).
    pub count_sends: u32,
    /// MISSION_ITEM_INT sends, resends included.
    pub item_sends: u32,
    /// Requests for an item that had been asked for before (answered again).
    pub duplicate_requests: u32,
    /// MISSION_ACK(INVALID_SEQUENCE) received and ridden out.
    pub invalid_sequence_acks: u32,
    /// Waits that ran out and were retried.
    pub timeouts: u32,
    /// Items sent unasked because the vehicle answered a probe INVALID_SEQUENCE.
    pub fast_recoveries: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// MISSION_COUNT sent, no request yet.
    Counting,
    /// Items being asked for; `newest` is the highest item asked for (or, after a fast
    /// recovery, sent unasked): the vehicle holds every item below it.
    Sending { newest: u16 },
}

/// The upload state machine (see the module documentation).
#[derive(Debug)]
pub struct Upload {
    kind: MissionKind,
    items: Vec<MISSION_ITEM_INT_DATA>,
    exchange: Exchange,
    phase: Phase,
    /// Which items went at least once, asked for or by fast recovery.
    sent: Vec<bool>,
    n_sent: usize,
    stats: UploadStats,
    /// The item probed (sent again because the next request was overdue), until answered.
    probing: Option<u16>,
    /// An item went again on a timeout: a NACK after every item was sent may answer that
    /// probe, arriving after the upload ended (ArduPilot answers such an item ERROR).
    probed: bool,
    /// Such a NACK, held until the next deadline in case the ACCEPTED it overtook arrives.
    late_nack: Option<MavMissionResult>,
}

impl Upload {
    /// An upload of `mission` to `target`; fails if an item has no MAVLink common-dialect form
    /// or the mission has more items than MISSION_COUNT can announce.
    pub fn new(mission: &Mission, target: Address, timing: Timing) -> Result<Upload, LinkError> {
        Upload::of_kind(MissionKind::Mission, &mission.items, target, timing)
    }

    /// An upload of `items` as the vehicle's list `kind` (MISSION, FENCE or RALLY: every
    /// message carries its `mission_type`, and the other lists' messages are refused as in a
    /// mission upload); fails as [`Upload::new`] does.
    pub fn of_kind(
        kind: MissionKind,
        items: &[MissionItem],
        target: Address,
        timing: Timing,
    ) -> Result<Upload, LinkError> {
        if items.len() > usize::from(u16::MAX) {
            return Err(LinkError::BadMission {
                seq: usize::from(u16::MAX),
                detail: format!(
                    "the {} has {} items, more than MAVLink can number (65535)",
                    kind.name(),
                    items.len()
                ),
            });
        }
        let mission_type = wire::mission_type(kind);
        let items = items
            .iter()
            .enumerate()
            .map(|(seq, item)| {
                wire::item_to_wire(item, seq as u16, target, mission_type)
                    .map_err(|detail| LinkError::BadMission { seq, detail })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = items.len();
        Ok(Upload {
            kind,
            items,
            exchange: Exchange::new(Operation::Upload, target, timing).of_type(mission_type),
            phase: Phase::Counting,
            sent: vec![false; n],
            n_sent: 0,
            stats: UploadStats::default(),
            probing: None,
            probed: false,
            late_nack: None,
        })
    }

    /// Which of the vehicle's lists this uploads.
    pub fn kind(&self) -> MissionKind {
        self.kind
    }

    fn count(&self) -> u16 {
        self.items.len() as u16
    }

    /// The lowest item not sent yet.
    fn first_missing(&self) -> Option<usize> {
        self.sent.iter().position(|r| !r)
    }

    /// End with `cause` (as [`Transfer::abort`] words it), cancelling on the vehicle if `cancel`.
    fn fail(&mut self, cause: LinkError, cancel: bool) -> Vec<Action<UploadStats>> {
        let e = self.abort(cause);
        if cancel {
            self.exchange.cancel(e)
        } else {
            self.exchange.finish(Err(e))
        }
    }

    fn protocol(&mut self, detail: String) -> Vec<Action<UploadStats>> {
        self.fail(self.exchange.protocol(detail), true)
    }

    fn send_count(&mut self) -> Action<UploadStats> {
        self.stats.count_sends += 1;
        Action::Send(wire::count(
            self.exchange.target(),
            self.count(),
            self.exchange.mission_type(),
        ))
    }

    fn send_item(&mut self, seq: u16) -> Action<UploadStats> {
        self.stats.item_sends += 1;
        let first = !std::mem::replace(&mut self.sent[usize::from(seq)], true);
        if first {
            self.n_sent += 1;
        }
        Action::Send(MavMessage::MISSION_ITEM_INT(
            self.items[usize::from(seq)].clone(),
        ))
    }

    fn progress(&self) -> Action<UploadStats> {
        Action::Progress {
            done: self.n_sent,
            total: self.items.len(),
        }
    }

    fn on_request(
        &mut self,
        seq: u16,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<UploadStats>> {
        if let Some(other) = wire::foreign(self.exchange.mission_type(), mission_type) {
            return self.protocol(format!(
                "it asked for a {other} item {seq} during a {} upload",
                self.kind.name()
            ));
        }
        if seq >= self.count() {
            return self.protocol(format!(
                "it asked for item {seq}, but the {} has only {} items (0..={})",
                self.kind.name(),
                self.count(),
                self.count().saturating_sub(1)
            ));
        }
        let ahead = match self.phase {
            Phase::Counting => true,
            Phase::Sending { newest } => seq > newest,
        };
        let mut out = vec![self.send_item(seq)];
        if ahead {
            // The vehicle moved on: it answers our last send (a round trip) and holds every
            // item below `seq`.
            self.phase = Phase::Sending { newest: seq };
            self.probing = None;
            self.exchange.arm(now);
            out.push(self.progress());
        } else {
            // Answered again, but a vehicle repeating itself is no progress: the deadline stays,
            // and the answer to come may answer either copy (no round-trip sample).
            self.stats.duplicate_requests += 1;
            self.exchange.taint();
        }
        out
    }

    fn on_ack(
        &mut self,
        result: MavMissionResult,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<UploadStats>> {
        if let Some(other) = wire::foreign(self.exchange.mission_type(), mission_type) {
            return self.protocol(format!(
                "it answered a {} upload with a MISSION_ACK for {other} items",
                self.kind.name()
            ));
        }
        match result {
            MavMissionResult::MAV_MISSION_ACCEPTED => match self.first_missing() {
                None => {
                    self.exchange.arm(now); // the last round trip, for the next transfer
                    self.exchange.finish(Ok(self.stats))
                }
                Some(missing) => self.protocol(format!(
                    "it sent ACCEPTED after only {} of {} items were sent (item {missing} never \
                     was), so it may hold an incomplete {}",
                    self.n_sent,
                    self.items.len(),
                    self.kind.name()
                )),
            },
            MavMissionResult::MAV_MISSION_INVALID_SEQUENCE => {
                self.stats.invalid_sequence_acks += 1;
                self.fast_recovery(now)
            }
            // Once every item was sent, a NACK after a probe most likely answers the probe,
            // arriving after the upload ended (the repeated last item after a lost ACCEPTED, or
            // an earlier item probed just before its request came): wait until the next
            // deadline for an ACCEPTED it may have overtaken, then let the read-back decide.
            other if self.probed && self.first_missing().is_none() => {
                self.late_nack.get_or_insert(other);
                Vec::new()
            }
            other => {
                let seq = match self.phase {
                    Phase::Sending { newest } => Some(newest),
                    Phase::Counting => None,
                };
                self.fail(self.exchange.rejected(seq, other), false)
            }
        }
    }

    /// The vehicle answered INVALID_SEQUENCE: if that answers our probe of the newest item, it
    /// had the item and the request for the next one was lost; send that one now (once per
    /// probe). An INVALID_SEQUENCE for anything else (a duplicate that crossed a request) is
    /// ridden out, and a wrong guess costs the vehicle one more INVALID_SEQUENCE.
    fn fast_recovery(&mut self, now: Instant) -> Vec<Action<UploadStats>> {
        let Phase::Sending { newest } = self.phase else {
            return Vec::new();
        };
        if self.probing != Some(newest) || newest + 1 >= self.count() {
            return Vec::new();
        }
        self.probing = None;
        self.stats.fast_recoveries += 1;
        let next = newest + 1;
        self.phase = Phase::Sending { newest: next };
        // Not a round trip of ours (the probe's answer came), but the vehicle is alive.
        self.exchange.taint();
        self.exchange.arm(now);
        vec![self.send_item(next), self.progress()]
    }

    /// What a wait that ran out was waiting for.
    fn awaited(&self) -> String {
        match self.phase {
            Phase::Counting => format!(
                "the first MISSION_REQUEST after MISSION_COUNT ({} items)",
                self.count()
            ),
            Phase::Sending { newest } => match self.first_missing() {
                Some(seq) => {
                    format!("the request for item {seq} (item {newest} was the last asked for)")
                }
                None => "MISSION_ACK after the last item".to_string(),
            },
        }
    }
}

impl Transfer for Upload {
    type Output = UploadStats;

    fn operation(&self) -> Operation {
        Operation::Upload
    }

    fn start(&mut self, now: Instant) -> Vec<Action<UploadStats>> {
        self.phase = Phase::Counting;
        self.stats.count_sends = 0;
        self.exchange.begin(now);
        vec![
            Action::Progress {
                done: 0,
                total: self.items.len(),
            },
            self.send_count(),
        ]
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<UploadStats>> {
        if self.exchange.is_over() {
            return Vec::new();
        }
        match msg {
            // ArduPilot asks with the deprecated MISSION_REQUEST; it is answered the same way.
            MavMessage::MISSION_REQUEST_INT(r) => self.on_request(r.seq, r.mission_type, now),
            MavMessage::MISSION_REQUEST(r) => self.on_request(r.seq, r.mission_type, now),
            MavMessage::MISSION_ACK(a) => self.on_ack(a.mavtype, a.mission_type, now),
            _ => Vec::new(),
        }
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<UploadStats>> {
        match (self.exchange.tick(now), self.phase) {
            (Tick::Wait, _) => Vec::new(),
            (Tick::Resend, Phase::Counting) => {
                self.stats.timeouts += 1;
                vec![self.send_count()]
            }
            (Tick::Resend, Phase::Sending { .. }) if self.late_nack.is_some() => {
                let result = self.late_nack.expect("checked");
                self.fail(LinkError::Unconfirmed { result }, false)
            }
            (Tick::Resend, Phase::Sending { newest }) => {
                self.stats.timeouts += 1;
                self.probed = true;
                self.probing = Some(newest);
                vec![self.send_item(newest)]
            }
            (Tick::GiveUp, _) => self.fail(self.exchange.timeout(self.awaited()), true),
        }
    }

    fn deadline(&self) -> Option<Instant> {
        self.exchange.deadline()
    }

    fn rtt(&self) -> RttEstimator {
        self.exchange.rtt()
    }

    fn seed_rtt(&mut self, rtt: RttEstimator) {
        self.exchange.seed_rtt(rtt);
    }

    fn abort(&self, cause: LinkError) -> LinkError {
        // ArduPilot answers MISSION_COUNT with these before it truncates (MissionItemProtocol::
        // handle_mission_count): nothing was asked for, nothing changed. OPERATION_CANCELLED
        // and the rest can follow a COUNT that truncated and a first request that was lost.
        use MavMissionResult::{MAV_MISSION_DENIED, MAV_MISSION_NO_SPACE, MAV_MISSION_UNSUPPORTED};
        if let LinkError::Rejected { result, .. } = cause {
            if self.n_sent == 0
                && matches!(
                    result,
                    MAV_MISSION_NO_SPACE | MAV_MISSION_DENIED | MAV_MISSION_UNSUPPORTED
                )
            {
                return LinkError::CountRefused {
                    cause: Box::new(cause),
                };
            }
        }
        LinkError::UploadIncomplete {
            cause: Box::new(cause),
            sent: self.n_sent,
            count: self.items.len(),
            stats: self.stats,
        }
    }
}

#[cfg(test)]
#[path = "upload_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "fast_recovery_tests.rs"]
mod fast_recovery_tests;
