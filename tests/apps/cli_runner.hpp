#pragma once
// Runs the `ite` CLI for the end-to-end tests: exit code, stdout and stderr.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

/// `ite ARGS` with its stdin and stdout connected to the test (JSON lines both ways), as a robot
/// driver talks to `ite adapt --external`.
class PipedCli {
 public:
  explicit PipedCli(const std::string& args) {
    int to_child[2];
    int from_child[2];
    EXPECT_EQ(pipe(to_child), 0);
    EXPECT_EQ(pipe(from_child), 0);
    err_path_ = std::filesystem::temp_directory_path() / ("ite_external_err_" + std::to_string(getpid()));
    pid_ = fork();
    if (pid_ == 0) {
      dup2(to_child[0], 0);
      dup2(from_child[1], 1);
      close(to_child[1]);
      close(from_child[0]);
      const std::string cmd = "exec " + std::string(ITE_CLI_PATH) + " " + args + " 2>" + err_path_.string();
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    close(to_child[0]);
    close(from_child[1]);
    in_ = fdopen(from_child[0], "r");
    out_ = fdopen(to_child[1], "w");
  }

  PipedCli(const PipedCli&) = delete;
  PipedCli& operator=(const PipedCli&) = delete;

  ~PipedCli() {
    if (out_ != nullptr) {
      fclose(out_);
    }
    if (in_ != nullptr) {
      fclose(in_);
    }
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    std::filesystem::remove(err_path_);
  }

  /// the next JSON line from ite, or null at end of output
  nlohmann::json read() {
    std::string line;
    int c = 0;
    while ((c = fgetc(in_)) != EOF && c != '\n') {
      line.push_back(static_cast<char>(c));
    }
    if (line.empty()) {
      return nullptr;
    }
    return nlohmann::json::parse(line);
  }

  void write(const std::string& line) {
    fputs((line + "\n").c_str(), out_);
    fflush(out_);
  }

  /// closes ite's stdin and waits; returns the exit code and its stderr
  std::pair<int, std::string> finish() {
    fclose(out_);
    out_ = nullptr;
    int status = 0;
    waitpid(pid_, &status, 0);
    waited_ = true;
    std::ifstream e(err_path_);
    std::stringstream ss;
    ss << e.rdbuf();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
  }

 private:
  pid_t pid_{-1};
  bool waited_{false};
  FILE* in_{nullptr};
  FILE* out_{nullptr};
  std::filesystem::path err_path_;
};

}  // namespace ite::test
