#include "cfverify/common/read_file.h"

#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cfverify/common/error.h"
#include "cfverify/common/testing.h"

namespace cfverify {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::filesystem::path Write(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(ReadFileWithLimit, ReadsTheWholeFileAtTheLimit) {
  const auto path = Write("cfverify_read_file_test_a.txt", std::string(100, 'x') + "\n");
  EXPECT_EQ(ReadFileWithLimit(path, "test file", 101).size(), 101u);
  std::filesystem::remove(path);
}

TEST(ReadFileWithLimit, OneByteOverTheLimitIsRefusedNamingTheLimit) {
  const auto path = Write("cfverify_read_file_test_b.txt", std::string(2 * kMiB + 1, 'x'));
  EXPECT_CFV_ERROR(ReadFileWithLimit(path, "scenario file", 2 * kMiB), ErrorCode::kLimitExceeded,
                   AllOf(HasSubstr("cfverify_read_file_test_b.txt: the scenario file is 2 MiB"),
                         HasSubstr("over the limit of 2 MiB")));
  std::filesystem::remove(path);
}

TEST(ReadFileWithLimit, MissingFileAndFolderAreNotFound) {
  EXPECT_CFV_ERROR(ReadFileWithLimit("/no/such/file.yaml", "scenario file", kMiB),
                   ErrorCode::kFileNotFound, HasSubstr("no such scenario file"));
  EXPECT_CFV_ERROR(ReadFileWithLimit(std::filesystem::temp_directory_path(), "graph file", kMiB),
                   ErrorCode::kFileNotFound, HasSubstr("is a folder, not a graph file"));
}

}  // namespace
}  // namespace cfverify
