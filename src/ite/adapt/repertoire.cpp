#include "ite/adapt/repertoire.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ite/core/check.hpp"
#include "ite/core/number.hpp"

namespace ite::adapt {
namespace {

constexpr std::uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ULL;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

void hash_word(std::uint64_t& hash, std::uint64_t word) {
  hash = (hash ^ word) * kFnvPrime;
}

void hash_double(std::uint64_t& hash, double value) {
  hash_word(hash, std::bit_cast<std::uint64_t>(value));
}

void check_entry_index(std::int64_t entry_index, std::int64_t num_entries, const char* where) {
  ITE_CHECK(entry_index >= 0 && entry_index < num_entries,
            std::string(where) + ": entry_index = " + std::to_string(entry_index)
                + ", expected in [0, " + std::to_string(num_entries) + ")");
}

}  // namespace

Repertoire::Repertoire(Eigen::MatrixXd descriptors,
                       Eigen::VectorXd priors,
                       GenomeMatrix genomes,
                       std::vector<std::int64_t> cell_indices)
    : descriptors_(std::move(descriptors)),
      priors_(std::move(priors)),
      genomes_(std::move(genomes)),
      cell_indices_(std::move(cell_indices)) {
  const Eigen::Index n = descriptors_.rows();
  ITE_CHECK(n >= 1 && descriptors_.cols() >= 1, "Repertoire: descriptors are " + std::to_string(n)
                                                    + " x " + std::to_string(descriptors_.cols())
                                                    + ", expected at least one entry and one "
                                                    + "dimension");
  ITE_CHECK(priors_.size() == n && genomes_.rows() == n
                && static_cast<Eigen::Index>(cell_indices_.size()) == n,
            "Repertoire: " + std::to_string(n) + " descriptors, " + std::to_string(priors_.size())
                + " priors, " + std::to_string(genomes_.rows()) + " genomes and "
                + std::to_string(cell_indices_.size()) + " cell indices, expected one of each "
                + "per entry");
  for (Eigen::Index i = 0; i < n; ++i) {
    ITE_CHECK(
        descriptors_.row(i).allFinite() && std::isfinite(priors_(i)) && genomes_.row(i).allFinite(),
        "Repertoire: entry " + std::to_string(i) + " (prior " + format_number(priors_(i))
            + ") has a non-finite descriptor, prior or genome value, expected finite values");
    ITE_CHECK(cell_indices_[static_cast<std::size_t>(i)] >= 0,
              "Repertoire: entry " + std::to_string(i) + " has cell_index "
                  + std::to_string(cell_indices_[static_cast<std::size_t>(i)]) + ", expected >= 0");
  }

  // (cell, entry) sorted by cell: the lookup table, and the check that cells are distinct
  entry_by_cell_.reserve(cell_indices_.size());
  for (std::size_t i = 0; i < cell_indices_.size(); ++i) {
    entry_by_cell_.emplace_back(cell_indices_[i], static_cast<std::int64_t>(i));
  }
  std::sort(entry_by_cell_.begin(), entry_by_cell_.end());
  for (std::size_t i = 1; i < entry_by_cell_.size(); ++i) {
    ITE_CHECK(entry_by_cell_[i].first != entry_by_cell_[i - 1].first,
              "Repertoire: entries " + std::to_string(entry_by_cell_[i - 1].second) + " and "
                  + std::to_string(entry_by_cell_[i].second) + " share cell_index "
                  + std::to_string(entry_by_cell_[i].first) + ", expected distinct cells");
  }

  std::uint64_t hash = kFnvOffsetBasis;
  hash_word(hash, static_cast<std::uint64_t>(n));
  hash_word(hash, static_cast<std::uint64_t>(descriptors_.cols()));
  hash_word(hash, static_cast<std::uint64_t>(genomes_.cols()));
  for (Eigen::Index i = 0; i < n; ++i) {
    hash_word(hash, static_cast<std::uint64_t>(cell_indices_[static_cast<std::size_t>(i)]));
    for (Eigen::Index k = 0; k < descriptors_.cols(); ++k) {
      hash_double(hash, descriptors_(i, k));
    }
    hash_double(hash, priors_(i));
    for (Eigen::Index k = 0; k < genomes_.cols(); ++k) {
      hash_double(hash, genomes_(i, k));
    }
  }
  fingerprint_ = hash;
}

Repertoire Repertoire::from_elites(std::span<const qd::Elite> elites) {
  ITE_CHECK(!elites.empty(), "Repertoire::from_elites: no elites, expected at least one");
  const std::size_t input_dim = elites.front().descriptor.size();
  const std::size_t genome_dim = elites.front().genome.size();
  const auto n = static_cast<Eigen::Index>(elites.size());
  Eigen::MatrixXd descriptors(n, static_cast<Eigen::Index>(input_dim));
  Eigen::VectorXd priors(n);
  GenomeMatrix genomes(n, static_cast<Eigen::Index>(genome_dim));
  std::vector<std::int64_t> cells(elites.size());
  for (std::size_t i = 0; i < elites.size(); ++i) {
    const qd::Elite& elite = elites[i];
    ITE_CHECK(elite.descriptor.size() == input_dim && elite.genome.size() == genome_dim,
              "Repertoire::from_elites: elite " + std::to_string(i) + " (cell "
                  + std::to_string(elite.cell_index) + ") has a descriptor of size "
                  + std::to_string(elite.descriptor.size()) + " and a genome of size "
                  + std::to_string(elite.genome.size()) + ", expected " + std::to_string(input_dim)
                  + " and " + std::to_string(genome_dim) + " like elite 0");
    const auto row = static_cast<Eigen::Index>(i);
    for (std::size_t k = 0; k < input_dim; ++k) {
      descriptors(row, static_cast<Eigen::Index>(k)) = elite.descriptor[k];
    }
    for (std::size_t k = 0; k < genome_dim; ++k) {
      genomes(row, static_cast<Eigen::Index>(k)) = elite.genome[k];
    }
    priors(row) = elite.fitness;
    cells[i] = elite.cell_index;
  }
  return {std::move(descriptors), std::move(priors), std::move(genomes), std::move(cells)};
}

Repertoire Repertoire::from_archive(const qd::Archive& archive) {
  ITE_CHECK(archive.num_elites() > 0,
            "Repertoire::from_archive: the archive is empty, expected at least one elite");
  std::vector<qd::Elite> elites;
  elites.reserve(static_cast<std::size_t>(archive.num_elites()));
  archive.for_each_elite([&elites](const qd::Elite& elite) { elites.push_back(elite); });
  return from_elites(elites);
}

Repertoire Repertoire::with_constant_prior(double prior) const {
  ITE_CHECK(std::isfinite(prior), "Repertoire::with_constant_prior: prior = " + format_number(prior)
                                      + ", expected finite");
  return {descriptors_, Eigen::VectorXd::Constant(priors_.size(), prior), genomes_, cell_indices_};
}

std::vector<double> Repertoire::descriptor(std::int64_t entry_index) const {
  check_entry_index(entry_index, num_entries(), "Repertoire::descriptor");
  std::vector<double> out(static_cast<std::size_t>(descriptors_.cols()));
  for (Eigen::Index k = 0; k < descriptors_.cols(); ++k) {
    out[static_cast<std::size_t>(k)] = descriptors_(entry_index, k);
  }
  return out;
}

std::span<const double> Repertoire::genome(std::int64_t entry_index) const {
  check_entry_index(entry_index, num_entries(), "Repertoire::genome");
  return {genomes_.data() + entry_index * genomes_.cols(),
          static_cast<std::size_t>(genomes_.cols())};
}

double Repertoire::prior(std::int64_t entry_index) const {
  check_entry_index(entry_index, num_entries(), "Repertoire::prior");
  return priors_(entry_index);
}

std::int64_t Repertoire::cell_index(std::int64_t entry_index) const {
  check_entry_index(entry_index, num_entries(), "Repertoire::cell_index");
  return cell_indices_[static_cast<std::size_t>(entry_index)];
}

std::optional<std::int64_t> Repertoire::entry_of_cell(std::int64_t cell_index) const {
  const auto it = std::lower_bound(entry_by_cell_.begin(), entry_by_cell_.end(), cell_index,
                                   [](const std::pair<std::int64_t, std::int64_t>& item,
                                      std::int64_t cell) { return item.first < cell; });
  if (it == entry_by_cell_.end() || it->first != cell_index) {
    return std::nullopt;
  }
  return it->second;
}

std::int64_t Repertoire::best_entry() const {
  Eigen::Index best = 0;
  for (Eigen::Index i = 1; i < priors_.size(); ++i) {
    if (priors_(i) > priors_(best)) {
      best = i;
    }
  }
  return best;
}

}  // namespace ite::adapt
