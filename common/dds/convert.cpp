#include "common/dds/convert.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <sstream>

namespace vantage::dds {
namespace {

bool Fail(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}

bool CheckId(int id, const Limits& lim, std::string* why) {
  if (id < 1 || id > lim.drones) {
    return Fail(why, "drone_id " + std::to_string(id) + " is not a drone of this mission (1.." +
                         std::to_string(lim.drones) + ")");
  }
  return true;
}

bool CheckTick(std::int64_t tick, std::int64_t lo, const Limits& lim, std::string* why) {
  if (tick < lo || tick > lim.max_tick) {
    return Fail(why, "tick " + std::to_string(tick) + " outside " + std::to_string(lo) + ".." +
                         std::to_string(lim.max_tick));
  }
  return true;
}

bool CheckValue(double v, double bound, const char* name, std::string* why) {
  if (!std::isfinite(v) || std::abs(v) > bound) {
    std::ostringstream os;
    os << name << " = " << v << " is not finite or beyond " << bound;
    return Fail(why, os.str());
  }
  return true;
}

}  // namespace

msg::Pose ToMsg(const PoseData& d) {
  msg::Pose m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.tick(d.tick);
  m.x(d.p.x());
  m.y(d.p.y());
  m.z(d.z);
  m.member(d.member);
  for (const PoseData::Other& o : d.others) {
    m.others_id().push_back(static_cast<uint16_t>(o.id));
    m.others_x().push_back(o.p.x());
    m.others_y().push_back(o.p.y());
    m.others_member().push_back(o.member);
    m.others_z().push_back(o.z);
    m.others_heading().push_back(o.heading_to);
  }
  m.unsafe_steps(d.unsafe_steps);
  return m;
}

msg::AgentState ToMsg(const AgentStateData& d) {
  msg::AgentState m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.tick(d.tick);
  m.status(static_cast<uint8_t>(d.status));
  m.x(d.p.x());
  m.y(d.p.y());
  m.diag_tick(d.diag_tick);
  m.ux(d.u.x());
  m.uy(d.u.y());
  m.importance(d.importance);
  m.slack(d.slack);
  m.xi2(d.xi2);
  m.active(d.active);
  m.qp_status(static_cast<uint8_t>(d.qp_status));
  m.relaxed(d.relaxed);
  m.patch_missing(d.patch_missing);
  m.z(d.z);
  m.heading_to(d.heading_to);
  m.at_iteration(d.at_iteration);
  return m;
}

msg::VelocityCmd ToMsg(const CommandData& d) {
  msg::VelocityCmd m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.tick(d.tick);
  m.ux(d.u.x());
  m.uy(d.u.y());
  m.uz(d.uz);
  return m;
}

msg::Observation ToMsg(const ObservationData& d) {
  msg::Observation m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.iteration(d.iteration);
  m.tick(d.tick);
  m.x(d.p.x());
  m.y(d.p.y());
  m.z(d.p.z());
  m.cells(d.cells);
  m.heights(d.heights);
  m.violations(d.violations);
  m.member(d.member);
  return m;
}

msg::Waypoint ToMsg(const WaypointData& d) {
  msg::Waypoint m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.iteration(d.iteration);
  m.x(d.p.x());
  m.y(d.p.y());
  m.z(d.p.z());
  m.final(d.final);
  return m;
}

std::optional<ObservationData> FromMsg(const msg::Observation& m, const Limits& lim,
                                       std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.iteration(), 0, lim, why) ||
      !CheckValue(m.x(), lim.reach_m, "x", why) || !CheckValue(m.y(), lim.reach_m, "y", why) ||
      !CheckValue(m.z(), lim.reach_m, "z", why)) {
    return std::nullopt;
  }
  const std::int64_t cells = static_cast<std::int64_t>(lim.grid_nx) * lim.grid_ny;
  if (m.cells().size() != m.heights().size() ||
      static_cast<std::int64_t>(m.cells().size()) > cells) {
    Fail(why, "cells and heights differ in length or exceed the grid");
    return std::nullopt;
  }
  ObservationData d;
  for (std::size_t i = 0; i < m.cells().size(); ++i) {
    if (m.cells()[i] < 0 || m.cells()[i] >= cells || !std::isfinite(m.heights()[i]) ||
        std::abs(m.heights()[i]) > lim.reach_m) {
      Fail(why, "cell " + std::to_string(m.cells()[i]) + " outside the grid or height not finite");
      return std::nullopt;
    }
  }
  d.drone_id = m.drone_id();
  d.iteration = m.iteration();
  d.tick = m.tick();
  d.p = {m.x(), m.y(), m.z()};
  d.cells.assign(m.cells().begin(), m.cells().end());
  d.heights = m.heights();
  d.violations = m.violations();
  d.member = m.member();
  return d;
}

