//! Mission download as a state machine: MISSION_REQUEST_LIST (resent until MISSION_COUNT
//! arrives) → MISSION_REQUEST_INT for the items (each resent on its own timer) →
//! MISSION_ITEM_INT → our MISSION_ACK(ACCEPTED) at the end.
//!
//! **The window.** A vehicle that answers each request on its own (ArduPilot:
//! `MissionItemProtocol::handle_mission_request_int` keeps no download state) can have several
//! requests in flight, so a read-back is not one round trip per item: the window starts at
//! [`INITIAL_WINDOW`], grows by one per window of clean answers and halves on a loss (at most
//! once per round of requests), between 1 and the bound given ([`Download::windowed`]). A
//! vehicle that serves downloads strictly in order (PX4's `handle_mission_request_both` ends the
//! transfer on any seq but the next or the last) keeps a window of 1: one request at a time.
//!
//! A hostile or broken vehicle cannot make it allocate: the list grows only as items arrive,
//! items ahead of the first missing one are kept only inside the window, and a MISSION_COUNT
//! above `max_items` is refused at once. An item whose seq is beyond the count, whose mission
//! type is not MISSION, or whose position is not a number ends the download with an error
//! naming it. Duplicated items and items never asked for are dropped. A NACK is taken for a
//! late answer to an earlier transfer (noisy links deliver them late, in bursts) and the
//! request goes again, `retries` times in a row; the next NACK ends the download.

// MISSION_REQUEST and MISSION_ITEM are deprecated, but vehicles still send them (ArduPilot does).
#![allow(deprecated)]

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use mavlink::dialects::common::{
    MavMessage, MavMissionResult, MavMissionType, MISSION_ITEM_DATA, MISSION_ITEM_INT_DATA,
};
use mavlink::MessageData;

use super::error::{LinkError, Operation};
use super::machine::{Action, Exchange, Tick, Timing, Transfer};
use super::rtt::RttEstimator;
use super::wire::{self, Address};
use crate::mission::{Mission, MissionItem, MissionKind, Vehicle};

/// The default limit on the number of items a download accepts.
pub const DEFAULT_MAX_ITEMS: usize = 10_000;

/// Items reserved up front at most, whatever the vehicle announces.
const RESERVE: usize = 256;

/// The window a windowed download starts with.
pub const INITIAL_WINDOW: usize = 4;

/// The bound mavplan gives the window with ArduPilot: 16 items of 51 bytes in flight fill a
/// 57,600-baud radio (~110 items a second) at a round trip of about 150 ms.
pub const DEFAULT_WINDOW: usize = 16;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// MISSION_REQUEST_LIST sent, waiting for MISSION_COUNT.
    Listing,
    /// Asking for the items of `count`.
    Items { count: u16 },
}

/// Counts of what a download took, for tests and diagnostics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DownloadStats {
    /// MISSION_REQUEST_LIST sends.
    pub list_sends: u32,
    /// MISSION_REQUEST_INT sends, resends included.
    pub request_sends: u32,
    /// Items received again (dropped).
    pub duplicate_items: u32,
    /// Items received that were not the one asked for (dropped).
    pub stray_items: u32,
    /// NACKs answered by asking again (they may belong to an earlier transfer).
    pub nacks_ridden_out: u32,
    /// Requests that went unanswered within the timeout and went again.
    pub timeouts: u32,
    /// The widest window used: requests in flight plus items held ahead of a missing one.
    pub peak_window: u32,
}

/// A request in flight.
#[derive(Debug, Clone, Copy)]
struct Pending {
    seq: u16,
    /// When it last went.
    sent: Instant,
    deadline: Instant,
    /// How many times it went.
    tries: u32,
}

impl Pending {
    /// `seq` requested for the first time at `now`, due an answer within `rto`.
    fn first(seq: u16, now: Instant, rto: Duration) -> Pending {
        Pending {
            seq,
            sent: now,
            deadline: now + rto,
            tries: 1,
        }
    }

    /// Requested again at `now`: its answer is no round-trip sample any more.
    fn again(&mut self, now: Instant, rto: Duration) {
        self.tries += 1;
        self.sent = now;
        self.deadline = now + rto;
    }
}

