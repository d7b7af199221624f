// ite._ite: the extension module. This unit: the exceptions, the cells (Grid, Cvt) and Map.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl/filesystem.h>

#include "bindings/common.hpp"
#include "ite/core/error.hpp"
#include "ite/core/version.hpp"
#include "ite/io/map_text.hpp"
#include "ite/qd/cvt.hpp"
#include "ite/qd/grid.hpp"

namespace ite::python {

namespace {

// the Python classes of ite's errors (owned by the module, which keeps a reference as attributes)
PyObject* g_error = nullptr;
PyObject* g_config_error = nullptr;
PyObject* g_io_error = nullptr;
PyObject* g_sim_error = nullptr;
PyObject* g_numerical_error = nullptr;

PyObject* new_exception(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("ite.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) {
    throw py::error_already_set();
  }
  m.attr(name) = py::reinterpret_borrow<py::object>(type);  // the module's reference
  Py_DECREF(type);
  return type;
}

std::string binning_name(qd::BinningMode mode) {
  return mode == qd::BinningMode::kRound ? "round" : "uniform";
}

qd::BinningMode binning_of(const std::string& name) {
  if (name == "round") {
    return qd::BinningMode::kRound;
  }
  if (name == "uniform") {
    return qd::BinningMode::kUniform;
  }
  throw ConfigError("Grid: binning = '" + name + "', expected 'round' or 'uniform'");
}

std::size_t num_dims_of(const qd::CellSpace& cells) {
  return std::visit([](const auto& c) { return c.num_dims(); }, cells);
}

// index_of over one descriptor (d,) or many (n, d): -1 where index_of gives none (NaN, inf)
template <typename Cells>
py::object index_of(const Cells& cells, const DoubleArray& descriptors) {
  const std::size_t d = cells.num_dims();
  if (descriptors.ndim() == 1) {
    const std::vector<double> one = values_of(descriptors, d, "index_of: descriptor", true);
    const std::optional<std::int64_t> cell = cells.index_of(one);
    return py::int_(cell.value_or(-1));
  }
  const auto rows = rows_of(descriptors, d, std::nullopt, "index_of: descriptors", true);
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(rows.size()));
  auto view = out.mutable_unchecked<1>();
  {
    const py::gil_scoped_release release;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      view(static_cast<py::ssize_t>(i)) = cells.index_of(rows[i]).value_or(-1);
    }
  }
  return out;
}

std::string join(const std::vector<double>& values) {
  std::string s;
  for (double v : values) {
    s += s.empty() ? "" : ", ";
    s += py::repr(py::float_(v)).cast<std::string>();
  }
  return s;
}

py::dict info_dict(const Map& map) {
  const io::MapFile& f = map.file();
  py::dict d;
  put_map_info(d, f.info);
  d["code_version"] = f.info.code_version;
  d["created_utc"] = f.info.created_utc;
  d["seed"] = f.info.seed;
  d["evaluations"] = f.info.num_evaluations;
  d["generations"] = f.info.num_generations;
  d["elites"] = f.elites.size();
  d["genome_dim"] = f.genome_dim;
  d["descriptor_dim"] = map.descriptor_dim();
  py::dict cells;
  if (const auto* grid = std::get_if<qd::Grid>(&f.cells)) {
    cells["kind"] = "grid";
    cells["cells_per_dim"] = grid->config().cells_per_dim;
    cells["lower"] = grid->config().lower;
    cells["upper"] = grid->config().upper;
    cells["binning"] = binning_name(grid->config().binning);
    cells["num_cells"] = grid->num_cells();
  } else {
    const auto& cvt = std::get<qd::Cvt>(f.cells);
    cells["kind"] = "cvt";
    cells["num_cells"] = cvt.num_cells();
    cells["lower"] = cvt.lower();
    cells["upper"] = cvt.upper();
  }
  d["cells"] = cells;
  py::dict archive;
  archive["insertion_rule"] = insertion_rule_name(f.archive_config.insertion_rule);
  archive["epsilon"] = f.archive_config.epsilon;
  archive["qd_score_offset"] = f.archive_config.qd_score_offset;
  d["archive"] = archive;
  d["checkpoint"] = f.rng_state.has_value();
  return d;
}

