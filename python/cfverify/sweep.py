"""Placement sweeps on Dask distributed (docs/python.md, "Sweeps").

    python3 -m cfverify.sweep SCENARIO --x A:B:N --y A:B:N [--z A:B:N] [--yaw A:B:N]
        [--grasp-yaw A:B:N] -o OUTDIR [--workers N] [--scheduler tcp://HOST:PORT] [--resume]

Every combination of the grids is one task: the scenario with B placed at (x, y, z, yaw) in
the robot's base frame (absolute; a grid not given keeps the scenario's value) and the grasp
turned by grasp_yaw about the tool's z axis, verified (and planned, when the scenario has a
plan section). Obstacles with `moves_with_b: true` move rigidly with B. Rows stream into
OUTDIR/sweep.csv as tasks finish, each flushed to disk before the next is written, so a killed
sweep loses no finished placement; --resume skips the placements already there. A placement
that fails is a row with its error. At the end OUTDIR/sweep.png maps the reachable states and
the goal over the swept plane, the best placement marked, and OUTDIR/best/ holds the best
placement's result directory.
"""

import argparse
import csv
import io
import math
import os
import sys
import time

import numpy as np

COLUMNS = ["x", "y", "z", "yaw", "grasp_yaw", "feasible_states", "reachable_states",
           "goal_reachable", "plan_cost", "reasons", "seconds", "error"]
KEY_COLUMNS = ["x", "y", "z", "yaw", "grasp_yaw"]


# ---- Placements ----

def parse_range(text, name):
    """'A:B:N' -> N values from A to B (N = 1: A alone)."""
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise SystemExit(f"cfverify.sweep: --{name}: expected A:B:N (numbers, N an integer >= 1), "
                         f"got '{text}'")
    if n < 1 or not (math.isfinite(a) and math.isfinite(b)):
        raise SystemExit(f"cfverify.sweep: --{name}: expected finite A, B and N >= 1, got '{text}'")
    return [a] if n == 1 else [float(v) for v in np.linspace(a, b, n)]


def yaw_of(R):
    return math.atan2(R[1, 0], R[0, 0])


def rot_z(angle):
    c, s = math.cos(angle), math.sin(angle)
    R = np.eye(4)
    R[:2, :2] = [[c, -s], [s, c]]
    return R


def placement_key(p):
    """A placement's identity in sweep.csv: its key columns as written."""
    return tuple(fmt(p[k]) for k in KEY_COLUMNS)


def fmt(v):
    return repr(float(v))


def b_pose(X0, x, y, z, yaw):
    """B at (x, y, z) with its yaw about the base's z axis set to `yaw` (its tilt kept)."""
    X = rot_z(yaw - yaw_of(X0[:3, :3])) @ X0
    X[:3, 3] = [x, y, z]
    return X


# ---- One task (runs on a worker) ----

def run_placement(scenario_path, placement):
    """Verifies (and plans) one placement; returns its row. Never raises: an error is a row."""
    import cfverify  # on the worker

    t0 = time.monotonic()
    row = {k: fmt(placement[k]) for k in KEY_COLUMNS}
    try:
        s = cfverify.Scenario.load(scenario_path)
        s.place_b(b_pose(s.part_b_pose, placement["x"], placement["y"], placement["z"],
                         placement["yaw"]))
        if placement["grasp_yaw"] != 0.0:
            s.grasp = rot_z(placement["grasp_yaw"]) @ s.grasp
        result = s.verify(threads=1)
        doc = result.to_json()
        row["feasible_states"] = doc["counts"]["feasible_nodes"]
        row["reachable_states"] = doc["counts"]["reachable_nodes"]
        reasons = [f"nodes.{k}={v}" for k, v in sorted(doc["reasons"]["nodes"].items())]
        reasons += [f"arcs.{k}={v}" for k, v in sorted(doc["reasons"]["arcs"].items())]
        row["reasons"] = ";".join(reasons)
        row["goal_reachable"] = ""
        row["plan_cost"] = ""
        if s.has_plan:
            try:
                plan = s.plan(result)
                row["goal_reachable"] = "true"
                row["plan_cost"] = fmt(plan.cost)
            except cfverify.Error as e:
                if e.code != "no_plan":
                    raise
                row["goal_reachable"] = "false"
        row["error"] = ""
    except Exception as e:  # a failed placement is a row with its error
        code = getattr(e, "code", type(e).__name__)
        row.update({k: "" for k in COLUMNS if k not in KEY_COLUMNS})  # no partial results
        row["error"] = f"{code}: {e}".replace("\n", " ")
    row["seconds"] = f"{time.monotonic() - t0:.3f}"
    return row


