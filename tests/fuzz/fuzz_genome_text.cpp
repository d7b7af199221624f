// libFuzzer target: the one genome-text reader of every robot (core/genome_text: `--params` and
// `--params-file` of the hexapod, the arm and MJCF robots). The first byte picks the format
// (the hexapod's 36 genes with the 2015 archive's 43-number lines, the arm's 8, or 1 to 12
// genes); the rest is the file. Any input gives genomes of the format's size with genes in
// [0, 1], or an ite::Error.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "ite/core/error.hpp"
#include "ite/core/genome_text.hpp"

namespace {

void check(const std::vector<double>& genome, std::size_t dim) {
  if (genome.size() != dim) {
    std::abort();
  }
  for (const double g : genome) {
    if (!std::isfinite(g) || g < 0.0 || g > 1.0) {
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  ite::GenomeText format;
  switch (data[0] % 4) {
    case 0: format = {.genome_dim = 36, .prefixed_dim = 43, .what = "parameters in [0, 1]"}; break;
    case 1: format = {.genome_dim = 8, .prefixed_dim = 0, .what = "joint commands in [0, 1]"}; break;
    default: format = {.genome_dim = 1u + data[0] % 12u, .prefixed_dim = 0}; break;
  }
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    check(ite::parse_genome_text(text, "--params", format), format.genome_dim);
  } catch (const ite::Error&) {
  }
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("ite_fuzz_genome_" + std::to_string(::getpid()));
  std::ofstream(file, std::ios::binary).write(text.data(), static_cast<std::streamsize>(text.size()));
  try {
    int last_line = 0;
    for (const ite::GenomeLine& g : ite::read_genome_file(file, format)) {
      if (g.line <= last_line) {
        std::abort();  // lines in file order, 1-based
      }
      last_line = g.line;
      check(g.genome, format.genome_dim);
    }
  } catch (const ite::Error&) {
    // a refusal naming FILE:LINE
  }
  return 0;
}
