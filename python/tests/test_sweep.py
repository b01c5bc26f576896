"""Tests of python3 -m cfverify.sweep on local Dask clusters: the same rows whatever the number
of workers, placements out of reach without a feasible state, a worker killed in the middle
rescheduled without losing or repeating a placement, a killed sweep resumed to the rows of an
uninterrupted one, a failed placement as a row with its error; and on an existing cluster
(--scheduler), a scheduler and workers started as separate processes, as on other machines."""

import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import psutil
import pytest

import cfverify
from cfverify import sweep

DATA = os.environ["CFVERIFY_DATA"]
SCENARIO = os.path.join(DATA, "scenarios", "test", "sweep.yaml")
# x = 3.0 puts the block 3 m from the robot's base: out of the Kuka 361's reach.
GRID = ["--x", "0.0:3.0:3", "--y", "0.7:0.9:3"]


def run_sweep(out, *extra, wait=True):
    cmd = [sys.executable, "-m", "cfverify.sweep", SCENARIO, *GRID, "-o", out, *extra]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    if not wait:
        return p
    stdout, stderr = p.communicate(timeout=600)
    assert p.returncode == 0, stderr
    return stderr


def rows(out):
    """sweep.csv's rows without the wall time, sorted by placement."""
    with open(os.path.join(out, "sweep.csv")) as f:
        r = [{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(f)]
    return sorted(r, key=lambda row: [float(row[k]) for k in sweep.KEY_COLUMNS])


def wait_for_rows(out, n, p, timeout=300):
    path = os.path.join(out, "sweep.csv")
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if os.path.exists(path):
            with open(path) as f:
                if sum(1 for _ in f) - 1 >= n:
                    return
        assert p.poll() is None, p.communicate()[1]
        time.sleep(0.05)
    raise AssertionError(f"no {n} rows after {timeout} s")


@pytest.fixture(scope="module")
def reference():
    """The grid on 1 worker, uninterrupted."""
    d = tempfile.mkdtemp()
    run_sweep(d, "--workers", "1")
    return d, rows(d)


def test_every_placement_once_with_its_numbers(reference):
    out, r = reference
    assert len(r) == 9
    assert len({tuple(row[k] for k in sweep.KEY_COLUMNS) for row in r}) == 9
    for row in r:
        assert row["error"] == ""
        assert float(row["z"]) == 0.55 and float(row["yaw"]) == 0.0
        far = float(row["x"]) == 3.0
        if far:  # out of reach: nothing feasible, no plan
            assert row["feasible_states"] == "0" and row["reachable_states"] == "0"
            assert row["goal_reachable"] == "false" and row["plan_cost"] == ""
            assert "nodes.unreachable=" in row["reasons"]
    # The scenario's own placement (x 0.1 is not on the grid; x 0.0, y 0.9 is near it) is
    # reachable, with a plan to the goal.
    near = [row for row in r if float(row["x"]) == 0.0 and float(row["y"]) == 0.9][0]
    assert int(near["reachable_states"]) > 0 and near["goal_reachable"] == "true"
    assert float(near["plan_cost"]) > 0
    # The map and the best placement's result directory.
    with open(os.path.join(out, "sweep.png"), "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert os.path.exists(os.path.join(out, "best", "result.json"))


def test_two_workers_give_the_same_rows(reference):
    with tempfile.TemporaryDirectory() as d:
        run_sweep(d, "--workers", "2")
        assert rows(d) == reference[1]


def test_a_killed_worker_loses_and_repeats_nothing(reference):
    with tempfile.TemporaryDirectory() as d:
        p = run_sweep(d, "--workers", "2", wait=False)
        wait_for_rows(d, 2, p)
        # The worker processes are the sweep's children that run threads (its other child,
        # multiprocessing's resource tracker, runs one); kill one while tasks remain.
        workers = [c for c in psutil.Process(p.pid).children() if c.num_threads() > 2]
        assert len(workers) == 2, [(c.pid, c.num_threads()) for c in workers]
        workers[-1].send_signal(signal.SIGKILL)
        _, stderr = p.communicate(timeout=600)
        assert p.returncode == 0, stderr
        assert rows(d) == reference[1]


def test_a_killed_sweep_resumes_to_the_same_rows(reference):
    with tempfile.TemporaryDirectory() as d:
        p = run_sweep(d, "--workers", "2", wait=False)
        wait_for_rows(d, 3, p)
        os.killpg(p.pid, signal.SIGKILL)  # the sweep and its workers
        p.wait()
        before = rows(d)
        assert 3 <= len(before) < 9
        stderr = run_sweep(d, "--workers", "2", "--resume")
        assert f"{len(before)} done" in stderr
        assert rows(d) == reference[1]


def start_cluster(folder, workers):
    """A dask-scheduler on a free port of 127.0.0.1 and `workers` dask-worker processes of one
    thread, each started as its own command; returns the processes and the address."""
    scheduler_file = os.path.join(folder, "scheduler.json")
    common = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host",
                               "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file",
                               scheduler_file], **common)]
    t0 = time.monotonic()
    address = None
    while address is None:
        assert procs[0].poll() is None, "dask-scheduler exited"
        assert time.monotonic() - t0 < 60, "dask-scheduler wrote no scheduler file in 60 s"
        try:
            with open(scheduler_file) as f:
                address = json.load(f)["address"]
        except (OSError, ValueError, KeyError):
            time.sleep(0.1)
    for i in range(workers):
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
             "--nworkers", "1", "--no-dashboard", "--local-directory",
             os.path.join(folder, f"worker{i}")], **common))
    return procs, address


