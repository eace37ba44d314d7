#include "deploy/viewer/view_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "common/cao_inprocess.hpp"
#include "common/core/angle_aware.hpp"

namespace vantage::view {
namespace {

nlohmann::json Range(const core::Interval& r) { return {r.lo, r.hi}; }

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(std::move(cells));
  }
  if (rows.size() < 2) throw std::runtime_error(path + ": no rows");
  return rows;
}

}  // namespace

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
}

double Round4(double v) {
  if (v == 0.0 || !std::isfinite(v)) return 0.0;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return std::strtod(buf, nullptr);
}

void Decimated::Add(std::int64_t step, std::vector<double> point) {
  last_step_ = step;
  last_ = point;
  if (step % every_ != 0) return;
  steps_.push_back(step);
  points_.push_back(std::move(point));
  if (points_.size() <= cap_) return;
  every_ *= 2;
  std::size_t w = 0;
  for (std::size_t r = 0; r < points_.size(); ++r) {
    if (steps_[r] % every_ != 0) continue;
    if (w != r) {  // a vector moved onto itself is left empty
      steps_[w] = steps_[r];
      points_[w] = std::move(points_[r]);
    }
    ++w;
  }
  steps_.resize(w);
  points_.resize(w);
}

std::vector<std::vector<double>> Decimated::points() const {
  std::vector<std::vector<double>> out = points_;
  if (last_step_ >= 0 && (steps_.empty() || steps_.back() != last_step_)) out.push_back(last_);
  return out;
}

void ViewModel::SetMission(const config::Scenario& s, const std::string& mission_id) {
  mission_ = s;
  mission_id_ = mission_id;
  const bool cao = s.mission == config::Mission::kCao;
  const int n = cao ? static_cast<int>(s.cao.starts.size()) : s.drone_count();
  drones_.clear();
  trails_.assign(static_cast<std::size_t>(n), Decimated(kTrailPoints));
  for (int i = 1; i <= n; ++i) {
    Drone d;
    d.id = i;
    if (cao) {
      const core::Vec3& p = s.cao.starts[static_cast<std::size_t>(i - 1)];
      d.x = p.x(), d.y = p.y(), d.z = p.z();
    } else {
      const core::Vec2& p = s.angle_aware.starts[static_cast<std::size_t>(i - 1)];
      d.x = p.x(), d.y = p.y(), d.z = s.angle_aware.altitude_m;
    }
    drones_.push_back(d);
  }
  visible_.assign(static_cast<std::size_t>(n), {});
  marks_.clear();
  psi_max_ = 0.0;
  if (cao) {
    terrain_ = mission::CaoTerrain(s);
  } else {
    try {  // the field the coordinator starts from (core::MakeInitialImportance), once
      const core::CompressedImportance psi0 = core::MakeInitialImportance(s.angle_aware);
      for (double v : psi0.psi()) psi_max_ = std::max(psi_max_, v);
    } catch (const std::invalid_argument&) {
      // a target seen from outside the field: no coordinator runs it; the page then scales by
      // the largest map it has had
    }
  }
}

void ViewModel::SetLive(Drone& d, bool member, double t) {
  if (d.live != member || (!d.seen && !member)) {
    marks_.push_back({d.id, !member, t});
    if (marks_.size() > kMaxMarks) marks_.erase(marks_.begin());
  }
  d.live = member;
  d.seen = true;
}

nlohmann::json MarksJson(const std::vector<Mark>& marks) {
  nlohmann::json out = nlohmann::json::array();
  for (const Mark& m : marks)
    out.push_back({{"drone", m.drone}, {"kind", m.lost ? "lost" : "rejoined"}, {"t", m.t}});
  return out;
}

ViewModel::Drone& ViewModel::DroneAt(int id) {
  return drones_.at(static_cast<std::size_t>(id - 1));
}

void ViewModel::OnMetrics(const dds::MetricsData& m) {
  metrics_ = m;
  has_metrics_ = true;
  if (m.tick > last_history_tick_) {
    history_.Add(m.tick, {m.t_s, m.j_ratio});
    last_history_tick_ = m.tick;
  }
}

void ViewModel::OnPose(const dds::PoseData& p) {
  if (!mission_ || p.tick < pose_tick_) return;
  pose_tick_ = p.tick;
  // The chart's axis, in seconds (poses are the angle-aware mission's: the cao robots come as
  // observations, OnObservation).
  const double t = static_cast<double>(p.tick) * mission_->angle_aware.dt_s;
  auto place = [&](int id, const core::Vec2& xy, double z, bool member) {
    if (id < 1 || id > static_cast<int>(drones_.size())) return;
    Drone& d = DroneAt(id);
    d.x = xy.x(), d.y = xy.y(), d.z = z;
    SetLive(d, member, t);
    trails_[static_cast<std::size_t>(id - 1)].Add(p.tick, {xy.x(), xy.y()});
  };
  place(p.drone_id, p.p, p.z, p.member);
  for (const auto& o : p.others) place(o.id, o.p, o.z, o.member);
}

