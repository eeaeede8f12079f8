//! The tokio driver: it moves bytes between the `mavlink` crate's connection and a
//! [`Transfer`] state machine, and does nothing else of the protocol.
//!
//! It sends our HEARTBEAT as a ground station at 1 Hz, finds the vehicle (the first HEARTBEAT
//! of an autopilot, unless the target is given), drops traffic from other systems and messages
//! addressed to other systems, feeds the rest to the machine with the current time, and ticks
//! the machine at its deadlines. A reader task receives frames so that no frame is lost to a
//! cancelled read. Each transfer's progress goes to the caller's [`Progress`] under a task
//! name: "upload", "download", "read-back" (the download that verifies an upload), "clear".

use std::sync::Arc;
use std::time::Duration;

use mavlink::dialects::common::{MavAutopilot, MavMessage, MavType, HEARTBEAT_DATA};
use mavlink::{AsyncConnection, AsyncMavConnection, MavHeader, Message};
use tokio::sync::mpsc;
use tokio::time::Instant;

use super::clear::Clear;
use super::connection::{self, Endpoint};
use super::download::Download;
use super::error::LinkError;
use super::machine::{Action, Timing, Transfer};
use super::rtt::RttEstimator;
use super::terrain::{HeightSource, Served, TerrainOptions, TerrainServer, TerrainStats};
use super::upload::Upload;
use super::verify_for;
use super::wire::{self, Address};
use super::{LinkOptions, UploadReport};
use crate::mission::{Mission, Vehicle};
use crate::progress::{Progress, Silent};

#[path = "lists.rs"]
mod lists;
pub use lists::ListReport;

/// How often our HEARTBEAT goes out.
const HEARTBEAT_PERIOD: Duration = Duration::from_secs(1);

/// Frames buffered between the reader task and the driver.
const INBOX: usize = 1024;

/// What the reader task hands over.
// Nearly every value is a frame: boxing it would only add an allocation per message.
#[allow(clippy::large_enum_variant)]
enum Inbound {
    /// A CRC-valid (and, with a key, correctly signed) frame, decoded if the dialect could.
    Frame {
        system: u32,
        component: u8,
        message_id: u32,
        message: Result<MavMessage, String>,
    },
    /// The connection ended (TCP closed, serial error).
    Closed(String),
}

/// One transfer's progress under its task name; dropped on every way out of [`Session::run`]
/// (a cancelled future's included), it finishes the task.
struct TaskProgress<'a> {
    progress: &'a dyn Progress,
    task: &'a str,
}

impl TaskProgress<'_> {
    fn update(&self, done: usize, total: usize) {
        self.progress.update(self.task, done, total);
    }
}

impl Drop for TaskProgress<'_> {
    fn drop(&mut self) {
        self.progress.finish(self.task);
    }
}

/// An open link to one vehicle, ready for uploads, downloads and clears.
///
/// Dropping it closes the connection.
pub struct Session {
    conn: Arc<AsyncConnection<MavMessage>>,
    inbox: mpsc::Receiver<Inbound>,
    reader: tokio::task::JoinHandle<()>,
    endpoint: Endpoint,
    opts: LinkOptions,
    own: MavHeader,
    target: Address,
    /// The vehicle's kind, from its HEARTBEAT's MAV_TYPE, once heard.
    heard: Option<Vehicle>,
    /// The vehicle's autopilot, from its HEARTBEAT, once heard: it decides the download window.
    autopilot: Option<MavAutopilot>,
    /// The link's round-trip estimate, carried from one transfer to the next.
    rtt: Option<RttEstimator>,
    next_heartbeat: Instant,
    /// Answers the vehicle's terrain requests alongside every transfer, once given a source.
    terrain: Option<TerrainServer>,
    /// Terrain messages heard from the vehicle before it was found (kept for the server).
    early: Vec<(u32, u8, MavMessage)>,
}

impl Drop for Session {
    fn drop(&mut self) {
        self.reader.abort();
    }
}

