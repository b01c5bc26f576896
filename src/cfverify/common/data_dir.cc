#include "cfverify/common/data_dir.h"

#include <cstdlib>

namespace cfverify {

std::filesystem::path RepositoryDataDir() {
  if (const char* env = std::getenv("CFVERIFY_DATA_DIR"); env && *env) return env;
  return CFVERIFY_DATA_DIR;
}

}  // namespace cfverify
