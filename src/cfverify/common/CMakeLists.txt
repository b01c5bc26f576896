cfverify_add_library(common
  SOURCES error.cc parse.cc pose.cc
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)

cfverify_add_test(cfverify_common_test
  SOURCES pose_test.cc
  DEPS cfverify::common)