async fn read_loop(conn: Arc<AsyncConnection<MavMessage>>, tx: mpsc::Sender<Inbound>) {
    loop {
        let inbound = match conn.recv_raw().await {
            Ok(raw) => Inbound::Frame {
                system: raw.system_id(),
                component: raw.component_id(),
                message_id: raw.message_id(),
                message: MavMessage::parse(raw.version(), raw.message_id(), raw.payload())
                    .map_err(|e| e.to_string()),
            },
            Err(e) => Inbound::Closed(format!("the connection closed ({e})")),
        };
        let closed = matches!(inbound, Inbound::Closed(_));
        if tx.send(inbound).await.is_err() || closed {
            return;
        }
    }
}

impl Session {
    /// Open `url` and find the vehicle: wait for its HEARTBEAT unless `opts.target` is given
    /// and the transport can send first (with `udpin` nothing can be sent before the vehicle
    /// has been heard). Waits at most `opts.connect_timeout`.
    pub async fn connect(url: &str, opts: &LinkOptions) -> Result<Session, LinkError> {
        let endpoint = connection::parse_url(url)?;
        let conn =
            Arc::new(connection::open(&endpoint, opts.connect_timeout, opts.signing_key).await?);
        let (tx, inbox) = mpsc::channel(INBOX);
        let reader = tokio::spawn(read_loop(conn.clone(), tx));
        let must_listen = opts.target.is_none() || endpoint.must_hear_first();
        let mut session = Session {
            conn,
            inbox,
            reader,
            endpoint,
            opts: opts.clone(),
            own: MavHeader {
                system_id: u32::from(opts.system_id),
                component_id: opts.component_id,
                sequence: 0,
            },
            target: opts.target.unwrap_or((0, 0)),
            heard: None,
            autopilot: None,
            rtt: None,
            next_heartbeat: Instant::now(),
            terrain: None,
            early: Vec::new(),
        };
        if let Err(detail) = session.heartbeat_if_due().await {
            return Err(session.setup_error(detail));
        }
        if must_listen {
            session.find_vehicle().await?;
        }
        Ok(session)
    }

    /// Answer the vehicle's terrain requests from `source` during every transfer and watch
    /// from now on ([`TerrainServer`], paced by `opts`).
    pub fn serve_terrain(&mut self, source: Arc<dyn HeightSource>, opts: TerrainOptions) {
        self.terrain = Some(TerrainServer::new(source, opts));
    }

    /// The terrain server's pacing for this session's link ([`TerrainOptions::for_link`]).
    pub fn terrain_options(&self) -> TerrainOptions {
        TerrainOptions::for_link(self.endpoint.scheme, &self.endpoint.url)
    }

    /// What the terrain server did so far; `None` without one.
    pub fn terrain_stats(&self) -> Option<TerrainStats> {
        self.terrain.as_ref().map(TerrainServer::stats)
    }

    /// The terrain server's stats if the vehicle asked it anything.
    pub(super) fn terrain_asked(&self) -> Option<TerrainStats> {
        self.terrain_stats().filter(TerrainStats::asked)
    }

    /// The vehicle's system and component id.
    pub fn target(&self) -> Address {
        self.target
    }

    /// The vehicle's kind as its last HEARTBEAT told ([`vehicle_of`]); `None` until one with
    /// a known MAV_TYPE was heard from the target.
    pub fn vehicle(&self) -> Option<Vehicle> {
        self.heard
    }

    /// The timeout and retry policy of this session's transfers.
    pub fn timing(&self) -> Timing {
        Timing {
            timeout: self.opts.timeout,
            retries: self.opts.retries,
            floor: self.opts.min_timeout,
        }
    }

    /// Upload `mission` (item 0 is home), reporting to `progress` as "upload". The report
    /// counts retries and the time from MISSION_COUNT to the vehicle's ACK.
    pub async fn upload(
        &mut self,
        mission: &Mission,
        progress: &dyn Progress,
    ) -> Result<UploadReport, LinkError> {
        let machine = Upload::new(mission, self.target, self.timing())?;
        let started = std::time::Instant::now();
        let stats = self.run(machine, "upload", progress).await?;
        Ok(self.upload_report(mission.items.len(), started.elapsed(), stats, true))
    }

