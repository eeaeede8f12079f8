//! What every mission-protocol state machine shares: the actions it asks for, the interface
//! the driver calls, and the bookkeeping of one transfer (`Exchange`: the retry clock, the
//! end, the errors it names).
//!
//! A machine never touches a socket or reads a clock: it is fed each relevant message and the
//! current time, and tells the driver what to send. Tests drive every fault with a fake clock.

use std::time::{Duration, Instant};

use mavlink::dialects::common::{MavMessage, MavMissionResult, MavMissionType};

use super::error::{LinkError, Operation};
use super::rtt::{self, RttEstimator};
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
    /// A new one-line status of the operation ([`Progress::status`](crate::progress::Progress::status)).
    Status(String),
    /// A line for the operator ([`Progress::note`](crate::progress::Progress::note)).
    Note(String),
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

    /// The operator interrupted the operation at `now` (Ctrl-C): what the machine makes of it.
    /// A mission transfer simply ends with [`LinkError::Interrupted`]; a flight watch keeps
    /// what it recorded.
    fn on_interrupt(&mut self, _now: Instant) -> Vec<Action<Self::Output>> {
        vec![Action::Done(Err(LinkError::Interrupted {
            operation: self.operation(),
        }))]
    }

    /// Turn an error from outside the machine (the link failed) into this transfer's error,
    /// e.g. to say that an interrupted upload may have left a partial mission.
    fn abort(&self, cause: LinkError) -> LinkError {
        cause
    }

    /// The link's round-trip estimate as this transfer measured it, to seed the next one.
    fn rtt(&self) -> RttEstimator;

    /// Start from an estimate measured earlier on the same link (call before [`Transfer::start`]).
    fn seed_rtt(&mut self, rtt: RttEstimator);
}

/// Timeout and retry policy of a transfer.
///
/// The wait before sending again adapts to the link ([`RttEstimator`]) between `floor` and
/// `timeout`; `floor == timeout` is a fixed timer. Patience is counted in time, not in sends,
/// so that a short adaptive timer does not make mavplan give up sooner: a wait fails after
/// `(retries + 1) × timeout` without progress, however many sends that took.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timing {
    /// The longest wait for an answer, and the wait before the link's round trip is known.
    pub timeout: Duration,
    /// Patience: `(retries + 1) × timeout` without progress ends a transfer; also the most
    /// NACKs in a row taken for stale ones.
    pub retries: u32,
    /// The shortest wait for an answer.
    pub floor: Duration,
}

impl Default for Timing {
    /// mavplan's defaults, as docs/mavlink.md states them: 20–1500 ms, 5 retries.
    fn default() -> Self {
        Timing {
            timeout: Duration::from_millis(1500),
            retries: 5,
            floor: rtt::DEFAULT_FLOOR,
        }
    }
}

impl Timing {
    /// How long a transfer waits without progress before it fails.
    pub fn patience(&self) -> Duration {
        self.timeout * (self.retries + 1)
    }

    /// A round-trip estimator with this timing's clamps.
    pub fn estimator(&self) -> RttEstimator {
        RttEstimator::new(self.floor, self.timeout)
    }
}

/// What the clock reaching a transfer's deadline means ([`Exchange::tick`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Tick {
    /// Nothing yet: the wait has not run out (or the transfer is over).
    Wait,
    /// The wait ran out with patience left: send the awaited message's cause again.
    Resend,
    /// Patience ran out: the transfer fails ([`Exchange::timeout`]).
    GiveUp,
}

/// The bookkeeping every transfer keeps the same way: whom it talks to, the link's round-trip
/// estimate, the one answer it awaits (its deadline, how often its cause went, whether the
/// answer will be a clean round-trip sample), its patience, and whether it is over; and the
/// errors and closing messages that follow from them. Each machine keeps its own rules (what
/// it resends, which answers end it) and asks this for the rest, so a transfer that is over
/// never has a deadline. A machine that keeps several requests in flight (the windowed
/// download) times them itself ([`Exchange::stop_waiting`]) and uses this for the estimate
/// and the patience.
#[derive(Debug, Clone)]
pub(crate) struct Exchange {
    operation: Operation,
    target: Address,
    timing: Timing,
    rtt: RttEstimator,
    /// When the awaited answer is overdue; `None`: nothing awaited this way.
    deadline: Option<Instant>,
    /// The last progress: patience counts from here.
    since: Option<Instant>,
    /// When the awaited answer's cause last went.
    sent: Option<Instant>,
    /// How many times it went.
    tries: u32,
    /// Whether the answer can only answer one send (Karn's rule).
    clean: bool,
    /// NACKs taken for stale ones since the last progress.
    nacks: u32,
    over: bool,
    /// The list this transfer moves: its closing MISSION_ACK says so.
    mission_type: MavMissionType,
}

