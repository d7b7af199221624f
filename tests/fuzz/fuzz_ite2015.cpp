// libFuzzer target: the 2015 text archive importer (io::read_ite2015_text).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "ite/core/error.hpp"
#include "ite/io/map_text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("ite_fuzz_2015_" + std::to_string(::getpid()));
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    ite::io::MapInfo info;
    const ite::io::MapFile map =
        ite::io::read_ite2015_text(file, ite::qd::Grid::hexapod_duty(), 36, info);
    (void)map.to_archive();
  } catch (const ite::Error&) {
    // the documented outcome of a bad archive: ConfigError or IoError naming file and line
  }
  return 0;
}