// Map.from_arrays: elites from arrays, each put in the cell of its descriptor, in cell order
Map map_from_arrays(const py::handle& cells_obj, const DoubleArray& genomes,
                    const DoubleArray& fitness, const DoubleArray& descriptors,
                    const std::optional<py::array_t<std::uint64_t, py::array::forcecast>>&
                        evaluation_indices,
                    const std::string& insertion_rule, double epsilon, double qd_score_offset,
                    const std::string& robot, const std::string& descriptor_name) {
  io::MapFile f;
  f.cells = cell_space_of(cells_obj);
  f.archive_config = archive_config(insertion_rule, epsilon, qd_score_offset);
  if (genomes.ndim() != 2) {
    throw py::value_error("Map.from_arrays: genomes has " + std::to_string(genomes.ndim())
                          + " dimensions, expected 2 (n, genome_dim)");
  }
  const auto n = static_cast<std::size_t>(genomes.shape(0));
  const auto g = static_cast<std::size_t>(genomes.shape(1));
  const auto genome_rows = rows_of(genomes, g, n, "Map.from_arrays: genomes", false);
  const auto fit = values_of(fitness, n, "Map.from_arrays: fitness", false);
  const auto desc = rows_of(descriptors, num_dims_of(f.cells), n, "Map.from_arrays: descriptors",
                            false);
  std::vector<std::uint64_t> evals(n);
  if (evaluation_indices) {
    if (evaluation_indices->ndim() != 1 || static_cast<std::size_t>(evaluation_indices->size()) != n) {
      throw py::value_error("Map.from_arrays: evaluation_indices must have shape (" +
                            std::to_string(n) + ",)");
    }
    for (std::size_t i = 0; i < n; ++i) {
      evals[i] = evaluation_indices->at(static_cast<py::ssize_t>(i));
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      evals[i] = i;
    }
  }
  std::vector<qd::Elite> elites(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::optional<std::int64_t> cell =
        std::visit([&](const auto& c) { return c.index_of(desc[i]); }, f.cells);
    elites[i] = qd::Elite{genome_rows[i], fit[i], desc[i], cell.value_or(-1), evals[i]};
  }
  std::stable_sort(elites.begin(), elites.end(),
                   [](const qd::Elite& a, const qd::Elite& b) { return a.cell_index < b.cell_index; });
  for (std::size_t i = 1; i < elites.size(); ++i) {
    if (elites[i].cell_index == elites[i - 1].cell_index) {
      throw py::value_error("Map.from_arrays: the elites of evaluations " +
                            std::to_string(elites[i - 1].evaluation_index) + " and " +
                            std::to_string(elites[i].evaluation_index) + " fall in one cell (" +
                            std::to_string(elites[i].cell_index) +
                            "); a map holds one elite per cell");
    }
  }
  f.genome_dim = g;
  f.elites = std::move(elites);
  f.info.robot = robot;
  f.info.descriptor = descriptor_name;
  f.info.emitter = "";
  f.info.engine = "";
  f.info.code_version = code_version();
  f.info.num_evaluations = n;
  (void)f.to_archive();  // checks every elite against the cells
  return Map(std::move(f));
}

}  // namespace

// ---- numpy helpers ----

std::string code_version() {
  return "ite " + std::string(version()) + " (" + std::string(git_revision()) + ")";
}

void put_map_info(py::dict& d, const io::MapInfo& info) {
  d["robot"] = info.robot;
  d["descriptor"] = info.descriptor;
  d["damage"] = info.damage;
  d["emitter"] = info.emitter;
  d["engine"] = info.engine;
  d["physics"] = info.physics;
  d["evaluation"] = info.evaluation;
}

py::dict stats_dict(const qd::ArchiveStats& s) {
  py::dict d;
  d["num_elites"] = s.num_elites;
  d["coverage"] = s.coverage;
  d["best_fitness"] = s.best_fitness;
  d["mean_fitness"] = s.mean_fitness;
  d["median_fitness"] = s.median_fitness;
  d["qd_score"] = s.qd_score;
  return d;
}

py::array read_only(py::array array) {
  array.attr("flags").attr("writeable") = false;
  return array;
}

