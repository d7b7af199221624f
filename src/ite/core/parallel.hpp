#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "ite/core/error.hpp"

namespace ite {

/// The number of hardware threads (at least 1).
[[nodiscard]] inline int hardware_threads() {
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Worker threads per hardware thread beyond which `--threads` is refused: more threads than
/// this only cost memory and scheduling (each one owns a simulator), and a large count can
/// exhaust the system's process limit.
inline constexpr int kMaxThreadsPerHardwareThread = 4;

/// The largest `--threads` accepted: kMaxThreadsPerHardwareThread x the hardware threads.
[[nodiscard]] inline int max_num_threads() {
  return kMaxThreadsPerHardwareThread * hardware_threads();
}

namespace detail {

/// the error of a thread that could not be started (e.g. the process limit is reached)
[[nodiscard]] inline Error thread_start_error(std::size_t index, std::size_t count,
                                              const std::system_error& e) {
  return Error("cannot start worker thread " + std::to_string(index + 1) + " of "
               + std::to_string(count) + ": " + e.what()
               + " (the system's process or memory limit; use fewer threads)");
}

}  // namespace detail

/// Number of worker threads to use: `requested`, or all hardware threads when 0.
[[nodiscard]] inline int resolve_num_threads(int requested) {
  if (requested > 0) {
    return requested;
  }
  return hardware_threads();
}

/// Runs `work(state, i)` for i in [0, num_items) on `num_threads` threads. Each thread first
/// builds its own state with `make_state()` (e.g. a simulator), so nothing written is shared.
/// Items are handed out dynamically; callers write results to slot i, so the outcome does not
/// depend on the thread count. The first exception thrown by a worker is rethrown here.
/// @throws ite::Error when a thread cannot be started (the started ones are joined first)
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
    try {
      for (std::size_t t = 0; t < n_threads; ++t) {
        threads.emplace_back(worker);
      }
    } catch (const std::system_error& e) {
      // the started threads stop at their next item; then the error is the caller's
      failed = true;
      for (std::thread& t : threads) {
        t.join();
      }
      throw detail::thread_start_error(threads.size(), n_threads, e);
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

#include <condition_variable>
#include <functional>
#include <memory>

namespace ite {

/// A fixed set of worker threads, each owning one `State` (e.g. a simulator) for its whole life.
/// `run()` hands items out dynamically; callers write results to slot i, so the outcome does not
/// depend on the number of threads.
template <typename State>
class WorkerPool {
 public:
  using MakeState = std::function<std::unique_ptr<State>()>;
  using Work = std::function<void(State&, std::size_t)>;

  /// Starts the threads; each builds its state with `make_state()` on its own thread.
  /// @throws the first exception a state constructor throws; ite::Error when a thread cannot be
  ///         started (the started ones are stopped and joined first)
  WorkerPool(int num_threads, MakeState make_state) {
    const int n = resolve_num_threads(num_threads);
    threads_.reserve(static_cast<std::size_t>(n));
    try {
      for (int t = 0; t < n; ++t) {
        threads_.emplace_back([this, make_state] { loop(make_state); });
      }
    } catch (const std::system_error& e) {
      const std::size_t started = threads_.size();
      shutdown();
      throw detail::thread_start_error(started, static_cast<std::size_t>(n), e);
    }
    std::unique_lock<std::mutex> lock(mutex_);
    cv_done_.wait(lock, [&] { return num_ready_ == threads_.size(); });
    if (error_) {
      lock.unlock();
      shutdown();
      std::rethrow_exception(error_);
    }
  }

  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;
  WorkerPool(WorkerPool&&) = delete;
  WorkerPool& operator=(WorkerPool&&) = delete;

  ~WorkerPool() { shutdown(); }

  [[nodiscard]] int num_threads() const { return static_cast<int>(threads_.size()); }

  /// Runs `work(state, i)` for i in [0, num_items) and waits for all of them. When `cancel` is
  /// given and becomes true, workers take no new items (the call returns early; some slots are
  /// left unwritten: the caller must discard them).
  /// @throws the first exception a work item throws (the remaining items are skipped)
  void run(std::size_t num_items, const Work& work, const std::atomic<bool>* cancel = nullptr) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      work_ = &work;
      cancel_ = cancel;
      num_items_ = num_items;
      next_ = 0;
      num_finished_ = 0;
      ++job_;
    }
    cv_job_.notify_all();
    std::unique_lock<std::mutex> lock(mutex_);
    cv_done_.wait(lock, [&] { return num_finished_ == threads_.size(); });
    work_ = nullptr;
    if (error_) {
      std::exception_ptr e = error_;
      error_ = nullptr;
      std::rethrow_exception(e);
    }
  }

 private:
  void loop(const MakeState& make_state) {
    std::unique_ptr<State> state;
    try {
      state = make_state();
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) {
        error_ = std::current_exception();
      }
    }
    std::uint64_t seen = 0;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ++num_ready_;
    }
    cv_done_.notify_all();
    while (true) {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_job_.wait(lock, [&] { return stop_ || job_ != seen; });
      if (stop_) {
        return;
      }
      seen = job_;
      const Work* work = work_;
      const std::atomic<bool>* cancel = cancel_;
      lock.unlock();
      try {
        while (state) {
          if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) {
            break;
          }
          const std::size_t i = next_.fetch_add(1, std::memory_order_relaxed);
          if (i >= num_items_) {
            break;
          }
          (*work)(*state, i);
        }
      } catch (...) {
        const std::lock_guard<std::mutex> guard(mutex_);
        if (!error_) {
          error_ = std::current_exception();
        }
        next_ = num_items_;
      }
      {
        const std::lock_guard<std::mutex> guard(mutex_);
        ++num_finished_;
      }
      cv_done_.notify_all();
    }
  }

  void shutdown() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_job_.notify_all();
    for (std::thread& t : threads_) {
      if (t.joinable()) {
        t.join();
      }
    }
  }

  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable cv_job_;
  std::condition_variable cv_done_;
  const Work* work_{nullptr};
  const std::atomic<bool>* cancel_{nullptr};
  std::size_t num_items_{0};
  std::atomic<std::size_t> next_{0};
  std::size_t num_finished_{0};
  std::size_t num_ready_{0};
  std::uint64_t job_{0};
  bool stop_{false};
  std::exception_ptr error_;
};

}  // namespace ite
