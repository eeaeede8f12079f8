//! The `mavplan` command line: parses arguments, calls the library, prints, sets the exit code
//! (0 success, 2 bad input, 1 anything else).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[path = "main/bars.rs"]
mod bars;
#[path = "main/fly.rs"]
mod fly;
#[path = "main/terrain.rs"]
mod terrain;
#[path = "main/transfer.rs"]
mod transfer;

use bars::Bars;
use mavplan::mission::MissionKind;

/// Plans risk-minimal, terrain-following UAV missions and delivers them over MAVLink.
#[derive(Parser)]
#[command(name = "mavplan", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plans a mission and writes its files; sends nothing anywhere (the dry run).
    Plan {
        /// The mission file (TOML).
        mission: PathBuf,
        /// Where to write the files.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Print the JSON summary instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Uploads a mission (planning it first from a TOML), then reads it back and compares.
    Upload {
        /// A mission file (.toml, planned first), or a .waypoints or .plan file.
        mission: PathBuf,
        #[command(flatten)]
        link: LinkArgs,
        /// Skip the read-back (the upload's own ACK is then all the evidence).
        #[arg(long)]
        no_verify: bool,
        /// Where a planned TOML mission's files go.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Send only these lists (mission, fence, rally; repeat or separate by commas);
        /// default: every list the mission has.
        #[arg(long, value_delimiter = ',', value_parser = transfer::parse_kind)]
        only: Vec<MissionKind>,
        /// Turn the vehicle's fence on after the upload (PARAM_SET FENCE_TYPE = 4, polygons, and
        /// FENCE_ENABLE = 1, each acknowledged by PARAM_VALUE).
        #[arg(long)]
        enable_fence: bool,
    },
    /// Uploads and verifies a mission, watches it fly, and reports how the flight kept to the
    /// plan (risk, cross-track error, height above the terrain, arrival times).
    Fly {
        /// A mission file (.toml, planned first), or a .waypoints or .plan file.
        mission: PathBuf,
        #[command(flatten)]
        link: LinkArgs,
        /// The mission file a .waypoints or .plan was planned from: the field and terrain the
        /// flight is judged against.
        #[arg(long)]
        plan: Option<PathBuf>,
        /// Fly the mission the vehicle holds, which must be this one (read back and compared
        /// instead of uploaded).
        #[arg(long)]
        no_upload: bool,
        /// Arm the vehicle and start the mission (only a disarmed vehicle on the ground, once
        /// the mission is verified); without it mavplan waits for the operator.
        #[arg(long)]
        arm: bool,
        /// Stop recording once this mission item is reached.
        #[arg(long)]
        until_item: Option<u16>,
        /// Seconds without a message from the vehicle after which the link counts as lost.
        #[arg(long, default_value_t = 5.0)]
        link_timeout_s: f64,
        /// Seconds to keep asking a vehicle that refuses to arm.
        #[arg(long, default_value_t = 30.0)]
        arm_wait_s: f64,
        /// Where the planned and the flown files go.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Print the JSON summary (with `fidelity`) instead of the table.
        #[arg(long)]
        json: bool,
        /// Turn the vehicle's fence on after the upload, as `upload --enable-fence` does.
        #[arg(long)]
        enable_fence: bool,
    },
    /// Answers the vehicle's terrain requests (TERRAIN_REQUEST) from the mission's terrain
    /// model until Ctrl-C, for a vehicle flying a terrain-frame mission.
    Terrain {
        /// The mission file (TOML) whose terrain is served.
        #[arg(required_unless_present = "terrain", conflicts_with = "terrain")]
        mission: Option<PathBuf>,
        /// Serve this DEM instead, without a mission: an SRTM .hgt tile, an ESRI .asc grid, a
        /// GeoTIFF, or a folder of tiles.
        #[arg(long, value_name = "FILE")]
        terrain: Option<PathBuf>,
        #[command(flatten)]
        link: LinkArgs,
        /// Seconds without a message from the vehicle after which the link counts as lost.
        #[arg(long, default_value_t = 5.0)]
        link_timeout_s: f64,
    },
    /// Reads the vehicle's mission (and with --type its fence or rally points) into a
    /// .waypoints or .plan file.
    Download {
        #[command(flatten)]
        link: LinkArgs,
        /// The file to write (.waypoints or .plan; fence and rally points need a .plan).
        #[arg(short = 'o', long = "output")]
        output: PathBuf,
        /// The lists to read: mission, fence, rally (repeat or separate by commas; default
        /// mission).
        #[arg(long = "type", value_delimiter = ',', value_parser = transfer::parse_kind)]
        types: Vec<MissionKind>,
    },
    /// Erases the vehicle's mission (and with --type its fence or rally points).
    Clear {
        #[command(flatten)]
        link: LinkArgs,
        /// The lists to erase: mission, fence, rally (repeat or separate by commas; default
        /// mission).
        #[arg(long = "type", value_delimiter = ',', value_parser = transfer::parse_kind)]
        types: Vec<MissionKind>,
    },
}

