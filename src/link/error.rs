//! What can go wrong on the link, in words that tell the user what to do next.

use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

use mavlink::dialects::common::MavMissionResult;

use super::upload::UploadStats;
use super::verify::Mismatch;
use crate::mission::MissionKind;

/// The mission operation an error happened in; messages name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Operation {
    /// Sending a mission to the vehicle (MISSION_COUNT … MISSION_ACK).
    Upload,
    /// Reading the vehicle's mission (MISSION_REQUEST_LIST … our MISSION_ACK).
    Download,
    /// Erasing the vehicle's mission (MISSION_CLEAR_ALL … MISSION_ACK).
    Clear,
    /// Watching a flight (and arming and starting it with `--arm`).
    Flight,
    /// Serving the vehicle's terrain requests.
    Terrain,
    /// Setting parameters (PARAM_SET … PARAM_VALUE).
    Params,
}

impl fmt::Display for Operation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Operation::Upload => "upload",
            Operation::Download => "download",
            Operation::Clear => "clear",
            Operation::Flight => "flight",
            Operation::Terrain => "terrain",
            Operation::Params => "parameter set",
        })
    }
}

/// Errors of the MAVLink link: connecting, the mission protocol, verification, signing keys.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The connection URL is not one mavplan understands.
    #[error(
        "bad connection URL `{url}`: {reason}; use udpin:HOST:PORT, udpout:HOST:PORT, \
         tcpin:HOST:PORT, tcpout:HOST:PORT or serial:PATH:BAUD (e.g. udpin:127.0.0.1:14550)"
    )]
    BadUrl {
        /// The URL as given.
        url: String,
        /// What is wrong with it.
        reason: String,
    },

    /// The socket or serial port could not be opened.
    #[error("cannot open `{url}`: {source}; check the address and that the vehicle (or SITL) is running")]
    Connect {
        /// The URL as given.
        url: String,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },

    /// Nothing was heard from a vehicle (no TCP client, no HEARTBEAT) in time.
    #[error("no vehicle heard on `{url}` within {} ms ({what}): {hint}", .waited.as_millis())]
    NoVehicle {
        /// The URL as given.
        url: String,
        /// How long mavplan listened.
        waited: Duration,
        /// What was awaited.
        what: &'static str,
        /// What to check.
        hint: &'static str,
    },

    /// The link itself failed (socket error, TCP connection closed).
    #[error("the link failed during {operation}: {detail}; check the connection and try again")]
    Link {
        /// What was going on.
        operation: Operation,
        /// The reason.
        detail: String,
    },

    /// The vehicle did not answer, even after every retry.
    #[error(
        "{operation} timed out waiting for {waiting_for}: {tries} tries over {} ms went unanswered; \
         check the link (and --target), or raise --timeout-ms / --retries",
        .waited.as_millis()
    )]
    Timeout {
        /// What was going on.
        operation: Operation,
        /// The message mavplan waited for.
        waiting_for: String,
        /// How many times the last message was sent.
        tries: u32,
        /// How long mavplan waited without progress: `(retries + 1) × timeout`.
        waited: Duration,
    },

    /// The vehicle answered with a MISSION_ACK other than ACCEPTED.
    #[error("the vehicle refused the {operation}{}: {result:?} ({})", at_item(.seq), result_hint(*.result))]
    Rejected {
        /// What was going on.
        operation: Operation,
        /// The item the vehicle was answering, when known.
        seq: Option<u16>,
        /// The MAV_MISSION_RESULT it sent.
        result: MavMissionResult,
    },

    /// Every item was sent, but the vehicle's final ACCEPTED never came; an item sent again (a
    /// probe) got another answer (ArduPilot answers ERROR once an upload is over).
    #[error(
        "every item was sent, but the vehicle's final MISSION_ACK did not arrive; to an item sent \
         again it answered {result:?}, as ArduPilot does once an upload is over, so the upload \
         may well be complete: read the mission back to be sure"
    )]
    Unconfirmed {
        /// What the vehicle answered to the repeated last item.
        result: MavMissionResult,
    },

    /// The vehicle broke the mission protocol.
    #[error("{operation}: the vehicle broke the mission protocol: {detail}")]
    Protocol {
        /// What was going on.
        operation: Operation,
        /// What it did.
        detail: String,
    },

    /// A downloaded item is unusable (seq out of range, wrong mission type, NaN position).
    #[error("download: the vehicle sent a bad item {seq}: {detail}; its mission was not read")]
    BadItem {
        /// The item's sequence number as sent.
        seq: u16,
        /// What is wrong with it.
        detail: String,
    },

    /// The vehicle announced more items than the configured limit.
    #[error(
        "download: the vehicle reports {count} mission items, more than the limit of {max}; \
         raise --max-items if its mission really is that long"
    )]
    TooManyItems {
        /// MISSION_COUNT as received.
        count: u16,
        /// The limit (`LinkOptions::max_items`).
        max: usize,
    },

    /// A mission item cannot be expressed in MAVLink's common dialect.
    #[error("mission item {seq} cannot be sent: {detail}")]
    BadMission {
        /// Index of the item in the mission.
        seq: usize,
        /// What is wrong with it.
        detail: String,
    },

    /// The signing key file is unusable.
    #[error("signing key `{}`: {detail}", .path.display())]
    SigningKey {
        /// The key file.
        path: PathBuf,
        /// What is wrong with it.
        detail: String,
    },

    /// An upload that failed after MISSION_COUNT went out: the vehicle's mission may be partial.
    #[error(
        "{cause}. The vehicle's mission may now be partial ({sent} of {count} items were sent; \
         ArduPilot truncates its stored mission as soon as MISSION_COUNT arrives, so old and new items \
         may be mixed): upload again, and check with `mavplan download`"
    )]
    UploadIncomplete {
        /// Why the upload stopped.
        cause: Box<LinkError>,
        /// How many distinct items went to the vehicle.
        sent: usize,
        /// How many items the mission has.
        count: usize,
        /// What the upload took until it stopped.
        stats: UploadStats,
    },

    /// The vehicle refused the MISSION_COUNT itself (too many items, busy, unsupported), before
    /// asking for any item: ArduPilot checks these before it truncates, so nothing changed.
    #[error("{cause}. The vehicle's mission is unchanged (ArduPilot refuses a MISSION_COUNT before it touches the stored mission)")]
    CountRefused {
        /// The refusal.
        cause: Box<LinkError>,
    },

    /// The read-back mission differs from the one sent.
    #[error(
        "the mission read back differs from the one uploaded in {} place(s): {}; upload again",
        .mismatches.len(),
        first_mismatches(.mismatches)
    )]
    VerifyFailed {
        /// Every difference found.
        mismatches: Vec<Mismatch>,
    },

    /// mavplan would not arm the vehicle: it is not in a state where arming is safe or meant.
    #[error("mavplan did not arm the vehicle: {why}")]
    WillNotArm {
        /// Why, in words that say what to do.
        why: String,
    },

    /// The vehicle refused a command (a mode change, arming, the mission start).
    #[error(
        "the vehicle refused {command} ({result}){}",
        .text.as_ref().map(|t| format!(": it said \"{t}\"")).unwrap_or_default()
    )]
    CommandRefused {
        /// The command, in words ("to arm", "the switch to GUIDED").
        command: String,
        /// The MAV_RESULT it answered, or how long it kept refusing.
        result: String,
        /// The vehicle's last STATUSTEXT after the command, which says why.
        text: Option<String>,
    },

    /// A parameter could not be set: the vehicle does not have it, holds another value, or
    /// refused it.
    #[error("parameter {name} was not set: {detail}")]
    ParamNotSet {
        /// The parameter.
        name: String,
        /// What happened, and what to check.
        detail: String,
    },

    /// A transfer of the fence or the rally points failed (a mission transfer's errors are
    /// not wrapped).
    #[error("{}", list_error(*.kind, .cause))]
    List {
        /// Which list.
        kind: MissionKind,
        /// Why.
        cause: Box<LinkError>,
    },

    /// A delivery of several lists stopped at one after others were uploaded (and verified):
    /// those stay on the vehicle.
    #[error("{cause} (already uploaded{}: {})", if *.verified { " and verified" } else { "" }, .delivered.join(", "))]
    Delivered {
        /// The lists uploaded before the failure, in order ("mission", "fence").
        delivered: Vec<String>,
        /// Whether they were read back and verified.
        verified: bool,
        /// The failure.
        cause: Box<LinkError>,
    },

    /// The operation was interrupted (Ctrl-C) before it ended.
    #[error("{operation} interrupted")]
    Interrupted {
        /// What was going on.
        operation: Operation,
    },

    /// The async runtime for the blocking wrappers could not be built.
    #[error("cannot start the async runtime: {0}")]
    Runtime(#[source] std::io::Error),
}

