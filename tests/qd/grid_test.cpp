#include "ite/qd/grid.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "ite/core/error.hpp"

namespace ite::qd {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCentreTolerance = 1e-15;

Grid line_grid(int cells, double lower, double upper, BinningMode mode) {
  return Grid(
      GridConfig{.cells_per_dim = {cells}, .lower = {lower}, .upper = {upper}, .binning = mode});
}

std::int64_t cell_of(const Grid& grid, double d) {
  const std::vector<double> descriptor{d};
  const std::optional<std::int64_t> cell = grid.index_of(descriptor);
  EXPECT_TRUE(cell.has_value()) << "d = " << d;
  return cell.value_or(-1);
}

TEST(GridTest, HexapodDutyGridHas15625CellsOfSixLegsByFive) {
  const Grid grid = Grid::hexapod_duty();
  EXPECT_EQ(grid.num_dims(), 6U);
  EXPECT_EQ(grid.num_cells(), 15625);
  EXPECT_EQ(grid.config().binning, BinningMode::kRound);
}

TEST(GridTest, RoundBinningIsRoundOfFourDForDutyFactors) {
  // the paper: cell = round(4 d) for d in [0, 1]; duty factors come rounded to 0.01
  const Grid grid = line_grid(5, 0.0, 1.0, BinningMode::kRound);
  for (int k = 0; k <= 100; ++k) {
    const double d = k / 100.0;
    EXPECT_EQ(cell_of(grid, d), std::lround(4.0 * d)) << "d = " << d;
  }
}

TEST(GridTest, RoundBinningEdgesRoundHalvesAwayFromZero) {
  const Grid grid = line_grid(5, 0.0, 1.0, BinningMode::kRound);
  EXPECT_EQ(cell_of(grid, 0.0), 0);
  EXPECT_EQ(cell_of(grid, 0.124999), 0);
  EXPECT_EQ(cell_of(grid, 0.125), 1);  // round(0.5) = 1
  EXPECT_EQ(cell_of(grid, 0.375), 2);  // round(1.5) = 2
  EXPECT_EQ(cell_of(grid, 0.625), 3);  // round(2.5) = 3, not banker's 2
  EXPECT_EQ(cell_of(grid, 0.874999), 3);
  EXPECT_EQ(cell_of(grid, 0.875), 4);
  EXPECT_EQ(cell_of(grid, 1.0), 4);
}

TEST(GridTest, UniformBinningUsesEqualBinsAndPutsTheUpperBoundInTheLastBin) {
  const Grid grid = line_grid(4, -1.0, 1.0, BinningMode::kUniform);
  EXPECT_EQ(cell_of(grid, -1.0), 0);
  EXPECT_EQ(cell_of(grid, -0.500001), 0);
  EXPECT_EQ(cell_of(grid, -0.5), 1);
  EXPECT_EQ(cell_of(grid, 0.0), 2);
  EXPECT_EQ(cell_of(grid, 0.999999), 3);
  EXPECT_EQ(cell_of(grid, 1.0), 3);
}

TEST(GridTest, OutOfRangeValuesAreClippedToTheBorderCells) {
  for (const BinningMode mode : {BinningMode::kRound, BinningMode::kUniform}) {
    const Grid grid = line_grid(5, 0.0, 1.0, mode);
    EXPECT_EQ(cell_of(grid, -0.3), 0);
    EXPECT_EQ(cell_of(grid, -1e300), 0);
    EXPECT_EQ(cell_of(grid, 1.7), 4);
    EXPECT_EQ(cell_of(grid, 1e300), 4);
  }
}

TEST(GridTest, NonFiniteValuesHaveNoCell) {
  const Grid grid = Grid::hexapod_duty();
  for (const double bad : {kNaN, kInf, -kInf}) {
    for (std::size_t k = 0; k < 6; ++k) {
      std::vector<double> descriptor(6, 0.5);
      descriptor[k] = bad;
      EXPECT_FALSE(grid.index_of(descriptor).has_value()) << "bad value at " << k;
    }
  }
}

TEST(GridTest, WrongDescriptorSizeThrows) {
  const Grid grid = Grid::hexapod_duty();
  const std::vector<double> descriptor{0.5, 0.5};
  EXPECT_THAT(
      [&] { (void)grid.index_of(descriptor); },
      ThrowsMessage<std::invalid_argument>(HasSubstr("descriptor has 2 entries, expected 6")));
}

TEST(GridTest, FlatIndexIsRowMajorWithTheFirstDimensionSlowest) {
  const Grid grid = Grid::hexapod_duty();
  const std::vector<double> descriptor{0.0, 0.25, 0.5, 0.75, 1.0, 0.3};
  // multi-index (0, 1, 2, 3, 4, 1): 0*5^5 + 1*5^4 + 2*5^3 + 3*5^2 + 4*5 + 1
  constexpr std::int64_t kExpected = 625 + 250 + 75 + 20 + 1;
  EXPECT_EQ(grid.index_of(descriptor), kExpected);
  EXPECT_EQ(grid.multi_index(kExpected), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 1}));
}

