#!/usr/bin/env python3
"""The paper's example planned two ways in the same run, for the speed ratio in
docs/benchmarks.md: `mavplan plan missions/paper-fig2.toml --json` as a whole process (start,
plan all 64 V̄, write the seven files, exit) against SciPy's `solve_bvp` solving the same
boundary problem (paper §3.4, eqs. 3.3, 3.5, 3.6: x' = V̄ ψ/|ψ|, ψ' = ∇f, x(0) = A, x(1) = B)
for the same 64 V̄, by continuation from the longest down, each solution the next one's
initial guess, at tol 1e-6, seeded with mavplan's extremal at the longest. A script, not a test: it needs numpy and
SciPy (not in the test environment):

    python3 -m venv /tmp/scipy && /tmp/scipy/bin/pip install scipy
    /tmp/scipy/bin/python benches/scipy_sweep.py --mavplan target/release/mavplan [--runs 10]
        [--baseline OLD/mavplan]

Runs alternate (mavplan, SciPy, mavplan, …) so that both meet the same machine; prints the
medians, the ratio, and each one's least ∫ f dℓ over the sweep.
"""

import argparse
import csv
import json
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np
from scipy.integrate import simpson, solve_bvp

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# missions/paper-fig2.toml: rational sources a / (b + |x − c|²), A, B and the V̄ range.
SOURCES = [((-1.3, -1.3), 4.0, 1.0), ((1.9, 1.6), 2.0, 1.0), ((0.4, 0.1), 1.0, 1.0),
           ((0.6, 0.1), 1.0, 0.5)]
A, B = np.array([-3.0, -4.0]), np.array([3.0, 3.0])
VBAR = (9.22, 14.56)
SWEEP = 64


def field(x, y):
    f = np.zeros_like(x)
    fx = np.zeros_like(x)
    fy = np.zeros_like(x)
    for (cx, cy), a, b in SOURCES:
        dx, dy = x - cx, y - cy
        den = b + dx * dx + dy * dy
        f += a / den
        g = -a / (den * den)
        fx += 2 * dx * g
        fy += 2 * dy * g
    return f, fx, fy


def sweep(seed_csv):
    """Every V̄ of the sweep by continuation downwards from the longest, seeded there with
    mavplan's own extremal (`NAME-control.csv`: SciPy is given the global branch, which
    mavplan has to find; from the straight line at the shortest V̄ it converges on none of
    the others). The least ∫ f dℓ and how many converged."""
    with open(seed_csv) as f:
        rows = list(csv.DictReader(f))[::20]
    s = np.array([float(r["s"]) for r in rows])
    unit = 100.0  # metres per map unit (frame.unit_m)
    z = np.vstack([[float(r["east_m"]) / unit for r in rows],
                   [float(r["north_m"]) / unit for r in rows],
                   [float(r["psi_x"]) for r in rows], [float(r["psi_y"]) for r in rows]])
    best, converged = np.inf, 0
    for vbar in np.linspace(VBAR[1], VBAR[0], SWEEP):
        def rhs(_s, z, vbar=vbar):
            n = np.hypot(z[2], z[3])
            _, fx, fy = field(z[0], z[1])
            return np.vstack([vbar * z[2] / n, vbar * z[3] / n, fx, fy])

        def bc(za, zb):
            return np.array([za[0] - A[0], za[1] - A[1], zb[0] - B[0], zb[1] - B[1]])

        sol = solve_bvp(rhs, bc, s, z, tol=1e-6, max_nodes=20000)
        if sol.status == 0:
            converged += 1
            fine = np.linspace(0.0, 1.0, 2001)
            zz = sol.sol(fine)
            best = min(best, vbar * simpson(field(zz[0], zz[1])[0], x=fine))
            s, z = sol.x, sol.y
    return best, converged


def mavplan_once(binary, out):
    t0 = time.perf_counter()
    r = subprocess.run([binary, "plan", os.path.join(REPO, "missions/paper-fig2.toml"),
                        "--out", out, "--json"], capture_output=True, text=True, check=True)
    dt = time.perf_counter() - t0
    return dt, json.loads(r.stdout)["path"]["risk_integral"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mavplan", default=os.path.join(REPO, "target/release/mavplan"))
    ap.add_argument("--baseline", help="another mavplan binary (an earlier build) timed alike")
    ap.add_argument("--runs", type=int, default=10)
    args = ap.parse_args()
    ours, theirs, base = [], [], []
    with tempfile.TemporaryDirectory() as out:
        mavplan_once(args.mavplan, out)  # warm the page cache
        for run in range(args.runs):
            # Which binary goes first alternates: the first process after SciPy's run starts
            # on a colder machine.
            order = [(args.mavplan, ours), (args.baseline, base)] if args.baseline else [
                (args.mavplan, ours)]
            for binary, times in order if run % 2 == 0 else order[::-1]:
                mavplan_once(binary, out)  # warm
                dt, j = mavplan_once(binary, out)
                times.append(dt)
                if times is ours:
                    j_ours = j
                else:
                    j_base = j
            t0 = time.perf_counter()
            j_theirs, converged = sweep(os.path.join(out, "paper-fig2-control.csv"))
            theirs.append(time.perf_counter() - t0)
    m_ours, m_theirs = statistics.median(ours), statistics.median(theirs)
    print("| | median | min | least ∫ f dℓ |")
    print("|---|---|---|---|")
    print("| mavplan plan paper-fig2 --json (whole process, %d runs) | %.1f ms | %.1f ms | %.6f |"
          % (args.runs, m_ours * 1e3, min(ours) * 1e3, j_ours))
    if base:
        print("| baseline %s (whole process) | %.1f ms | %.1f ms | %.6f |"
              % (args.baseline, statistics.median(base) * 1e3, min(base) * 1e3, j_base))
    print("| SciPy solve_bvp, 64 V̄ by continuation from mavplan's extremal at V̄ max (%d of 64 converged) | %.0f ms | %.0f ms | %.6f |"
          % (converged, m_theirs * 1e3, min(theirs) * 1e3, j_theirs))
    print("\nratio of medians: %.1f×" % (m_theirs / m_ours))
    if base:
        print("baseline: %.1f×" % (m_theirs / statistics.median(base)))


main()
