#!/usr/bin/env python3
"""Times mission transfers of a 500-item mission against the mock vehicle on lossy links:
mavplan (upload alone, read-back alone, upload + verify), a pymavlink client with retries
(benches/pymavlink_mission.py) and MAVProxy's own `wp load` / `wp list`, and prints a Markdown
table. A script, not a test: see docs/benchmarks.md ("Link benchmark").

    .venv/bin/python benches/link_bench.py --mavplan target/release/mavplan [--runs 3] [--cap 120]
        [--profiles clean,loss5,loss20,rtt100] [--peers mavplan,pymavlink,mavproxy]

Each run gets a fresh mock (UDP on a free port, no --store) with the profile's faults and
--seed equal to the run's number, so every peer meets the same fault streams run for run. A run
that has not finished after --cap seconds is killed and counted as "> cap"; a cell whose first
run took longer than --slow seconds is run once only. Times: mavplan, the whole process (start,
connect, transfer, exit); pymavlink, from its first mission message to the end (its own clock);
MAVProxy, from the line it prints as the command starts to the line that ends it (its start-up
left out). Runs the mock, pymavlink and MAVProxy on this Python (it needs pymavlink and MAVProxy:
the repository's .venv has both).
"""

import argparse
import json
import os
import queue
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HOME = (473977419, 85455939, 488.0)  # Zurich, the testkit's frame (deg·1e7, deg·1e7, m)
STALL_S = 10  # MAVProxy silent this long at one of its dead ends: the run failed

PROFILES = {
    "clean": ("0 %", []),
    "loss5": ("5 % drop + 5 % dup", ["--drop", "0.05", "--dup", "0.05"]),
    "loss20": ("20 % drop + 5 % dup", ["--drop", "0.2", "--dup", "0.05"]),
    "rtt100": ("100 ms RTT + 5 % drop", ["--delay-ms", "50", "--drop", "0.05"]),
}


def mission(n):
    """Items shaped like testkit's ``numbered(n, 0)``: home, takeoff, speed, waypoints, RTL;
    altitudes in quarter metres so that every peer's text and float forms agree exactly."""
    lat0, lon0, alt0 = HOME
    items = []
    for i in range(n):
        params, x, y = [0.0] * 4, lat0 + 937 * i, lon0 - 611 * (i % 97)
        if i == 0:
            frame, cmd, z, x, y = 0, 16, alt0, lat0, lon0
        elif i == 1:
            frame, cmd, z = 3, 22, 30.0
        elif i == 2:
            frame, cmd, z, x, y, params = 2, 178, 0.0, 0, 0, [1.0, 14.5, -1.0, 0.0]
        elif i == n - 1:
            frame, cmd, z, x, y = 2, 20, 0.0, 0, 0
        else:
            frame, cmd, z = 3, 16, 30.0 + 0.25 * (i % 211)
        items.append(dict(seq=i, frame=frame, command=cmd, current=int(i == 0), autocontinue=1,
                          param1=params[0], param2=params[1], param3=params[2],
                          param4=params[3], x=x, y=y, z=z, mission_type=0))
    return items


def write_mission(items, folder):
    """The mission as the mock's JSON store (--preload, pymavlink) and as QGC WPL 110 text
    (mavplan, MAVProxy's wp load); returns both paths."""
    store = os.path.join(folder, "mission.json")
    with open(store, "w", encoding="utf-8") as f:
        json.dump(items, f)
    wpl = os.path.join(folder, "mission.waypoints")
    with open(wpl, "w", encoding="utf-8") as f:
        f.write("QGC WPL 110\n")
        for it in items:
            pos = (it["x"] / 1e7, it["y"] / 1e7)
            f.write("%d\t%d\t%d\t%d\t%.8f\t%.8f\t%.8f\t%.8f\t%.7f\t%.7f\t%.6f\t%d\n" % (
                it["seq"], it["current"], it["frame"], it["command"], it["param1"],
                it["param2"], it["param3"], it["param4"], pos[0], pos[1], it["z"],
                it["autocontinue"]))
    return store, wpl


class Mock:
    """A mock vehicle on a free UDP port for one run; ended when closed."""

    def __init__(self, flags, seed, preload=None):
        cmd = [sys.executable, os.path.join(REPO, "sitl/mock_vehicle.py"), "--udp", "0",
               "--home", "%.7f,%.7f,%s" % (HOME[0] / 1e7, HOME[1] / 1e7, HOME[2]),
               "--seed", str(seed), "--exit-on-stdin-eof"] + flags
        if preload:
            cmd += ["--preload", preload]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True)
        ready = self.proc.stdout.readline().split()
        if len(ready) != 3 or ready[0] != "READY":
            raise SystemExit("link_bench: the mock did not start: %r" % ready)
        self.addr = ready[2]

    def close(self):
        self.proc.kill()
        self.proc.wait()


