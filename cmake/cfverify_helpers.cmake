# cfverify_add_library(NAME SOURCES ... DEPS ...): one library per layer, with an ALIAS
# cfverify::NAME, the name it is also installed and exported under (find_package(cfverify)).
# Headers are included as "cfverify/<layer>/<file>.h" from src/ (include/ once installed).
function(cfverify_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(cfverify_${name} STATIC ${ARG_SOURCES})
  add_library(cfverify::${name} ALIAS cfverify_${name})
  target_include_directories(cfverify_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                     $<INSTALL_INTERFACE:include>)
  target_link_libraries(cfverify_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(cfverify_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${name})
  set_property(GLOBAL APPEND PROPERTY CFVERIFY_LIBRARIES cfverify_${name})
endfunction()

# cfverify_add_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with CTest.
# Tests find the repository's data through cfverify::RepositoryDataDir() (common/data_dir.h).
# GROUPS name=FILTER ...: one ctest test per group, name_<name>, running the cases its gtest
# FILTER selects in one process (for cases that share an expensive computation), instead of one
# test per case.
function(cfverify_add_test name)
  if(NOT CFVERIFY_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;GROUPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} cfverify::data_dir GTest::gtest GTest::gmock
                                        GTest::gtest_main)
  if(ARG_GROUPS)
    foreach(group ${ARG_GROUPS})
      string(REPLACE "=" ";" parts "${group}")
      list(GET parts 0 group_name)
      list(GET parts 1 group_filter)
      add_test(NAME ${name}_${group_name} COMMAND ${name} --gtest_filter=${group_filter})
      set_tests_properties(${name}_${group_name} PROPERTIES ENVIRONMENT
                           "CFVERIFY_DATA_DIR=${CFVERIFY_DATA_DIR}")
    endforeach()
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT
                         "CFVERIFY_DATA_DIR=${CFVERIFY_DATA_DIR}")
  endif()
endfunction()
