#include "ite/sim/ode/engine_guard.hpp"

#include <array>
#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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
  StepMemory* memory{nullptr};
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

// ODE's step-memory manager hooks: they have no context argument, so they find the plant's
// tracker through the guarded call active on this thread
void* alloc_block(dsizeint size) {
  void* block = std::malloc(size);
  if (block != nullptr && t_frame != nullptr && t_frame->memory != nullptr) {
    t_frame->memory->add(block);
  }
  return block;
}

void* shrink_block(void* block, dsizeint /*size*/, dsizeint new_size) {
  // ODE's contract: the head of the block is kept. A fresh block and a copy keep the tracker
  // simple (shrinking happens only when ODE trims an oversized arena).
  void* smaller = std::malloc(new_size);
  if (smaller == nullptr) {
    return nullptr;
  }
  std::memcpy(smaller, block, new_size);
  if (t_frame != nullptr && t_frame->memory != nullptr) {
    t_frame->memory->replace(block, smaller);
  }
  std::free(block);
  return smaller;
}

void free_block(void* block, dsizeint /*size*/) {
  if (t_frame != nullptr && t_frame->memory != nullptr) {
    t_frame->memory->remove(block);
  }
  std::free(block);
}

const dWorldStepMemoryFunctionsInfo kStepMemoryFunctions = {
    sizeof(dWorldStepMemoryFunctionsInfo), &alloc_block, &shrink_block, &free_block};

}  // namespace

void StepMemory::attach(void* world) {
  dWorldSetStepMemoryManager(static_cast<dWorldID>(world), &kStepMemoryFunctions);
}

void StepMemory::add(void* block) { blocks_.push_back(block); }

void StepMemory::replace(void* old_block, void* new_block) {
  for (void*& b : blocks_) {
    if (b == old_block) {
      b = new_block;
      return;
    }
  }
  blocks_.push_back(new_block);
}

void StepMemory::remove(void* block) {
  for (std::size_t i = 0; i < blocks_.size(); ++i) {
    if (blocks_[i] == block) {
      blocks_[i] = blocks_.back();
      blocks_.pop_back();
      return;
    }
  }
}

void StepMemory::free_all() {
  for (void* b : blocks_) {
    std::free(b);
  }
  blocks_.clear();
}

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

GuardResult run_guarded(void (*fn)(void*), void* context, StepMemory* memory) {
  Frame frame;
  frame.memory = memory;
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
