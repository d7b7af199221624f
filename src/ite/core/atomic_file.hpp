#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace ite {

/// Writes `content` to `path` atomically: into a temporary file in the same directory, flushed
/// to disk (fsync), then renamed over `path`. A reader sees the old file or the new one, never
/// a partial one, whatever happens during the write.
/// @throws ite::IoError naming the path and the system's reason
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Removes the temporaries `write_file_atomically` left in `dir` when its process was killed
/// (SIGKILL, a power cut): files `.NAME.tmp.PID` with `is_ours(NAME)` whose PID is not a live
/// process of this host. Files of other names, and of live processes, are left alone.
/// @returns the names of the removed files
[[nodiscard]] std::vector<std::string> remove_stale_temporaries(
    const std::filesystem::path& dir, const std::function<bool(std::string_view)>& is_ours);

}  // namespace ite
