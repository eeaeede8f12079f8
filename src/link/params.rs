//! Setting parameters as a state machine: PARAM_SET for one parameter at a time, resent until
//! the vehicle's PARAM_VALUE for that name echoes the value, then the next.
//!
//! ArduPilot answers a PARAM_SET only through the PARAM_VALUE that saving the value sends
//! (`GCS_MAVLINK::handle_param_set` → `AP_Param::save`), with the value it then holds (an
//! integer parameter holds the value rounded toward zero after adding 0.01: `AP_Param::
//! set_float`). A parameter it does not have gets no answer from older builds and PARAM_ERROR
//! (DOES_NOT_EXIST) from newer ones (docs/mavlink.md). So:
//!
//! - no PARAM_VALUE within the timeout: PARAM_SET goes again; after the patience
//!   (`(retries + 1) × timeout`) the set fails naming the parameter, which the vehicle most
//!   likely does not have;
//! - a PARAM_VALUE with another value: it may be a value broadcast before ours took effect, so
//!   it costs one try and PARAM_SET goes again, `retries` times in a row; the next is believed
//!   and the set fails saying what the vehicle holds;
//! - PARAM_ERROR for the name: the set fails at once with the vehicle's reason.

use std::time::Instant;

use mavlink::dialects::common::{MavMessage, MavParamError};

use super::error::{LinkError, Operation};
use super::machine::{Action, Exchange, Tick, Timing, Transfer};
use super::rtt::RttEstimator;
use super::wire::{self, Address};

/// The longest parameter name MAVLink carries.
pub const MAX_NAME: usize = 16;

/// The PARAM_SET state machine (see the module documentation).
#[derive(Debug)]
pub struct ParamSet {
    wanted: Vec<(String, f32)>,
    /// The parameter being set.
    at: usize,
    exchange: Exchange,
    /// What the vehicle echoed for each parameter set so far.
    got: Vec<(String, f32)>,
    sends: u32,
    /// The last value echoed for the current parameter that was not the one wanted.
    wrong: Option<f32>,
}

impl ParamSet {
    /// Set each of `params` (name, value) on `target`, in order; fails on a name that is empty,
    /// longer than [`MAX_NAME`] bytes or not ASCII, and on a value that is not a number.
    pub fn new(
        params: &[(&str, f32)],
        target: Address,
        timing: Timing,
    ) -> Result<ParamSet, LinkError> {
        for &(name, value) in params {
            let bad = |detail: &str| LinkError::ParamNotSet {
                name: name.to_string(),
                detail: detail.to_string(),
            };
            if name.is_empty() || name.len() > MAX_NAME || !name.is_ascii() {
                return Err(bad("a parameter name is 1 to 16 ASCII characters"));
            }
            if !value.is_finite() {
                return Err(bad("the value is not a number"));
            }
        }
        Ok(ParamSet {
            wanted: params.iter().map(|&(n, v)| (n.to_string(), v)).collect(),
            at: 0,
            exchange: Exchange::new(Operation::Params, target, timing),
            got: Vec::new(),
            sends: 0,
            wrong: None,
        })
    }

    /// How many PARAM_SETs went out.
    pub fn sends(&self) -> u32 {
        self.sends
    }

    fn send(&mut self) -> Action<Vec<(String, f32)>> {
        self.sends += 1;
        let (name, value) = &self.wanted[self.at];
        Action::Send(wire::param_set(self.exchange.target(), name, *value))
    }

    fn fail(&mut self, detail: String) -> Vec<Action<Vec<(String, f32)>>> {
        let name = self.wanted[self.at].0.clone();
        self.exchange
            .finish(Err(LinkError::ParamNotSet { name, detail }))
    }

    fn on_value(&mut self, value: f32, now: Instant) -> Vec<Action<Vec<(String, f32)>>> {
        let (name, want) = self.wanted[self.at].clone();
        if !value_equal(value, want) {
            self.wrong = Some(value);
            if self.exchange.spend_try(now) {
                return vec![self.send()];
            }
            return self.fail(format!(
                "the vehicle holds {value}, not {want} (it answered so {} times in a row; an \
                 integer parameter keeps only whole numbers)",
                self.retries() + 1
            ));
        }
        self.got.push((name, value));
        self.at += 1;
        self.wrong = None;
        self.exchange.arm(now);
        let mut out = vec![Action::Progress {
            done: self.at,
            total: self.wanted.len(),
        }];
        if self.at == self.wanted.len() {
            out.extend(self.exchange.finish(Ok(std::mem::take(&mut self.got))));
        } else {
            out.push(self.send());
        }
        out
    }

    fn retries(&self) -> u32 {
        self.exchange.timing().retries
    }
}

/// Equal to f32 precision (the value travels as an f32 both ways).
fn value_equal(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs()).max(1.0)
}

impl Transfer for ParamSet {
    type Output = Vec<(String, f32)>;

    fn operation(&self) -> Operation {
        Operation::Params
    }

    fn start(&mut self, now: Instant) -> Vec<Action<Self::Output>> {
        self.at = 0;
        self.got.clear();
        if self.wanted.is_empty() {
            return self.exchange.finish(Ok(Vec::new()));
        }
        self.exchange.begin(now);
        vec![
            Action::Progress {
                done: 0,
                total: self.wanted.len(),
            },
            self.send(),
        ]
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<Self::Output>> {
        if self.exchange.is_over() {
            return Vec::new();
        }
        let current = &self.wanted[self.at].0;
        match msg {
            MavMessage::PARAM_VALUE(v) if wire::param_name(&v.param_id) == *current => {
                self.on_value(v.param_value, now)
            }
            MavMessage::PARAM_ERROR(e) if wire::param_name(&e.param_id) == *current => {
                let why = match e.error {
                    MavParamError::MAV_PARAM_ERROR_DOES_NOT_EXIST => {
                        "the vehicle has no parameter of this name (is the feature built into \
                         its firmware?)"
                            .to_string()
                    }
                    other => format!("the vehicle refused it: {other:?}"),
                };
                self.fail(why)
            }
            _ => Vec::new(),
        }
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<Self::Output>> {
        match self.exchange.tick(now) {
            Tick::Wait => Vec::new(),
            Tick::Resend => vec![self.send()],
            Tick::GiveUp => {
                let LinkError::Timeout { tries, waited, .. } = self.exchange.timeout(String::new())
                else {
                    unreachable!("Exchange::timeout is a Timeout")
                };
                let detail = match self.wrong {
                    Some(v) => format!(
                        "it kept answering {v} to {tries} PARAM_SETs over {} ms",
                        waited.as_millis()
                    ),
                    None => format!(
                        "no PARAM_VALUE came back to {tries} PARAM_SETs over {} ms: the vehicle \
                         most likely has no parameter of this name (ArduPilot ignores a PARAM_SET \
                         of an unknown parameter); check the name, and the link",
                        waited.as_millis()
                    ),
                };
                self.fail(detail)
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
#[path = "params_tests.rs"]
mod tests;
