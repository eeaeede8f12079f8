//! The machines that keep a session open for the terrain server: [`Linger`] after an upload,
//! while the vehicle still asks, and [`ServeUntil`] until the operator stops it. Both only
//! watch the vehicle's terrain traffic; the session's [`super::terrain::TerrainServer`]
//! answers it.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use mavlink::dialects::common::MavMessage;

use super::error::{LinkError, Operation};
use super::machine::{Action, Transfer};
use super::rtt::RttEstimator;

/// ArduPilot asks again for missing sub-blocks 2 s after its last request
/// (`AP_Terrain::send_request`); a vehicle silent for longer has what it wanted.
pub const QUIET: Duration = Duration::from_secs(3);

/// The longest an upload lingers for the vehicle's terrain requests.
pub const MAX_LINGER: Duration = Duration::from_secs(60);

/// Waits while the vehicle asks for terrain: done [`QUIET`] after its last new TERRAIN_REQUEST
/// (or 1 s after it, once a TERRAIN_REPORT says nothing is pending), at most `max` after the
/// start. A request repeating the last one for its block exactly is not new: the vehicle asks
/// again for what was refused (outside the model), and would otherwise hold the upload for
/// `max`.
#[derive(Debug)]
pub struct Linger {
    max: Duration,
    started: Option<Instant>,
    last_request: Option<Instant>,
    pending: Option<u16>,
    asked: HashMap<(i32, i32, u16), u64>,
    over: bool,
}

impl Linger {
    /// Linger at most `max`.
    pub fn new(max: Duration) -> Self {
        Linger {
            max,
            started: None,
            last_request: None,
            pending: None,
            asked: HashMap::new(),
            over: false,
        }
    }

    fn done(&mut self) -> Vec<Action<()>> {
        self.over = true;
        vec![Action::Done(Ok(()))]
    }
}

impl Transfer for Linger {
    type Output = ();

    fn operation(&self) -> Operation {
        Operation::Terrain
    }

