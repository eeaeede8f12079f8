//! A virtual-time link for the state machines' tests: a radio with delay, jitter, a baud rate,
//! loss and duplication each way, and a vehicle that runs the mission protocol as ArduPilot's
//! `MissionItemProtocol` does (or, with [`Server::strict`], serves downloads in order and ends
//! them after a silence, as PX4's `MavlinkMissionManager` does). The machines run exactly as
//! the driver runs them, at virtual times, so a 500-item transfer over a lossy satellite link
//! takes milliseconds to test and gives the same answer every run (sitl/mock_vehicle.py is
//! the vehicle of the wall-clock tests; this one is for the timers' arithmetic).

use std::collections::{BinaryHeap, VecDeque};
use std::time::{Duration, Instant};

use mavlink::dialects::common::{MavMessage, MavMissionResult, MISSION_ITEM_INT_DATA};

use super::machine::{Action, Transfer};
use super::wire;

const GCS: (u8, u8) = (255, 190);
const MS: fn(u64) -> Duration = Duration::from_millis;

/// One direction of the link.
#[derive(Debug, Clone, Copy)]
pub struct Path {
    /// One-way delay.
    pub delay: Duration,
    /// Extra delay, uniform in `0..jitter`.
    pub jitter: Duration,
    /// Bytes per second (`None`: no limit); a frame waits for the ones before it.
    pub bytes_per_s: Option<u32>,
    /// Probability that a frame is lost.
    pub drop: f64,
    /// Probability that a frame arrives twice.
    pub dup: f64,
}

impl Path {
    /// Loopback: 0.2 ms, nothing lost.
    pub fn loopback() -> Path {
        Path {
            delay: Duration::from_micros(200),
            jitter: Duration::ZERO,
            bytes_per_s: None,
            drop: 0.0,
            dup: 0.0,
        }
    }

    /// A 57,600-baud telemetry radio: 5,760 bytes/s, ~100 ms round trip with jitter.
    pub fn radio() -> Path {
        Path {
            delay: MS(40),
            jitter: MS(20),
            bytes_per_s: Some(5_760),
            ..Path::loopback()
        }
    }

    /// A satellite-like link: 600 ms round trip, 100 ms of jitter.
    pub fn satellite() -> Path {
        Path {
            delay: MS(275),
            jitter: MS(50),
            bytes_per_s: Some(5_760),
            ..Path::loopback()
        }
    }

    /// The same with `drop` loss and `dup` duplication.
    pub fn lossy(self, drop: f64, dup: f64) -> Path {
        Path { drop, dup, ..self }
    }
}

/// A small seeded generator (xorshift64*): the same faults every run.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A frame in flight: when it arrives, which way, an order for ties, and the message.
struct Frame {
    at: Instant,
    to_vehicle: bool,
    order: u64,
    msg: MavMessage,
}

impl PartialEq for Frame {
    fn eq(&self, other: &Self) -> bool {
        (self.at, self.order) == (other.at, other.order)
    }
}
impl Eq for Frame {}
impl PartialOrd for Frame {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Frame {
    // The heap is a max-heap: the earliest frame is the greatest.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (other.at, other.order).cmp(&(self.at, self.order))
    }
}

/// The vehicle's mission server (see the module text).
pub struct Server {
    stored: Vec<MISSION_ITEM_INT_DATA>,
    receiving: bool,
    request_i: u16,
    count: u16,
    last_request: Instant,
    last_receive: Instant,
    re_request: Duration,
    upload_timeout: Duration,
    /// Downloads have a state (PX4's SENDLIST): opened by MISSION_REQUEST_LIST, closed after
    /// `download_timeout` without a request; requests while closed are ignored.
    stateful: bool,
    /// Downloads served strictly in order (PX4).
    in_order: bool,
    /// The next seq of the open download.
    sending: Option<u16>,
    last_download_request: Instant,
    download_timeout: Duration,
    /// Upload completions and download closes, for the tests.
    pub uploads_completed: u32,
    pub downloads_abandoned: u32,
}

