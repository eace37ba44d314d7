// The three roles of the angle-aware mission as pure state machines, shared by the processes
// (simulator/, coordinator/, agent/) and by the single-process reference run, so that both
// compute the same numbers tick for tick.
//
// Tick k (lockstep, DESIGN.md): the simulator holds p_k; each agent computes u_k from p_k, its
// live neighbours' p_k and the patch of ψ_k the coordinator cut around p_{k−1}; the simulator
// steps p_{k+1} = p_k + sat(u_k)·dt; the coordinator folds p_k into ψ (ψ_{k+1}).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "common/core/angle_probe.hpp"
#include "common/core/controller.hpp"
#include "common/core/exact_field.hpp"
#include "common/core/importance.hpp"
#include "common/core/safety_filter.hpp"
#include "common/core/virtual_field.hpp"

namespace vantage::core {

/// Everything the maths of one angle-aware mission needs, in core types.
struct AngleAwareSetup {
  VirtualFieldSpec target;
  double altitude_m = 1.0;  ///< z_c
  double field_cell_m = 0.03;
  ControllerParams controller;  ///< includes the field 𝒫 (field_x, field_y)
  double dt_s = 0.05;
  std::int64_t ticks = 0;    ///< K: commands u_0 … u_{K−1}
  std::vector<Vec2> starts;  ///< p_0 per drone (id = index + 1)
  /// Exact mode: the coordinator owns φ over every 5-D cell and sends each agent the terms of
  /// (5); otherwise the compressed ψ of Section V and patches of it.
  bool exact_field = false;
  /// The angle-blind baseline: the agents' QP runs on a 2-D field of the ground, each ground
  /// cell seen from straight above (ζ(q) = (x, y)); the mission is still scored on the 5-D field.
  bool angle_blind = false;
  /// The mapping pilot's survey (`controller: lawnmower`, core/survey.hpp): the agents fly
  /// parallel lanes instead of the QP; the mission is still scored on the field.
  bool survey = false;
  double survey_side_overlap = 0.7;
  /// Completion mode (off by default, so the paper's behaviour stays reproducible): a drone
  /// whose share has nothing left worth its time (I_i < γ) gets a nominal input u_nom towards
  /// the nearest cell of its Voronoi-like set still worth visiting, inside the same QP; the
  /// mission ends when J/J0 < target_j_ratio.
  struct Completion {
    bool enabled = false;
    double target_j_ratio = 1e-6;
    /// A cell is worth visiting when ψ_k > worth_fraction · target_j_ratio · Σψ(0)/l: were every
    /// cell at that level, J/J0 would be worth_fraction times the target.
    double worth_fraction = 0.1;
  } completion;
  /// The simulator's safety filter (safety_filter.hpp): true refuses unsafe steps (the
  /// default); false (safety.filter: off) flies the controller's commands as they are, as the
  /// paper does, and only counts the unsafe ones.
  bool safety_filter = true;
};

/// The simulator's safety filter for the setup: the drone field, d_ca, and whether it refuses
/// (safety.filter).
Geofence FenceOf(const AngleAwareSetup& setup);

/// The drone-field grid 𝒳 of the setup.
Grid2D MakeFieldGrid(const AngleAwareSetup& setup);

/// ψ(t0) of (6) for φ(t0) = 1. Throws std::invalid_argument when some ζ(q_j) falls outside the
/// drone field 𝒫 (those cells could never be seen and Σψ(0) = m would fail).
CompressedImportance MakeInitialImportance(const AngleAwareSetup& setup);

/// Radius of the patch the coordinator cuts around p_{k−1} so that it covers the agent's
/// coverage window at p_k: truncation radius + the longest step √2·v·dt, with margin.
double PatchRadius(const AngleAwareSetup& setup);

/// p_{k+1} = p_k + sat(u_k)·dt with sat clamping each component to [−v, v] (the box 𝒰).
/// A non-finite command counts as zero (the drone hovers).
Vec2 StepKinematics(const Vec2& p, const Vec2& u, double speed_limit_mps, double dt_s);

/// A quadrotor-like velocity tracker (real time's `dynamics.model: velocity_tracker`): the
/// flight controller tracks the commanded velocity s = sat(u) (0 to hover) with a first-order
/// lag τ and an acceleration limit a per axis,
///   v̇ = (s − v)/τ,  |v̇_x|, |v̇_y| ≤ a,  ṗ = v.
/// One step of h: Δv = (s − v)(1 − e^{−h/τ}) (the lag's exact response to a constant s), each
/// component clamped to ±a·h, then p ← p + h·(v + v')/2. v stays in the speed box: v' lies
/// between v and s. τ = 0 and a = ∞ is the paper's single integrator.
struct VelocityTracker {
  double tau_s = 0.1;
  double accel_limit_mps2 = 2.0;
  /// How far a drone flying at `speed` still goes after its command drops to zero: at most
  /// speed·τ + speed²/(2a) per axis (the lag's, plus the acceleration limit's, bound).
  double StoppingTime(double speed) const { return tau_s + speed / (2.0 * accel_limit_mps2); }
};
/// One step of h for the tracker: `p`, `v` updated from the command `u`.
void StepTracker(const VelocityTracker& t, const Vec2& u, double speed_limit_mps, double h, Vec2* p,
                 Vec2* v);

/// The lockstep's physical step of one tick, for the simulator and the in-process run alike (so
/// the two stay byte-identical): every drone flies its command u for dt — the paper's
/// p ← p + sat(u)·dt, or with `tracker` StepTracker in kTrackerSubsteps equal sub-steps (dt/10:
/// 5 ms at the paper's dt, the real-time default physics step) — then the safety filter
/// (RefuseUnsafe, safety_filter.hpp) puts back any drone whose step breaks d_ca or the field,
/// and a drone put back stops dead (its velocity zeroed, as in real time); with
/// fence.enforce = false (safety.filter: off) every drone flies its command. `vel` holds the
/// tracker's velocities (untouched without it). Returns how many steps were unsafe (refused,
/// or flown with the filter off).
inline constexpr int kTrackerSubsteps = 10;
int StepTeam(std::vector<Vec2>* p, std::vector<Vec2>* vel, const std::vector<Vec2>& u,
             double speed_limit_mps, double dt_s, const std::optional<VelocityTracker>& tracker,
             const Geofence& fence);

/// The barrier margins the lockstep adds for the tracker: a drone flying at v still goes
/// v·T_stop per axis after its command drops to zero (T_stop = StoppingTime(v)), so the
/// collision barrier is written for d_ca + 2√2·v·T_stop (both drones of a pair, each axis of
/// the speed box) and the boundary barrier keeps v·T_stop from the field's edge. This is the
/// real-time margin (common/realtime.hpp) for data of no age and no loop time: in lockstep a
/// command is computed from the positions of its own tick, as in the paper. Zero without a
/// tracker. AngleAwareAgentCore::set_delay_margins takes them.
struct BarrierMargins {
  double collision_m = 0.0;
  double fence_m = 0.0;
};
BarrierMargins LockstepMargins(const std::optional<VelocityTracker>& tracker,
                               double speed_limit_mps);

/// What the coordinator computes in one tick, before folding p_k in.
struct CoordinatorTick {
  std::vector<CoverageTerms> terms;  ///< exact, angle-aware mode: the terms of (5) per drone
  std::vector<double> j_near;        ///< J_near per drone (Section VI), on the scoring field
};

/// The coordinator's share: the importance fields, J, the patches or terms, the fold.
///
/// Fields by mode: the scoring field (J, J_near, ψ maps) is the compressed ψ of (6), or φ in
/// exact mode. The agents' controller reads the compressed ψ (patches), the 2-D ground field in
/// the angle-blind baseline (patches), or, in exact angle-aware mode, the terms of (5) computed
/// here from φ. Every field folds the same live cameras each tick.
class AngleAwareCoordinatorCore {
 public:
  /// `angle_points`: target points whose φ over every angle is tracked (Fig. 4).
  explicit AngleAwareCoordinatorCore(const AngleAwareSetup& setup,
                                     std::span<const Vec3> angle_points = {});