impl Exchange {
    /// A transfer of kind `operation` with `target`, not started.
    pub(crate) fn new(operation: Operation, target: Address, timing: Timing) -> Self {
        Exchange {
            operation,
            target,
            timing,
            rtt: timing.estimator(),
            deadline: None,
            since: None,
            sent: None,
            tries: 0,
            clean: false,
            nacks: 0,
            over: false,
            mission_type: wire::MISSION,
        }
    }

    /// The same transfer for the list `mission_type` (the default is the mission).
    pub(crate) fn of_type(mut self, mission_type: MavMissionType) -> Self {
        self.mission_type = mission_type;
        self
    }

    /// The timeout and retry policy.
    pub(crate) fn timing(&self) -> Timing {
        self.timing
    }

    /// The list this transfer moves.
    pub(crate) fn mission_type(&self) -> MavMissionType {
        self.mission_type
    }

    /// The vehicle's address.
    pub(crate) fn target(&self) -> Address {
        self.target
    }

    /// The link's round-trip estimate as this transfer has it.
    pub(crate) fn rtt(&self) -> RttEstimator {
        self.rtt
    }

    /// Start from an estimate measured earlier on the same link (under this transfer's clamps).
    pub(crate) fn seed_rtt(&mut self, rtt: RttEstimator) {
        self.rtt = rtt.clamped(self.timing.floor, self.timing.timeout);
    }

    /// The estimate, for a machine that times its own requests.
    pub(crate) fn rtt_mut(&mut self) -> &mut RttEstimator {
        &mut self.rtt
    }

    /// The transfer (re)starts at `now`: its first message went out and the answer is awaited.
    pub(crate) fn begin(&mut self, now: Instant) {
        self.over = false;
        self.progress(now);
        self.await_answer(now);
    }

    /// The awaited answer came at `now` and the next message went at once: a round-trip
    /// sample if the answer could only answer one send, progress, and a new wait.
    pub(crate) fn arm(&mut self, now: Instant) {
        if let (true, Some(sent)) = (self.clean, self.sent) {
            self.rtt.sample(now.saturating_duration_since(sent));
        }
        self.progress(now);
        self.await_answer(now);
    }

    /// Progress at `now` (something new arrived): patience counts again from here.
    pub(crate) fn progress(&mut self, now: Instant) {
        self.since = Some(now);
        self.nacks = 0;
    }

    /// The awaited answer's cause went again for another reason than a timeout (the vehicle
    /// asked twice): its answer is no clean sample any more.
    pub(crate) fn taint(&mut self) {
        self.clean = false;
    }

    /// The machine times its requests itself from now on; the patience still holds.
    pub(crate) fn stop_waiting(&mut self) {
        self.deadline = None;
        self.sent = None;
    }

    fn await_answer(&mut self, now: Instant) {
        self.sent = Some(now);
        self.tries = 1;
        self.clean = true;
        self.deadline = Some(now + self.rtt.rto());
    }

    fn resent(&mut self, now: Instant) {
        self.tries += 1;
        self.clean = false;
        self.sent = Some(now);
        self.deadline = Some(now + self.rtt.rto());
    }

    /// Whether the transfer has ended (it then ignores everything).
    pub(crate) fn is_over(&self) -> bool {
        self.over
    }

    /// When patience runs out, if the transfer has started and is not over.
    pub(crate) fn patience_end(&self) -> Option<Instant> {
        match (self.over, self.since) {
            (false, Some(since)) => Some(since + self.timing.patience()),
            _ => None,
        }
    }

    /// Whether patience has run out at `now`.
    pub(crate) fn out_of_patience(&self, now: Instant) -> bool {
        self.patience_end().is_some_and(|end| now >= end)
    }

    /// When the transfer next needs a tick; `None` once it is over.
    pub(crate) fn deadline(&self) -> Option<Instant> {
        let end = self.patience_end()?;
        Some(self.deadline.map_or(end, |d| d.min(end)))
    }

    /// The clock reached `now`: whether to wait, resend, or give up. A resend backs the
    /// timeout off and makes the answer no clean sample.
    pub(crate) fn tick(&mut self, now: Instant) -> Tick {
        if self.over || self.deadline().is_none_or(|d| now < d) {
            Tick::Wait
        } else if self.out_of_patience(now) {
            Tick::GiveUp
        } else if self.deadline.is_none() {
            Tick::Wait
        } else {
            self.rtt.back_off();
            self.resent(now);
            Tick::Resend
        }
    }

    /// Take a NACK at `now` for a stale one and send again at once, if fewer than `retries`
    /// were taken since the last progress; `false`: believe it.
    pub(crate) fn spend_try(&mut self, now: Instant) -> bool {
        if self.nacks >= self.timing.retries {
            return false;
        }
        self.nacks += 1;
        if self.deadline.is_some() {
            self.resent(now);
        }
        true
    }

