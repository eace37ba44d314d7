#include "common/run_record.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "common/core/controller.hpp"

namespace vantage::record {

std::string Exact(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest that reads back as v
  return std::string(buf, r.ptr);
}

std::vector<ColumnDoc> MetricsColumns(int drones, bool share_5d) {
  std::vector<ColumnDoc> c = {
      {"tick", "1", "tick k: the row is the step [t_k, t_k + dt]"},
      {"t_s", "s", "mission time t_k"},
      {"J", "ψ·A",
       "J_k, the importance left over the field (Section V-A), before p_k is folded in"},
      {"J_ratio", "1", "J_k / J_0"},
  };
  if (share_5d)
    c.push_back({"share_5d_below_0_1", "1", "share of the exact 5-D field's points with φ < 0.1"});
  for (int i = 1; i <= drones; ++i) {
    const std::string n = std::to_string(i), d = "drone " + n + ": ";
    c.push_back({"x_" + n, "m", d + "position p_k, x"});
    c.push_back({"y_" + n, "m", d + "position p_k, y"});
    c.push_back({"ux_" + n, "m/s", d + "command u_k, x"});
    c.push_back({"uy_" + n, "m/s", d + "command u_k, y"});
    c.push_back({"speed_" + n, "m/s", d + "‖u_k‖"});
    c.push_back({"I_" + n, "ψ·A/s", d + "coverage term I of (5)/(7)"});
    c.push_back({"w_" + n, "ψ·A/s²", d + "slack w of the coverage constraint of (8)"});
    c.push_back({"J_near_" + n, "ψ·A", d + "J within 2σ of the drone (Section VI)"});
    c.push_back({"active_" + n, "-",
                 d + "active constraints: C coverage, U speed box, B boundary, A collision, R "
                     "fallback; - none"});
    c.push_back({"live_" + n, "1", d + "1 when in the lockstep at tick k, 0 when lost"});
  }
  // Last, so that a reader of the columns before it by position reads a run of any version.
  c.push_back({"unsafe_steps", "1",
               "drone-steps up to p_k that the simulator's safety filter found unsafe (closer than "
               "d_ca, or out of "
               "the field): refused, the drone hovering instead (safety.filter: refuse), or flown "
               "as commanded (off)"});
  return c;
}

std::vector<ColumnDoc> CaoMetricsColumns(int robots) {
  std::vector<ColumnDoc> c = {
      {"iteration", "1", "CAO iteration k (0: the start)"},
      {"J", "m⁴", "J̄ of (3.11): ∫_V min_i ‖x_i − q‖² dq − K·∫_V dq over the cells visible now"},
      {"J_measured", "m⁴", "J as the optimiser measured it (with cost.noise_std)"},
      {"coverage_percent", "%", "visible cells over all cells"},
      {"coverage_of_ceiling_percent", "%",
       "coverage over the most any team within the constraints could see"},
      {"visible_area", "m²", "∫_V dq, the horizontal area of the visible cells"},
      {"distance_term", "m⁴", "∫_V min_i ‖x_i − q‖² dq"},
      {"status", "-",
       "what the optimiser did: moved, exploring, no_feasible_candidate, kept (SPSA stays on a "
       "perturbation that lowered J)"},
      {"feasible_candidates", "1", "candidate configurations that met the constraints"},
      {"violations", "1", "constraint violations of the flight to this configuration"},
  };
  for (int i = 1; i <= robots; ++i) {
    const std::string n = std::to_string(i);
    for (const char* axis : {"x", "y", "z"}) {
      c.push_back({std::string(axis) + "_" + n, "m", "robot " + n + ": position, " + axis});
    }
  }
  return c;
}

std::string HeaderOf(const std::vector<ColumnDoc>& cols) {
  std::string h;
  for (const ColumnDoc& c : cols) h += (h.empty() ? "" : ",") + c.name;
  return h + '\n';
}

void WriteColumns(const std::string& dir, const std::string& file,
                  const std::vector<ColumnDoc>& cols) {
  nlohmann::json list = nlohmann::json::array();
  for (const ColumnDoc& c : cols)
    list.push_back({{"name", c.name}, {"unit", c.unit}, {"meaning", c.meaning}});
  io::WriteFileAtomic(dir + "/columns.json", nlohmann::json{{file, list}}.dump(2) + "\n");
}

void WriteNpy(const std::string& path, const core::Grid2D& grid, std::span<const double> values) {
  // NumPy .npy v1.0: magic, header length, a Python dict literal padded to 64 bytes.
  std::ostringstream header;
  header << "{'descr': '<f8', 'fortran_order': False, 'shape': (" << grid.ny() << ", " << grid.nx()
         << "), }";
  std::string h = header.str();
  const std::size_t total = 10 + h.size() + 1;
  h.append((64 - total % 64) % 64, ' ');
  h.push_back('\n');
  const unsigned short len = static_cast<unsigned short>(h.size());
  std::string bytes("\x93NUMPY\x01\x00", 8);
  bytes.push_back(static_cast<char>(len & 0xff));
  bytes.push_back(static_cast<char>(len >> 8));
  bytes += h;
  bytes.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double));
  io::WriteFileAtomic(path, bytes);
}

