#!/usr/bin/env python3
"""A signal stops a large sweep in bounded time: SIGTERM to a 1000-point sweep some seconds
after its first trials are committed must end the run with exit 130, a summary.json of every
stored point written, and the printed resume command; the time from the signal to the exit is
printed. The limit here (LIMIT_S) is a liveness bound, far above the measured time (about 6 s
on the project's 2-core machine, 16 s in the sanitizer build; docs/benchmarks.md): before the
summary read each case in one query, the same stop took 37 s to several minutes.

Usage: signal_sweep.py HINFMC [SECONDS]  (SECONDS the sweep runs before the signal, default 6)"""
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

LIMIT_S = 60.0

CAMPAIGN = """[campaign]
trials = 100
plants = ["nlpv"]
scenarios = ["s"]
estimators = ["hinf", "ekf", "direct"]

[scenario.s]
base = "paper-1"
duration = 2

[sweep]
x = { key = "scenario.s.measurement_noise", from = 1e-4, to = 1e-2, points = 1000, scale = "log" }
"""


def committed(database):
    """Whether the database holds a committed trial."""
    if not os.path.exists(database):
        return False
    try:
        with sqlite3.connect(f"file:{database}?mode=ro", uri=True, timeout=1) as db:
            return db.execute("SELECT COUNT(*) FROM trial_checksums").fetchone()[0] > 0
    except sqlite3.Error:
        return False


def stop_time(binary, work, seconds):
    """Runs the sweep, signals it `seconds` after its first trials are committed; returns (exit code,
    seconds from the signal to the exit, stderr)."""
    campaign = os.path.join(work, "sweep.toml")
    with open(campaign, "w") as f:
        f.write(CAMPAIGN)
    out = os.path.join(work, "out")
    child = subprocess.Popen([binary, "run", campaign, "--out", out, "--quiet"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    database = os.path.join(out, "results.sqlite")
    # The clock starts when trials are committed (a slow build, the sanitizers', may take
    # longer than `seconds` for its first block).
    while not committed(database) and child.poll() is None:
        time.sleep(0.1)
    time.sleep(seconds)
    signalled = time.monotonic()
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate()
    return child.returncode, time.monotonic() - signalled, err.decode(errors="replace"), out


def main():
    binary = sys.argv[1]
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 6.0
    work = tempfile.mkdtemp(prefix="hinfmc_signal_")
    try:
        code, elapsed, err, out = stop_time(binary, work, seconds)
        print(f"SIGTERM after {seconds:.0f} s of a 1000-point sweep: exit {code} "
              f"{elapsed:.2f} s after the signal (liveness limit {LIMIT_S:.0f} s)")
        assert code == 130, f"expected exit 130, got {code}: {err}"
        assert "--resume" in err, f"no resume command printed: {err}"
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        points = {g["sweep_point"] for g in summary["groups"]}
        assert points, "the summary holds no point"
        trials = summary["campaign"]["trials_stored"]
        print(f"summary.json: {len(points)} of 1000 points, {len(summary['groups'])} groups, "
              f"{trials} trial indices stored")
        if elapsed > LIMIT_S:
            print(f"FAILED: {elapsed:.1f} s from the signal to the exit", file=sys.stderr)
            return 1
        return 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
