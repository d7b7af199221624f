#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace ite {

/// An exclusive advisory lock (`flock`) on a lock file, held for the object's life and released
/// by the kernel when the process ends (also on SIGKILL), so a lock is never stale. The file holds
/// the holder's PID and host, for the message another process gets; it is left in place.
class FileLock {
 public:
  FileLock() = default;

  /// Takes the lock without waiting.
  /// @param lock_path the lock file (created when missing; its directory must exist)
  /// @param what what the lock protects, for the message (e.g. "the run folder runs/a")
  /// @throws ite::IoError "WHAT is in use by process PID on HOST (...)" when another process
  ///         holds the lock, or naming the path when the file cannot be created or locked
  [[nodiscard]] static FileLock acquire(const std::filesystem::path& lock_path,
                                        std::string_view what);

  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  FileLock(FileLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

  FileLock& operator=(FileLock&& other) noexcept;
  ~FileLock();

  /// whether this object holds a lock
  [[nodiscard]] bool held() const { return fd_ >= 0; }

 private:
  explicit FileLock(int fd) : fd_(fd) {}

  int fd_{-1};
};

/// The lock file of a file that is replaced atomically (so cannot be locked itself):
/// DIR/.NAME.lock for DIR/NAME.
[[nodiscard]] std::filesystem::path lock_path_of(const std::filesystem::path& file);

}  // namespace ite