std::optional<WaypointData> FromMsg(const msg::Waypoint& m, const Limits& lim, std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.iteration(), 0, lim, why) ||
      !CheckValue(m.x(), lim.reach_m, "x", why) || !CheckValue(m.y(), lim.reach_m, "y", why) ||
      !CheckValue(m.z(), lim.reach_m, "z", why)) {
    return std::nullopt;
  }
  return WaypointData{m.drone_id(), m.iteration(), {m.x(), m.y(), m.z()}, m.final()};
}

msg::ImportancePatch ToMsg(const PatchData& d) {
  msg::ImportancePatch m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.tick(d.tick);
  m.ix0(d.patch.window.ix0);
  m.iy0(d.patch.window.iy0);
  m.nx(d.patch.window.width());
  m.ny(d.patch.window.height());
  m.psi(d.patch.values);
  m.has_target(d.target.has_value());
  m.target_x(d.target ? d.target->x() : 0.0);
  m.target_y(d.target ? d.target->y() : 0.0);
  m.stop_tick(d.stop_tick);
  return m;
}

msg::CoverageTerms ToMsg(const TermsData& d) {
  msg::CoverageTerms m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.tick(d.tick);
  m.xi1_x(d.terms.xi1.x());
  m.xi1_y(d.terms.xi1.y());
  m.xi2(d.terms.xi2);
  m.importance(d.terms.I);
  m.cells(d.terms.cells);
  return m;
}

std::optional<TermsData> FromMsg(const msg::CoverageTerms& m, const Limits& lim, std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.tick(), 0, lim, why) ||
      !CheckValue(m.xi1_x(), 1e300, "xi1_x", why) || !CheckValue(m.xi1_y(), 1e300, "xi1_y", why) ||
      !CheckValue(m.xi2(), 1e300, "xi2", why) ||
      !CheckValue(m.importance(), 1e300, "importance", why)) {
    return std::nullopt;
  }
  if (m.importance() < 0.0 || m.cells() < 0) {
    Fail(why, "importance or cells negative");
    return std::nullopt;
  }
  TermsData d;
  d.drone_id = m.drone_id();
  d.tick = m.tick();
  d.terms.xi1 = {m.xi1_x(), m.xi1_y()};
  d.terms.xi2 = m.xi2();
  d.terms.I = m.importance();
  d.terms.cells = m.cells();
  return d;
}

msg::Metrics ToMsg(const MetricsData& d) {
  msg::Metrics m;
  m.tick(d.tick);
  m.ticks_total(d.ticks_total);
  m.t_s(d.t_s);
  m.j(d.j);
  m.j_ratio(d.j_ratio);
  m.ticks_per_second(d.ticks_per_second);
  m.live_agents(static_cast<uint16_t>(d.live_agents));
  m.state(static_cast<uint8_t>(d.state));
  return m;
}

msg::Clock ToMsg(const ClockData& d) {
  msg::Clock m;
  m.tick(d.tick);
  m.t_s(d.t_s);
  m.state(static_cast<uint8_t>(d.state));
  m.live_agents(static_cast<uint16_t>(d.live_agents));
  return m;
}

