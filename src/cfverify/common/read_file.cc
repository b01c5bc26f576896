#include "cfverify/common/read_file.h"

#include <fstream>
#include <sstream>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify {
namespace {

std::string MiB(std::uintmax_t bytes) {
  std::ostringstream out;
  out.precision(3);
  out << static_cast<double>(bytes) / static_cast<double>(kMiB) << " MiB";
  return out.str();
}

}  // namespace

void CheckFileSize(const std::filesystem::path& path, std::string_view what,
                   std::uintmax_t max_bytes) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes) {
    throw Error(ErrorCode::kLimitExceeded, StrCat(path.string(), ": the ", what, " is ", MiB(size),
                                                  ", over the limit of ", MiB(max_bytes)));
  }
}

std::string ReadFileWithLimit(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(ErrorCode::kFileNotFound, StrCat(path.string(), ": no such ", what));
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(ErrorCode::kFileNotFound, StrCat(path.string(), ": is a folder, not a ", what));
  }
  CheckFileSize(path, what, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw Error(ErrorCode::kFileNotFound,
                StrCat(path.string(), ": the ", what, " cannot be opened for reading"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace cfverify
