#include "cfverify/io/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cfverify/common/error.h"
#include "cfverify/common/format.h"

namespace cfverify::io {

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::string tmpl = (dir / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = mkstemp(tmpl.data());
  if (fd < 0) {
    throw Error(ErrorCode::kIoError, StrCat(path.string(), ": cannot create a file in ",
                                            dir.string(), ": ", std::strerror(errno)));
  }
  auto fail = [&](const char* what) {
    const int err = errno;
    ::close(fd);
    std::remove(tmpl.c_str());
    throw Error(ErrorCode::kIoError, StrCat(path.string(), ": ", what, ": ", std::strerror(err)));
  };
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync failed");
  if (::fchmod(fd, 0644) != 0) fail("chmod failed");
  if (::close(fd) != 0) {
    std::remove(tmpl.c_str());
    throw Error(ErrorCode::kIoError, StrCat(path.string(), ": close failed"));
  }
  if (std::rename(tmpl.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmpl.c_str());
    throw Error(ErrorCode::kIoError,
                StrCat(path.string(), ": rename failed: ", std::strerror(err)));
  }
}

}  // namespace cfverify::io
