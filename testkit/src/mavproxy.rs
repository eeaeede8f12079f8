//! Starts MAVProxy between a mock vehicle and a ground station, as ArduPilot SITL users run it:
//! `mavproxy.py --master=<vehicle> --out=udp:127.0.0.1:P --daemon --non-interactive`, with its
//! default modules (`wp` among them), through `sitl/run_mavproxy.py`, which ends it when its
//! standard input closes (MAVProxy with `--daemon` never reads it), so that it cannot outlive a
//! test process that dies. It is killed when the [`MavProxy`] is dropped.
//!
//! MAVProxy sends everything it hears from the vehicle to `P` and forwards what comes back from
//! there to the vehicle; a ground station listens on `P` (`udpin:127.0.0.1:P`, [`MavProxy::url`]).
//! What MAVProxy does with mission traffic is in docs/mavlink.md ("MAVProxy in the path").
//! Set `MAVPLAN_MOCK_VERBOSE=1` to see MAVProxy's output on stderr as well.

use std::io::{BufRead, BufReader, Read};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use crate::{python, repo};

/// The line MAVProxy prints once it heard the vehicle's first HEARTBEAT
/// (`LinkModule.master_callback`, MAVProxy/modules/mavproxy_link.py).
pub const HEARD_VEHICLE: &str = "Detected vehicle";

/// MAVProxy's own MAVLink address, its defaults for `--source-system` / `--source-component`
/// (MAVProxy/mavproxy.py, the option parser): a ground station of its own beside mavplan's 255:190.
pub const MAVPROXY_ID: (u8, u8) = (255, 230);

/// A running MAVProxy.
pub struct MavProxy {
    child: Child,
    /// The URL a ground station behind MAVProxy connects with (`udpin:127.0.0.1:P`).
    pub url: String,
    output: Arc<(Mutex<String>, Condvar)>,
    _dir: tempfile::TempDir,
}

impl MavProxy {
    /// Starts MAVProxy on `master` (a mock's URL, e.g. `udpout:127.0.0.1:40213`), with `extra`
    /// arguments after the usual ones (e.g. `--cmd`), and waits until it has heard the vehicle.
    /// Its logs and state go to a temporary folder, which is also its `HOME`, so that no
    /// `~/.mavinit.scr` of the user's runs.
    pub fn start(master: &str, extra: &[&str]) -> MavProxy {
        if let Err(why) = crate::python::has_mavproxy() {
            panic!(
                "{} cannot import MAVProxy ({why}); unset {} to use .venv, or install \
                 sitl/requirements-mavproxy.txt into it",
                python().display(),
                crate::python::PYTHON_VAR
            );
        }
        let dir = tempfile::tempdir().expect("a temporary directory");
        let port = free_udp_port();
        let mut cmd = Command::new(python());
        cmd.arg(repo().join("sitl/run_mavproxy.py"))
            .arg(format!("--master={master}"))
            .arg(format!("--out=udp:127.0.0.1:{port}"))
            .args(["--daemon", "--non-interactive"])
            .arg(format!("--state-basedir={}", dir.path().display()))
            .args(extra)
            .current_dir(dir.path())
            .env("HOME", dir.path())
            // Lines as they are printed, not when a pipe buffer fills.
            .env("PYTHONUNBUFFERED", "1")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        let mut child = cmd.spawn().expect("cannot start sitl/run_mavproxy.py");
        let output = Arc::new((Mutex::new(String::new()), Condvar::new()));
        let echo = std::env::var_os("MAVPLAN_MOCK_VERBOSE").is_some();
        collect(child.stdout.take().expect("piped stdout"), &output, echo);
        collect(child.stderr.take().expect("piped stderr"), &output, echo);
        let proxy = MavProxy {
            child,
            url: format!("udpin:127.0.0.1:{port}"),
            output,
            _dir: dir,
        };
        proxy.wait_for(HEARD_VEHICLE, Duration::from_secs(30));
        proxy
    }

    /// Everything MAVProxy printed so far (standard output and error, line by line).
    pub fn output(&self) -> String {
        self.output.0.lock().expect("output lock").clone()
    }

    /// Waits until MAVProxy has printed `text`; panics with its output after `limit` (a bound on
    /// a hang, not a timing check), or when it exited.
    pub fn wait_for(&self, text: &str, limit: Duration) {
        let deadline = Instant::now() + limit;
        let (lock, cvar) = &*self.output;
        let mut out = lock.lock().expect("output lock");
        while !out.contains(text) {
            let left = deadline.saturating_duration_since(Instant::now());
            assert!(
                !left.is_zero(),
                "MAVProxy did not print {text:?} within {limit:?}; it printed:\n{out}"
            );
            out = cvar.wait_timeout(out, left).expect("output lock").0;
        }
    }
}

impl Drop for MavProxy {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Appends each line `from` prints to `output` (and wakes waiters) on a thread of its own.
fn collect(from: impl Read + Send + 'static, output: &Arc<(Mutex<String>, Condvar)>, echo: bool) {
    let output = Arc::clone(output);
    std::thread::spawn(move || {
        for line in BufReader::new(from).lines().map_while(Result::ok) {
            if echo {
                eprintln!("mavproxy: {line}");
            }
            let (lock, cvar) = &*output;
            let mut out = lock.lock().expect("output lock");
            out.push_str(&line);
            out.push('\n');
            cvar.notify_all();
        }
    });
}

/// A UDP port on 127.0.0.1 that was free a moment ago, for MAVProxy's `--out` (mavplan then
/// listens on it).
pub fn free_udp_port() -> u16 {
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").expect("a free loopback port");
    socket.local_addr().expect("its address").port()
}
