// The compressed importance field ψ of Shimizu et al. 2022, Section V-A, over the drone-field
// grid 𝒳, and its decay (2) folded in exactly over a step.
//
// Decay: with the drones held at p_k over [t_k, t_k + dt] (piecewise-constant positions),
//   ψ̇_k = −δ·max_i h̄(p_i, χ_k)·ψ_k   integrates exactly to   ψ_k ← ψ_k·exp(−δ·dt·max_i h̄).
// The factor lies in (0, 1], so ψ never grows and never turns negative.
//
// Locality without approximation: h̄ = exp(−‖p − χ‖²/2σ²) separates into per-column and per-row
// factors gx·gy. A cell where δ·dt·max_i h̄ < 2⁻⁶⁰ has a factor that rounds to exactly 1.0 in
// double precision, so Fold() visits only the cells near some drone and yet returns bit for bit
// what a sweep over every cell returns (FoldEveryCell, kept for tests and benchmarks).
#pragma once

#include <span>
#include <vector>

#include "common/core/geometry.hpp"

namespace vantage::core {

/// h̄(p, χ) evaluated separably over a window of cells: h̄ = gx[ix − ix0]·gy[iy − iy0] with
/// gx = exp(−(p.x − χ.x)²/2σ²) and gy likewise. Every user of h̄ in the core goes through this,
/// so the coordinator and the agents compute identical values.
struct SeparableGaussian {
  CellWindow window;
  std::vector<double> gx;
  std::vector<double> gy;

  void Compute(const Grid2D& grid, const Vec2& p, double sigma_m, const CellWindow& w);
  double At(int ix, int iy) const { return gx[ix - window.ix0] * gy[iy - window.iy0]; }
};

/// exp(−rate·h), the exact one-step decay factor for a cell whose strongest camera gives h
/// (within 1 ulp of std::exp; a polynomial for small arguments, see importance.cpp).
double DecayFactor(double rate, double h);

/// A read-only view of ψ over a window of the grid (row-major within the window).
struct PsiView {
  CellWindow window;
  const double* values = nullptr;
  double At(int ix, int iy) const {
    return values[static_cast<std::size_t>(iy - window.iy0) * window.width() + (ix - window.ix0)];
  }
};

/// A copy of ψ over a window: what the coordinator sends an agent.
struct PsiPatch {
  CellWindow window;
  std::vector<double> values;
  PsiView view() const { return {window, values.data()}; }
};

/// ψ over the drone-field grid, with the cell volume A of the virtual field.
class CompressedImportance {
 public:
  /// Throws std::invalid_argument when psi's size does not match the grid or a value is
  /// negative or not finite.
  CompressedImportance(const Grid2D& grid, std::vector<double> psi, double cell_volume);

  const Grid2D& grid() const { return grid_; }
  std::span<const double> psi() const { return psi_; }
  double cell_volume() const { return cell_volume_; }
  PsiView view() const { return {grid_.All(), psi_.data()}; }

  /// J ≈ Σ_k ψ_k·A (Section V-A), summed in index order.
  double J() const;
  /// J_near of Section VI: Σ ψ_k·A over the cells with ‖p − χ_k‖ < radius.
  double SumWithin(const Vec2& p, double radius) const;

  /// Folds one step of (2): ψ ← ψ·exp(−δ·dt·max_i h̄(cameras_i, χ)). Only the cells whose
  /// factor differs from 1.0 are visited; the result equals FoldEveryCell() bit for bit.
  void Fold(std::span<const Vec2> cameras, double sigma_m, double delta, double dt_s);
  /// The same step by a sweep over every cell (reference for tests and benchmarks).
  void FoldEveryCell(std::span<const Vec2> cameras, double sigma_m, double delta, double dt_s);

  /// The values of ψ within `w` (clipped to the grid).
  PsiPatch Cut(const CellWindow& w) const;

  /// Replaces ψ (a checkpoint's). Throws std::invalid_argument when the size does not match
  /// the grid or a value is negative or not finite.
  void Restore(std::vector<double> psi);

 private:
  Grid2D grid_;
  std::vector<double> psi_;
  double cell_volume_;
  // Scratch reused across folds (no allocation per tick once warmed up).
  std::vector<SeparableGaussian> factors_;
};

/// Radius beyond which δ·dt·h̄ < 2⁻⁶⁰, i.e. where a camera cannot change ψ in double precision.
double NegligibleRadius(double sigma_m, double delta, double dt_s);

}  // namespace vantage::core
