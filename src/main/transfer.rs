//! `mavplan upload`, `download` and `clear`: the three lists a vehicle keeps (mission, fence,
//! rally points), each sent, read or erased on its own with its `mission_type`.

use std::path::Path;

use mavplan::mission::{Mission, MissionKind};

use super::{is_mission_file, link_failure, plan_and_write, say, Bars, Failure, LinkArgs};

/// The FENCE_TYPE `--enable-fence` sets: polygons only (bit 4, which also covers the circles
/// uploaded as fence items: `AC_Fence.h`, `AC_FENCE_TYPE_POLYGON`). Not the copter default 7:
/// its home circle (FENCE_RADIUS, 300 m by default) and altitude limit were not checked against
/// the plan, and a longer route would trip them.
const FENCE_TYPE_POLYGON: f32 = 4.0;

/// What `--enable-fence` sets, in order: the fence's type, then the fence on.
pub const FENCE_PARAMS: [(&str, f32); 2] =
    [("FENCE_TYPE", FENCE_TYPE_POLYGON), ("FENCE_ENABLE", 1.0)];

/// The clap value parser of a list name.
pub fn parse_kind(s: &str) -> Result<MissionKind, String> {
    MissionKind::from_name(s).ok_or_else(|| format!("`{s}` is none of mission, fence, rally"))
}

/// What `upload` was asked to send, checked before anything is planned or sent.
pub struct UploadArgs<'a> {
    pub mission: &'a Path,
    pub no_verify: bool,
    pub out: &'a Path,
    pub only: &'a [MissionKind],
    pub enable_fence: bool,
}

/// Plans (a TOML) or reads the mission, sends every list it has (or those of `--only`), and
/// with `--enable-fence` turns the vehicle's fence on once the fence is in.
pub fn upload(args: &UploadArgs, link: &LinkArgs) -> Result<(), Failure> {
    let opts = link.options()?;
    let (mission, terrain) = if is_mission_file(args.mission) {
        let (planned, paths) = plan_and_write(args.mission, args.out)?;
        for p in &paths {
            eprintln!("mavplan: wrote {}", p.display());
        }
        let terrain = mavplan::pipeline::height_source(&planned);
        (planned.mission, Some(terrain))
    } else {
        let mission = mavplan::formats::read_mission(args.mission).map_err(Failure::input)?;
        (mission, None)
    };
    let kinds = chosen(&mission, args.only)?;
    if args.enable_fence && !kinds.contains(&MissionKind::Fence) && !args.only.is_empty() {
        return Err(Failure::input(
            "--enable-fence turns on the fence this upload sends: add fence to --only",
        ));
    }
    if args.enable_fence && mission.fence.zones.is_empty() {
        return Err(Failure::input(format!(
            "--enable-fence: {} has no fence zones to enable",
            args.mission.display()
        )));
    }
    let bars = Bars::new();
    let report = mavplan::link::blocking::deliver_lists(
        &link.connect,
        &mission,
        &kinds,
        &opts,
        !args.no_verify,
        terrain,
        &bars,
    )
    .map_err(link_failure)?;
    for list in &report.lists {
        let r = &list.upload;
        let s = &r.stats;
        say(&format!(
            "uploaded the {} ({} items) to vehicle {}:{} in {:.2} s ({} item sends, {} \
             timeouts, {} fast recoveries{}){}\n",
            list_name(list.kind),
            r.items,
            report.target.0,
            report.target.1,
            r.elapsed.as_secs_f64(),
            s.item_sends,
            s.timeouts,
            s.fast_recoveries,
            match r.round_trip {
                Some(rtt) => format!(", round trip {:.1} ms", rtt.as_secs_f64() * 1e3),
                None => String::new(),
            },
            match (r.verified, r.confirmed) {
                (true, true) => "; read back and verified",
                (true, false) => "; the final ACK was lost, but the read-back matches",
                (false, _) => "; not read back (--no-verify)",
            }
        ))?;
    }
    let skipped: Vec<&str> = MissionKind::ALL
        .iter()
        .filter(|k| !report.lists.iter().any(|l| l.kind == **k))
        .map(|k| list_name(*k))
        .collect();
    if !skipped.is_empty() {
        say(&format!(
            "not sent: {} (not asked for, or the mission has none; the vehicle keeps its own)\n",
            skipped.join(", ")
        ))?;
    }
    if let Some(t) = &report.terrain {
        say(&format!("{}\n", t.summary()))?;
    }
    if args.enable_fence {
        let set = mavplan::link::blocking::set_params(&link.connect, &opts, &FENCE_PARAMS)
            .map_err(link_failure)?;
        let said: Vec<String> = set.iter().map(|(n, v)| format!("{n} = {v}")).collect();
        say(&format!("fence enabled: {}\n", said.join(", ")))?;
    }
    Ok(())
}

