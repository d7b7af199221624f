#pragma once
// Flags given where they do not apply (a command-line flag another robot or mode takes),
// collected for one error that names them all.
#include <string>

#include <fmt/core.h>

#include "ite/core/error.hpp"

namespace ite {

/// Collects the flags given where they do not apply, for one error that names them all.
class InapplicableFlags {
 public:
  /// notes `flag` when it was `given`
  void check(bool given, const char* flag) {
    if (given) {
      flags_ += fmt::format("{}{}", flags_.empty() ? "" : ", ", flag);
      ++count_;
    }
  }

  /// @throws ite::ConfigError "PREFIX: --a, --b do not apply to WHAT" when any was given
  void throw_if_any(const std::string& prefix, const std::string& what) const {
    if (count_ > 0) {
      throw ConfigError(fmt::format("{}: {} {} not apply to {}", prefix, flags_,
                                    count_ == 1 ? "does" : "do", what));
    }
  }

 private:
  std::string flags_;
  int count_{0};
};

}  // namespace ite
