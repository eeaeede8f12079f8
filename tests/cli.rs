//! The command line: exit codes, messages, and nothing written on bad input.

use std::path::Path;
use std::sync::LazyLock;

use mavplan_testkit::paper::{self, HAZARDS};
use mavplan_testkit::{origin_toml, repo, ZURICH};

/// Runs the `mavplan` binary with `args` in `dir`: exit code, stdout, stderr.
fn mavplan(args: &[&str], dir: &Path) -> (i32, String, String) {
    mavplan_testkit::run(env!("CARGO_BIN_EXE_mavplan"), args, dir)
}

/// The paper's route with its biggest hazard, planned on a short sweep.
static GOOD: LazyLock<String> = LazyLock::new(|| {
    format!(
        "{}{}[solver]\nsweep = 8\n",
        paper::route_toml(),
        paper::hazard_toml(&HAZARDS[0])
    )
});

/// [`GOOD`] with every `from` replaced by `to` (which must be there).
fn good_but(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from:?} is not in {}", *GOOD);
    GOOD.replace(from, to)
}

/// Runs `plan` on `text` and checks: exit 2, one message naming the file and `key`, no output.
fn refused(text: &str, key: &str, what: &str) {
    let dir = tempfile::tempdir().unwrap();
    let stderr = refused_in(dir.path(), text, &["bad.toml", key], what);
    assert_eq!(
        stderr.trim().lines().count(),
        1,
        "{what}: one message: {stderr}"
    );
}

#[test]
fn good_mission_plans() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("good.toml"), &*GOOD).unwrap();
    let (code, stdout, stderr) = mavplan(&["plan", "good.toml", "--json"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["name"], "good");
    assert_eq!(v["sweep"].as_array().unwrap().len(), 8);
    assert!(v["path"]["terminal_miss"].as_f64().unwrap() < 1e-6);
}

#[test]
fn bad_input_is_refused_with_exit_2_naming_file_and_key() {
    refused("this is = = not toml", "line 1, column", "not TOML");
    refused(
        &good_but("[route]", "[route]\nbogus = 1"),
        "unknown field `bogus`",
        "unknown key",
    );
    refused(&good_but("a = 4.0", "a = nan"), "hazard[0].a", "NaN");
    refused(&good_but("b = 1.0", "b = 0.0"), "hazard[0].b", "b = 0");
    refused(&good_but("b = 1.0", "b = -2"), "hazard[0].b", "b < 0");
    refused(
        &good_but("goal = [3.0, 3.0]", "goal = [-3.0, -4.0]"),
        "route.goal",
        "start = goal",
    );
    refused(
        &good_but("[9.22, 14.56]", "[14.0, 10.0]"),
        "limits.path_length",
        "empty range",
    );
    refused(
        &good_but("[9.22, 14.56]", "[5.0, 9.0]"),
        "limits",
        "shorter than the straight line",
    );
    refused(
        &good_but("sweep = 8", "sweep = 0"),
        "solver.sweep",
        "sweep = 0",
    );
    refused(
        &good_but("origin = { lat = 47.", "origin = { lat = 97."),
        "frame.origin.lat",
        "latitude out of range",
    );
    refused(
        &good_but("start = [-3.0, -4.0]", "start = { lat = 91.0, lon = 8.5 }"),
        "route.start.lat",
        "route latitude",
    );
    refused(
        &good_but("unit_m = 100.0", "unit_m = -1"),
        "frame.unit_m",
        "negative unit",
    );
    refused(
        &good_but(
            "[limits]\npath_length = [9.22, 14.56]",
            "[limits]\nspeed_mps = [10.0, 16.0]",
        ),
        "limits.time_s",
        "speed without time",
    );
    refused(
        &good_but("start = [-3.0, -4.0]", "start = [-3.0]"),
        "line",
        "a point of one number",
    );
    refused(
        &good_but("goal = [3.0, 3.0]\n", ""),
        "route (line",
        "missing goal",
    );
    refused(
        &good_but("a = 4.0\n", ""),
        "hazard[0] (line",
        "hazard without a",
    );
    refused(
        &good_but("[solver]", "[mission]\nframe = \"wgs\"\n[solver]"),
        "mission.frame",
        "unknown frame",
    );
}

#[test]
fn integers_are_accepted_where_numbers_are_expected() {
    let dir = tempfile::tempdir().unwrap();
    let text = good_but("a = 4.0", "a = 4")
        .replace("start = [-3.0, -4.0]", "start = [-3, -4]")
        .replace("unit_m = 100.0", "unit_m = 100");
    std::fs::write(dir.path().join("ints.toml"), text).unwrap();
    let (code, _, stderr) = mavplan(&["plan", "ints.toml", "--json"], dir.path());
    assert_eq!(code, 0, "{stderr}");
}

