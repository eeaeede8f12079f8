//! The session's transfers of each of the vehicle's lists (mission, fence, rally points) and
//! its parameter sets. The mission goes through the session's own methods unchanged; the fence
//! and the rally points have no home item, and their errors name the list
//! ([`LinkError::List`]).

use super::Session;
use crate::link::clear::Clear;
use crate::link::download::Download;
use crate::link::params::ParamSet;
use crate::link::upload::{Upload, UploadStats};
use crate::link::verify::verify_list;
use crate::link::{LinkError, Operation, UploadReport};
use crate::mission::{fence_from_items, rally_from_items, Mission, MissionItem, MissionKind};
use crate::progress::{Progress, Silent};

/// What the delivery of one list did ([`Session::deliver_lists`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ListReport {
    /// Which list.
    pub kind: MissionKind,
    /// Its upload: items, elapsed, whether confirmed and verified.
    pub upload: UploadReport,
}

/// The progress task of `what` ("upload", "read-back", "download") for `kind`: the mission's
/// tasks keep their names, the others are prefixed ("fence upload").
fn task(kind: MissionKind, what: &str) -> String {
    match kind {
        MissionKind::Mission => what.to_string(),
        other => format!("{} {what}", other.name()),
    }
}

/// `e` as an error of the list `kind` (the mission's errors stay as they are).
fn in_list(kind: MissionKind, e: LinkError) -> LinkError {
    match kind {
        MissionKind::Mission => e,
        kind => LinkError::List {
            kind,
            cause: Box::new(e),
        },
    }
}

impl Session {
    /// The report of an upload of `items` items to this session's vehicle that took
    /// `elapsed`, its final ACK heard (`confirmed`) or not (then a read-back matched).
    pub(super) fn upload_report(
        &self,
        items: usize,
        elapsed: std::time::Duration,
        stats: crate::link::UploadStats,
        confirmed: bool,
    ) -> UploadReport {
        UploadReport {
            items,
            target: self.target,
            elapsed,
            stats,
            confirmed,
            verified: !confirmed,
            round_trip: self.round_trip(),
            terrain: None,
        }
    }

    /// Upload the list `kind` of `mission` ([`Mission::items_of`]), reporting to `progress`
    /// ("upload", "fence upload", "rally upload").
    pub async fn upload_list(
        &mut self,
        kind: MissionKind,
        mission: &Mission,
        progress: &dyn Progress,
    ) -> Result<UploadReport, LinkError> {
        if kind == MissionKind::Mission {
            return self.upload(mission, progress).await;
        }
        let items = mission.items_of(kind);
        let started = std::time::Instant::now();
        let machine = Upload::of_kind(kind, &items, self.target, self.timing())
            .map_err(|e| in_list(kind, e))?;
        let stats = self
            .run(machine, &task(kind, "upload"), progress)
            .await
            .map_err(|e| in_list(kind, e))?;
        Ok(self.upload_report(items.len(), started.elapsed(), stats, true))
    }

    /// Read the vehicle's list `kind` as items, reporting to `progress` as `what` of that list.
    async fn read_list(
        &mut self,
        kind: MissionKind,
        what: &str,
        progress: &dyn Progress,
    ) -> Result<Vec<MissionItem>, LinkError> {
        let machine = Download::of_kind(
            kind,
            self.target,
            self.heard.unwrap_or_default(),
            self.timing(),
            self.opts.max_items,
        )
        .windowed(self.download_window());
        let got = self.run(machine, &task(kind, what), progress).await;
        got.map(|m| m.items).map_err(|e| in_list(kind, e))
    }

    /// Read the vehicle's list `kind` (for the mission, home first), reporting to `progress`
    /// as "download", "fence download" or "rally download".
    pub async fn download_list(
        &mut self,
        kind: MissionKind,
        progress: &dyn Progress,
    ) -> Result<Vec<MissionItem>, LinkError> {
        self.read_list(kind, "download", progress).await
    }

    /// Read the vehicle's lists `kinds` into one mission: the mission's items (none if it is
    /// not among `kinds`), the fence and the rally points decoded from theirs; a fence or rally
    /// list that mavplan cannot read is [`LinkError::List`] naming the item.
    pub async fn download_lists(
        &mut self,
        kinds: &[MissionKind],
        progress: &dyn Progress,
    ) -> Result<Mission, LinkError> {
        let mut mission = Mission::new(self.heard.unwrap_or_default(), Vec::new());
        for kind in MissionKind::ALL.into_iter().filter(|k| kinds.contains(k)) {
            let items = self.download_list(kind, progress).await?;
            let bad = |detail: String| {
                in_list(
                    kind,
                    LinkError::Protocol {
                        operation: Operation::Download,
                        detail,
                    },
                )
            };
            match kind {
                MissionKind::Mission => mission.items = items,
                MissionKind::Fence => mission.fence = fence_from_items(&items).map_err(bad)?,
                MissionKind::Rally => mission.rally = rally_from_items(&items).map_err(bad)?,
            }
        }
        Ok(mission)
    }

