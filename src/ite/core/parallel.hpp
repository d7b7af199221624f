#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace ite {

/// Number of worker threads to use: `requested`, or all hardware threads when 0.
[[nodiscard]] inline int resolve_num_threads(int requested) {
  if (requested > 0) {
    return requested;
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Runs `work(state, i)` for i in [0, num_items) on `num_threads` threads. Each thread first
/// builds its own state with `make_state()` (e.g. a simulator), so nothing written is shared.
/// Items are handed out dynamically; callers write results to slot i, so the outcome does not
/// depend on the thread count. The first exception thrown by a worker is rethrown here.
template <typename MakeState, typename Work>
void parallel_for_each_index(std::size_t num_items, int num_threads, MakeState make_state,
                             Work work) {
  const auto n_threads =
      static_cast<std::size_t>(std::max(1, std::min<int>(resolve_num_threads(num_threads),
                                                         static_cast<int>(std::max<std::size_t>(
                                                             num_items, 1)))));
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto worker = [&] {
    try {
      auto state = make_state();
      while (!failed.load(std::memory_order_relaxed)) {
        const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
        if (i >= num_items) {
          break;
        }
        work(*state, i);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) {
        error = std::current_exception();
      }
      failed = true;
    }
  };
  if (n_threads == 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    threads.reserve(n_threads);
    for (std::size_t t = 0; t < n_threads; ++t) {
      threads.emplace_back(worker);
    }
    for (std::thread& t : threads) {
      t.join();
    }
  }
  if (error) {
    std::rethrow_exception(error);
  }
}

}  // namespace ite