/// The download state machine (see the module documentation).
#[derive(Debug)]
pub struct Download {
    exchange: Exchange,
    vehicle: Vehicle,
    max_items: usize,
    phase: Phase,
    /// The items in order, up to the first missing one.
    items: Vec<MissionItem>,
    /// Items that arrived ahead of the first missing one (never more than the window).
    ahead: BTreeMap<u16, MissionItem>,
    /// Requests in flight, in the order they were first sent (ascending seq).
    inflight: Vec<Pending>,
    /// The lowest seq not requested yet.
    next: u16,
    /// The window bound: 1 is one request at a time.
    window_max: usize,
    /// The window now (fractional, as it grows by 1/window per answer).
    window: f64,
    /// When the window last halved: one loss per round of requests halves it.
    last_shrink: Option<Instant>,
    stats: DownloadStats,
    last_stray: Option<u16>,
}

impl Download {
    /// A download from `target`, one request at a time; the mission is labelled `vehicle`; at
    /// most `max_items` items.
    pub fn new(target: Address, vehicle: Vehicle, timing: Timing, max_items: usize) -> Download {
        Download::of_kind(MissionKind::Mission, target, vehicle, timing, max_items)
    }

    /// A download of the vehicle's list `kind` (every message carries its `mission_type`; the
    /// other lists' messages are refused or ignored as in a mission download). The result's
    /// `items` are that list's items as read (for FENCE and RALLY there is no home item).
    pub fn of_kind(
        kind: MissionKind,
        target: Address,
        vehicle: Vehicle,
        timing: Timing,
        max_items: usize,
    ) -> Download {
        Download {
            exchange: Exchange::new(Operation::Download, target, timing)
                .of_type(wire::mission_type(kind)),
            vehicle,
            max_items,
            phase: Phase::Listing,
            items: Vec::new(),
            ahead: BTreeMap::new(),
            inflight: Vec::new(),
            next: 0,
            window_max: 1,
            window: 1.0,
            last_shrink: None,
            stats: DownloadStats::default(),
            last_stray: None,
        }
    }

    /// Keep up to `max` requests in flight (for a vehicle that answers each request on its
    /// own); 1 is the one-at-a-time exchange.
    pub fn windowed(mut self, max: usize) -> Download {
        self.window_max = max.max(1);
        self.window = INITIAL_WINDOW.min(self.window_max) as f64;
        self
    }

    /// What the download has taken so far.
    pub fn stats(&self) -> DownloadStats {
        self.stats
    }

    fn request_list(&mut self) -> Action<Mission> {
        self.stats.list_sends += 1;
        Action::Send(wire::request_list(
            self.exchange.target(),
            self.exchange.mission_type(),
        ))
    }

    fn request(&mut self, seq: u16) -> Action<Mission> {
        self.stats.request_sends += 1;
        Action::Send(wire::request_int(
            self.exchange.target(),
            seq,
            self.exchange.mission_type(),
        ))
    }

    /// Requests for new items, while the window has room. The window spans from the first
    /// missing item, as TCP's does from the last byte acknowledged: requests in flight and items
    /// held ahead together never exceed it.
    fn fill(&mut self, count: u16, now: Instant) -> Vec<Action<Mission>> {
        let mut out = Vec::new();
        let room = (self.window.floor() as usize).clamp(1, self.window_max);
        while usize::from(self.next) - self.items.len() < room && self.next < count {
            let seq = self.next;
            self.next += 1;
            self.inflight
                .push(Pending::first(seq, now, self.exchange.rtt().rto()));
            out.push(self.request(seq));
        }
        let span = usize::from(self.next) - self.items.len();
        self.stats.peak_window = self.stats.peak_window.max(span as u32);
        out
    }

    /// Every item is in: acknowledge, and hand over the mission.
    fn complete(&mut self) -> Vec<Action<Mission>> {
        let mission = Mission::new(self.vehicle, std::mem::take(&mut self.items));
        self.exchange
            .finish_with_ack(MavMissionResult::MAV_MISSION_ACCEPTED, Ok(mission))
    }

