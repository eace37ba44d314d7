#include "common/core/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace vantage::core {
namespace {

enum Tag : std::uint8_t { kTagCoverage, kTagSpeed, kTagBoundary, kTagCollision };

struct Bound {
  double value;
  std::uint8_t tag;
};

// Lower and upper bound of one velocity component: the speed box, tightened by the boundary
// CBF u ≥ −κ_b·(x − lo) and −u ≥ −κ_b·(hi − x).
void AxisBounds(double x, const Interval& edge, const ControllerParams& params, Bound* lower,
                Bound* upper) {
  const double v = params.speed_limit_mps;
  *lower = {-v, kTagSpeed};
  *upper = {v, kTagSpeed};
  if (!params.boundary) return;
  const double lo_cbf = -params.boundary_gain * (x - edge.lo);
  const double hi_cbf = params.boundary_gain * (edge.hi - x);
  if (lo_cbf > lower->value) *lower = {lo_cbf, kTagBoundary};
  if (hi_cbf < upper->value) *upper = {hi_cbf, kTagBoundary};
}

}  // namespace

std::string ActiveString(std::uint32_t active) {
  std::string s;
  if (active & kActiveCoverage) s += 'C';
  if (active & kActiveSpeed) s += 'U';
  if (active & kActiveBoundary) s += 'B';
  if (active & kActiveCollision) s += 'A';
  return s.empty() ? "-" : s;
}

ControlResult ComputeControl(const Grid2D& grid, const PsiView& psi, int id, const Vec2& p,
                             std::span<const Peer> voronoi_peers, std::span<const Vec2> obstacles,
                             const ControllerParams& params, const Vec2& u_nominal,
                             SeparableGaussian* scratch) {
  const auto terms =
      ComputeCoverageTerms(grid, psi, id, p, voronoi_peers, params.coverage, scratch);
  if (!terms) {
    ControlResult out;
    out.patch_missing = true;
    return out;
  }
  return SolveControl(*terms, p, obstacles, params, u_nominal);
}

ControlResult SolveControl(const CoverageTerms& terms_in, const Vec2& p,
                           std::span<const Vec2> obstacles, const ControllerParams& params,
                           const Vec2& u_nominal) {
  ControlResult out;
  out.terms = terms_in;
  const CoverageTerms* terms = &out.terms;

  SmallQp qp;
  qp.weight = Vec3(params.epsilon, params.epsilon, 1.0);
  qp.target = Vec3(u_nominal.x(), u_nominal.y(), 0.0);
  // ξ̄1ᵀu − w ≥ −ξ̄2
  qp.Add(Vec3(terms->xi1.x(), terms->xi1.y(), -1.0), -terms->xi2, kTagCoverage);
  Bound lx, ux, ly, uy;
  AxisBounds(p.x(), params.field_x, params, &lx, &ux);
  AxisBounds(p.y(), params.field_y, params, &ly, &uy);
  const int first_bound = qp.row_count;
  qp.Add(Vec3(1, 0, 0), lx.value, lx.tag);
  qp.Add(Vec3(-1, 0, 0), -ux.value, ux.tag);
  qp.Add(Vec3(0, 1, 0), ly.value, ly.tag);
  qp.Add(Vec3(0, -1, 0), -uy.value, uy.tag);
  const int first_collision = qp.row_count;

  auto add_collision = [&](const Vec2& q) {
    const Vec2 d = p - q;
    const double b = d.squaredNorm() - params.d_ca_m * params.d_ca_m;
    qp.Add(Vec3(2.0 * d.x(), 2.0 * d.y(), 0.0), -params.collision_gain * b, kTagCollision);
  };
  if (params.collision_mode == CollisionMode::kNearestOnly) {
    double best = std::numeric_limits<double>::infinity();
    const Vec2* nearest = nullptr;
    for (const Vec2& q : obstacles) {
      const double d2 = (p - q).squaredNorm();
      if (d2 < best) {
        best = d2;
        nearest = &q;
      }
    }
    if (nearest != nullptr) add_collision(*nearest);
  } else {
    const double range2 = params.collision_range_m * params.collision_range_m;
    for (const Vec2& q : obstacles) {
      if ((p - q).squaredNorm() <= range2 && qp.row_count < SmallQp::kMaxRows) add_collision(q);
    }
  }
  out.collision_rows = qp.row_count - first_collision;

  QpSolution sol = SolveSmallQp(qp);
  if (sol.status == QpStatus::kInfeasible) {
    // Fallback (header comment): a violated barrier may not get worse, but need not recover
    // within one step. u = 0 satisfies every relaxed row.
    for (int r = first_bound; r < first_bound + 4; ++r) qp.rows[r].b = std::min(qp.rows[r].b, 0.0);
    for (int r = first_collision; r < qp.row_count; ++r) qp.rows[r].b = std::min(qp.rows[r].b, 0.0);
    sol = SolveSmallQp(qp);
    out.relaxed = true;
  }
  out.status = sol.status;
  if (sol.status != QpStatus::kOptimal) return out;  // cannot happen: u = 0 is feasible
  out.u = sol.z.head<2>();
  out.w = sol.z.z();
  for (int r = 0; r < qp.row_count; ++r) {
    if (!(sol.active & (1ull << r))) continue;
    switch (qp.rows[r].tag) {
      case kTagCoverage:
        out.active |= kActiveCoverage;
        break;
      case kTagSpeed:
        out.active |= kActiveSpeed;
        break;
      case kTagBoundary:
        out.active |= kActiveBoundary;
        break;
      default:
        out.active |= kActiveCollision;
    }
  }
  return out;
}

}  // namespace vantage::core