    /// Upload `mission`, read it back and verify it ([`super::verify_for`]) by the storage
    /// rules of the vehicle's kind as its HEARTBEAT tells ([`Session::vehicle`]), else of
    /// `mission.vehicle`; see [`super::upload_and_verify`].
    pub async fn upload_and_verify(
        &mut self,
        mission: &Mission,
        progress: &dyn Progress,
    ) -> Result<UploadReport, LinkError> {
        // Asked after the read-back: by then the vehicle's heartbeats have been heard.
        let rules = |session: &Session| session.vehicle().unwrap_or(mission.vehicle);
        let started = std::time::Instant::now();
        let mut report = match self.upload(mission, progress).await {
            Ok(report) => report,
            Err(e @ LinkError::UploadIncomplete { stats, .. }) if e.upload_may_be_complete() => {
                let elapsed = started.elapsed();
                match self.read_back(progress).await {
                    Ok(got) if verify_for(rules(self), mission, &got).is_ok() => {
                        return Ok(self.upload_report(mission.items.len(), elapsed, stats, false))
                    }
                    _ => return Err(e),
                }
            }
            Err(e) => return Err(e),
        };
        let got = self.read_back(progress).await?;
        verify_for(rules(self), mission, &got)
            .map_err(|mismatches| LinkError::VerifyFailed { mismatches })?;
        report.verified = true;
        report.round_trip = self.round_trip();
        Ok(report)
    }

    /// Read the vehicle's mission, reporting to `progress` as "download".
    pub async fn download(&mut self, progress: &dyn Progress) -> Result<Mission, LinkError> {
        self.download_as("download", progress).await
    }

    /// Read the vehicle's mission back to verify an upload: a download reported as "read-back".
    pub(super) async fn read_back(
        &mut self,
        progress: &dyn Progress,
    ) -> Result<Mission, LinkError> {
        self.download_as("read-back", progress).await
    }

    async fn download_as(
        &mut self,
        task: &str,
        progress: &dyn Progress,
    ) -> Result<Mission, LinkError> {
        let machine = Download::new(
            self.target,
            self.heard.unwrap_or_default(),
            self.timing(),
            self.opts.max_items,
        )
        .windowed(self.download_window());
        self.run(machine, task, progress).await
    }

    /// How many download requests may be in flight: ArduPilot answers each request on its own
    /// (docs/mavlink.md); any other autopilot, or one not heard yet, gets one at a time.
    fn download_window(&self) -> usize {
        match self.autopilot {
            Some(MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA) => self.opts.download_window,
            _ => 1,
        }
    }

    /// The link's round-trip estimate so far (`None` before the first transfer's answers).
    pub fn round_trip(&self) -> Option<Duration> {
        self.rtt.and_then(|r| r.srtt())
    }

    /// Erase the vehicle's mission. One message and its answer: no progress worth reporting.
    pub async fn clear(&mut self) -> Result<(), LinkError> {
        let machine = Clear::new(self.target, self.timing());
        self.run(machine, "clear", &Silent).await
    }

    /// Run one transfer to its end, reporting the machine's progress to `progress` as `task`
    /// and finishing `task` however the transfer ends.
    pub async fn run<T: Transfer>(
        &mut self,
        machine: T,
        task: &str,
        progress: &dyn Progress,
    ) -> Result<T::Output, LinkError> {
        self.run_until(machine, task, progress, std::future::pending())
            .await
    }

