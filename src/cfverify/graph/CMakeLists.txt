# The graph layer (docs/graph.md), two libraries so that a program that only reads, validates
# or draws graphs links no controller or robot:
# - graph: contact state graphs, their file form, validation and drawings;
# - generation: the neighbour rules and the generation of a graph from seeds (the free-A
#   controller's relaxations).
cfverify_add_library(graph
  SOURCES contact_state_graph.cc graph_dot.cc
  PUBLIC_DEPS cfverify::contact cfverify::io cfverify::common nlohmann_json::nlohmann_json)

cfverify_add_library(generation
  SOURCES neighbour_rules.cc generation.cc
  PUBLIC_DEPS cfverify::graph cfverify::control cfverify::contact cfverify::common
  PRIVATE_DEPS TBB::tbb)

cfverify_add_test(cfverify_graph_test
  SOURCES contact_state_graph_test.cc graph_dot_test.cc
  DEPS cfverify::graph)

cfverify_add_test(cfverify_generation_test
  SOURCES neighbour_rules_test.cc generation_test.cc
  DEPS cfverify::generation)

# GCC 12 with ASan reports -Wmaybe-uninitialized inside libstdc++ for this test's std::regex (the
# std::function its automaton holds): a false positive of the instrumented build. The release
# build keeps the warning on for it.
if(CFVERIFY_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13 AND TARGET cfverify_graph_test)
  set_source_files_properties(graph_dot_test.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
