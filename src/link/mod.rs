//! MAVLink delivery: upload, download and clear a mission, and verify what the vehicle stored.
//!
//! The mission protocol (docs/mavlink.md: its rules and what ArduPilot was seen to do) lives in
//! state machines that are fed messages and clock ticks and answer with messages to send
//! ([`upload::Upload`], [`download::Download`], [`clear::Clear`]); they never touch a socket,
//! so tests drive every fault without one. The tokio [`Session`] only moves bytes through the
//! `mavlink` crate (which does all framing and signing), keeps our ground-station HEARTBEAT
//! going, and reports each transfer's progress to the caller's [`Progress`]: the library draws
//! nothing itself.
//!
//! ```no_run
//! # fn demo(mission: &mavplan::mission::Mission) -> Result<(), mavplan::link::LinkError> {
//! use mavplan::link::{blocking, LinkOptions};
//! use mavplan::progress::Silent;
//! let opts = LinkOptions::default();
//! let report = blocking::upload_and_verify("udpin:127.0.0.1:14550", mission, &opts, &Silent)?;
//! println!("{} items in {:?}", report.items, report.elapsed);
//! # Ok(()) }
//! ```

pub mod clear;
pub mod connection;
pub mod download;
mod driver;
pub mod error;
pub mod machine;
pub mod params;
pub mod rtt;
pub mod signing;
pub mod terrain;
pub mod terrain_wait;
pub mod upload;
pub mod verify;
pub mod watch;
pub mod wire;

#[cfg(test)]
mod lists_tests;
#[cfg(test)]
mod sim;
#[cfg(test)]
mod sim_tests;
#[cfg(test)]
mod terrain_tests;
#[cfg(test)]
mod testkit;
#[cfg(test)]
mod watch_tests;

use std::sync::Arc;
use std::time::Duration;

pub use driver::{vehicle_of, ListReport, Session};
pub use error::{LinkError, Operation};
pub use signing::{key_from_passphrase, load_signing_key};
pub use terrain::{HeightSource, TerrainOptions, TerrainStats};
pub use upload::UploadStats;
pub use verify::{
    stored_form, stored_list_form, verify, verify_for, verify_list, ItemField, Mismatch,
};

use crate::flight::Flight;
use crate::mission::{Mission, MissionItem, MissionKind};
use crate::progress::Progress;
pub use watch::WatchOptions;

/// How mavplan talks to a vehicle.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkOptions {
    /// The longest wait for an answer before sending again, and the wait before the link's
    /// round trip is measured (default 1500 ms); the wait adapts to the link below it.
    pub timeout: Duration,
    /// Patience: a transfer fails after `(retries + 1) × timeout` without progress (default 5).
    pub retries: u32,
    /// The shortest wait for an answer before sending again (default 20 ms); equal to
    /// `timeout`, the timer is fixed.
    pub min_timeout: Duration,
    /// The vehicle's (system id, component id); `None`: the first autopilot HEARTBEAT heard.
    pub target: Option<(u8, u8)>,
    /// MAVLink 2 signing key: sign what we send, drop unsigned or wrongly signed messages.
    pub signing_key: Option<[u8; 32]>,
    /// Our system id (default 255, a ground station).
    pub system_id: u8,
    /// Our component id (default 190, MAV_COMP_ID_MISSIONPLANNER).
    pub component_id: u8,
    /// How long to wait for a TCP connection and for the vehicle's first HEARTBEAT (default 5 s;
    /// vehicles send one a second).
    pub connect_timeout: Duration,
    /// The most items a download accepts (default 10 000); a larger MISSION_COUNT is refused.
    pub max_items: usize,
    /// The most download requests in flight with an ArduPilot vehicle (default 16; other
    /// autopilots get one at a time); 1 turns the window off.
    pub download_window: usize,
}

impl Default for LinkOptions {
    fn default() -> Self {
        let timing = machine::Timing::default();
        LinkOptions {
            timeout: timing.timeout,
            retries: timing.retries,
            min_timeout: timing.floor,
            target: None,
            signing_key: None,
            system_id: 255,
            component_id: 190,
            connect_timeout: Duration::from_secs(5),
            max_items: download::DEFAULT_MAX_ITEMS,
            download_window: download::DEFAULT_WINDOW,
        }
    }
}

