#pragma once

#include <string_view>

namespace ite {

/// The project version, e.g. "0.1.0".
[[nodiscard]] std::string_view version();

/// The git revision the library was built from ("unknown" outside a git checkout).
[[nodiscard]] std::string_view git_revision();

}  // namespace ite
