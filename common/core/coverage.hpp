// The angle-aware coverage terms of Shimizu et al. 2022, eq. (7), over drone i's Voronoi-like
// set of the drone-field grid:
//
//   V̄_i(p) = { k : ‖p_i − χ_k‖ ≤ ‖p_j − χ_k‖ ∀j }
//   I_i    = Σ_{k∈V̄_i} δ·h̄(p_i, χ_k)·ψ_k·A
//   ξ̄1_i   = Σ_{k∈V̄_i} −δ·(p_i − χ_k)/σ²·h̄(p_i, χ_k)·ψ_k·A          (= ∂I_i/∂p_i)
//   ξ̄2_i   = −a·γ + Σ_{k∈V̄_i} (−δ²·h̄² + a·δ·h̄)·ψ_k·A
//
// Choices the paper leaves open (also in the README):
// - Ties: a cell equidistant from two drones belongs to the one with the lower id, so the sets
//   partition the grid exactly (the paper's "≤" would count it twice; ties have measure zero).
// - Truncation: the sums run only over cells within `truncation_radius_m` of p_i (default 6σ,
//   where h̄ = e⁻¹⁸ ≈ 1.5·10⁻⁸). tests/unit/coverage_test.cpp bounds the error this causes.
#pragma once

#include <optional>
#include <span>

#include "common/core/geometry.hpp"
#include "common/core/importance.hpp"

namespace vantage::core {

struct CoverageParams {
  double sigma_m = 0.1;
  double delta = 5.0;
  double a = 5.0;
  double gamma = 0.1;
  double truncation_radius_m = 0.6;
  double cell_volume = 1.0;  ///< A
};

/// Another drone as seen by drone i: its id and position.
struct Peer {
  int id = 0;
  Vec2 p = Vec2::Zero();
};

/// True when the point chi belongs to drone (id, p)'s Voronoi-like set against `peers`
/// (ties to the lower id).
bool InVoronoiSet(int id, const Vec2& p, std::span<const Peer> peers, const Vec2& chi);

struct CoverageTerms {
  Vec2 xi1 = Vec2::Zero();
  double xi2 = 0.0;
  double I = 0.0;
  int cells = 0;  ///< cells summed (in V̄_i and within the truncation radius)
};

/// The terms of (7) (or (5)) from the four sums over a drone's cells:
/// s_h = Σ h·ψ, s_h2 = Σ h²·ψ, s_dx = Σ (χ − p)_x·h·ψ, s_dy likewise.
CoverageTerms TermsFromSums(double s_h, double s_h2, double s_dx, double s_dy, int cells,
                            const CoverageParams& params);

/// The cells that ComputeCoverageTerms reads for a drone at p.
CellWindow CoverageWindow(const Grid2D& grid, const Vec2& p, const CoverageParams& params);

/// I_i, ξ̄1_i and ξ̄2_i of (7) for drone (id, p) against `peers` (the other live drones), from
/// ψ as seen through `psi`. Returns nullopt when `psi` does not cover CoverageWindow().
/// `scratch` holds the separable h̄ factors between calls (no allocation once warmed up).
std::optional<CoverageTerms> ComputeCoverageTerms(const Grid2D& grid, const PsiView& psi, int id,
                                                  const Vec2& p, std::span<const Peer> peers,
                                                  const CoverageParams& params,
                                                  SeparableGaussian* scratch);

}  // namespace vantage::core
