#pragma once

// Reading a whole input file, with a size limit (docs/reliability.md, "Limits").
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace cfverify {

// Default size limits of the inputs read whole. Each loader takes its limit as a parameter
// defaulting to these; hitting one is Error(kLimitExceeded), never a silent truncation.
inline constexpr std::uintmax_t kMiB = std::uintmax_t{1} << 20;
inline constexpr std::uintmax_t kDefaultMaxScenarioBytes = 16 * kMiB;
inline constexpr std::uintmax_t kDefaultMaxUrdfBytes = 64 * kMiB;
inline constexpr std::uintmax_t kDefaultMaxGraphBytes = 1024 * kMiB;
inline constexpr std::uintmax_t kDefaultMaxMeshBytes = 1024 * kMiB;

// The bytes of `path`. `what` names the file's role in messages ("scenario file"). Throws
// Error(kFileNotFound) when it is missing, a folder or unreadable, and Error(kLimitExceeded)
// when it is larger than max_bytes: "big.yaml: the scenario file is 20.1 MiB, over the limit
// of 16 MiB".
std::string ReadFileWithLimit(const std::filesystem::path& path, std::string_view what,
                              std::uintmax_t max_bytes);

// Throws Error(kLimitExceeded) when the file is larger than max_bytes (a missing file passes:
// the reader reports it).
void CheckFileSize(const std::filesystem::path& path, std::string_view what,
                   std::uintmax_t max_bytes);

}  // namespace cfverify
