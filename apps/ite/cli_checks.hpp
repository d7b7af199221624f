#pragma once

// Checks shared by every subcommand: the thread count, output paths that must not be one of the
// inputs, and the locks of run folders and session logs.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace ite::app {

/// The validator of every `--threads` option: 0 (all hardware threads) or 1 up to
/// `max_num_threads()` (a small multiple of the hardware threads).
[[nodiscard]] CLI::Validator threads_validator();

/// The largest budget or seed of a map run: maps store them as TOML (signed 64-bit) integers.
inline constexpr std::uint64_t kMaxStoredInteger = 9223372036854775807ULL;

/// The validator of an integer flag (a seed, a budget, a count): decimal digits only (no sign,
/// no hex, not empty), in [min, max].
[[nodiscard]] CLI::Validator unsigned_flag(std::uint64_t min, std::uint64_t max);

/// The validator of a real flag: the number grammar of every text input (`ite::parse_real`:
/// decimal, no hex, no inf or nan, not empty), in [min, max], `min` itself excluded when
/// `min_open`; `what` names the quantity in the message (e.g. "degrees").
[[nodiscard]] CLI::Validator real_flag(double min, double max, bool min_open = false,
                                       const std::string& what = "a number");

/// The validator of a flag whose value must not be empty (`--target ""`).
[[nodiscard]] CLI::Validator non_empty_flag();

/// The most trials of the adaptation methods with a Gaussian process (ite, bo-noprior,
/// bo-params, the arm's bo): their GP holds n^2 numbers and each trial costs O(n^2).
inline constexpr int kMaxGpTrials = 2000;

/// @throws ite::ConfigError "--trials N: ..." when `method` keeps a Gaussian process and `trials`
///         exceeds kMaxGpTrials
void check_trials_for_method(int trials, const std::string& method);

/// Whether `path` is one of the files of a map folder: its `map.toml`, a `map.*.bin` payload,
/// or a run's `config.toml` or `stats.csv`, in a folder whose `map.toml` is an ite map.
[[nodiscard]] bool is_map_folder_file(const std::filesystem::path& path);

/// Refuses an output path that would overwrite an input: one of the files of `inputs` (maps are
/// given as their folder or map.toml: all the files of the map folder count), or a file of any
/// map folder. Paths are compared canonically (symbolic links, `..`).
/// @param flag names the option in the message (e.g. "--trace")
/// @throws ite::ConfigError "FLAG PATH: is ... (an input of this command); choose another file"
void refuse_overwriting_inputs(const std::filesystem::path& out,
                               const std::string& flag,
                               const std::vector<std::filesystem::path>& inputs = {});

}  // namespace ite::app
