#include "deploy/reconstruct/reconstruct.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/core/surface_score.hpp"
#include "common/file_io.hpp"
#include "common/image_set.hpp"

extern char** environ;

namespace vantage::reconstruct {

namespace fs = std::filesystem;

namespace {

// A failure that ends the run with `code` after `what` was said.
struct Failure : std::runtime_error {
  Failure(int c, const std::string& what) : std::runtime_error(what), code(c) {}
  int code;
};

struct ImageEntry {
  std::string name;
  int drone = 0;
  std::int64_t tick = 0;
  core::CameraPose pose;
};

struct ImageSet {
  core::PinholeCamera camera;
  std::vector<ImageEntry> images;
  std::vector<core::Scene::Point> truth;
};

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  return cells;
}

core::CameraPose PoseOf(double qw, double qx, double qy, double qz, double tx, double ty,
                        double tz) {
  core::CameraPose p;
  p.R = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
  p.t = core::Vec3(tx, ty, tz);
  return p;
}

std::vector<core::Scene::Point> ReadTruthPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Failure(2, path + ": missing (fly with camera.enabled: true to make an image set)");
  std::string line;
  long n = -1;
  while (std::getline(in, line) && line != "end_header") {
    if (line.rfind("element vertex ", 0) == 0) n = std::stol(line.substr(15));
  }
  if (n < 0 || line != "end_header")
    throw Failure(2, path + ": not a truth.ply of vantage's (no vertex count)");
  std::vector<core::Scene::Point> pts(static_cast<std::size_t>(n));
  for (auto& p : pts) {
    float v[6];
    unsigned char kind = 0;
    in.read(reinterpret_cast<char*>(v), sizeof v);
    in.read(reinterpret_cast<char*>(&kind), 1);
    if (!in || kind >= core::kSurfaceKinds)
      throw Failure(2, path + ": shorter than its " + std::to_string(n) + " points");
    p.p = core::Vec3(v[0], v[1], v[2]);
    p.normal = core::Vec3(v[3], v[4], v[5]);
    p.kind = static_cast<core::SurfaceKind>(kind);
  }
  return pts;
}

ImageSet ReadImageSet(const std::string& dir) {
  ImageSet set;
  std::ifstream cams(dir + "/sparse_known/cameras.txt");
  if (!cams)
    throw Failure(2,
                  dir + ": no image set (sparse_known/cameras.txt): fly with camera.enabled: true");
  for (std::string line; std::getline(cams, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    int id = 0;
    std::string model;
    ss >> id >> model >> set.camera.width >> set.camera.height >> set.camera.fx >> set.camera.fy >>
        set.camera.cx >> set.camera.cy;
    if (!ss || model != "PINHOLE")
      throw Failure(2, dir + "/sparse_known/cameras.txt: not one PINHOLE camera: " + line);
    break;
  }
  std::ifstream csv(dir + "/images.csv");
  if (!csv) throw Failure(2, dir + "/images.csv: missing");
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    const std::optional<record::ImageRecord> r = record::ParseImageLine(line);
    if (!r)
      throw Failure(2,
                    dir + "/images.csv: not a line of " + record::kImageIndexHeader + ": " + line);
    ImageEntry e;
    e.name = r->name;
    e.drone = r->drone;
    e.tick = r->tick;
    e.pose = PoseOf(r->q.w(), r->q.x(), r->q.y(), r->q.z(), r->t.x(), r->t.y(), r->t.z());
    if (!fs::exists(dir + "/images/" + e.name))
      throw Failure(2, dir + "/images/" + e.name + ": missing");
    set.images.push_back(e);
  }
  if (set.images.size() < 2)
    throw Failure(
        2, dir + ": " + std::to_string(set.images.size()) + " images: too few to reconstruct");
  set.truth = ReadTruthPly(dir + "/truth.ply");
  return set;
}

std::string FindExecutable(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string d; std::getline(ss, d, ':');) {
    const std::string p = (d.empty() ? "." : d) + "/" + name;
    if (::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p)) return p;
  }
  return "";
}

