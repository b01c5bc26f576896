#pragma once

// Test helpers shared by the layers' GoogleTest suites (tests only).

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"

// Runs `statement` and expects a cfverify::Error with `error_code` whose message matches the
// gMock `matcher`.
#define EXPECT_CFV_ERROR(statement, error_code, matcher)             \
  do {                                                               \
    try {                                                            \
      statement;                                                     \
      ADD_FAILURE() << "expected cfverify::Error from: " #statement; \
    } catch (const ::cfverify::Error& e) {                           \
      EXPECT_EQ(e.code(), error_code) << e.what();                   \
      EXPECT_THAT(std::string(e.what()), matcher);                   \
    }                                                                \
  } while (0)

namespace cfverify::testing {

// A fresh empty folder under the system's temporary folder, named `prefix-XXXXXX`, removed with
// everything in it when the object goes.
class TempFolder {
 public:
  explicit TempFolder(const std::string& prefix = "cfverify-test") {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace cfverify::testing
