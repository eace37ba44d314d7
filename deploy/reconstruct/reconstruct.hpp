// vantage-reconstruct: a run's image set (common/image_set.hpp) through COLMAP, scored against
// the scene's truth (common/core/surface_score.hpp).
//
// The pipeline (COLMAP 3.8 on the CPU, QT_QPA_PLATFORM=offscreen, every step's output in
// RUN_DIR/reconstruction/colmap.log):
//   1. feature_extractor: SIFT on every image, the run's PINHOLE camera given (not estimated);
//   2. matches_importer: only the pairs the known poses say overlap (camera centres within
//      `pair_radius_m`, at most `pairs_per_image` nearest per image), instead of all N² pairs;
//   3. known poses (the default, `--mode known-poses`): point_triangulator triangulates the
//      matches with the true poses, which it keeps fixed: the map a drone team with good
//      positioning gets. `--mode sfm`: mapper recovers the poses itself (the images registered
//      say how well the views hold together), and the model is brought into the true frame by
//      the similarity that best maps its camera centres onto the true ones;
//   4. model_converter to text; every 3-D point scored at each τ: accuracy, completeness, F,
//      per surface kind.
// Written to RUN_DIR/reconstruction/: report.json, report.md (the table), points.ply (the
// reconstructed points in the true frame, each with its distance to the truth).
#pragma once

#include <string>
#include <vector>

namespace vantage::reconstruct {

struct Options {
  std::string run_dir;
  std::string colmap = "colmap";  ///< the executable (PATH is searched)
  std::string mode = "known-poses";
  std::vector<double> tau_m = {0.005, 0.01, 0.02};
  double pair_radius_m = 0.0;  ///< 0: the ground footprint's width at the target's floor
  int pairs_per_image = 30;
  int threads = 2;
  bool quiet = false;
};

/// Runs the pipeline; returns the process exit code (0 done, 2 bad input or no colmap, 1 a
/// COLMAP step failed), having said why on stderr.
int Run(const Options& options);

}  // namespace vantage::reconstruct