/// How to reach the vehicle.
#[derive(clap::Args)]
struct LinkArgs {
    /// The link, as the `mavlink` crate spells it: udpin:127.0.0.1:14550, udpout:HOST:PORT,
    /// tcpout:127.0.0.1:5760, tcpin:HOST:PORT, serial:/dev/ttyUSB0:57600.
    #[arg(long)]
    connect: String,
    /// The longest wait for an answer, milliseconds; the wait adapts to the link's round
    /// trip below it.
    #[arg(long, default_value_t = 1500)]
    timeout_ms: u64,
    /// The shortest wait for an answer, milliseconds (equal to --timeout-ms: a fixed timer).
    #[arg(long, default_value_t = 20)]
    min_timeout_ms: u64,
    /// Patience: a transfer fails after (retries + 1) × timeout without progress.
    #[arg(long, default_value_t = 5)]
    retries: u32,
    /// The most download requests in flight with an ArduPilot vehicle (1: one at a time).
    #[arg(long, default_value_t = 16)]
    window: usize,
    /// mavplan's own system and component id as SYS:COMP (change it if another ground
    /// station on the link uses 255:190).
    #[arg(long, value_parser = parse_target, default_value = "255:190")]
    source: (u8, u8),
    /// The vehicle as SYS:COMP; default: the first autopilot heard.
    #[arg(long, value_parser = parse_target)]
    target: Option<(u8, u8)>,
    /// MAVLink 2 signing key: a file of 32 raw bytes, or of a passphrase (hashed with SHA-256
    /// as MAVProxy does).
    #[arg(long)]
    signing_key: Option<PathBuf>,
    /// The most items a download accepts.
    #[arg(long, default_value_t = 10_000)]
    max_items: usize,
}

fn parse_target(s: &str) -> Result<(u8, u8), String> {
    let (sys, comp) = s
        .split_once(':')
        .ok_or("give the target as SYS:COMP, e.g. 1:1")?;
    let num = |v: &str, what: &str| {
        v.trim()
            .parse::<u8>()
            .map_err(|_| format!("{what} `{v}` is not a number from 0 to 255"))
    };
    Ok((num(sys, "system id")?, num(comp, "component id")?))
}

impl LinkArgs {
    /// The link options, every part checked now: a bad URL or signing key is refused before
    /// any planning, so nothing is written on bad input.
    fn options(&self) -> Result<mavplan::link::LinkOptions, Failure> {
        mavplan::link::connection::parse_url(&self.connect).map_err(Failure::input)?;
        let signing_key = match &self.signing_key {
            Some(path) => Some(mavplan::link::load_signing_key(path).map_err(Failure::input)?),
            None => None,
        };
        if self.timeout_ms == 0 {
            return Err(Failure::input("--timeout-ms must be at least 1"));
        }
        if self.min_timeout_ms == 0 || self.min_timeout_ms > self.timeout_ms {
            return Err(Failure::input(format!(
                "--min-timeout-ms must be from 1 to --timeout-ms ({}), not {}",
                self.timeout_ms, self.min_timeout_ms
            )));
        }
        if self.window == 0 {
            return Err(Failure::input(
                "--window must be at least 1 (1 asks for one item at a time)",
            ));
        }
        if self.source.0 == 0 {
            return Err(Failure::input(
                "--source: system id 0 is the broadcast address; use 1 to 255 (ground stations use 255)",
            ));
        }
        Ok(mavplan::link::LinkOptions {
            timeout: std::time::Duration::from_millis(self.timeout_ms),
            min_timeout: std::time::Duration::from_millis(self.min_timeout_ms),
            retries: self.retries,
            download_window: self.window,
            system_id: self.source.0,
            component_id: self.source.1,
            target: self.target,
            signing_key,
            max_items: self.max_items,
            ..Default::default()
        })
    }
}

