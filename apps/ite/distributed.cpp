#include "apps/ite/distributed.hpp"

#include <mpi.h>

#include <cstdint>
#include <cstdlib>

namespace ite::app {

namespace {

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr
         || std::getenv("PMI_RANK") != nullptr;
}

// a result travels as [done, valid, fitness, descriptor...]
constexpr std::size_t kRecordHead = 3;

}  // namespace

Distributed::Distributed(int* argc, char*** argv) {
  if (!launched_by_mpi()) {
    return;
  }
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Distributed::~Distributed() {
  if (mpi_) {
    if (is_root() && !stopped_ && size_ > 1) {
      // rank 0 leaves without releasing the others (an error): end the job
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
    MPI_Finalize();
  }
}

void Distributed::barrier() {
  if (mpi_ && size_ > 1) {
    MPI_Barrier(MPI_COMM_WORLD);
  }
}

void Distributed::abort(int code) {
  if (mpi_ && size_ > 1) {
    MPI_Abort(MPI_COMM_WORLD, code);
  }
}

void Distributed::evaluate_share(const std::vector<std::vector<double>>& genomes,
                                 std::size_t descriptor_dim, const LocalEvaluate& local,
                                 const std::atomic<bool>& stop, std::vector<double>& records) {
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(rank_); i < genomes.size();
       i += static_cast<std::size_t>(size_)) {
    mine.push_back(i);
  }
  std::vector<qd::Evaluation> results(mine.size());
  std::vector<char> done(mine.size(), 0);
  local(genomes, mine, results);
  const std::size_t width = kRecordHead + descriptor_dim;
  records.assign(mine.size() * width, 0.0);
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const qd::Evaluation& e = results[k];
    // an evaluation that was skipped after a stop request has an empty descriptor
    const bool complete = !e.descriptor.empty() || !e.reason.empty();
    double* r = &records[k * width];
    r[0] = (complete && !stop.load()) ? 1.0 : 0.0;
    r[1] = e.valid ? 1.0 : 0.0;
    r[2] = e.fitness;
    for (std::size_t d = 0; d < descriptor_dim && d < e.descriptor.size(); ++d) {
      r[kRecordHead + d] = e.descriptor[d];
    }
  }
}

bool Distributed::evaluate(const std::vector<std::vector<double>>& genomes,
                           std::size_t descriptor_dim, std::vector<qd::Evaluation>& out,
                           const LocalEvaluate& local, const std::atomic<bool>& stop) {
  out.assign(genomes.size(), qd::Evaluation{});
  if (!mpi_ || size_ == 1) {
    std::vector<std::size_t> all(genomes.size());
    for (std::size_t i = 0; i < all.size(); ++i) {
      all[i] = i;
    }
    local(genomes, all, out);
    if (stop.load()) {
      return false;
    }
    for (const qd::Evaluation& e : out) {
      if (e.descriptor.empty() && e.reason.empty()) {
        return false;  // skipped
      }
    }
    return true;
  }
  // header: number of genomes, genome size, descriptor size
  std::uint64_t header[3] = {genomes.size(), genomes.empty() ? 0 : genomes[0].size(),
                             descriptor_dim};
  MPI_Bcast(header, 3, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::vector<double> flat;
  flat.reserve(genomes.size() * header[1]);
  for (const auto& g : genomes) {
    flat.insert(flat.end(), g.begin(), g.end());
  }
  MPI_Bcast(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  std::vector<double> mine;
  evaluate_share(genomes, descriptor_dim, local, stop, mine);
  // gather every rank's records
  const std::size_t width = kRecordHead + descriptor_dim;
  std::vector<int> counts(static_cast<std::size_t>(size_));
  std::vector<int> offsets(static_cast<std::size_t>(size_));
  int offset = 0;
  for (int r = 0; r < size_; ++r) {
    const std::size_t n = genomes.size() > static_cast<std::size_t>(r)
                              ? (genomes.size() - static_cast<std::size_t>(r) + size_ - 1) /
                                    static_cast<std::size_t>(size_)
                              : 0;
    counts[static_cast<std::size_t>(r)] = static_cast<int>(n * width);
    offsets[static_cast<std::size_t>(r)] = offset;
    offset += counts[static_cast<std::size_t>(r)];
  }
  std::vector<double> all(static_cast<std::size_t>(offset));
  MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, all.data(), counts.data(),
              offsets.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
  bool complete = !stop.load();
  for (int r = 0; r < size_; ++r) {
    const double* base = all.data() + offsets[static_cast<std::size_t>(r)];
    const std::size_t n = static_cast<std::size_t>(counts[static_cast<std::size_t>(r)]) / width;
    for (std::size_t k = 0; k < n; ++k) {
      const double* rec = base + k * width;
      const std::size_t i = static_cast<std::size_t>(r) + k * static_cast<std::size_t>(size_);
      complete = complete && rec[0] == 1.0;
      qd::Evaluation& e = out[i];
      e.valid = rec[1] == 1.0;
      e.fitness = rec[2];
      e.descriptor.assign(rec + kRecordHead, rec + width);
      if (!e.valid) {
        e.reason = "died or invalid (on rank " + std::to_string(r) + ")";
      }
    }
  }
  return complete;
}

void Distributed::serve(const LocalEvaluate& local, const std::atomic<bool>& stop) {
  while (true) {
    std::uint64_t header[3] = {0, 0, 0};
    MPI_Bcast(header, 3, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    if (header[0] == 0) {
      return;  // rank 0 is done
    }
    std::vector<double> flat(header[0] * header[1]);
    MPI_Bcast(flat.data(), static_cast<int>(flat.size()), MPI_DOUBLE, 0, MPI_COMM_WORLD);
    std::vector<std::vector<double>> genomes(header[0]);
    for (std::size_t i = 0; i < genomes.size(); ++i) {
      genomes[i].assign(flat.begin() + static_cast<long>(i * header[1]),
                        flat.begin() + static_cast<long>((i + 1) * header[1]));
    }
    std::vector<double> mine;
    evaluate_share(genomes, header[2], local, stop, mine);
    MPI_Gatherv(mine.data(), static_cast<int>(mine.size()), MPI_DOUBLE, nullptr, nullptr,
                nullptr, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  }
}

void Distributed::stop() {
  if (stopped_) {
    return;
  }
  stopped_ = true;
  if (mpi_ && size_ > 1 && is_root()) {
    std::uint64_t header[3] = {0, 0, 0};
    MPI_Bcast(header, 3, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  }
}

}  // namespace ite::app