/// What an upload did.
#[derive(Debug, Clone, PartialEq)]
pub struct UploadReport {
    /// Items uploaded (home included).
    pub items: usize,
    /// The vehicle's (system id, component id).
    pub target: (u8, u8),
    /// Time from the first MISSION_COUNT to the vehicle's ACK.
    pub elapsed: Duration,
    /// Resends, duplicates and the like.
    pub stats: UploadStats,
    /// Whether the vehicle's final MISSION_ACK(ACCEPTED) arrived (if it was lost, only a
    /// read-back can tell that the upload is complete).
    pub confirmed: bool,
    /// Whether the mission was read back and matched ([`upload_and_verify`]).
    pub verified: bool,
    /// The link's smoothed round trip as the transfers measured it (`None` if no answer was a
    /// clean sample).
    pub round_trip: Option<Duration>,
    /// What the terrain server did, if it was given a source and the vehicle asked
    /// ([`deliver`]).
    pub terrain: Option<TerrainStats>,
}

/// Upload `mission` to the vehicle at `url`, reporting to `progress` as "upload".
pub async fn upload(
    url: &str,
    mission: &Mission,
    opts: &LinkOptions,
    progress: &dyn Progress,
) -> Result<UploadReport, LinkError> {
    Session::connect(url, opts)
        .await?
        .upload(mission, progress)
        .await
}

/// Upload `mission`, read it back over the same link and verify it ([`verify_for`]) by the
/// storage rules of the vehicle's kind as its HEARTBEAT tells ([`Session::vehicle`]), else of
/// `mission.vehicle`; a difference is [`LinkError::VerifyFailed`]. `progress` hears "upload",
/// then "read-back".
///
/// When the vehicle asked for every item but its final ACK was lost
/// ([`LinkError::upload_may_be_complete`]), the read-back decides: a matching mission is a
/// success (`confirmed: false`), anything else returns the upload's error.
pub async fn upload_and_verify(
    url: &str,
    mission: &Mission,
    opts: &LinkOptions,
    progress: &dyn Progress,
) -> Result<UploadReport, LinkError> {
    Session::connect(url, opts)
        .await?
        .upload_and_verify(mission, progress)
        .await
}

/// Upload `mission` (read it back and verify it with `verify`, as [`upload_and_verify`]),
/// answering the vehicle's terrain requests from `terrain` throughout; when the vehicle asked,
/// the session stays open while it still asks ([`terrain_wait::Linger`], at most
/// [`terrain_wait::MAX_LINGER`]), and the report holds the server's stats.
pub async fn deliver(
    url: &str,
    mission: &Mission,
    opts: &LinkOptions,
    verify: bool,
    terrain: Option<Arc<dyn HeightSource>>,
    progress: &dyn Progress,
) -> Result<UploadReport, LinkError> {
    let mut session = Session::connect(url, opts).await?;
    if let Some(source) = terrain {
        let pacing = session.terrain_options();
        session.serve_terrain(source, pacing);
    }
    let mut report = if verify {
        session.upload_and_verify(mission, progress).await?
    } else {
        session.upload(mission, progress).await?
    };
    if session.terrain_asked().is_some() {
        let linger = terrain_wait::Linger::new(terrain_wait::MAX_LINGER);
        session.run(linger, "terrain", progress).await?;
    }
    report.terrain = session.terrain_asked();
    Ok(report)
}

/// Answer the vehicle's terrain requests at `url` from `source` until `stop` completes (or
/// nothing was heard from the vehicle for `link_timeout`: [`LinkError::Link`]), reporting to
/// `progress` as "terrain"; what the server did.
pub async fn serve_terrain(
    url: &str,
    opts: &LinkOptions,
    source: Arc<dyn HeightSource>,
    link_timeout: Duration,
    progress: &dyn Progress,
    stop: impl std::future::Future<Output = ()>,
) -> Result<TerrainStats, LinkError> {
    let mut session = Session::connect(url, opts).await?;
    let pacing = session.terrain_options();
    session.serve_terrain(source, pacing);
    let serving = terrain_wait::ServeUntil::new(link_timeout);
    session
        .run_until(serving, "terrain", progress, stop)
        .await?;
    Ok(session.terrain_stats().unwrap_or_default())
}