/// A link failure: a bad URL is the user's input (2), the rest is the link or the vehicle (1).
fn link_failure(e: mavplan::link::LinkError) -> Failure {
    match e {
        mavplan::link::LinkError::BadUrl { .. } | mavplan::link::LinkError::SigningKey { .. } => {
            Failure::input(e)
        }
        e => Failure::other(e),
    }
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

/// Writes to standard output. A reader that closed the pipe (`mavplan plan … | head`) has all it
/// wants: that ends the program quietly with status 0, as ripgrep does, instead of a panic.
fn say(text: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Failure::quiet()),
        Err(e) => Err(Failure::other(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

impl Failure {
    /// The end of output that is no failure: exit 0, say nothing.
    fn quiet() -> Self {
        Failure {
            code: 0,
            message: String::new(),
        }
    }

    fn input(e: impl std::fmt::Display) -> Self {
        Failure {
            code: 2,
            message: e.to_string(),
        }
    }
    fn other(e: impl std::fmt::Display) -> Self {
        Failure {
            code: 1,
            message: e.to_string(),
        }
    }
}

/// Whether `path` names a mission file (.toml) rather than a .waypoints or .plan.
fn is_mission_file(path: &std::path::Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
}

/// Plans a mission file, writes its files into `out`, and returns what was planned.
fn plan_and_write(
    mission: &std::path::Path,
    out: &std::path::Path,
) -> Result<(mavplan::pipeline::Planned, Vec<PathBuf>), Failure> {
    let spec = mavplan::spec::load(mission).map_err(Failure::input)?;
    let planned = mavplan::pipeline::plan_mission(spec, &Bars::new()).map_err(pipeline_failure)?;
    for w in planned.warnings() {
        eprintln!("mavplan: warning: {w}");
    }
    // Each file is written (to a temporary, flushed) as soon as it is drawn; all are renamed
    // into place only when every one is written.
    let staging = mavplan::formats::Staging::in_folder(out).map_err(Failure::other)?;
    let paths =
        mavplan::pipeline::render_each(&planned, out, &|path, bytes| staging.put(&path, &bytes))
            .map_err(pipeline_failure)?;
    staging.commit(Some(&paths)).map_err(Failure::other)?;
    Ok((planned, paths))
}

fn plan(mission: &std::path::Path, out: &std::path::Path, json: bool) -> Result<(), Failure> {
    let (planned, paths) = plan_and_write(mission, out)?;
    let summary = mavplan::summary::Summary::new(&planned, &paths);
    if json {
        let json = serde_json::to_string_pretty(&summary).map_err(Failure::other)?;
        say(&format!("{json}\n"))?;
    } else {
        say(&summary.report())?;
    }
    Ok(())
}

fn pipeline_failure(e: mavplan::pipeline::PipelineError) -> Failure {
    if e.is_bad_input() {
        Failure::input(e)
    } else {
        Failure::other(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Plan { mission, out, json } => plan(mission, out, *json),
        Command::Upload {
            mission,
            link,
            no_verify,
            out,
            only,
            enable_fence,
        } => transfer::upload(
            &transfer::UploadArgs {
                mission,
                no_verify: *no_verify,
                out,
                only,
                enable_fence: *enable_fence,
            },
            link,
        ),
        Command::Fly {
            mission,
            link,
            plan,
            no_upload,
            arm,
            until_item,
            link_timeout_s,
            arm_wait_s,
            out,
            json,
            enable_fence,
        } => fly::fly(
            &fly::FlyArgs {
                mission,
                plan: plan.as_deref(),
                no_upload: *no_upload,
                arm: *arm,
                until_item: *until_item,
                link_timeout_s: *link_timeout_s,
                arm_wait_s: *arm_wait_s,
                out,
                json: *json,
                enable_fence: *enable_fence,
            },
            link,
        ),
        Command::Terrain {
            mission,
            terrain,
            link,
            link_timeout_s,
        } => terrain::terrain(
            mission.as_deref(),
            terrain.as_deref(),
            link,
            *link_timeout_s,
        ),
        Command::Download {
            link,
            output,
            types,
        } => transfer::download(link, output, types),
        Command::Clear { link, types } => transfer::clear(link, types),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) if f.code == 0 => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("mavplan: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
