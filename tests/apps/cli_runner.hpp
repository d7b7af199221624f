#pragma once
// Runs the `ite` CLI for the end-to-end tests: exit code, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace ite::test {

struct CliRun {
  int exit_code{-1};  ///< -1 when the process did not exit normally (a crash)
  std::string out;
  std::string err;
};

/// Runs `[prefix] ite args` through the shell.
inline CliRun run_cli(const std::string& args, const std::string& prefix = "") {
  const auto err_path =
      std::filesystem::temp_directory_path() / ("ite_cli_err_" + std::to_string(getpid()));
  const std::string cmd =
      prefix + std::string(ITE_CLI_PATH) + " " + args + " 2>" + err_path.string();
  CliRun r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while (pipe != nullptr && (n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) {
    r.out.append(buf.data(), n);
  }
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  std::filesystem::remove(err_path);
  return r;
}

/// A fresh, empty folder for one test: TMPDIR/ite_<suite>_<pid>_<name>.
inline std::filesystem::path scratch_dir(const std::string& suite, const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("ite_" + suite + "_" + std::to_string(getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// The whole file (empty when it cannot be read).
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace ite::test
