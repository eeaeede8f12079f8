//! What every mission-protocol state machine shares: the actions it asks for, the interface
//! the driver calls, and the bookkeeping of one transfer (`Exchange`: the retry clock, the
//! end, the errors it names).
//!
//! A machine never touches a socket or reads a clock: it is fed each relevant message and the
//! current time, and tells the driver what to send. Tests drive every fault with a fake clock.

use std::time::{Duration, Instant};

use mavlink::dialects::common::{MavMessage, MavMissionResult};

use super::error::{LinkError, Operation};
use super::wire::{self, Address};

/// What a state machine asks its driver to do.
// Most actions are sends, consumed at once: boxing the message would only add an allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum Action<T> {
    /// Send this message to the vehicle.
    Send(MavMessage),
    /// `done` of `total` items are through (the driver reports it as progress).
    Progress {
        /// Items transferred so far.
        done: usize,
        /// Items in the whole transfer.
        total: usize,
    },
    /// The transfer is over: its result. The machine does nothing after this.
    Done(Result<T, LinkError>),
}

/// A mission-protocol transfer (upload, download, clear) as a state machine.
pub trait Transfer {
    /// What a successful transfer yields.
    type Output;

    /// Which operation this is, for error messages.
    fn operation(&self) -> Operation;

    /// Begin at `now`: the first messages to send.
    fn start(&mut self, now: Instant) -> Vec<Action<Self::Output>>;

    /// A message from the target vehicle (the driver has dropped other systems' traffic and
    /// messages addressed to other systems). Unrelated messages yield no actions.
    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<Self::Output>>;

    /// A message from the target vehicle that the common dialect cannot decode (e.g. a
    /// MAV_CMD it does not know). Most machines ignore it; a download cannot.
    fn on_undecodable(
        &mut self,
        _message_id: u32,
        _detail: &str,
        _now: Instant,
    ) -> Vec<Action<Self::Output>> {
        Vec::new()
    }

    /// The clock reached `now`; retries and timeouts happen here.
    fn on_tick(&mut self, now: Instant) -> Vec<Action<Self::Output>>;

    /// When the machine next needs [`Transfer::on_tick`]; `None` once it is done.
    fn deadline(&self) -> Option<Instant>;

    /// Turn an error from outside the machine (the link failed) into this transfer's error,
    /// e.g. to say that an interrupted upload may have left a partial mission.
    fn abort(&self, cause: LinkError) -> LinkError {
        cause
    }
}

/// Timeout and retry policy of a transfer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timing {
    /// How long to wait for an answer before sending again.
    pub timeout: Duration,
    /// How many times to send again before giving up.
    pub retries: u32,
}

impl Default for Timing {
    /// mavplan's defaults, as docs/mavlink.md states them: 1500 ms, 5 retries.
    fn default() -> Self {
        Timing {
            timeout: Duration::from_millis(1500),
            retries: 5,
        }
    }
}

/// One pending wait: its deadline and how many times the awaited message's cause was sent.
///
/// `tries` starts at 1 when something new is awaited and grows with each resend; once it passes
/// `retries + 1` the wait has failed. So a silent vehicle fails a wait within
/// `(retries + 1) × timeout` of the last progress.
#[derive(Debug, Clone)]
struct Retry {
    timing: Timing,
    deadline: Option<Instant>,
    tries: u32,
}

impl Retry {
    /// An idle retry clock.
    fn new(timing: Timing) -> Self {
        Retry {
            timing,
            deadline: None,
            tries: 0,
        }
    }

    /// Something new is awaited from `now` on (the first send of it happened).
    fn arm(&mut self, now: Instant) {
        self.tries = 1;
        self.deadline = Some(now + self.timing.timeout);
    }

    /// Whether the wait has run out at `now`.
    fn expired(&self, now: Instant) -> bool {
        self.deadline.is_some_and(|d| now >= d)
    }

    /// Take one more try (the caller resends) if any is left; `false` means give up.
    fn retry(&mut self, now: Instant) -> bool {
        if self.tries > self.timing.retries {
            return false;
        }
        self.tries += 1;
        self.deadline = Some(now + self.timing.timeout);
        true
    }

    /// Nothing is awaited any more.
    fn stop(&mut self) {
        self.deadline = None;
    }

    /// The current deadline.
    fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// How many sends the current wait has had.
    #[cfg(test)]
    fn tries(&self) -> u32 {
        self.tries
    }

    /// The timeout error for the current wait.
    fn timeout_error(&self, operation: Operation, waiting_for: String) -> LinkError {
        LinkError::Timeout {
            operation,
            waiting_for,
            tries: self.tries,
            timeout: self.timing.timeout,
        }
    }
}

/// What the clock reaching a transfer's deadline means ([`Exchange::tick`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Tick {
    /// Nothing yet: the wait has not run out (or the transfer is over).
    Wait,
    /// The wait ran out and a try was left, now taken: send the awaited message's cause again.
    Resend,
    /// The wait ran out with every try spent: the transfer fails ([`Exchange::timeout`]).
    GiveUp,
}

/// The bookkeeping every transfer keeps the same way: whom it talks to, the retry clock of the
/// one thing it awaits, and whether it is over; and the errors and closing messages that follow
/// from them. Each machine keeps its own rules (what it resends, which answers end it) and asks
/// this for the rest, so a transfer that is over never has a deadline.
#[derive(Debug, Clone)]
pub(crate) struct Exchange {
    operation: Operation,
    target: Address,
    retry: Retry,
    over: bool,
}

