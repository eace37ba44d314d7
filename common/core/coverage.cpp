#include "common/core/coverage.hpp"

namespace vantage::core {

bool InVoronoiSet(int id, const Vec2& p, std::span<const Peer> peers, const Vec2& chi) {
  const double d = (p - chi).squaredNorm();
  for (const Peer& q : peers) {
    if (q.id == id) continue;
    const double dq = (q.p - chi).squaredNorm();
    if (dq < d || (dq == d && q.id < id)) return false;
  }
  return true;
}

CoverageTerms TermsFromSums(double s_h, double s_h2, double s_dx, double s_dy, int cells,
                            const CoverageParams& params) {
  const double A = params.cell_volume;
  const double delta = params.delta;
  CoverageTerms t;
  t.cells = cells;
  t.I = delta * s_h * A;
  // −δ (p − χ)/σ² h ψ A = δ (χ − p)/σ² h ψ A
  t.xi1 = Vec2(s_dx, s_dy) * (delta / (params.sigma_m * params.sigma_m) * A);
  t.xi2 = -params.a * params.gamma + (-delta * delta * s_h2 + params.a * delta * s_h) * A;
  return t;
}

CellWindow CoverageWindow(const Grid2D& grid, const Vec2& p, const CoverageParams& params) {
  return grid.WindowAround(p, params.truncation_radius_m);
}

std::optional<CoverageTerms> ComputeCoverageTerms(const Grid2D& grid, const PsiView& psi, int id,
                                                  const Vec2& p, std::span<const Peer> peers,
                                                  const CoverageParams& params,
                                                  SeparableGaussian* scratch) {
  const CellWindow w = CoverageWindow(grid, p, params);
  if (!psi.window.Covers(w)) return std::nullopt;
  scratch->Compute(grid, p, params.sigma_m, w);
  const double r2 = params.truncation_radius_m * params.truncation_radius_m;
  // Accumulate Σ h ψ, Σ h² ψ and Σ (χ − p) h ψ, then scale once.
  double s_h = 0.0, s_h2 = 0.0, s_dx = 0.0, s_dy = 0.0;
  int cells = 0;
  for (int iy = w.iy0; iy < w.iy1; ++iy) {
    const double cy = grid.CentreY(iy);
    const double dy = cy - p.y();
    const double gy = scratch->gy[iy - w.iy0];
    for (int ix = w.ix0; ix < w.ix1; ++ix) {
      const double cx = grid.CentreX(ix);
      const double dx = cx - p.x();
      if (dx * dx + dy * dy > r2) continue;
      const Vec2 chi(cx, cy);
      if (!InVoronoiSet(id, p, peers, chi)) continue;
      const double h = scratch->gx[ix - w.ix0] * gy;
      const double hpsi = h * psi.At(ix, iy);
      s_h += hpsi;
      s_h2 += h * hpsi;
      s_dx += dx * hpsi;
      s_dy += dy * hpsi;
      ++cells;
    }
  }
  return TermsFromSums(s_h, s_h2, s_dx, s_dy, cells, params);
}

}  // namespace vantage::core
