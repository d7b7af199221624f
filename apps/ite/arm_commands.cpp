// The arm's shipped map (docs/arm.md), the default of `ite experiment arm` and `ite plot adapt`.
#include "apps/ite/arm_commands.hpp"

#include "apps/ite/commands.hpp"

namespace ite::app {

std::string default_arm_map() { return shipped_map("arm"); }

}  // namespace ite::app
