#include "ite/core/genome_text.hpp"

#include <cmath>
#include <fstream>
#include <optional>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite {

namespace {

bool is_separator(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',';
}

std::string prefix(std::string_view source) {
  return std::string(source) + ": ";
}

}  // namespace

std::vector<double> parse_genome_text(std::string_view text,
                                      std::string_view source,
                                      const GenomeText& format) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && is_separator(text[i])) {
      ++i;
    }
    const std::size_t start = i;
    while (i < text.size() && !is_separator(text[i])) {
      ++i;
    }
    if (i > start) {
      tokens.push_back(text.substr(start, i - start));
    }
  }
  const std::size_t n = tokens.size();
  if (n != format.genome_dim && (format.prefixed_dim == 0 || n != format.prefixed_dim)) {
    throw ConfigError(prefix(source) + "found " + std::to_string(n) + " numbers, expected "
                      + std::to_string(format.genome_dim) + " " + format.what);
  }
  const std::size_t first = n - format.genome_dim;
  std::vector<double> genome;
  genome.reserve(format.genome_dim);
  for (std::size_t k = 0; k < n; ++k) {
    const std::optional<double> v = parse_real(tokens[k]);
    if (!v) {
      throw ConfigError(prefix(source) + "value " + std::to_string(k + 1) + " ('"
                        + quote_for_message(tokens[k]) + "') is not a number");
    }
    if (k < first) {
      continue;  // not a gene (the 2015 archive layout's descriptor and fitness)
    }
    if (!(*v >= 0.0 && *v <= 1.0)) {
      throw ConfigError(prefix(source) + "parameter p" + std::to_string(k - first) + " = '"
                        + quote_for_message(tokens[k]) + "', expected a number in [0, 1]");
    }
    genome.push_back(*v);
  }
  return genome;
}

std::vector<GenomeLine> read_genome_file(const std::filesystem::path& path,
                                         const GenomeText& format) {
  std::ifstream in(path);
  if (!in) {
    throw IoError(path.string() + ": cannot open the parameters file");
  }
  std::vector<GenomeLine> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string_view text = strip_comment(line);
    if (text.find_first_not_of(" \t\r") == std::string_view::npos) {
      continue;
    }
    out.push_back(GenomeLine{
        .line = number,
        .genome = parse_genome_text(text, path.string() + ":" + std::to_string(number), format)});
  }
  if (in.bad()) {
    throw IoError(path.string() + ": read error");
  }
  if (out.empty()) {
    throw ConfigError(path.string()
                      + ": no controllers (every line is blank or a comment), expected one "
                        "controller of "
                      + std::to_string(format.genome_dim) + " numbers per line");
  }
  return out;
}

}  // namespace ite
