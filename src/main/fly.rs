//! `mavplan fly`: deliver a mission, watch it fly, report how the flight kept to the plan.

use std::path::PathBuf;

use super::{
    is_mission_file, link_failure, pipeline_failure, plan_and_write, say, Bars, Failure, LinkArgs,
};

/// What `mavplan fly` was asked to do, besides the link.
pub struct FlyArgs<'a> {
    pub mission: &'a std::path::Path,
    pub plan: Option<&'a std::path::Path>,
    pub no_upload: bool,
    pub arm: bool,
    pub until_item: Option<u16>,
    pub link_timeout_s: f64,
    pub arm_wait_s: f64,
    pub out: &'a std::path::Path,
    pub json: bool,
    pub enable_fence: bool,
}

/// A duration given in seconds on the command line: finite and positive.
pub fn seconds(flag: &str, v: f64) -> Result<std::time::Duration, Failure> {
    if v.is_finite() && v > 0.0 && v < 1e9 {
        Ok(std::time::Duration::from_secs_f64(v))
    } else {
        Err(Failure::input(format!(
            "{flag} must be a positive number of seconds, not {v}"
        )))
    }
}

pub fn fly(args: &FlyArgs, link: &LinkArgs) -> Result<(), Failure> {
    use mavplan::flight::Ending;
    let opts = link.options()?;
    let link_timeout = seconds("--link-timeout-s", args.link_timeout_s)?;
    let arm_wait = seconds("--arm-wait-s", args.arm_wait_s)?;
    if let Some(plan) = args.plan.filter(|p| !is_mission_file(p)) {
        return Err(Failure::input(format!(
            "{}: --plan takes the mission file (.toml) the mission was planned from",
            plan.display()
        )));
    }
    // The plan the flight is judged against, and the mission that flies.
    let (planned, mission) = if is_mission_file(args.mission) {
        if args.plan.is_some() {
            return Err(Failure::input(
                "--plan is for a .waypoints or .plan mission; a .toml is its own plan",
            ));
        }
        let (planned, paths) = plan_and_write(args.mission, args.out)?;
        let mission = planned.mission.clone();
        (Some((planned, paths)), mission)
    } else {
        let mission = mavplan::formats::read_mission(args.mission).map_err(Failure::input)?;
        let planned = match args.plan {
            Some(plan) => Some(plan_and_write(plan, args.out)?),
            None => None,
        };
        (planned, mission)
    };
    let mut watch = mavplan::link::WatchOptions {
        arm: args.arm,
        until_item: args.until_item,
        link_timeout,
        arm_wait,
        ..Default::default()
    };
    if let Some((p, _)) = &planned {
        let seqs = p.waypoint_seqs();
        let t0 = p.waypoints.first().map_or(0.0, |w| w.t_s);
        watch.route_start = seqs.first().map(|&s| s as u16);
        watch.plan_times = seqs
            .iter()
            .zip(&p.waypoints)
            .map(|(&s, w)| (s as u16, w.t_s - t0))
            .collect();
    }
    // The vehicle's terrain requests are answered from the plan's own terrain model.
    let terrain = planned
        .as_ref()
        .map(|(p, _)| mavplan::pipeline::height_source(p));
    if args.enable_fence && (args.no_upload || mission.fence.zones.is_empty()) {
        return Err(Failure::input(
            "--enable-fence turns on the fence fly uploads: the mission must have fence zones, \
             and --no-upload sends none",
        ));
    }
    let params: &[(&str, f32)] = if args.enable_fence {
        &super::transfer::FENCE_PARAMS
    } else {
        &[]
    };
    let bars = Bars::new();
    let report = mavplan::link::blocking::fly(
        &link.connect,
        &mission,
        &opts,
        watch,
        !args.no_upload,
        params,
        terrain,
        &bars,
        true,
    )
    .map_err(link_failure)?;
    if let Some(t) = &report.terrain {
        eprintln!("mavplan: {}", t.summary());
    }
    if let Some(up) = &report.upload {
        eprintln!(
            "mavplan: uploaded {} items to vehicle {}:{} and verified them",
            up.items, up.target.0, up.target.1
        );
    }
    for list in &report.lists {
        eprintln!(
            "mavplan: uploaded the {} ({} items) and verified them",
            super::transfer::list_name(list.kind),
            list.upload.items
        );
    }
    if !report.params.is_empty() {
        let said: Vec<String> = report
            .params
            .iter()
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        eprintln!("mavplan: fence enabled: {}", said.join(", "));
    }
    let flight = &report.flight;
    let written = match &planned {
        Some((planned, planned_paths)) => {
            let reference = mavplan::pipeline::reference(planned);
            let fidelity = mavplan::fidelity::assess(flight, &reference).map_err(Failure::other)?;
            let files = mavplan::pipeline::render_flown(planned, flight, &fidelity, args.out)
                .map_err(pipeline_failure)?;
            mavplan::formats::write_files(&files, args.out).map_err(Failure::other)?;
            let flown: Vec<PathBuf> = files.into_iter().map(|(p, _)| p).collect();
            let paths: Vec<PathBuf> = planned_paths.iter().chain(&flown).cloned().collect();
            let summary = mavplan::summary::Summary::new(planned, &paths).with_fidelity(fidelity);
            if args.json {
                let json = serde_json::to_string_pretty(&summary).map_err(Failure::other)?;
                say(&format!("{json}\n"))?;
            } else {
                say(&summary.report())?;
            }
            flown
        }
        None => {
            let name = args
                .mission
                .file_stem()
                .map_or_else(|| "mission".into(), |s| s.to_string_lossy().into_owned());
            let files = mavplan::pipeline::render_unplanned(&name, flight, args.out)
                .map_err(pipeline_failure)?;
            mavplan::formats::write_files(&files, args.out).map_err(Failure::other)?;
            let paths: Vec<PathBuf> = files.into_iter().map(|(p, _)| p).collect();
            let text = format!(
                "recorded {} position reports; {}; no plan to compare with (give --plan \
                 MISSION.toml for the fidelity report)\n",
                flight.track.len(),
                ending_words(&flight.ending)
            );
            if args.json {
                let json = serde_json::json!({ "name": name, "flight": flight, "outputs": paths });
                say(&format!("{json:#}\n"))?;
            } else {
                say(&text)?;
                for p in &paths {
                    say(&format!("  wrote {}\n", p.display()))?;
                }
            }
            paths
        }
    };
    let kept = || {
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match flight.ending {
        Ending::LinkLost { silent_s } => Err(Failure::other(format!(
            "the link was lost: nothing heard from the vehicle for {silent_s:.1} s; what was \
             recorded until then is in {}",
            kept()
        ))),
        Ending::Restarted { .. } => Err(Failure::other(format!(
            "{}: the flight ended there; what was recorded until then is in {}",
            ending_words(&flight.ending),
            kept()
        ))),
        _ => Ok(()),
    }
}

/// Why a recording ended, in words.
fn ending_words(e: &mavplan::flight::Ending) -> String {
    use mavplan::flight::Ending;
    match e {
        Ending::Landed => "the vehicle landed and disarmed".to_string(),
        Ending::ReachedItem { seq } => format!("stopped at item {seq} as asked"),
        Ending::Interrupted => "interrupted".to_string(),
        Ending::Restarted { last_s, now_s } => {
            format!("the vehicle restarted (its clock went from {last_s:.1} s to {now_s:.1} s)")
        }
        Ending::LinkLost { silent_s } => format!("the link was lost ({silent_s:.1} s silent)"),
    }
}