/// What [`fly`] did: the delivery, and the flight it watched.
#[derive(Debug, Clone)]
pub struct FlyReport {
    /// The upload, unless the mission was only checked against the vehicle's.
    pub upload: Option<UploadReport>,
    /// The fence and rally points uploaded and verified with it (those the mission has).
    pub lists: Vec<ListReport>,
    /// The parameters set after the upload, as the vehicle echoed them.
    pub params: Vec<(String, f32)>,
    /// The vehicle's (system id, component id).
    pub target: (u8, u8),
    /// What was recorded.
    pub flight: Flight,
    /// What the terrain server did, if it was given a source and the vehicle asked.
    pub terrain: Option<TerrainStats>,
}

/// Deliver `mission` to the vehicle at `url` and watch it fly ([`watch::Watch`]), reporting
/// to `progress` as "upload", "read-back", then "flight". With `upload` the mission is
/// uploaded and verified ([`upload_and_verify`]), then its fence and rally points if it has
/// them, then `params` are set ([`Session::set_params`]); without, the vehicle's mission is
/// read and must match it before mavplan arms anything (without `watch.arm` a difference is a
/// note). The watch ends when `stop` completes, keeping what it recorded. With `terrain` the
/// vehicle's terrain requests are answered from it throughout.
#[allow(clippy::too_many_arguments)]
pub async fn fly(
    url: &str,
    mission: &Mission,
    opts: &LinkOptions,
    watch: WatchOptions,
    upload: bool,
    params: &[(&str, f32)],
    terrain: Option<Arc<dyn HeightSource>>,
    progress: &dyn Progress,
    stop: impl std::future::Future<Output = ()>,
) -> Result<FlyReport, LinkError> {
    let mut session = Session::connect(url, opts).await?;
    if let Some(source) = terrain {
        let pacing = session.terrain_options();
        session.serve_terrain(source, pacing);
    }
    let (mut lists, mut set) = (Vec::new(), Vec::new());
    let upload = if upload {
        let report = session.upload_and_verify(mission, progress).await?;
        for kind in [MissionKind::Fence, MissionKind::Rally] {
            if !mission.items_of(kind).is_empty() {
                let upload = session
                    .upload_and_verify_list(kind, mission, progress)
                    .await?;
                lists.push(ListReport { kind, upload });
            }
        }
        if !params.is_empty() {
            set = session.set_params(params).await?;
        }
        Some(report)
    } else {
        let got = session.read_back(progress).await?;
        let rules = session.vehicle().unwrap_or(mission.vehicle);
        if let Err(mismatches) = verify_for(rules, mission, &got) {
            let e = LinkError::VerifyFailed { mismatches };
            if watch.arm {
                return Err(LinkError::WillNotArm {
                    why: format!("the vehicle's mission is not the one given ({e})"),
                });
            }
            progress.note(
                "flight",
                &format!("the vehicle's mission is not the one given: {e}"),
            );
        }
        None
    };
    let target = session.target();
    let machine = watch::Watch::new(mission, target, session.timing(), watch);
    let flight = session.run_until(machine, "flight", progress, stop).await?;
    Ok(FlyReport {
        upload,
        lists,
        params: set,
        target,
        flight,
        terrain: session.terrain_asked(),
    })
}

/// Read the mission of the vehicle at `url`, reporting to `progress` as "download".
pub async fn download(
    url: &str,
    opts: &LinkOptions,
    progress: &dyn Progress,
) -> Result<Mission, LinkError> {
    Session::connect(url, opts).await?.download(progress).await
}

/// Erase the mission of the vehicle at `url`.
pub async fn clear(url: &str, opts: &LinkOptions) -> Result<(), LinkError> {
    Session::connect(url, opts).await?.clear().await
}

