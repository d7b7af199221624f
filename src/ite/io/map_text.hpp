#pragma once

#include <filesystem>
#include <string>

#include "ite/io/map_io.hpp"

namespace ite::io {

/// The 2015 text archive layout (sferes2/ITE code): one line per elite, whitespace-separated:
/// the raw descriptor values, the fitness, then the genome.
/// @param map elites are written in cell order
/// @returns the text
[[nodiscard]] std::string to_ite2015_text(const MapFile& map);

/// Reads a 2015 text archive into a map on `cells`: every line that is not blank once its
/// comment ('#' to the end of the line) is removed must hold descriptor_dim + 1 + genome_dim
/// numbers (`ite::parse_real`'s grammar), the descriptor values inside the cells' box. Evaluation indices are the line numbers (the 2015
/// files do not record them).
/// @throws ite::IoError if the file cannot be read; ite::ConfigError naming path:line and the
///         value when a line is malformed, a value is out of range or two lines fall in one cell
[[nodiscard]] MapFile read_ite2015_text(const std::filesystem::path& path, qd::CellSpace cells,
                                        std::size_t genome_dim, MapInfo info);

/// CSV for pandas & co.: a header row, then one row per elite in cell order:
/// cell_index, evaluation_index, fitness, d0.., p0..
[[nodiscard]] std::string to_csv(const MapFile& map);

}  // namespace ite::io
