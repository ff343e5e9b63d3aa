#!/usr/bin/env python3
"""Peak memory at the documented limits: `run --trials 100000000` (the maximum), stopped by
SIGINT after a while, and its `--resume`, stopped the same way, each stay within 50 MB of
the peak of a 1000-trial run; a 100-point sweep with the largest block_size (100000) stays
within SWEEP_LIMIT_MB of it. Before the trial plan became ranges, the 10^8 run reached
810 MB in 6 s (a vector of 10^8 indices) and a resume held a std::set of the stored ones;
before blocks were capped by records, the sweep reached 3.9 GB.

Usage: memory_at_limits.py HINFMC [SECONDS]  (SECONDS each limit run lasts, default 8)."""
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

LIMIT_MB = 50.0
SWEEP_LIMIT_MB = 150.0


def peak_mb(arguments, stop_after=None, database=None):
    """Runs hinfmc in a fresh child process and returns (exit code, peak RSS in MB of that
    process alone): the measuring child forks hinfmc, so RUSAGE_CHILDREN holds only it."""
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read_end)
        child = subprocess.Popen(arguments, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if stop_after is not None:
            # The clock starts when the trials do (the database appears after the design).
            while database and not os.path.exists(database) and child.poll() is None:
                time.sleep(0.05)
            time.sleep(stop_after)
            child.send_signal(signal.SIGINT)
        _, err = child.communicate()
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
        os.write(write_end, f"{child.returncode} {peak}\n".encode() + err[-400:])
        os._exit(0)
    os.close(write_end)
    with os.fdopen(read_end, "rb") as pipe:
        report = pipe.read().decode(errors="replace")
    os.waitpid(pid, 0)
    first, _, err = report.partition("\n")
    code, peak = first.split()
    return int(code), float(peak), err


def main():
    binary = sys.argv[1]
    seconds = float(sys.argv[2]) if len(sys.argv) > 2 else 8.0
    work = tempfile.mkdtemp(prefix="hinfmc_memory_")
    try:
        campaign = os.path.join(work, "c.toml")
        with open(campaign, "w") as f:
            f.write('[campaign]\nseed = 1\ntrials = 1000\nblock_size = 64\nplants = ["nlpv"]\n'
                    'scenarios = ["paper-1"]\nestimators = ["hinf", "ekf"]\n')
        code, small, err = peak_mb([binary, "run", campaign, "--out", os.path.join(work, "small"),
                                    "--quiet"])
        assert code == 0, err
        huge = os.path.join(work, "huge")
        run = [binary, "run", campaign, "--trials", "100000000", "--out", huge, "--quiet"]
        database = os.path.join(huge, "results.sqlite")
        code, first, err = peak_mb(run, stop_after=seconds, database=database)
        assert code == 130, f"the 10^8 run should stop with 130 on SIGINT, got {code}: {err}"
        code, resumed, err = peak_mb(run + ["--resume"], stop_after=seconds, database=database)
        assert code == 130, f"its --resume should stop with 130 on SIGINT, got {code}: {err}"
        sweep = os.path.join(work, "sweep.toml")
        with open(sweep, "w") as f:
            f.write('[campaign]\nseed = 1\ntrials = 100000\nblock_size = 100000\n'
                    'plants = ["nlpv"]\nscenarios = ["s"]\nestimators = ["hinf", "ekf"]\n'
                    '[scenario.s]\nbase = "paper-1"\n'
                    '[sweep]\nx = { key = "scenario.s.measurement_noise", from = 1e-3, '
                    'to = 1e-2, points = 100 }\n')
        sweep_out = os.path.join(work, "sweep")
        code, swept, err = peak_mb([binary, "run", sweep, "--out", sweep_out, "--quiet"],
                                   stop_after=seconds,
                                   database=os.path.join(sweep_out, "results.sqlite"))
        assert code == 130, f"the sweep should stop with 130 on SIGINT, got {code}: {err}"
        print(f"peak RSS: 10^3 trials {small:.1f} MB; 10^8 trials stopped after {seconds:.0f} s "
              f"{first:.1f} MB; its --resume {resumed:.1f} MB (limit: +{LIMIT_MB:.0f} MB); "
              f"100-point sweep, block_size 100000: {swept:.1f} MB "
              f"(limit: +{SWEEP_LIMIT_MB:.0f} MB)")
        failures = [name for name, peak in (("10^8 run", first), ("its --resume", resumed))
                    if peak > small + LIMIT_MB]
        if swept > small + SWEEP_LIMIT_MB:
            failures.append("the sweep")
        if failures:
            print("FAILED: " + ", ".join(failures) + " exceed the limit", file=sys.stderr)
            return 1
        return 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
