cfverify_add_library(common
  SOURCES error.cc parse.cc pose.cc read_file.cc
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)

# The repository's data folder (common/data_dir.h): the one file compiled with its path.
add_library(cfverify_data_dir STATIC data_dir.cc)
add_library(cfverify::data_dir ALIAS cfverify_data_dir)
target_include_directories(cfverify_data_dir PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(cfverify_data_dir PRIVATE CFVERIFY_DATA_DIR="${CFVERIFY_DATA_DIR}")

cfverify_add_test(cfverify_common_test
  SOURCES pose_test.cc read_file_test.cc
  DEPS cfverify::common)

# Replaces malloc to count allocations: only for the no-allocation test executables, as an
# object library so that its malloc is always linked in (common/malloc_counter.h).
# With it, a self-test that the counter sees allocations in that executable.
if(CFVERIFY_BUILD_TESTS)
  add_library(cfverify_malloc_counter OBJECT malloc_counter.cc malloc_counter_selftest.cc)
  target_include_directories(cfverify_malloc_counter PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(cfverify_malloc_counter PRIVATE GTest::gtest)
endif()
