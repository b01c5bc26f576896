cfverify_add_library(common
  SOURCES error.cc parse.cc pose.cc read_file.cc
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)

cfverify_add_test(cfverify_common_test
  SOURCES pose_test.cc read_file_test.cc
  DEPS cfverify::common)

# Replaces malloc to count allocations: only for the no-allocation test executables, as an
# object library so that its malloc is always linked in (common/malloc_counter.h).
add_library(cfverify_malloc_counter OBJECT malloc_counter.cc)
target_include_directories(cfverify_malloc_counter PUBLIC ${PROJECT_SOURCE_DIR}/src)
