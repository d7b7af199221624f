#include "ite/core/parallel.hpp"

#include <pthread.h>
#include <sys/resource.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "ite/core/error.hpp"

namespace ite {
namespace {

TEST(ParallelTest, EveryIndexIsVisitedExactlyOnceForAnyThreadCount) {
  for (const int threads : {1, 2, 3, 8}) {
    std::vector<int> visits(1000, 0);
    std::atomic<int> states{0};
    parallel_for_each_index(
        visits.size(), threads,
        [&] {
          ++states;
          return std::make_unique<int>(0);
        },
        [&](int& /*state*/, std::size_t i) { ++visits[i]; });
    for (const int v : visits) {
      ASSERT_EQ(v, 1) << "threads = " << threads;
    }
    EXPECT_EQ(states.load(), threads) << "one state per worker thread";
  }
}

TEST(ParallelTest, WorkerExceptionIsRethrownToTheCaller) {
  EXPECT_THAT(
      [] {
        parallel_for_each_index(
            100, 2, [] { return std::make_unique<int>(0); },
            [](int& /*state*/, std::size_t i) {
              if (i == 37) {
                throw std::runtime_error("item 37 failed");
              }
            });
      },
      testing::ThrowsMessage<std::runtime_error>(testing::HasSubstr("item 37")));
}

TEST(ParallelTest, ZeroRequestedThreadsMeansAllHardwareThreads) {
  EXPECT_GE(resolve_num_threads(0), 1);
  EXPECT_EQ(resolve_num_threads(3), 3);
}

}  // namespace
}  // namespace ite

namespace ite {
namespace {

TEST(WorkerPoolTest, StatesLiveAcrossRunsAndEveryItemRunsOnce) {
  std::atomic<int> built{0};
  WorkerPool<int> pool(3, [&] {
    ++built;
    return std::make_unique<int>(0);
  });
  EXPECT_EQ(pool.num_threads(), 3);
  for (int round = 0; round < 5; ++round) {
    std::vector<int> visits(257, 0);
    pool.run(visits.size(), [&](int& state, std::size_t i) {
      ++state;
      ++visits[i];
    });
    for (int v : visits) {
      ASSERT_EQ(v, 1);
    }
  }
  EXPECT_EQ(built.load(), 3) << "states are built once per thread, not per run";
}

TEST(WorkerPoolTest, CancelStopsHandingOutItemsAndErrorsPropagate) {
  WorkerPool<int> pool(2, [] { return std::make_unique<int>(0); });
  std::atomic<bool> cancel{true};
  std::atomic<int> done{0};
  pool.run(1000, [&](int&, std::size_t) { ++done; }, &cancel);
  EXPECT_EQ(done.load(), 0);
  EXPECT_THROW(pool.run(10, [](int&, std::size_t i) {
                 if (i == 3) {
                   throw std::runtime_error("boom");
                 }
               }),
               std::runtime_error);
  // the pool is still usable
  std::atomic<int> after{0};
  pool.run(10, [&](int&, std::size_t) { ++after; });
  EXPECT_EQ(after.load(), 10);
}

TEST(WorkerPoolTest, AFailingStateConstructorIsReported) {
  EXPECT_THROW((WorkerPool<int>(2, []() -> std::unique_ptr<int> {
                 throw std::runtime_error("no simulator");
               })),
               std::runtime_error);
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kUnderAsan = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kUnderAsan = true;
#else
constexpr bool kUnderAsan = false;
#endif
#else
constexpr bool kUnderAsan = false;
#endif

/// Makes starting threads fail in this (death-test child) process. Without ASan: 16 MB of
/// address space beyond what the process uses, so a few thread stacks fit and the rest fail
/// (the started ones must then be joined). Under ASan, whose shadow memory does not fit under
/// an address-space limit: a default thread stack larger than the whole 47-bit user address
/// space, so that every thread start fails (pthread_create: no memory for the stack).
void leave_room_for_few_threads() {
  if (kUnderAsan) {
    pthread_attr_t attr;
    ::pthread_attr_init(&attr);
    ::pthread_attr_setstacksize(&attr, std::size_t{1} << 48U);
    ::pthread_setattr_default_np(&attr);
    ::pthread_attr_destroy(&attr);
    return;
  }
  std::ifstream statm("/proc/self/statm");
  long pages = 0;
  statm >> pages;
  rlimit limit{};
  limit.rlim_cur = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE))
                   + (rlim_t{16} << 20);
  limit.rlim_max = limit.rlim_cur;
  ::setrlimit(RLIMIT_AS, &limit);
}

/// exit code 0 when `start()` throws ite::Error saying a worker thread could not start
template <typename Start>
[[noreturn]] void exit_with_start_outcome(Start start) {
  leave_room_for_few_threads();
  try {
    start();
  } catch (const Error& e) {
    std::_Exit(std::string(e.what()).find("cannot start worker thread") != std::string::npos ? 0
                                                                                            : 2);
  }
  std::_Exit(3);  // every thread started: the limit did not bite
}

TEST(WorkerPoolTest, AThreadThatCannotStartIsAnErrorNotACrashOrAHang) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(exit_with_start_outcome([] {
                WorkerPool<int> pool(256, [] { return std::make_unique<int>(0); });
              }),
              testing::ExitedWithCode(0), "");
}

TEST(ParallelForEachIndexTest, AThreadThatCannotStartIsAnErrorNotACrashOrAHang) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(exit_with_start_outcome([] {
                parallel_for_each_index(
                    1000, 256, [] { return std::make_unique<int>(0); },
                    [](int&, std::size_t) {
                      std::this_thread::sleep_for(std::chrono::microseconds(10));
                    });
              }),
              testing::ExitedWithCode(0), "");
}

TEST(ParallelTest, MaxThreadsIsASmallMultipleOfTheHardwareThreads) {
  EXPECT_GE(hardware_threads(), 1);
  EXPECT_EQ(max_num_threads(), kMaxThreadsPerHardwareThread * hardware_threads());
}

}  // namespace
}  // namespace ite