py::array_t<double> matrix_from_rows(const std::vector<std::vector<double>>& rows,
                                     std::size_t cols) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(cols)});
  double* data = out.mutable_data();
  for (const std::vector<double>& row : rows) {
    std::copy(row.begin(), row.end(), data);
    data += cols;
  }
  return out;
}

py::array_t<double> vector_array(const std::vector<double>& values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

namespace {
std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    s += (k > 0 ? ", " : "") + std::to_string(a.shape(k));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}
}  // namespace

std::vector<std::vector<double>> rows_of(const DoubleArray& array, std::size_t cols,
                                         std::optional<std::size_t> rows, const std::string& what,
                                         bool allow_nan) {
  const std::string expected =
      "(" + (rows ? std::to_string(*rows) : std::string("n")) + ", " + std::to_string(cols) + ")";
  if (array.ndim() != 2 || static_cast<std::size_t>(array.shape(1)) != cols ||
      (rows && static_cast<std::size_t>(array.shape(0)) != *rows)) {
    throw py::value_error(what + " has shape " + shape_text(array) + ", expected " + expected);
  }
  const auto n = static_cast<std::size_t>(array.shape(0));
  std::vector<std::vector<double>> out(n);
  const double* data = array.data();
  for (std::size_t i = 0; i < n; ++i) {
    out[i].assign(data + i * cols, data + (i + 1) * cols);
    if (!allow_nan) {
      for (std::size_t j = 0; j < cols; ++j) {
        if (!std::isfinite(out[i][j])) {
          throw py::value_error(what + "[" + std::to_string(i) + ", " + std::to_string(j) +
                                "] = " + py::repr(py::float_(out[i][j])).cast<std::string>() +
                                ", expected a finite number");
        }
      }
    }
  }
  return out;
}

std::vector<double> values_of(const DoubleArray& array, std::optional<std::size_t> size,
                              const std::string& what, bool allow_nan) {
  if (array.ndim() != 1 || (size && static_cast<std::size_t>(array.shape(0)) != *size)) {
    throw py::value_error(what + " has shape " + shape_text(array) + ", expected (" +
                          (size ? std::to_string(*size) : std::string("n")) + ",)");
  }
  std::vector<double> out(array.data(), array.data() + array.shape(0));
  if (!allow_nan) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!std::isfinite(out[i])) {
        throw py::value_error(what + "[" + std::to_string(i) + "] = " +
                              py::repr(py::float_(out[i])).cast<std::string>() +
                              ", expected a finite number");
      }
    }
  }
  return out;
}

// ---- Map ----

std::size_t Map::descriptor_dim() const { return num_dims_of(file_.cells); }

void Map::build_arrays() {
  if (genomes_) {
    return;
  }
  const std::size_t n = file_.elites.size();
  const std::size_t g = file_.genome_dim;
  const std::size_t d = descriptor_dim();
  py::array_t<double> genomes({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(g)});
  py::array_t<double> descriptors({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(d)});
  py::array_t<double> fitness(static_cast<py::ssize_t>(n));
  py::array_t<std::int64_t> cells(static_cast<py::ssize_t>(n));
  py::array_t<std::uint64_t> evals(static_cast<py::ssize_t>(n));
  double* gp = genomes.mutable_data();
  double* dp = descriptors.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const qd::Elite& e = file_.elites[i];
    std::copy(e.genome.begin(), e.genome.end(), gp + i * g);
    std::copy(e.descriptor.begin(), e.descriptor.end(), dp + i * d);
    fitness.mutable_data()[i] = e.fitness;
    cells.mutable_data()[i] = e.cell_index;
    evals.mutable_data()[i] = e.evaluation_index;
  }
  genomes_ = read_only(std::move(genomes));
  descriptors_ = read_only(std::move(descriptors));
  fitness_ = read_only(std::move(fitness));
  cells_ = read_only(std::move(cells));
  evaluation_indices_ = read_only(std::move(evals));
}

py::array Map::genomes() {
  build_arrays();
  return *genomes_;
}
py::array Map::descriptors() {
  build_arrays();
  return descriptors_;
}
py::array Map::fitness() {
  build_arrays();
  return fitness_;
}
py::array Map::cells() {
  build_arrays();
  return cells_;
}
py::array Map::evaluation_indices() {
  build_arrays();
  return evaluation_indices_;
}