    fn start(&mut self, now: Instant) -> Vec<Action<()>> {
        self.started = Some(now);
        self.last_request = Some(now);
        vec![Action::Status(
            "serving the vehicle's terrain requests".to_string(),
        )]
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<()>> {
        if self.over {
            return Vec::new();
        }
        match msg {
            MavMessage::TERRAIN_REQUEST(r) => {
                let block = (r.lat, r.lon, r.grid_spacing);
                // A vehicle cycling through many blocks is bounded by `max`; the map by it.
                if self.asked.insert(block, r.mask) != Some(r.mask) {
                    self.last_request = Some(now);
                }
            }
            MavMessage::TERRAIN_REPORT(r) => {
                self.pending = Some(r.pending);
                return vec![Action::Status(format!(
                    "the vehicle reports {} terrain blocks pending, {} loaded",
                    r.pending, r.loaded
                ))];
            }
            _ => {}
        }
        Vec::new()
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<()>> {
        match self.deadline() {
            Some(d) if now >= d => self.done(),
            _ => Vec::new(),
        }
    }

    fn deadline(&self) -> Option<Instant> {
        if self.over {
            return None;
        }
        let end = self.started? + self.max;
        let quiet = self.last_request? + QUIET;
        // A report of nothing pending ends the wait once no request came for a second.
        let settled = match self.pending {
            Some(0) => self.last_request? + Duration::from_secs(1),
            _ => quiet,
        };
        Some(end.min(settled))
    }

    fn on_interrupt(&mut self, _now: Instant) -> Vec<Action<()>> {
        self.done()
    }

    fn rtt(&self) -> RttEstimator {
        super::machine::Timing::default().estimator()
    }

    fn seed_rtt(&mut self, _rtt: RttEstimator) {}
}

/// Serves until interrupted (`mavplan terrain`), or until nothing was heard from the vehicle
/// for `link_timeout`: the link is lost.
#[derive(Debug)]
pub struct ServeUntil {
    link_timeout: Duration,
    heard: Option<Instant>,
    over: bool,
}

impl ServeUntil {
    /// Serve until interrupted; `link_timeout` of silence is [`LinkError::Link`].
    pub fn new(link_timeout: Duration) -> Self {
        ServeUntil {
            link_timeout,
            heard: None,
            over: false,
        }
    }
}

impl Transfer for ServeUntil {
    type Output = ();

    fn operation(&self) -> Operation {
        Operation::Terrain
    }

    fn start(&mut self, now: Instant) -> Vec<Action<()>> {
        self.heard = Some(now);
        vec![Action::Status("serving terrain; Ctrl-C stops".to_string())]
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant) -> Vec<Action<()>> {
        if self.over {
            return Vec::new();
        }
        self.heard = Some(now);
        match msg {
            MavMessage::TERRAIN_REPORT(r) => vec![Action::Status(format!(
                "the vehicle reports {} terrain blocks pending, {} loaded",
                r.pending, r.loaded
            ))],
            _ => Vec::new(),
        }
    }

    fn on_tick(&mut self, now: Instant) -> Vec<Action<()>> {
        match self.deadline() {
            Some(d) if now >= d => {
                self.over = true;
                vec![Action::Done(Err(LinkError::Link {
                    operation: Operation::Terrain,
                    detail: format!(
                        "nothing heard from the vehicle for {:.1} s",
                        self.link_timeout.as_secs_f64()
                    ),
                }))]
            }
            _ => Vec::new(),
        }
    }

    fn deadline(&self) -> Option<Instant> {
        if self.over {
            return None;
        }
        Some(self.heard? + self.link_timeout)
    }

    fn on_interrupt(&mut self, _now: Instant) -> Vec<Action<()>> {
        self.over = true;
        vec![Action::Done(Ok(()))]
    }

    fn rtt(&self) -> RttEstimator {
        super::machine::Timing::default().estimator()
    }

    fn seed_rtt(&mut self, _rtt: RttEstimator) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::testkit::Clock;
    use mavlink::dialects::common::{TERRAIN_REPORT_DATA, TERRAIN_REQUEST_DATA};

    fn request() -> MavMessage {
        MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA::default())
    }

    fn asking(mask: u64) -> MavMessage {
        MavMessage::TERRAIN_REQUEST(TERRAIN_REQUEST_DATA {
            mask,
            ..Default::default()
        })
    }

    #[test]
    fn linger_waits_while_the_vehicle_asks() {
        let clock = Clock::new();
        let mut l = Linger::new(MAX_LINGER);
        l.start(clock.at(0));
        assert_eq!(l.deadline(), Some(clock.at(3000)));
        l.on_message(&asking(0b111), clock.at(2000));
        l.on_message(&asking(0b110), clock.at(4000));
        // The same request again asks for what was refused: no reason to stay longer.
        l.on_message(&asking(0b110), clock.at(6000));
        assert!(l.on_tick(clock.at(6999)).is_empty());
        assert!(matches!(
            l.on_tick(clock.at(7000)).as_slice(),
            [Action::Done(Ok(()))]
        ));
        assert_eq!(l.deadline(), None);
        // A vehicle that asks forever is left after MAX_LINGER; one that has all it needs sooner.
        let mut l = Linger::new(Duration::from_secs(10));
        l.start(clock.at(0));
        for t in (0..20_000).step_by(2000) {
            l.on_message(&asking(t), clock.at(t));
        }
        assert_eq!(l.deadline(), Some(clock.at(10_000)));
        let mut l = Linger::new(MAX_LINGER);
        l.start(clock.at(0));
        l.on_message(&request(), clock.at(500));
        let report = TERRAIN_REPORT_DATA {
            pending: 0,
            loaded: 56,
            ..Default::default()
        };
        let out = l.on_message(&MavMessage::TERRAIN_REPORT(report), clock.at(600));
        assert!(matches!(out.as_slice(), [Action::Status(_)]));
        assert_eq!(l.deadline(), Some(clock.at(1500)));
    }

    #[test]
    fn serving_ends_on_interrupt_or_silence() {
        let clock = Clock::new();
        let mut s = ServeUntil::new(Duration::from_secs(5));
        s.start(clock.at(0));
        s.on_message(&request(), clock.at(4000));
        assert_eq!(s.deadline(), Some(clock.at(9000)));
        assert!(matches!(
            s.on_interrupt(clock.at(5000)).as_slice(),
            [Action::Done(Ok(()))]
        ));
        let mut s = ServeUntil::new(Duration::from_secs(5));
        s.start(clock.at(0));
        assert!(matches!(
            s.on_tick(clock.at(5000)).as_slice(),
            [Action::Done(Err(LinkError::Link {
                operation: Operation::Terrain,
                ..
            }))]
        ));
    }
}
