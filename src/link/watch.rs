//! Watching a flight: the sans-IO machine behind `mavplan fly`.
//!
//! It records every GLOBAL_POSITION_INT into a [`Flight`] with the vehicle's own timestamps,
//! and notes what happens on the way (arming, mode changes by anyone, the items reached, the
//! vehicle's STATUSTEXT). With `arm` it first arms and starts the mission the way ArduPilot
//! expects a ground station to (docs/mavlink.md, *Flying*): only a disarmed vehicle on the
//! ground, a copter switched to GUIDED (ArduCopter refuses to arm in AUTO), then
//! COMPONENT_ARM_DISARM, then MISSION_START (which puts ArduCopter in AUTO and "auto-armed",
//! so that the takeoff begins); a plane switched to AUTO, armed, started. A refused ARM is
//! asked again every [`ARM_RETRY`] until `arm_wait` has passed, naming the vehicle's reason.
//! Recording ends when the vehicle has flown and disarms, at `until_item`, on an interrupt
//! (what was recorded is kept), when nothing was heard for `link_timeout`, or when the
//! vehicle's clock goes back (it restarted).

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use mavlink::dialects::common::{
    MavMessage, MavModeFlag, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA,
};

use super::driver::vehicle_of;
use super::error::{LinkError, Operation};
use super::machine::{Action, Tick, Timing, Transfer};
use super::rtt::RttEstimator;
use super::wire::Address;
use crate::flight::{mode_name, Ending, Event, EventKind, Flight, TrackPoint};
use crate::mission::{cmd, Mission, Vehicle};

mod arming;
use arming::{Pending, Step};

/// How often a refusing vehicle is asked to arm again.
pub const ARM_RETRY: Duration = Duration::from_secs(2);

/// Above this height over home, a vehicle counts as in the air: mavplan never arms it, and
/// an armed vehicle that got this high has flown.
pub const AIRBORNE_M: f64 = 1.0;

/// A position report this much older by the vehicle's clock than the newest one means the
/// vehicle restarted: a link delivers packets late by a second or two, never by 10 s of
/// vehicle time.
pub const RESTART_GAP_MS: u64 = 10_000;

/// How often at most the status line is renewed.
const STATUS_PERIOD: Duration = Duration::from_millis(250);

/// What `mavplan fly` asks of the watch.
#[derive(Debug, Clone, PartialEq)]
pub struct WatchOptions {
    /// Arm the vehicle and start the mission (else wait for the operator to do it).
    pub arm: bool,
    /// Stop recording once this item is reported reached.
    pub until_item: Option<u16>,
    /// Nothing heard for this long ends the recording: the link is lost.
    pub link_timeout: Duration,
    /// How long to keep asking a refusing vehicle to arm.
    pub arm_wait: Duration,
    /// The item whose arrival starts the route's clock (the route's first waypoint).
    pub route_start: Option<u16>,
    /// The planned time from the route's start of each item that has one, for the status line.
    pub plan_times: Vec<(u16, f64)>,
}

impl Default for WatchOptions {
    /// Wait for the operator, record until landed, 5 s of silence is a lost link, 30 s to arm.
    fn default() -> Self {
        WatchOptions {
            arm: false,
            until_item: None,
            link_timeout: Duration::from_secs(5),
            arm_wait: Duration::from_secs(30),
            route_start: None,
            plan_times: Vec::new(),
        }
    }
}

/// The flight watch; see the module documentation.
#[derive(Debug)]
pub struct Watch {
    opts: WatchOptions,
    target: Address,
    timing: Timing,
    rtt: RttEstimator,
    items: Vec<(u16, f64, f64)>,
    fallback: Vehicle,
    flight: Flight,
    armed: Option<bool>,
    mode: Option<u32>,
    airborne: bool,
    rel_alt_m: Option<f64>,
    last_time_ms: Option<u32>,
    current: Option<u16>,
    last_heard: Option<Instant>,
    started: Option<Instant>,
    steps: VecDeque<Step>,
    pending: Option<Pending>,
    retry_at: Option<Instant>,
    arming_since: Option<Instant>,
    /// The vehicle's last STATUSTEXT since the pending command went: its reason for a refusal.
    said: Option<String>,
    status_at: Option<Instant>,
    waiting_noted: bool,
    over: bool,
}