RunRecorder::RunRecorder(const std::string& dir, int drones, double j0, bool share_column)
    : dir_(dir), drones_(drones), j0_(j0), share_column_(share_column) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("cannot create run directory " + dir_ + ": " + ec.message());
  file_ = io::OutputFile(dir_ + "/metrics.csv", false);
  const auto columns = MetricsColumns(drones_, share_column_);
  csv_ << HeaderOf(columns);
  WriteColumns(dir_, "metrics.csv", columns);
  EndRow();
  file_.Flush();
}

void RunRecorder::EndRow() {
  file_.Write(csv_.str());
  csv_.str("");
}

RunRecorder::RunRecorder(const std::string& dir, int drones, double j0, bool share_column,
                         const nlohmann::json& state)
    : dir_(dir), drones_(drones), j0_(j0), share_column_(share_column) {
  const std::string path = dir_ + "/metrics.csv";
  try {
    if (state.at("drones").get<int>() != drones_)
      throw std::invalid_argument("the drone count differs");
    const auto bytes = state.at("csv_bytes").get<std::uintmax_t>();
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec || size < bytes) {
      throw std::runtime_error(path + " holds " + std::to_string(ec ? 0 : size) +
                               " bytes, the checkpoint " + std::to_string(bytes));
    }
    rows_ = state.at("rows").get<std::int64_t>();
    min_sep_ = state.at("min_sep").is_null() ? std::numeric_limits<double>::infinity()
                                             : state["min_sep"].get<double>();
    for (const auto& e : state.at("first_below"))
      first_below_[e.at(0).get<double>()] = e.at(1).get<double>();
    relaxed_steps_ = state.at("relaxed_steps").get<std::int64_t>();
    unsafe_steps_ = state.at("unsafe_steps").get<std::int64_t>();
    path_m_ = state.at("path_m").get<std::vector<double>>();
    reversals_ = state.at("reversals").get<std::vector<std::int64_t>>();
    for (const auto& p : state.at("last_p"))
      last_p_.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
    for (const auto& u : state.at("last_u"))
      last_u_.emplace_back(u.at(0).get<double>(), u.at(1).get<double>());
    snapshots_ = state.at("snapshots");
    angles_ = state.at("angles");
    std::filesystem::resize_file(path, bytes);  // only once the whole state has been read
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("run record checkpoint: ") + e.what());
  }
  file_ = io::OutputFile(path, true);
}

