#include "ite/core/file_lock.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "ite/core/error.hpp"

namespace ite {

namespace {

std::string host_name() {
  std::array<char, 256> buf{};
  if (::gethostname(buf.data(), buf.size() - 1) != 0) {
    return "?";
  }
  return buf.data();
}

/// what the holder wrote: "PID HOST"
std::string read_holder(int fd) {
  std::array<char, 512> buf{};
  const ssize_t n = ::pread(fd, buf.data(), buf.size() - 1, 0);
  std::string s = n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : std::string();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
    s.pop_back();
  }
  return s;
}

}  // namespace

FileLock FileLock::acquire(const std::filesystem::path& lock_path, std::string_view what) {
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw IoError(lock_path.string() + ": cannot create the lock file of " + std::string(what)
                  + ": " + std::strerror(errno));
  }
  while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EINTR) {
      continue;
    }
    const int error = errno;
    if (error != EWOULDBLOCK) {
      ::close(fd);
      throw IoError(lock_path.string() + ": cannot lock " + std::string(what) + ": "
                    + std::strerror(error));
    }
    const std::string holder = read_holder(fd);
    ::close(fd);
    const std::size_t space = holder.find(' ');
    const std::string who =
        holder.empty() ? std::string("another process")
        : space == std::string::npos
            ? "process " + holder
            : "process " + holder.substr(0, space) + " on host " + holder.substr(space + 1);
    throw IoError(std::string(what) + " is in use by " + who + " (lock " + lock_path.string()
                  + "); wait for it to end or stop it first");
  }
  // ours: record who holds it (for the message of the next one)
  const std::string me = std::to_string(::getpid()) + " " + host_name() + "\n";
  const bool noted = ::ftruncate(fd, 0) == 0
                     && ::pwrite(fd, me.data(), me.size(), 0) == static_cast<ssize_t>(me.size());
  (void)noted;  // without the note the lock holds all the same; the next message is poorer
  return FileLock(fd);
}

FileLock& FileLock::operator=(FileLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) {
      ::close(fd_);
    }
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

FileLock::~FileLock() {
  if (fd_ >= 0) {
    ::close(fd_);  // releases the flock
  }
}

std::filesystem::path lock_path_of(const std::filesystem::path& file) {
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : ".";
  std::string name(1, '.');
  name.append(file.filename().string()).append(".lock");
  return dir / name;
}

}  // namespace ite