    /// The error of a wait for `waiting_for` that outlasted the patience.
    pub(crate) fn timeout(&self, waiting_for: String) -> LinkError {
        self.timeout_after(self.tries, waiting_for)
    }

    /// The same, for a wait whose cause went `tries` times.
    pub(crate) fn timeout_after(&self, tries: u32, waiting_for: String) -> LinkError {
        LinkError::Timeout {
            operation: self.operation,
            waiting_for,
            tries,
            waited: self.timing.patience(),
        }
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
        self.deadline = None;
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
        let mut out = vec![Action::Send(wire::ack(self.target, ack, self.mission_type))];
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
    use crate::link::testkit::{acks_sent, adaptive, timing, Clock, VEHICLE};

    #[test]
    fn a_fixed_timer_resends_each_timeout_and_gives_up_after_the_patience() {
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
        // Progress gives the patience back.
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

    #[test]
    fn clean_answers_teach_the_timer_the_round_trip() {
        // 20 ms floor, 1500 ms ceiling, answers 100 ms after each send.
        let clock = Clock::new();
        let mut x = Exchange::new(Operation::Download, VEHICLE, adaptive());
        x.begin(clock.at(0));
        assert_eq!(
            x.deadline(),
            Some(clock.at(500)),
            "no sample yet: rtt::INITIAL"
        );
        let mut t = 0;
        for _ in 0..40 {
            t += 100;
            x.arm(clock.at(t));
        }
        let rto = x.deadline().unwrap() - clock.at(t);
        assert!(
            rto >= Duration::from_millis(100) && rto < Duration::from_millis(120),
            "{rto:?}"
        );
    }

    #[test]
    fn karns_rule_an_answer_after_a_resend_is_no_sample() {
        let clock = Clock::new();
        let mut x = Exchange::new(Operation::Download, VEHICLE, adaptive());
        x.begin(clock.at(0));
        x.arm(clock.at(50)); // sample 50 ms: RTO 150
        let before = x.rtt();
        assert_eq!(x.tick(clock.at(200)), Tick::Resend);
        // The answer 1 ms after the resend could answer either send: no sample of 1 ms (or
        // of 201 ms), and the back-off stays until a clean sample.
        x.arm(clock.at(201));
        assert_eq!(x.rtt().srtt(), before.srtt());
        assert_eq!(x.deadline(), Some(clock.at(201 + 300)), "backed off ×2");
        // The duplicate-request taint works the same way.
        x.taint();
        x.arm(clock.at(260));
        assert_eq!(x.rtt().srtt(), before.srtt());
        // A clean answer (80 ms) is a sample again and ends the back-off (×2 would be 300 ms).
        x.arm(clock.at(340));
        assert_ne!(x.rtt().srtt(), before.srtt());
        assert!(x.deadline().unwrap() - clock.at(340) < Duration::from_millis(200));
    }

    #[test]
    fn repeated_timeouts_back_off_but_patience_is_time() {
        let clock = Clock::new();
        let t = adaptive(); // 1500 ms ceiling, 5 retries: 9 s of patience
        let mut x = Exchange::new(Operation::Download, VEHICLE, t);
        x.begin(clock.at(0));
        x.arm(clock.at(10)); // sample 10 ms: RTO = 10 + 4·5 = 30 ms
        let mut sends = vec![10];
        let now = loop {
            let at = (x.deadline().unwrap() - clock.at(0)).as_millis() as u64;
            match x.tick(clock.at(at)) {
                Tick::Resend => sends.push(at),
                Tick::GiveUp => break at,
                Tick::Wait => unreachable!("ticked at its own deadline"),
            }
        };
        let gaps: Vec<u64> = sends.windows(2).map(|w| w[1] - w[0]).collect();
        assert_eq!(
            &gaps[..5],
            [30, 60, 120, 240, 240],
            "doubling three times, then steady"
        );
        assert_eq!(now, 10 + 9000, "gives up after (retries + 1) × timeout");
        assert!(matches!(
            x.timeout("x".to_string()),
            LinkError::Timeout { waited, .. } if waited == Duration::from_secs(9)
        ));
    }

    #[test]
    fn stale_nacks_are_taken_up_to_retries_in_a_row() {
        let clock = Clock::new();
        let mut x = Exchange::new(Operation::Clear, VEHICLE, timing()); // 3 retries
        x.begin(clock.at(0));
        assert!(x.spend_try(clock.at(1)));
        assert!(x.spend_try(clock.at(2)));
        assert!(x.spend_try(clock.at(3)));
        assert!(
            !x.spend_try(clock.at(4)),
            "the fourth NACK in a row is believed"
        );
        x.arm(clock.at(5));
        assert!(x.spend_try(clock.at(6)), "progress forgives");
    }
}
