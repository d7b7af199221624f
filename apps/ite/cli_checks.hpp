#pragma once

// Checks shared by every subcommand: the thread count, output paths that must not be one of the
// inputs, and the locks of run folders and session logs.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

namespace ite::app {

/// The validator of every `--threads` option: 0 (all hardware threads) or 1 up to
/// `max_num_threads()` (a small multiple of the hardware threads).
[[nodiscard]] CLI::Validator threads_validator();

/// Whether `path` is one of the files of a map folder: its `map.toml`, a `map.*.bin` payload,
/// or a run's `config.toml` or `stats.csv`, in a folder whose `map.toml` is an ite map.
[[nodiscard]] bool is_map_folder_file(const std::filesystem::path& path);

/// Refuses an output path that would overwrite an input: one of the files of `inputs` (maps are
/// given as their folder or map.toml: all the files of the map folder count), or a file of any
/// map folder. Paths are compared canonically (symbolic links, `..`).
/// @param flag names the option in the message (e.g. "--trace")
/// @throws ite::ConfigError "FLAG PATH: is ... (an input of this command); choose another file"
void refuse_overwriting_inputs(const std::filesystem::path& out, const std::string& flag,
                               const std::vector<std::filesystem::path>& inputs = {});

}  // namespace ite::app