impl Watch {
    /// A watch of `mission` (item positions for the distance to go; its vehicle until the
    /// HEARTBEAT tells) flown by `target`.
    pub fn new(mission: &Mission, target: Address, timing: Timing, opts: WatchOptions) -> Self {
        let items = mission
            .items
            .iter()
            .enumerate()
            .filter(|(seq, i)| {
                *seq > 0
                    && matches!(i.command, cmd::NAV_WAYPOINT | cmd::NAV_LAND)
                    && (i.lat_e7, i.lon_e7) != (0, 0)
            })
            .map(|(seq, i)| (seq as u16, i.lat_deg(), i.lon_deg()))
            .collect();
        Watch {
            opts,
            target,
            timing,
            rtt: timing.estimator(),
            items,
            fallback: mission.vehicle,
            flight: Flight {
                vehicle: None,
                track: Vec::new(),
                events: Vec::new(),
                ending: Ending::Interrupted,
            },
            armed: None,
            mode: None,
            airborne: false,
            rel_alt_m: None,
            last_time_ms: None,
            current: None,
            last_heard: None,
            started: None,
            steps: VecDeque::new(),
            pending: None,
            retry_at: None,
            arming_since: None,
            said: None,
            status_at: None,
            waiting_noted: false,
            over: false,
        }
    }

    /// With `arm`, until the vehicle's state is known: when waiting for it ends.
    fn position_due(&self) -> Option<Instant> {
        match (self.opts.arm, self.arming_since, self.started) {
            (true, None, Some(started)) => Some(started + self.opts.arm_wait),
            _ => None,
        }
    }

    fn vehicle(&self) -> Vehicle {
        self.flight.vehicle.unwrap_or(self.fallback)
    }

    fn event(&mut self, kind: EventKind) {
        let t_s = self.last_time_ms.map(|ms| f64::from(ms) / 1000.0);
        self.flight.events.push(Event { t_s, kind });
    }

    fn end(&mut self, ending: Ending) -> Vec<Action<Flight>> {
        self.over = true;
        self.flight.ending = ending;
        vec![Action::Done(Ok(std::mem::replace(
            &mut self.flight,
            Flight {
                vehicle: None,
                track: Vec::new(),
                events: Vec::new(),
                ending,
            },
        )))]
    }

    fn fail(&mut self, e: LinkError) -> Vec<Action<Flight>> {
        self.over = true;
        vec![Action::Done(Err(e))]
    }

    fn on_heartbeat(&mut self, h: &HEARTBEAT_DATA, now: Instant) -> Vec<Action<Flight>> {
        let mut out = Vec::new();
        if let Some(v) = vehicle_of(h.mavtype) {
            self.flight.vehicle = Some(v);
        }
        let armed = h
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
        if self.mode != Some(h.custom_mode) {
            let name = mode_name(self.vehicle(), h.custom_mode);
            if self.mode.is_some() {
                out.push(Action::Note(format!("mode {name}")));
            }
            self.mode = Some(h.custom_mode);
            self.event(EventKind::Mode {
                number: h.custom_mode,
                name,
            });
        }
        if self.armed != Some(armed) {
            let was = self.armed.replace(armed);
            if was.is_some() || armed {
                self.event(if armed {
                    EventKind::Armed
                } else {
                    EventKind::Disarmed
                });
                out.push(Action::Note(
                    if armed { "armed" } else { "disarmed" }.to_string(),
                ));
            }
            if !armed && self.airborne {
                out.extend(self.end(Ending::Landed));
                return out;
            }
        }
        out.extend(self.advance(now));
        out
    }

