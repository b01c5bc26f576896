# The graph layer: contact state graphs, their file form and drawings, and their generation
# from seeds (docs/graph.md).
cfverify_add_library(graph
  SOURCES contact_state_graph.cc graph_dot.cc neighbour_rules.cc generation.cc
  PUBLIC_DEPS cfverify::control cfverify::contact cfverify::io cfverify::common
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb)

cfverify_add_test(cfverify_graph_test
  SOURCES contact_state_graph_test.cc graph_dot_test.cc
  DEPS cfverify::graph)

cfverify_add_test(cfverify_generation_test
  SOURCES neighbour_rules_test.cc generation_test.cc
  DEPS cfverify::graph)
