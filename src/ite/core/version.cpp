#include "ite/core/version.hpp"

namespace ite {

std::string_view version() { return ITE_VERSION; }

std::string_view git_revision() { return ITE_GIT_REVISION; }

}  // namespace ite