std::optional<PoseData> FromMsg(const msg::Pose& m, const Limits& lim, std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.tick(), 0, lim, why) ||
      !CheckValue(m.x(), lim.reach_m, "x", why) || !CheckValue(m.y(), lim.reach_m, "y", why) ||
      !CheckValue(m.z(), lim.reach_m, "z", why)) {
    return std::nullopt;
  }
  // A count of steps: at most one per drone per tick.
  if (m.unsafe_steps() < 0 || m.unsafe_steps() > m.tick() * static_cast<std::int64_t>(lim.drones)) {
    Fail(why, "unsafe_steps " + std::to_string(m.unsafe_steps()) + " outside 0.." +
                  std::to_string(m.tick() * static_cast<std::int64_t>(lim.drones)));
    return std::nullopt;
  }
  PoseData d{m.drone_id(), m.tick(), {m.x(), m.y()}, m.z(), m.member(), {}, m.unsafe_steps()};
  const std::size_t h = m.others_id().size();
  if (h != m.others_x().size() || h != m.others_y().size() || h != m.others_member().size() ||
      h != m.others_z().size() || h != m.others_heading().size() ||
      h >= static_cast<std::size_t>(std::max(lim.drones, 1))) {
    *why = "others lists of " + std::to_string(h) + "/" + std::to_string(m.others_x().size()) +
           "/" + std::to_string(m.others_y().size()) + "/" +
           std::to_string(m.others_member().size()) + "/" + std::to_string(m.others_z().size()) +
           "/" + std::to_string(m.others_heading().size()) +
           " entries (the other drones at most, all the same length)";
    return std::nullopt;
  }
  for (std::size_t i = 0; i < h; ++i) {
    if (!CheckId(m.others_id()[i], lim, why) ||
        !CheckValue(m.others_x()[i], lim.reach_m, "others_x", why) ||
        !CheckValue(m.others_y()[i], lim.reach_m, "others_y", why) ||
        !CheckValue(m.others_z()[i], lim.reach_m, "others_z", why)) {
      return std::nullopt;
    }
    if (m.others_heading()[i] < -1 || m.others_heading()[i] > lim.max_tick) {
      Fail(why, "others_heading " + std::to_string(m.others_heading()[i]) + " outside -1.." +
                    std::to_string(lim.max_tick));
      return std::nullopt;
    }
    if (m.others_id()[i] == m.drone_id()) {
      *why = "drone " + std::to_string(m.drone_id()) + " listed among its own others";
      return std::nullopt;
    }
    d.others.push_back({m.others_id()[i], core::Vec2(m.others_x()[i], m.others_y()[i]),
                        m.others_member()[i], m.others_z()[i], m.others_heading()[i]});
  }
  return d;
}

std::optional<AgentStateData> FromMsg(const msg::AgentState& m, const Limits& lim,
                                      std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.tick(), -1, lim, why) ||
      !CheckValue(m.x(), lim.reach_m, "x", why) || !CheckValue(m.y(), lim.reach_m, "y", why) ||
      !CheckValue(m.ux(), 1e6, "ux", why) || !CheckValue(m.uy(), 1e6, "uy", why) ||
      !CheckValue(m.importance(), 1e300, "importance", why) ||
      !CheckValue(m.slack(), 1e300, "slack", why) || !CheckValue(m.xi2(), 1e300, "xi2", why)) {
    return std::nullopt;
  }
  if (m.status() > static_cast<uint8_t>(AgentStatus::kDone)) {
    Fail(why, "status " + std::to_string(m.status()) + " unknown");
    return std::nullopt;
  }
  if (m.diag_tick() != -1 && (m.diag_tick() < 0 || m.diag_tick() > m.tick() ||
                              (m.diag_tick() == m.tick() && !lim.real_time))) {
    Fail(why, "diag_tick " + std::to_string(m.diag_tick()) + " is not before tick " +
                  std::to_string(m.tick()));
    return std::nullopt;
  }
  if (m.qp_status() > 1) {
    Fail(why, "qp_status " + std::to_string(m.qp_status()) + " unknown");
    return std::nullopt;
  }
  AgentStateData d;
  d.drone_id = m.drone_id();
  d.tick = m.tick();
  d.status = static_cast<AgentStatus>(m.status());
  d.p = {m.x(), m.y()};
  d.diag_tick = m.diag_tick();
  d.u = {m.ux(), m.uy()};
  d.importance = m.importance();
  d.slack = m.slack();
  d.xi2 = m.xi2();
  d.active = m.active();
  d.qp_status = static_cast<core::QpStatus>(m.qp_status());
  d.relaxed = m.relaxed();
  d.patch_missing = m.patch_missing();
  if (!CheckValue(m.z(), lim.reach_m, "z", why)) return std::nullopt;
  d.z = m.z();
  d.heading_to = m.heading_to();
  d.at_iteration = m.at_iteration();
  return d;
}