nlohmann::json RunRecorder::SaveState() {
  file_.Flush();
  nlohmann::json first = nlohmann::json::array();
  for (const auto& [threshold, t] : first_below_) first.push_back({threshold, t});
  nlohmann::json lp = nlohmann::json::array(), lu = nlohmann::json::array();
  for (const auto& p : last_p_) lp.push_back({p.x(), p.y()});
  for (const auto& u : last_u_) lu.push_back({u.x(), u.y()});
  return {{"drones", drones_},
          {"csv_bytes", static_cast<std::uintmax_t>(file_.size())},
          {"rows", rows_},
          {"min_sep", std::isfinite(min_sep_) ? nlohmann::json(min_sep_) : nlohmann::json()},
          {"first_below", first},
          {"relaxed_steps", relaxed_steps_},
          {"unsafe_steps", unsafe_steps_},
          {"path_m", path_m_},
          {"reversals", reversals_},
          {"last_p", lp},
          {"last_u", lu},
          {"snapshots", snapshots_},
          {"angles", angles_}};
}

void RunRecorder::TrackSeparation(std::span<const core::Vec2> positions) {
  for (std::size_t i = 0; i < positions.size(); ++i) {
    for (std::size_t j = i + 1; j < positions.size(); ++j) {
      min_sep_ = std::min(min_sep_, (positions[i] - positions[j]).norm());
    }
  }
}

void RunRecorder::TrackRatio(double t_s, double j) {
  const double ratio = j / j0_;
  for (double thr : kJRatioThresholds) {
    if (ratio < thr && !first_below_.count(thr)) first_below_[thr] = t_s;
  }
}

void RunRecorder::Append(const TickRow& row) {
  csv_ << row.tick << ',' << Exact(row.t_s) << ',' << Exact(row.j) << ',' << Exact(row.j / j0_);
  if (share_column_) csv_ << ',' << Exact(row.share_5d);
  std::vector<core::Vec2> positions;
  positions.reserve(row.drones.size());
  for (const DroneRow& d : row.drones) {
    csv_ << ',' << Exact(d.p.x()) << ',' << Exact(d.p.y()) << ',' << Exact(d.u.x()) << ','
         << Exact(d.u.y()) << ',' << Exact(d.u.norm()) << ',' << Exact(d.importance) << ','
         << Exact(d.slack) << ',' << Exact(d.j_near) << ',' << core::ActiveString(d.active)
         << (d.relaxed ? "R" : "") << ',' << (d.live ? 1 : 0);
    positions.push_back(d.p);
    if (d.relaxed) ++relaxed_steps_;
  }
  csv_ << ',' << row.unsafe_steps;
  unsafe_steps_ = row.unsafe_steps;
  if (last_p_.empty()) {
    path_m_.assign(row.drones.size(), 0.0);
    reversals_.assign(row.drones.size(), 0);
    last_u_.assign(row.drones.size(), core::Vec2::Zero());
  } else {
    for (std::size_t i = 0; i < row.drones.size(); ++i)
      path_m_[i] += (row.drones[i].p - last_p_[i]).norm();
  }
  for (std::size_t i = 0; i < row.drones.size(); ++i) {
    if (row.drones[i].u.dot(last_u_[i]) < 0.0) ++reversals_[i];
    last_u_[i] = row.drones[i].u;
  }
  last_p_ = positions;
  csv_ << '\n';
  EndRow();
  if (++rows_ % 1000 == 0) file_.Flush();
  TrackSeparation(positions);
  TrackRatio(row.t_s, row.j);
}

void RunRecorder::Finish(std::int64_t tick, double t_s, double j,
                         std::span<const core::Vec2> positions, std::int64_t unsafe_steps) {
  file_.Close();  // every row on disk, or an error naming the file
  unsafe_steps_ = unsafe_steps;
  TrackSeparation(positions);
  TrackRatio(t_s, j);
  for (std::size_t i = 0; i < positions.size() && i < last_p_.size(); ++i) {
    path_m_[i] += (positions[i] - last_p_[i]).norm();
  }
  final_j_ = j;
  final_tick_ = tick;
  final_t_ = t_s;
}

