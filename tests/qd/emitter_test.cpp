#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"
#include "ite/core/rng.hpp"
#include "ite/qd/archive.hpp"
#include "ite/qd/iso_line_emitter.hpp"
#include "ite/qd/mutation_emitter.hpp"
#include "ite/qd/polynomial_emitter.hpp"
#include "ite/qd/sampled_emitter.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

// statistical checks allow 5 standard errors (a correct implementation fails ~1e-6 of seeds)
constexpr double kStandardErrors = 5.0;

double binomial_tolerance(double p, double n) {
  return kStandardErrors * std::sqrt(p * (1 - p) / n);
}

// 2-D grid on the first two genes of a 3-gene genome
Archive toy_archive() {
  return Archive(Grid(GridConfig{.cells_per_dim = {10, 10},
                                 .lower = {0.0, 0.0},
                                 .upper = {1.0, 1.0},
                                 .binning = BinningMode::kUniform}));
}

void add_genome(Archive& archive, const std::vector<double>& genome) {
  const std::vector<double> descriptor{genome[0], genome[1]};
  ASSERT_EQ(archive.add(genome, 0.0, descriptor, 0), AddStatus::kNew);
}

// ---------------------------------------------------------------- SampledEmitter

SampledEmitter sampled(std::size_t genome_dim, double mutation_rate = 0.05) {
  return SampledEmitter(SampledEmitterConfig{
      .genome_dim = genome_dim, .num_values = 21, .mutation_rate = mutation_rate});
}

// the index k of a value k/20, or -1 when the value is not exactly on the 21-value grid
int grid_index(double gene) {
  const auto k = static_cast<int>(std::lround(gene * 20.0));
  return (k >= 0 && k <= 20 && gene == static_cast<double>(k) / 20.0) ? k : -1;
}

TEST(SampledEmitterTest, DefaultsAreThePapers) {
  const SampledEmitterConfig config;
  EXPECT_EQ(config.genome_dim, 36U);
  EXPECT_EQ(config.num_values, 21);
  EXPECT_EQ(config.mutation_rate, 0.05);
}

TEST(SampledEmitterTest, ValuesAreExactlyKOverTwenty) {
  const SampledEmitter emitter = sampled(36);
  for (int k = 0; k <= 20; ++k) {
    EXPECT_EQ(emitter.value(k), static_cast<double>(k) / 20.0);
  }
  EXPECT_EQ(emitter.value(1), 0.05);
  EXPECT_EQ(emitter.value(20), 1.0);
  EXPECT_THAT([&] { (void)emitter.value(21); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("k = 21, expected [0, 21)")));
}

TEST(SampledEmitterTest, RandomGenomesAreUniformOnTheTwentyOneValues) {
  const SampledEmitter emitter = sampled(36);
  Rng rng(1);
  std::vector<int> counts(21, 0);
  constexpr int kGenomes = 5000;
  for (int i = 0; i < kGenomes; ++i) {
    const std::vector<double> genome = emitter.random_genome(rng);
    ASSERT_EQ(genome.size(), 36U);
    for (const double gene : genome) {
      const int k = grid_index(gene);
      ASSERT_GE(k, 0) << "gene " << gene << " is not k/20";
      ++counts[static_cast<std::size_t>(k)];
    }
  }
  // chi-square with 20 degrees of freedom: P(X > 60) ~ 6e-6
  constexpr double kChiSquareBound = 60.0;
  const double expected = kGenomes * 36.0 / 21.0;
  double chi_square = 0.0;
  for (const int c : counts) {
    chi_square += (c - expected) * (c - expected) / expected;
  }
  EXPECT_LT(chi_square, kChiSquareBound);
}