void ViewModel::OnObservation(const dds::ObservationData& o) {
  if (!mission_ || o.drone_id < 1 || o.drone_id > static_cast<int>(drones_.size())) return;
  if (o.iteration < visible_iteration_) return;
  if (o.iteration > visible_iteration_) {
    visible_iteration_ = o.iteration;
    for (auto& v : visible_) v.clear();
  }
  visible_[static_cast<std::size_t>(o.drone_id - 1)] = o.cells;
  Drone& d = DroneAt(o.drone_id);
  d.x = o.p.x(), d.y = o.p.y(), d.z = o.p.z();
  SetLive(d, o.member, static_cast<double>(o.iteration));
  trails_[static_cast<std::size_t>(o.drone_id - 1)].Add(o.iteration, {o.p.x(), o.p.y()});
}

bool ViewModel::OnMap(std::int64_t tick, double t_s, int nx, int ny, const std::vector<double>& psi,
                      std::string* why) {
  if (!mission_ || mission_->mission != config::Mission::kAngleAware) {
    *why = "no angle-aware mission";
    return false;
  }
  const core::Grid2D grid = core::MakeFieldGrid(mission_->angle_aware);
  if (nx != grid.nx() || ny != grid.ny() ||
      psi.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)) {
    *why = "map of " + std::to_string(nx) + " x " + std::to_string(ny) + " cells (" +
           std::to_string(psi.size()) + " values) for a " + std::to_string(grid.nx()) + " x " +
           std::to_string(grid.ny()) + " grid";
    return false;
  }
  for (double v : psi) {
    if (!std::isfinite(v) || v < 0.0) {
      *why = "a psi value that is negative or not finite";
      return false;
    }
  }
  map_tick_ = tick;
  map_t_s_ = t_s;
  map_nx_ = nx;
  map_ny_ = ny;
  map_psi_ = psi;
  ++map_version_;
  return true;
}

nlohmann::json ViewModel::MapEvent() const {
  if (map_version_ == 0) return nullptr;
  nlohmann::json values = nlohmann::json::array();
  for (double v : map_psi_) values.push_back(Round4(v));
  return {{"tick", map_tick_},
          {"t_s", map_t_s_},
          {"nx", map_nx_},
          {"ny", map_ny_},
          {"psi", std::move(values)}};
}

nlohmann::json ViewModel::MissionEvent() const {
  if (!mission_) return {{"waiting", true}};
  const config::Scenario& s = *mission_;
  nlohmann::json j = {{"mission", config::ToString(s.mission)},
                      {"name", s.name},
                      {"mission_id", mission_id_},
                      {"drones", drones_.size()}};
  if (s.mission == config::Mission::kCao) {
    const core::Grid2D& g = terrain_->grid();
    nlohmann::json heights = nlohmann::json::array();
    for (double h : terrain_->heights()) heights.push_back(Round4(h));
    j["ticks_total"] = s.cao.iterations;
    j["field_x"] = Range(g.x());
    j["field_y"] = Range(g.y());
    j["terrain"] = {{"x", Range(g.x())},
                    {"y", Range(g.y())},
                    {"nx", g.nx()},
                    {"ny", g.ny()},
                    {"min_height", terrain_->min_height()},
                    {"max_height", terrain_->max_height()},
                    {"heights", std::move(heights)}};
    j["z_max_m"] = s.cao.constraints.z_max;
    j["range_m"] =
        std::isfinite(s.cao.range_m) ? nlohmann::json(s.cao.range_m) : nlohmann::json(nullptr);
  } else {
    const auto& a = s.angle_aware;
    const core::Grid2D g = core::MakeFieldGrid(a);
    j["ticks_total"] = a.ticks;
    j["dt_s"] = a.dt_s;
    j["field"] = a.exact_field ? "exact" : "compressed";
    j["controller"] = a.angle_blind ? "angle_blind" : "angle_aware";
    j["field_x"] = Range(a.controller.field_x);
    j["field_y"] = Range(a.controller.field_y);
    j["target_x"] = Range(a.target.x);
    j["target_y"] = Range(a.target.y);
    j["sigma_m"] = a.controller.coverage.sigma_m;
    j["theta_h"] = Range(a.target.theta_h);
    j["theta_v"] = Range(a.target.theta_v);
    j["grid"] = {{"nx", g.nx()}, {"ny", g.ny()}};
    if (psi_max_ > 0.0) j["psi_max"] = psi_max_;
  }
  return j;
}