qd::CellSpace cell_space_of(const py::handle& cells) {
  if (py::isinstance<qd::Grid>(cells)) {
    return cells.cast<const qd::Grid&>();
  }
  if (py::isinstance<qd::Cvt>(cells)) {
    return cells.cast<const qd::Cvt&>();
  }
  throw py::type_error("cells: expected an ite.Grid or an ite.Cvt, got " +
                       py::repr(py::type::of(cells)).cast<std::string>());
}

py::object cell_space_object(const qd::CellSpace& cells) {
  return std::visit([](const auto& c) { return py::cast(c); }, cells);
}

qd::ArchiveConfig archive_config(const std::string& insertion_rule, double epsilon,
                                 double qd_score_offset) {
  qd::ArchiveConfig c;
  if (insertion_rule == "paper") {
    c.insertion_rule = qd::InsertionRule::kPaper;
  } else if (insertion_rule == "elitist") {
    c.insertion_rule = qd::InsertionRule::kElitist;
  } else {
    throw ConfigError("insertion_rule = '" + insertion_rule + "', expected 'paper' or 'elitist'");
  }
  c.epsilon = epsilon;
  c.qd_score_offset = qd_score_offset;
  c.validate();
  return c;
}

std::string insertion_rule_name(qd::InsertionRule rule) {
  return rule == qd::InsertionRule::kPaper ? "paper" : "elitist";
}

py::dict elite_arrays(const std::vector<qd::Elite>& elites, std::size_t genome_dim,
                      std::size_t descriptor_dim) {
  std::vector<std::vector<double>> genomes;
  std::vector<std::vector<double>> descriptors;
  std::vector<double> fitness;
  py::array_t<std::int64_t> cells(static_cast<py::ssize_t>(elites.size()));
  py::array_t<std::uint64_t> evals(static_cast<py::ssize_t>(elites.size()));
  for (std::size_t i = 0; i < elites.size(); ++i) {
    genomes.push_back(elites[i].genome);
    descriptors.push_back(elites[i].descriptor);
    fitness.push_back(elites[i].fitness);
    cells.mutable_data()[i] = elites[i].cell_index;
    evals.mutable_data()[i] = elites[i].evaluation_index;
  }
  py::dict d;
  d["genomes"] = matrix_from_rows(genomes, genome_dim);
  d["fitness"] = vector_array(fitness);
  d["descriptors"] = matrix_from_rows(descriptors, descriptor_dim);
  d["cells"] = cells;
  d["evaluation_indices"] = evals;
  return d;
}

std::vector<qd::Elite> elites_from_arrays(const py::dict& arrays, const std::string& what) {
  for (const char* key : {"genomes", "fitness", "descriptors", "cells", "evaluation_indices"}) {
    if (!arrays.contains(key)) {
      throw py::value_error(what + ": missing '" + key + "'");
    }
  }
  const auto genomes = arrays["genomes"].cast<DoubleArray>();
  const auto descriptors = arrays["descriptors"].cast<DoubleArray>();
  if (genomes.ndim() != 2 || descriptors.ndim() != 2) {
    throw py::value_error(what + ": genomes and descriptors must be 2-D arrays");
  }
  const auto n = static_cast<std::size_t>(genomes.shape(0));
  const auto g = rows_of(genomes, static_cast<std::size_t>(genomes.shape(1)), n,
                         what + ": genomes", false);
  const auto d = rows_of(descriptors, static_cast<std::size_t>(descriptors.shape(1)), n,
                         what + ": descriptors", false);
  const auto f = values_of(arrays["fitness"].cast<DoubleArray>(), n, what + ": fitness", false);
  const auto cells = arrays["cells"].cast<py::array_t<std::int64_t, py::array::forcecast>>();
  const auto evals =
      arrays["evaluation_indices"].cast<py::array_t<std::uint64_t, py::array::forcecast>>();
  if (cells.ndim() != 1 || static_cast<std::size_t>(cells.size()) != n || evals.ndim() != 1 ||
      static_cast<std::size_t>(evals.size()) != n) {
    throw py::value_error(what + ": cells and evaluation_indices must have shape (" +
                          std::to_string(n) + ",)");
  }
  std::vector<qd::Elite> elites(n);
  for (std::size_t i = 0; i < n; ++i) {
    elites[i] = qd::Elite{g[i], f[i], d[i], cells.at(static_cast<py::ssize_t>(i)),
                          evals.at(static_cast<py::ssize_t>(i))};
  }
  return elites;
}

