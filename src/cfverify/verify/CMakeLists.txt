# The verification layer: node check, arc check, Feasibility-Check traversal and the parallel
# run, and the result directory (docs/verification.md).
cfverify_add_library(verify
  SOURCES verify.cc reachability.cc result_dir.cc checkpoint.cc scenario_problem.cc
  PUBLIC_DEPS cfverify::generation cfverify::graph cfverify::scenario cfverify::control cfverify::robot
              cfverify::contact cfverify::io cfverify::common
  PRIVATE_DEPS TBB::tbb)

cfverify_add_test(cfverify_verify_test
  SOURCES verify_test.cc
  DEPS cfverify::verify)

cfverify_add_test(cfverify_checkpoint_test
  SOURCES checkpoint_test.cc
  DEPS cfverify::verify)

# The bundled scenarios of the demo: their witness CSVs and chains, read back, replay. One
# process per scenario, so that each is verified once for all its cases.
cfverify_add_test(cfverify_bundled_scenarios_test
  GROUPS "peg=BundledPeg.*:*BundledScenario.*/0" "corner=BundledCorner.*:*BundledScenario.*/1"
         "ur5e=*BundledScenario.*/2:*BundledArm.*/0" "panda=*BundledScenario.*/3:*BundledArm.*/1:BundledPanda.*"
         "panda_nodes=PandaNodes.*" "relaxation_arcs=RelaxationArcs.*"
         "tolerance_edge=ToleranceEdge.*"
  SOURCES bundled_scenarios_test.cc panda_nodes_test.cc relaxation_arcs_test.cc tolerance_edge_test.cc
  DEPS cfverify::verify fcl)