def timed_process(cmd, cap, cwd):
    """Runs ``cmd``; returns (seconds, exit code, output), seconds None past ``cap``."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, text=True)
    try:
        out, _ = proc.communicate(timeout=cap)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        return None, None, out
    return time.perf_counter() - t0, proc.returncode, out


def last_line(out):
    lines = [l for l in out.strip().splitlines() if l.strip()]
    return lines[-1][:160] if lines else "(no output)"


def run_mavplan(op, ctx, mock, cap, work):
    url = "udpout:" + mock.addr
    if op == "upload":
        args, want = ["upload", ctx["wpl"], "--no-verify"], "uploaded %d items" % ctx["n"]
    elif op == "download":
        args, want = ["download", "-o", "back.waypoints"], "downloaded %d items" % ctx["n"]
    else:
        args, want = ["upload", ctx["wpl"]], "uploaded %d items" % ctx["n"]
    cmd = [ctx["mavplan"]] + args + ["--connect", url] + ctx["mavplan_args"]
    secs, code, out = timed_process(cmd, cap, work)
    if secs is None:
        return None, None
    if code != 0 or want not in out or (op == "upload-verify" and "read-back" not in out
                                        and "verified" not in out):
        return None, "exit %s: %s" % (code, last_line(out))
    return secs, None


def run_pymavlink(op, ctx, mock, cap, work):
    script = os.path.join(REPO, "benches/pymavlink_mission.py")
    cmd = [sys.executable, script, "udpout:" + mock.addr, op, ctx["store"]]
    secs, code, out = timed_process(cmd, cap, work)
    if secs is None:
        return None, None
    times = [l.split()[1] for l in out.splitlines() if l.startswith("TIME ")]
    if code != 0 or not times or ("ITEMS %d" % ctx["n"]) not in out:
        return None, last_line(out)
    return float(times[0]), None


def run_mavproxy(op, ctx, mock, cap, work):
    """MAVProxy on the mock with one command at start (it reads no stdin with --daemon); the
    lines that start and end the transfer are those of mission_item_protocol.py: "Loaded N
    waypoints from FILE" then the link module's "Got MISSION_ACK: TYPE_MISSION: ACCEPTED" for
    wp load; `wp` alone (its usage line) just before `wp list`, then "Saved N waypoints to"."""
    n = ctx["n"]
    if op == "upload":
        command, start = "wp load %s" % ctx["wpl"], "Loaded %d waypoints from" % n
    else:
        command, start = "wp;wp list", "usage: wp"
    state = tempfile.mkdtemp(dir=work)
    cmd = [sys.executable, os.path.join(REPO, "sitl/run_mavproxy.py"),
           "--master=udpout:" + mock.addr, "--daemon", "--non-interactive",
           "--state-basedir=" + state, "--target-system", "1", "--target-component", "1",
           "--cmd", command]
    env = dict(os.environ, PYTHONUNBUFFERED="1", HOME=state)
    proc = subprocess.Popen(cmd, cwd=state, env=env, stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = queue.Queue()

    def read():
        for line in proc.stdout:
            lines.put((time.perf_counter(), line.rstrip("\n")))
        lines.put((time.perf_counter(), None))

    threading.Thread(target=read, daemon=True).start()
    launched = time.perf_counter()
    t0, result = None, (None, None)
    # MAVProxy's two dead ends, from its source: it never sends MISSION_COUNT (wp load) or
    # MISSION_REQUEST_LIST (wp list) a second time, and after "Sent all" it answers no more
    # requests, so a lost count, or a lost final ACK, leaves it waiting for ever.
    stall, stall_why = None, None
    try:
        while True:
            now = time.perf_counter()
            if stall is not None and now >= stall:
                result = (None, stall_why)
                break
            left = min(launched + cap, stall if stall is not None else launched + cap) - now
            if left <= 0:
                break
            try:
                when, line = lines.get(timeout=left)
            except queue.Empty:
                continue
            if line is None:
                result = (None, "MAVProxy exited")
                break
            if t0 is None and start in line:
                t0 = when
                if op == "download":
                    stall, stall_why = when + STALL_S, "no MISSION_COUNT in %d s" % STALL_S
            elif t0 is None:
                continue
            elif op == "upload" and line.startswith("Sent all %d waypoints" % n):
                stall = when + STALL_S
                stall_why = "no MISSION_ACK %d s after 'Sent all'" % STALL_S
            elif op == "upload" and line.startswith("Got MISSION_ACK: TYPE_MISSION: "):
                verdict = line.split(": ")[-1]
                if verdict == "ACCEPTED":
                    result = (when - t0, None)
                    break
                if verdict != "INVALID_SEQUENCE":  # a repeat it answered: the upload goes on
                    result = (None, "MISSION_ACK " + verdict)
                    break
            elif op == "download" and line.startswith("Requesting %d waypoints" % n):
                stall = None
            elif op == "download" and line.startswith("Saved %d waypoints to" % n):
                result = (when - t0, None)
                break
    finally:
        proc.kill()
        proc.wait()
    return result


PEERS = {
    "mavplan": (run_mavplan, ["upload", "download", "upload-verify"]),
    "pymavlink": (run_pymavlink, ["upload", "download", "upload-verify"]),
    "mavproxy": (run_mavproxy, ["upload", "download"]),
}
OP_NAMES = {
    ("mavplan", "upload"): "mavplan upload --no-verify",
    ("mavplan", "download"): "mavplan download",
    ("mavplan", "upload-verify"): "mavplan upload (verifies)",
    ("pymavlink", "upload"): "pymavlink upload",
    ("pymavlink", "download"): "pymavlink download",
    ("pymavlink", "upload-verify"): "pymavlink upload + read-back",
    ("mavproxy", "upload"): "MAVProxy `wp load`",
    ("mavproxy", "download"): "MAVProxy `wp list`",
}


def cell(peer, op, flags, ctx, args):
    """Times one peer's operation on one profile; returns the list of outcomes, each a time in
    seconds, "cap" or a failure text."""
    runner = PEERS[peer][0]
    outcomes = []
    for run in range(1, args.runs + 1):
        work = tempfile.mkdtemp(prefix="link_bench-")
        mock = Mock(flags, seed=run, preload=ctx["store"] if op == "download" else None)
        try:
            secs, failure = runner(op, ctx, mock, args.cap, work)
        finally:
            mock.close()
            shutil.rmtree(work, ignore_errors=True)
        outcomes.append(secs if secs is not None else (failure or "cap"))
        shown = "%.2f s" % secs if secs is not None else ("> cap" if failure is None else failure)
        print("  %-32s run %d: %s" % (OP_NAMES[(peer, op)], run, shown), file=sys.stderr,
              flush=True)
        if run == 1 and (secs is None or secs > args.slow):
            break
    return outcomes


def fmt(secs):
    return "%.0f ms" % (secs * 1e3) if secs < 1 else "%.2f s" % secs


def row(profile, peer, op, outcomes, cap):
    """A table row: the median and range over the runs that ended, a capped run counting as
    longer than any (so a cell with most runs capped has a median "> cap"), failures apart."""
    times = [o for o in outcomes if isinstance(o, float)]
    capped = sum(1 for o in outcomes if o == "cap")
    failed = [o for o in outcomes if isinstance(o, str) and o != "cap"]
    ranked = sorted(times) + [float("inf")] * capped
    shown = lambda v: "> %d s" % cap if v == float("inf") else fmt(v)  # noqa: E731
    if ranked:
        median = shown(statistics.median_high(ranked) if capped else statistics.median(ranked))
        spread = "%s – %s" % (shown(ranked[0]), shown(ranked[-1])) if len(ranked) > 1 else "—"
    else:
        median, spread = "failed", "—"
    notes = ["%d > %d s" % (capped, cap)] if capped else []
    notes += ["failed: " + f.replace("|", "/") for f in failed]
    return "| %s | %s | %d/%d | %s | %s | %s |" % (
        PROFILES[profile][0], OP_NAMES[(peer, op)], len(times), len(outcomes), median, spread,
        "; ".join(notes))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mavplan", required=True, help="the mavplan binary to time")
    ap.add_argument("--mavplan-args", default="",
                    help="more arguments for every mavplan run, e.g. \"--timeout-ms 300\"")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--cap", type=float, default=120.0, help="seconds a run may take")
    ap.add_argument("--slow", type=float, default=30.0,
                    help="a cell whose first run takes longer than this is run once")
    ap.add_argument("--items", type=int, default=500)
    ap.add_argument("--profiles", default=",".join(PROFILES))
    ap.add_argument("--peers", default=",".join(PEERS))
    args = ap.parse_args()
    profiles = args.profiles.split(",")
    peers = args.peers.split(",")
    for name in profiles + peers:
        if name not in PROFILES and name not in PEERS:
            ap.error("unknown profile or peer %r" % name)
    folder = tempfile.mkdtemp(prefix="link_bench-mission-")
    items = mission(args.items)
    store, wpl = write_mission(items, folder)
    ctx = dict(mavplan=os.path.abspath(args.mavplan), mavplan_args=shlex.split(args.mavplan_args),
               store=store, wpl=wpl, n=len(items))
    rows = []
    try:
        for profile in profiles:
            flags = PROFILES[profile][1]
            print("%s (%s)" % (PROFILES[profile][0], " ".join(flags) or "no faults"),
                  file=sys.stderr, flush=True)
            for peer in peers:
                for op in PEERS[peer][1]:
                    rows.append(row(profile, peer, op, cell(peer, op, flags, ctx, args),
                                    int(args.cap)))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    print("%d-item mission, mock vehicle over loopback UDP; faults per direction on MISSION_* "
          "messages; cap %d s a run%s" % (len(items), args.cap, "; mavplan " + args.mavplan_args
                                           if args.mavplan_args else ""))
    print()
    print("| link | what | runs done | median | min – max | notes |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
