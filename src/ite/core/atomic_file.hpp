#pragma once

#include <filesystem>
#include <string_view>

namespace ite {

/// Writes `content` to `path` atomically: into a temporary file in the same directory, flushed
/// to disk (fsync), then renamed over `path`. A reader sees the old file or the new one, never
/// a partial one, whatever happens during the write.
/// @throws ite::IoError naming the path and the system's reason
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace ite
