#include "common/core/cao_flight.hpp"

#include <algorithm>
#include <cmath>

namespace vantage::core {

Vec3 StepKinematics3(const Vec3& p, const Vec3& u, double v, double dt) {
  Vec3 w = u.allFinite() ? u : Vec3::Zero();
  for (int a = 0; a < 3; ++a) w[a] = std::clamp(w[a], -v, v);
  return p + w * dt;
}

Vec3 FlightCommand(const Vec3& p, const Vec3& waypoint, std::span<const Vec3> others,
                   const FlightParams& f) {
  // Nominal: straight at the waypoint, at most v on each axis, landing on it when in reach.
  Vec3 nominal = (waypoint - p) / f.dt_s;
  const double peak = nominal.cwiseAbs().maxCoeff();
  if (peak > f.speed_limit_mps) nominal *= f.speed_limit_mps / peak;  // keep the direction
  // u = s·nominal with the largest s ∈ [0, 1] that every barrier row allows:
  // s·2(p − q)ᵀnominal ≥ −κ·max(b, 0).
  double s_max = 1.0;
  for (const Vec3& q : others) {
    const Vec3 d = p - q;
    const double c = 2.0 * d.dot(nominal);
    if (c >= 0.0) continue;  // moving away from q
    const double beta = f.collision_gain * std::max(d.squaredNorm() - f.d_r * f.d_r, 0.0);
    s_max = std::min(s_max, beta / -c);
  }
  return nominal * std::max(0.0, s_max);
}

}  // namespace vantage::core
