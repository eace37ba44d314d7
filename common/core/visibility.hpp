// What a flying robot sees of a height map (Renzaglia et al. 2012, Section III.1): a terrain
// point q is visible from x when the straight segment from x to q stays above the surface
// and ‖x − q‖ does not exceed the sensor range (unlimited by default, as in the paper).
//
// Choices (also in docs/terrain.md): q is a cell's centre at the cell's height. The segment is
// walked over the map's surface model by WalkSegment (segment.hpp), the same walk the path
// checks use: exact at every breakpoint, no sampling. q is visible when the segment is strictly
// above the surface at every breakpoint before q — grazing counts as hidden, since a camera
// cannot see a surface edge-on. With columns the target cell must be entered from above its
// top (else the segment meets its side), unless the robot hovers over it; so with z_max = 1 m
// the top of a 1 m box is invisible from every allowed position, as the issue expects.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "common/core/terrain.hpp"

namespace vantage::core {

inline constexpr double kUnlimitedRange = std::numeric_limits<double>::infinity();
inline constexpr int kCeilingViews = 64;  ///< VisibilityCeiling: viewpoints tried per cell, at most

/// True when the terrain point of cell (tx, ty) is visible from x.
bool Visible(const HeightMap& terrain, const Vec3& x, int tx, int ty, double range_m);

/// How VisibleCells decides (scenario key sensor.visibility).
enum class VisibilityMethod {
  kExact,  ///< Visible() for every cell: one walk per cell, O(N^1.5) per robot
  kSweep,  ///< SweepVisible: O(N) per robot, an approximation (measured: docs/terrain.md)
};

/// The indices of every cell visible from x, in index order.
void VisibleCells(const HeightMap& terrain, const Vec3& x, double range_m, std::vector<int>* out,
                  VisibilityMethod method = VisibilityMethod::kExact);

/// Line of sight from x to every cell at once, by horizon propagation (the approach of Wang et
/// al.'s and GDAL's viewsheds, on this project's surface models): lines of cell centres are swept
/// outward from the robot, in four directions; a centre's horizon — the steepest slope
/// (height − z_x) / distance of the surface seen along its segment — is the horizon at the point
/// p where the segment crosses the previous line, plus the exact walk (WalkSegment) over the one
/// line-spacing from p to the centre. The one approximation: the horizon at p is interpolated
/// between the two centres beside it on that line, whose segments run beside the segment to p,
/// not along it. Centres within 3 lines of the robot are walked exactly. A centre is visible
/// when its own slope is steeper than its horizon (grazing hidden, as Visible). `visible`
/// gets one flag per cell; the share of cells it decides differently from Visible is measured
/// in the tests and docs/terrain.md.
void SweepVisible(const HeightMap& terrain, const Vec3& x, std::vector<std::uint8_t>* visible);
/// SweepVisible as the x86-64 baseline compiles it, whatever the CPU: SweepVisible runs the copy
/// built for the best instruction set the CPU has (AVX2, SSE4.1 or none; visibility.cpp), and the
/// tests check that every copy decides the same.
void SweepVisibleBaseline(const HeightMap& terrain, const Vec3& x,
                          std::vector<std::uint8_t>* visible);
/// How many centres SweepVisible has walked again in doubt on this thread (a diagnostic).
long SweepExactCount();

/// The share of the terrain (by area) visible from some feasible position: any (x, y) of the
/// area at altitudes [h + d, top(h)], top(h) = min(z_max, h + agl_max) (h the ground at the
/// viewpoint). Raising a viewpoint raises every point of the segment to q, so the band's top is
/// the best altitude. A cell a robot may hover over (h + d ≤ top(h)) is seen from straight above
/// (if within range): no ray is cast. Every other cell is tried from every `stride`-th cell
/// centre at its top where a robot may be, nearest first (rings of that grid around the cell),
/// until one sees it — at most the kCeilingViews nearest, so that a terrain whose peaks rise
/// above z_max costs seconds, not minutes (beyond that many viewpoints the ceiling is a lower
/// bound; measured in docs/terrain.md);
/// with columns, a cell at or above z_max is never seen (its top must be entered from above).
double VisibilityCeiling(const HeightMap& terrain, double z_max, double d, double range_m,
                         int stride, double agl_max = std::numeric_limits<double>::infinity());

}  // namespace vantage::core
