#pragma once

// The repository's data folder (meshes, robots, scenarios), for the tests, the benchmarks and
// the demo.

#include <filesystem>

namespace cfverify {

// $CFVERIFY_DATA_DIR when set and not empty, else the data folder of the source tree this
// binary was built from. Only data_dir.cc knows that folder's path, so that no other file's
// compile command names a machine's path (and a compiler cache can share them between clones).
std::filesystem::path RepositoryDataDir();

}  // namespace cfverify
