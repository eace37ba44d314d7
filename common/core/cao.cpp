#include "common/core/cao.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <deque>
#include <stdexcept>

namespace vantage::core {
namespace {

// Coordinates scaled to [0, 1] from the area's low corner (x, y) and from z_lo to z_max (z).
Eigen::VectorXd Normalised(const Configuration& X, const OptimizerParams& p) {
  Eigen::VectorXd v(3 * X.size());
  const double sx = 1.0 / p.area_x.length(), sy = 1.0 / p.area_y.length(),
               sz = 1.0 / (p.z_max - p.z_lo);
  for (std::size_t i = 0; i < X.size(); ++i) {
    v[3 * i] = (X[i].x() - p.area_x.lo) * sx;
    v[3 * i + 1] = (X[i].y() - p.area_y.lo) * sy;
    v[3 * i + 2] = (X[i].z() - p.z_lo) * sz;
  }
  return v;
}

class Cao : public CostOptimizer {
 public:
  Cao(const OptimizerParams& p, int robots) : p_(p), m_(robots) {
    L_ = RegressorSize(p, robots);
    explore_ = ExplorationIterations(p, robots);
    N_ = p.N > 0 ? p.N : 6 * robots;
    window_ = L_ + (p.T_h >= 0 ? p.T_h : L_);
    std::mt19937_64 rng(p.seed);
    regressor_ = MakeRegressor(L_, 3 * robots, rng);
  }

  void Observe(const Configuration& X, double J) override {
    history_.push_back({Normalised(X, p_), J});
    while (static_cast<int>(history_.size()) > window_) history_.pop_front();
  }

  StepResult Next(const Configuration& X, const Feasibility& feasible,
                  std::mt19937_64& rng) override {
    const double a = p_.alpha / std::pow(static_cast<double>(k_ + 1), p_.eta);
    ++k_;
    StepResult out;
    out.next = X;
    const bool estimating = static_cast<int>(history_.size()) >= explore_;
    Eigen::VectorXd theta;
    if (estimating) theta = Fit();
    std::normal_distribution<double> gauss(0.0, 1.0);
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < N_; ++j) {
      Configuration c = X;
      for (Vec3& x : c) x += a * Vec3(gauss(rng), gauss(rng), gauss(rng));
      auto ok = ApplyRule(X, std::move(c), feasible, p_.rule);
      if (!ok) continue;
      ++out.feasible_candidates;
      if (!estimating) {  // exploring: the first feasible candidate
        if (out.feasible_candidates == 1) out.next = *ok;
        continue;
      }
      const double jhat = theta.dot(Features(Normalised(*ok, p_)));
      if (jhat < best) {
        best = jhat;
        out.next = *ok;
        out.predicted = jhat;
      }
    }
    out.status = out.feasible_candidates == 0
                     ? StepStatus::kNoFeasibleCandidate
                     : (estimating ? StepStatus::kMoved : StepStatus::kExploring);
    return out;
  }

 private:
  Eigen::VectorXd Features(const Eigen::VectorXd& v) const {
    Eigen::VectorXd f(L_);
    for (int t = 0; t < L_; ++t) {
      double prod = 1.0;
      for (int idx : regressor_[t]) prod *= v[idx];
      f[t] = prod;
    }
    return f;
  }

  Eigen::VectorXd Fit() const {
    Eigen::MatrixXd A(history_.size(), L_);
    Eigen::VectorXd b(history_.size());
    for (std::size_t r = 0; r < history_.size(); ++r) {
      A.row(static_cast<Eigen::Index>(r)) = Features(history_[r].first).transpose();
      b[static_cast<Eigen::Index>(r)] = history_[r].second;
    }
    return A.completeOrthogonalDecomposition().solve(b);
  }

  OptimizerParams p_;
  int m_;
  int L_, explore_, N_, window_;
  std::vector<std::vector<int>> regressor_;
  std::deque<std::pair<Eigen::VectorXd, double>> history_;
  std::int64_t k_ = 0;
};

class Spsa : public CostOptimizer {
 public:
  explicit Spsa(const OptimizerParams& p) : p_(p) {}

  void Observe(const Configuration& X, double J) override {
    last_x_ = X;
    last_j_ = J;
  }