// ---- bindings ----

void bind_errors(py::module_& m) {
  const py::object runtime_error = py::reinterpret_borrow<py::object>(PyExc_RuntimeError);
  g_error = new_exception(m, "Error",
                          "Base of the errors ite raises at a boundary (ite::Error).",
                          py::make_tuple(runtime_error));
  const py::object base = py::reinterpret_borrow<py::object>(g_error);
  g_config_error = new_exception(
      m, "ConfigError",
      "A configuration value is wrong (ite::ConfigError); the message names field, value and "
      "expectation.",
      py::make_tuple(base, py::reinterpret_borrow<py::object>(PyExc_ValueError)));
  g_io_error = new_exception(
      m, "IoError", "A file could not be read or written, or is malformed (ite::IoError).",
      py::make_tuple(base, py::reinterpret_borrow<py::object>(PyExc_OSError)));
  g_sim_error = new_exception(m, "SimError",
                              "The physics engine failed outside an evaluation (ite::SimError).",
                              py::make_tuple(base));
  g_numerical_error = new_exception(
      m, "NumericalError",
      "A numerical procedure failed, e.g. lost positive definiteness (ite::NumericalError).",
      py::make_tuple(base, py::reinterpret_borrow<py::object>(PyExc_ArithmeticError)));
  // std::invalid_argument (ITE_CHECK) is pybind11's ValueError already
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) {
        std::rethrow_exception(p);
      }
    } catch (const ConfigError& e) {
      PyErr_SetString(g_config_error, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(g_io_error, e.what());
    } catch (const SimError& e) {
      PyErr_SetString(g_sim_error, e.what());
    } catch (const NumericalError& e) {
      PyErr_SetString(g_numerical_error, e.what());
    } catch (const Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });
}

