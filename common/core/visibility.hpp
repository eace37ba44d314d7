// What a flying robot sees of a height map (Renzaglia et al. 2012, Section III.1): a terrain
// point q is visible from x when the straight segment from x to q stays above the surface
// and ‖x − q‖ does not exceed the sensor range (unlimited by default, as in the paper).
//
// Choices (also in the README): q is a cell's centre at the cell's height. The segment is
// walked cell by cell (an exact grid traversal, not sampling); the terrain being flat within a
// cell, the segment passes below a crossed cell's surface iff one of its ends in that cell is
// at or below the surface — grazing counts as hidden, since a camera cannot see a surface
// edge-on. The target cell itself must be entered from above its top (else the segment meets
// its side), unless the robot hovers over it. So with z_max = 1 m the top of a 1 m box is
// invisible from every allowed position, as the issue expects.
#pragma once

#include <limits>
#include <vector>

#include "common/core/terrain.hpp"

namespace vantage::core {

inline constexpr double kUnlimitedRange = std::numeric_limits<double>::infinity();

/// True when the terrain point of cell (tx, ty) is visible from x.
bool Visible(const HeightMap& terrain, const Vec3& x, int tx, int ty, double range_m);

/// The indices of every cell visible from x, in index order.
void VisibleCells(const HeightMap& terrain, const Vec3& x, double range_m, std::vector<int>* out);

/// The share of the terrain (by area) visible from some feasible position: any (x, y) of the
/// area at altitudes [h + d, z_max], sampled at every `stride`-th cell centre at z_max (the
/// highest a robot may fly there, where z_max ≥ h + d). Cells are tried from the viewpoints
/// nearest them first.
double VisibilityCeiling(const HeightMap& terrain, double z_max, double d, double range_m, int stride);

}  // namespace vantage::core
