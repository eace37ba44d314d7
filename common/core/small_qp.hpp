// An exact solver for the tiny strictly convex QPs of the CBF controllers:
//
//   minimise  Σ_i h_i·(z_i − c_i)²   over z ∈ ℝ³   subject to  a_rᵀ z ≥ b_r,  r = 1..R,
//
// with h_i > 0. The angle-aware controller (8) is this with z = (u_x, u_y, w), h = (ε, ε, 1),
// c = (u_nom, 0).
//
// Method: in y = H^{1/2}(z − c) the problem is the minimum-norm point of a polyhedron. Its KKT
// point has an active set of at most three linearly independent rows, so enumerating every
// such subset (by size: 0, 1, 2, 3), solving the equality-constrained problem for each and
// keeping the first whose multipliers are non-negative and whose point satisfies every row
// gives the exact optimum (strict convexity makes the KKT point unique). No KKT point means the
// rows are infeasible: the solver reports it and leaves the fallback to the caller.
#pragma once

#include <array>
#include <cstdint>

#include "common/core/geometry.hpp"

namespace vantage::core {

enum class QpStatus : std::uint8_t {
  kOptimal = 0,     ///< exact optimum found
  kInfeasible = 1,  ///< the constraints admit no point
};

const char* ToString(QpStatus s);

/// One inequality row aᵀz ≥ b with a caller's tag (which constraint it stands for).
struct QpRow {
  Vec3 a = Vec3::Zero();
  double b = 0.0;
  std::uint8_t tag = 0;
};

/// The problem. At most kMaxRows rows.
struct SmallQp {
  static constexpr int kMaxRows = 64;
  Vec3 weight = Vec3::Ones();  ///< h, every entry > 0
  Vec3 target = Vec3::Zero();  ///< c
  std::array<QpRow, kMaxRows> rows{};
  int row_count = 0;

  /// Appends a row; throws std::length_error past kMaxRows.
  void Add(const Vec3& a, double b, std::uint8_t tag);
};

struct QpSolution {
  QpStatus status = QpStatus::kInfeasible;
  Vec3 z = Vec3::Zero();
  double objective = 0.0;    ///< Σ h_i (z_i − c_i)²
  std::uint64_t active = 0;  ///< bit r set when row r is in the optimal active set
  int subsets_tried = 0;     ///< work done, for benchmarks
};

/// Solves the QP exactly (see the header comment). Throws std::invalid_argument when a weight
/// is not positive and finite; non-finite rows give kInfeasible.
QpSolution SolveSmallQp(const SmallQp& qp);

}  // namespace vantage::core
