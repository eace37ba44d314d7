#include "common/core/cao_flight.hpp"

#include <algorithm>
#include <cmath>

#include "common/core/small_qp.hpp"

namespace vantage::core {

Vec3 StepKinematics3(const Vec3& p, const Vec3& u, double v, double dt) {
  Vec3 w = u.allFinite() ? u : Vec3::Zero();
  for (int a = 0; a < 3; ++a) w[a] = std::clamp(w[a], -v, v);
  return p + w * dt;
}

Vec3 FlightCommand(const Vec3& p, const Vec3& waypoint, std::span<const Vec3> others, const FlightParams& f) {
  // Nominal: straight at the waypoint, at most v on each axis, landing on it when in reach.
  Vec3 nominal = (waypoint - p) / f.dt_s;
  const double peak = nominal.cwiseAbs().maxCoeff();
  if (peak > f.speed_limit_mps) nominal *= f.speed_limit_mps / peak;  // keep the direction
  SmallQp qp;
  qp.target = nominal;
  for (int a = 0; a < 3; ++a) {
    Vec3 e = Vec3::Zero();
    e[a] = 1.0;
    qp.Add(e, -f.speed_limit_mps, 0);
    qp.Add(-e, -f.speed_limit_mps, 0);
  }
  for (const Vec3& q : others) {
    const Vec3 d = p - q;
    const double b = d.squaredNorm() - f.d_r * f.d_r;
    if (qp.row_count >= SmallQp::kMaxRows) break;
    qp.Add(2.0 * d, -f.collision_gain * std::max(b, 0.0), 1);  // b < 0: do not get worse
  }
  const QpSolution s = SolveSmallQp(qp);
  return s.status == QpStatus::kOptimal ? s.z : Vec3::Zero();
}

}  // namespace vantage::core