    /// [`Session::run`], until `stop` completes: then the machine hears of it
    /// ([`Transfer::on_interrupt`]) and decides how the transfer ends.
    pub async fn run_until<T: Transfer>(
        &mut self,
        mut machine: T,
        task: &str,
        progress: &dyn Progress,
        stop: impl std::future::Future<Output = ()>,
    ) -> Result<T::Output, LinkError> {
        let operation = machine.operation();
        let mut stop = std::pin::pin!(stop);
        let mut stopped = false;
        let report = TaskProgress { progress, task };
        if let Some(rtt) = self.rtt {
            machine.seed_rtt(rtt);
        }
        // Terrain requests heard while the vehicle was being found are owed their answers.
        for (system, component, msg) in std::mem::take(&mut self.early) {
            if system == u32::from(self.target.0) {
                if let Some(msg) = self.relevant(component, msg) {
                    let served = self.terrain_message(&msg);
                    self.serve(served, task, progress)
                        .await
                        .map_err(|detail| LinkError::Link { operation, detail })?;
                }
            }
        }
        // Leftovers of an earlier transfer (late duplicates) are not answers to this one, but
        // a terrain request among them is still owed its answer.
        while let Ok(inbound) = self.inbox.try_recv() {
            match inbound {
                Inbound::Closed(detail) => return Err(LinkError::Link { operation, detail }),
                Inbound::Frame {
                    system,
                    component,
                    message: Ok(msg),
                    ..
                } if system == u32::from(self.target.0) => {
                    if let Some(msg) = self.relevant(component, msg) {
                        let served = self.terrain_message(&msg);
                        self.serve(served, task, progress)
                            .await
                            .map_err(|detail| LinkError::Link { operation, detail })?;
                    }
                }
                Inbound::Frame { .. } => {}
            }
        }
        let mut actions = machine.start(Instant::now().into_std());
        loop {
            for action in actions.drain(..) {
                match action {
                    Action::Send(msg) => {
                        if let Err(detail) = self.send(&msg).await {
                            return Err(machine.abort(LinkError::Link { operation, detail }));
                        }
                    }
                    Action::Progress { done, total } => report.update(done, total),
                    Action::Status(text) => progress.status(task, &text),
                    Action::Note(text) => progress.note(task, &text),
                    Action::Done(result) => {
                        self.rtt = Some(machine.rtt());
                        return result;
                    }
                }
            }
            let deadline = machine.deadline().map(Instant::from_std);
            let terrain_due = self
                .terrain
                .as_ref()
                .and_then(TerrainServer::deadline)
                .map(Instant::from_std);
            let wake = [deadline, terrain_due]
                .into_iter()
                .flatten()
                .fold(self.next_heartbeat, Instant::min);
            tokio::select! {
                biased;
                () = &mut stop, if !stopped => {
                    stopped = true;
                    actions = machine.on_interrupt(Instant::now().into_std());
                }
                inbound = self.inbox.recv() => match inbound {
                    Some(Inbound::Frame { system, component, message_id, message }) => {
                        if system == u32::from(self.target.0) {
                            let now = Instant::now().into_std();
                            match message {
                                Ok(msg) => {
                                    if let Some(msg) = self.relevant(component, msg) {
                                        let served = self.terrain_message(&msg);
                                        if let Err(detail) = self.serve(served, task, progress).await {
                                            return Err(machine.abort(LinkError::Link { operation, detail }));
                                        }
                                        actions = machine.on_message(&msg, now);
                                    }
                                }
                                Err(detail) => actions = machine.on_undecodable(message_id, &detail, now),
                            }
                        }
                    }
                    Some(Inbound::Closed(detail)) => {
                        return Err(machine.abort(LinkError::Link { operation, detail }));
                    }
                    None => {
                        let detail = "the receiving task stopped".to_string();
                        return Err(machine.abort(LinkError::Link { operation, detail }));
                    }
                },
                _ = tokio::time::sleep_until(wake) => {}
            }
            // Checked after every wake-up, so that a flood of traffic cannot starve the timers.
            if let Err(detail) = self.heartbeat_if_due().await {
                return Err(machine.abort(LinkError::Link { operation, detail }));
            }
            let now = Instant::now();
            if terrain_due.is_some_and(|d| now >= d) {
                let served = match self.terrain.as_mut() {
                    Some(t) => t.on_tick(now.into_std()),
                    None => Vec::new(),
                };
                if let Err(detail) = self.serve(served, task, progress).await {
                    return Err(machine.abort(LinkError::Link { operation, detail }));
                }
            }
            if deadline.is_some_and(|d| now >= d) {
                actions.extend(machine.on_tick(now.into_std()));
            }
        }
    }