  double J() const;
  double J0() const { return j0_; }
  const Grid2D& grid() const { return grid_; }
  /// True when the agents get terms of (5) rather than patches.
  bool sends_terms() const { return setup_.exact_field && !setup_.angle_blind; }
  /// The patch of the controller's field around `centre` (an agent's last known position),
  /// `extra_m` wider than PatchRadius (real time: how far the drone may be from `centre` when
  /// it uses the patch beyond one step).
  PsiPatch PatchAround(const Vec2& centre, double extra_m = 0.0) const;
  /// Tick k with the live drones at p_k: the terms and J_near from the fields before the fold,
  /// then every field folds p_k held for dt.
  void Tick(std::span<const Peer> live, CoordinatorTick* out) { Tick(live, out, setup_.dt_s); }
  /// The same with the drones held at p for `interval_s` (real time: the true interval between
  /// two pose stamps); the decay is exact for positions constant over it.
  void Tick(std::span<const Peer> live, CoordinatorTick* out, double interval_s);
  /// ψ over the drone grid from the scoring field (a copy, or φ compressed by (6)).
  std::vector<double> PsiSnapshot() const;
  /// Exact mode: the share of all 5-D cells with φ < 0.1; compressed mode: NaN.
  double Share5dBelow() const;
  const AngleProbe& probe() const { return probe_; }
  /// Completion mode: true once J/J0 < target_j_ratio.
  bool Complete() const;
  /// Completion mode: the centre of the nearest cell still worth visiting (see Completion) in
  /// drone `id`'s Voronoi-like set among `live`, or, when its set has none, the nearest one
  /// anywhere; nullopt when no cell is left.
  std::optional<Vec2> CompletionTarget(int id, std::span<const Peer> live) const;

