"""Tests of the Python module: the same numbers as the command line on the bundled scenarios,
errors with the project's codes, arrays of the right shapes, changes to a scenario that change
the answer as they must, and the GIL released during long calls.

CFVERIFY_BIN (the command line) and CFVERIFY_DATA (the repository's data folder) are set by
CTest; PYTHONPATH points at the built package."""

import json
import os
import subprocess
import tempfile
import threading
import time

import numpy as np
import pytest

import cfverify

BIN = os.environ["CFVERIFY_BIN"]
DATA = os.environ["CFVERIFY_DATA"]
PEG = os.path.join(DATA, "scenarios", "peg_in_hole.yaml")
KUKA = os.path.join(DATA, "robots", "kuka361", "kuka361.urdf")


def cli(*args, check=True):
    p = subprocess.run([BIN, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"cfverify {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    return p


def pose_text(X):
    """A 4 x 4 pose as the command line's "x y z qw qx qy qz"."""
    R = X[:3, :3]
    w = np.sqrt(max(0.0, 1.0 + np.trace(R))) / 2.0
    if w > 1e-3:
        q = [w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
             (R[1, 0] - R[0, 1]) / (4 * w)]
    else:  # a half turn: from the largest diagonal element
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = np.sqrt(max(0.0, 1.0 + R[i, i] - R[j, j] - R[k, k])) * 2.0
        v = [0.0, 0.0, 0.0]
        v[i] = s / 4.0
        v[j] = (R[j, i] + R[i, j]) / s
        v[k] = (R[k, i] + R[i, k]) / s
        q = [(R[k, j] - R[j, k]) / s, *v]
    return " ".join(repr(float(x)) for x in [*X[:3, 3], *q])


@pytest.fixture(scope="module")
def peg():
    return cfverify.Scenario.load(PEG)


@pytest.fixture(scope="module")
def peg_result(peg):
    return peg.verify(threads=2)


# ---- Robot ----

def test_fk_matches_the_command_line(peg):
    robot = peg.robot
    q = np.array([0.3, -0.4, 1.1, 0.2, -0.7, 0.5])
    out = json.loads(cli("fk", "--urdf", KUKA, "--q", " ".join(map(repr, q)), "--json").stdout)
    X = robot.fk(q)
    assert np.allclose(X[:3, 3], out["pose"]["position"], atol=1e-12)
    # The quaternion (w, x, y, z) of the command line is X's rotation.
    w, x, y, z = out["pose"]["quaternion_wxyz"]
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                  [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                  [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
    assert np.allclose(X[:3, :3], R, atol=1e-9)


def test_ik_finds_every_solution_the_command_line_finds(peg):
    robot = peg.robot
    q = np.array([0.3, -0.4, 1.1, 0.2, -0.7, 0.5])
    X = robot.fk(q)
    solutions, status = robot.ik(X, all=True)
    assert status == "solved"
    assert solutions.shape[1] == robot.num_joints == 6
    # The original joint vector is among them; each solution's FK is the pose.
    assert np.abs(solutions - q).max(axis=1).min() < 1e-9
    for s in solutions:
        assert np.allclose(robot.fk(s), X, atol=1e-9)
        assert np.all(s >= robot.lower_limits) and np.all(s <= robot.upper_limits)
    out = json.loads(cli("ik", "--urdf", KUKA, "--pose", pose_text(X), "--all", "--json").stdout)
    theirs = np.array(out["solutions"])
    assert theirs.shape == solutions.shape
    for s in theirs:
        assert np.abs(solutions - s).max(axis=1).min() < 1e-7


def test_jacobian_is_the_derivative_of_fk(peg):
    robot = peg.robot
    q = np.array([0.2, 0.4, 0.9, -0.3, 0.8, 0.1])
    J = robot.jacobian(q)
    assert J.shape == (6, 6)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        Xp, Xm = robot.fk(q + dq), robot.fk(q - dq)
        v = (Xp[:3, 3] - Xm[:3, 3]) / (2 * h)
        dR = (Xp[:3, :3] - Xm[:3, :3]) / (2 * h) @ robot.fk(q)[:3, :3].T
        w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        assert np.allclose(J[:3, i], v, atol=1e-6)
        assert np.allclose(J[3:, i], w, atol=1e-6)


def test_a_pose_out_of_reach_has_no_solution(peg):
    robot = peg.robot
    X = np.eye(4)
    X[:3, 3] = [5.0, 0.0, 0.5]  # 5 m away: beyond the arm's reach
    solutions, status = robot.ik(X)
    assert status == "unreachable"
    assert solutions.shape == (0, 6)


# ---- Contacts ----

def test_contacts_match_the_command_line(peg):
    g = peg.graph()
    part = os.path.join(DATA, "parts", "agh_peg_hole")
    for node in g.nodes[:6]:
        mine = peg.contacts(node["X_BA"])
        assert mine["cf"] == node["cf"]
        theirs = json.loads(cli("contacts", "--a", os.path.join(part, "4gon_peg.stl"),
                                "--scale-a", "0.001", "--b",
                                os.path.join(part, "4gon_box_t5mm.stl"), "--scale-b", "0.001",
                                "--tolerance", repr(mine["tolerance"]), "--pose-a",
                                pose_text(node["X_BA"]), "--json").stdout)
        assert theirs["cf"] == mine["cf"]
        assert len(theirs["ecs"]) == len(mine["ecs"])
        assert theirs["penetrating"] == mine["penetrating"]


def test_contacts_apart_report_the_distance(peg):
    X = np.eye(4)
    X[:3, 3] = [0.0, 0.0, 0.2]  # the peg 20 cm above its block's frame
    c = peg.contacts(X)
    assert c["cf"] == "{}"
    assert c["distance"] > 0.05


# ---- Verification and plan ----

def test_verify_gives_the_command_lines_result(peg_result):
    with tempfile.TemporaryDirectory() as out:
        cli("verify", PEG, "-o", out, "--threads", "2")
        with open(os.path.join(out, "result.json")) as f:
            theirs = json.load(f)
    mine = peg_result.to_json()
    assert mine["counts"] == theirs["counts"]
    assert mine["reasons"] == theirs["reasons"]
    assert mine["reachable"] == theirs["reachable"]
    assert [n["feasible"] for n in mine["nodes"]] == [n["feasible"] for n in theirs["nodes"]]
    assert [a["status"] for a in mine["arcs"]] == [a["status"] for a in theirs["arcs"]]


def test_a_chain_is_a_joint_trajectory(peg, peg_result):
    reachable = peg_result.reachable_nodes
    # Every state of the peg's graph is reachable (docs/verification.md, bundled scenarios).
    assert len(reachable) == peg_result.counts["nodes"] > 0
    chains = [peg_result.chain(i) for i in reachable]
    shapes = {c.shape[1] for c in chains if c is not None and len(c)}
    assert shapes == {6}
    # Each chain moves continuously: no joint jumps by more than a small step between rows.
    for c in chains:
        if c is not None and len(c) > 1:
            assert np.abs(np.diff(c, axis=0)).max() < 0.05


def test_plan_is_a_timed_trajectory(peg, peg_result):
    p = peg.plan(peg_result)
    n = len(p.joint_names)
    assert n == 6
    assert p.q.shape == (len(p.t), n) and p.qd.shape == p.q.shape and p.qdd.shape == p.q.shape
    assert np.all(np.diff(p.t) >= 0) and abs(p.t[-1] - p.duration) < 1e-9
    doc = p.to_json()
    assert doc["format"] == "cfverify.plan/1"
    assert doc["rows"] == len(p.t)  # plan.json counts the rows; trajectory.csv has them
    # Velocities are those of the positions (finite differences of the timed rows).
    dt = np.diff(p.t)
    moving = dt > 1e-4
    fd = np.diff(p.q, axis=0)[moving] / dt[moving, None]
    mid = 0.5 * (p.qd[:-1] + p.qd[1:])[moving]
    assert np.abs(fd - mid).max() < 0.05


def test_b_out_of_reach_leaves_no_feasible_state():
    s = cfverify.Scenario.load(PEG)
    X = s.part_b_pose
    X[:3, 3] += [4.0, 0.0, 0.0]  # 4 m farther: no configuration of the peg is reachable
    s.part_b_pose = X
    s.set_obstacle_pose("table", s.obstacle_pose("table") + np.block(
        [[np.zeros((3, 3)), np.array([[4.0], [0.0], [0.0]])], [np.zeros((1, 4))]]))
    r = s.verify(threads=2, samples=0)
    assert r.counts["feasible_nodes"] == 0
    assert r.to_json()["reasons"]["nodes"] == {"unreachable": r.counts["nodes"]}


def test_verify_does_not_depend_on_the_thread_count():
    s = cfverify.Scenario.load(os.path.join(DATA, "scenarios", "test", "full.yaml"))
    g = s.graph(threads=2)
    one = s.verify(graph=g, threads=1).to_json()
    two = s.verify(graph=g, threads=2).to_json()
    assert one == two


def test_long_calls_release_the_gil(peg):
    """While verify runs in a thread, the interpreter keeps running Python code."""
    g = peg.graph()
    done = threading.Event()

    def run():
        peg.verify(graph=g, threads=1, samples=0)
        done.set()

    t = threading.Thread(target=run)
    t.start()
    ticks = 0
    start = time.monotonic()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.monotonic() - start
    assert elapsed > 0.5  # the verification took a while...
    assert ticks > 0.2 * elapsed / 0.001  # ...and the main thread ran through most of it


# ---- Errors ----

def test_a_bad_scenario_raises_with_the_code_and_message_of_the_command_line():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "bad.yaml")
        with open(PEG) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text.replace("scale: 0.001", "scale: -1", 1).replace(
                "../robots", os.path.join(DATA, "robots")).replace(
                "../parts", os.path.join(DATA, "parts")))
        with pytest.raises(cfverify.Error) as e:
            cfverify.Scenario.load(path)
        assert e.value.code == "invalid_scenario"
        assert "part_a.scale" in str(e.value) and "bad.yaml:" in str(e.value)
        p = cli("verify", path, "-o", os.path.join(d, "out"), check=False)
        assert p.returncode == e.value.exit_code != 0
        assert e.value.message in p.stderr


def test_bad_values_raise_invalid_argument(peg):
    with pytest.raises(cfverify.Error) as e:
        peg.robot.fk(np.zeros(5))
    assert e.value.code == "invalid_argument"
    with pytest.raises(cfverify.Error) as e:
        peg.contacts(np.full((4, 4), np.nan))
    assert e.value.code == "invalid_argument"
    s = cfverify.Scenario.load(PEG)
    with pytest.raises(cfverify.Error) as e:
        s.part_b_pose = 2.0 * np.eye(4)
    assert "rigid transform" in str(e.value)
    with pytest.raises(cfverify.Error) as e:
        s.obstacle_pose("no such obstacle")
    assert e.value.code == "invalid_argument"


def test_help_documents_verify():
    for f in (cfverify.verify, cfverify.Scenario.verify):
        assert "traversal" in f.__doc__ and "threads" in f.__doc__ and "GIL" in f.__doc__


def test_the_module_functions_take_a_path(peg_result):
    r = cfverify.verify(PEG, threads=2)
    assert r.counts == peg_result.counts


def test_brep_matches_the_mesh_command(peg):
    part = os.path.join(DATA, "parts", "agh_peg_hole", "4gon_box_t5mm.stl")
    theirs = json.loads(cli("mesh", "--in", part, "--scale", "0.001", "--json").stdout)
    mine = peg.brep("b")
    assert mine["counts"] == theirs["counts"]
    assert [f["loops"] for f in mine["faces"]] == [f["loops"] for f in theirs["faces"]]
    with pytest.raises(cfverify.Error):
        peg.brep("c")