// Runs argv (no shell), its output appended to `log` line by line and shown to `on_line`.
// Returns its exit status (128 + signal when killed).
int RunTool(const std::vector<std::string>& argv, std::ofstream& log,
            const std::function<void(const std::string&)>& on_line) {
  int fds[2];
  if (::pipe(fds) != 0) throw Failure(1, std::string("pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  log << "$";
  for (const auto& a : argv) log << ' ' << a;
  log << '\n';
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) {
    ::close(fds[0]);
    throw Failure(1, argv[0] + ": cannot be started: " + std::strerror(rc));
  }
  std::string pending;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    pending.append(buf, static_cast<std::size_t>(n));
    for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
      const std::string line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      log << line << '\n';
      if (on_line) on_line(line);
    }
  }
  ::close(fds[0]);
  log.flush();
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::map<std::string, int> DatabaseImageIds(const std::string& db_path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "cannot open";
    sqlite3_close(db);
    throw Failure(1, db_path + ": " + why);
  }
  std::map<std::string, int> ids;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT image_id, name FROM images", -1, &st, nullptr) != SQLITE_OK) {
    const std::string why = sqlite3_errmsg(db);
    sqlite3_close(db);
    throw Failure(1, db_path + ": " + why);
  }
  while (sqlite3_step(st) == SQLITE_ROW) {
    ids[reinterpret_cast<const char*>(sqlite3_column_text(st, 1))] = sqlite3_column_int(st, 0);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return ids;
}

std::string Exact(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string Fixed2(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

// A COLMAP text model: points (and, for --mode sfm, the registered images' poses by name).
struct Model {
  std::vector<core::Vec3> points;
  std::map<std::string, core::CameraPose> images;
};

Model ReadTextModel(const std::string& dir) {
  Model m;
  std::ifstream pts(dir + "/points3D.txt");
  if (!pts) throw Failure(1, dir + "/points3D.txt: missing (COLMAP wrote no model)");
  for (std::string line; std::getline(pts, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    long id = 0;
    double x, y, z;
    ss >> id >> x >> y >> z;
    if (ss) m.points.emplace_back(x, y, z);
  }
  std::ifstream imgs(dir + "/images.txt");
  for (std::string line; std::getline(imgs, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    int id = 0, cam = 0;
    double qw, qx, qy, qz, tx, ty, tz;
    std::string name;
    ss >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> cam >> name;
    if (ss) m.images[name] = PoseOf(qw, qx, qy, qz, tx, ty, tz);
    std::getline(imgs, line);  // its points
  }
  return m;
}

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), t0_(std::chrono::steady_clock::now()) {}
  void Stage(int k, int of, const std::string& what) {
    char head[32];
    std::snprintf(head, sizeof head, "[%d/%d] ", k,
                  of);  // (GCC 12 warns falsely on the string sums)
    stage_ = head + what;
    last_shown_ = -1;
    Say(stage_);
  }
  // COLMAP's "[i/N]" counters, shown every tenth.
  void Line(const std::string& line) {
    static const std::regex kCount(R"(\[(\d+)/(\d+)\])");
    std::smatch m;
    if (!std::regex_search(line, m, kCount)) return;
    const double i = std::stod(m[1]), n = std::stod(m[2]);
    const int tenth = n > 0 ? static_cast<int>(10 * i / n) : 0;
    if (tenth <= last_shown_) return;
    last_shown_ = tenth;
    Say(stage_ + ": " + m[1].str() + "/" + m[2].str());
  }
  void Say(const std::string& s) const {
    if (quiet_) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    std::fprintf(stderr, "vantage-reconstruct: %6.1f s  %s\n", t, s.c_str());
  }

 private:
  bool quiet_;
  std::chrono::steady_clock::time_point t0_;
  std::string stage_;
  int last_shown_ = -1;
};

void Colmap(const Options& o, const std::string& exe, const std::vector<std::string>& args,
            std::ofstream& log, Progress& progress) {
  std::vector<std::string> argv = {exe};
  argv.insert(argv.end(), args.begin(), args.end());
  const int rc = RunTool(argv, log, [&](const std::string& l) { progress.Line(l); });
  if (rc != 0) {
    throw Failure(1, "colmap " + args[0] + " failed (exit " + std::to_string(rc) +
                         "); its output is in " + o.run_dir + "/reconstruction/colmap.log");
  }
}

// The pairs worth matching: each image with its nearest others (camera centres) within `radius`.
std::vector<std::pair<int, int>> OverlappingPairs(const std::vector<ImageEntry>& images,
                                                  double radius, int per_image) {
  std::set<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < images.size(); ++i) {
    std::vector<std::pair<double, int>> near;
    const core::Vec3 ci = images[i].pose.Centre();
    for (std::size_t j = 0; j < images.size(); ++j) {
      if (j == i) continue;
      const double d = (images[j].pose.Centre() - ci).norm();
      if (d <= radius) near.emplace_back(d, static_cast<int>(j));
    }
    std::sort(near.begin(), near.end());
    if (static_cast<int>(near.size()) > per_image) near.resize(static_cast<std::size_t>(per_image));
    for (const auto& [d, j] : near)
      pairs.insert({std::min(static_cast<int>(i), j), std::max(static_cast<int>(i), j)});
  }
  return {pairs.begin(), pairs.end()};
}

void WriteKnownModel(const std::string& dir, const ImageSet& set,
                     const std::map<std::string, int>& ids) {
  fs::create_directories(dir);
  const core::PinholeCamera& c = set.camera;
  io::WriteFileAtomic(dir + "/cameras.txt", "1 PINHOLE " + std::to_string(c.width) + " " +
                                                std::to_string(c.height) + " " + Exact(c.fx) + " " +
                                                Exact(c.fy) + " " + Exact(c.cx) + " " +
                                                Exact(c.cy) + "\n");
  std::string images;
  for (const ImageEntry& e : set.images) {
    const auto it = ids.find(e.name);
    if (it == ids.end()) throw Failure(1, "COLMAP's database has no image " + e.name);
    const Eigen::Quaterniond q = e.pose.Rotation();
    images += std::to_string(it->second) + " " + Exact(q.w()) + " " + Exact(q.x()) + " " +
              Exact(q.y()) + " " + Exact(q.z()) + " " + Exact(e.pose.t.x()) + " " +
              Exact(e.pose.t.y()) + " " + Exact(e.pose.t.z()) + " 1 " + e.name + "\n\n";
  }
  io::WriteFileAtomic(dir + "/images.txt", images);
  io::WriteFileAtomic(dir + "/points3D.txt", "");
}

nlohmann::json KindJson(const core::KindScore& k) {
  return {{"truth_points", k.truth_points},
          {"truth_covered", k.truth_covered},
          {"recon_points", k.recon_points},
          {"recon_accurate", k.recon_accurate},
          {"completeness", k.completeness()},
          {"accuracy", k.accuracy()},
          {"f_score", k.f_score()}};
}

void WritePointsPly(const std::string& path, const std::vector<core::Vec3>& pts,
                    const core::PointGrid& truth) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment vantage-reconstruct: points in the true "
      "frame, "
      "error = distance to the nearest true point (m; -1 beyond 0.2 m)\nelement vertex " +
      std::to_string(pts.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nproperty float error\nend_header\n";
  for (const auto& p : pts) {
    double d = 0;
    const float v[4] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()),
                        truth.Nearest(p, 0.2, &d) >= 0 ? static_cast<float>(d) : -1.0f};
    out.append(reinterpret_cast<const char*>(v), sizeof v);
  }
  io::WriteFileAtomic(path, out);
}