std::optional<CommandData> FromMsg(const msg::VelocityCmd& m, const Limits& lim, std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.tick(), 0, lim, why) ||
      !CheckValue(m.ux(), 1e6, "ux", why) || !CheckValue(m.uy(), 1e6, "uy", why) ||
      !CheckValue(m.uz(), 1e6, "uz", why)) {
    return std::nullopt;
  }
  return CommandData{m.drone_id(), m.tick(), {m.ux(), m.uy()}, m.uz()};
}

std::optional<PatchData> FromMsg(const msg::ImportancePatch& m, const Limits& lim,
                                 std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.tick(), 0, lim, why)) return std::nullopt;
  const std::int64_t nx = m.nx(), ny = m.ny();
  if (m.ix0() < 0 || m.iy0() < 0 || nx < 0 || ny < 0 || m.ix0() + nx > lim.grid_nx ||
      m.iy0() + ny > lim.grid_ny) {
    Fail(why, "window [" + std::to_string(m.ix0()) + "+" + std::to_string(nx) + ", " +
                  std::to_string(m.iy0()) + "+" + std::to_string(ny) + "] outside the " +
                  std::to_string(lim.grid_nx) + "x" + std::to_string(lim.grid_ny) + " grid");
    return std::nullopt;
  }
  if (static_cast<std::int64_t>(m.psi().size()) != nx * ny) {
    Fail(why, "psi has " + std::to_string(m.psi().size()) + " values for a " + std::to_string(nx) +
                  "x" + std::to_string(ny) + " window");
    return std::nullopt;
  }
  for (double v : m.psi()) {
    if (!std::isfinite(v) || v < 0.0) {
      std::ostringstream os;
      os << "psi value " << v << " is not finite and non-negative";
      Fail(why, os.str());
      return std::nullopt;
    }
  }
  PatchData d;
  d.drone_id = m.drone_id();
  d.tick = m.tick();
  d.patch.window = {m.ix0(), m.iy0(), static_cast<int>(m.ix0() + nx),
                    static_cast<int>(m.iy0() + ny)};
  d.patch.values = m.psi();
  if (m.has_target()) {
    if (!CheckValue(m.target_x(), lim.reach_m, "target_x", why) ||
        !CheckValue(m.target_y(), lim.reach_m, "target_y", why)) {
      return std::nullopt;
    }
    d.target = core::Vec2(m.target_x(), m.target_y());
  }
  if (m.stop_tick() != -1 && (m.stop_tick() < 0 || m.stop_tick() > lim.max_tick)) {
    Fail(why, "stop_tick " + std::to_string(m.stop_tick()) + " outside 0.." +
                  std::to_string(lim.max_tick));
    return std::nullopt;
  }
  d.stop_tick = m.stop_tick();
  return d;
}

std::optional<MetricsData> FromMsg(const msg::Metrics& m, std::string* why) {
  if (!std::isfinite(m.t_s()) || !std::isfinite(m.j()) || !std::isfinite(m.j_ratio()) ||
      !std::isfinite(m.ticks_per_second()) || m.state() > 3 || m.tick() < 0) {
    Fail(why, "non-finite or unknown metrics fields");
    return std::nullopt;
  }
  MetricsData d;
  d.tick = m.tick();
  d.ticks_total = m.ticks_total();
  d.t_s = m.t_s();
  d.j = m.j();
  d.j_ratio = m.j_ratio();
  d.ticks_per_second = m.ticks_per_second();
  d.live_agents = m.live_agents();
  d.state = static_cast<RunState>(m.state());
  return d;
}

