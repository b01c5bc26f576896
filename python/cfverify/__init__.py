"""cfverify: which contact states between a part A held by a manipulator and a fixed part B are
reachable, and which transitions the manipulator can perform.

    import cfverify
    s = cfverify.Scenario.load("data/scenarios/peg_in_hole.yaml")
    result = s.verify(threads=2)
    print(result.counts["feasible_arcs"], "feasible arcs")
    plan = s.plan(result)          # plan.t (N,), plan.q (N, n): the timed joint trajectory

Poses are 4 x 4 NumPy arrays (metres), joint vectors NumPy arrays (radians, metres). Errors are
raised as cfverify.Error, whose `code` is the project's error code (docs/errors.md) and whose
`exit_code` is the command line's exit code for it. docs/python.md has the whole interface.
"""

from ._cfverify import Error, Graph, Plan, Robot, Scenario, VerifyResult

__all__ = ["Error", "Graph", "Plan", "Robot", "Scenario", "VerifyResult", "load_scenario",
           "generate", "verify", "plan"]


def load_scenario(path):
    """Reads a scenario file (docs/scenario.md) into a Scenario, which can be changed before
    use (part_b_pose, place_b, grasp, set_obstacle_pose, remove_obstacle)."""
    return Scenario.load(path)


def _scenario(scenario):
    return scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)


def generate(scenario, threads=0, seed=None, auto_seeds=None):
    """The contact state graph of a scenario's parts (a Scenario or a scenario file's path),
    generated from its seeds (and auto_seeds sampled ones) on `threads` threads (0: every core);
    the same graph whatever the thread count. Returns a Graph (nodes, arcs, to_json())."""
    return _scenario(scenario).generate(threads=threads, seed=seed, auto_seeds=auto_seeds)


def verify(scenario, graph=None, threads=0, mode=None, seed=None, samples=None):
    """Verifies a scenario (a Scenario or a scenario file's path) as `cfverify verify` does.

    graph:   a Graph (default: the scenario's graph file, or one generated from its seeds)
    threads: worker threads (0: every core); the result does not depend on it
    mode:    "traversal" (the paper's Feasibility-Check from the start state) or "parallel"
             (every arc between feasible states, then the reachable subgraph); default: the
             scenario's verify.mode
    seed, samples: override the scenario's verify.seed and verify.samples

    Returns a VerifyResult: counts, feasible_nodes, reachable_nodes, chain(node_id) (the joint
    motion that reaches a state, an (N, n) NumPy array), write(out_dir), to_json() (result.json
    as a dict). Raises cfverify.Error with the project's error code on bad input. Releases the
    GIL while it runs."""
    return _scenario(scenario).verify(graph=graph, threads=threads, mode=mode, seed=seed,
                                      samples=samples)


def plan(scenario, result):
    """The assembly plan from the scenario's home posture to its goal (its plan section) through
    a verification's result: a Plan with t (N,), q, qd, qdd (N, n), cost and to_json()
    (plan.json). Raises cfverify.Error (code "no_plan") when the goal cannot be reached."""
    return _scenario(scenario).plan(result)
