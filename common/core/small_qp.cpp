#include "common/core/small_qp.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vantage::core {
namespace {

constexpr double kFeasTol = 1e-10;   // relative to the row's scale
constexpr double kDualTol = 1e-10;   // relative to the largest multiplier
constexpr double kSingular = 1e-10;  // relative residual norm below which a row is dependent

struct Scaled {
  Vec3 a;         // ã = H^{-1/2} a
  double b;       // b̃ = b − aᵀc
  double a_norm;  // ‖ã‖
};

bool Feasible(const Scaled* rows, int n, const Vec3& y) {
  const double y_norm = y.norm();
  for (int r = 0; r < n; ++r) {
    const double lhs = rows[r].a.dot(y);
    const double scale = std::max(std::abs(rows[r].b), rows[r].a_norm * y_norm);
    if (lhs < rows[r].b - kFeasTol * scale) return false;
  }
  return true;
}

// The equality-constrained step for an active set: rows ã_1..ã_s (columns of M = [ã_j]),
// minimise ‖y‖² s.t. ã_jᵀy = b̃_j. With M = Q·R (modified Gram–Schmidt, applied twice so Q is
// orthonormal to rounding): y = Q·R⁻ᵀ·b̃ and the multipliers λ = R⁻¹·R⁻ᵀ·b̃. QR rather than the
// normal equations keeps the error at cond(M)·ε instead of cond(M)²·ε, which matters because
// ε = 10⁻⁴ scales the u-rows 100× against the w-row. False when the rows are (relatively)
// dependent.
bool SolveActive(int s, const Vec3* cols, const double* rhs, Vec3* y, double* lambda) {
  Vec3 q[3];
  double r[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (int j = 0; j < s; ++j) {
    Vec3 v = cols[j];
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < j; ++i) {
        const double c = q[i].dot(v);
        r[i][j] += c;
        v -= c * q[i];
      }
    }
    const double norm = v.norm();
    if (!(norm > kSingular * cols[j].norm())) return false;
    r[j][j] = norm;
    q[j] = v / norm;
  }
  double v[3];
  for (int j = 0; j < s; ++j) {  // Rᵀ v = b̃
    double acc = rhs[j];
    for (int i = 0; i < j; ++i) acc -= r[i][j] * v[i];
    v[j] = acc / r[j][j];
  }
  *y = Vec3::Zero();
  for (int j = 0; j < s; ++j) *y += v[j] * q[j];
  for (int j = s - 1; j >= 0; --j) {  // R λ = v
    double acc = v[j];
    for (int i = j + 1; i < s; ++i) acc -= r[j][i] * lambda[i];
    lambda[j] = acc / r[j][j];
  }
  return true;
}

}  // namespace

const char* ToString(QpStatus s) {
  switch (s) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInfeasible:
      return "infeasible";
  }
  return "unknown";
}

void SmallQp::Add(const Vec3& a, double b, std::uint8_t tag) {
  if (row_count >= kMaxRows) {
    throw std::length_error("SmallQp: more than 64 rows");
  }
  rows[row_count++] = {a, b, tag};
}

QpSolution SolveSmallQp(const SmallQp& qp) {
  for (int i = 0; i < 3; ++i) {
    if (!(qp.weight[i] > 0.0) || !std::isfinite(qp.weight[i])) {
      std::ostringstream os;
      os << "SolveSmallQp: weight[" << i << "] = " << qp.weight[i] << " must be positive";
      throw std::invalid_argument(os.str());
    }
  }
  QpSolution sol;
  const Vec3 inv_sqrt_h = qp.weight.cwiseSqrt().cwiseInverse();
  std::array<Scaled, SmallQp::kMaxRows> rows;
  const int n = qp.row_count;
  for (int r = 0; r < n; ++r) {
    const QpRow& row = qp.rows[r];
    if (!row.a.allFinite() || !std::isfinite(row.b) || !qp.target.allFinite()) return sol;
    rows[r].a = row.a.cwiseProduct(inv_sqrt_h);
    rows[r].b = row.b - row.a.dot(qp.target);
    rows[r].a_norm = rows[r].a.norm();
  }

  auto finish = [&](const Vec3& y, std::uint64_t active) {
    sol.status = QpStatus::kOptimal;
    sol.z = qp.target + y.cwiseProduct(inv_sqrt_h);
    sol.objective = y.squaredNorm();
    sol.active = active;
    return sol;
  };

  // Size 0: the unconstrained minimiser y = 0.
  ++sol.subsets_tried;
  if (Feasible(rows.data(), n, Vec3::Zero())) return finish(Vec3::Zero(), 0);

  auto try_subset = [&](int s, const int idx[3], Vec3* y_out) {
    ++sol.subsets_tried;
    Vec3 cols[3];
    double rhs[3];
    for (int i = 0; i < s; ++i) {
      cols[i] = rows[idx[i]].a;
      rhs[i] = rows[idx[i]].b;
    }
    double lambda[3];
    Vec3 y;
    if (!SolveActive(s, cols, rhs, &y, lambda)) return false;
    double lmax = 0.0;
    for (int i = 0; i < s; ++i) lmax = std::max(lmax, std::abs(lambda[i]));
    for (int i = 0; i < s; ++i) {
      if (lambda[i] < -kDualTol * lmax) return false;
    }
    if (!Feasible(rows.data(), n, y)) return false;
    *y_out = y;
    return true;
  };

  Vec3 y;
  int idx[3];
  for (int i = 0; i < n; ++i) {
    idx[0] = i;
    if (try_subset(1, idx, &y)) return finish(y, 1ull << i);
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      idx[0] = i;
      idx[1] = j;
      if (try_subset(2, idx, &y)) return finish(y, (1ull << i) | (1ull << j));
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) {
        idx[0] = i;
        idx[1] = j;
        idx[2] = k;
        if (try_subset(3, idx, &y)) return finish(y, (1ull << i) | (1ull << j) | (1ull << k));
      }
    }
  }
  return sol;  // no KKT point: infeasible
}

}  // namespace vantage::core