    fn on_position(&mut self, p: &GLOBAL_POSITION_INT_DATA, now: Instant) -> Vec<Action<Flight>> {
        // A clock more than RESTART_GAP behind the newest report is no late packet: the
        // vehicle restarted, and the flight is over.
        if let Some(last) = self.last_time_ms {
            if u64::from(p.time_boot_ms) + RESTART_GAP_MS < u64::from(last) {
                let (last_s, now_s) =
                    (f64::from(last) / 1000.0, f64::from(p.time_boot_ms) / 1000.0);
                let mut out = vec![Action::Note(format!(
                    "the vehicle's clock went back from {last_s:.1} s to {now_s:.1} s: it restarted"
                ))];
                out.extend(self.end(Ending::Restarted { last_s, now_s }));
                return out;
            }
        }
        // A duplicate or a report overtaken by a newer one adds nothing to the track; nor does
        // one at exactly 0, 0: ArduPilot streams GLOBAL_POSITION_INT whether or not it knows
        // where it is, with the zero location before its first fix (ArduPlane's and ArduSub's
        // `send_location` send `current_loc` as it is).
        if self.last_time_ms.is_some_and(|t| p.time_boot_ms <= t) || (p.lat, p.lon) == (0, 0) {
            return Vec::new();
        }
        self.last_time_ms = Some(p.time_boot_ms);
        let rel_alt_m = f64::from(p.relative_alt) / 1000.0;
        self.rel_alt_m = Some(rel_alt_m);
        let armed = self.armed == Some(true);
        if armed && rel_alt_m > AIRBORNE_M {
            self.airborne = true;
        }
        let point = TrackPoint {
            t_s: f64::from(p.time_boot_ms) / 1000.0,
            lat_deg: f64::from(p.lat) * 1e-7,
            lon_deg: f64::from(p.lon) * 1e-7,
            alt_amsl_m: f64::from(p.alt) / 1000.0,
            rel_alt_m,
            seq: self.current,
            armed,
        };
        self.flight.track.push(point);
        let mut out = self.advance(now);
        if self.over {
            return out; // the arming sequence refused this vehicle: nothing after the end
        }
        if self.status_at.is_none_or(|t| now >= t + STATUS_PERIOD) {
            self.status_at = Some(now);
            out.push(Action::Status(self.status(&point)));
            if let Some(seq) = self.current {
                out.push(Action::Progress {
                    done: usize::from(seq),
                    total: self.items.last().map_or(0, |i| usize::from(i.0)),
                });
            }
        }
        out
    }

    /// The status line: the item flown to, the distance to it, the time on the route.
    fn status(&self, p: &TrackPoint) -> String {
        let mode = self
            .mode
            .map_or_else(|| "?".to_string(), |m| mode_name(self.vehicle(), m));
        let state = if p.armed { "armed" } else { "disarmed" };
        let mut s = format!("{mode}, {state}, {:.0} m above home", p.rel_alt_m);
        if let Some(seq) = self.current {
            s += &format!(", item {seq}");
            if let Some(&(_, lat, lon)) = self.items.iter().find(|i| i.0 == seq) {
                s += &format!(" {:.0} m away", flat_distance_m(p, lat, lon));
            }
        }
        let start = self
            .opts
            .route_start
            .and_then(|s| self.flight.reached_at(s));
        if let Some(t0) = start {
            s += &format!(", {:.0} s on the route", p.t_s - t0);
            let planned = self
                .current
                .and_then(|c| self.opts.plan_times.iter().find(|(seq, _)| *seq == c));
            if let Some((seq, t)) = planned {
                s += &format!(" (plan: item {seq} at {t:.0} s)");
            }
        }
        s
    }
}

/// Horizontal distance from `p` to (`lat`, `lon`), metres, on a local flat earth (for the
/// status line only: the fidelity report uses the mission's map frame).
fn flat_distance_m(p: &TrackPoint, lat: f64, lon: f64) -> f64 {
    const R: f64 = 6_371_000.0;
    let north = (lat - p.lat_deg).to_radians() * R;
    let east = (lon - p.lon_deg).to_radians() * R * p.lat_deg.to_radians().cos();
    north.hypot(east)
}

impl Transfer for Watch {
    type Output = Flight;

    fn operation(&self) -> Operation {
        Operation::Flight
    }

