#pragma once

// Shared by the three translation units of the extension ite._ite (docs/python.md): numpy
// conversions with checked shapes, and the Python-side wrapper of a map.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "ite/core/parallel.hpp"
#include "ite/io/map_io.hpp"
#include "ite/qd/archive.hpp"
#include "ite/qd/evaluator.hpp"
#include "ite/run/robot.hpp"

namespace ite::python {

namespace py = pybind11;

/// Any array-like converted to a C-contiguous float64 array (a copy only when needed).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// @returns `array` with numpy's writeable flag cleared
py::array read_only(py::array array);

/// A new (rows, cols) float64 array filled from `rows` vectors of `cols` values each.
py::array_t<double> matrix_from_rows(const std::vector<std::vector<double>>& rows,
                                     std::size_t cols);

/// A new 1-D float64 array.
py::array_t<double> vector_array(const std::vector<double>& values);

/// Checks that `array` is 2-D with `cols` columns (any number of rows unless `rows` is given)
/// and copies its rows; `what` names the argument in the message ("MapElites.tell: descriptors").
/// @param allow_nan false: a NaN or infinite value raises ValueError naming its row and column
/// @throws py::value_error on a wrong shape or a non-finite value
std::vector<std::vector<double>> rows_of(const DoubleArray& array, std::size_t cols,
                                         std::optional<std::size_t> rows, const std::string& what,
                                         bool allow_nan);

/// Checks that `array` is 1-D (of `size` values when given) and copies it.
/// @throws py::value_error on a wrong shape or a non-finite value (unless allow_nan)
std::vector<double> values_of(const DoubleArray& array, std::optional<std::size_t> size,
                              const std::string& what, bool allow_nan);

/// A behaviour-performance map on the Python side (`ite.Map`): the file as read or built, and
/// its elites as numpy arrays, built once on first access and handed out read-only.
class Map {
 public:
  explicit Map(io::MapFile file) : file_(std::move(file)) {}

  [[nodiscard]] const io::MapFile& file() const { return file_; }

  [[nodiscard]] py::array genomes();
  [[nodiscard]] py::array descriptors();
  [[nodiscard]] py::array fitness();
  [[nodiscard]] py::array cells();
  [[nodiscard]] py::array evaluation_indices();

  [[nodiscard]] std::size_t descriptor_dim() const;

 private:
  void build_arrays();

  io::MapFile file_;
  std::optional<py::array> genomes_;
  py::array descriptors_;
  py::array fitness_;
  py::array cells_;
  py::array evaluation_indices_;
};

/// A robot of the library on the Python side (`ite.Robot`): `robots::make_robot(spec)` and a
/// pool of its evaluators, one per thread, kept between calls of `evaluate` (rebuilt when the
/// number of threads changes).
class Robot {
 public:
  explicit Robot(run::RobotSpec spec);

  [[nodiscard]] const run::Robot& get() const { return *robot_; }
  [[nodiscard]] const run::RobotSpec& spec() const { return spec_; }

  /// Evaluates the rows of `genomes` (n, genome_dim) on `threads` threads (0: all cores),
  /// without the GIL; results do not depend on the number of threads.
  /// @returns (fitness (n,), descriptors (n, descriptor_dim), valid (n,) bool, reasons: a list
  ///          of n str); NaN fitness and descriptor where not valid
  /// @throws py::value_error on a wrong shape; ValueError "Robot.evaluate: genomes[i]: MESSAGE"
  ///         with the evaluator's message for the first bad row (a value outside [0, 1], NaN)
  [[nodiscard]] py::tuple evaluate(const DoubleArray& genomes, int threads);

 private:
  run::RobotSpec spec_;
  std::unique_ptr<run::Robot> robot_;
  std::unique_ptr<WorkerPool<qd::Evaluator>> pool_;
  int pool_threads_{-1};
};

/// @returns the cell space of a Python `ite.Grid` or `ite.Cvt`
/// @throws py::type_error for anything else
qd::CellSpace cell_space_of(const py::handle& cells);

/// @returns an `ite.Grid` or `ite.Cvt` object for a cell space
py::object cell_space_object(const qd::CellSpace& cells);

/// @returns the archive settings from the Python names ("paper" | "elitist")
qd::ArchiveConfig archive_config(const std::string& insertion_rule, double epsilon,
                                 double qd_score_offset);

/// @returns the archive statistics as a dict
py::dict stats_dict(const qd::ArchiveStats& stats);

/// Sets what a map header says about its run (robot, descriptor, damage, emitter, engine,
/// physics, evaluation) in `d`: `Map.info` and a robot's `info()["map"]` share these keys.
void put_map_info(py::dict& d, const io::MapInfo& info);

/// @returns "ite VERSION (REVISION)", as maps record it
std::string code_version();

/// @returns "paper" or "elitist"
std::string insertion_rule_name(qd::InsertionRule rule);

/// @returns the elites as a dict of arrays (genomes, fitness, descriptors, cells,
///          evaluation_indices), in the given order
py::dict elite_arrays(const std::vector<qd::Elite>& elites, std::size_t genome_dim,
                      std::size_t descriptor_dim);

/// Reads a dict made by `elite_arrays` back.
/// @throws py::value_error naming the key on a missing key or a wrong shape
std::vector<qd::Elite> elites_from_arrays(const py::dict& arrays, const std::string& what);

void bind_errors(py::module_& m);
void bind_cells_and_maps(py::module_& m);
void bind_qd(py::module_& m);
void bind_adapt(py::module_& m);
void bind_robots(py::module_& m);

}  // namespace ite::python