# ---- sweep.csv ----

def read_done(path):
    """The rows already in sweep.csv, by placement key. A last line cut short by a kill (no
    newline at its end) is removed from the file."""
    if not os.path.exists(path):
        return {}
    with open(path, "rb") as f:
        data = f.read()
    if data and not data.endswith(b"\n"):
        data = data[: data.rfind(b"\n") + 1]
        with open(path, "r+b") as f:
            f.truncate(len(data))
    rows = list(csv.DictReader(io.StringIO(data.decode())))
    return {placement_key({k: float(r[k]) for k in KEY_COLUMNS}): r for r in rows}


class RowWriter:
    """Appends rows to sweep.csv, each flushed and synced before the call returns."""

    def __init__(self, path):
        new = not os.path.exists(path) or os.path.getsize(path) == 0
        self.file = open(path, "a", newline="")
        self.writer = csv.DictWriter(self.file, fieldnames=COLUMNS, lineterminator="\n")
        if new:
            self.writer.writeheader()
            self.sync()

    def write(self, row):
        self.writer.writerow(row)
        self.sync()

    def sync(self):
        self.file.flush()
        os.fsync(self.file.fileno())

    def close(self):
        self.file.close()


# ---- The map and the best placement ----

def best_row(rows):
    """Goal reachable first, then the lowest plan cost, then the most reachable states."""
    ok = [r for r in rows if not r["error"]]
    if not ok:
        return None

    def score(r):
        goal = r["goal_reachable"] == "true"
        cost = float(r["plan_cost"]) if r["plan_cost"] else math.inf
        return (not goal, cost, -int(r["reachable_states"]), placement_key(
            {k: float(r[k]) for k in KEY_COLUMNS}))

    return min(ok, key=score)


def draw_map(rows, best, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if not r["error"]]
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    if ok:
        x = np.array([float(r["x"]) for r in ok])
        y = np.array([float(r["y"]) for r in ok])
        reach = np.array([int(r["reachable_states"]) for r in ok])
        sc = ax.scatter(x, y, c=reach, cmap="viridis", s=120, marker="s", edgecolors="none")
        fig.colorbar(sc, ax=ax, label="reachable states (best over z, yaw, grasp)")
        goal = np.array([r["goal_reachable"] == "true" for r in ok])
        if goal.any():
            ax.scatter(x[goal], y[goal], facecolors="none", edgecolors="white", s=160,
                       linewidths=1.5, label="goal reachable")
    failed = [r for r in rows if r["error"]]
    if failed:
        ax.scatter([float(r["x"]) for r in failed], [float(r["y"]) for r in failed], marker="x",
                   c="red", label="error")
    if best is not None:
        ax.scatter([float(best["x"])], [float(best["y"])], marker="*", s=320, c="orange",
                   edgecolors="black", label="best placement")
    ax.set_xlabel("x of B in the robot's base frame (m)")
    ax.set_ylabel("y of B (m)")
    ax.set_title("placement sweep")
    ax.set_aspect("equal", adjustable="datalim")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    tmp = path + ".tmp"
    fig.savefig(tmp, format="png", dpi=100)
    plt.close(fig)
    os.replace(tmp, path)


