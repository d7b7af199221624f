#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "ite/robots/hexapod/controller.hpp"

namespace ite::robots::hexapod {

/// One controller read from text, with the line it came from (1-based; 0 for a flag).
struct ParamsLine {
  int line{0};
  std::array<double, kNumParams> params{};
};

/// Number of values in a line of the 2015 archive layout: 6 descriptor values, the fitness,
/// then the 36 parameters.
inline constexpr int kArchiveLineValues = 6 + 1 + kNumParams;

/// Parses one controller: 36 numbers separated by whitespace or commas, or 43 in the 2015
/// archive layout (the last 36 are taken). Every parameter must be a number in [0, 1]
/// (`ite::parse_genome_text`, the genome reader of every robot).
/// @param source names the input in error messages, e.g. "--params" or "file.dat:12"
/// @throws ite::ConfigError naming the source, the offending value and what was expected
[[nodiscard]] std::array<double, kNumParams> parse_params(std::string_view text,
                                                          std::string_view source);

/// Reads a file with one controller per line (see `parse_params`; `ite::read_genome_file`):
/// blank lines are skipped and '#' starts a comment anywhere on a line.
/// @throws ite::IoError if the file cannot be read, ite::ConfigError naming path:line on a bad line
[[nodiscard]] std::vector<ParamsLine> read_params_file(const std::filesystem::path& path);

}  // namespace ite::robots::hexapod
