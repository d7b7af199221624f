#pragma once

#include <stdexcept>
#include <string>

/// Checks a precondition at a public entry point; always on. Throws `std::invalid_argument` with
/// the given message (a `std::string` expression evaluated only on failure).
#define ITE_CHECK(condition, message)                  \
  do {                                                 \
    if (!(condition)) {                                \
      throw std::invalid_argument(std::string(message)); \
    }                                                  \
  } while (false)