def write_best(scenario_path, best, out_dir):
    import cfverify

    s = cfverify.Scenario.load(scenario_path)
    s.place_b(b_pose(s.part_b_pose, float(best["x"]), float(best["y"]), float(best["z"]),
                     float(best["yaw"])))
    if float(best["grasp_yaw"]) != 0.0:
        s.grasp = rot_z(float(best["grasp_yaw"])) @ s.grasp
    s.verify(threads=0).write(out_dir)


# ---- Main ----

def placements(scenario_path, args):
    import cfverify

    X0 = cfverify.Scenario.load(scenario_path).part_b_pose
    grid = {
        "x": parse_range(args.x, "x"), "y": parse_range(args.y, "y"),
        "z": parse_range(args.z, "z") if args.z else [float(X0[2, 3])],
        "yaw": parse_range(args.yaw, "yaw") if args.yaw else [yaw_of(X0[:3, :3])],
        "grasp_yaw": parse_range(args.grasp_yaw, "grasp-yaw") if args.grasp_yaw else [0.0],
    }
    out = []
    for x in grid["x"]:
        for y in grid["y"]:
            for z in grid["z"]:
                for yaw in grid["yaw"]:
                    for g in grid["grasp_yaw"]:
                        out.append({"x": x, "y": y, "z": z, "yaw": yaw, "grasp_yaw": g})
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m cfverify.sweep",
                                 description="Verify a scenario for every placement of B on a "
                                             "grid, on a Dask cluster (docs/python.md).")
    ap.add_argument("scenario")
    ap.add_argument("--x", required=True, help="A:B:N, B's x in the base frame (m)")
    ap.add_argument("--y", required=True, help="A:B:N (m)")
    ap.add_argument("--z", help="A:B:N (m); default: the scenario's")
    ap.add_argument("--yaw", help="A:B:N (rad) about the base's z axis; default: the scenario's")
    ap.add_argument("--grasp-yaw", help="A:B:N (rad): the grasp turned about the tool's z axis")
    ap.add_argument("-o", "--output", required=True, help="output folder")
    ap.add_argument("--workers", type=int, default=0,
                    help="local worker processes (default: one per core)")
    ap.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://HOST:PORT)")
    ap.add_argument("--resume", action="store_true",
                    help="keep the rows of OUTDIR/sweep.csv and run only the missing placements")
    args = ap.parse_args(argv)

    import cfverify

    scenario_path = os.path.abspath(args.scenario)
    try:
        todo = placements(scenario_path, args)
    except cfverify.Error as e:
        print(f"cfverify.sweep: {e}", file=sys.stderr)
        return e.exit_code
    os.makedirs(args.output, exist_ok=True)
    csv_path = os.path.join(args.output, "sweep.csv")
    if not args.resume and os.path.exists(csv_path):
        os.remove(csv_path)
    done = read_done(csv_path)
    missing = [p for p in todo if placement_key(p) not in done]
    print(f"cfverify.sweep: {len(todo)} placements, {len(todo) - len(missing)} done, "
          f"{len(missing)} to run", file=sys.stderr)

    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        workers = args.workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    writer = RowWriter(csv_path)
    try:
        futures = [client.submit(run_placement, scenario_path, p, key=f"placement-{i}-" +
                                 "-".join(placement_key(p)), pure=False)
                   for i, p in enumerate(missing)]
        finished = 0
        for future in as_completed(futures):
            writer.write(future.result())
            finished += 1
            print(f"cfverify.sweep: {finished}/{len(missing)}", file=sys.stderr)
    finally:
        writer.close()
        client.close()
        if cluster is not None:
            cluster.close()

    rows = list(read_done(csv_path).values())
    best = best_row(rows)
    draw_map(rows, best, os.path.join(args.output, "sweep.png"))
    if best is not None:
        write_best(scenario_path, best, os.path.join(args.output, "best"))
        print(f"cfverify.sweep: best placement x={best['x']} y={best['y']} z={best['z']} "
              f"yaw={best['yaw']} grasp_yaw={best['grasp_yaw']}: {best['reachable_states']} "
              f"reachable states, goal reachable: {best['goal_reachable'] or 'no goal'}",
              file=sys.stderr)
    print(f"cfverify.sweep: wrote {csv_path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
