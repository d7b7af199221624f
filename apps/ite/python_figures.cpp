#include "apps/ite/python_figures.hpp"

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fmt/core.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ite/core/error.hpp"

namespace ite::app {

std::string python_interpreter() {
  if (const char* env = std::getenv("ITE_PYTHON"); env != nullptr && *env != '\0') {
    return env;
  }
  if (std::filesystem::exists("/usr/bin/python3")) {
    return "/usr/bin/python3";
  }
  return "python3";
}

std::string python_dir() {
  if (const char* env = std::getenv("ITE_PYTHON_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return ITE_SOURCE_PYTHON_DIR;
}

void run_figure_script(const std::string& script, const std::vector<std::string>& args) {
  const std::filesystem::path path = std::filesystem::path(python_dir()) / "ite_plot" / script;
  if (!std::filesystem::is_regular_file(path)) {
    throw IoError(fmt::format("figure script {} not found (set ITE_PYTHON_DIR to the folder that "
                              "holds ite_plot/)",
                              path.string()));
  }
  const std::string python = python_interpreter();
  std::vector<std::string> argv_s{python, path.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(argv_s.size() + 1);
  for (std::string& a : argv_s) {
    argv.push_back(a.data());
  }
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    throw IoError(fmt::format("cannot start {} for {}: fork failed", python, path.string()));
  }
  if (pid == 0) {
    execvp(argv[0], argv.data());
    fmt::print(stderr, "error: cannot run {} (install python3 and python3-matplotlib: "
               "scripts/install_deps.sh)\n", python);
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      throw IoError(fmt::format("waiting for {} {} failed", python, path.string()));
    }
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    throw IoError(fmt::format("figure script {} failed (exit code {}; its message is above)",
                              path.string(), code));
  }
}

}  // namespace ite::app
