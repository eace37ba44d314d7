// The pieces of the CAO coverage mission around the optimiser (Renzaglia et al. 2012,
// Section III): what the sensors report, the map the coordinator builds from the reports, the
// measured cost (3.11), and the feasibility of a move judged from reported terrain only.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "common/core/cao.hpp"
#include "common/core/terrain.hpp"

namespace vantage::core {

struct CaoConstraints {
  Interval x{0, 10};
  Interval y{0, 10};
  double z_max = 1.0;
  double d = 0.1;    ///< clearance above the terrain
  double d_r = 0.1;  ///< minimum distance between robots
  /// The band's top above the ground (constraints.z_max_above_ground_m): at most this high over
  /// the terrain under the robot, besides z_max; infinite = no such limit. On columns the
  /// ground for it is the lowest cell at a boundary (the highest is the ground for d).
  double agl_max = std::numeric_limits<double>::infinity();
};

/// The highest a robot may be at (x, y) over a terrain whose surface there is h.
inline double TopAt(const CaoConstraints& c, double h) { return std::min(c.z_max, h + c.agl_max); }

/// The terrain as the sensors reported it: per cell, whether any robot has seen it and the
/// height reported (the latest report wins).
class KnownTerrain {
 public:
  KnownTerrain(const Grid2D& grid, SurfaceModel model);
  const Grid2D& grid() const { return grid_; }
  SurfaceModel model() const { return model_; }
  void Report(std::span<const int> cells, std::span<const double> heights);
  bool Seen(int cell) const { return seen_[cell] != 0; }
  double Height(int cell) const { return z_[cell]; }
  int seen_count() const { return seen_count_; }

 private:
  Grid2D grid_;
  SurfaceModel model_;
  std::vector<std::uint8_t> seen_;
  std::vector<double> z_;
  int seen_count_ = 0;
};

struct MeasuredCost {
  double J = 0.0;              ///< (3.11)
  double distance_term = 0.0;  ///< ∫_V min_i ‖x_i − q‖² dq
  double visible_area = 0.0;   ///< ∫_V dq (horizontal area)
};

/// J̄ = ∫_V min_i ‖x_i − q‖² dq − K·∫_V dq over the cells visible now (`visible`, each once),
/// each at its reported height, every cell standing for its horizontal area.
MeasuredCost ComputeMeasuredCost(const KnownTerrain& known, std::span<const int> visible,
                                 std::span<const Vec3> robots, double K);

/// The paper's ħ_max (Section III.1): sup f(P) / area, f(P) = ∫ min_i ‖x_i − q‖² dq over the
/// feasible team configurations P, which the paper estimates by simulating random teams over
/// random terrains. Estimated here deterministically, as the largest f/area over the whole team
/// at each corner of the area at z_max (where teams start, far from most of the terrain) and
/// 64 seeded random teams of `robots` (x, y uniform over the area, z uniform in [h + d,
/// TopAt(h)] above each), every cell (at most 4096, evenly strided) counted as if visible. It
/// follows the terrain's extent and relief, as (3.11) needs: twice the scale gives 4×.
double HbarMax(const HeightMap& truth, const CaoConstraints& c, int robots);

/// The default K: 10·ħ_max, the paper's K ∈ [10, 50]·ħ_max (its Fig. 1 found [3, 50]·ħ_max to
/// work). cost.K overrides it (the paper's scenarios set their K = 30).
double DefaultK(const HeightMap& truth, const CaoConstraints& c, int robots);
/// DefaultK's factor: K = kKPerHbarMax·ħ_max.
inline constexpr double kKPerHbarMax = 10.0;

/// The default α of (3.12): 0.1 × the area's shorter side, or 0.2 × range_m if that is smaller
/// (a limited sensor: the footprint's diameter stands for the area). The paper tried α = 0.3,
/// 0.5 and 1 on its 10 m areas, 3-10 % of the side; a step that stays paper-sized on a larger
/// terrain spreads the team slowly (on a 30 km DEM, α = 0.3 m moved 10 robots from 13.6 % to
/// 14.3 % coverage in 400 iterations; 0.1 × the side, 3,000 m, to 91.7 %). docs/terrain.md
/// has the sweep that chose the factor.
double DefaultAlpha(const CaoConstraints& c, double range_m);

/// What DefaultAlpha is 0.1 of: the area's shorter side, or 2·range_m if that is smaller.
double AlphaBasis(const CaoConstraints& c, double range_m);

/// Robot move from `from` to `to`, judged from reported terrain only: `to` inside the area
/// and at most z_max; at every breakpoint of the straight path over the surface model
/// (WalkSegment, the walk line of sight uses, both ends included) the cells that make the
/// ground there seen, and the path at least d and at most agl_max above it (between two
/// breakpoints the height above the ground is linear, so that is exact). A cell never seen is
/// not assumed free.
bool MoveFeasible(const KnownTerrain& known, const CaoConstraints& c, const Vec3& from,
                  const Vec3& to);

/// Constraint violations of a step against the true terrain (must stay 0): a robot outside
/// the area or above z_max, closer than d to the true terrain or higher than agl_max above it,
/// at its end or along its path
/// (the same walk as MoveFeasible), or two robots ending closer than d_r and closer than they
/// were (a team may start closer than d_r, as the paper's does, and must only spread).
int CountViolations(const HeightMap& truth, const CaoConstraints& c, const Configuration& from,
                    const Configuration& to);

/// The terrain mission's flight-stack filter (as RefuseUnsafe in safety_filter.hpp for the
/// angle-aware mission), against the true terrain: a robot whose step from `from` would count as
/// a violation of its own (out of the box, above z_max, a path below terrain + d) hovers at
/// `from` instead; then any pair that would come closer than d_r and closer than it was hovers,
/// until no pair does (hovering never brings a pair closer: at most n rounds). Returns how many
/// steps were refused. Same tolerances as CountViolations, so a step it counts is refused and a
/// step it does not count passes to the bit.
int RefuseUnsafe(const HeightMap& truth, const CaoConstraints& c, const Configuration& from,
                 Configuration* to);

}  // namespace vantage::core