  /// Everything Tick changes, for checkpoints: restored into a core built from the same setup,
  /// the run goes on bit for bit as if it had not stopped.
  struct State {
    std::vector<double> psi;     ///< compressed ψ (empty in exact mode)
    std::vector<double> ground;  ///< angle-blind ground field (else empty)
    std::vector<float> phi;      ///< exact φ (else empty)
    double phi_j = 0.0;
    std::int64_t phi_below = 0;
    std::vector<double> probe;
  };
  State SaveState() const;
  /// Throws std::invalid_argument when the state does not fit this core's fields.
  void RestoreState(State state);

 private:
  AngleAwareSetup setup_;
  Grid2D grid_;
  std::optional<CompressedImportance> psi_;     // compressed 5-D ψ
  std::optional<CompressedImportance> ground_;  // angle-blind: the 2-D ground field
  std::optional<ExactImportance> phi_;          // exact φ
  AngleProbe probe_;
  double j0_ = 0.0;
  double worth_psi_ = 0.0;
  double patch_radius_;
  std::vector<Vec2> cameras_;
};

/// The angle-blind baseline's field: each ground cell (x, y) of the target seen from straight
/// above, weighted by the number of (z, θh, θv) cells so that Σψ(0) = m as for (6).
CompressedImportance MakeGroundImportance(const AngleAwareSetup& setup);

/// Completion mode's nominal input: full speed towards the target, slowing to land on it in
/// one step when it is closer than v·dt.
Vec2 CompletionNominal(const Vec2& p, const Vec2& target, double speed_limit_mps, double dt_s);

/// One agent's controller state (scratch only; the controller itself is stateless).
class AngleAwareAgentCore {
 public:
  AngleAwareAgentCore(const AngleAwareSetup& setup, int id);
  int id() const { return id_; }
  /// Real time: the collision barrier keeps pairs d_ca + `collision_m` apart, and the boundary
  /// barrier the drone `fence_m` inside the field, in the positions it is given (common/
  /// realtime.hpp derives both from the data's age); 0, 0 is the paper's (lockstep).
  void set_delay_margins(double collision_m, double fence_m);
  /// u_k for this drone at p with the live neighbours `peers` and every other airborne drone
  /// `obstacles`, from ψ_k as seen through `psi`.
  ControlResult Step(const Vec2& p, std::span<const Peer> peers, std::span<const Vec2> obstacles,
                     const PsiView& psi,
                     const std::optional<Vec2>& completion_target = std::nullopt);
  /// u_k from the terms of (5) the coordinator computed (exact mode).
  ControlResult StepWithTerms(const Vec2& p, std::span<const Vec2> obstacles,
                              const CoverageTerms& terms) const;

 private:
  int id_;
  Grid2D grid_;
  ControllerParams params_;
  double base_d_ca_m_;
  Interval base_field_x_, base_field_y_;
  AngleAwareSetup::Completion completion_;
  double dt_s_;
  SeparableGaussian scratch_;
};

}  // namespace vantage::core
