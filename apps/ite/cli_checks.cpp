#include "apps/ite/cli_checks.hpp"

#include <fmt/core.h>

#include <fstream>
#include <system_error>

#include "ite/core/error.hpp"
#include "ite/core/parallel.hpp"

namespace ite::app {

namespace {

namespace fs = std::filesystem;

/// the canonical form of a path that may not exist yet (its existing prefix resolved)
fs::path canonical_or_weak(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p) : c;
}

bool is_ite_map_header(const fs::path& header) {
  std::ifstream in(header, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find("ite-map") != std::string::npos;
}

bool is_map_folder_name(const std::string& name) {
  return name == "map.toml" || name == "config.toml" || name == "stats.csv"
         || (name.starts_with("map.") && name.ends_with(".bin"));
}

}  // namespace

CLI::Validator threads_validator() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const int max = max_num_threads();
        long long n = -1;
        std::size_t used = 0;
        try {
          n = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || n < 0 || n > max) {
          return fmt::format("'{}': expected 0 (all {} hardware threads) or 1..{} ({} x the "
                             "hardware threads)",
                             text.size() > 40 ? text.substr(0, 40) + "..." : text,
                             hardware_threads(), max, kMaxThreadsPerHardwareThread);
        }
        return {};
      },
      "0..MAX", "threads");
}

bool is_map_folder_file(const fs::path& path) {
  const fs::path p = canonical_or_weak(path);
  if (!is_map_folder_name(p.filename().string())) {
    return false;
  }
  std::error_code ec;
  const fs::path header = p.parent_path() / "map.toml";
  return fs::is_regular_file(header, ec) && is_ite_map_header(header);
}

void refuse_overwriting_inputs(const fs::path& out, const std::string& flag,
                               const std::vector<fs::path>& inputs) {
  const fs::path target = canonical_or_weak(out);
  std::error_code ec;
  for (const fs::path& input : inputs) {
    const fs::path in = canonical_or_weak(input);
    // a map given as its folder or its map.toml: every file of the folder is an input
    const fs::path folder = fs::is_directory(in, ec) ? in
                            : in.filename() == "map.toml" ? in.parent_path()
                                                          : fs::path();
    if (target == in
        || (!folder.empty() && target.parent_path() == folder
            && is_map_folder_name(target.filename().string()))) {
      throw ConfigError(fmt::format("{} {}: is {} (an input of this command); choose another file",
                                    flag, out.string(),
                                    target == in ? input.string()
                                                 : "a file of the map " + folder.string()));
    }
  }
  if (is_map_folder_file(target)) {
    throw ConfigError(fmt::format("{} {}: is a file of the map in {}; choose another file", flag,
                                  out.string(), target.parent_path().string()));
  }
}

}  // namespace ite::app