#[test]
fn a_missing_file_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, stderr) = mavplan(&["plan", "nowhere.toml"], dir.path());
    assert_eq!(code, 2);
    assert!(
        stderr.contains("nowhere.toml") && stderr.contains("cannot read"),
        "{stderr}"
    );
}

#[test]
fn the_table_reads_like_the_papers_figure_3() {
    let (code, stdout, stderr) = mavplan(&["plan", "missions/paper-fig2.toml"], &repo());
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("V̄·J_aux") && stdout.contains("◀ best"),
        "{stdout}"
    );
    assert_eq!(
        stdout
            .lines()
            .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .count(),
        64
    );
}

/// A short mission over the shipped DEM, copied in as `dem.asc` by [`with_dem`].
static DEM_MISSION: LazyLock<String> = LazyLock::new(|| {
    format!(
        r#"
[frame]
{}
[route]
start = [-1000.0, -1000.0]
goal = [1000.0, 1200.0]
[limits]
path_length = [3000.0, 3400.0]
[[hazard]]
center = [0.0, 0.0]
a = 2.0
c = 1.0e-6
d = 1.0e-6
[terrain]
file = "dem.asc"
[solver]
sweep = 4
"#,
        origin_toml(ZURICH)
    )
});

/// A folder with the shipped DEM copied in as `dem.asc`.
fn with_dem() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo().join("missions/terrain/zurich-hills-1s.asc"),
        dir.path().join("dem.asc"),
    )
    .unwrap();
    dir
}

/// Runs `plan` on `text` in `dir` and checks: exit 2, a message with every one of `needles`,
/// nothing on stdout or written; returns the message.
fn refused_in(dir: &Path, text: &str, needles: &[&str], what: &str) -> String {
    std::fs::write(dir.join("bad.toml"), text).unwrap();
    let (code, stdout, stderr) = mavplan(&["plan", "bad.toml", "--out", "out", "--json"], dir);
    assert_eq!(code, 2, "{what}: exit code; stderr: {stderr}");
    for n in needles {
        assert!(
            stderr.contains(n),
            "{what}: the message names `{n}`: {stderr}"
        );
    }
    assert!(stdout.is_empty(), "{what}: nothing on stdout: {stdout}");
    assert!(!dir.join("out").exists(), "{what}: nothing written");
    stderr
}

#[test]
fn terrain_and_altitude_problems_are_bad_input() {
    let dir = with_dem();
    std::fs::write(dir.path().join("good.toml"), &*DEM_MISSION).unwrap();
    let (code, _, stderr) = mavplan(&["plan", "good.toml", "--out", "out"], dir.path());
    assert_eq!(code, 0, "{stderr}");
    std::fs::remove_dir_all(dir.path().join("out")).unwrap();

    refused_in(
        dir.path(),
        &DEM_MISSION.replace("dem.asc", "missing.asc"),
        &["bad.toml", "missing.asc"],
        "missing DEM",
    );
    std::fs::write(
        dir.path().join("cut.asc"),
        &std::fs::read(dir.path().join("dem.asc")).unwrap()[..5000],
    )
    .unwrap();
    refused_in(
        dir.path(),
        &DEM_MISSION.replace("dem.asc", "cut.asc"),
        &["bad.toml", "cut.asc"],
        "truncated DEM",
    );
    std::fs::write(dir.path().join("junk.hgt"), b"not a tile").unwrap();
    refused_in(
        dir.path(),
        &DEM_MISSION.replace("dem.asc", "junk.hgt"),
        &["junk.hgt"],
        "malformed SRTM",
    );
    refused_in(
        dir.path(),
        &DEM_MISSION
            .replace("goal = [1000.0, 1200.0]", "goal = [9000.0, 1200.0]")
            .replace("[3000.0, 3400.0]", "[11000.0, 12000.0]"),
        &["bad.toml", "route.goal", "does not cover"],
        "goal outside the DEM",
    );
    let fixed = DEM_MISSION.replace(
        "[solver]",
        "[altitude]\nmode = \"fixed\"\nalt_m = 600.0\nclearance_m = 60.0\n[solver]",
    );
    refused_in(
        dir.path(),
        &fixed,
        &["bad.toml", "altitude.alt_m", "raise altitude.alt_m"],
        "fixed altitude into the hills",
    );
    let no_alt = DEM_MISSION.replace("[solver]", "[altitude]\nmode = \"fixed\"\n[solver]");
    refused_in(
        dir.path(),
        &no_alt,
        &["bad.toml", "altitude.alt_m"],
        "fixed without alt_m",
    );
}

