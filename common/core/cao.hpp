// Cognitive-based Adaptive Optimization for multi-robot 3-D coverage (Renzaglia et al. 2012,
// Sections II–III), SPSA (Remark 4), the SPSA→CAO hybrid and plain random search, on one
// interface: the mission measures J at the current configuration, Observe()s it, and flies to
// what Next() returns.
//
// CAO, as in the paper: Ĵ_k = θ_kᵀφ(X) with φ the constant, (L−1)/2 random 2nd-order and
// (L−1)/2 random 3rd-order monomials of the robots' coordinates (L = 6M+1 by default); θ_k by
// least squares over the last L + T_h measurements (2.6); N = 6M candidates X + α_k ζ with
// ζ ~ N(0, I) (Remark 2) and α_k = α/(k+1)^η (3.12); infeasible candidates discarded; the one
// with the best Ĵ_k chosen (2.7).
//
// Choices the paper leaves open (also in the README, each tested):
// - Coordinates are scaled to [0, 1] before φ: x and y from the area's low corner, z from
//   z_lo = min(0, the lowest ground) to z_max. When the area starts at 0 (the paper's) this is
//   the paper's raw coordinates up to one factor per axis, so the monomials span the same
//   functions and Ĵ is the paper's; a surveyed model's coordinates (a UTM easting of 6·10⁵ m)
//   keep the least squares conditioned. θ is the minimum-norm solution (complete orthogonal
//   decomposition) when the window is rank-deficient. (Centring them instead, on [−1, 1], made
//   the gradient of every monomial vanish at the area's middle, where the team ends: mean J̄
//   over six seeds of IV.4 with K = 30 was 3.3× higher, and IV.2.1 stuck one seed in six.)
// - T_h = L (a window of 2L measurements); η = 0.25.
// - Exploration: until the window holds E = L measurements (optimizer.explore sets a smaller
//   E) there is no estimate worth minimising, and CAO flies to a random feasible candidate
//   (status kExploring), which is what gathers the data; with E < L, θ is fitted by minimum
//   norm until L measurements exist. (E = 3M + 1, enough for a local linear model, was tried
//   as the default: on a 30 km DEM, 3 seeds each, it ended 400 iterations at 90.8 / 92.4 /
//   88.9 % of the ceiling with 10 / 20 / 40 robots, against 90.7 / 90.8 / 92.1 % with E = L:
//   no gain, so the paper's L stays.) run.iterations defaults to 300 + E, so a larger team,
//   which explores longer, still gets 300 estimated steps.
// - No feasible candidate: the robots stay (kNoFeasibleCandidate) and the next step draws anew.
// - Feasibility: the paper discards a candidate when any robot in it is infeasible
//   (FeasibilityRule::kDiscardCandidate). The default, kKeepRobot, keeps each robot whose own
//   move is infeasible where it is, inside the candidate (and any robot that would come
//   closer than d_r to a kept one), which keeps large teams from sticking. A pair may end
//   closer than d_r only if it already was and does not get closer (the paper's teams start
//   1 cm apart).
// - SPSA (Remark 4) minimises (the remark's "+" would climb J): an even step perturbs the
//   base X_b by β_k·Δ, Δ Bernoulli ±1; the odd step estimates g_c = (J_p − J_b)/(X_p − X_b)_c and
//   moves from X_b against g, scaled so that the largest coordinate step is α_k (no tuning to
//   the scale of J), β_k = α_k. Feasibility as good as CAO's: a refused perturbation is drawn
//   again, up to N times (CAO's candidates); a refused gradient step is halved, up to 6 times;
//   a step that cannot move reports kNoFeasibleCandidate (it stays), never kMoved.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "common/core/geometry.hpp"

namespace vantage::core {

using Configuration = std::vector<Vec3>;

enum class FeasibilityRule : std::uint8_t { kKeepRobot = 0, kDiscardCandidate = 1 };
enum class OptimizerKind : std::uint8_t { kCao = 0, kSpsa = 1, kHybrid = 2, kRandom = 3 };

const char* ToString(OptimizerKind k);

/// Whether robot i may fly from `from` to `to` (area, altitude, terrain clearance, path), and
/// the minimum distance between robots. Supplied by the mission from what the sensors reported.
struct Feasibility {
  std::function<bool(int robot, const Vec3& from, const Vec3& to)> move;
  double d_r = 0.0;
};

struct OptimizerParams {
  OptimizerKind kind = OptimizerKind::kCao;
  int L = 0;        ///< regressor size; 0 → 6M + 1 (made odd)
  int N = 0;        ///< candidates; 0 → 6M
  int T_h = -1;     ///< extra window; −1 → L
  int explore = 0;  ///< exploration rounds E; 0 → L (ExplorationIterations)
  double alpha =
      0.3;  ///< metres; the mission derives it from the terrain (DefaultAlpha) when unset
  double eta = 0.25;
  FeasibilityRule rule = FeasibilityRule::kKeepRobot;
  int hybrid_spsa_steps = 15;  ///< the paper: "the first 10–20 time-steps"
  Interval area_x{0, 10};
  Interval area_y{0, 10};
  double z_max = 1.0;
  double z_lo =
      0.0;  ///< z is scaled to [0, 1] over [z_lo, z_max]; the mission: min(0, lowest ground)
  std::uint64_t seed = 1;  ///< regressor choice
};

/// What a step did. kKept: SPSA's gradient step is the configuration the team is already at —
/// the perturbation lowered J, and SPSA's step, ±α_k in every coordinate as the perturbation
/// was (a one-sided estimate with a ±1 perturbation has equal magnitudes in every component,
/// and the step is normalised to α_k), lands back on it — so the team stays there, rightly.
enum class StepStatus : std::uint8_t {
  kMoved = 0,
  kExploring = 1,
  kNoFeasibleCandidate = 2,
  kKept = 3
};
const char* ToString(StepStatus s);

struct StepResult {
  Configuration next;
  StepStatus status = StepStatus::kMoved;
  int feasible_candidates = 0;
  double predicted = 0.0;  ///< Ĵ of the choice (CAO)
};

class CostOptimizer {
 public:
  virtual ~CostOptimizer() = default;
  /// The measured cost J at configuration X (where the robots are now).
  virtual void Observe(const Configuration& X, double J) = 0;
  /// Where to fly next from X.
  virtual StepResult Next(const Configuration& X, const Feasibility& feasible,
                          std::mt19937_64& rng) = 0;
};

/// L: optimizer.L, or 6M + 1; made odd.
int RegressorSize(const OptimizerParams& params, int robots);

/// E, the rounds CAO explores before it estimates: L, or optimizer.explore if smaller.
int ExplorationIterations(const OptimizerParams& params, int robots);

/// Throws std::invalid_argument for a bad parameter (no robots, α ≤ 0, η outside (0, 1)).
std::unique_ptr<CostOptimizer> MakeOptimizer(const OptimizerParams& params, int robots);

/// Applies the feasibility rule to a candidate from X: nullopt when the candidate is dropped.
std::optional<Configuration> ApplyRule(const Configuration& X, Configuration candidate,
                                       const Feasibility& feasible, FeasibilityRule rule);

/// The random regressor of Section III.2 over `variables` coordinates: index lists of each
/// monomial (empty = the constant).
std::vector<std::vector<int>> MakeRegressor(int L, int variables, std::mt19937_64& rng);

}  // namespace vantage::core
