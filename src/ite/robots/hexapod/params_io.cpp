#include "ite/robots/hexapod/params_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <optional>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::robots::hexapod {

std::array<double, kNumParams> parse_params(std::string_view text, std::string_view source) {
  std::vector<double> values;
  std::vector<std::string> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r'
                               || text[i] == '\n' || text[i] == ',')) {
      ++i;
    }
    const std::size_t start = i;
    while (i < text.size() && !(text[i] == ' ' || text[i] == '\t' || text[i] == '\r'
                                || text[i] == '\n' || text[i] == ',')) {
      ++i;
    }
    if (i > start) {
      tokens.emplace_back(text.substr(start, i - start));
    }
  }
  const auto n = static_cast<int>(tokens.size());
  if (n != kNumParams && n != kArchiveLineValues) {
    throw ConfigError(fmt::format("{}: found {} numbers, expected {} controller parameters (or {} "
                                  "in the 2015 archive layout: 6 descriptor values, fitness, 36 "
                                  "parameters)",
                                  source, n, kNumParams, kArchiveLineValues));
  }
  const int first = n - kNumParams;
  for (int k = 0; k < n; ++k) {
    const std::string& tok = tokens[static_cast<std::size_t>(k)];
    const std::optional<double> parsed = parse_real(tok);
    if (!parsed) {
      throw ConfigError(fmt::format("{}: value {} ('{}') is not a number", source, k + 1,
                                    quote_for_message(tok)));
    }
    const double v = *parsed;
    if (k >= first) {
      if (!std::isfinite(v) || v < 0.0 || v > 1.0) {
        throw ConfigError(fmt::format("{}: parameter p{} = '{}', expected a number in [0, 1]",
                                      source, k - first, tok));
      }
    }
    values.push_back(v);
  }
  std::array<double, kNumParams> out{};
  for (int k = 0; k < kNumParams; ++k) {
    out[static_cast<std::size_t>(k)] = values[static_cast<std::size_t>(first + k)];
  }
  return out;
}

std::vector<ParamsLine> read_params_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw IoError(fmt::format("{}: cannot open the parameters file", path.string()));
  }
  std::vector<ParamsLine> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    line.resize(strip_comment(line).size());  // '#' starts a comment anywhere on a line
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) {
      continue;
    }
    ParamsLine p;
    p.line = number;
    p.params = parse_params(line, fmt::format("{}:{}", path.string(), number));
    out.push_back(p);
  }
  if (in.bad()) {
    throw IoError(fmt::format("{}: read error", path.string()));
  }
  if (out.empty()) {
    throw ConfigError(fmt::format("{}: no controllers (every line is blank or a comment), "
                                  "expected one controller of 36 numbers per line",
                                  path.string()));
  }
  return out;
}

}  // namespace ite::robots::hexapod