std::optional<ClockData> FromMsg(const msg::Clock& m, std::string* why) {
  if (!std::isfinite(m.t_s()) || m.state() > 3 || m.tick() < 0) {
    Fail(why, "non-finite or unknown clock fields");
    return std::nullopt;
  }
  return ClockData{m.tick(), m.t_s(), static_cast<RunState>(m.state()), m.live_agents()};
}

void DropCounter::Drop(const std::string& topic, const std::string& why) {
  ++total_;
  const std::uint64_t on_topic = ++per_topic_[topic];
  // Rate-limited: each new reason once (up to 64 of them), and per topic at 1, 2, 4, 8, ...
  const bool new_reason = reasons_.size() < 64 && reasons_.insert(topic + ": " + why).second;
  if (new_reason || (on_topic & (on_topic - 1)) == 0) {
    spdlog::warn("{}: dropped a sample on {}: {} ({} dropped so far)", who_, topic, why, total_);
  }
}

msg::Image ToMsg(const ImageData& d) {
  msg::Image m;
  m.drone_id(static_cast<uint16_t>(d.drone_id));
  m.tick(d.tick);
  m.t_s(d.t_s);
  m.width(static_cast<uint16_t>(d.camera.width));
  m.height(static_cast<uint16_t>(d.camera.height));
  m.fx(d.camera.fx);
  m.fy(d.camera.fy);
  m.cx(d.camera.cx);
  m.cy(d.camera.cy);
  const Eigen::Quaterniond q = d.pose.Rotation();
  m.qw(q.w());
  m.qx(q.x());
  m.qy(q.y());
  m.qz(q.z());
  m.tx(d.pose.t.x());
  m.ty(d.pose.t.y());
  m.tz(d.pose.t.z());
  m.pixels(d.pixels);
  return m;
}

std::optional<ImageData> FromMsg(const msg::Image& m, const Limits& lim, std::string* why) {
  if (!CheckId(m.drone_id(), lim, why) || !CheckTick(m.tick(), 0, lim, why) ||
      !CheckValue(m.t_s(), 1e9, "t_s", why)) {
    return std::nullopt;
  }
  if (m.width() < 16 || m.width() > 8192 || m.height() < 16 || m.height() > 8192 ||
      m.pixels().size() != static_cast<std::size_t>(m.width()) * m.height()) {
    Fail(why, "image of " + std::to_string(m.width()) + " x " + std::to_string(m.height()) +
                  " with " + std::to_string(m.pixels().size()) + " pixels");
    return std::nullopt;
  }
  for (double v : {m.fx(), m.fy(), m.cx(), m.cy()}) {
    if (!(std::isfinite(v) && v > 0.0 && v < 1e6)) {
      Fail(why, "camera intrinsics not finite and positive");
      return std::nullopt;
    }
  }
  const double qn =
      std::sqrt(m.qw() * m.qw() + m.qx() * m.qx() + m.qy() * m.qy() + m.qz() * m.qz());
  if (!(std::abs(qn - 1.0) < 1e-6)) {
    Fail(why, "rotation quaternion of norm " + std::to_string(qn) + ", not 1");
    return std::nullopt;
  }
  if (!CheckValue(m.tx(), lim.reach_m, "tx", why) || !CheckValue(m.ty(), lim.reach_m, "ty", why) ||
      !CheckValue(m.tz(), lim.reach_m, "tz", why)) {
    return std::nullopt;
  }
  ImageData d;
  d.drone_id = m.drone_id();
  d.tick = m.tick();
  d.t_s = m.t_s();
  d.camera.width = m.width();
  d.camera.height = m.height();
  d.camera.fx = m.fx();
  d.camera.fy = m.fy();
  d.camera.cx = m.cx();
  d.camera.cy = m.cy();
  d.q = Eigen::Quaterniond(m.qw(), m.qx(), m.qy(), m.qz());
  d.pose.R = d.q.toRotationMatrix();
  d.pose.t = core::Vec3(m.tx(), m.ty(), m.tz());
  d.pixels = m.pixels();
  return d;
}

}  // namespace vantage::dds