impl LinkError {
    /// The underlying error of an [`LinkError::UploadIncomplete`] or
    /// [`LinkError::CountRefused`], else the error itself.
    pub fn cause(&self) -> &LinkError {
        match self {
            LinkError::UploadIncomplete { cause, .. } | LinkError::CountRefused { cause } => cause,
            LinkError::List { cause, .. } | LinkError::Delivered { cause, .. } => cause.cause(),
            other => other,
        }
    }

    /// Whether this is an upload that got as far as sending every item and then
    /// lost its confirmation (a timeout or [`LinkError::Unconfirmed`] at the end): reading the
    /// mission back decides whether it is complete.
    pub fn upload_may_be_complete(&self) -> bool {
        match self {
            LinkError::List { cause, .. } | LinkError::Delivered { cause, .. } => {
                cause.upload_may_be_complete()
            }
            LinkError::UploadIncomplete {
                cause, sent, count, ..
            } => {
                sent == count
                    && matches!(
                        **cause,
                        LinkError::Timeout { .. } | LinkError::Unconfirmed { .. }
                    )
            }
            _ => false,
        }
    }
}

/// A fence or rally transfer's error. A failed fence upload leaves the old fence: ArduPilot
/// writes the fence only once the last item arrived (`MissionItemProtocol_Fence::complete`),
/// where the mission's and the rally points' lists change as the items come.
fn list_error(kind: MissionKind, cause: &LinkError) -> String {
    match (kind, cause) {
        (MissionKind::Fence, LinkError::UploadIncomplete { cause, .. }) => format!(
            "fence upload: {cause}. The vehicle keeps its previous fence (ArduPilot writes a \
             fence only when every item has arrived): upload again"
        ),
        (
            MissionKind::Rally,
            LinkError::UploadIncomplete {
                cause, sent, count, ..
            },
        ) => format!(
            "rally upload: {cause}. The vehicle's rally points may now be partial ({sent} of \
             {count} were sent; ArduPilot truncates them as soon as MISSION_COUNT arrives): \
             upload again"
        ),
        (kind, LinkError::CountRefused { cause }) => format!(
            "{} upload: {cause}. The vehicle's {} is unchanged (ArduPilot refuses a \
             MISSION_COUNT before it touches the stored list)",
            kind.name(),
            kind.name()
        ),
        (kind, LinkError::VerifyFailed { mismatches }) => format!(
            "the {} read back differs from the one uploaded in {} place(s): {}; upload again",
            kind.name(),
            mismatches.len(),
            first_mismatches(mismatches)
        ),
        (kind, cause) => format!("{}: {cause}", kind.name()),
    }
}