/// A range that is too short names the key the user wrote, with its line: `limits.path_length`,
/// or `limits.speed_mps` when speed and time set the range.
#[test]
fn a_range_shorter_than_the_straight_line_names_its_key() {
    let dir = tempfile::tempdir().unwrap();
    for (to, key, says) in [
        (
            "path_length = [5.0, 8.0]",
            "limits.path_length",
            "the longest admissible path (8.0000 map units) is shorter than the straight line",
        ),
        (
            "speed_mps = [10.0, 16.0]\ntime_s = [30.0, 50.0]",
            "limits.speed_mps",
            "V_max · T_max (speed_mps[1] · time_s[1] / frame.unit_m = 8.0000 map units) is shorter",
        ),
    ] {
        let text = good_but("path_length = [9.22, 14.56]", to);
        let at = place(&text, &format!("{} = ", &key["limits.".len()..]));
        let needle = format!("bad.toml: {key} ({at}): {says}");
        refused_in(dir.path(), &text, &[&needle], key);
    }
}

/// `upload` checks the URL and the signing key before it plans: on bad input nothing is
/// planned and nothing written.
#[test]
fn upload_refuses_a_bad_url_or_key_before_planning() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("good.toml"), &*GOOD).unwrap();
    for (args, needle) in [
        (&["--connect", "udp:1:2"][..], "udp:1:2"),
        (&["--connect", "udpout:127.0.0.1:0"][..], "port 0"),
        (
            &[
                "--connect",
                "udpout:127.0.0.1:14550",
                "--signing-key",
                "missing.key",
            ][..],
            "missing.key",
        ),
    ] {
        let mut all = vec!["upload", "good.toml", "--out", "out"];
        all.extend_from_slice(args);
        let (code, stdout, stderr) = mavplan(&all, dir.path());
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("wrote"),
            "{args:?}: planned first: {stderr}"
        );
        assert!(stdout.is_empty(), "{args:?}: {stdout}");
        assert!(!dir.path().join("out").exists(), "{args:?}: files written");
    }
}

/// A reader that closes the pipe early (`mavplan plan … | head -3`) ends mavplan quietly with
/// status 0, not with a panic.
#[test]
fn a_closed_stdout_pipe_ends_quietly_with_status_0() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("good.toml"), &*GOOD).unwrap();
    for json in [false, true] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_mavplan"));
        cmd.args(["plan", "good.toml", "--out", "out"]);
        if json {
            cmd.arg("--json");
        }
        let mut child = cmd
            .current_dir(dir.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Closed before mavplan has planned, so its first write meets a closed pipe.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "json {json}: {stderr}");
        assert!(
            stderr.lines().all(|l| l.starts_with("mavplan: warning: ")),
            "json {json}: only the plan's warnings: {stderr}"
        );
        assert!(
            dir.path().join("out/good.plan").exists(),
            "json {json}: the files are written"
        );
    }
}

/// A value refused by a check, not only by the TOML reader, is named with its line and column.
#[test]
fn checked_values_are_refused_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    for (from, to, key, written) in [
        ("a = 4.0", "a = nan", "hazard[0].a", "a = "),
        ("b = 1.0", "b = 0.0", "hazard[0].b", "b = "),
        ("sweep = 8", "sweep = 0", "solver.sweep", "sweep = "),
        ("unit_m = 100.0", "unit_m = -1", "frame.unit_m", "unit_m = "),
        (
            "[solver]",
            "[mission]\nterrain_spacing_m = 0\n[solver]",
            "mission.terrain_spacing_m",
            "terrain_spacing_m = ",
        ),
        (
            "goal = [3.0, 3.0]",
            "goal = [-3.0, -4.0]",
            "route.goal",
            "goal = ",
        ),
    ] {
        let text = good_but(from, to);
        let at = place(&text, written);
        refused_in(
            dir.path(),
            &text,
            &[&format!("bad.toml: {key} ({at}): ")],
            to,
        );
    }
}

/// `line L, column C` of the value written after `key_eq` (`"a = "`) at the start of a line.
fn place(text: &str, key_eq: &str) -> String {
    let n = text
        .lines()
        .position(|l| l.starts_with(key_eq))
        .unwrap_or_else(|| panic!("no line starts with {key_eq:?}"));
    format!("line {}, column {}", n + 1, key_eq.chars().count() + 1)
}