  StepResult Next(const Configuration& X, const Feasibility& feasible,
                  std::mt19937_64& rng) override {
    const double a = p_.alpha / std::pow(static_cast<double>(k_ / 2 + 1), p_.eta);
    // As many tries as CAO has candidates (N = 6M by default).
    const int tries = p_.N > 0 ? p_.N : 6 * static_cast<int>(X.size());
    StepResult out;
    out.next = X;
    // The same place to within rounding (base + (X − base) is X but for the last bits).
    auto near = [](const Configuration& u, const Configuration& v) {
      for (std::size_t i = 0; i < u.size(); ++i)
        for (int d = 0; d < 3; ++d)
          if (std::abs(u[i][d] - v[i][d]) > 1e-9 * std::max(1.0, std::abs(v[i][d]))) return false;
      return true;
    };
    auto take = [&](Configuration c) {
      auto ok = ApplyRule(X, std::move(c), feasible, p_.rule);
      if (!ok || near(*ok, X)) return false;
      out.next = std::move(*ok);
      return true;
    };
    bool moved = false, kept = false;
    if (k_ % 2 == 0) {  // perturb the base: a refused perturbation is drawn again
      base_x_ = X;
      base_j_ = last_j_;
      std::bernoulli_distribution coin(0.5);
      for (int t = 0; t < tries && !moved; ++t) {
        Configuration c = X;
        for (Vec3& x : c)
          for (int d = 0; d < 3; ++d) x[d] += a * (coin(rng) ? 1.0 : -1.0);
        moved = take(std::move(c));
      }
    } else if (X !=
               base_x_) {  // estimate the gradient from (base, perturbed) and step from the base
      double gmax = 0.0;
      std::vector<Vec3> g(X.size(), Vec3::Zero());
      for (std::size_t i = 0; i < X.size(); ++i)
        for (int d = 0; d < 3; ++d) {
          const double delta = X[i][d] - base_x_[i][d];
          if (std::abs(delta) > 1e-12) g[i][d] = (last_j_ - base_j_) / delta;
          gmax = std::max(gmax, std::abs(g[i][d]));
        }
      // A refused step is halved (backtracking), at most 6 times.
      for (int h = 0; h < 6 && gmax > 0.0 && !moved && !kept; ++h) {
        Configuration step = base_x_;
        const double f = std::ldexp(a / gmax, -h);
        for (std::size_t i = 0; i < X.size(); ++i) step[i] -= f * g[i];
        kept = near(step, X);  // the step is the perturbation itself (see kKept)
        if (!kept) moved = take(std::move(step));
      }
    }
    // (An odd step after a perturbation that could not move has no gradient: it stays.)
    out.feasible_candidates = moved || kept ? 1 : 0;
    out.status = moved  ? StepStatus::kMoved
                 : kept ? StepStatus::kKept
                        : StepStatus::kNoFeasibleCandidate;
    ++k_;
    return out;
  }

 private:
  OptimizerParams p_;
  Configuration last_x_, base_x_;
  double last_j_ = 0.0, base_j_ = 0.0;
  std::int64_t k_ = 0;
};

class Hybrid : public CostOptimizer {
 public:
  Hybrid(const OptimizerParams& p, int robots) : p_(p), spsa_(p), cao_(p, robots) {}
  void Observe(const Configuration& X, double J) override {
    spsa_.Observe(X, J);
    cao_.Observe(X, J);  // CAO learns from the SPSA steps too
  }
  StepResult Next(const Configuration& X, const Feasibility& feasible,
                  std::mt19937_64& rng) override {
    return k_++ < p_.hybrid_spsa_steps ? spsa_.Next(X, feasible, rng) : cao_.Next(X, feasible, rng);
  }

 private:
  OptimizerParams p_;
  Spsa spsa_;
  Cao cao_;
  std::int64_t k_ = 0;
};

class RandomSearch : public CostOptimizer {
 public:
  explicit RandomSearch(const OptimizerParams& p) : p_(p) {}
  void Observe(const Configuration& X, double J) override {
    if (best_x_.empty() || J < best_j_) {
      best_x_ = X;
      best_j_ = J;
    }
  }
  StepResult Next(const Configuration& X, const Feasibility& feasible,
                  std::mt19937_64& rng) override {
    const double a = p_.alpha / std::pow(static_cast<double>(k_ + 1), p_.eta);
    ++k_;
    std::normal_distribution<double> gauss(0.0, 1.0);
    StepResult out;
    out.next = X;
    for (int attempt = 0; attempt < 20; ++attempt) {  // a feasible perturbation of the best
      Configuration c = best_x_;
      for (Vec3& x : c) x += a * Vec3(gauss(rng), gauss(rng), gauss(rng));
      // Judged as a flight from where the robots are now.
      if (auto ok = ApplyRule(X, std::move(c), feasible, p_.rule)) {
        out.next = *ok;
        out.feasible_candidates = 1;
        return out;
      }
    }
    out.status = StepStatus::kNoFeasibleCandidate;
    return out;
  }