    /// The terrain server's answers to `msg` (none without a server).
    fn terrain_message(&mut self, msg: &MavMessage) -> Vec<Served> {
        match self.terrain.as_mut() {
            Some(t) => t.on_message(msg, Instant::now().into_std()),
            None => Vec::new(),
        }
    }

    /// Send the terrain server's messages and pass its notes to `progress` under `task`.
    async fn serve(
        &mut self,
        served: Vec<Served>,
        task: &str,
        progress: &dyn Progress,
    ) -> Result<(), String> {
        for s in served {
            match s {
                Served::Send(msg) => self.send(&msg).await?,
                Served::Note(text) => progress.note(task, &text),
            }
        }
        Ok(())
    }

    /// Note the vehicle's kind from its HEARTBEAT.
    fn note_heartbeat(&mut self, h: &HEARTBEAT_DATA) {
        if let Some(v) = vehicle_of(h.mavtype) {
            self.heard = Some(v);
        }
        if h.autopilot != MavAutopilot::MAV_AUTOPILOT_INVALID {
            self.autopilot = Some(h.autopilot);
        }
    }

    /// Keep `msg` (from component `component` of the target system) if it concerns us; note
    /// the vehicle's kind. Only the autopilot's own HEARTBEAT goes on (a flight watch reads
    /// the mode and the armed state from it; the mission transfers ignore it).
    fn relevant(&mut self, component: u8, msg: MavMessage) -> Option<MavMessage> {
        if let MavMessage::HEARTBEAT(h) = &msg {
            if component != self.target.1 {
                return None;
            }
            self.note_heartbeat(h);
            return Some(msg);
        }
        let for_other = |to: Option<u8>, us: u8| to.is_some_and(|t| t != 0 && t != us);
        if for_other(msg.target_system_id(), self.opts.system_id)
            || for_other(msg.target_component_id(), self.opts.component_id)
        {
            return None;
        }
        Some(msg)
    }

    async fn send(&self, msg: &MavMessage) -> Result<(), String> {
        self.conn
            .send(&self.own, msg)
            .await
            .map(|_| ())
            .map_err(|e| format!("sending {} failed: {e}", msg.message_name()))
    }

    /// Send our HEARTBEAT if a second has passed since the last one.
    async fn heartbeat_if_due(&mut self) -> Result<(), String> {
        let now = Instant::now();
        if now < self.next_heartbeat {
            return Ok(());
        }
        self.next_heartbeat = now + HEARTBEAT_PERIOD;
        self.send(&wire::heartbeat()).await
    }

    /// A failure while the link is being set up.
    fn setup_error(&self, detail: String) -> LinkError {
        LinkError::Connect {
            url: self.endpoint.url.clone(),
            source: std::io::Error::other(detail),
        }
    }

    /// Wait for the vehicle: its HEARTBEAT (an autopilot's, not a ground station's), or with
    /// a given target any frame from that system.
    async fn find_vehicle(&mut self) -> Result<(), LinkError> {
        let wait = self.opts.connect_timeout;
        let give_up = Instant::now() + wait;
        let wanted = self.opts.target;
        loop {
            tokio::select! {
                inbound = self.inbox.recv() => match inbound {
                    Some(Inbound::Frame { system, component, message, .. }) => {
                        if let Ok(
                            m @ (MavMessage::TERRAIN_REQUEST(_) | MavMessage::TERRAIN_CHECK(_)),
                        ) = &message
                        {
                            // Bounded: a vehicle asks every 2 s, and finding it takes seconds.
                            if self.early.len() < 64 {
                                self.early.push((system, component, m.clone()));
                            }
                        }
                        let Ok(system8) = u8::try_from(system) else { continue };
                        let heartbeat = match &message {
                            Ok(MavMessage::HEARTBEAT(h)) => Some(h),
                            _ => None,
                        };
                        match wanted {
                            Some((sys, _)) if sys == system8 => {
                                if let Some(h) = heartbeat {
                                    self.note_heartbeat(h);
                                }
                                return Ok(());
                            }
                            Some(_) => {}
                            None => {
                                if let Some(h) = heartbeat {
                                    let autopilot = h.autopilot != MavAutopilot::MAV_AUTOPILOT_INVALID
                                        && h.mavtype != MavType::MAV_TYPE_GCS;
                                    if autopilot && system8 != self.opts.system_id {
                                        self.target = (system8, component);
                                        self.note_heartbeat(h);
                                        return Ok(());
                                    }
                                }
                            }
                        }
                    }
                    Some(Inbound::Closed(detail)) => return Err(self.setup_error(detail)),
                    None => return Err(self.setup_error("the receiving task stopped".to_string())),
                },
                _ = tokio::time::sleep_until(give_up.min(self.next_heartbeat)) => {}
            }
            if Instant::now() >= give_up {
                return Err(self.no_vehicle(wait));
            }
            if let Err(detail) = self.heartbeat_if_due().await {
                return Err(self.setup_error(detail));
            }
        }
    }

