// SolveSmallQp against an independent exact method on the controller's problem shape:
// minimise h_u‖u − c_u‖² + w² s.t. ξ1ᵀu − w ≥ −ξ2, bounds on u, half-planes gᵀu ≥ β.
// Eliminating w (w* = min(0, ξ1ᵀu + ξ2)) leaves a convex, C¹, piecewise-quadratic f(u) over a
// convex polygon. The polygon is clipped exactly (Sutherland–Hodgman); the minimum is the
// stationary point of a piece when that lies inside, else the best point on an edge, where f is
// a 1-D piecewise quadratic minimised in closed form.
#include "common/core/small_qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

namespace vantage::core {
namespace {

struct HalfPlane {
  Vec2 g;
  double beta;  // gᵀu ≥ beta
};

struct Instance {
  double hu;
  Vec2 cu;
  Vec2 xi1;
  double xi2;
  Vec2 lo, hi;
  std::vector<HalfPlane> planes;
};

double F(const Instance& in, const Vec2& u) {
  const double s = in.xi1.dot(u) + in.xi2;
  const double w = std::min(0.0, s);
  return in.hu * (u - in.cu).squaredNorm() + w * w;
}

std::vector<Vec2> Clip(std::vector<Vec2> poly, const HalfPlane& hp) {
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const double fa = hp.g.dot(a) - hp.beta, fb = hp.g.dot(b) - hp.beta;
    if (fa >= 0) out.push_back(a);
    if ((fa >= 0) != (fb >= 0)) out.push_back(a + (b - a) * (fa / (fa - fb)));
  }
  return out;
}

// Minimum of the convex 1-D quadratic q(t) = α t² + β t on [t0, t1].
double MinQuadratic(double alpha, double beta, double t0, double t1) {
  if (t1 < t0) return t0;
  double t = alpha > 0 ? -beta / (2 * alpha) : (beta > 0 ? t0 : t1);
  return std::clamp(t, t0, t1);
}

std::optional<double> BruteForce(const Instance& in, Vec2* arg) {
  std::vector<Vec2> poly = {{in.lo.x(), in.lo.y()},
                            {in.hi.x(), in.lo.y()},
                            {in.hi.x(), in.hi.y()},
                            {in.lo.x(), in.hi.y()}};
  for (const HalfPlane& hp : in.planes) {
    poly = Clip(poly, hp);
    if (poly.empty()) return std::nullopt;
  }
  auto inside = [&](const Vec2& u) {
    if (u.x() < in.lo.x() || u.x() > in.hi.x() || u.y() < in.lo.y() || u.y() > in.hi.y())
      return false;
    for (const HalfPlane& hp : in.planes)
      if (hp.g.dot(u) < hp.beta) return false;
    return true;
  };
  // Interior stationary points of the two pieces.
  const Vec2 a = in.cu;  // piece s ≥ 0: minimiser c_u
  if (in.xi1.dot(a) + in.xi2 >= 0 && inside(a)) {
    *arg = a;
    return F(in, a);
  }
  // piece s ≤ 0: h_u(u − c) + (ξ1ᵀu + ξ2) ξ1 = 0
  const Eigen::Matrix2d M = in.hu * Eigen::Matrix2d::Identity() + in.xi1 * in.xi1.transpose();
  const Vec2 b = M.ldlt().solve(in.hu * in.cu - in.xi2 * in.xi1);
  if (in.xi1.dot(b) + in.xi2 <= 0 && inside(b)) {
    *arg = b;
    return F(in, b);
  }
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 p0 = poly[i], d = poly[(i + 1) % poly.size()] - p0;
    // s(t) = s0 + s1 t; breakpoint where s = 0.
    const double s0 = in.xi1.dot(p0) + in.xi2, s1 = in.xi1.dot(d);
    std::vector<std::pair<double, double>> pieces;
    double tb = s1 != 0 ? -s0 / s1 : -1.0;
    if (tb > 0 && tb < 1) {
      pieces = {{0, tb}, {tb, 1}};
    } else {
      pieces = {{0, 1}};
    }
    for (auto [t0, t1] : pieces) {
      const double tm = 0.5 * (t0 + t1);
      const bool negative = s0 + s1 * tm < 0;
      // h_u‖p0 + t d − c‖² (+ (s0 + s1 t)² on the negative piece), dropping constants.
      double alpha = in.hu * d.squaredNorm(), beta = 2 * in.hu * d.dot(p0 - in.cu);
      if (negative) {
        alpha += s1 * s1;
        beta += 2 * s0 * s1;
      }
      const double t = MinQuadratic(alpha, beta, t0, t1);
      const Vec2 u = p0 + t * d;
      const double v = F(in, u);
      if (v < best) {
        best = v;
        *arg = u;
      }
    }
  }
  return best;
}

SmallQp ToQp(const Instance& in) {
  SmallQp qp;
  qp.weight = Vec3(in.hu, in.hu, 1.0);
  qp.target = Vec3(in.cu.x(), in.cu.y(), 0.0);
  qp.Add(Vec3(in.xi1.x(), in.xi1.y(), -1.0), -in.xi2, 0);
  qp.Add(Vec3(1, 0, 0), in.lo.x(), 1);
  qp.Add(Vec3(-1, 0, 0), -in.hi.x(), 1);
  qp.Add(Vec3(0, 1, 0), in.lo.y(), 1);
  qp.Add(Vec3(0, -1, 0), -in.hi.y(), 1);
  for (const HalfPlane& hp : in.planes) qp.Add(Vec3(hp.g.x(), hp.g.y(), 0.0), hp.beta, 2);
  return qp;
}