impl Exchange {
    /// A transfer of kind `operation` with `target`, not started.
    pub(crate) fn new(operation: Operation, target: Address, timing: Timing) -> Self {
        Exchange {
            operation,
            target,
            retry: Retry::new(timing),
            over: false,
        }
    }

    /// The vehicle's address.
    pub(crate) fn target(&self) -> Address {
        self.target
    }

    /// The transfer (re)starts at `now`: its first message went out and the answer is awaited.
    pub(crate) fn begin(&mut self, now: Instant) {
        self.over = false;
        self.retry.arm(now);
    }

    /// Progress at `now`: something new is awaited, with every try available again.
    pub(crate) fn arm(&mut self, now: Instant) {
        self.retry.arm(now);
    }

    /// Whether the transfer has ended (it then ignores everything).
    pub(crate) fn is_over(&self) -> bool {
        self.over
    }

    /// When the transfer next needs a tick; `None` once it is over.
    pub(crate) fn deadline(&self) -> Option<Instant> {
        self.retry.deadline()
    }

    /// The clock reached `now`: whether to wait, resend, or give up.
    pub(crate) fn tick(&mut self, now: Instant) -> Tick {
        if self.over || !self.retry.expired(now) {
            Tick::Wait
        } else if self.retry.retry(now) {
            Tick::Resend
        } else {
            Tick::GiveUp
        }
    }

    /// Spend one try at `now` without waiting for the deadline (an answer that may be stale
    /// costs one); `false` when none is left.
    pub(crate) fn spend_try(&mut self, now: Instant) -> bool {
        self.retry.retry(now)
    }

    /// The error of a wait for `waiting_for` that outlasted every try.
    pub(crate) fn timeout(&self, waiting_for: String) -> LinkError {
        self.retry.timeout_error(self.operation, waiting_for)
    }

    /// The vehicle refused the transfer with `result` (at item `seq`, if one was in play).
    pub(crate) fn rejected(&self, seq: Option<u16>, result: MavMissionResult) -> LinkError {
        LinkError::Rejected {
            operation: self.operation,
            seq,
            result,
        }
    }

    /// The vehicle broke the mission protocol: `detail` says how.
    pub(crate) fn protocol(&self, detail: String) -> LinkError {
        LinkError::Protocol {
            operation: self.operation,
            detail,
        }
    }

    /// End the transfer with `result`, sending nothing more.
    pub(crate) fn finish<T>(&mut self, result: Result<T, LinkError>) -> Vec<Action<T>> {
        self.over = true;
        self.retry.stop();
        vec![Action::Done(result)]
    }

    /// End the transfer with `result` after telling the vehicle MISSION_ACK(`ack`): ACCEPTED
    /// completes a download, OPERATION_CANCELLED tells the vehicle to stop waiting for us
    /// (mavlink.io: a ground station cancels this way).
    pub(crate) fn finish_with_ack<T>(
        &mut self,
        ack: MavMissionResult,
        result: Result<T, LinkError>,
    ) -> Vec<Action<T>> {
        let mut out = vec![Action::Send(wire::ack(self.target, ack))];
        out.extend(self.finish(result));
        out
    }

    /// End the transfer with `cause`, cancelling it on the vehicle's side too.
    pub(crate) fn cancel<T>(&mut self, cause: LinkError) -> Vec<Action<T>> {
        self.finish_with_ack(
            MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
            Err(cause),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn retry_gives_up_after_retries_plus_one_timeouts() {
        let t0 = Instant::now();
        let ms = Duration::from_millis;
        let mut r = Retry::new(Timing {
            timeout: ms(100),
            retries: 2,
        });
        assert!(!r.expired(t0));
        r.arm(t0);
        assert!(!r.expired(t0 + ms(99)));
        assert!(r.expired(t0 + ms(100)));
        assert!(r.retry(t0 + ms(100)));
        assert!(r.retry(t0 + ms(200)));
        assert_eq!(r.tries(), 3);
        assert!(r.expired(t0 + ms(300)));
        assert!(!r.retry(t0 + ms(300)));
        r.stop();
        assert!(r.deadline().is_none());
    }

    #[test]
    fn an_exchange_ticks_wait_resend_give_up_and_nothing_once_over() {
        use crate::link::testkit::{acks_sent, timing, Clock, VEHICLE};
        let clock = Clock::new();
        let mut x = Exchange::new(Operation::Clear, VEHICLE, timing());
        x.begin(clock.at(0));
        assert_eq!(x.tick(clock.at(99)), Tick::Wait);
        let ticks: Vec<Tick> = [100, 200, 300, 400].map(|t| x.tick(clock.at(t))).into();
        assert_eq!(
            ticks,
            [Tick::Resend, Tick::Resend, Tick::Resend, Tick::GiveUp]
        );
        assert!(matches!(
            x.timeout("an answer".to_string()),
            LinkError::Timeout { tries: 4, .. }
        ));
        // Progress gives every try back.
        x.arm(clock.at(400));
        assert_eq!(x.tick(clock.at(500)), Tick::Resend);
        let out = x.cancel::<()>(x.protocol("nonsense".to_string()));
        assert!(acks_sent(
            &out,
            MavMissionResult::MAV_MISSION_OPERATION_CANCELLED
        ));
        assert!(matches!(
            out.last(),
            Some(Action::Done(Err(LinkError::Protocol { .. })))
        ));
        assert!(x.is_over() && x.deadline().is_none());
        assert_eq!(x.tick(clock.at(10_000)), Tick::Wait);
        // Restarting makes it live again.
        x.begin(clock.at(20_000));
        assert!(!x.is_over() && x.deadline().is_some());
    }
}