/// What a list is called in a sentence.
pub fn list_name(kind: MissionKind) -> &'static str {
    match kind {
        MissionKind::Mission => "mission",
        MissionKind::Fence => "fence",
        MissionKind::Rally => "rally points",
    }
}

/// The lists to send: those of `only` (each must be in the mission), else every list the
/// mission has.
fn chosen(mission: &Mission, only: &[MissionKind]) -> Result<Vec<MissionKind>, Failure> {
    let has = |k: MissionKind| match k {
        MissionKind::Mission => !mission.items.is_empty(),
        MissionKind::Fence => !mission.fence.is_empty(),
        MissionKind::Rally => !mission.rally.is_empty(),
    };
    if only.is_empty() {
        return Ok(MissionKind::ALL.into_iter().filter(|k| has(*k)).collect());
    }
    for k in only {
        if !has(*k) {
            return Err(Failure::input(format!(
                "--only {}: the mission has no {} to send",
                k.name(),
                k.name()
            )));
        }
    }
    Ok(MissionKind::ALL
        .into_iter()
        .filter(|k| only.contains(k))
        .collect())
}

/// The lists of `types`, default the mission alone.
fn types_or_mission(types: &[MissionKind]) -> Vec<MissionKind> {
    if types.is_empty() {
        vec![MissionKind::Mission]
    } else {
        MissionKind::ALL
            .into_iter()
            .filter(|k| types.contains(k))
            .collect()
    }
}

/// Reads the vehicle's lists of `types` (default: the mission) into a .waypoints (mission only)
/// or .plan file (which always holds the mission too: QGroundControl takes its planned home
/// from the mission's item 0).
pub fn download(link: &LinkArgs, output: &Path, types: &[MissionKind]) -> Result<(), Failure> {
    let opts = link.options()?;
    let ext = output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let mut kinds = types_or_mission(types);
    let plan = match ext.as_deref() {
        Some("plan") => true,
        Some("waypoints" | "txt") => false,
        _ => {
            return Err(Failure::input(format!(
                "{}: write the mission as .waypoints or .plan",
                output.display()
            )))
        }
    };
    if !plan && kinds != [MissionKind::Mission] {
        return Err(Failure::input(format!(
            "{}: a .waypoints file holds only the mission; write fence and rally points to a \
             .plan",
            output.display()
        )));
    }
    // A .plan's planned home is the mission's item 0: it always holds the mission.
    if plan && !kinds.contains(&MissionKind::Mission) {
        kinds.insert(0, MissionKind::Mission);
    }
    let mission =
        mavplan::link::blocking::download_lists(&link.connect, &opts, &kinds, &Bars::new())
            .map_err(link_failure)?;
    if plan {
        mavplan::formats::qgc::write(output, &mission)
    } else {
        mavplan::formats::wpl::write(output, &mission.items)
    }
    .map_err(Failure::other)?;
    let counts: Vec<String> = kinds
        .iter()
        .map(|k| {
            let n = match k {
                MissionKind::Mission => format!("{} items", mission.items.len()),
                MissionKind::Fence => format!("{} zones", mission.fence.zones.len()),
                MissionKind::Rally => format!("{} points", mission.rally.len()),
            };
            format!("{} ({n})", k.name())
        })
        .collect();
    say(&format!(
        "downloaded {} into {}\n",
        counts.join(", "),
        output.display()
    ))?;
    Ok(())
}

/// Erases the vehicle's lists of `types` (default: the mission).
pub fn clear(link: &LinkArgs, types: &[MissionKind]) -> Result<(), Failure> {
    let opts = link.options()?;
    for kind in types_or_mission(types) {
        mavplan::link::blocking::clear_list(&link.connect, &opts, kind).map_err(link_failure)?;
        say(&format!("cleared the vehicle's {}\n", list_name(kind)))?;
    }
    Ok(())
}