Instance Random(std::mt19937_64& rng, bool allow_infeasible) {
  std::uniform_real_distribution<double> u01(0.0, 1.0), sym(-1.0, 1.0);
  Instance in;
  in.hu = std::pow(10.0, -5.0 + 5.0 * u01(rng));  // ε from 1e-5 to 1
  in.cu = Vec2::Zero();
  if (u01(rng) >= 0.6) in.cu = Vec2(sym(rng), sym(rng)) * 0.7;
  const double scale = std::pow(10.0, -3.0 + 4.0 * u01(rng));
  in.xi1 = Vec2(sym(rng), sym(rng)) * scale;
  in.xi2 = sym(rng) * scale * (u01(rng) < 0.3 ? 0.01 : 1.0);
  const double v = 0.1 + u01(rng);
  in.lo = Vec2(-v, -v);
  in.hi = Vec2(v, v);
  if (u01(rng) < 0.3) in.lo.x() = -v * u01(rng);  // a boundary CBF tightening a bound
  if (u01(rng) < 0.3) in.hi.y() = v * u01(rng);
  const int planes = static_cast<int>(u01(rng) * 4.0);
  for (int j = 0; j < planes; ++j) {
    const Vec2 g = Vec2(sym(rng), sym(rng)) * 2.0;
    // β ≤ 0 keeps u = 0 feasible (barriers non-negative); β > 0 may make it infeasible.
    const double beta = allow_infeasible && u01(rng) < 0.3 ? u01(rng) * 1.5 : -u01(rng) * 0.8;
    in.planes.push_back({g, beta});
  }
  return in;
}

TEST(SmallQp, MatchesExactGeometricMethodOn20000RandomInstances) {
  std::mt19937_64 rng(20240617);
  int solved = 0, infeasible = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Instance in = Random(rng, trial % 2 == 1);
    Vec2 arg;
    const auto expect = BruteForce(in, &arg);
    const QpSolution sol = SolveSmallQp(ToQp(in));
    if (!expect) {
      EXPECT_EQ(sol.status, QpStatus::kInfeasible) << "trial " << trial;
      ++infeasible;
      continue;
    }
    ASSERT_EQ(sol.status, QpStatus::kOptimal) << "trial " << trial;
    ++solved;
    const Vec2 u = sol.z.head<2>();
    // Objective (with w eliminated, the solver's w must be the optimal one too).
    EXPECT_NEAR(sol.objective, *expect, 1e-9 * std::max(1.0, std::abs(*expect))) << trial;
    EXPECT_NEAR(F(in, u), *expect, 1e-9 * std::max(1.0, std::abs(*expect))) << trial;
    // Constraints satisfied (to rounding).
    const double tol = 1e-9;
    EXPECT_GE(in.xi1.dot(u) + in.xi2 - sol.z.z(), -tol * (1 + in.xi1.norm())) << trial;
    EXPECT_GE(u.x(), in.lo.x() - tol);
    EXPECT_LE(u.x(), in.hi.x() + tol);
    EXPECT_GE(u.y(), in.lo.y() - tol);
    EXPECT_LE(u.y(), in.hi.y() + tol);
    for (const HalfPlane& hp : in.planes) EXPECT_GE(hp.g.dot(u), hp.beta - tol * (1 + hp.g.norm()));
  }
  EXPECT_GT(solved, 15000);
  EXPECT_GT(infeasible, 100);  // the infeasible branch is exercised
}

TEST(SmallQp, UnconstrainedAndSingleRowByHand) {
  SmallQp qp;
  qp.weight = Vec3(1e-4, 1e-4, 1.0);
  qp.Add(Vec3(1.0, 0.0, -1.0), -0.5, 0);  // u_x − w ≥ −0.5: satisfied at 0
  QpSolution s = SolveSmallQp(qp);
  ASSERT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_EQ(s.z, Vec3::Zero());
  EXPECT_EQ(s.active, 0u);
  // u_x − w ≥ 1: min ε u² + w² with w = u − 1 → u = 1/(1+ε), w = −ε/(1+ε).
  qp.rows[0].b = 1.0;
  s = SolveSmallQp(qp);
  ASSERT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_NEAR(s.z.x(), 1.0 / (1.0 + 1e-4), 1e-15);
  EXPECT_NEAR(s.z.z(), -1e-4 / (1.0 + 1e-4), 1e-15);
  EXPECT_EQ(s.active, 1u);
  // Add u_x ≤ 0.5: then u = 0.5, w = −0.5, both rows active.
  qp.Add(Vec3(-1.0, 0.0, 0.0), -0.5, 1);
  s = SolveSmallQp(qp);
  EXPECT_NEAR(s.z.x(), 0.5, 1e-15);
  EXPECT_NEAR(s.z.z(), -0.5, 1e-15);
  EXPECT_EQ(s.active, 3u);
}

TEST(SmallQp, ReportsInfeasibleAndBadWeights) {
  SmallQp qp;
  qp.Add(Vec3(1, 0, 0), 1.0, 0);
  qp.Add(Vec3(-1, 0, 0), 0.0, 0);  // u_x ≥ 1 and u_x ≤ 0
  EXPECT_EQ(SolveSmallQp(qp).status, QpStatus::kInfeasible);
  qp.rows[0].b = NAN;
  EXPECT_EQ(SolveSmallQp(qp).status, QpStatus::kInfeasible);
  SmallQp bad;
  bad.weight = Vec3(1, 0, 1);
  EXPECT_THROW(SolveSmallQp(bad), std::invalid_argument);
}

}  // namespace
}  // namespace vantage::core
