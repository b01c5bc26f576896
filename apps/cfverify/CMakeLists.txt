add_executable(cfverify main.cc part_spec.cc cmd_mesh.cc cmd_contacts.cc cmd_demo.cc cmd_robot.cc
                        cmd_graph.cc cmd_generate.cc cmd_verify.cc cmd_plan.cc
                        viewer_output.cc)
target_link_libraries(cfverify PRIVATE cfverify::viewer cfverify::plan cfverify::verify cfverify::generation cfverify::graph cfverify::scenario
                                       cfverify::control cfverify::robot cfverify::contact cfverify::io cfverify::geometry cfverify::common
                                       CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(cfverify PRIVATE cfverify::data_dir)
set_target_properties(cfverify PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(CFVERIFY_BUILD_TESTS)
  # The command line is tested end to end: exit codes, JSON documents, messages.
  set(cli_test_quick "")
  if(CFVERIFY_SANITIZE)
    set(cli_test_quick --quick)  # the repeated whole verifications run in the release suite
  endif()
  add_test(NAME cli_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:cfverify>
                   ${CFVERIFY_DATA_DIR} ${cli_test_quick})
  # Checkpoints: a run killed midway (SIGKILL, SIGTERM, SIGINT) and resumed gives the same files.
  add_test(NAME resume_test
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh $<TARGET_FILE:cfverify>
                   ${CFVERIFY_DATA_DIR})
endif()
