#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "ite/core/error.hpp"
#include "ite/qd/evaluator.hpp"

namespace ite::app {

/// Thrown when a run stopped on SIGINT/SIGTERM after writing its checkpoint.
class Interrupted : public Error {
 public:
  Interrupted() : Error("interrupted") {}
};

/// Evaluation of a batch across the processes of an MPI job (rank 0 owns the archive and the
/// variation; every rank evaluates its share of each batch with its own threads), or in this
/// process alone when not started by mpirun/srun.
class Distributed {
 public:
  /// evaluates genomes[indices[k]] into out[k]; stops early when the stop flag is set
  using LocalEvaluate = std::function<void(const std::vector<std::vector<double>>& genomes,
                                           std::span<const std::size_t> indices,
                                           std::vector<qd::Evaluation>& out)>;

  /// Initialises MPI when the process was launched by an MPI launcher (OMPI_COMM_WORLD_SIZE,
  /// PMIX_RANK or PMI_RANK in the environment); otherwise a single process.
  Distributed(int* argc, char*** argv);
  Distributed(const Distributed&) = delete;
  Distributed& operator=(const Distributed&) = delete;
  Distributed(Distributed&&) = delete;
  Distributed& operator=(Distributed&&) = delete;
  ~Distributed();

  [[nodiscard]] bool is_root() const { return rank_ == 0; }
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }

  /// Rank 0: evaluates a batch; rank r evaluates the genomes i with i mod size == r, so the
  /// results do not depend on the number of ranks.
  /// @returns false when some rank stopped early (the batch must be discarded)
  /// @param descriptor_dim size of every evaluation's descriptor
  bool evaluate(const std::vector<std::vector<double>>& genomes, std::size_t descriptor_dim,
                std::vector<qd::Evaluation>& out, const LocalEvaluate& local,
                const std::atomic<bool>& stop);

  /// Ranks other than 0: evaluate batches until rank 0 calls `stop()`.
  void serve(const LocalEvaluate& local, const std::atomic<bool>& stop);

  /// Rank 0: releases the other ranks from `serve()`.
  void stop();

  /// Waits until every rank gets here (MPI_Barrier), or returns at once alone.
  void barrier();

  /// Ends the whole job after an error on one rank (MPI_Abort), or does nothing alone.
  void abort(int code);

 private:
  void evaluate_share(const std::vector<std::vector<double>>& genomes, std::size_t descriptor_dim,
                      const LocalEvaluate& local, const std::atomic<bool>& stop,
                      std::vector<double>& records);

  bool mpi_{false};
  bool stopped_{false};
  int rank_{0};
  int size_{1};
};

}  // namespace ite::app
