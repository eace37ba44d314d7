// vantage::core alone: a grid's cell centre, by hand. Exit 0 only when it is the expected one.
#include <cstdio>

#include "common/core/geometry.hpp"

int main() {
  // 5 × 2 cells of 2 m over [0, 10] × [0, 4]: cell (4, 0) is centred at (9, 1).
  const vantage::core::Grid2D grid({0.0, 10.0}, {0.0, 4.0}, 2.0, 2.0);
  if (grid.size() != 10 || grid.Centre(4, 0).x() != 9.0 || grid.Centre(4, 0).y() != 1.0) {
    std::fprintf(stderr, "core: grid %d cells, centre (%g, %g)\n", grid.size(),
                 grid.Centre(4, 0).x(), grid.Centre(4, 0).y());
    return 1;
  }
  std::printf("core consumer: cell (4, 0) of a 5 x 2 grid is centred at (9, 1)\n");
  return 0;
}
