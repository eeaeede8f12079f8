//! A virtual-time link for the state machines' tests: a radio with delay, jitter, a baud rate,
//! loss and duplication each way, and a vehicle that runs the mission protocol as ArduPilot's
//! `MissionItemProtocol` does (or, with [`Server::strict`], serves downloads in order and ends
//! them after a silence, as PX4's `MavlinkMissionManager` does). The machines run exactly as
//! the driver runs them, at virtual times, so a 500-item transfer over a lossy satellite link
//! takes milliseconds to test and gives the same answer every run (sitl/mock_vehicle.py is
//! the vehicle of the wall-clock tests; this one is for the timers' arithmetic). The vehicle keeps
//! the mission, the fence and the rally points apart, each with ArduPilot's rules for its list
//! (docs/mavlink.md, "Fence and rally transfers"), and answers PARAM_SET as ArduPilot does.

use std::collections::{BinaryHeap, VecDeque};
use std::time::{Duration, Instant};

use mavlink::dialects::common::{
    MavMessage, MavMissionResult, MavMissionType, MavParamError, MavParamType,
    MISSION_ITEM_INT_DATA, PARAM_ERROR_DATA, PARAM_SET_DATA, PARAM_VALUE_DATA,
};

use super::machine::{Action, Transfer};
use super::wire;
use crate::mission::MissionKind;

#[path = "sim_lists.rs"]
mod lists;
use lists::{fence_is_valid, fence_item, rally_item};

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

/// One of the vehicle's lists and its upload (ArduPilot keeps a `MissionItemProtocol` per list,
/// each with its own upload state).
struct List {
    kind: MissionKind,
    /// What a download reads: the items in their stored form for FENCE and RALLY.
    stored: Vec<MISSION_ITEM_INT_DATA>,
    /// FENCE: the upload's items, written over the fence only once the last one arrived
    /// (`MissionItemProtocol_Fence::complete`); the MISSION and RALLY lists change item by item.
    incoming: Vec<MISSION_ITEM_INT_DATA>,
    receiving: bool,
    request_i: u16,
    count: u16,
    last_request: Instant,
    last_receive: Instant,
    max_items: u16,
}

impl List {
    fn new(kind: MissionKind, t0: Instant) -> List {
        List {
            kind,
            stored: Vec::new(),
            incoming: Vec::new(),
            receiving: false,
            request_i: 0,
            count: 0,
            last_request: t0,
            last_receive: t0,
            max_items: u16::MAX,
        }
    }

    fn mission_type(&self) -> MavMissionType {
        wire::mission_type(self.kind)
    }

    fn ack(&self, result: MavMissionResult) -> MavMessage {
        wire::ack(GCS, result, self.mission_type())
    }

    fn request(&mut self, now: Instant, out: &mut Vec<MavMessage>) {
        self.last_request = now;
        out.push(wire::request_int(GCS, self.request_i, self.mission_type()));
    }
}

/// A parameter the vehicle has: its value, and whether it is an integer type.
struct Param {
    name: String,
    value: f32,
    integer: bool,
}

/// The vehicle's mission server (see the module text).
pub struct Server {
    lists: [List; 3],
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
    params: Vec<Param>,
    /// Answer a PARAM_SET of an unknown parameter with PARAM_ERROR (newer ArduPilot) rather
    /// than silence (older ArduPilot).
    param_errors: bool,
    /// Upload completions and download closes, for the tests.
    pub uploads_completed: u32,
    pub downloads_abandoned: u32,
    /// PARAM_SETs that reached the vehicle.
    pub param_sets: u32,
}