TEST(SampledEmitterTest, EachGeneIsRedrawnWithTheMutationRate) {
  const SampledEmitter emitter = sampled(36);
  Rng rng(2);
  const std::vector<double> parent(36, 0.5);
  constexpr int kChildren = 20000;
  int changed = 0;
  std::vector<int> new_values(21, 0);
  for (int i = 0; i < kChildren; ++i) {
    const std::vector<double> child = emitter.mutate(parent, rng);
    for (const double gene : child) {
      const int k = grid_index(gene);
      ASSERT_GE(k, 0);
      if (gene != 0.5) {
        ++changed;
        ++new_values[static_cast<std::size_t>(k)];
      }
    }
  }
  // a re-drawn gene keeps its value with probability 1/21
  const double n = kChildren * 36.0;
  const double p_changed = 0.05 * 20.0 / 21.0;
  EXPECT_NEAR(changed / n, p_changed, binomial_tolerance(p_changed, n));
  // the new values are uniform over the 20 others: chi-square, 19 d.o.f., P(X > 58) ~ 7e-6
  constexpr double kChiSquareBound = 58.0;
  const double expected = changed / 20.0;
  double chi_square = 0.0;
  for (int k = 0; k <= 20; ++k) {
    if (k != 10) {
      chi_square += (new_values[static_cast<std::size_t>(k)] - expected)
                    * (new_values[static_cast<std::size_t>(k)] - expected) / expected;
    }
  }
  EXPECT_LT(chi_square, kChiSquareBound);
}

TEST(SampledEmitterTest, WithoutMutationOffspringAreCopiesOfUniformlyChosenElites) {
  Archive archive = toy_archive();
  const std::vector<std::vector<double>> elites{
      {0.0, 0.0, 0.5}, {0.5, 0.5, 0.25}, {0.95, 0.05, 1.0}};
  for (const auto& g : elites) {
    add_genome(archive, g);
  }
  SampledEmitter emitter = sampled(3, 0.0);
  Rng rng(3);
  constexpr int kBatch = 3000;
  const std::vector<std::vector<double>> batch = emitter.ask(archive, rng, kBatch);
  ASSERT_EQ(batch.size(), static_cast<std::size_t>(kBatch));
  std::vector<int> counts(3, 0);
  for (const auto& child : batch) {
    const auto it = std::find(elites.begin(), elites.end(), child);
    ASSERT_NE(it, elites.end());
    ++counts[static_cast<std::size_t>(it - elites.begin())];
  }
  for (const int c : counts) {
    EXPECT_NEAR(c / static_cast<double>(kBatch), 1.0 / 3.0, binomial_tolerance(1.0 / 3.0, kBatch));
  }
}

TEST(SampledEmitterTest, OffspringStayOnTheGridAndAreReproducibleBySeed) {
  Archive archive = toy_archive();
  add_genome(archive, {0.05, 0.1, 0.95});
  add_genome(archive, {0.6, 0.7, 0.0});
  SampledEmitter emitter = sampled(3, 0.3);
  Rng a(4);
  Rng b(4);
  Rng c(5);
  const auto batch_a = emitter.ask(archive, a, 400);
  const auto batch_b = emitter.ask(archive, b, 400);
  const auto batch_c = emitter.ask(archive, c, 400);
  EXPECT_EQ(batch_a, batch_b);
  EXPECT_NE(batch_a, batch_c);
  for (const auto& child : batch_a) {
    ASSERT_EQ(child.size(), 3U);
    for (const double gene : child) {
      ASSERT_GE(grid_index(gene), 0) << gene;
    }
  }
}