def test_an_existing_cluster_gives_the_same_rows(reference):
    with tempfile.TemporaryDirectory() as d:
        procs, address = start_cluster(d, 2)
        try:
            out = os.path.join(d, "out")
            run_sweep(out, "--scheduler", address)
            assert rows(out) == reference[1]
            # The cluster's scheduler ran the 9 placements, and the sweep left the cluster running.
            from distributed import Client
            with Client(address, timeout=30) as client:
                counts = client.run_on_scheduler(lambda dask_scheduler: {
                    name: dict(prefix.state_counts)
                    for name, prefix in dask_scheduler.task_prefixes.items()})
            assert counts["placement"].get("memory") == 9, counts  # each computed once
            assert all(p.poll() is None for p in procs)
        finally:
            for p in procs:
                os.killpg(p.pid, signal.SIGTERM)
            for p in procs:
                try:
                    p.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()


def test_a_failed_placement_is_a_row_with_its_error():
    with tempfile.TemporaryDirectory() as d:
        bad = os.path.join(d, "bad.yaml")
        with open(SCENARIO) as f:
            text = f.read()
        text = text.replace("../../", DATA + "/").replace("{face-face(f5,f8)}",
                                                          "{face-face(f0,f0)}")
        with open(bad, "w") as f:
            f.write(text)
        row = sweep.run_placement(bad, {"x": 0.0, "y": 0.9, "z": 0.55, "yaw": 0.0,
                                        "grasp_yaw": 0.0})
        assert row["error"].startswith("invalid_scenario: ")
        assert "goal" in row["error"]
        assert row["feasible_states"] == "" and float(row["seconds"]) >= 0


def test_obstacles_that_carry_b_move_with_it():
    s = cfverify.Scenario.load(SCENARIO)
    table0, b0 = s.obstacle_pose("table"), s.part_b_pose
    X = sweep.b_pose(b0, 0.5, 0.2, 0.6, 0.3)
    s.place_b(X)
    assert abs(sweep.yaw_of(s.part_b_pose[:3, :3]) - 0.3) < 1e-12
    # The table keeps its pose relative to B.
    import numpy as np
    rel0 = np.linalg.inv(b0) @ table0
    rel = np.linalg.inv(s.part_b_pose) @ s.obstacle_pose("table")
    assert np.allclose(rel, rel0, atol=1e-12)


def test_bad_ranges_are_named():
    with pytest.raises(SystemExit) as e:
        sweep.parse_range("0:1", "x")
    assert "--x: expected A:B:N" in str(e.value)
    with pytest.raises(SystemExit):
        sweep.parse_range("0:1:0", "y")