/// What [`deliver_lists`] did: one report per list sent, in the order sent.
#[derive(Debug, Clone, PartialEq)]
pub struct DeliveryReport {
    /// The vehicle's (system id, component id).
    pub target: (u8, u8),
    /// Each list sent (mission, fence, rally, as selected and not empty).
    pub lists: Vec<ListReport>,
    /// What the terrain server did, if it was given a source and the vehicle asked.
    pub terrain: Option<TerrainStats>,
}

/// Upload every list of `kinds` that `mission` has (not empty), in the order mission, fence,
/// rally, each read back and verified with `verify` ([`Session::deliver_lists`]), answering the
/// vehicle's terrain requests from `terrain` as [`deliver`] does. `progress` hears "upload",
/// "read-back", "fence upload", "fence read-back", "rally upload", "rally read-back".
pub async fn deliver_lists(
    url: &str,
    mission: &Mission,
    kinds: &[MissionKind],
    opts: &LinkOptions,
    verify: bool,
    terrain: Option<Arc<dyn HeightSource>>,
    progress: &dyn Progress,
) -> Result<DeliveryReport, LinkError> {
    let mut session = Session::connect(url, opts).await?;
    if let Some(source) = terrain {
        let pacing = session.terrain_options();
        session.serve_terrain(source, pacing);
    }
    let mut lists = session
        .deliver_lists(mission, kinds, verify, progress)
        .await?;
    if session.terrain_asked().is_some() {
        let linger = terrain_wait::Linger::new(terrain_wait::MAX_LINGER);
        session.run(linger, "terrain", progress).await?;
    }
    let terrain = session.terrain_asked();
    for l in &mut lists {
        l.upload.terrain = None;
    }
    Ok(DeliveryReport {
        target: session.target(),
        lists,
        terrain,
    })
}

/// Read the lists `kinds` of the vehicle at `url` into one mission ([`Session::download_lists`]).
pub async fn download_lists(
    url: &str,
    opts: &LinkOptions,
    kinds: &[MissionKind],
    progress: &dyn Progress,
) -> Result<Mission, LinkError> {
    Session::connect(url, opts)
        .await?
        .download_lists(kinds, progress)
        .await
}

/// Read the list `kind` of the vehicle at `url` as items ([`Session::download_list`]).
pub async fn download_list(
    url: &str,
    opts: &LinkOptions,
    kind: MissionKind,
    progress: &dyn Progress,
) -> Result<Vec<MissionItem>, LinkError> {
    Session::connect(url, opts)
        .await?
        .download_list(kind, progress)
        .await
}

/// Erase the list `kind` of the vehicle at `url` alone.
pub async fn clear_list(url: &str, opts: &LinkOptions, kind: MissionKind) -> Result<(), LinkError> {
    Session::connect(url, opts).await?.clear_list(kind).await
}

/// Set `params` (name, value) on the vehicle at `url` ([`Session::set_params`]).
pub async fn set_params(
    url: &str,
    opts: &LinkOptions,
    params: &[(&str, f32)],
) -> Result<Vec<(String, f32)>, LinkError> {
    Session::connect(url, opts).await?.set_params(params).await
}

/// The same operations for callers without an async runtime: each builds a single-threaded
/// tokio runtime for the call.
pub mod blocking {
    use super::{Arc, HeightSource, LinkError, LinkOptions, Mission, Progress, UploadReport};

    fn run<T>(f: impl std::future::Future<Output = Result<T, LinkError>>) -> Result<T, LinkError> {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(LinkError::Runtime)?
            .block_on(f)
    }

    /// [`fn@super::upload`], blocking.
    pub fn upload(
        url: &str,
        mission: &Mission,
        opts: &LinkOptions,
        progress: &dyn Progress,
    ) -> Result<UploadReport, LinkError> {
        run(super::upload(url, mission, opts, progress))
    }

    /// [`super::upload_and_verify`], blocking.
    pub fn upload_and_verify(
        url: &str,
        mission: &Mission,
        opts: &LinkOptions,
        progress: &dyn Progress,
    ) -> Result<UploadReport, LinkError> {
        run(super::upload_and_verify(url, mission, opts, progress))
    }