nlohmann::json ViewModel::StateEvent() const {
  nlohmann::json drones = nlohmann::json::array();
  int live = 0;
  for (const Drone& d : drones_) {
    drones.push_back({{"id", d.id}, {"x", d.x}, {"y", d.y}, {"z", d.z}, {"live", d.live}});
    live += d.live;
  }
  nlohmann::json j = {{"drones", std::move(drones)}, {"live_drones", live}};
  if (has_metrics_) {
    j["tick"] = metrics_.tick;
    j["t_s"] = metrics_.t_s;
    j["j"] = metrics_.j;
    j["j_ratio"] = metrics_.j_ratio;
    j["ticks_per_second"] = metrics_.ticks_per_second;
    j["live_agents"] = metrics_.live_agents;
    static const char* kStates[] = {"waiting", "running", "done", "aborted"};
    j["run_state"] = kStates[static_cast<int>(metrics_.state) & 3];
  }
  if (mission_ && mission_->mission == config::Mission::kCao) {
    std::vector<int> cells;
    for (const auto& v : visible_) cells.insert(cells.end(), v.begin(), v.end());
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    j["visible"] = cells;
    j["visible_iteration"] = visible_iteration_;
    j["coverage_percent"] =
        terrain_ ? 100.0 * static_cast<double>(cells.size()) / terrain_->grid().size() : 0.0;
  }
  return j;
}

nlohmann::json ViewModel::TrailsEvent() const {
  nlohmann::json points = nlohmann::json::array();
  for (const Decimated& t : trails_) points.push_back(t.points());
  return {{"points", std::move(points)}};
}

nlohmann::json ViewModel::HistoryEvent() const {
  return {{"points", history_.points()}, {"marks", MarksJson(marks_)}};
}

std::vector<double> LoadNpy(const std::string& path, std::vector<std::size_t>* shape) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0)
    throw std::runtime_error(path + ": not a .npy file");
  const std::size_t len =
      static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
  if (bytes[6] != 1 || 10 + len > bytes.size())
    throw std::runtime_error(path + ": not a version 1.0 .npy file");
  const std::string header = bytes.substr(10, len);
  if (header.find("'descr': '<f8'") == std::string::npos ||
      header.find("'fortran_order': False") == std::string::npos) {
    throw std::runtime_error(path + ": not little-endian float64 in C order");
  }
  static const std::regex kShape(R"('shape': \(([0-9]+)(, ([0-9]+))?,?\))");
  std::smatch m;
  if (!std::regex_search(header, m, kShape))
    throw std::runtime_error(path + ": no shape in its header");
  shape->assign({std::stoull(m[1].str())});
  if (m[3].matched) shape->push_back(std::stoull(m[3].str()));
  std::size_t count = 1;
  for (std::size_t d : *shape) count *= d;
  if (bytes.size() - 10 - len != count * sizeof(double)) {
    throw std::runtime_error(path + ": " + std::to_string(bytes.size() - 10 - len) +
                             " data bytes for " + std::to_string(count) + " values");
  }
  std::vector<double> v(count);
  std::memcpy(v.data(), bytes.data() + 10 + len, count * sizeof(double));
  return v;
}

