//! Clearing the vehicle's mission as a state machine: MISSION_CLEAR_ALL, resent until the
//! vehicle's MISSION_ACK(ACCEPTED) arrives. A NACK is taken for a late answer to an
//! earlier upload and the clear goes again, `retries` times in a row; the next NACK is believed.

use std::time::Instant;

use mavlink::dialects::common::{MavMessage, MavMissionResult};

use super::error::Operation;
use super::machine::{Action, Exchange, Tick, Timing, Transfer};
use super::rtt::RttEstimator;
use super::wire::{self, Address};
use crate::mission::MissionKind;

/// The clear state machine.
#[derive(Debug)]
pub struct Clear {
    exchange: Exchange,
    sends: u32,
}

impl Clear {
    /// A clear of `target`'s mission (fence and rally points are left alone).
    pub fn new(target: Address, timing: Timing) -> Clear {
        Clear::of_kind(MissionKind::Mission, target, timing)
    }

    /// A clear of `target`'s list `kind` alone: MISSION_CLEAR_ALL and the ACK it waits for
    /// carry its `mission_type` (ArduPilot clears only that list).
    pub fn of_kind(kind: MissionKind, target: Address, timing: Timing) -> Clear {
        Clear {
            exchange: Exchange::new(Operation::Clear, target, timing)
                .of_type(wire::mission_type(kind)),
            sends: 0,
        }
    }

    /// How many times MISSION_CLEAR_ALL went out.
    pub fn sends(&self) -> u32 {
        self.sends
    }

    fn send(&mut self) -> Action<()> {
        self.sends += 1;
        Action::Send(wire::clear_all(
            self.exchange.target(),
            self.exchange.mission_type(),
        ))
    }
}

impl Transfer for Clear {
    type Output = ();

    fn operation(&self) -> Operation {
        Operation::Clear
    }

    fn start(&mut self, now: Instant) -> Vec<Action<()>> {
        self.exchange.begin(now);
        vec![self.send()]
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<()>> {
        let MavMessage::MISSION_ACK(a) = msg else {
            return Vec::new();
        };
        if self.exchange.is_over()
            || wire::foreign(self.exchange.mission_type(), a.mission_type).is_some()
        {
            return Vec::new();
        }
        match a.mavtype {
            MavMissionResult::MAV_MISSION_ACCEPTED => {
                self.exchange.arm(now); // the round trip, for the next transfer
                self.exchange.finish(Ok(()))
            }
            // Left over from an upload that crossed a lost request; not an answer to the clear.
            MavMissionResult::MAV_MISSION_INVALID_SEQUENCE => Vec::new(),
            // A NACK may be a late answer to an earlier upload (ArduPilot answers items repeated
            // after an upload with ERROR): it costs one try and the clear goes again.
            _ if self.exchange.spend_try(now) => vec![self.send()],
            result => {
                let e = self.exchange.rejected(None, result);
                self.exchange.finish(Err(e))
            }
        }
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<()>> {
        match self.exchange.tick(now) {
            Tick::Wait => Vec::new(),
            Tick::Resend => vec![self.send()],
            Tick::GiveUp => {
                let e = self
                    .exchange
                    .timeout("MISSION_ACK after MISSION_CLEAR_ALL".to_string());
                self.exchange.finish(Err(e))
            }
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::testkit::*;
    use crate::link::LinkError;
    use mavlink::dialects::common::{MavMissionResult as R, MavMissionType};

    fn clear() -> Clear {
        Clear::new(VEHICLE, timing())
    }

    fn clears(actions: &[Action<()>]) -> usize {
        sent(actions)
            .into_iter()
            .filter(|m| matches!(m, MavMessage::MISSION_CLEAR_ALL(c) if c.target_system == 1 && c.mission_type == wire::MISSION))
            .count()
    }

    #[test]
    fn clear_is_resent_until_acked() {
        let clock = Clock::new();
        let mut c = clear();
        assert_eq!(clears(&c.start(clock.at(0))), 1);
        assert_eq!(clears(&c.on_tick(clock.at(100))), 1);
        // A fence ACK or an INVALID_SEQUENCE is not the answer.
        let fence = ack_of(
            R::MAV_MISSION_ACCEPTED,
            MavMissionType::MAV_MISSION_TYPE_FENCE,
        );
        assert!(c.on_message(&fence, clock.at(120)).is_empty());
        assert!(c
            .on_message(&ack(R::MAV_MISSION_INVALID_SEQUENCE), clock.at(121))
            .is_empty());
        assert!(ended(c.on_message(&ack(R::MAV_MISSION_ACCEPTED), clock.at(150))).is_ok());
        assert_eq!(c.sends(), 2);
        assert!(c.deadline().is_none());
    }

    #[test]
    fn refused_clear_names_the_result() {
        let (clock, mut c) = started(clear());
        // Each NACK costs a try (3 retries): the fourth is believed.
        for t in 1..4 {
            assert_eq!(
                clears(&c.on_message(&ack(R::MAV_MISSION_DENIED), clock.at(t))),
                1
            );
        }
        let err = failed(c.on_message(&ack(R::MAV_MISSION_DENIED), clock.at(6)));
        assert!(err.to_string().contains("MAV_MISSION_DENIED"), "{err}");
    }

    #[test]
    fn silent_vehicle_fails_after_retries_plus_one_timeouts() {
        let (clock, mut c) = started(clear());
        let (t, r) = tick_until_done(&mut c, &clock, 1..1000, |_| {}).unwrap();
        assert_eq!((t, c.sends()), (400, 4));
        assert!(matches!(r, Err(LinkError::Timeout { .. })));
    }
}
