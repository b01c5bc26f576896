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

# GCC 12 with ASan reports -Wmaybe-uninitialized inside libstdc++ for this test's std::regex (the
# std::function its automaton holds): a false positive of the instrumented build. The release
# build keeps the warning on for it.
if(CFVERIFY_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU"
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13 AND TARGET cfverify_graph_test)
  set_source_files_properties(graph_dot_test.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