fn at_item(seq: &Option<u16>) -> String {
    match seq {
        Some(s) => format!(" at item {s}"),
        None => String::new(),
    }
}

fn first_mismatches(m: &[Mismatch]) -> String {
    const SHOWN: usize = 5;
    let mut s: Vec<String> = m.iter().take(SHOWN).map(|x| x.to_string()).collect();
    if m.len() > SHOWN {
        s.push(format!("and {} more", m.len() - SHOWN));
    }
    s.join("; ")
}

/// What a MAV_MISSION_RESULT means for the user.
fn result_hint(result: MavMissionResult) -> &'static str {
    use MavMissionResult::*;
    match result {
        MAV_MISSION_ACCEPTED => "accepted",
        MAV_MISSION_ERROR => "a generic error: the vehicle may not accept missions right now",
        MAV_MISSION_UNSUPPORTED_FRAME => "the vehicle does not support this item's frame",
        MAV_MISSION_UNSUPPORTED => "the vehicle does not support this item's command",
        MAV_MISSION_NO_SPACE => "the mission has more items than the vehicle can store; shorten it",
        MAV_MISSION_INVALID => "one of the item's parameters is invalid",
        MAV_MISSION_INVALID_PARAM1 => "param1 of the item is invalid",
        MAV_MISSION_INVALID_PARAM2 => "param2 of the item is invalid",
        MAV_MISSION_INVALID_PARAM3 => "param3 of the item is invalid",
        MAV_MISSION_INVALID_PARAM4 => "param4 of the item is invalid",
        MAV_MISSION_INVALID_PARAM5_X => "the item's latitude (x) is invalid",
        MAV_MISSION_INVALID_PARAM6_Y => "the item's longitude (y) is invalid",
        MAV_MISSION_INVALID_PARAM7 => "the item's altitude (z) is invalid",
        MAV_MISSION_INVALID_SEQUENCE => "an item arrived out of sequence",
        MAV_MISSION_DENIED => "the vehicle denies mission changes now (is it armed or busy?)",
        MAV_MISSION_OPERATION_CANCELLED => "the vehicle cancelled the operation",
    }
}
