#include "ite/core/parallel.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <stdexcept>
#include <vector>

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

}  // namespace
}  // namespace ite