void bind_cells_and_maps(py::module_& m) {
  py::class_<qd::Grid>(m, "Grid", R"(A regular grid of cells over a box of descriptor space.

Grid(cells_per_dim, lower, upper, binning="round"): binning "round" is the paper's
(cell = round(t (n - 1)), t = (d - lower) / (upper - lower)), "uniform" n equal bins.
Cells are numbered row-major (first dimension slowest). Values outside the box go to the
border cells.)")
      .def(py::init([](std::vector<int> cells_per_dim, std::vector<double> lower,
                       std::vector<double> upper, const std::string& binning) {
             return qd::Grid(qd::GridConfig{std::move(cells_per_dim), std::move(lower),
                                            std::move(upper), binning_of(binning)});
           }),
           py::arg("cells_per_dim"), py::arg("lower"), py::arg("upper"),
           py::arg("binning") = "round")
      .def_static("hexapod_duty", &qd::Grid::hexapod_duty,
                  "The paper's hexapod grid: 6 duty factors x 5 cells on [0, 1], round binning.")
      .def_property_readonly("cells_per_dim", [](const qd::Grid& g) { return g.config().cells_per_dim; })
      .def_property_readonly("lower", [](const qd::Grid& g) { return g.config().lower; })
      .def_property_readonly("upper", [](const qd::Grid& g) { return g.config().upper; })
      .def_property_readonly("binning", [](const qd::Grid& g) { return binning_name(g.config().binning); })
      .def_property_readonly("num_dims", &qd::Grid::num_dims)
      .def_property_readonly("num_cells", &qd::Grid::num_cells)
      .def("index_of", &index_of<qd::Grid>, py::arg("descriptors"),
           "Cell index of a descriptor (d,) -> int, or of rows (n, d) -> int64 array; -1 for a "
           "NaN or infinite descriptor.")
      .def("cell_centre", [](const qd::Grid& g, std::int64_t i) { return vector_array(g.cell_centre(i)); },
           py::arg("cell_index"))
      .def("multi_index", &qd::Grid::multi_index, py::arg("cell_index"))
      .def("__repr__", [](const qd::Grid& g) {
        std::string cells;
        for (int c : g.config().cells_per_dim) {
          cells += cells.empty() ? "" : ", ";
          cells += std::to_string(c);
        }
        return "ite.Grid(cells_per_dim=[" + cells + "], lower=[" + join(g.config().lower) +
               "], upper=[" + join(g.config().upper) + "], binning='" +
               binning_name(g.config().binning) + "')";
      });

  py::class_<qd::Cvt>(m, "Cvt", R"(Cells given by centroids (a centroidal Voronoi tessellation).

Cvt(num_centroids, lower, upper, num_samples=100000, num_iterations=20, seed=0, threads=1)
runs Lloyd's algorithm on uniform samples (deterministic for a seed, whatever the threads);
Cvt.from_centroids(centroids, lower, upper) takes saved centroids.)")
      .def(py::init([](int num_centroids, std::vector<double> lower, std::vector<double> upper,
                       int num_samples, int num_iterations, std::uint64_t seed, int threads) {
             const qd::CvtConfig config{num_centroids, std::move(lower), std::move(upper),
                                        num_samples, num_iterations, seed};
             const py::gil_scoped_release release;
             return qd::Cvt::build(config, threads);
           }),
           py::arg("num_centroids"), py::arg("lower"), py::arg("upper"),
           py::arg("num_samples") = 100000, py::arg("num_iterations") = 20, py::arg("seed") = 0,
           py::arg("threads") = 1)
      .def_static("from_centroids",
                  [](const DoubleArray& centroids, std::vector<double> lower,
                     std::vector<double> upper) {
                    const auto rows = rows_of(centroids, lower.size(), std::nullopt,
                                              "Cvt.from_centroids: centroids", false);
                    std::vector<double> flat;
                    for (const auto& r : rows) {
                      flat.insert(flat.end(), r.begin(), r.end());
                    }
                    return qd::Cvt(std::move(flat), std::move(lower), std::move(upper));
                  },
                  py::arg("centroids"), py::arg("lower"), py::arg("upper"))
      .def_property_readonly("centroids", [](const qd::Cvt& c) {
        py::array_t<double> out({c.num_cells(), static_cast<py::ssize_t>(c.num_dims())});
        std::copy(c.centroids().begin(), c.centroids().end(), out.mutable_data());
        return out;
      })
      .def_property_readonly("lower", &qd::Cvt::lower)
      .def_property_readonly("upper", &qd::Cvt::upper)
      .def_property_readonly("num_dims", &qd::Cvt::num_dims)
      .def_property_readonly("num_cells", &qd::Cvt::num_cells)
      .def("index_of", &index_of<qd::Cvt>, py::arg("descriptors"),
           "Cell (nearest centroid) of a descriptor (d,) -> int, or of rows (n, d) -> int64 "
           "array; -1 for a NaN or infinite descriptor.")
      .def("cell_centre", [](const qd::Cvt& c, std::int64_t i) { return vector_array(c.cell_centre(i)); },
           py::arg("cell_index"))
      .def("__repr__", [](const qd::Cvt& c) {
        return "ite.Cvt(num_cells=" + std::to_string(c.num_cells()) + ", lower=[" +
               join(c.lower()) + "], upper=[" + join(c.upper()) + "])";
      });

  py::class_<Map>(m, "Map", R"(A behaviour-performance map (docs/map_format.md).

Map.load(path) reads a map directory (or its map.toml); map.save(path) writes one with the same
crash-safe writer as ite map. The elites, in cell order, are numpy arrays built once when first
accessed and returned read-only (copy them to modify): genomes (n, genome_dim), descriptors
(n, descriptor_dim), fitness (n,), cells (n,) int64 cell indices, evaluation_indices (n,).)")
      .def_static("load",
                  [](const std::filesystem::path& path) {
                    io::MapFile f;
                    {
                      const py::gil_scoped_release release;
                      f = io::read_map(path);
                    }
                    return Map(std::move(f));
                  },
                  py::arg("path"), "Reads a map written by ite map or Map.save.")
      .def("save",
           [](const Map& map, const std::filesystem::path& path) {
             const py::gil_scoped_release release;
             io::write_map(path, map.file());
           },
           py::arg("path"),
           "Writes path/map.toml and its payload atomically (creates the directory).")
      .def_static("import_2015",
                  [](const std::filesystem::path& path, const py::object& cells,
                     std::size_t genome_dim, const std::string& robot,
                     const std::string& descriptor, const std::string& damage) {
                    const qd::CellSpace space =
                        cells.is_none() ? qd::CellSpace{qd::Grid::hexapod_duty()} : cell_space_of(cells);
                    io::MapInfo info;
                    info.robot = robot;
                    info.descriptor = descriptor;
                    info.damage = damage;
                    info.emitter = "";
                    info.engine = "";
                    info.code_version = code_version();
                    io::MapFile f;
                    {
                      const py::gil_scoped_release release;
                      f = io::read_ite2015_text(path, space, genome_dim, info);
                    }
                    return Map(std::move(f));
                  },
                  py::arg("path"), py::arg("cells") = py::none(), py::arg("genome_dim") = 36,
                  py::arg("robot") = "hexapod", py::arg("descriptor") = "duty",
                  py::arg("damage") = "intact",
                  "Reads a 2015 text archive (descriptor, fitness, genome per line); cells "
                  "default to Grid.hexapod_duty().")
      .def_static("from_arrays", &map_from_arrays, py::arg("cells"), py::arg("genomes"),
                  py::arg("fitness"), py::arg("descriptors"),
                  py::arg("evaluation_indices") = py::none(), py::arg("insertion_rule") = "elitist",
                  py::arg("epsilon") = 0.0, py::arg("qd_score_offset") = 0.0,
                  py::arg("robot") = "custom", py::arg("descriptor") = "custom",
                  "A map from arrays: each elite goes in the cell of its descriptor (two in one "
                  "cell is an error); genes must be in [0, 1].")
      .def_property_readonly("info", &info_dict, "The map.toml header as a dict.")
      .def_property_readonly("genomes", &Map::genomes)
      .def_property_readonly("descriptors", &Map::descriptors)
      .def_property_readonly("fitness", &Map::fitness)
      .def_property_readonly("cells", &Map::cells)
      .def_property_readonly("evaluation_indices", &Map::evaluation_indices)
      .def_property_readonly("cell_space", [](const Map& map) { return cell_space_object(map.file().cells); },
                             "The map's cells: an ite.Grid or an ite.Cvt.")
      .def_property_readonly("genome_dim", [](const Map& map) { return map.file().genome_dim; })
      .def_property_readonly("descriptor_dim", &Map::descriptor_dim)
      .def_property_readonly("num_cells", [](const Map& map) {
        return std::visit([](const auto& c) { return c.num_cells(); }, map.file().cells);
      })
      .def_property_readonly("is_checkpoint", [](const Map& map) { return map.file().rng_state.has_value(); })
      .def("stats",
           [](const Map& map) { return stats_dict(map.file().to_archive().stats()); },
           "Coverage, best/mean/median fitness and QD score (with the map's qd_score_offset).")
      .def("to_csv", [](const Map& map) { return io::to_csv(map.file()); },
           "The CSV of ite map export --format csv.")
      .def("to_ite2015", [](const Map& map) { return io::to_ite2015_text(map.file()); },
           "The 2015 text layout of ite map export --format ite2015.")
      .def("__len__", [](const Map& map) { return map.file().elites.size(); })
      .def("__repr__", [](const Map& map) {
        const io::MapFile& f = map.file();
        return "ite.Map(robot='" + f.info.robot + "', descriptor='" + f.info.descriptor +
               "', elites=" + std::to_string(f.elites.size()) + ", genome_dim=" +
               std::to_string(f.genome_dim) + ", descriptor_dim=" +
               std::to_string(map.descriptor_dim()) + ")";
      });
}

}  // namespace ite::python

PYBIND11_MODULE(_ite, m) {
  m.doc() = "ite's C++ library (src/ite) for Python: maps, MAP-Elites ask/tell, M-BOA and the "
            "baselines, the library's robots and map runs. Import the package ite, not this "
            "module.";
  m.attr("__version__") = std::string(ite::version());
  m.attr("git_revision") = std::string(ite::git_revision());
  ite::python::bind_errors(m);
  ite::python::bind_cells_and_maps(m);
  ite::python::bind_qd(m);
  ite::python::bind_adapt(m);
  ite::python::bind_robots(m);
}
