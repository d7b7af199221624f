#include "ite/robots/hexapod/params_io.hpp"

#include <algorithm>

#include "ite/core/genome_text.hpp"

namespace ite::robots::hexapod {

namespace {

/// the hexapod's genome text: 36 parameters, or a line of the 2015 archive layout
const GenomeText kFormat{
    .genome_dim = kNumParams,
    .prefixed_dim = kArchiveLineValues,
    .what = "controller parameters (or 43 in the 2015 archive layout: 6 descriptor values, "
            "fitness, 36 parameters)"};

std::array<double, kNumParams> to_params(const std::vector<double>& genome) {
  std::array<double, kNumParams> out{};
  std::copy(genome.begin(), genome.end(), out.begin());
  return out;
}

}  // namespace

std::array<double, kNumParams> parse_params(std::string_view text, std::string_view source) {
  return to_params(parse_genome_text(text, source, kFormat));
}

std::vector<ParamsLine> read_params_file(const std::filesystem::path& path) {
  std::vector<ParamsLine> out;
  for (const GenomeLine& g : read_genome_file(path, kFormat)) {
    out.push_back(ParamsLine{.line = g.line, .params = to_params(g.genome)});
  }
  return out;
}

}  // namespace ite::robots::hexapod