    /// Completes on the first Ctrl-C with `ctrl_c`, else never.
    async fn interrupted(ctrl_c: bool) {
        if !ctrl_c || tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    }

    /// [`fn@super::fly`], blocking; with `ctrl_c` the first Ctrl-C ends the watch (keeping
    /// what it recorded) instead of the process.
    #[allow(clippy::too_many_arguments)]
    pub fn fly(
        url: &str,
        mission: &Mission,
        opts: &LinkOptions,
        watch: super::WatchOptions,
        upload: bool,
        params: &[(&str, f32)],
        terrain: Option<Arc<dyn HeightSource>>,
        progress: &dyn Progress,
        ctrl_c: bool,
    ) -> Result<super::FlyReport, LinkError> {
        run(async {
            let stop = interrupted(ctrl_c);
            super::fly(
                url, mission, opts, watch, upload, params, terrain, progress, stop,
            )
            .await
        })
    }

    /// [`super::deliver`], blocking.
    pub fn deliver(
        url: &str,
        mission: &Mission,
        opts: &LinkOptions,
        verify: bool,
        terrain: Option<Arc<dyn HeightSource>>,
        progress: &dyn Progress,
    ) -> Result<UploadReport, LinkError> {
        run(super::deliver(
            url, mission, opts, verify, terrain, progress,
        ))
    }

    /// [`super::serve_terrain`], blocking; with `ctrl_c` the first Ctrl-C ends it.
    pub fn serve_terrain(
        url: &str,
        opts: &LinkOptions,
        source: Arc<dyn HeightSource>,
        link_timeout: std::time::Duration,
        progress: &dyn Progress,
        ctrl_c: bool,
    ) -> Result<super::TerrainStats, LinkError> {
        run(super::serve_terrain(
            url,
            opts,
            source,
            link_timeout,
            progress,
            interrupted(ctrl_c),
        ))
    }

    /// [`fn@super::download`], blocking.
    pub fn download(
        url: &str,
        opts: &LinkOptions,
        progress: &dyn Progress,
    ) -> Result<Mission, LinkError> {
        run(super::download(url, opts, progress))
    }

    /// [`fn@super::clear`], blocking.
    pub fn clear(url: &str, opts: &LinkOptions) -> Result<(), LinkError> {
        run(super::clear(url, opts))
    }

    /// [`super::deliver_lists`], blocking.
    pub fn deliver_lists(
        url: &str,
        mission: &Mission,
        kinds: &[super::MissionKind],
        opts: &LinkOptions,
        verify: bool,
        terrain: Option<Arc<dyn HeightSource>>,
        progress: &dyn Progress,
    ) -> Result<super::DeliveryReport, LinkError> {
        run(super::deliver_lists(
            url, mission, kinds, opts, verify, terrain, progress,
        ))
    }

    /// [`super::download_lists`], blocking.
    pub fn download_lists(
        url: &str,
        opts: &LinkOptions,
        kinds: &[super::MissionKind],
        progress: &dyn Progress,
    ) -> Result<Mission, LinkError> {
        run(super::download_lists(url, opts, kinds, progress))
    }

    /// [`super::download_list`], blocking.
    pub fn download_list(
        url: &str,
        opts: &LinkOptions,
        kind: super::MissionKind,
        progress: &dyn Progress,
    ) -> Result<Vec<super::MissionItem>, LinkError> {
        run(super::download_list(url, opts, kind, progress))
    }

    /// [`super::clear_list`], blocking.
    pub fn clear_list(
        url: &str,
        opts: &LinkOptions,
        kind: super::MissionKind,
    ) -> Result<(), LinkError> {
        run(super::clear_list(url, opts, kind))
    }

    /// [`super::set_params`], blocking.
    pub fn set_params(
        url: &str,
        opts: &LinkOptions,
        params: &[(&str, f32)],
    ) -> Result<Vec<(String, f32)>, LinkError> {
        run(super::set_params(url, opts, params))
    }
}