impl Server {
    /// ArduPilot's timers: re-ask after 1 s, cancel an upload after 8 s without an item.
    pub fn ardupilot(t0: Instant) -> Server {
        Server {
            lists: MissionKind::ALL.map(|k| List::new(k, t0)),
            re_request: MS(1000),
            upload_timeout: MS(8000),
            stateful: false,
            in_order: false,
            sending: None,
            last_download_request: t0,
            download_timeout: MS(8000),
            params: Vec::new(),
            param_errors: false,
            uploads_completed: 0,
            downloads_abandoned: 0,
            param_sets: 0,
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

    /// The list `kind` holds at most `n` items: a larger MISSION_COUNT is answered NO_SPACE
    /// (`MissionItemProtocol::handle_mission_count` against `max_items()`).
    pub fn max_items(mut self, kind: MissionKind, n: u16) -> Server {
        self.lists[kind as usize].max_items = n;
        self
    }

    /// A vehicle with parameter `name` at `value` (an integer type when `integer`).
    pub fn with_param(mut self, name: &str, value: f32, integer: bool) -> Server {
        self.params.push(Param {
            name: name.to_string(),
            value,
            integer,
        });
        self
    }

    /// Unknown parameters are answered PARAM_ERROR, as newer ArduPilot does.
    pub fn param_errors(mut self) -> Server {
        self.param_errors = true;
        self
    }

    /// The list `kind` as a download would read it.
    pub fn stored(&self, kind: MissionKind) -> &[MISSION_ITEM_INT_DATA] {
        &self.lists[kind as usize].stored
    }

    /// The value the vehicle holds for `name`.
    pub fn param(&self, name: &str) -> Option<f32> {
        self.params.iter().find(|p| p.name == name).map(|p| p.value)
    }

    /// The list a message of `t` is for (MAV_MISSION_TYPE_ALL is none of them).
    fn list(&mut self, t: MavMissionType) -> Option<&mut List> {
        let kind = MissionKind::ALL
            .into_iter()
            .find(|&k| wire::mission_type(k) == t)?;
        Some(&mut self.lists[kind as usize])
    }

    fn on_message(&mut self, msg: &MavMessage, now: Instant, out: &mut Vec<MavMessage>) {
        use MavMissionResult::*;
        match msg {
            MavMessage::MISSION_COUNT(c) => {
                let Some(list) = self.list(c.mission_type) else {
                    return;
                };
                if c.count > list.max_items {
                    out.push(list.ack(MAV_MISSION_NO_SPACE));
                    return;
                }
                // The fence's `truncate` does nothing: the old fence stays until the new one is
                // complete.
                if list.kind != MissionKind::Fence {
                    list.stored.truncate(usize::from(c.count));
                }
                list.incoming.clear();
                list.count = c.count;
                list.receiving = c.count > 0;
                list.request_i = 0;
                list.last_receive = now;
                if list.receiving {
                    list.request(now, out);
                } else {
                    if list.kind == MissionKind::Fence {
                        list.stored.clear();
                    }
                    out.push(list.ack(MAV_MISSION_ACCEPTED));
                }
            }
            MavMessage::MISSION_ITEM_INT(i) => {
                let Some(list) = self.list(i.mission_type) else {
                    return;
                };
                if !list.receiving {
                    out.push(list.ack(MAV_MISSION_ERROR));
                } else if i.seq != list.request_i {
                    out.push(list.ack(MAV_MISSION_INVALID_SEQUENCE));
                } else {
                    let stored = match list.kind {
                        MissionKind::Mission => Ok(i.clone()),
                        MissionKind::Fence => fence_item(i),
                        MissionKind::Rally => rally_item(i),
                    };
                    let stored = match stored {
                        Ok(s) => s,
                        Err(result) => {
                            list.receiving = false;
                            out.push(list.ack(result));
                            return;
                        }
                    };
                    let k = usize::from(i.seq);
                    let target = match list.kind {
                        MissionKind::Fence => &mut list.incoming,
                        _ => &mut list.stored,
                    };
                    if k < target.len() {
                        target[k] = stored;
                    } else {
                        target.push(stored);
                    }
                    list.last_receive = now;
                    list.request_i += 1;
                    if list.request_i == list.count {
                        list.receiving = false;
                        let result = if list.kind != MissionKind::Fence {
                            MAV_MISSION_ACCEPTED
                        } else if fence_is_valid(&list.incoming) {
                            list.stored = std::mem::take(&mut list.incoming);
                            MAV_MISSION_ACCEPTED
                        } else {
                            MAV_MISSION_ERROR
                        };
                        out.push(list.ack(result));
                        self.uploads_completed += 1;
                    } else {
                        list.request(now, out);
                    }
                }
            }
            MavMessage::MISSION_REQUEST_LIST(r) => {
                let Some(list) = self.list(r.mission_type) else {
                    return;
                };
                if list.receiving {
                    out.push(list.ack(MAV_MISSION_DENIED));
                    return;
                }
                out.push(wire::count(GCS, list.stored.len() as u16, r.mission_type));
                self.sending = Some(0);
                self.last_download_request = now;
            }
            MavMessage::MISSION_REQUEST_INT(r) => {
                if self.stateful {
                    let Some(next) = self.sending else { return }; // closed: ignored
                    self.last_download_request = now;
                    if r.seq == next {
                        self.sending = Some(next + 1);
                    } else if self.in_order && r.seq + 1 != next {
                        self.sending = None;
                        out.push(wire::ack(GCS, MAV_MISSION_ERROR, r.mission_type));
                        return;
                    }
                }
                let Some(list) = self.list(r.mission_type) else {
                    return;
                };
                if list.receiving {
                    out.push(list.ack(MAV_MISSION_DENIED));
                    return;
                }
                match (list.stored.get(usize::from(r.seq)), list.kind) {
                    // `AP_Rally::get_rally_point_with_index` takes a point at 0, 0 for none.
                    (Some(item), MissionKind::Rally) if item.x == 0 && item.y == 0 => {
                        out.push(list.ack(MAV_MISSION_INVALID_SEQUENCE))
                    }
                    (Some(item), _) => out.push(MavMessage::MISSION_ITEM_INT(item.clone())),
                    (None, MissionKind::Mission) => out.push(list.ack(MAV_MISSION_ERROR)),
                    (None, _) => out.push(list.ack(MAV_MISSION_INVALID_SEQUENCE)),
                }
            }
            MavMessage::MISSION_CLEAR_ALL(c) => {
                let Some(list) = self.list(c.mission_type) else {
                    return;
                };
                // `MissionItemProtocol::handle_mission_clear_all`: refused during an upload.
                if list.receiving {
                    out.push(list.ack(MAV_MISSION_ERROR));
                } else {
                    list.stored.clear();
                    out.push(list.ack(MAV_MISSION_ACCEPTED));
                }
            }
            MavMessage::PARAM_SET(p) => self.on_param_set(p, out),
            _ => {}
        }
    }

    /// `GCS_MAVLINK::handle_param_set`, and the PARAM_VALUE that `AP_Param::save` broadcasts.
    fn on_param_set(&mut self, p: &PARAM_SET_DATA, out: &mut Vec<MavMessage>) {
        self.param_sets += 1;
        let name = wire::param_name(&p.param_id);
        let error = |error| {
            MavMessage::PARAM_ERROR(PARAM_ERROR_DATA {
                param_index: -1,
                target_system: GCS.0,
                target_component: GCS.1,
                param_id: p.param_id,
                error,
            })
        };
        let total = self.params.len() as u16;
        let Some(param) = self.params.iter_mut().find(|q| q.name == name) else {
            if self.param_errors {
                out.push(error(MavParamError::MAV_PARAM_ERROR_DOES_NOT_EXIST));
            }
            return;
        };
        if !p.param_value.is_finite() {
            if self.param_errors {
                out.push(error(MavParamError::MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE));
            }
            return;
        }
        param.value = if param.integer {
            // `AP_Param::set_float`: 0.01 away from zero, then the integer conversion.
            let v = p.param_value + 0.01f32.copysign(p.param_value);
            (v as i32) as f32
        } else {
            p.param_value
        };
        out.push(MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
            param_value: param.value,
            param_count: total,
            param_index: u16::MAX,
            param_id: p.param_id,
            param_type: if param.integer {
                MavParamType::MAV_PARAM_TYPE_INT32
            } else {
                MavParamType::MAV_PARAM_TYPE_REAL32
            },
        }));
    }

    /// ArduPilot's `update()`: re-ask, or cancel a stalled upload; close a silent download.
    fn tick(&mut self, now: Instant, out: &mut Vec<MavMessage>) {
        for list in &mut self.lists {
            if !list.receiving {
                continue;
            }
            if now - list.last_receive > self.upload_timeout {
                list.receiving = false;
                out.push(list.ack(MavMissionResult::MAV_MISSION_OPERATION_CANCELLED));
            } else if now - list.last_request > self.re_request {
                list.request(now, out);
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
            MavMessage::PARAM_SET(_) | MavMessage::PARAM_VALUE(_) => 37,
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
