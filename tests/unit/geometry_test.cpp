#include "common/core/geometry.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace vantage::core {
namespace {

TEST(Grid2D, CentresAndIndices) {
  const Grid2D g({-1.5, 1.5}, {-1.5, 1.5}, 0.03, 0.03);
  EXPECT_EQ(g.nx(), 100);
  EXPECT_EQ(g.ny(), 100);
  EXPECT_EQ(g.size(), 10000);
  EXPECT_DOUBLE_EQ(g.CentreX(0), -1.485);
  EXPECT_DOUBLE_EQ(g.CentreY(99), 1.485);
  EXPECT_EQ(g.Index(3, 2), 203);
  EXPECT_EQ(g.ColumnOf(-1.5), 0);
  EXPECT_EQ(g.ColumnOf(1.5), 99);  // upper edge belongs to the last cell
  EXPECT_EQ(g.ColumnOf(0.0), 50);
  EXPECT_EQ(g.ColumnOf(-1.50001), -1);
  EXPECT_EQ(g.RowOf(2.0), -1);
}

TEST(Grid2D, RefusesPartialCells) {
  EXPECT_THROW(Grid2D({0.0, 1.0}, {0.0, 1.0}, 0.3, 0.3), std::invalid_argument);
  EXPECT_THROW(Grid2D({0.0, 1.0}, {0.0, 1.0}, 0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(Grid2D({1.0, 0.0}, {0.0, 1.0}, 0.1, 0.1), std::invalid_argument);
}

TEST(Grid2D, WindowHoldsEveryCellWithinRadius) {
  const Grid2D g({-1.5, 1.5}, {-1.5, 1.5}, 0.03, 0.03);
  for (const Vec2& c : {Vec2(0.0, 0.0), Vec2(1.49, -1.49), Vec2(0.013, 0.7), Vec2(3.0, 3.0)}) {
    for (double r : {0.0, 0.05, 0.6, 2.0}) {
      const CellWindow w = g.WindowAround(c, r);
      for (int iy = 0; iy < g.ny(); ++iy) {
        for (int ix = 0; ix < g.nx(); ++ix) {
          if ((g.Centre(ix, iy) - c).norm() <= r) {
            ASSERT_TRUE(w.Contains(ix, iy)) << c.transpose() << " r=" << r;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace vantage::core