    /// Read the list `kind` back and compare it with `mission`'s ([`verify_list`], by the
    /// storage rules of the vehicle's kind as heard, else `mission.vehicle`).
    pub async fn verify_list(
        &mut self,
        kind: MissionKind,
        mission: &Mission,
        progress: &dyn Progress,
    ) -> Result<(), LinkError> {
        let got = self.read_list(kind, "read-back", progress).await?;
        let rules = self.vehicle().unwrap_or(mission.vehicle);
        verify_list(kind, rules, &mission.items_of(kind), &got)
            .map_err(|mismatches| in_list(kind, LinkError::VerifyFailed { mismatches }))
    }

    /// Upload the list `kind`, read it back and verify it; as [`Session::upload_and_verify`],
    /// an upload whose final ACK was lost counts as done when the read-back matches.
    pub async fn upload_and_verify_list(
        &mut self,
        kind: MissionKind,
        mission: &Mission,
        progress: &dyn Progress,
    ) -> Result<UploadReport, LinkError> {
        if kind == MissionKind::Mission {
            return self.upload_and_verify(mission, progress).await;
        }
        let started = std::time::Instant::now();
        let mut report = match self.upload_list(kind, mission, progress).await {
            Ok(report) => report,
            Err(e) if e.upload_may_be_complete() => {
                let elapsed = started.elapsed();
                if self.verify_list(kind, mission, progress).await.is_err() {
                    return Err(e);
                }
                let stats = match &e {
                    LinkError::List { cause, .. } => match &**cause {
                        LinkError::UploadIncomplete { stats, .. } => *stats,
                        _ => UploadStats::default(),
                    },
                    _ => UploadStats::default(),
                };
                return Ok(self.upload_report(mission.items_of(kind).len(), elapsed, stats, false));
            }
            Err(e) => return Err(e),
        };
        self.verify_list(kind, mission, progress).await?;
        report.verified = true;
        report.round_trip = self.round_trip();
        Ok(report)
    }

    /// Upload (and with `verify`, read back and verify) each list of `kinds` that `mission`
    /// has, in the order mission, fence, rally: one report per list sent. A list that is empty
    /// is not sent (the vehicle's stays as it is; [`Session::clear_list`] erases it). The first
    /// failure ends the delivery; after a list went in it is [`LinkError::Delivered`], which
    /// names those.
    pub async fn deliver_lists(
        &mut self,
        mission: &Mission,
        kinds: &[MissionKind],
        verify: bool,
        progress: &dyn Progress,
    ) -> Result<Vec<ListReport>, LinkError> {
        let mut out = Vec::new();
        for kind in MissionKind::ALL.into_iter().filter(|k| kinds.contains(k)) {
            if mission.items_of(kind).is_empty() {
                continue;
            }
            let upload = if verify {
                self.upload_and_verify_list(kind, mission, progress).await
            } else {
                self.upload_list(kind, mission, progress).await
            };
            match upload {
                Ok(upload) => out.push(ListReport { kind, upload }),
                Err(cause) if out.is_empty() => return Err(cause),
                Err(cause) => {
                    return Err(LinkError::Delivered {
                        delivered: out.iter().map(|l| l.kind.name().to_string()).collect(),
                        verified: verify,
                        cause: Box::new(cause),
                    })
                }
            }
        }
        Ok(out)
    }

    /// Erase the vehicle's list `kind` alone (MISSION_CLEAR_ALL with its `mission_type`).
    pub async fn clear_list(&mut self, kind: MissionKind) -> Result<(), LinkError> {
        let machine = Clear::of_kind(kind, self.target, self.timing());
        self.run(machine, &task(kind, "clear"), &Silent)
            .await
            .map_err(|e| in_list(kind, e))
    }

    /// Set each of `params` (name, value) on the vehicle, in order, until its PARAM_VALUE echoes
    /// the value ([`ParamSet`]): what the vehicle echoed, or [`LinkError::ParamNotSet`] naming
    /// the parameter it would not set.
    pub async fn set_params(
        &mut self,
        params: &[(&str, f32)],
    ) -> Result<Vec<(String, f32)>, LinkError> {
        let machine = ParamSet::new(params, self.target, self.timing())?;
        self.run(machine, "params", &Silent).await
    }
}