    fn on_count(
        &mut self,
        n: u16,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<Mission>> {
        if let Some(kind) = wire::foreign(self.exchange.mission_type(), mission_type) {
            let e = self.exchange.protocol(format!(
                "it answered MISSION_REQUEST_LIST with a count of {kind} items"
            ));
            return self.exchange.cancel(e);
        }
        match self.phase {
            Phase::Listing => {
                if usize::from(n) > self.max_items {
                    let e = LinkError::TooManyItems {
                        count: n,
                        max: self.max_items,
                    };
                    return self.exchange.cancel(e);
                }
                if n == 0 {
                    return self.complete();
                }
                self.phase = Phase::Items { count: n };
                self.items.reserve(usize::from(n).min(RESERVE));
                self.exchange.arm(now); // the list's round trip
                self.exchange.stop_waiting(); // each request has its own timer now
                let mut out = vec![Action::Progress {
                    done: 0,
                    total: usize::from(n),
                }];
                out.extend(self.fill(n, now));
                out
            }
            // A duplicate, or the answer to a resent MISSION_REQUEST_LIST.
            Phase::Items { count } if count == n => Vec::new(),
            Phase::Items { count } => {
                let e = self
                    .exchange
                    .protocol(format!("it announced {count} items, then {n}"));
                self.exchange.cancel(e)
            }
        }
    }

    fn on_item(
        &mut self,
        seq: u16,
        mission_type: MavMissionType,
        item: Result<MissionItem, String>,
        now: Instant,
    ) -> Vec<Action<Mission>> {
        let Phase::Items { count } = self.phase else {
            return Vec::new();
        };
        let ours = self.exchange.mission_type();
        if let Some(kind) = wire::foreign(ours, mission_type) {
            let e = LinkError::BadItem {
                seq,
                detail: format!(
                    "it is a {kind} item, not a {} item",
                    wire::mission_type_name(ours)
                ),
            };
            return self.exchange.cancel(e);
        }
        if seq >= count {
            let e = LinkError::BadItem {
                seq,
                detail: format!("its seq is beyond the {count} items the vehicle announced"),
            };
            return self.exchange.cancel(e);
        }
        if usize::from(seq) < self.items.len() || self.ahead.contains_key(&seq) {
            self.stats.duplicate_items += 1;
            return Vec::new();
        }
        let Some(at) = self.inflight.iter().position(|p| p.seq == seq) else {
            // Never asked for: drop it, keep asking.
            self.stats.stray_items += 1;
            self.last_stray = Some(seq);
            return Vec::new();
        };
        let item = match item {
            Ok(item) => item,
            Err(detail) => return self.exchange.cancel(LinkError::BadItem { seq, detail }),
        };
        let pending = self.inflight.remove(at);
        if pending.tries == 1 {
            // Karn's rule: only an answer to a request sent once is a round-trip sample.
            let rtt = now.saturating_duration_since(pending.sent);
            self.exchange.rtt_mut().sample(rtt);
            self.window = (self.window + 1.0 / self.window).min(self.window_max as f64);
        }
        self.exchange.progress(now);
        if usize::from(seq) == self.items.len() {
            self.items.push(item);
            while let Some(next) = self.ahead.remove(&(self.items.len() as u16)) {
                self.items.push(next);
            }
        } else {
            self.ahead.insert(seq, item);
        }
        let mut out = vec![Action::Progress {
            done: self.items.len(),
            total: usize::from(count),
        }];
        if self.items.len() == usize::from(count) {
            out.extend(self.complete());
        } else {
            out.extend(self.fill(count, now));
        }
        out
    }

    /// Send again every request whose timer ran out at `now`; a loss backs the timeout off
    /// once per tick and halves the window once per round of requests.
    fn resend_overdue(&mut self, now: Instant) -> Vec<Action<Mission>> {
        let overdue: Vec<usize> = (0..self.inflight.len())
            .filter(|&k| self.inflight[k].deadline <= now)
            .collect();
        if overdue.is_empty() {
            return Vec::new();
        }
        let new_round = overdue
            .iter()
            .any(|&k| self.last_shrink.is_none_or(|t| self.inflight[k].sent >= t));
        if new_round {
            self.window = (self.window / 2.0).max(1.0);
            self.last_shrink = Some(now);
        }
        self.exchange.rtt_mut().back_off();
        let rto = self.exchange.rtt().rto();
        let mut out = Vec::with_capacity(overdue.len());
        for k in overdue {
            self.inflight[k].again(now, rto);
            self.stats.timeouts += 1;
            out.push(self.request(self.inflight[k].seq));
        }
        out
    }

    /// The oldest request in flight goes again at `now` (after a NACK).
    fn resend_oldest(&mut self, now: Instant) -> Vec<Action<Mission>> {
        let rto = self.exchange.rtt().rto();
        let Some(p) = self.inflight.first_mut() else {
            return Vec::new();
        };
        p.again(now, rto);
        let seq = p.seq;
        vec![self.request(seq)]
    }

    fn on_ack(
        &mut self,
        result: MavMissionResult,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<Mission>> {
        use MavMissionResult::*;
        if wire::foreign(self.exchange.mission_type(), mission_type).is_some()
            || matches!(result, MAV_MISSION_ACCEPTED | MAV_MISSION_INVALID_SEQUENCE)
        {
            // A late answer to an earlier operation; nothing to do with this download.
            return Vec::new();
        }
        // A NACK may be a late answer to the upload before (ArduPilot answers items repeated after
        // an upload with ERROR, and a noisy link delivers them late, in bursts): it costs one try
        // and we ask again; only a refusal that outlasts every retry is believed.
        if self.exchange.spend_try(now) {
            self.stats.nacks_ridden_out += 1;
            return match self.phase {
                Phase::Items { .. } => self.resend_oldest(now),
                Phase::Listing => vec![self.request_list()],
            };
        }
        let seq = match self.phase {
            Phase::Items { .. } => Some(self.items.len() as u16),
            Phase::Listing => None,
        };
        let e = self.exchange.rejected(seq, result);
        self.exchange.finish(Err(e))
    }
}

impl Transfer for Download {
    type Output = Mission;

    fn operation(&self) -> Operation {
        Operation::Download
    }

    fn start(&mut self, now: Instant) -> Vec<Action<Mission>> {
        self.phase = Phase::Listing;
        self.items.clear();
        self.ahead.clear();
        self.inflight.clear();
        self.next = 0;
        self.last_shrink = None;
        self.stats.list_sends = 0;
        self.exchange.begin(now);
        vec![self.request_list()]
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<Mission>> {
        if self.exchange.is_over() {
            return Vec::new();
        }
        match msg {
            MavMessage::MISSION_COUNT(c) => self.on_count(c.count, c.mission_type, now),
            MavMessage::MISSION_ITEM_INT(i) => {
                self.on_item(i.seq, i.mission_type, wire::item_from_wire(i), now)
            }
            // Old autopilots answer with the float MISSION_ITEM; take it, at its precision.
            MavMessage::MISSION_ITEM(i) => {
                self.on_item(i.seq, i.mission_type, wire::item_from_legacy(i), now)
            }
            MavMessage::MISSION_ACK(a) => self.on_ack(a.mavtype, a.mission_type, now),
            _ => Vec::new(),
        }
    }

    fn on_undecodable(
        &mut self,
        message_id: u32,
        detail: &str,
        _now: Instant,
    ) -> Vec<Action<Mission>> {
        let is_item =
            message_id == MISSION_ITEM_INT_DATA::ID || message_id == MISSION_ITEM_DATA::ID;
        if !is_item || self.exchange.is_over() || !matches!(self.phase, Phase::Items { .. }) {
            return Vec::new();
        }
        let e = self.exchange.protocol(format!(
            "it sent a mission item that MAVLink's common dialect cannot decode ({detail}); \
             mavplan reads only common-dialect commands and frames"
        ));
        self.exchange.cancel(e)
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<Mission>> {
        // `Tick::Wait` also means "over", and an ended download may still hold requests in
        // flight (a timeout, a refusal, a bad item): their timers must not fire after `Done`.
        if self.exchange.is_over() {
            return Vec::new();
        }
        match (self.exchange.tick(now), self.phase) {
            (Tick::Wait, Phase::Items { .. }) => self.resend_overdue(now),
            (Tick::Wait, Phase::Listing) => Vec::new(),
            (Tick::Resend, _) => vec![self.request_list()],
            (Tick::GiveUp, Phase::Listing) => {
                let e = self
                    .exchange
                    .timeout("MISSION_COUNT after MISSION_REQUEST_LIST".to_string());
                self.exchange.finish(Err(e))
            }
            (Tick::GiveUp, Phase::Items { count }) => {
                let stray = match self.last_stray {
                    Some(s) => format!(" (it sent item {s} instead)"),
                    None => String::new(),
                };
                let tries = self.inflight.first().map_or(0, |p| p.tries);
                let e = self.exchange.timeout_after(
                    tries,
                    format!("item {} of {count}{stray}", self.items.len()),
                );
                self.exchange.cancel(e)
            }
        }
    }

    fn deadline(&self) -> Option<Instant> {
        let patience = self.exchange.deadline()?;
        let timers = self.inflight.iter().map(|p| p.deadline).min();
        Some(timers.map_or(patience, |t| t.min(patience)))
    }

    fn rtt(&self) -> RttEstimator {
        self.exchange.rtt()
    }

    fn seed_rtt(&mut self, rtt: RttEstimator) {
        self.exchange.seed_rtt(rtt);
    }
}

#[cfg(test)]
#[path = "download_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "window_tests.rs"]
mod window_tests;
