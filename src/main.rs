//! The `mavplan` command line: parses arguments, calls the library, prints, sets the exit code
//! (0 success, 2 bad input, 1 anything else).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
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

fn plan(mission: &std::path::Path, out: &std::path::Path, json: bool) -> Result<(), Failure> {
    let spec = mavplan::spec::load(mission).map_err(Failure::input)?;
    let bar = progress_bar(spec.solver.sweep as u64, "sweeping V̄");
    let planned = mavplan::pipeline::plan_mission(spec, &|done, _| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    });
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let planned = planned.map_err(pipeline_failure)?;
    for w in planned.warnings() {
        eprintln!("mavplan: warning: {w}");
    }
    let files = mavplan::pipeline::render(&planned, out).map_err(pipeline_failure)?;
    mavplan::pipeline::write(&files, out).map_err(pipeline_failure)?;
    let paths: Vec<PathBuf> = files.into_iter().map(|(p, _)| p).collect();
    let summary = mavplan::summary::Summary::new(&planned, &paths);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(Failure::other)?
        );
    } else {
        print!("{}", summary.report());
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

/// A progress bar on a terminal; nothing when stderr is piped.
fn progress_bar(len: u64, what: &'static str) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len}")
            .ok()?
            .progress_chars("=> "),
    );
    bar.set_message(what);
    Some(bar)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Plan { mission, out, json } => plan(mission, out, *json),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("mavplan: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}
