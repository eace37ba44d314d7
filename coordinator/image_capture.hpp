// The capture role of the lockstep coordinator (camera.enabled): it takes the simulator's images
// (vantage/image, pinned to the simulator's writer like its poses) and writes the run's image
// set (common/image_set.hpp) as they come; it knows which images are due from the positions it
// folds (the same core::CaptureSchedule as the simulator's, fed with the same p_k), so at the end
// it waits for every one of them, bounded, before it writes sparse_known/ and truth.ply.
//
// Restarts: a resumed coordinator goes on from the images.csv its predecessor left, keeps each
// image once by (drone, tick) (the transient-local topic hands it the last round again), and
// takes the schedule's state from its snapshot (FoldState::camera_last) plus the ticks it replays.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/camera_rig.hpp"
#include "common/dds/mission_link.hpp"
#include "common/image_set.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::coordinator {

class ImageCapture {
 public:
  ImageCapture(dds::Participant& participant, dds::Notifier* notifier, dds::RolePin* simulator,
               const config::Scenario& s, const std::string& out_dir, bool resume)
      : rig_(s),
        schedule_(s.drone_count(), s.camera.every_ticks, s.camera.min_move_m),
        reader_(participant, dds::topic::kImage, dds::qos::Images(), notifier),
        writer_(out_dir, rig_.camera(), resume) {
    reader_.PinTo(simulator);
    if (writer_.resumed() > 0)
      spdlog::info("image set: {} images kept from before the restart", writer_.resumed());
  }

  /// Writes every new valid image.
  void Drain(const dds::Limits& limits, dds::DropCounter& drops) {
    dds::DrainValid(reader_, limits, drops, dds::topic::kImage, [&](const dds::ImageData& d) {
      if (writer_.Has(d.drone_id, d.tick)) return;  // a repeat (a restart on either side)
      core::GreyImage img;
      img.width = d.camera.width;
      img.height = d.camera.height;
      img.pixels = d.pixels;
      writer_.Add(d.drone_id, d.tick, d.t_s, d.q, d.pose.t, img);
    });
  }

  /// The images due at tick k for the drones at p (p_k, drone i + 1 at p[i]).
  void Expect(std::int64_t tick, const std::vector<core::Vec2>& p) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (schedule_.Due(static_cast<int>(i) + 1, tick, p[i]))
        due_.insert({static_cast<int>(i) + 1, tick});
    }
  }

  /// At the end: drains until every due image is in, or `timeout`; then writes sparse_known/ and
  /// truth.ply. Returns how many due images never came (logged).
  std::size_t Finish(dds::Notifier& notifier, const dds::Limits& limits, dds::DropCounter& drops,
                     std::chrono::duration<double> timeout) {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout);
    for (;;) {
      Drain(limits, drops);
      if (Missing() == 0 || std::chrono::steady_clock::now() >= end) break;
      notifier.WaitFor(std::chrono::milliseconds(20));
    }
    const std::size_t missing = Missing();
    if (missing > 0)
      spdlog::error("image set: {} of {} due images never arrived", missing, due_.size());
    reconstructable_ = writer_.Finish(rig_.scene(), mission::CameraRig::kTruthSpacingM);
    spdlog::info(
        "image set: {} images written; their poses could reconstruct {:.1f} % of the surface",
        writer_.size(), 100 * reconstructable_);
    return missing;
  }

  std::size_t images() const { return writer_.size(); }
  /// What the images' poses could reconstruct (Finish's estimate; 0 before).
  double reconstructable() const { return reconstructable_; }
  /// The schedule's state, for the coordinator's snapshot, and back.
  const std::vector<std::optional<core::Vec2>>& last() const { return schedule_.last(); }
  /// A resumed coordinator waits at the end only for the images due since its snapshot.
  void Restore(std::vector<std::optional<core::Vec2>> last) { schedule_.Restore(std::move(last)); }

 private:
  std::size_t Missing() const {
    std::size_t n = 0;
    for (const auto& [drone, tick] : due_) n += !writer_.Has(drone, tick);
    return n;
  }

  mission::CameraRig rig_;
  core::CaptureSchedule schedule_;
  dds::Reader<msg::ImagePubSubType> reader_;
  record::ImageSetWriter writer_;
  std::set<std::pair<int, std::int64_t>>
      due_;  // since this process started (a resumed one: since its snapshot)
  double reconstructable_ = 0.0;
};

}  // namespace vantage::coordinator
