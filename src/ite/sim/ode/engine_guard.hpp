#pragma once

#include <string>

namespace ite::sim::ode {

/// Installs ODE's error, debug and message handlers (once per process) and prepares the calling
/// thread for ODE (`dAllocateODEDataForThread`). Safe to call from any thread, any number of times.
void init_engine();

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
[[nodiscard]] GuardResult run_guarded(void (*fn)(void*), void* context);

}  // namespace ite::sim::ode
