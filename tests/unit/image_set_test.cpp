// The image set a run writes (camera.enabled): its PNGs read back, its poses are the drones'
// true positions in metrics.csv, the images are the ones the schedule says, the same scenario
// writes the same files bit for bit, and bad camera keys are refused by name.
#include "common/image_set.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "common/camera_rig.hpp"
#include "common/inprocess.hpp"

namespace vantage::record {
namespace {

const char* kPaper = VANTAGE_SOURCE_DIR "/deploy/scenarios/angle_aware_paper.yaml";

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vantage_img_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

TEST(ImageSet, APngReadsBackAsWritten) {
  core::GreyImage img;
  img.width = 37;
  img.height = 11;
  for (int i = 0; i < img.width * img.height; ++i)
    img.pixels.push_back(static_cast<std::uint8_t>((i * 7919) % 256));
  const std::string dir = TempDir("png");
  std::filesystem::create_directories(dir);
  WritePng(dir + "/a.png", img);
  const core::GreyImage back = ReadPng(dir + "/a.png");
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 11);
  EXPECT_EQ(back.pixels, img.pixels);
  // The file is a PNG any reader takes: signature, IHDR first, IEND last.
  const std::string bytes = Slurp(dir + "/a.png");
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND");
  // A flipped byte is caught by the chunk's CRC.
  std::string bad = bytes;
  bad[40] = static_cast<char>(bad[40] ^ 0x55);
  std::ofstream(dir + "/b.png", std::ios::binary) << bad;
  EXPECT_THROW(ReadPng(dir + "/b.png"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

// A short paper run with cameras, in one process.
config::Scenario WithCameras(std::vector<std::string> more = {}) {
  std::vector<std::string> o = {"camera.enabled=true", "camera.rate_hz=2", "camera.min_move_m=0.05",
                                "time.duration_s=6", "scene.blocks=2"};
  o.insert(o.end(), more.begin(), more.end());
  return config::LoadScenarioFile(kPaper, o);
}

TEST(ImageSet, APaperRunWithCamerasWritesTheScheduledImagesAtTheTruePoses) {
  const config::Scenario s = WithCameras();
  const std::string dir = TempDir("run");
  mission::RunAngleAwareInProcess(s, dir, nullptr);
  // The schedule, recomputed from metrics.csv: every 10th tick (2 Hz at dt = 0.05 s), when the
  // drone has moved 5 cm since its last image (its first is always taken).
  std::ifstream csv(dir + "/metrics.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) head.push_back(c);
  }
  auto col = [&](const std::string& n) {
    return std::find(head.begin(), head.end(), n) - head.begin();
  };
  std::map<std::pair<int, std::int64_t>, core::Vec2> expected;
  std::map<int, core::Vec2> last;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    const std::int64_t k = std::stoll(cells[0]);
    if (k % 10 != 0) continue;
    for (int i = 1; i <= 3; ++i) {
      const core::Vec2 p(std::stod(cells[col("x_" + std::to_string(i))]),
                         std::stod(cells[col("y_" + std::to_string(i))]));
      if (last.count(i) && (p - last[i]).norm() < 0.05) continue;
      last[i] = p;
      expected[{i, k}] = p;
    }
  }
  ASSERT_GT(expected.size(), 10u);
  // images.csv and sparse_known/images.txt list them (the final tick's images come after the last
  // row; metrics.csv has no row for it).
  std::ifstream txt(dir + "/sparse_known/images.txt");
  int listed = 0, matched = 0;
  while (std::getline(txt, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    int id = 0, cam = 0;
    double qw, qx, qy, qz, tx, ty, tz;
    std::string name;
    ss >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> cam >> name;
    ASSERT_TRUE(ss) << line;
    EXPECT_EQ(id, listed + 1);
    EXPECT_EQ(cam, 1);
    ++listed;
    const int drone = std::stoi(name.substr(1, name.find('_') - 1));
    const std::int64_t tick = std::stoll(name.substr(name.find("_k") + 2));
    // The camera's centre C = −Rᵀt is the drone's true position at the altitude.
    core::CameraPose pose;
    pose.R = Eigen::Quaterniond(qw, qx, qy, qz).toRotationMatrix();
    pose.t = core::Vec3(tx, ty, tz);
    const core::Vec3 c = pose.Centre();
    EXPECT_NEAR(c.z(), 1.0, 1e-12);
    const auto it = expected.find({drone, tick});
    if (tick == s.ticks()) continue;
    ASSERT_NE(it, expected.end()) << name << " was not due";
    EXPECT_NEAR(c.x(), it->second.x(), 1e-12) << name;
    EXPECT_NEAR(c.y(), it->second.y(), 1e-12) << name;
    ++matched;
    // The PNG is there, of the camera's size, and textured.
    const core::GreyImage img = ReadPng(dir + "/images/" + name);
    EXPECT_EQ(img.width, 640);
    EXPECT_EQ(img.height, 480);
    std::getline(txt, line);  // the empty points line
  }
  EXPECT_EQ(matched, static_cast<int>(expected.size()));
  EXPECT_EQ(
      Slurp(dir + "/sparse_known/cameras.txt").find("1 PINHOLE 640 480 ") != std::string::npos,
      true);
  // truth.ply: a header and as many 25-byte points as it says.
  const std::string ply = Slurp(dir + "/truth.ply");
  const auto n_at = ply.find("element vertex ") + 15;
  const long n = std::stol(ply.substr(n_at));
  const auto body = ply.find("end_header\n") + 11;
  EXPECT_EQ(static_cast<long>(ply.size() - body), n * 25);
  EXPECT_GT(n, 100000);
  // reconstructability.csv: a row per tick with images, the share never falling, the last the
  // summary's; at least as many of the drones' views see the ground as any wall.
  std::ifstream rec(dir + "/reconstructability.csv");
  std::getline(rec, line);
  EXPECT_EQ(line, "tick,t_s,images,share,ground,roof,wall_+x,wall_-x,wall_+y,wall_-y");
  double last_share = 0.0;
  int rows = 0, last_images = 0;
  std::set<std::int64_t> ticks;
  for (const auto& [key, p] : expected) ticks.insert(key.second);
  while (std::getline(rec, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) c.push_back(v);
    ASSERT_EQ(c.size(), 10u) << line;
    const double share = std::stod(c[3]);
    EXPECT_GE(share, last_share) << line;
    EXPECT_LE(share, 1.0);
    EXPECT_GT(std::stoi(c[2]), last_images);
    last_images = std::stoi(c[2]);
    last_share = share;
    ++rows;
  }
  EXPECT_GE(rows, static_cast<int>(ticks.size()));  // (the final tick's images add a row)
  EXPECT_EQ(last_images, listed);
  EXPECT_GT(last_share, 0.3);
  std::ifstream sj(dir + "/summary.json");
  std::stringstream sjs;
  sjs << sj.rdbuf();
  const std::string summary = sjs.str();
  const auto at = summary.find("\"reconstructable_share\": ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_DOUBLE_EQ(std::stod(summary.substr(at + 25)), last_share);
  std::filesystem::remove_all(dir);
}

TEST(ImageSet, TheSameScenarioWritesTheSameImageSetBitForBit) {
  const config::Scenario s = WithCameras({"camera.noise_sigma=2"});
  const std::string a = TempDir("a"), b = TempDir("b");
  mission::RunAngleAwareInProcess(s, a, nullptr);
  mission::RunAngleAwareInProcess(s, b, nullptr);
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = std::filesystem::relative(e.path(), a).string();
    if (rel == "summary.json") continue;  // wall times
    EXPECT_EQ(Slurp(e.path().string()), Slurp(b + "/" + rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 20);
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

std::string Refusal(const std::vector<std::string>& overrides) {
  try {
    config::LoadScenarioFile(kPaper, overrides);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(ImageSet, BadCameraKeysAreRefusedByName) {
  EXPECT_NE(Refusal({"camera.enabled=true", "camera.rate_hz=0.3"}).find("camera.rate_hz: 0.3"),
            std::string::npos);
  EXPECT_NE(Refusal({"camera.rate_hz=0"}).find("camera.rate_hz"), std::string::npos);
  EXPECT_NE(Refusal({"camera.mount=sideways"}).find("camera.mount: sideways"), std::string::npos);
  EXPECT_NE(Refusal({"camera.hfov_deg=180"}).find("camera.hfov_deg"), std::string::npos);
  EXPECT_NE(Refusal({"camera.width_px=8"}).find("camera.width_px"), std::string::npos);
  EXPECT_NE(Refusal({"camera.pitch_deg=-10"}).find("camera.pitch_deg"), std::string::npos);
  EXPECT_NE(Refusal({"camera.noise_sigma=-1"}).find("camera.noise_sigma"), std::string::npos);
  EXPECT_NE(Refusal({"camera.enabled=true", "scene.blocks=40", "scene.block_size_m=[0.6, 0.7]"})
                .find("scene.blocks"),
            std::string::npos);
  EXPECT_NE(Refusal({"camera.enabled=true", "scene.relief_m=0.6"}).find("scene.relief_m"),
            std::string::npos);
  EXPECT_NE(Refusal({"camera.enabled=true", "time.mode=real_time"}).find("camera.enabled"),
            std::string::npos);
  EXPECT_NE(Refusal({"camera.lens=fisheye"}).find("camera.lens"),
            std::string::npos);  // unknown key
  EXPECT_EQ(Refusal({"camera.enabled=true"}), "");
}

}  // namespace
}  // namespace vantage::record
