#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace ite {

/// Base of every error `ite` raises at a boundary (files, configuration, the physics engine).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration or command-line value is wrong. The message names the source (file or flag),
/// the field, the value and what was expected.
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A file could not be read or written, or its content is malformed. The message names the path.
class IoError : public Error {
 public:
  using Error::Error;
};

/// The physics engine failed outside an evaluation (e.g. while building or settling a robot).
class SimError : public Error {
 public:
  using Error::Error;
};

/// A numerical procedure failed (non-finite value, lost positive definiteness).
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// The check of a config's `validate()`: throws `ConfigError` "CONTEXT: FIELD = VALUE, expected
/// EXPECTED" (VALUE as `format_number` writes it) unless `ok`.
/// @param context names the config, e.g. "world config"
void require(bool ok,
             std::string_view context,
             std::string_view field,
             double value,
             std::string_view expected);

}  // namespace ite