void RunRecorder::Snapshot(std::int64_t tick, double t_s, const core::Grid2D& grid,
                           std::span<const double> psi, std::span<const core::Vec2> positions) {
  char name[64];
  std::snprintf(name, sizeof name, "psi_%08lld.npy", static_cast<long long>(tick));
  const std::string path = dir_ + "/" + name;
  WriteNpy(path, grid, psi);
  nlohmann::json pos = nlohmann::json::array();
  for (const core::Vec2& p : positions) pos.push_back({p.x(), p.y()});
  snapshots_.push_back({{"tick", tick}, {"t_s", t_s}, {"file", name}, {"positions", pos}});
  nlohmann::json index = {{"field_x", {grid.x().lo, grid.x().hi}},
                          {"field_y", {grid.y().lo, grid.y().hi}},
                          {"nx", grid.nx()},
                          {"ny", grid.ny()},
                          {"snapshots", snapshots_}};
  io::WriteFileAtomic(dir_ + "/snapshots.json", index.dump(2) + "\n");
}

void RunRecorder::AngleRecord(double t_s, const core::AngleProbe& probe) {
  if (angles_.empty()) {
    nlohmann::json pts = nlohmann::json::array();
    for (int i = 0; i < probe.points(); ++i) {
      const auto& q = probe.point(i);
      const auto& c = probe.cell_centre(i);
      pts.push_back({{"point", {q.x(), q.y(), q.z()}}, {"cell_centre", {c.x(), c.y(), c.z()}}});
    }
    angles_ = {{"points", pts},
               {"ntheta_h", probe.ntheta_h()},
               {"ntheta_v", probe.ntheta_v()},
               {"records", nlohmann::json::array()}};
  }
  nlohmann::json phi = nlohmann::json::array(), share = nlohmann::json::array();
  for (int i = 0; i < probe.points(); ++i) {
    nlohmann::json grid = nlohmann::json::array();  // [itv][ith]
    for (int itv = 0; itv < probe.ntheta_v(); ++itv) {
      nlohmann::json line = nlohmann::json::array();
      for (int ith = 0; ith < probe.ntheta_h(); ++ith) line.push_back(probe.At(i, ith, itv));
      grid.push_back(line);
    }
    phi.push_back(grid);
    share.push_back(probe.ShareBelow(i, 0.1));
  }
  angles_["records"].push_back({{"t_s", t_s}, {"phi", phi}, {"share_below_0_1", share}});
  io::WriteFileAtomic(dir_ + "/angle_coverage.json", angles_.dump() + "\n");
}

void RunRecorder::WriteSummary(const nlohmann::json& extra) {
  nlohmann::json s = extra;
  if (!angles_.empty()) {
    nlohmann::json by_time = nlohmann::json::object();
    for (const auto& rec : angles_["records"]) {
      std::ostringstream key;
      key << rec["t_s"].get<double>();
      by_time[key.str()] = rec["share_below_0_1"];
    }
    s["angle_share_below_0_1"] = by_time;  // per requested time: one share per point
  }
  if (final_share_) s["share_5d_below_0_1"] = *final_share_;
  s["J0"] = j0_;
  if (final_j_) {
    s["final_J"] = *final_j_;
    s["final_J_ratio"] = *final_j_ / j0_;
    s["final_tick"] = final_tick_;
    s["final_t_s"] = final_t_;
  } else {
    s["final_J"] = nullptr;
    s["final_J_ratio"] = nullptr;
  }
  nlohmann::json times = nlohmann::json::object();
  for (double thr : kJRatioThresholds) {
    std::ostringstream key;
    key << thr;
    const auto it = first_below_.find(thr);
    times[key.str()] =
        it == first_below_.end() ? nlohmann::json(nullptr) : nlohmann::json(it->second);
  }
  s["time_to_J_ratio"] = times;
  s["min_separation_m"] =
      std::isfinite(min_sep_) ? nlohmann::json(min_sep_) : nlohmann::json(nullptr);
  s["rows"] = rows_;
  s["path_length_m"] = path_m_;
  s["velocity_reversals"] = reversals_;
  s["relaxed_steps"] = relaxed_steps_;
  s["safety_filter"] = filter_refuses_ ? "refuse" : "off";
  s["unsafe_steps"] = unsafe_steps_;
  s["refused_steps"] = filter_refuses_ ? unsafe_steps_ : 0;
  io::WriteFileAtomic(dir_ + "/summary.json", s.dump(2) + "\n");  // never a half-written summary
}

}  // namespace vantage::record