    fn start(&mut self, now: Instant) -> Vec<Action<Flight>> {
        self.last_heard = Some(now);
        self.started = Some(now);
        if self.opts.arm {
            vec![Action::Note(
                "waiting for the vehicle's position before arming".to_string(),
            )]
        } else {
            Vec::new()
        }
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<Flight>> {
        if self.over {
            return Vec::new();
        }
        self.last_heard = Some(now);
        let mut out = match msg {
            MavMessage::HEARTBEAT(h) => self.on_heartbeat(h, now),
            MavMessage::GLOBAL_POSITION_INT(p) => self.on_position(p, now),
            MavMessage::MISSION_CURRENT(c) => {
                if self.current != Some(c.seq) {
                    self.current = Some(c.seq);
                    self.event(EventKind::Current { seq: c.seq });
                }
                Vec::new()
            }
            MavMessage::MISSION_ITEM_REACHED(r) => {
                let first = !self
                    .flight
                    .events
                    .iter()
                    .any(|e| e.kind == EventKind::Reached { seq: r.seq });
                self.event(EventKind::Reached { seq: r.seq });
                match self.opts.until_item {
                    Some(until) if first && r.seq >= until => {
                        let mut out = vec![Action::Note(format!("reached item {}", r.seq))];
                        out.extend(self.end(Ending::ReachedItem { seq: r.seq }));
                        out
                    }
                    _ => Vec::new(),
                }
            }
            MavMessage::STATUSTEXT(t) => {
                let text = String::from_utf8_lossy(&t.text[..])
                    .trim_end_matches('\0')
                    .trim()
                    .to_string();
                self.said = Some(text.clone());
                self.event(EventKind::Text {
                    severity: t.severity as u8,
                    text: text.clone(),
                });
                vec![Action::Note(format!("vehicle: {text}"))]
            }
            MavMessage::COMMAND_ACK(a) => self.on_ack(a.command, a.result, now),
            _ => Vec::new(),
        };
        if !self.over && !self.opts.arm && !self.waiting_noted && self.armed == Some(false) {
            self.waiting_noted = true;
            out.push(Action::Note(
                "waiting for the operator to arm and switch to AUTO (or use --arm)".to_string(),
            ));
        }
        out
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<Flight>> {
        if self.over {
            return Vec::new();
        }
        if let Some(heard) = self.last_heard {
            let silent = now.saturating_duration_since(heard);
            if silent >= self.opts.link_timeout {
                let mut out = vec![Action::Note(format!(
                    "nothing heard from the vehicle for {:.1} s: the link is lost",
                    silent.as_secs_f64()
                ))];
                out.extend(self.end(Ending::LinkLost {
                    silent_s: silent.as_secs_f64(),
                }));
                return out;
            }
        }
        if self.position_due().is_some_and(|due| now >= due) {
            return self.fail(LinkError::WillNotArm {
                why: format!(
                    "no HEARTBEAT and GLOBAL_POSITION_INT from the vehicle within {} s, so \
                     mavplan cannot tell that it is on the ground; check that the vehicle \
                     streams its position (SR*_POSITION) to this link",
                    self.opts.arm_wait.as_secs()
                ),
            });
        }
        if let Some(p) = self.pending.as_mut() {
            match p.exchange.tick(now) {
                Tick::Wait => {}
                Tick::Resend => {
                    p.confirmation = p.confirmation.saturating_add(1);
                    let (step, c) = (p.step, p.confirmation);
                    // A resent ARM is checked like the first: the vehicle may have moved.
                    if step == Step::Arm {
                        if let Some(why) = self.not_on_ground() {
                            return self.fail(LinkError::WillNotArm { why });
                        }
                    }
                    return vec![Action::Send(self.command(step, c))];
                }
                Tick::GiveUp => {
                    let step = p.step;
                    let words = format!("the COMMAND_ACK of {}", self.step_words(step));
                    let e = self.pending.as_ref().map(|p| p.exchange.timeout(words));
                    return self.fail(e.expect("a command is pending"));
                }
            }
        }
        self.advance(now)
    }

    fn deadline(&self) -> Option<Instant> {
        if self.over {
            return None;
        }
        let lost = self.last_heard.map(|h| h + self.opts.link_timeout);
        let command = self.pending.as_ref().and_then(|p| p.exchange.deadline());
        [lost, command, self.retry_at, self.position_due()]
            .into_iter()
            .flatten()
            .min()
    }

    fn on_interrupt(&mut self, _now: Instant) -> Vec<Action<Flight>> {
        if self.over {
            return Vec::new();
        }
        self.end(Ending::Interrupted)
    }

    fn rtt(&self) -> RttEstimator {
        self.rtt
    }

    fn seed_rtt(&mut self, rtt: RttEstimator) {
        self.rtt = rtt.clamped(self.timing.floor, self.timing.timeout);
    }
}