TEST(SampledEmitterTest, AskNeedsAnArchiveOfMatchingGenomes) {
  SampledEmitter emitter = sampled(4);
  Archive archive = toy_archive();
  Rng rng(6);
  EXPECT_THAT([&] { (void)emitter.ask(archive, rng, 10); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the archive is empty")));
  add_genome(archive, {0.1, 0.2, 0.3});
  EXPECT_THAT([&] { (void)emitter.ask(archive, rng, 10); },
              ThrowsMessage<std::invalid_argument>(
                  HasSubstr("the archive's genomes have 3 entries, expected 4")));
}

// ---------------------------------------------------------------- PolynomialMutationEmitter

PolynomialMutationEmitter polynomial(double eta, double mutation_rate) {
  return PolynomialMutationEmitter(
      PolynomialEmitterConfig{.genome_dim = 1, .eta = eta, .mutation_rate = mutation_rate});
}

// Deb's bounded polynomial mutation on [0, 1] is the polynomial distribution restricted to
// the box: P(child <= x - t) = ((1 - t)^(eta+1) - a) / (2 (1 - a)) for t in [0, x], with
// a = (1 - x)^(eta+1); symmetrically above x with b = x^(eta+1).
double probability_below(double x, double t, double eta) {
  const double a = std::pow(1.0 - x, eta + 1.0);
  return (std::pow(1.0 - t, eta + 1.0) - a) / (2.0 * (1.0 - a));
}

double probability_above(double x, double t, double eta) {
  const double b = std::pow(x, eta + 1.0);
  return (std::pow(1.0 - t, eta + 1.0) - b) / (2.0 * (1.0 - b));
}

TEST(PolynomialMutationEmitterTest, ChildDistributionMatchesTheClosedForm) {
  constexpr double kEta = 15.0;
  constexpr int kDraws = 100000;
  const PolynomialMutationEmitter emitter = polynomial(kEta, 1.0);
  for (const double x : {0.1, 0.5, 0.9}) {
    Rng rng(10);
    std::vector<double> children(kDraws);
    const std::vector<double> parent{x};
    for (double& c : children) {
      c = emitter.mutate(parent, rng)[0];
    }
    for (const double t : {0.0, 0.01, 0.03, 0.06, 0.1}) {
      const double n = kDraws;
      const auto below = static_cast<double>(
          std::count_if(children.begin(), children.end(), [&](double c) { return c <= x - t; }));
      const auto above = static_cast<double>(
          std::count_if(children.begin(), children.end(), [&](double c) { return c >= x + t; }));
      if (t <= x) {
        const double p = probability_below(x, t, kEta);
        EXPECT_NEAR(below / n, p, binomial_tolerance(p, n) + 1e-12) << "x " << x << " t " << t;
      }
      if (t <= 1.0 - x) {
        const double p = probability_above(x, t, kEta);
        EXPECT_NEAR(above / n, p, binomial_tolerance(p, n) + 1e-12) << "x " << x << " t " << t;
      }
    }
  }
}

TEST(PolynomialMutationEmitterTest, ChildrenStayInBoundsForAnyParentAndEta) {
  for (const double eta : {0.0, 1.0, 15.0, 100.0}) {
    const PolynomialMutationEmitter emitter = polynomial(eta, 1.0);
    Rng rng(11);
    for (const double x : {0.0, 1e-12, 0.3, 1.0 - 1e-12, 1.0}) {
      const std::vector<double> parent{x};
      for (int i = 0; i < 5000; ++i) {
        const double c = emitter.mutate(parent, rng)[0];
        ASSERT_GE(c, 0.0) << "eta " << eta << " x " << x;
        ASSERT_LE(c, 1.0) << "eta " << eta << " x " << x;
      }
    }
  }
}

TEST(PolynomialMutationEmitterTest, GenesMutateWithTheGivenProbability) {
  const PolynomialMutationEmitter emitter(
      PolynomialEmitterConfig{.genome_dim = 20, .eta = 15.0, .mutation_rate = 0.1});
  Rng rng(12);
  const std::vector<double> parent(20, 0.4);
  int changed = 0;
  constexpr int kChildren = 10000;
  for (int i = 0; i < kChildren; ++i) {
    for (const double gene : emitter.mutate(parent, rng)) {
      changed += static_cast<int>(gene != 0.4);
    }
  }
  const double n = kChildren * 20.0;
  EXPECT_NEAR(changed / n, 0.1, binomial_tolerance(0.1, n));
  const PolynomialMutationEmitter frozen = polynomial(15.0, 0.0);
  const std::vector<double> one{0.4};
  EXPECT_EQ(frozen.mutate(one, rng), one);
  const std::vector<double> outside{1.5};
  EXPECT_THAT([&] { (void)frozen.mutate(outside, rng); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("gene 1.5, expected [0, 1]")));
}

TEST(PolynomialMutationEmitterTest, AskIsReproducibleBySeedAndRandomGenomesAreInTheBox) {
  Archive archive = toy_archive();
  add_genome(archive, {0.15, 0.2, 0.3});
  add_genome(archive, {0.85, 0.9, 0.1});
  PolynomialMutationEmitter emitter(PolynomialEmitterConfig{.genome_dim = 3});
  Rng a(13);
  Rng b(13);
  EXPECT_EQ(emitter.ask(archive, a, 100), emitter.ask(archive, b, 100));
  for (int i = 0; i < 100; ++i) {
    for (const double gene : emitter.random_genome(a)) {
      ASSERT_GE(gene, 0.0);
      ASSERT_LT(gene, 1.0);
    }
  }
}

// ---------------------------------------------------------------- IsoLineEmitter

TEST(IsoLineEmitterTest, ChildMeanAndCovarianceMatchIsoPlusLine) {
  // child ~ N(x_i, iso^2 I + line^2 d d^T), d = x_j - x_i (parents far from the bounds)
  constexpr double kIso = 0.01;
  constexpr double kLine = 0.2;
  const IsoLineEmitter emitter(
      IsoLineEmitterConfig{.genome_dim = 3, .iso_stddev = kIso, .line_stddev = kLine});
  const std::vector<double> x_i{0.4, 0.5, 0.6};
  const std::vector<double> x_j{0.6, 0.4, 0.6};
  const std::vector<double> d{0.2, -0.1, 0.0};
  constexpr int kDraws = 200000;
  Rng rng(14);
  std::vector<double> sum(3, 0.0);
  std::vector<double> sum_sq(9, 0.0);
  for (int i = 0; i < kDraws; ++i) {
    const std::vector<double> child = emitter.vary(x_i, x_j, rng);
    for (std::size_t a = 0; a < 3; ++a) {
      sum[a] += child[a];
      for (std::size_t b = 0; b < 3; ++b) {
        sum_sq[a * 3 + b] += (child[a] - x_i[a]) * (child[b] - x_i[b]);
      }
    }
  }
  const double n = kDraws;
  for (std::size_t a = 0; a < 3; ++a) {
    const double variance = kIso * kIso + kLine * kLine * d[a] * d[a];
    EXPECT_NEAR(sum[a] / n, x_i[a], kStandardErrors * std::sqrt(variance / n)) << "gene " << a;
    for (std::size_t b = 0; b < 3; ++b) {
      const double expected = (a == b ? kIso * kIso : 0.0) + kLine * kLine * d[a] * d[b];
      const double var_a = kIso * kIso + kLine * kLine * d[a] * d[a];
      const double var_b = kIso * kIso + kLine * kLine * d[b] * d[b];
      // standard error of a sample second moment of two jointly normal variables
      const double se = std::sqrt((var_a * var_b + expected * expected) / n);
      EXPECT_NEAR(sum_sq[a * 3 + b] / n, expected, kStandardErrors * se)
          << "entry (" << a << ", " << b << ")";
    }
  }
}

TEST(IsoLineEmitterTest, WithoutIsotropicNoiseChildrenLieOnTheParentsLine) {
  Archive archive = toy_archive();
  const std::vector<double> p{0.2, 0.3, 0.4};
  const std::vector<double> q{0.5, 0.6, 0.7};
  add_genome(archive, p);
  add_genome(archive, q);
  IsoLineEmitter emitter(
      IsoLineEmitterConfig{.genome_dim = 3, .iso_stddev = 0.0, .line_stddev = 0.2});
  Rng rng(15);
  constexpr double kCollinearTolerance = 1e-12;
  int copies = 0;
  for (const auto& child : emitter.ask(archive, rng, 2000)) {
    // every point on the line through p and q has equal steps along the three genes
    EXPECT_NEAR(child[1] - child[0], 0.1, kCollinearTolerance);
    EXPECT_NEAR(child[2] - child[1], 0.1, kCollinearTolerance);
    copies += static_cast<int>(child == p || child == q);
  }
  // x_i == x_j (probability 1/2) gives an exact copy of that parent
  EXPECT_NEAR(copies / 2000.0, 0.5, binomial_tolerance(0.5, 2000));
}

TEST(IsoLineEmitterTest, ChildrenAreClippedToTheUnitBox) {
  const IsoLineEmitter emitter(
      IsoLineEmitterConfig{.genome_dim = 2, .iso_stddev = 0.5, .line_stddev = 2.0});
  const std::vector<double> x_i{0.0, 1.0};
  const std::vector<double> x_j{1.0, 0.0};
  Rng rng(16);
  int at_bounds = 0;
  for (int i = 0; i < 5000; ++i) {
    for (const double gene : emitter.vary(x_i, x_j, rng)) {
      ASSERT_GE(gene, 0.0);
      ASSERT_LE(gene, 1.0);
      at_bounds += static_cast<int>(gene == 0.0 || gene == 1.0);
    }
  }
  EXPECT_GT(at_bounds, 0);
}

TEST(IsoLineEmitterTest, AskIsReproducibleBySeed) {
  Archive archive = toy_archive();
  add_genome(archive, {0.15, 0.2, 0.3});
  add_genome(archive, {0.85, 0.9, 0.1});
  add_genome(archive, {0.45, 0.5, 0.9});
  IsoLineEmitter emitter(IsoLineEmitterConfig{.genome_dim = 3});
  Rng a(17);
  Rng b(17);
  Rng c(18);
  const auto batch = emitter.ask(archive, a, 200);
  EXPECT_EQ(batch, emitter.ask(archive, b, 200));
  EXPECT_NE(batch, emitter.ask(archive, c, 200));
  EXPECT_EQ(IsoLineEmitterConfig{}.iso_stddev, 0.01);
  EXPECT_EQ(IsoLineEmitterConfig{}.line_stddev, 0.2);
}

// ---------------------------------------------------------------- ask = parents + variation

Archive archive_of_five() {
  Archive archive = toy_archive();
  add_genome(archive, {0.05, 0.1, 0.95});
  add_genome(archive, {0.6, 0.7, 0.0});
  add_genome(archive, {0.35, 0.95, 0.5});
  add_genome(archive, {0.95, 0.35, 0.25});
  add_genome(archive, {0.15, 0.55, 0.75});
  return archive;
}

TEST(ParentSamplerTest, DrawsTheSameParentsAsSampleElite) {
  const Archive archive = archive_of_five();
  const ParentSampler sampler(archive);
  Rng a(19);
  Rng b(19);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(&sampler.sample(a), &archive.sample_elite(b));
  }
  EXPECT_THAT([] { const ParentSampler empty(toy_archive()); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("the archive is empty")));
}

TEST(EmitterAskTest, EachAskIsSampleEliteFollowedByTheVariation) {
  const Archive archive = archive_of_five();
  constexpr std::size_t kBatch = 300;
  SampledEmitter sampled_emitter = sampled(3, 0.2);
  PolynomialMutationEmitter polynomial_emitter(PolynomialEmitterConfig{.genome_dim = 3});
  IsoLineEmitter iso_line_emitter(IsoLineEmitterConfig{.genome_dim = 3});
  Rng a(20);
  Rng b(20);
  const auto from_sampled = sampled_emitter.ask(archive, a, kBatch);
  const auto from_polynomial = polynomial_emitter.ask(archive, a, kBatch);
  const auto from_iso_line = iso_line_emitter.ask(archive, a, kBatch);
  for (std::size_t i = 0; i < kBatch; ++i) {
    ASSERT_EQ(from_sampled[i], sampled_emitter.mutate(archive.sample_elite(b).genome, b));
  }
  for (std::size_t i = 0; i < kBatch; ++i) {
    ASSERT_EQ(from_polynomial[i], polynomial_emitter.mutate(archive.sample_elite(b).genome, b));
  }
  for (std::size_t i = 0; i < kBatch; ++i) {
    const Elite& x_i = archive.sample_elite(b);
    const Elite& x_j = archive.sample_elite(b);
    ASSERT_EQ(from_iso_line[i], iso_line_emitter.vary(x_i.genome, x_j.genome, b));
  }
  EXPECT_TRUE(a == b);
}

/// a variation of three parents, through the MutationEmitter base: the mean of its parents plus
/// one uniform draw times 0
class MeanOfThreeEmitter final : public MutationEmitter {
 public:
  MeanOfThreeEmitter() : MutationEmitter(3, SelectorConfig{}, 3, "MeanOfThreeEmitter") {}

 private:
  [[nodiscard]] std::vector<double> vary_parents(std::span<const std::span<const double>> parents,
                                                 Rng& rng) const override {
    std::vector<double> child(3, 0.0);
    for (const std::span<const double> parent : parents) {
      for (std::size_t k = 0; k < 3; ++k) {
        child[k] += parent[k] / 3.0;
      }
    }
    (void)rng.uniform01();  // the variation's own draws come after the parents'
    return child;
  }
};

TEST(MutationEmitterTest, AskDrawsTheParentsInOrderThenTheVariation) {
  const Archive archive = archive_of_five();
  MeanOfThreeEmitter emitter;
  EXPECT_EQ(emitter.genome_dim(), 3U);
  Rng a(21);
  Rng b(21);
  const auto offspring = emitter.ask(archive, a, 50);
  ASSERT_EQ(offspring.size(), 50U);
  for (const std::vector<double>& child : offspring) {
    const Elite& p0 = archive.sample_elite(b);
    const Elite& p1 = archive.sample_elite(b);
    const Elite& p2 = archive.sample_elite(b);
    (void)b.uniform01();
    for (std::size_t k = 0; k < 3; ++k) {
      ASSERT_EQ(child[k], p0.genome[k] / 3.0 + p1.genome[k] / 3.0 + p2.genome[k] / 3.0);
    }
  }
  EXPECT_TRUE(a == b);
  EXPECT_EQ(emitter.state(), "");  // uniform selection keeps no state
  EXPECT_THAT([&] { (void)emitter.ask(toy_archive(), a, 1); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("MeanOfThreeEmitter::ask")));
}

// ---------------------------------------------------------------- configs

TEST(EmitterConfigTest, InvalidConfigurationsNameTheFieldValueAndExpectation) {
  EXPECT_THAT([] { SampledEmitter e(SampledEmitterConfig{.genome_dim = 0}); },
              ThrowsMessage<ConfigError>(HasSubstr("sampled_emitter.genome_dim = 0")));
  EXPECT_THAT(
      [] { SampledEmitter e(SampledEmitterConfig{.num_values = 1}); },
      ThrowsMessage<ConfigError>(HasSubstr("sampled_emitter.num_values = 1, expected >= 2")));
  EXPECT_THAT([] { SampledEmitter e(SampledEmitterConfig{.mutation_rate = 1.5}); },
              ThrowsMessage<ConfigError>(HasSubstr(
                  "sampled_emitter.mutation_rate = 1.5, expected a probability in [0, 1]")));
  EXPECT_THAT([] { PolynomialMutationEmitter e(PolynomialEmitterConfig{.eta = -1.0}); },
              ThrowsMessage<ConfigError>(HasSubstr("polynomial_emitter.eta = -1")));
  EXPECT_THAT([] { PolynomialMutationEmitter e(PolynomialEmitterConfig{.mutation_rate = -0.5}); },
              ThrowsMessage<ConfigError>(HasSubstr("polynomial_emitter.mutation_rate = -0.5")));
  EXPECT_THAT([] { IsoLineEmitter e(IsoLineEmitterConfig{.iso_stddev = -0.01}); },
              ThrowsMessage<ConfigError>(HasSubstr("iso_line_emitter.iso_stddev = -0.01")));
  EXPECT_THAT(
      [] {
        IsoLineEmitter e(
            IsoLineEmitterConfig{.line_stddev = std::numeric_limits<double>::infinity()});
      },
      ThrowsMessage<ConfigError>(HasSubstr("iso_line_emitter.line_stddev = inf")));
}

}  // namespace
}  // namespace ite::qd
