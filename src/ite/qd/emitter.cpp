#include "ite/qd/emitter.hpp"

#include <string>

#include "ite/core/check.hpp"

namespace ite::qd {

void Emitter::restore_state(const std::string& text) {
  ITE_CHECK(text.empty(), "Emitter::restore_state: this emitter has no state, got "
                              + std::to_string(text.size())
                              + " characters (a checkpoint of another emitter?)");
}

void check_parent_archive(const Archive& archive, std::size_t genome_dim, const char* where) {
  ITE_CHECK(archive.num_elites() > 0, std::string(where) + ": the archive is empty, expected "
                                          "at least one elite to draw parents from");
  ITE_CHECK(archive.genome_dim() == genome_dim,
            std::string(where) + ": the archive's genomes have "
                + std::to_string(archive.genome_dim()) + " entries, expected "
                + std::to_string(genome_dim) + " (the emitter's genome_dim)");
}

ParentSampler::ParentSampler(const Archive& archive)
    : archive_(&archive), filled_(archive.filled_cells()) {
  ITE_CHECK(!filled_.empty(), "ParentSampler: the archive is empty");
}

const Elite& ParentSampler::sample(Rng& rng) const {
  return *archive_->elite(filled_[rng.uniform_int(filled_.size())]);
}

}  // namespace ite::qd
