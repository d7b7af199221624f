// Locks and the cleanup of killed writers' temporaries (issue 17, items 3 and 4).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ite/core/atomic_file.hpp"
#include "ite/core/error.hpp"
#include "ite/core/file_lock.hpp"

namespace ite {
namespace {

using testing::AllOf;
using testing::HasSubstr;
using testing::ThrowsMessage;
using testing::UnorderedElementsAre;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path()
                   / ("ite_file_safety_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// the PID of a process that has ended (a child, reaped)
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::_exit(0);
  }
  ::waitpid(pid, nullptr, 0);
  return pid;
}

void touch(const std::filesystem::path& p) {
  std::ofstream(p) << "x";
}

TEST(FileLockTest, ASecondHolderIsRefusedNamingTheFirstProcess) {
  const auto dir = fresh_dir("lock");
  const FileLock first = FileLock::acquire(dir / ".ite.lock", "the run folder " + dir.string());
  EXPECT_TRUE(first.held());
  // flock is per open file: a second acquisition conflicts, also in the same process
  EXPECT_THAT([&] { (void)FileLock::acquire(dir / ".ite.lock", "the run folder X"); },
              ThrowsMessage<IoError>(AllOf(
                  HasSubstr("the run folder X is in use by process " + std::to_string(::getpid())),
                  HasSubstr(".ite.lock"))));
}

TEST(FileLockTest, TheLockIsReleasedWithItsObject) {
  const auto dir = fresh_dir("release");
  { const FileLock lock = FileLock::acquire(dir / ".ite.lock", "x"); }
  FileLock again = FileLock::acquire(dir / ".ite.lock", "x");
  EXPECT_TRUE(again.held());
  FileLock moved = std::move(again);
  EXPECT_TRUE(moved.held());
  EXPECT_FALSE(again.held());  // NOLINT(bugprone-use-after-move): the moved-from state
}

TEST(FileLockTest, TheLockOfAReplacedFileIsBesideIt) {
  EXPECT_EQ(lock_path_of("runs/s.json"), std::filesystem::path("runs/.s.json.lock"));
  EXPECT_EQ(lock_path_of("s.json"), std::filesystem::path("./.s.json.lock"));
}

TEST(StaleTemporariesTest, OnlyOursOfDeadProcessesAreRemoved) {
  const auto dir = fresh_dir("stale");
  const std::string dead = std::to_string(dead_pid());
  const std::string alive = std::to_string(::getpid());
  touch(dir / (".map.toml.tmp." + dead));        // ours, dead: removed
  touch(dir / (".map.500.bin.tmp." + dead));     // ours, dead: removed
  touch(dir / (".stats.csv.tmp." + alive));      // ours, alive: kept (being written)
  touch(dir / (".notes.txt.tmp." + dead));       // not ours: kept
  touch(dir / (".map.toml.tmp." + dead + "x"));  // not the pattern: kept
  touch(dir / "map.toml");
  const auto is_ours = [](std::string_view name) {
    return name == "map.toml" || name == "stats.csv"
           || (name.starts_with("map.") && name.ends_with(".bin"));
  };
  EXPECT_THAT(remove_stale_temporaries(dir, is_ours),
              UnorderedElementsAre(".map.toml.tmp." + dead, ".map.500.bin.tmp." + dead));
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    left.push_back(e.path().filename().string());
  }
  EXPECT_THAT(left, UnorderedElementsAre(".stats.csv.tmp." + alive, ".notes.txt.tmp." + dead,
                                         ".map.toml.tmp." + dead + "x", "map.toml"));
}

}  // namespace
}  // namespace ite
