#include "ite/core/error.hpp"

#include "ite/core/number.hpp"

namespace ite {

void require(bool ok,
             std::string_view context,
             std::string_view field,
             double value,
             std::string_view expected) {
  if (ok) {
    return;
  }
  std::string message(context);
  message.append(": ").append(field).append(" = ").append(format_number(value));
  message.append(", expected ").append(expected);
  throw ConfigError(message);
}

}  // namespace ite
