//! `mavplan terrain`: answer a vehicle's terrain requests from a mission's terrain model, or
//! from a DEM on its own, until Ctrl-C.

use std::path::Path;

use super::{link_failure, pipeline_failure, say, Bars, Failure, LinkArgs};

pub fn terrain(
    mission: Option<&Path>,
    dem: Option<&Path>,
    link: &LinkArgs,
    link_timeout_s: f64,
) -> Result<(), Failure> {
    let opts = link.options()?;
    let link_timeout = super::fly::seconds("--link-timeout-s", link_timeout_s)?;
    let (source, what) = match (mission, dem) {
        (Some(mission), None) => {
            if !super::is_mission_file(mission) {
                return Err(Failure::input(format!(
                    "{}: give the mission file (.toml) whose terrain is served, or the DEM with --terrain FILE",
                    mission.display()
                )));
            }
            // Only the terrain is needed: the mission is not planned.
            let spec = mavplan::spec::load(mission).map_err(Failure::input)?;
            let source = mavplan::pipeline::mission_heights(&spec).map_err(pipeline_failure)?;
            (source, mission)
        }
        (None, Some(dem)) => {
            let source = mavplan::pipeline::dem_heights(dem).map_err(pipeline_failure)?;
            (source, dem)
        }
        _ => {
            return Err(Failure::input(
                "give the mission file whose terrain is served, or --terrain FILE, not both"
                    .to_string(),
            ))
        }
    };
    eprintln!(
        "mavplan: serving terrain from {} on {}; Ctrl-C stops",
        what.display(),
        link.connect
    );
    let stats = mavplan::link::blocking::serve_terrain(
        &link.connect,
        &opts,
        source,
        link_timeout,
        &Bars::new(),
        true,
    )
    .map_err(link_failure)?;
    let mut text = format!("{}\n", stats.summary());
    for r in stats.refused.iter().take(20) {
        text.push_str(&format!(
            "  not served: block at {:.7}, {:.7}, spacing {} m, sub-blocks {:#016x} ({:?})\n",
            f64::from(r.block.lat_e7) * 1e-7,
            f64::from(r.block.lon_e7) * 1e-7,
            r.block.spacing,
            r.bits,
            r.why
        ));
    }
    say(&text)
}