 private:
  OptimizerParams p_;
  Configuration best_x_;
  double best_j_ = 0.0;
  std::int64_t k_ = 0;
};

}  // namespace

const char* ToString(OptimizerKind k) {
  switch (k) {
    case OptimizerKind::kCao:
      return "cao";
    case OptimizerKind::kSpsa:
      return "spsa";
    case OptimizerKind::kHybrid:
      return "hybrid";
    case OptimizerKind::kRandom:
      return "random";
  }
  return "?";
}

const char* ToString(StepStatus s) {
  switch (s) {
    case StepStatus::kMoved:
      return "moved";
    case StepStatus::kExploring:
      return "exploring";
    case StepStatus::kNoFeasibleCandidate:
      return "no_feasible_candidate";
    case StepStatus::kKept:
      return "kept";
  }
  return "?";
}

int RegressorSize(const OptimizerParams& p, int robots) {
  const int L = p.L > 0 ? p.L : 6 * robots + 1;
  return L % 2 == 0 ? L + 1 : L;
}

int ExplorationIterations(const OptimizerParams& p, int robots) {
  const int L = RegressorSize(p, robots);
  return p.explore > 0 ? std::min(L, p.explore) : L;
}

std::vector<std::vector<int>> MakeRegressor(int L, int variables, std::mt19937_64& rng) {
  std::uniform_int_distribution<int> pick(0, variables - 1);
  std::vector<std::vector<int>> terms;
  terms.push_back({});  // constant
  const int half = (L - 1) / 2;
  for (int t = 0; t < half; ++t) terms.push_back({pick(rng), pick(rng)});
  for (int t = 0; t < L - 1 - half; ++t) terms.push_back({pick(rng), pick(rng), pick(rng)});
  return terms;
}

std::optional<Configuration> ApplyRule(const Configuration& X, Configuration c,
                                       const Feasibility& feasible, FeasibilityRule rule) {
  const int m = static_cast<int>(X.size());
  std::vector<bool> moved(m, true);
  for (int i = 0; i < m; ++i) {
    if (feasible.move(i, X[i], c[i])) continue;
    if (rule == FeasibilityRule::kDiscardCandidate) return std::nullopt;
    c[i] = X[i];
    moved[i] = false;
  }
  // Separation: a pair may not end closer than d_r unless it was already and does not get
  // closer (the paper's teams start 1 cm apart). The paper drops the candidate; keep-robot
  // reverts the movers of the pair.
  auto too_close = [&](int i, int j) {
    const double now = (c[i] - c[j]).norm();
    return now < feasible.d_r && now < (X[i] - X[j]).norm();
  };
  for (int pass = 0; pass <= m; ++pass) {
    bool changed = false;
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        if (!too_close(i, j)) continue;
        if (rule == FeasibilityRule::kDiscardCandidate) return std::nullopt;
        for (int r : {i, j}) {
          if (moved[r]) {
            c[r] = X[r];
            moved[r] = false;
            changed = true;
          }
        }
      }
    if (!changed) break;
  }
  for (int i = 0; i < m; ++i)
    for (int j = i + 1; j < m; ++j)
      if (too_close(i, j)) return std::nullopt;
  if (std::none_of(moved.begin(), moved.end(), [](bool b) { return b; }))
    return std::nullopt;  // no move left
  return c;
}

std::unique_ptr<CostOptimizer> MakeOptimizer(const OptimizerParams& p, int robots) {
  if (robots < 1) throw std::invalid_argument("optimizer: at least one robot");
  if (!(p.alpha > 0.0)) throw std::invalid_argument("optimizer: alpha must be > 0");
  if (!(p.eta > 0.0 && p.eta < 1.0))
    throw std::invalid_argument("optimizer: eta must be in (0, 1)");
  if (!(p.z_max > p.z_lo)) throw std::invalid_argument("optimizer: z_max must be above z_lo");
  switch (p.kind) {
    case OptimizerKind::kCao:
      return std::make_unique<Cao>(p, robots);
    case OptimizerKind::kSpsa:
      return std::make_unique<Spsa>(p);
    case OptimizerKind::kHybrid:
      return std::make_unique<Hybrid>(p, robots);
    case OptimizerKind::kRandom:
      return std::make_unique<RandomSearch>(p);
  }
  throw std::invalid_argument("optimizer: unknown kind");
}

}  // namespace vantage::core