impl Server {
    /// ArduPilot's timers: re-ask after 1 s, cancel an upload after 8 s without an item.
    pub fn ardupilot(t0: Instant) -> Server {
        Server {
            stored: Vec::new(),
            receiving: false,
            request_i: 0,
            count: 0,
            last_request: t0,
            last_receive: t0,
            re_request: MS(1000),
            upload_timeout: MS(8000),
            stateful: false,
            in_order: false,
            sending: None,
            last_download_request: t0,
            download_timeout: MS(8000),
            uploads_completed: 0,
            downloads_abandoned: 0,
        }
    }

    /// A vehicle whose side of a transfer ends after `n × t` without a request or an item, and
    /// which re-asks every `t` during an upload.
    pub fn giving_up(mut self, n: u32, t: Duration) -> Server {
        self.re_request = t;
        self.upload_timeout = t * n;
        self.download_timeout = t * n;
        self.stateful = true;
        self
    }

    /// Downloads served strictly in order: a request for any seq but the next or the last
    /// served ends the download with MISSION_ACK(ERROR) (PX4's `handle_mission_request_both`).
    pub fn in_order(mut self) -> Server {
        self.stateful = true;
        self.in_order = true;
        self
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant, out: &mut Vec<MavMessage>) {
        use MavMissionResult::*;
        match msg {
            MavMessage::MISSION_COUNT(c) => {
                self.stored.truncate(usize::from(c.count));
                self.count = c.count;
                self.receiving = c.count > 0;
                self.request_i = 0;
                self.last_receive = now;
                if self.receiving {
                    self.request(now, out);
                } else {
                    out.push(wire::ack(GCS, MAV_MISSION_ACCEPTED));
                }
            }
            MavMessage::MISSION_ITEM_INT(i) => {
                if !self.receiving {
                    out.push(wire::ack(GCS, MAV_MISSION_ERROR));
                } else if i.seq != self.request_i {
                    out.push(wire::ack(GCS, MAV_MISSION_INVALID_SEQUENCE));
                } else {
                    let k = usize::from(i.seq);
                    if k < self.stored.len() {
                        self.stored[k] = i.clone();
                    } else {
                        self.stored.push(i.clone());
                    }
                    self.last_receive = now;
                    self.request_i += 1;
                    if self.request_i == self.count {
                        self.receiving = false;
                        self.uploads_completed += 1;
                        out.push(wire::ack(GCS, MAV_MISSION_ACCEPTED));
                    } else {
                        self.request(now, out);
                    }
                }
            }
            MavMessage::MISSION_REQUEST_LIST(_) => {
                self.sending = Some(0);
                self.last_download_request = now;
                out.push(wire::count(GCS, self.stored.len() as u16));
            }
            MavMessage::MISSION_REQUEST_INT(r) => {
                if self.stateful {
                    let Some(next) = self.sending else { return }; // closed: ignored
                    self.last_download_request = now;
                    if r.seq == next {
                        self.sending = Some(next + 1);
                    } else if self.in_order && r.seq + 1 != next {
                        self.sending = None;
                        out.push(wire::ack(GCS, MAV_MISSION_ERROR));
                        return;
                    }
                }
                match self.stored.get(usize::from(r.seq)) {
                    Some(item) => out.push(MavMessage::MISSION_ITEM_INT(item.clone())),
                    None => out.push(wire::ack(GCS, MAV_MISSION_ERROR)),
                }
            }
            _ => {}
        }
    }

    fn request(&mut self, now: Instant, out: &mut Vec<MavMessage>) {
        self.last_request = now;
        out.push(wire::request_int(GCS, self.request_i));
    }

    /// ArduPilot's `update()`: re-ask, or cancel a stalled upload; close a silent download.
    fn tick(&mut self, now: Instant, out: &mut Vec<MavMessage>) {
        if self.receiving {
            if now - self.last_receive > self.upload_timeout {
                self.receiving = false;
                out.push(wire::ack(
                    GCS,
                    MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
                ));
            } else if now - self.last_request > self.re_request {
                self.request(now, out);
            }
        }
        if self.stateful
            && self.sending.is_some()
            && now - self.last_download_request > self.download_timeout
        {
            self.sending = None;
            self.downloads_abandoned += 1;
        }
    }
}

