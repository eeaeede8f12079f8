//! Mission download as a state machine: MISSION_REQUEST_LIST (resent until MISSION_COUNT
//! arrives) → MISSION_REQUEST_INT for each item in turn (resent per item) → MISSION_ITEM_INT
//! → our MISSION_ACK(ACCEPTED) at the end.
//!
//! A hostile or broken vehicle cannot make it allocate: items are requested one at a time and
//! the list grows only as they arrive, and a MISSION_COUNT above `max_items` is refused at once.
//! An item whose seq is beyond the count, whose mission type is not MISSION, or whose position
//! is not a number ends the download with an error naming it. Duplicated items are dropped.
//! A NACK costs one try and the request goes again: late NACKs of an earlier transfer arrive on
//! noisy links, so only a refusal that outlasts every retry ends the download.

// MISSION_REQUEST and MISSION_ITEM are deprecated, but vehicles still send them (ArduPilot does).
#![allow(deprecated)]

use std::time::Instant;

use mavlink::dialects::common::{
    MavMessage, MavMissionResult, MavMissionType, MISSION_ITEM_DATA, MISSION_ITEM_INT_DATA,
};
use mavlink::MessageData;

use super::error::{LinkError, Operation};
use super::machine::{Action, Exchange, Tick, Timing, Transfer};
use super::wire::{self, Address};
use crate::mission::{Mission, MissionItem, Vehicle};

/// The default limit on the number of items a download accepts.
pub const DEFAULT_MAX_ITEMS: usize = 10_000;

/// Items reserved up front at most, whatever the vehicle announces.
const RESERVE: usize = 256;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// MISSION_REQUEST_LIST sent, waiting for MISSION_COUNT.
    Listing,
    /// Asking for item `items.len()` of `count`.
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
}

/// The download state machine (see the module documentation).
#[derive(Debug)]
pub struct Download {
    exchange: Exchange,
    vehicle: Vehicle,
    max_items: usize,
    phase: Phase,
    items: Vec<MissionItem>,
    stats: DownloadStats,
    last_stray: Option<u16>,
}

impl Download {
    /// A download from `target`; the mission is labelled `vehicle`; at most `max_items` items.
    pub fn new(target: Address, vehicle: Vehicle, timing: Timing, max_items: usize) -> Download {
        Download {
            exchange: Exchange::new(Operation::Download, target, timing),
            vehicle,
            max_items,
            phase: Phase::Listing,
            items: Vec::new(),
            stats: DownloadStats::default(),
            last_stray: None,
        }
    }

    /// What the download has taken so far.
    pub fn stats(&self) -> DownloadStats {
        self.stats
    }

    fn request_list(&mut self) -> Action<Mission> {
        self.stats.list_sends += 1;
        Action::Send(wire::request_list(self.exchange.target()))
    }

    fn request_next(&mut self) -> Action<Mission> {
        self.stats.request_sends += 1;
        Action::Send(wire::request_int(
            self.exchange.target(),
            self.items.len() as u16,
        ))
    }

    /// Every item is in: acknowledge, and hand over the mission.
    fn complete(&mut self) -> Vec<Action<Mission>> {
        let mission = Mission {
            vehicle: self.vehicle,
            items: std::mem::take(&mut self.items),
        };
        self.exchange
            .finish_with_ack(MavMissionResult::MAV_MISSION_ACCEPTED, Ok(mission))
    }

    fn on_count(
        &mut self,
        n: u16,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<Mission>> {
        if let Some(kind) = wire::other_mission_type(mission_type) {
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
                self.exchange.arm(now);
                vec![
                    Action::Progress {
                        done: 0,
                        total: usize::from(n),
                    },
                    self.request_next(),
                ]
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
        if let Some(kind) = wire::other_mission_type(mission_type) {
            let e = LinkError::BadItem {
                seq,
                detail: format!("it is a {kind} item, not a MISSION item"),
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
        let expected = self.items.len() as u16;
        if seq < expected {
            self.stats.duplicate_items += 1;
            return Vec::new();
        }
        if seq > expected {
            // Never asked for (items are requested one at a time): drop it, keep asking.
            self.stats.stray_items += 1;
            self.last_stray = Some(seq);
            return Vec::new();
        }
        let item = match item {
            Ok(item) => item,
            Err(detail) => return self.exchange.cancel(LinkError::BadItem { seq, detail }),
        };
        self.items.push(item);
        let mut out = vec![Action::Progress {
            done: self.items.len(),
            total: usize::from(count),
        }];
        if self.items.len() == usize::from(count) {
            out.extend(self.complete());
        } else {
            self.exchange.arm(now);
            out.push(self.request_next());
        }
        out
    }

    fn on_ack(
        &mut self,
        result: MavMissionResult,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<Mission>> {
        use MavMissionResult::*;
        if wire::other_mission_type(mission_type).is_some()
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
            return vec![match self.phase {
                Phase::Items { .. } => self.request_next(),
                Phase::Listing => self.request_list(),
            }];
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
        match (self.exchange.tick(now), self.phase) {
            (Tick::Wait, _) => Vec::new(),
            (Tick::Resend, Phase::Listing) => vec![self.request_list()],
            (Tick::Resend, Phase::Items { .. }) => vec![self.request_next()],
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
                let e = self
                    .exchange
                    .timeout(format!("item {} of {count}{stray}", self.items.len()));
                self.exchange.cancel(e)
            }
        }
    }

    fn deadline(&self) -> Option<Instant> {
        self.exchange.deadline()
    }
}

#[cfg(test)]
#[path = "download_tests.rs"]
mod tests;