int RunOrThrow(const Options& o) {
  Progress progress(o.quiet);
  const std::string colmap = FindExecutable(o.colmap);
  if (colmap.empty()) {
    throw Failure(2, o.colmap +
                         ": not found: vantage-reconstruct runs COLMAP (apt-get install colmap; or "
                         "--colmap PATH)");
  }
  if (o.mode != "known-poses" && o.mode != "sfm")
    throw Failure(2, "--mode " + o.mode + ": must be known-poses or sfm");
  const ImageSet set = ReadImageSet(o.run_dir);
  const std::string work = o.run_dir + "/reconstruction";
  fs::remove_all(work);
  fs::create_directories(work);
  std::ofstream log(work + "/colmap.log");
  if (!log) throw Failure(2, work + "/colmap.log: cannot be written");
  ::setenv("QT_QPA_PLATFORM", "offscreen", 1);
  const std::string db = work + "/database.db", images = o.run_dir + "/images";
  const std::string threads = std::to_string(std::max(1, o.threads));
  const int stages = 4;
  const auto started = std::chrono::steady_clock::now();

  progress.Stage(1, stages, "features of " + std::to_string(set.images.size()) + " images");
  const core::PinholeCamera& c = set.camera;
  Colmap(o, colmap,
         {"feature_extractor", "--database_path", db, "--image_path", images,
          "--ImageReader.camera_model", "PINHOLE", "--ImageReader.single_camera", "1",
          "--ImageReader.camera_params",
          Exact(c.fx) + "," + Exact(c.fy) + "," + Exact(c.cx) + "," + Exact(c.cy),
          "--SiftExtraction.use_gpu", "0", "--SiftExtraction.num_threads", threads},
         log, progress);
  const auto ids = DatabaseImageIds(db);

  // Pairs: a nadir image's footprint at the truth's floor is 2·h·tan(hfov/2) wide; two images
  // whose centres are closer than that share some of it.
  double floor_z = 1e300;
  for (const auto& p : set.truth) floor_z = std::min(floor_z, p.p.z());
  double height = 0;
  for (const auto& e : set.images) height = std::max(height, e.pose.Centre().z() - floor_z);
  const double radius =
      o.pair_radius_m > 0 ? o.pair_radius_m : 2.0 * height * (0.5 * c.width / c.fx);
  const auto pairs = OverlappingPairs(set.images, radius, o.pairs_per_image);
  std::string list;
  for (const auto& [i, j] : pairs)
    list += set.images[static_cast<std::size_t>(i)].name + " " +
            set.images[static_cast<std::size_t>(j)].name + "\n";
  io::WriteFileAtomic(work + "/pairs.txt", list);
  progress.Stage(2, stages,
                 "matching " + std::to_string(pairs.size()) +
                     " overlapping pairs (centres within " + Fixed2(radius) + " m)");
  Colmap(o, colmap,
         {"matches_importer", "--database_path", db, "--match_list_path", work + "/pairs.txt",
          "--match_type", "pairs", "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads",
          threads},
         log, progress);

  Model model;
  std::size_t registered = set.images.size();
  core::Similarity to_truth;
  if (o.mode == "known-poses") {
    progress.Stage(3, stages, "triangulating with the true poses");
    WriteKnownModel(work + "/known", set, ids);
    fs::create_directories(work + "/sparse");
    Colmap(o, colmap,
           {"point_triangulator", "--database_path", db, "--image_path", images, "--input_path",
            work + "/known", "--output_path", work + "/sparse"},
           log, progress);
  } else {
    progress.Stage(3, stages, "structure from motion (poses recovered by COLMAP)");
    fs::create_directories(work + "/sfm");
    Colmap(o, colmap,
           {"mapper", "--database_path", db, "--image_path", images, "--output_path", work + "/sfm",
            "--Mapper.num_threads", threads, "--Mapper.ba_refine_focal_length", "0",
            "--Mapper.ba_refine_principal_point", "0", "--Mapper.ba_refine_extra_params", "0"},
           log, progress);
    // The largest model is the one scored (COLMAP numbers them 0, 1, … by size as it goes).
    std::string best;
    std::uintmax_t best_size = 0;
    for (const auto& e : fs::directory_iterator(work + "/sfm")) {
      const fs::path f = e.path() / "points3D.bin";
      if (fs::exists(f) && fs::file_size(f) >= best_size) {
        best_size = fs::file_size(f);
        best = e.path().string();
      }
    }
    if (best.empty())
      throw Failure(1,
                    "colmap mapper registered no model; its output is in " + work + "/colmap.log");
    fs::rename(best, work + "/sparse");
  }
  fs::create_directories(work + "/sparse_txt");
  Colmap(o, colmap,
         {"model_converter", "--input_path", work + "/sparse", "--output_path",
          work + "/sparse_txt", "--output_type", "TXT"},
         log, progress);
  model = ReadTextModel(work + "/sparse_txt");
  if (o.mode == "sfm") {
    std::vector<core::Vec3> from, to;
    for (const ImageEntry& e : set.images) {
      const auto it = model.images.find(e.name);
      if (it == model.images.end()) continue;
      from.push_back(it->second.Centre());
      to.push_back(e.pose.Centre());
    }
    registered = from.size();
    if (from.size() < 3)
      throw Failure(1, "colmap mapper registered " + std::to_string(from.size()) +
                           " images: too few to align");
    to_truth = core::FitSimilarity(from, to);
    for (auto& p : model.points) p = to_truth.Apply(p);
  }

  progress.Stage(4, stages,
                 "scoring " + std::to_string(model.points.size()) + " points against " +
                     std::to_string(set.truth.size()) + " true ones");
  nlohmann::json report = {
      {"run_dir", o.run_dir},
      {"mode", o.mode},
      {"images", set.images.size()},
      {"images_registered", registered},
      {"registered_share", static_cast<double>(registered) / set.images.size()},
      {"pairs_matched", pairs.size()},
      {"points", model.points.size()},
      {"truth_points", set.truth.size()}};
  if (o.mode == "sfm") {
    double rms = 0;
    std::size_t n = 0;
    for (const ImageEntry& e : set.images) {
      const auto it = model.images.find(e.name);
      if (it == model.images.end()) continue;
      rms += (to_truth.Apply(it->second.Centre()) - e.pose.Centre()).squaredNorm();
      ++n;
    }
    report["camera_centre_rms_m"] = std::sqrt(rms / std::max<std::size_t>(n, 1));
    report["alignment_scale"] = to_truth.s;
  }
  std::string md = "| τ (m) | accuracy | completeness | F-score |";
  for (int k = 0; k < core::kSurfaceKinds; ++k)
    md +=
        std::string(" completeness ") + core::SurfaceName(static_cast<core::SurfaceKind>(k)) + " |";
  md += "\n|---|---|---|---|";
  for (int k = 0; k < core::kSurfaceKinds; ++k) md += "---|";
  md += "\n";
  nlohmann::json scores = nlohmann::json::array();
  for (double tau : o.tau_m) {
    const core::SurfaceScore s = core::ScoreSurface(set.truth, model.points, tau);
    nlohmann::json by = nlohmann::json::object();
    char row[256];
    std::snprintf(row, sizeof row, "| %g | %.3f | %.3f | %.3f |", tau, s.all.accuracy(),
                  s.all.completeness(), s.all.f_score());
    md += row;
    for (int k = 0; k < core::kSurfaceKinds; ++k) {
      const core::KindScore& ks = s.by_kind[static_cast<std::size_t>(k)];
      by[core::SurfaceName(static_cast<core::SurfaceKind>(k))] = KindJson(ks);
      std::snprintf(row, sizeof row, " %.3f |", ks.completeness());
      md += ks.truth_points ? std::string(row) : std::string(" — |");
    }
    md += "\n";
    scores.push_back({{"tau_m", tau},
                      {"all", KindJson(s.all)},
                      {"by_kind", by},
                      {"median_error_m", s.median_error_m}});
  }
  report["scores"] = scores;
  // Beside the measured completeness: what the views' poses alone predicted (the run's
  // reconstructability.csv, last row: two views 1.5° or more apart).
  {
    std::ifstream pred(o.run_dir + "/reconstructability.csv");
    std::string header, line, last;
    std::getline(pred, header);
    while (std::getline(pred, line))
      if (!line.empty()) last = line;
    const auto names = SplitCsv(header), values = SplitCsv(last);
    if (!last.empty() && names.size() == values.size() && names.size() == 4 + core::kSurfaceKinds) {
      nlohmann::json by = nlohmann::json::object();
      md += "| predicted from the poses | | " + values[3].substr(0, 5) + " | |";
      for (std::size_t k = 4; k < names.size(); ++k) {
        by[names[k]] = std::stod(values[k]);
        md += " " + values[k].substr(0, 5) + " |";
      }
      md += "\n";
      report["predicted_by_poses"] = {{"share", std::stod(values[3])}, {"by_kind", by}};
    }
  }
  report["wall_time_s"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::vector<core::Vec3> truth_xyz;
  for (const auto& p : set.truth) truth_xyz.push_back(p.p);
  WritePointsPly(work + "/points.ply", model.points, core::PointGrid(truth_xyz, 0.02));
  io::WriteFileAtomic(work + "/report.json", report.dump(2) + "\n");
  const std::string head = std::to_string(set.images.size()) + " images (" +
                           std::to_string(registered) + " registered), " +
                           std::to_string(model.points.size()) + " points, mode " + o.mode + "\n\n";
  io::WriteFileAtomic(work + "/report.md", head + md);
  std::printf("%s%s\nreport: %s/report.json, %s/report.md; points: %s/points.ply\n", head.c_str(),
              md.c_str(), work.c_str(), work.c_str(), work.c_str());
  return 0;
}

}  // namespace

int Run(const Options& options) {
  try {
    return RunOrThrow(options);
  } catch (const Failure& f) {
    std::fprintf(stderr, "vantage-reconstruct: %s\n", f.what());
    return f.code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-reconstruct: %s\n", e.what());
    return 1;
  }
}

}  // namespace vantage::reconstruct
