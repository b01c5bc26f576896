# The planning layer: from the verified graph to an executable assembly plan (docs/plan.md):
# the cheapest chain to the goal, the approach planned with OMPL, the time parameterization,
# what the controller does on each segment, and the plan's output files.
cfverify_add_library(plan
  SOURCES time_parameterization.cc approach.cc plan.cc plan_output.cc
  PUBLIC_DEPS cfverify::verify cfverify::graph cfverify::scenario cfverify::control cfverify::robot
              cfverify::contact cfverify::io cfverify::common
  PRIVATE_DEPS cfverify_ompl)

cfverify_add_test(cfverify_time_parameterization_test
  SOURCES time_parameterization_test.cc
  DEPS cfverify::plan)

# cfverify_ompl: the determinism test disturbs OMPL's global random seed sequence.
cfverify_add_test(cfverify_approach_test
  SOURCES approach_test.cc
  DEPS cfverify::plan cfverify_ompl)

# The bundled peg planned, written, read back and replayed; the plan's errors. One process per
# group, so that each scenario is verified once for all its cases.
cfverify_add_test(cfverify_plan_test
  GROUPS "peg=PlanPeg.*" "corner=PlanCorner.*"
  SOURCES plan_test.cc
  DEPS cfverify::plan)