    fn no_vehicle(&self, waited: Duration) -> LinkError {
        let (what, hint) = match (self.opts.target, self.endpoint.must_hear_first()) {
            (Some(_), _) => (
                "nothing from the --target system",
                "check --target, the URL, and the signing key if the vehicle signs",
            ),
            (None, true) => (
                "no autopilot HEARTBEAT",
                "with udpin the vehicle must send to this address (ArduPilot SITL sends to \
                 127.0.0.1:14550); check the URL, and the signing key if the vehicle signs",
            ),
            (None, false) => (
                "no autopilot HEARTBEAT",
                "check the URL, that the vehicle is powered and connected, and the signing key \
                 if the vehicle signs",
            ),
        };
        LinkError::NoVehicle {
            url: self.endpoint.url.clone(),
            waited,
            what,
            hint,
        }
    }
}

/// The kind of vehicle a HEARTBEAT's MAV_TYPE announces, as far as mission storage goes:
/// ArduPlane reports FIXED_WING, or a VTOL type when a quadplane's Q_MAV_TYPE sets one
/// (`ArduPlane/quadplane.cpp`, `QuadPlane::get_mav_type`), and stores as an ArduPlane build;
/// the multirotor and helicopter types are ArduCopter's. Any other type is `None` (not known).
pub fn vehicle_of(t: MavType) -> Option<Vehicle> {
    use MavType::*;
    match t {
        MAV_TYPE_FIXED_WING
        | MAV_TYPE_VTOL_TAILSITTER_DUOROTOR
        | MAV_TYPE_VTOL_TAILSITTER_QUADROTOR
        | MAV_TYPE_VTOL_TILTROTOR
        | MAV_TYPE_VTOL_FIXEDROTOR
        | MAV_TYPE_VTOL_TAILSITTER
        | MAV_TYPE_VTOL_TILTWING
        | MAV_TYPE_VTOL_RESERVED5 => Some(Vehicle::Plane),
        MAV_TYPE_QUADROTOR | MAV_TYPE_COAXIAL | MAV_TYPE_HELICOPTER | MAV_TYPE_HEXAROTOR
        | MAV_TYPE_OCTOROTOR | MAV_TYPE_TRICOPTER | MAV_TYPE_DODECAROTOR | MAV_TYPE_DECAROTOR => {
            Some(Vehicle::Copter)
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heartbeat_types_name_the_storage_rules() {
        assert_eq!(
            vehicle_of(MavType::MAV_TYPE_FIXED_WING),
            Some(Vehicle::Plane)
        );
        assert_eq!(
            vehicle_of(MavType::MAV_TYPE_VTOL_TILTROTOR),
            Some(Vehicle::Plane)
        );
        assert_eq!(
            vehicle_of(MavType::MAV_TYPE_QUADROTOR),
            Some(Vehicle::Copter)
        );
        assert_eq!(
            vehicle_of(MavType::MAV_TYPE_HELICOPTER),
            Some(Vehicle::Copter)
        );
        for unknown in [
            MavType::MAV_TYPE_GENERIC,
            MavType::MAV_TYPE_GCS,
            MavType::MAV_TYPE_GROUND_ROVER,
        ] {
            assert_eq!(vehicle_of(unknown), None, "{unknown:?}");
        }
    }
}
