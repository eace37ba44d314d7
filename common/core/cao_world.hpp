// The pieces of the CAO coverage mission around the optimiser (Renzaglia et al. 2012,
// Section III): what the sensors report, the map the coordinator builds from the reports, the
// measured cost (3.11), and the feasibility of a move judged from reported terrain only.
#pragma once

#include <cstdint>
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
};

/// The terrain as the sensors reported it: per cell, whether any robot has seen it and the
/// height reported (the latest report wins).
class KnownTerrain {
 public:
  explicit KnownTerrain(const Grid2D& grid);
  const Grid2D& grid() const { return grid_; }
  void Report(std::span<const int> cells, std::span<const double> heights);
  bool Seen(int cell) const { return seen_[cell] != 0; }
  double Height(int cell) const { return z_[cell]; }
  int seen_count() const { return seen_count_; }

 private:
  Grid2D grid_;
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

/// Robot move from `from` to `to`, judged from reported terrain only: `to` inside the area
/// and at most z_max; every cell the straight path crosses (an exact grid traversal, the cell
/// under `to` included) seen and at least d below the path's lowest point in it. A cell never
/// seen is not assumed free.
bool MoveFeasible(const KnownTerrain& known, const CaoConstraints& c, const Vec3& from, const Vec3& to);

/// Constraint violations of a step against the true terrain (must stay 0): a robot outside
/// the area or above z_max, closer than d to the true terrain at its end or along its path
/// (the same traversal as MoveFeasible), or two robots ending closer than d_r and closer than they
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
int RefuseUnsafe(const HeightMap& truth, const CaoConstraints& c, const Configuration& from, Configuration* to);

}  // namespace vantage::core
