// libFuzzer target: the 2015 text archive importer (io::read_ite2015_text). The first byte
// picks the cells, the rest is the file: 'h' the hexapod's 15,625-cell grid, any other byte
// (e.g. 's') a 64-cell grid of the same six dimensions, bounds and binning. The file's grammar
// (43 numbers a line: 6 descriptor values, the fitness, 36 parameters) is the same on both; the
// small grid only makes an input cheap (building the full archive twice, here and in
// to_archive, is most of an input's time: about 140 inputs/s against 700).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ite/core/error.hpp"
#include "ite/io/map_text.hpp"
#include "ite/qd/grid.hpp"

namespace {

ite::qd::Grid small_duty_grid() {
  return ite::qd::Grid(ite::qd::GridConfig{.cells_per_dim = std::vector<int>(6, 2),
                                           .lower = std::vector<double>(6, 0.0),
                                           .upper = std::vector<double>(6, 1.0),
                                           .binning = ite::qd::BinningMode::kRound});
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("ite_fuzz_2015_" + std::to_string(::getpid()));
  static const ite::qd::Grid hexapod = ite::qd::Grid::hexapod_duty();
  static const ite::qd::Grid small = small_duty_grid();
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  try {
    ite::io::MapInfo info;
    const ite::io::MapFile map =
        ite::io::read_ite2015_text(file, data[0] == 'h' ? hexapod : small, 36, info);
    (void)map.to_archive();
  } catch (const ite::Error&) {
    // the documented outcome of a bad archive: ConfigError or IoError naming file and line
  }
  return 0;
}
