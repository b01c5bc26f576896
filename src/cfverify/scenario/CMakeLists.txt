# Scenario files (YAML) and the models they describe (docs/scenario.md).
cfverify_add_library(scenario
  SOURCES scenario.cc scenario_models.cc
  PUBLIC_DEPS cfverify::control cfverify::robot cfverify::contact cfverify::geometry
              cfverify::common
  PRIVATE_DEPS yaml-cpp)

cfverify_add_test(cfverify_scenario_test
  SOURCES scenario_test.cc
  DEPS cfverify::scenario)