TEST(GridTest, FlatAndMultiIndexRoundTripOnAnUnevenGrid) {
  const Grid grid(GridConfig{.cells_per_dim = {2, 3, 4},
                             .lower = {0.0, 0.0, 0.0},
                             .upper = {1.0, 1.0, 1.0},
                             .binning = BinningMode::kUniform});
  ASSERT_EQ(grid.num_cells(), 24);
  for (std::int64_t c = 0; c < grid.num_cells(); ++c) {
    const std::vector<std::int64_t> m = grid.multi_index(c);
    EXPECT_EQ(m[0] * 12 + m[1] * 4 + m[2], c);
    EXPECT_EQ(grid.flat_index(m), c);
  }
  const std::vector<std::int64_t> bad{0, 3, 0};
  EXPECT_THAT([&] { (void)grid.flat_index(bad); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("along dimension 1 out of range")));
  EXPECT_THAT([&] { (void)grid.multi_index(24); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("cell index 24 out of range")));
}

TEST(GridTest, CellCentresFollowTheBinningMode) {
  const Grid round = line_grid(5, 0.0, 1.0, BinningMode::kRound);
  const Grid shifted = line_grid(3, 2.0, 4.0, BinningMode::kRound);
  const Grid uniform = line_grid(4, -1.0, 1.0, BinningMode::kUniform);
  const std::vector<double> round_centres{0.0, 0.25, 0.5, 0.75, 1.0};
  const std::vector<double> shifted_centres{2.0, 3.0, 4.0};
  const std::vector<double> uniform_centres{-0.75, -0.25, 0.25, 0.75};
  for (std::size_t i = 0; i < round_centres.size(); ++i) {
    EXPECT_NEAR(round.cell_centre(static_cast<std::int64_t>(i))[0], round_centres[i],
                kCentreTolerance);
  }
  for (std::size_t i = 0; i < shifted_centres.size(); ++i) {
    EXPECT_NEAR(shifted.cell_centre(static_cast<std::int64_t>(i))[0], shifted_centres[i],
                kCentreTolerance);
  }
  for (std::size_t i = 0; i < uniform_centres.size(); ++i) {
    EXPECT_NEAR(uniform.cell_centre(static_cast<std::int64_t>(i))[0], uniform_centres[i],
                kCentreTolerance);
  }
}

TEST(GridTest, EveryCellCentreMapsBackToItsCellAndDistancesMatch) {
  for (const BinningMode mode : {BinningMode::kRound, BinningMode::kUniform}) {
    const Grid grid(GridConfig{.cells_per_dim = {3, 5, 2},
                               .lower = {-1.0, 0.0, 10.0},
                               .upper = {1.0, 2.0, 12.0},
                               .binning = mode});
    const std::vector<double> point{0.3, 1.9, 10.4};
    for (std::int64_t c = 0; c < grid.num_cells(); ++c) {
      const std::vector<double> centre = grid.cell_centre(c);
      EXPECT_EQ(grid.index_of(centre), c);
      double expected = 0.0;
      for (std::size_t k = 0; k < 3; ++k) {
        expected += (point[k] - centre[k]) * (point[k] - centre[k]);
      }
      EXPECT_DOUBLE_EQ(grid.squared_distance_to_centre(c, point), expected);
    }
  }
}

TEST(GridTest, InvalidConfigurationsNameTheFieldValueAndExpectation) {
  const auto message = [](const GridConfig& config) {
    try {
      config.validate();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no ConfigError");
  };
  EXPECT_THAT(message(GridConfig{}), HasSubstr("grid.cells_per_dim: empty"));
  EXPECT_THAT(message(GridConfig{.cells_per_dim = {5, 5}, .lower = {0.0}, .upper = {1.0, 1.0}}),
              HasSubstr("lower 1 and upper 2"));
  EXPECT_THAT(message(GridConfig{.cells_per_dim = {5, 1}, .lower = {0, 0}, .upper = {1, 1}}),
              HasSubstr("grid.cells_per_dim[1] = 1, expected >= 2 with binning kRound"));
  EXPECT_THAT(
      message(GridConfig{
          .cells_per_dim = {0}, .lower = {0}, .upper = {1}, .binning = BinningMode::kUniform}),
      HasSubstr("grid.cells_per_dim[0] = 0, expected >= 1"));
  EXPECT_THAT(
      message(GridConfig{.cells_per_dim = {5}, .lower = {1.0}, .upper = {1.0}}),
      HasSubstr("grid.lower[0] = 1, grid.upper[0] = 1: expected finite bounds with lower < upper"));
  EXPECT_THAT(message(GridConfig{.cells_per_dim = {5}, .lower = {kNaN}, .upper = {1.0}}),
              HasSubstr("expected finite bounds"));
  EXPECT_THAT(message(GridConfig{.cells_per_dim = std::vector<int>(4, 1000),
                                 .lower = std::vector<double>(4, 0.0),
                                 .upper = std::vector<double>(4, 1.0)}),
              HasSubstr("cells in total"));
  EXPECT_THROW(Grid(GridConfig{.cells_per_dim = {5}, .lower = {2.0}, .upper = {1.0}}), ConfigError);
  // a single-cell uniform dimension is fine
  const Grid single = line_grid(1, 0.0, 1.0, BinningMode::kUniform);
  EXPECT_EQ(cell_of(single, 0.7), 0);
  EXPECT_NEAR(single.cell_centre(0)[0], 0.5, kCentreTolerance);
}

}  // namespace
}  // namespace ite::qd
