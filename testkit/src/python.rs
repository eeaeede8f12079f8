//! The Python with pymavlink that the mock vehicle, the file cross-checks and the pymavlink
//! baselines run on (and MAVProxy, for `tests/mavproxy.rs`): the one `MAVPLAN_PYTHON` names,
//! else the repository's `.venv`, which is made on first use (`python3 -m venv .venv`, then
//! `pip install -r sitl/requirements.txt` and `pip install --no-deps -r
//! sitl/requirements-mavproxy.txt`), so that `cargo test` alone works on a fresh clone.
//!
//! Many test binaries and threads may ask at once: a file lock (`.venv.lock`, shared by every
//! process) lets exactly one of them make the environment while the others wait, and a
//! [`OnceLock`] answers every later question within a process without asking again.

use std::ffi::OsStr;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

/// The environment variable that names a Python with pymavlink, to use instead of `.venv`.
pub const PYTHON_VAR: &str = "MAVPLAN_PYTHON";

/// The Python with pymavlink, made first if needed; panics, saying why, when there is none
/// and none can be made (tests that need pymavlink fail rather than skip).
pub fn python() -> &'static Path {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| {
        let python = match std::env::var_os(PYTHON_VAR) {
            Some(named) => PathBuf::from(named),
            None => venv_python(),
        };
        if let Err(why) = imports(&python, "pymavlink") {
            panic!("{} cannot import pymavlink: {why}", python.display());
        }
        python
    })
}

/// Runs the Python with `args` (a script or `-c`, then its arguments) and returns what it
/// printed; panics with its standard error when it fails.
pub fn python_output<I, S>(args: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let args: Vec<S> = args.into_iter().collect();
    let out = Command::new(python())
        .args(&args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python().display()));
    let shown = || {
        args.iter()
            .map(|a| a.as_ref().to_string_lossy())
            .collect::<Vec<_>>()
            .join(" ")
    };
    assert!(
        out.status.success(),
        "python {} failed: {}",
        shown(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap_or_else(|e| panic!("python {}: {e}", shown()))
}

/// Runs the repository's Python script `script` (a path from the repository root) with
/// `args` and parses what it printed as JSON.
pub fn python_json<I, S>(script: &str, args: I) -> serde_json::Value
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let mut all = vec![crate::repo().join(script).into_os_string()];
    all.extend(args.into_iter().map(|a| a.as_ref().to_os_string()));
    let out = python_output(all);
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{script} printed no JSON ({e}): {out}"))
}

/// The `.venv` Python, after making `.venv` when it cannot import pymavlink; holds the lock
/// across processes while it looks and makes.
fn venv_python() -> PathBuf {
    let repo = crate::repo();
    let venv = repo.join(".venv");
    let python = venv.join("bin/python");
    let lock_path = repo.join(".venv.lock");
    let lock = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .unwrap_or_else(|e| panic!("cannot open {}: {e}", lock_path.display()));
    // Blocks while another process makes the environment; released when `lock` is dropped.
    lock.lock()
        .unwrap_or_else(|e| panic!("cannot lock {}: {e}", lock_path.display()));
    // A `.venv` made before MAVProxy was a requirement lacks it: installing into it again adds it.
    if imports(&python, "pymavlink, MAVProxy").is_err() {
        make_venv(&repo, &venv);
    }
    python
}

/// `python3 -m venv VENV`, `pip install -r sitl/requirements.txt` and `pip install --no-deps -r
/// sitl/requirements-mavproxy.txt` into it, announced on standard error past the test harness's
/// capture (so that it shows once, whoever asked).
fn make_venv(repo: &Path, venv: &Path) {
    let say = |line: String| {
        let _ = writeln!(std::io::stderr().lock(), "mavplan-testkit: {line}");
    };
    let requirements = repo.join("sitl/requirements.txt");
    say(format!(
        "{PYTHON_VAR} is unset and {} has no pymavlink: creating it from {}",
        venv.display(),
        requirements.display()
    ));
    let started = Instant::now();
    run_step(Command::new("python3").arg("-m").arg("venv").arg(venv));
    let pip = || {
        let mut cmd = Command::new(venv.join("bin/python"));
        cmd.args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ]);
        cmd
    };
    run_step(pip().arg("-r").arg(&requirements));
    // Without MAVProxy's declared dependencies: see the file's comment.
    run_step(
        pip()
            .arg("--no-deps")
            .arg("-r")
            .arg(repo.join("sitl/requirements-mavproxy.txt")),
    );
    say(format!(
        "{} ready in {:.1} s",
        venv.display(),
        started.elapsed().as_secs_f64()
    ));
}

/// Runs one step of making the environment (its output goes to the terminal); panics when it
/// fails.
fn run_step(cmd: &mut Command) {
    let status = cmd
        .status()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        status.success(),
        "{cmd:?} failed ({status}); set {PYTHON_VAR} to a Python that has pymavlink instead"
    );
}

/// Whether the test Python can import MAVProxy (always so for `.venv`; a `MAVPLAN_PYTHON` may
/// lack it); else what went wrong.
pub fn has_mavproxy() -> Result<(), String> {
    imports(python(), "MAVProxy.mavproxy")
}

/// Whether `python` runs and imports `modules` (`import` + this text); else what went wrong.
fn imports(python: &Path, modules: &str) -> Result<(), String> {
    let out = Command::new(python)
        .arg("-c")
        .arg(format!("import {modules}"))
        .output()
        .map_err(|e| e.to_string())?;
    if out.status.success() {
        Ok(())
    } else {
        Err(String::from_utf8_lossy(&out.stderr).trim().to_string())
    }
}
