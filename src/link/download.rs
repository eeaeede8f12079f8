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
use super::machine::{Action, Retry, Timing, Transfer};
use super::wire::{self, Address, MISSION};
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
    Items {
        count: u16,
    },
    Done,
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
    target: Address,
    vehicle: Vehicle,
    max_items: usize,
    phase: Phase,
    items: Vec<MissionItem>,
    retry: Retry,
    stats: DownloadStats,
    last_stray: Option<u16>,
}

impl Download {
    /// A download from `target`; the mission is labelled `vehicle`; at most `max_items` items.
    pub fn new(target: Address, vehicle: Vehicle, timing: Timing, max_items: usize) -> Download {
        Download {
            target,
            vehicle,
            max_items,
            phase: Phase::Listing,
            items: Vec::new(),
            retry: Retry::new(timing),
            stats: DownloadStats::default(),
            last_stray: None,
        }
    }

    /// What the download has taken so far.
    pub fn stats(&self) -> DownloadStats {
        self.stats
    }

    fn fail(&mut self, cause: LinkError, cancel: bool) -> Vec<Action<Mission>> {
        self.phase = Phase::Done;
        self.retry.stop();
        let mut out = Vec::new();
        if cancel {
            out.push(Action::Send(wire::ack(
                self.target,
                MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
            )));
        }
        out.push(Action::Done(Err(cause)));
        out
    }

    fn request_next(&mut self, now: Instant, fresh: bool) -> Action<Mission> {
        if fresh {
            self.retry.arm(now);
        }
        self.stats.request_sends += 1;
        Action::Send(wire::request_int(self.target, self.items.len() as u16))
    }

    fn finish(&mut self) -> Vec<Action<Mission>> {
        self.phase = Phase::Done;
        self.retry.stop();
        let mission = Mission {
            vehicle: self.vehicle,
            items: std::mem::take(&mut self.items),
        };
        vec![
            Action::Send(wire::ack(
                self.target,
                MavMissionResult::MAV_MISSION_ACCEPTED,
            )),
            Action::Done(Ok(mission)),
        ]
    }

    fn on_count(
        &mut self,
        n: u16,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<Mission>> {
        if mission_type != MISSION {
            return self.fail(
                LinkError::Protocol {
                    operation: Operation::Download,
                    detail: format!(
                        "it answered MISSION_REQUEST_LIST with a count of {} items",
                        wire::mission_type_name(mission_type)
                    ),
                },
                true,
            );
        }
        match self.phase {
            Phase::Listing => {
                if usize::from(n) > self.max_items {
                    let e = LinkError::TooManyItems {
                        count: n,
                        max: self.max_items,
                    };
                    return self.fail(e, true);
                }
                if n == 0 {
                    return self.finish();
                }
                self.phase = Phase::Items { count: n };
                self.items.reserve(usize::from(n).min(RESERVE));
                vec![
                    Action::Progress {
                        done: 0,
                        total: usize::from(n),
                    },
                    self.request_next(now, true),
                ]
            }
            // A duplicate, or the answer to a resent MISSION_REQUEST_LIST.
            Phase::Items { count } if count == n => Vec::new(),
            Phase::Items { count } => self.fail(
                LinkError::Protocol {
                    operation: Operation::Download,
                    detail: format!("it announced {count} items, then {n}"),
                },
                true,
            ),
            Phase::Done => Vec::new(),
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
        if mission_type != MISSION {
            let e = LinkError::BadItem {
                seq,
                detail: format!(
                    "it is a {} item, not a MISSION item",
                    wire::mission_type_name(mission_type)
                ),
            };
            return self.fail(e, true);
        }
        if seq >= count {
            let e = LinkError::BadItem {
                seq,
                detail: format!("its seq is beyond the {count} items the vehicle announced"),
            };
            return self.fail(e, true);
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
            Err(detail) => return self.fail(LinkError::BadItem { seq, detail }, true),
        };
        self.items.push(item);
        let progress = Action::Progress {
            done: self.items.len(),
            total: usize::from(count),
        };
        if self.items.len() == usize::from(count) {
            let mut out = vec![progress];
            out.extend(self.finish());
            return out;
        }
        vec![progress, self.request_next(now, true)]
    }

    fn on_ack(
        &mut self,
        result: MavMissionResult,
        mission_type: MavMissionType,
        now: Instant,
    ) -> Vec<Action<Mission>> {
        use MavMissionResult::*;
        if mission_type != MISSION
            || matches!(result, MAV_MISSION_ACCEPTED | MAV_MISSION_INVALID_SEQUENCE)
        {
            // A late answer to an earlier operation; nothing to do with this download.
            return Vec::new();
        }
        // A NACK may be a late answer to the upload before (ArduPilot answers items repeated after
        // an upload with ERROR, and a noisy link delivers them late, in bursts): it costs one try
        // and we ask again; only a refusal that outlasts every retry is believed.
        if self.retry.retry(now) {
            self.stats.nacks_ridden_out += 1;
            return vec![match self.phase {
                Phase::Items { .. } => self.request_next(now, false),
                _ => {
                    self.stats.list_sends += 1;
                    Action::Send(wire::request_list(self.target))
                }
            }];
        }
        let seq = match self.phase {
            Phase::Items { .. } => Some(self.items.len() as u16),
            _ => None,
        };
        self.fail(
            LinkError::Rejected {
                operation: Operation::Download,
                seq,
                result,
            },
            false,
        )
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
        self.stats.list_sends = 1;
        self.retry.arm(now);
        vec![Action::Send(wire::request_list(self.target))]
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<Mission>> {
        if self.phase == Phase::Done {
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
        if !is_item || !matches!(self.phase, Phase::Items { .. }) {
            return Vec::new();
        }
        let e = LinkError::Protocol {
            operation: Operation::Download,
            detail: format!(
                "it sent a mission item that MAVLink's common dialect cannot decode ({detail}); \
                 mavplan reads only common-dialect commands and frames"
            ),
        };
        self.fail(e, true)
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<Mission>> {
        if !self.retry.expired(now) {
            return Vec::new();
        }
        match self.phase {
            Phase::Done => Vec::new(),
            Phase::Listing => {
                if self.retry.retry(now) {
                    self.stats.list_sends += 1;
                    vec![Action::Send(wire::request_list(self.target))]
                } else {
                    let e = self.retry.timeout_error(
                        Operation::Download,
                        "MISSION_COUNT after MISSION_REQUEST_LIST".to_string(),
                    );
                    self.fail(e, false)
                }
            }
            Phase::Items { count } => {
                if self.retry.retry(now) {
                    vec![self.request_next(now, false)]
                } else {
                    let stray = match self.last_stray {
                        Some(s) => format!(" (it sent item {s} instead)"),
                        None => String::new(),
                    };
                    let e = self.retry.timeout_error(
                        Operation::Download,
                        format!("item {} of {count}{stray}", self.items.len()),
                    );
                    self.fail(e, true)
                }
            }
        }
    }

    fn deadline(&self) -> Option<Instant> {
        // Every way into Phase::Done stops the retry timer.
        self.retry.deadline()
    }
}

#[cfg(test)]
#[path = "download_tests.rs"]
mod tests;
