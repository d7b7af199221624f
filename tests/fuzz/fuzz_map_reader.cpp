// libFuzzer target: the map reader (header and payload, io::read_map). The input is the header,
// a NUL byte, then the payload, which is written under the name the header gives it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "ite/core/error.hpp"
#include "ite/io/map_io.hpp"

namespace {

/// the payload's file name in the header (`file = '...'`), or a default
std::string payload_name(std::string_view header) {
  const std::size_t key = header.find("file = '");
  if (key == std::string_view::npos) {
    return "map.0.bin";
  }
  const std::size_t start = key + 8;
  const std::size_t end = header.find('\'', start);
  const std::string_view name = header.substr(start, end == std::string_view::npos ? 0 : end - start);
  if (name.empty() || name.size() > 100 || name.find('/') != std::string_view::npos
      || name.find('\0') != std::string_view::npos || name == "." || name == "..") {
    return "map.0.bin";
  }
  return std::string(name);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ite_fuzz_map_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string_view header = input.substr(0, nul);
  const std::string_view payload =
      nul == std::string_view::npos ? std::string_view() : input.substr(nul + 1);
  std::ofstream(dir / "map.toml", std::ios::binary) << header;
  std::ofstream(dir / payload_name(header), std::ios::binary) << payload;
  try {
    const ite::io::MapFile map = ite::io::read_map(dir);
    (void)map.to_archive();  // what every command does next
  } catch (const ite::Error&) {
    // the documented outcome of a bad map: IoError naming the file
  }
  return 0;
}
