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
