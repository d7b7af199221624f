// libFuzzer target: every TOML config reader (io/toml_config and the robots' field lists): the
// hexapod's map config (with its [emitter]), the arm's map config and an MJCF robot's config.
// The first byte picks the reader, the rest is the file. Any input is a config or an
// ite::Error; a config read, written with to_toml and read again writes the same text (the
// resolved config.toml of a run directory reads back to the run's config).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "ite/core/error.hpp"
#include "ite/robots/arm/map_config.hpp"
#include "ite/robots/hexapod/map_config.hpp"
#include "ite/robots/mjcf/robot_config.hpp"

namespace {

std::filesystem::path write(const std::string& name, std::string_view text) {
  const std::filesystem::path file = std::filesystem::temp_directory_path()
                                     / ("ite_fuzz_toml_" + std::to_string(::getpid()) + name);
  std::ofstream(file, std::ios::binary).write(text.data(), static_cast<std::streamsize>(text.size()));
  return file;
}

template <typename Config, typename Load, typename Write>
void round_trip(std::string_view text, Load&& load, Write&& to_toml) {
  Config config = load(write(".toml", text));
  const std::string once = to_toml(config);
  Config again = load(write(".again.toml", once));
  if (to_toml(again) != once) {
    std::abort();  // the written config reads back to itself
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) {
    return 0;
  }
  namespace hx = ite::robots::hexapod;
  namespace arm = ite::robots::arm;
  namespace mjcf = ite::robots::mjcf;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (data[0] % 3) {
      case 0:
        round_trip<hx::MapRunConfig>(
            text,
            [](const std::filesystem::path& p) {
              hx::MapRunConfig c;
              hx::load_map_config(p, c);
              return c;
            },
            [](const hx::MapRunConfig& c) { return c.to_toml(); });
        break;
      case 1:
        round_trip<arm::ArmMapConfig>(
            text,
            [](const std::filesystem::path& p) {
              arm::ArmMapConfig c;
              arm::load_arm_map_config(p, c);
              return c;
            },
            [](const arm::ArmMapConfig& c) { return c.to_toml(); });
        break;
      default:
        round_trip<mjcf::MjcfRobotConfig>(
            text, [](const std::filesystem::path& p) { return mjcf::load_robot_config(p); },
            [](const mjcf::MjcfRobotConfig& c) { return mjcf::robot_config_to_toml(c); });
        break;
    }
  } catch (const ite::Error&) {
    // a refusal naming the file, line, key, value and expectation
  }
  return 0;
}
