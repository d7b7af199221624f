#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ite::sim::ode {

/// Installs ODE's error, debug and message handlers (once per process) and prepares the calling
/// thread for ODE (`dAllocateODEDataForThread`). Safe to call from any thread, any number of times.
void init_engine();

/// The memory blocks ODE's step allocates for one world (its step arenas), tracked so that they
/// can be freed when a failed step leaves them orphaned: ODE returns an arena to its world only
/// when the step completes, so after an assertion `dWorldDestroy` cannot free it.
class StepMemory {
 public:
  StepMemory() = default;
  StepMemory(const StepMemory&) = delete;
  StepMemory& operator=(const StepMemory&) = delete;
  StepMemory(StepMemory&&) = delete;
  StepMemory& operator=(StepMemory&&) = delete;
  ~StepMemory() { free_all(); }

  /// Makes `world` (a dWorldID) allocate its step memory through this tracker; ODE's calls
  /// into it must happen inside `run_guarded(..., this)`.
  void attach(void* world);

  /// Frees every block still allocated (call after the world is destroyed).
  void free_all();

  [[nodiscard]] std::size_t num_blocks() const { return blocks_.size(); }

  void add(void* block);
  void replace(void* old_block, void* new_block);
  void remove(void* block);

 private:
  std::vector<void*> blocks_;
};

/// Outcome of a guarded call into ODE.
struct GuardResult {
  bool ok{true};
  std::string error;      ///< the engine's message when !ok
  int num_warnings{0};    ///< non-fatal engine messages during the call
};

/// Runs `fn(context)`, a sequence of ODE calls, so that an ODE error or failed internal assertion
/// inside it returns here with the engine's message instead of aborting the process. After a
/// failure the ODE objects `fn` touched must be considered corrupt and destroyed.
/// `fn` must not own objects with non-trivial destructors across ODE calls (the return is a
/// longjmp).
/// @param memory receives the step-memory blocks ODE allocates or frees during the call
[[nodiscard]] GuardResult run_guarded(void (*fn)(void*), void* context,
                                      StepMemory* memory = nullptr);

}  // namespace ite::sim::ode
