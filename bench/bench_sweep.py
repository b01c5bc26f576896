"""Speed of placement sweeps (docs/benchmarks.md, "Sweeps"): placements per second of
`python3 -m cfverify.sweep` on 1 and 2 local workers, over the whole run (the cluster's start
included) and while the cluster runs (from the first finished placement to the last), and the
overhead of a task over the command line doing the same work (`cfverify plan`: a verification
and a plan).

    PYTHONPATH=build/python python3 bench/bench_sweep.py [--bin build/cfverify] [--repeat 3]
"""

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO = os.path.join(HERE, "..", "data", "scenarios", "test", "sweep.yaml")
GRID = ["--x=-0.1:0.1:8", "--y=0.75:0.9:8"]  # 64 placements within reach ("=": a minus)


def sweep(workers):
    """The run's wall time, the time from its first finished placement to its last, and the
    rows. The sweep prints `cfverify.sweep: K/N` as placement K of N finishes."""
    with tempfile.TemporaryDirectory() as out:
        t0 = time.monotonic()
        p = subprocess.Popen([sys.executable, "-m", "cfverify.sweep", SCENARIO, *GRID, "-o", out,
                              "--workers", str(workers)], stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
        finished = []
        for line in p.stderr:
            if line.startswith("cfverify.sweep: ") and "/" in line.split()[1]:
                finished.append(time.monotonic())
        assert p.wait() == 0
        wall = time.monotonic() - t0
        with open(os.path.join(out, "sweep.csv")) as f:
            rows = list(csv.DictReader(f))
    assert all(not r["error"] for r in rows), [r["error"] for r in rows if r["error"]]
    assert len(finished) == len(rows)
    return wall, finished[-1] - finished[0], rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=os.path.join(HERE, "..", "build", "cfverify"))
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    rates, steady = {}, {}
    task_seconds = []
    for workers in (1, 2):
        walls, runs = [], []
        for _ in range(args.repeat):
            wall, run, rows = sweep(workers)
            walls.append(wall)
            runs.append(run)
            task_seconds += [float(r["seconds"]) for r in rows]
        rates[workers] = len(rows) / statistics.median(walls)
        steady[workers] = (len(rows) - 1) / statistics.median(runs)
        print(f"{workers} worker(s): {len(rows)} placements, median {statistics.median(walls):.2f} s"
              f" (cluster start included): {rates[workers]:.2f} placements/s; from the first "
              f"finished placement to the last {statistics.median(runs):.2f} s: "
              f"{steady[workers]:.2f} placements/s")
    print(f"speed-up, 2 workers over 1: {rates[2] / rates[1]:.2f} (whole run), "
          f"{steady[2] / steady[1]:.2f} (while the cluster runs)")

    cli = []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(5):
            t0 = time.monotonic()
            subprocess.run([args.bin, "plan", SCENARIO, "-o", out, "--threads", "1"], check=True,
                           capture_output=True)
            cli.append(time.monotonic() - t0)
    task = statistics.median(task_seconds)
    print(f"task (load, verify, plan in a worker): median {task * 1e3:.0f} ms; "
          f"`cfverify plan --threads 1` on the scenario's own placement: median "
          f"{statistics.median(cli) * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
