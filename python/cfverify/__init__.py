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

__all__ = ["Error", "Graph", "Plan", "Robot", "Scenario", "VerifyResult"]
