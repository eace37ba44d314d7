// A run's image set, as photogrammetry tools take it (COLMAP's text model, PLY), written as the
// images arrive:
//
//   images/d<N>_k<tick>.png      8-bit grey PNG (libpng), the tick zero-padded to 7 digits
//   images.csv                   one line per image as it is written: name, drone, tick, t_s,
//                                QW QX QY QZ TX TY TZ (so a crash loses no image's pose)
//   sparse_known/cameras.txt     camera 1: PINHOLE width height fx fy cx cy
//   sparse_known/images.txt      every image's true pose (X_c = R·X + t, R as QW QX QY QZ), ids
//                                1..N in (tick, drone) order, with empty point lists
//   sparse_known/points3D.txt    empty: what COLMAP's point_triangulator fills in
//   reconstructability.csv       after each tick's images, the share of the true surface they
//                                could reconstruct from their poses alone
//                                (core/reconstructability.hpp), over all of it and per surface kind
//   truth.ply                    the scene's true surface: binary little-endian points with
//                                normals and a `kind` (core::SurfaceKind: 0 ground, 1 roof,
//                                2..5 walls +x, −x, +y, −y)
//
// The sparse_known/ files and truth.ply are written by Finish; images.csv and the PNGs as the
// images come. Errors (a directory or file that cannot be written) throw std::runtime_error
// naming the file.
#pragma once

#include <cstdint>
#include <fstream>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/core/camera.hpp"
#include "common/core/render.hpp"
#include "common/core/scene.hpp"

namespace vantage::record {

/// Writes `image` as an 8-bit grey PNG. Throws std::runtime_error naming `path`.
void WritePng(const std::string& path, const core::GreyImage& image);
/// Reads an 8-bit grey PNG (what WritePng writes). Throws std::runtime_error naming `path`.
core::GreyImage ReadPng(const std::string& path);
/// Writes the true surface as truth.ply's format (header comment above).
void WriteSurfacePly(const std::string& path, const std::vector<core::Scene::Point>& points);

/// One line of images.csv: an image's name, drone, tick, time and pose (q, t as written).
struct ImageRecord {
  std::string name;
  int drone = 0;
  std::int64_t tick = 0;
  double t_s = 0.0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  core::Vec3 t = core::Vec3::Zero();
};
/// images.csv's header line (without its newline).
inline constexpr const char* kImageIndexHeader = "name,drone,tick,t_s,qw,qx,qy,qz,tx,ty,tz";
/// A data line of images.csv, or nullopt when it is not one (a line a crash cut short).
std::optional<ImageRecord> ParseImageLine(const std::string& line);

class ImageSetWriter {
 public:
  /// Starts the image set in run_dir (images/ and images.csv, truncated), or with `resume` goes
  /// on from the one a killed writer left there (Resume).
  ImageSetWriter(const std::string& run_dir, const core::PinholeCamera& camera,
                 bool resume = false);

  /// Writes one image and its line of images.csv; its pose as the unit quaternion `q` (QW ≥ 0)
  /// and `t`, written as given (so an image that came over DDS is recorded to the bit as sent).
  void Add(int drone, std::int64_t tick, double t_s, const Eigen::Quaterniond& q,
           const core::Vec3& t, const core::GreyImage& image);
  /// Whether drone N's image at `tick` is in the set already (a repeat after a restart).
  bool Has(int drone, std::int64_t tick) const;
  /// How many images the set held when it was resumed (0 for a fresh one).
  std::size_t resumed() const { return resumed_; }
  /// Writes sparse_known/, truth.ply (the scene sampled every truth_spacing_m) and
  /// reconstructability.csv; returns the final reconstructable share.
  double Finish(const core::Scene& scene, double truth_spacing_m);

  std::size_t size() const { return entries_.size(); }
  /// images/<name> of drone N's image at `tick`.
  static std::string ImageName(int drone, std::int64_t tick);

 private:
  using Entry = ImageRecord;
  std::string dir_;
  core::PinholeCamera camera_;
  std::ofstream index_;
  std::vector<Entry> entries_;
  std::set<std::pair<int, std::int64_t>> have_;
  std::size_t resumed_ = 0;
  // The images a killed writer left (images.csv's whole lines whose PNG is there).
  void Resume();
};

}  // namespace vantage::record
