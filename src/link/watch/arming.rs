//! The arming sequence of the flight watch (`--arm`): a copter switched to GUIDED, armed,
//! started with MISSION_START; a plane switched to AUTO, armed, started. Each command goes
//! with its own retry clock; a refused ARM is asked again every [`ARM_RETRY`] within
//! `arm_wait`; before every ARM, and every resent one, the vehicle must still say it is
//! disarmed and on the ground.

use std::time::Instant;

use mavlink::dialects::common::{MavCmd, MavMessage, MavModeFlag, MavResult, COMMAND_LONG_DATA};

use super::{Watch, AIRBORNE_M, ARM_RETRY};
use crate::flight::{mode, mode_name, Flight};
use crate::link::error::{LinkError, Operation};
use crate::link::machine::{Action, Exchange};
use crate::mission::Vehicle;

/// One command of the arming sequence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Step {
    SetMode(u32),
    Arm,
    StartMission,
}

/// The command in flight and its retry clock.
#[derive(Debug)]
pub(super) struct Pending {
    pub(super) step: Step,
    pub(super) exchange: Exchange,
    pub(super) confirmation: u8,
}

impl Watch {
    /// Why the vehicle, as it last reported itself, is not one to arm: already armed, or more
    /// than [`AIRBORNE_M`] above home (it may be in the air).
    pub(super) fn not_on_ground(&self) -> Option<String> {
        if self.armed == Some(true) {
            return Some(
                "the vehicle is already armed; mavplan arms only a disarmed vehicle on the \
                 ground (leave out --arm to watch a flight someone else started)"
                    .to_string(),
            );
        }
        let rel = self.rel_alt_m.unwrap_or(0.0);
        (rel.abs() > AIRBORNE_M).then(|| {
            format!(
                "the vehicle reports {rel:.1} m above home, so it may be in the air; mavplan \
                 arms only a vehicle on the ground"
            )
        })
    }

    /// The arming sequence: begin it once the vehicle's state is known, send its next step.
    pub(super) fn advance(&mut self, now: Instant) -> Vec<Action<Flight>> {
        if self.over || !self.opts.arm || self.pending.is_some() {
            return Vec::new();
        }
        if self.arming_since.is_none() {
            if self.armed.is_none() || self.rel_alt_m.is_none() {
                return Vec::new(); // the vehicle's state is not known yet
            }
            if let Some(why) = self.not_on_ground() {
                return self.fail(LinkError::WillNotArm { why });
            }
            self.arming_since = Some(now);
            self.steps = match self.vehicle() {
                Vehicle::Copter => [
                    Step::SetMode(mode::copter::GUIDED),
                    Step::Arm,
                    Step::StartMission,
                ],
                Vehicle::Plane => [
                    Step::SetMode(mode::plane::AUTO),
                    Step::Arm,
                    Step::StartMission,
                ],
            }
            .into();
        }
        if self.retry_at.is_some_and(|t| now < t) {
            return Vec::new();
        }
        self.retry_at = None;
        let Some(step) = self.steps.front().copied() else {
            return Vec::new();
        };
        // Checked again before every ARM (a retry included): the state may have changed
        // since the sequence began.
        if step == Step::Arm {
            if let Some(why) = self.not_on_ground() {
                return self.fail(LinkError::WillNotArm { why });
            }
        }
        let mut exchange = Exchange::new(Operation::Flight, self.target, self.timing);
        exchange.seed_rtt(self.rtt);
        exchange.begin(now);
        self.pending = Some(Pending {
            step,
            exchange,
            confirmation: 0,
        });
        self.said = None;
        vec![Action::Send(self.command(step, 0))]
    }

    pub(super) fn command(&self, step: Step, confirmation: u8) -> MavMessage {
        let (command, p1, p2) = match step {
            Step::SetMode(m) => (
                MavCmd::MAV_CMD_DO_SET_MODE,
                MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits() as f32,
                m as f32,
            ),
            Step::Arm => (MavCmd::MAV_CMD_COMPONENT_ARM_DISARM, 1.0, 0.0),
            Step::StartMission => (MavCmd::MAV_CMD_MISSION_START, 0.0, 0.0),
        };
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: p1,
            param2: p2,
            param3: 0.0,
            param4: 0.0,
            param5: 0.0,
            param6: 0.0,
            param7: 0.0,
            command,
            target_system: self.target.0,
            target_component: self.target.1,
            confirmation,
        })
    }

    pub(super) fn step_words(&self, step: Step) -> String {
        match step {
            Step::SetMode(m) => format!("the switch to {}", mode_name(self.vehicle(), m)),
            Step::Arm => "to arm".to_string(),
            Step::StartMission => "the mission start".to_string(),
        }
    }

    pub(super) fn on_ack(
        &mut self,
        command: MavCmd,
        result: MavResult,
        now: Instant,
    ) -> Vec<Action<Flight>> {
        let Some(p) = self.pending.as_mut() else {
            return Vec::new();
        };
        if !same_command(p.step, command) {
            return Vec::new();
        }
        match result {
            MavResult::MAV_RESULT_ACCEPTED => {
                p.exchange.arm(now);
                self.rtt = p.exchange.rtt();
                self.pending = None;
                self.steps.pop_front();
                let mut out = Vec::new();
                if self.steps.is_empty() {
                    out.push(Action::Note("mission started".to_string()));
                }
                out.extend(self.advance(now));
                out
            }
            MavResult::MAV_RESULT_IN_PROGRESS => {
                p.exchange.progress(now);
                Vec::new()
            }
            refusal => {
                let step = p.step;
                self.pending = None;
                let words = self.step_words(step);
                let since = self.arming_since.unwrap_or(now);
                if step == Step::Arm && now + ARM_RETRY < since + self.opts.arm_wait {
                    self.retry_at = Some(now + ARM_RETRY);
                    let why = self.said.clone().unwrap_or_else(|| format!("{refusal:?}"));
                    return vec![Action::Note(format!(
                        "the vehicle refused {words} ({why}); asking again in {} s",
                        ARM_RETRY.as_secs()
                    ))];
                }
                let result = if step == Step::Arm {
                    format!(
                        "{refusal:?}, for {} s",
                        now.saturating_duration_since(since).as_secs()
                    )
                } else {
                    format!("{refusal:?}")
                };
                let text = self.said.clone();
                self.fail(LinkError::CommandRefused {
                    command: words,
                    result,
                    text,
                })
            }
        }
    }
}

/// Whether an ACK's command is the one `step` sent.
fn same_command(step: Step, command: MavCmd) -> bool {
    command
        == match step {
            Step::SetMode(_) => MavCmd::MAV_CMD_DO_SET_MODE,
            Step::Arm => MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            Step::StartMission => MavCmd::MAV_CMD_MISSION_START,
        }
}