nlohmann::json LoadRun(const std::string& dir, std::size_t max_frames) {
  namespace fs = std::filesystem;
  const bool cao = fs::exists(dir + "/cao_metrics.csv");
  if (!cao && !fs::exists(dir + "/metrics.csv")) {
    throw std::runtime_error(dir +
                             ": no metrics.csv or cao_metrics.csv: not a vantage run directory");
  }
  ViewModel model;
  config::Scenario s;
  try {
    s = config::LoadScenarioFile(dir + "/scenario.yaml");
  } catch (const config::ScenarioError& e) {
    throw std::runtime_error(std::string("the run's scenario: ") + e.what());
  }
  nlohmann::json summary = fs::exists(dir + "/summary.json") ? ReadJson(dir + "/summary.json")
                                                             : nlohmann::json::object();
  model.SetMission(s, summary.value("mission_id", std::string()));
  nlohmann::json run = {{"mission", model.MissionEvent()}};

  const auto rows = ReadCsv(dir + (cao ? "/cao_metrics.csv" : "/metrics.csv"));
  const auto& header = rows[0];
  auto col = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int n = static_cast<int>(run["mission"]["drones"].get<std::size_t>());
  const int c_step = col(cao ? "iteration" : "tick"), c_t = col(cao ? "iteration" : "t_s");
  const int c_ratio = col(cao ? "coverage_percent" : "J_ratio"), c_j = col("J");
  if (c_step < 0 || c_t < 0 || c_ratio < 0 || c_j < 0)
    throw std::runtime_error(dir + ": its metrics lack the step, time or J columns");
  // The marks from every row (not only the frames kept), in time order: drone i's live_i going
  // 1 → 0 or 0 → 1, or 0 in the first row (it never booted); row r is the step from t_r.
  std::vector<Mark> marks;
  std::vector<int> live_col(static_cast<std::size_t>(n) + 1);
  std::vector<bool> live(static_cast<std::size_t>(n) + 1, true);
  for (int i = 1; i <= n; ++i) live_col[i] = col("live_" + std::to_string(i));
  for (std::size_t r = 1; r < rows.size(); ++r) {
    for (int i = 1; i <= n; ++i) {
      const int cl = live_col[i];
      if (cl < 0 || cl >= static_cast<int>(rows[r].size())) continue;
      const bool now = std::strtod(rows[r][cl].c_str(), nullptr) > 0.5;
      if (now == live[i]) continue;
      marks.push_back({i, !now, std::strtod(rows[r][c_t].c_str(), nullptr)});
      live[i] = now;
    }
  }
  run["marks"] = MarksJson(marks);
  const std::size_t body = rows.size() - 1;
  const std::size_t stride = std::max<std::size_t>(1, (body + max_frames - 1) / max_frames);
  nlohmann::json frames = nlohmann::json::array();
  for (std::size_t r = 1; r < rows.size(); ++r) {
    if ((r - 1) % stride != 0 && r + 1 != rows.size()) continue;  // the last row always
    const auto& row = rows[r];
    auto num = [&](int c) {
      return c >= 0 && c < static_cast<int>(row.size()) ? std::strtod(row[c].c_str(), nullptr)
                                                        : 0.0;
    };
    nlohmann::json drones = nlohmann::json::array();
    for (int i = 1; i <= n; ++i) {
      const std::string k = std::to_string(i);
      const int cl = col("live_" + k);
      drones.push_back({num(col("x_" + k)), num(col("y_" + k)),
                        cao ? num(col("z_" + k)) : s.angle_aware.altitude_m,
                        cl < 0 ? 1 : static_cast<int>(num(cl))});
    }
    // The ratio as the file writes it (the shortest text that reads back): the page shows it.
    frames.push_back({{"tick", std::strtoll(row[c_step].c_str(), nullptr, 10)},
                      {"t_s", num(c_t)},
                      {"j", num(c_j)},
                      {"j_ratio", cao ? num(c_ratio) / 100.0 : num(c_ratio)},
                      {"j_ratio_text", row[c_ratio]},
                      {"drones", std::move(drones)}});
  }
  run["frames"] = std::move(frames);
  run["stride"] = stride;
  nlohmann::json snaps = nlohmann::json::array();
  if (!cao && fs::exists(dir + "/snapshots.json")) {
    const nlohmann::json index = ReadJson(dir + "/snapshots.json");
    for (const auto& snap : index.at("snapshots")) {
      std::vector<std::size_t> shape;
      const std::vector<double> psi =
          LoadNpy(dir + "/" + snap.at("file").get<std::string>(), &shape);
      if (shape.size() != 2)
        throw std::runtime_error(dir + "/" + snap.at("file").get<std::string>() + ": not 2-D");
      std::string why;
      if (!model.OnMap(snap.at("tick").get<std::int64_t>(), snap.at("t_s").get<double>(),
                       static_cast<int>(shape[1]), static_cast<int>(shape[0]), psi, &why)) {
        throw std::runtime_error(dir + "/" + snap.at("file").get<std::string>() + ": " + why);
      }
      snaps.push_back(model.MapEvent());
    }
  }
  run["snapshots"] = std::move(snaps);
  if (cao && fs::exists(dir + "/final_visible.npy")) {
    std::vector<std::size_t> shape;
    const std::vector<double> owner = LoadNpy(dir + "/final_visible.npy", &shape);
    std::vector<int> cells;
    for (std::size_t k = 0; k < owner.size(); ++k) {
      if (owner[k] > 0) cells.push_back(static_cast<int>(k));
    }
    run["final_visible"] = cells;
  }
  if (fs::exists(dir + "/angle_coverage.json"))
    run["angles"] = ReadJson(dir + "/angle_coverage.json");
  run["summary"] = summary;
  return run;
}

}  // namespace vantage::view
