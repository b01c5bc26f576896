#pragma once

#include <filesystem>
#include <string_view>

namespace cfverify::io {

// Writes `content` to `path` atomically: into a temporary file in the same folder, flushed,
// then renamed over `path`. A reader sees the old file or the new one, never half of one; a
// failed write leaves no temporary behind. Throws Error(kIoError) naming the path.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

}  // namespace cfverify::io
