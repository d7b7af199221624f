#include "ite/io/map_text.hpp"

#include "ite/io/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <sstream>
#include <utility>

#include "ite/core/error.hpp"
#include "ite/core/number.hpp"

namespace ite::io {

namespace {

std::size_t descriptor_dim_of(const qd::CellSpace& cells) {
  return std::visit([](const auto& c) { return c.num_dims(); }, cells);
}

}  // namespace

std::string to_ite2015_text(const MapFile& map) {
  std::string out;
  for (const qd::Elite& e : map.elites) {
    for (double d : e.descriptor) {
      out += fmt::format("{} ", d);
    }
    out += fmt::format("{}", e.fitness);
    for (double g : e.genome) {
      out += fmt::format(" {}", g);
    }
    out += '\n';
  }
  return out;
}

MapFile read_ite2015_text(const std::filesystem::path& path, qd::CellSpace cells,
                          std::size_t genome_dim, MapInfo info) {
  std::ifstream in(path);
  if (!in) {
    throw IoError(fmt::format("{}: cannot open the 2015 archive", path.string()));
  }
  const std::size_t descriptor_dim = descriptor_dim_of(cells);
  const std::size_t expected = descriptor_dim + 1 + genome_dim;
  qd::Archive archive(cells, qd::ArchiveConfig{qd::InsertionRule::kElitist, 0.0, -1.0});
  std::vector<int> line_of_cell(static_cast<std::size_t>(archive.num_cells()), 0);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    line.resize(strip_comment(line).size());  // '#' starts a comment anywhere on a line
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) {
      continue;
    }
    std::istringstream s(line);
    std::vector<double> values;
    std::string tok;
    while (s >> tok) {
      const std::optional<double> v = parse_real(tok);
      if (!v) {
        throw ConfigError(fmt::format("{}:{}: value {} ('{}') is not a finite number",
                                      path.string(), number, values.size() + 1,
                                      quote_for_message(tok)));
      }
      values.push_back(*v);
    }
    if (values.size() != expected) {
      throw ConfigError(fmt::format("{}:{}: found {} numbers, expected {} ({} descriptor values, "
                                    "the fitness, {} parameters)",
                                    path.string(), number, values.size(), expected,
                                    descriptor_dim, genome_dim));
    }
    const std::span<const double> descriptor(values.data(), descriptor_dim);
    const double fitness = values[descriptor_dim];
    const std::span<const double> genome(values.data() + descriptor_dim + 1, genome_dim);
    for (std::size_t k = 0; k < genome_dim; ++k) {
      if (genome[k] < 0.0 || genome[k] > 1.0) {
        throw ConfigError(fmt::format("{}:{}: parameter p{} = {}, expected a number in [0, 1]",
                                      path.string(), number, k, genome[k]));
      }
    }
    // a value outside the cells' box would land in a clamped cell and be exported as it is
    const auto [lower, upper] = std::visit(
        [](const auto& c) {
          using T = std::decay_t<decltype(c)>;
          if constexpr (std::is_same_v<T, qd::Grid>) {
            return std::pair(c.config().lower, c.config().upper);
          } else {
            return std::pair(c.lower(), c.upper());
          }
        },
        cells);
    for (std::size_t k = 0; k < descriptor_dim; ++k) {
      if (!(descriptor[k] >= lower[k] && descriptor[k] <= upper[k])) {
        throw ConfigError(fmt::format("{}:{}: descriptor value d{} = {}, expected a number in "
                                      "[{}, {}]",
                                      path.string(), number, k, descriptor[k], lower[k],
                                      upper[k]));
      }
    }
    const auto cell = archive.index_of(descriptor);
    if (!cell) {
      throw ConfigError(fmt::format("{}:{}: the descriptor has no cell", path.string(), number));
    }
    int& previous = line_of_cell[static_cast<std::size_t>(*cell)];
    if (previous != 0) {
      throw ConfigError(fmt::format("{}:{}: falls in cell {} like line {}; a 2015 archive holds "
                                    "one elite per cell",
                                    path.string(), number, *cell, previous));
    }
    previous = number;
    (void)archive.add(genome, fitness, descriptor, static_cast<std::uint64_t>(number));
  }
  MapFile map = map_from_archive(archive, std::move(info));
  map.genome_dim = genome_dim;
  return map;
}

std::string to_csv(const MapFile& map) {
  const std::size_t descriptor_dim = descriptor_dim_of(map.cells);
  std::vector<std::string> columns{"cell_index", "evaluation_index", "fitness"};
  for (std::size_t k = 0; k < descriptor_dim; ++k) {
    columns.push_back(fmt::format("d{}", k));
  }
  for (std::size_t k = 0; k < map.genome_dim; ++k) {
    columns.push_back(fmt::format("p{}", k));
  }
  CsvWriter table(std::move(columns), "the CSV of a map");
  for (const qd::Elite& e : map.elites) {
    CsvRow row;
    row.add(e.cell_index).add(e.evaluation_index).add(e.fitness);
    table.write(row.add_all(e.descriptor).add_all(e.genome));
  }
  return table.text();
}

}  // namespace ite::io
