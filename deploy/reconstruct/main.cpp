// vantage-reconstruct RUN_DIR: the run's image set through COLMAP, scored against the truth
// (reconstruct.hpp). Reads RUN_DIR/images/, images.csv, sparse_known/, truth.ply; writes
// RUN_DIR/reconstruction/.
#include <CLI/CLI.hpp>

#include "common/cli.hpp"
#include "deploy/reconstruct/reconstruct.hpp"

int main(int argc, char** argv) {
  vantage::reconstruct::Options o;
  CLI::App app{
      "vantage-reconstruct: a run's images through COLMAP (sparse), scored against the scene's "
      "truth"};
  app.add_option("run_dir", o.run_dir, "a run directory flown with camera.enabled: true")
      ->required();
  app.add_option("--mode", o.mode,
                 "known-poses (triangulate with the true poses) or sfm (COLMAP recovers them)")
      ->check(CLI::IsMember({"known-poses", "sfm"}));
  app.add_option("--tau", o.tau_m, "distances at which to score (m), e.g. --tau 0.005 0.01 0.02")
      ->check(CLI::PositiveNumber);
  app.add_option("--pair-radius", o.pair_radius_m,
                 "match images whose centres are within this (m; 0: the footprint)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--pairs-per-image", o.pairs_per_image,
                 "at most this many nearest images matched per image")
      ->check(CLI::Range(1, 1000));
  app.add_option("--threads", o.threads, "COLMAP's threads")->check(CLI::Range(1, 64));
  app.add_option("--colmap", o.colmap, "the COLMAP executable");
  app.add_flag("--quiet", o.quiet, "no progress lines");
  if (const auto rc = vantage::process::ParseCommandLine(app, argc, argv)) return *rc;
  return vantage::reconstruct::Run(o);
}
