//! What every mission-protocol state machine shares: the actions it asks for, the interface
//! the driver calls, and the retry clock.
//!
//! A machine never touches a socket or reads a clock: it is fed each relevant message and the
//! current time, and tells the driver what to send. Tests drive every fault with a fake clock.

use std::time::{Duration, Instant};

use mavlink::dialects::common::MavMessage;

use super::error::{LinkError, Operation};

/// What a state machine asks its driver to do.
// Most actions are sends, consumed at once: boxing the message would only add an allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug)]
pub enum Action<T> {
    /// Send this message to the vehicle.
    Send(MavMessage),
    /// `done` of `total` items are through (for a progress bar).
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
    /// mavplan's defaults (DESIGN §8): 1500 ms, 5 retries.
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
pub(crate) struct Retry {
    timing: Timing,
    deadline: Option<Instant>,
    tries: u32,
}

impl Retry {
    /// An idle retry clock.
    pub(crate) fn new(timing: Timing) -> Self {
        Retry {
            timing,
            deadline: None,
            tries: 0,
        }
    }

    /// Something new is awaited from `now` on (the first send of it happened).
    pub(crate) fn arm(&mut self, now: Instant) {
        self.tries = 1;
        self.deadline = Some(now + self.timing.timeout);
    }

    /// Whether the wait has run out at `now`.
    pub(crate) fn expired(&self, now: Instant) -> bool {
        self.deadline.is_some_and(|d| now >= d)
    }

    /// Take one more try (the caller resends) if any is left; `false` means give up.
    pub(crate) fn retry(&mut self, now: Instant) -> bool {
        if self.tries > self.timing.retries {
            return false;
        }
        self.tries += 1;
        self.deadline = Some(now + self.timing.timeout);
        true
    }

    /// Nothing is awaited any more.
    pub(crate) fn stop(&mut self) {
        self.deadline = None;
    }

    /// The current deadline.
    pub(crate) fn deadline(&self) -> Option<Instant> {
        self.deadline
    }

    /// How many sends the current wait has had.
    #[cfg(test)]
    pub(crate) fn tries(&self) -> u32 {
        self.tries
    }

    /// The timeout error for the current wait.
    pub(crate) fn timeout_error(&self, operation: Operation, waiting_for: String) -> LinkError {
        LinkError::Timeout {
            operation,
            waiting_for,
            tries: self.tries,
            timeout: self.timing.timeout,
        }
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
}
