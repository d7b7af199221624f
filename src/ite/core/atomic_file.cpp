#include "ite/core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <string>

#include "ite/core/error.hpp"

namespace ite {

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw IoError(path.string() + ": " + what + ": " + std::strerror(errno));
}

constexpr std::string_view kTmpInfix = ".tmp.";

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path dir =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::string tmp_name(1, '.');
  tmp_name.append(path.filename().string()).append(kTmpInfix).append(std::to_string(::getpid()));
  const std::filesystem::path tmp = dir / tmp_name;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    fail(path, "cannot create " + tmp.string());
  }
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      ::close(fd);
      ::unlink(tmp.c_str());
      fail(path, "cannot write " + tmp.string());
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    fail(path, "cannot flush " + tmp.string());
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    fail(path, "cannot rename " + tmp.string() + " into place");
  }
  // make the rename itself durable
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::vector<std::string> remove_stale_temporaries(
    const std::filesystem::path& dir, const std::function<bool(std::string_view)>& is_ours) {
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const std::size_t infix = name.rfind(kTmpInfix);
    if (name.size() < 2 || name[0] != '.' || infix == std::string::npos || infix < 2) {
      continue;
    }
    // .NAME.tmp.PID: the PID is all digits
    const std::string_view pid_text = std::string_view(name).substr(infix + kTmpInfix.size());
    long pid = 0;
    const auto [end, error] =
        std::from_chars(pid_text.data(), pid_text.data() + pid_text.size(), pid);
    if (pid_text.empty() || error != std::errc() || end != pid_text.data() + pid_text.size()
        || pid <= 0 || !is_ours(std::string_view(name).substr(1, infix - 1))) {
      continue;
    }
    const bool alive = ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
    if (!alive && entry.is_regular_file(ec) && std::filesystem::remove(entry.path(), ec)) {
      removed.push_back(name);
    }
  }
  return removed;
}

}  // namespace ite