/// The link and the vehicle, in virtual time.
pub struct Sim {
    pub now: Instant,
    up: Path,
    down: Path,
    rng: Rng,
    frames: BinaryHeap<Frame>,
    order: u64,
    busy_until: [Instant; 2],
    pub vehicle: Server,
}

/// How often the vehicle's `update()` runs (ArduPilot: every loop, 50–400 Hz).
const VEHICLE_TICK: Duration = Duration::from_millis(10);

impl Sim {
    /// `path` both ways, faults drawn from `seed`.
    pub fn new(path: Path, seed: u64) -> Sim {
        let now = Instant::now();
        Sim {
            now,
            up: path,
            down: path,
            rng: Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1),
            frames: BinaryHeap::new(),
            order: 0,
            busy_until: [now; 2],
            vehicle: Server::ardupilot(now),
        }
    }

    fn send(&mut self, msg: MavMessage, to_vehicle: bool) {
        let path = if to_vehicle { self.up } else { self.down };
        let size = match msg {
            MavMessage::MISSION_ITEM_INT(_) => 50,
            _ => 17,
        };
        // The radio sends one frame after another, lost or not.
        let lane = usize::from(to_vehicle);
        let start = self.busy_until[lane].max(self.now);
        let on_air = path.bytes_per_s.map_or(Duration::ZERO, |b| {
            Duration::from_secs_f64(size as f64 / b as f64)
        });
        self.busy_until[lane] = start + on_air;
        if self.rng.unit() < path.drop {
            return;
        }
        let copies = if self.rng.unit() < path.dup { 2 } else { 1 };
        for _ in 0..copies {
            let jitter = path.jitter.mul_f64(self.rng.unit());
            self.order += 1;
            self.frames.push(Frame {
                at: start + on_air + path.delay + jitter,
                to_vehicle,
                order: self.order,
                msg: msg.clone(),
            });
        }
    }

    /// Run `machine` to its end as the driver does; its result and the virtual time it took.
    /// Panics if it runs longer than `limit` of virtual time.
    pub fn run<T: Transfer>(
        &mut self,
        machine: &mut T,
        limit: Duration,
    ) -> (Result<T::Output, super::LinkError>, Duration) {
        let t0 = self.now;
        let mut actions: VecDeque<Action<T::Output>> = machine.start(self.now).into();
        let mut next_vehicle_tick = self.now + VEHICLE_TICK;
        loop {
            while let Some(a) = actions.pop_front() {
                match a {
                    Action::Send(m) => self.send(m, true),
                    Action::Progress { .. } | Action::Status(_) | Action::Note(_) => {}
                    Action::Done(r) => return (r, self.now - t0),
                }
            }
            assert!(self.now - t0 < limit, "still running after {limit:?}");
            let frame_at = self.frames.peek().map(|f| f.at);
            let wake = [frame_at, machine.deadline(), Some(next_vehicle_tick)]
                .into_iter()
                .flatten()
                .min()
                .unwrap();
            self.now = self.now.max(wake);
            if self.now >= next_vehicle_tick {
                next_vehicle_tick = self.now + VEHICLE_TICK;
                let mut out = Vec::new();
                self.vehicle.tick(self.now, &mut out);
                for m in out {
                    self.send(m, false);
                }
            }
            while self.frames.peek().is_some_and(|f| f.at <= self.now) {
                let f = self.frames.pop().unwrap();
                if f.to_vehicle {
                    let mut out = Vec::new();
                    self.vehicle.on_message(&f.msg, self.now, &mut out);
                    for m in out {
                        self.send(m, false);
                    }
                } else {
                    actions.extend(machine.on_message(&f.msg, self.now));
                }
            }
            if machine.deadline().is_some_and(|d| self.now >= d) {
                actions.extend(machine.on_tick(self.now));
            }
        }
    }
}
