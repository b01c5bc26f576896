#include "cfverify/io/atomic_file.h"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "cfverify/common/error.h"

namespace cfverify::io {
namespace {

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(WriteFileAtomically, ReplacesContentAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "cfverify_atomic_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WriteFileAtomically(dir / "out.json", "first");
  WriteFileAtomically(dir / "out.json", "second");
  EXPECT_EQ(Read(dir / "out.json"), "second");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomically, MissingFolderIsAnIoErrorNamingThePath) {
  try {
    WriteFileAtomically("/nonexistent-folder-cfverify/out.json", "x");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIoError);
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder-cfverify/out.json"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace cfverify::io
