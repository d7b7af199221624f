#include "ite/sim/ode/engine_guard.hpp"

#include <array>
#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <mutex>

#include <ode/ode.h>

namespace ite::sim::ode {

namespace {

// ODE reports internal errors through process-wide handlers and calls abort() once the handler
// returns. The handler therefore jumps back to the guarded call active on this thread. This is
// the library's one piece of per-thread state: a pointer to that call's frame (null outside one).
struct Frame {
  std::jmp_buf jump{};
  std::array<char, 512> message{};
  int num_warnings{0};
};

thread_local Frame* t_frame = nullptr;

void format_message(std::array<char, 512>& out, int errnum, const char* kind, const char* msg,
                    va_list ap) {
  const int n = std::snprintf(out.data(), out.size(), "ODE %s %d: ", kind, errnum);
  if (n > 0 && static_cast<std::size_t>(n) < out.size()) {
    std::vsnprintf(out.data() + n, out.size() - static_cast<std::size_t>(n), msg, ap);
  }
}

extern "C" void on_ode_error(int errnum, const char* msg, va_list ap) {
  if (t_frame != nullptr) {
    format_message(t_frame->message, errnum, "error", msg, ap);
    std::longjmp(t_frame->jump, 1);
  }
  // outside a guarded call ODE aborts after this returns: say why first
  std::vfprintf(stderr, msg, ap);
}

extern "C" void on_ode_debug(int errnum, const char* msg, va_list ap) {
  if (t_frame != nullptr) {
    format_message(t_frame->message, errnum, "assertion", msg, ap);
    std::longjmp(t_frame->jump, 1);
  }
  std::vfprintf(stderr, msg, ap);
}

extern "C" void on_ode_message(int /*errnum*/, const char* /*msg*/, va_list /*ap*/) {
  if (t_frame != nullptr) {
    ++t_frame->num_warnings;
  }
}

}  // namespace

void init_engine() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dSetErrorHandler(&on_ode_error);
    dSetDebugHandler(&on_ode_debug);
    dSetMessageHandler(&on_ode_message);
  });
  dAllocateODEDataForThread(dAllocateMaskAll);
}

GuardResult run_guarded(void (*fn)(void*), void* context) {
  Frame frame;
  Frame* const outer = t_frame;
  t_frame = &frame;
  if (setjmp(frame.jump) == 0) {
    fn(context);
    t_frame = outer;
    return {true, {}, frame.num_warnings};
  }
  t_frame = outer;
  return {false, std::string(frame.message.data()), frame.num_warnings};
}

}  // namespace ite::sim::ode
