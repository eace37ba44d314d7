// vantage-view's parts without a browser: the HTTP server and its event stream over real
// loopback sockets, the decimated lists, the view model fed by hand, the .npy reader.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/cao_inprocess.hpp"
#include "common/core/angle_aware.hpp"
#include "common/core/virtual_field.hpp"
#include "common/run_record.hpp"
#include "common/scenario.hpp"
#include "deploy/viewer/http_server.hpp"
#include "deploy/viewer/view_model.hpp"

namespace vantage::view {
namespace {

const char* kPaper = VANTAGE_SOURCE_DIR "/deploy/scenarios/angle_aware_paper.yaml";

int Connect(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  timeval tv{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  return fd;
}

std::string Get(int port, const std::string& request) {
  const int fd = Connect(port);
  EXPECT_EQ(::send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return out;
}

TEST(Http, RequestLinesAreParsedOrRefused) {
  RequestLine r = ParseRequestLine("GET /run?x=1 HTTP/1.1\r\nHost: a\r\n\r\n");
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.path, "/run");
  EXPECT_EQ(r.query, "x=1");
  EXPECT_TRUE(ParseRequestLine("GET /run\r\n\r\n").method.empty());          // no HTTP version
  EXPECT_TRUE(ParseRequestLine("GET run HTTP/1.1\r\n\r\n").method.empty());  // not a path
  EXPECT_TRUE(ParseRequestLine("\x16\x03\x01 junk").method.empty());         // TLS, say
  EXPECT_EQ(SseFrame("map", "a\nb"), "event: map\ndata: a\ndata: b\n\n");
}

TEST(Http, RoutesAnswerAndEverythingElseIsRefused) {
  HttpServer server("127.0.0.1", 0);
  server.Route("/", [](const RequestLine&) { return Response{200, "text/html", "<p>hi</p>"}; });
  server.Start();
  const std::string ok = Get(server.port(), "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(ok.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << ok;
  EXPECT_NE(ok.find("Content-Length: 9\r\n"), std::string::npos) << ok;
  EXPECT_EQ(ok.substr(ok.size() - 9), "<p>hi</p>");
  EXPECT_EQ(Get(server.port(), "GET /nope HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404", 0), 0u);
  EXPECT_EQ(Get(server.port(), "POST / HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 405", 0), 0u);
  EXPECT_EQ(Get(server.port(), "hello\r\n\r\n").rfind("HTTP/1.1 400", 0), 0u);
  EXPECT_EQ(Get(server.port(), "GET /" + std::string(9000, 'a')).rfind("HTTP/1.1 431", 0), 0u);
  server.Stop();
}

TEST(Http, AStreamGetsTheNewestValuesOnlyAndInOrder) {
  HttpServer server("127.0.0.1", 0, std::chrono::milliseconds(20));
  server.Start();
  const int fd = Connect(server.port());
  const std::string req = "GET /events HTTP/1.1\r\n\r\n";
  ::send(fd, req.data(), req.size(), 0);
  for (int i = 0; i < 200 && server.stream_clients() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(server.stream_clients(), 1);
  for (int v = 1; v <= 50; ++v) server.Publish("state", "{\"v\":" + std::to_string(v) + "}");
  std::string got;
  char buf[4096];
  while (got.find("{\"v\":50}") == std::string::npos) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    ASSERT_GT(n, 0) << "stream ended or timed out; got: " << got;
    got.append(buf, static_cast<std::size_t>(n));
  }
  EXPECT_EQ(got.rfind("HTTP/1.1 200 OK\r\nContent-Type: text/event-stream", 0), 0u);
  // Each value at most once, rising; far fewer than 50 (latest-value semantics).
  int last = 0, count = 0;
  for (std::size_t at = got.find("data: {\"v\":"); at != std::string::npos;
       at = got.find("data: {\"v\":", at + 1)) {
    const int v = std::stoi(got.substr(at + 11));
    EXPECT_GT(v, last);
    last = v;
    ++count;
  }
  EXPECT_EQ(last, 50);
  EXPECT_LT(count, 50);
  ::close(fd);
  server.Stop();
}

TEST(Http, AClientThatDoesNotReadIsDroppedAndPublishingGoesOn) {
  HttpServer server("127.0.0.1", 0, std::chrono::milliseconds(5));
  server.Start();
  const int fd = Connect(server.port());
  const int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  const std::string req = "GET /events HTTP/1.1\r\n\r\n";
  ::send(fd, req.data(), req.size(), 0);
  for (int i = 0; i < 200 && server.stream_clients() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const std::string big(1 << 20, 'x');
  for (int i = 0; i < 400 && server.clients_dropped() == 0; ++i) {
    server.Publish("map", big + std::to_string(i));  // never waits for the client
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(server.clients_dropped(), 1u);
  for (int i = 0; i < 200 && server.stream_clients() != 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(server.stream_clients(), 0);
  ::close(fd);
  server.Stop();
}

// Clients that connect and never read cost a bounded total: kMaxClients of them are served and
// one more is answered 503 at once; while big frames are published, the backlogs of all of them
// together stay within kMaxPendingTotal and a frame per client (one that is behind is dropped
// first), the stalled ones are dropped, and once they are gone a new client is served.
TEST(Http, StalledClientsAreCappedInNumberAndInMemory) {
  HttpServer server("127.0.0.1", 0, std::chrono::milliseconds(5));
  server.Start();
  std::vector<int> stalled;
  const std::string req = "GET /events HTTP/1.1\r\n\r\n";
  for (std::size_t i = 0; i < HttpServer::kMaxClients; ++i) {
    const int fd = Connect(server.port());
    const int small = 4096;
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    ::send(fd, req.data(), req.size(), 0);
    stalled.push_back(fd);
  }
  for (int i = 0; i < 400 && server.stream_clients() < static_cast<int>(HttpServer::kMaxClients);
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(server.stream_clients(), static_cast<int>(HttpServer::kMaxClients));
  const std::string busy = Get(server.port(), req);  // one more: refused, not kept
  EXPECT_EQ(busy.rfind("HTTP/1.1 503", 0), 0u) << busy;
  EXPECT_NE(busy.find(std::to_string(HttpServer::kMaxClients) + " clients at most"),
            std::string::npos)
      << busy;
  EXPECT_EQ(server.clients_refused(), 1u);
  const std::size_t frame = (1u << 20) + 64;  // a 1 MiB map and its SSE framing
  std::size_t most = 0;
  for (int i = 0; i < 300; ++i) {
    server.Publish("map", std::string(1 << 20, 'x') + std::to_string(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    most = std::max(most, server.pending_bytes());
  }
  std::printf("most pending for %zu stalled clients: %.1f MiB\n", HttpServer::kMaxClients,
              static_cast<double>(most) / (1 << 20));
  // Without the total bound, 64 stalled clients held up to 4 MiB each (158 MiB seen).
  EXPECT_LE(most, HttpServer::kMaxPendingTotal + HttpServer::kMaxClients * frame);
  EXPECT_GT(most, 0u);
  EXPECT_GE(server.clients_dropped(), HttpServer::kMaxClients / 2);
  for (int fd : stalled) ::close(fd);
  for (int i = 0; i < 400 && server.stream_clients() != 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(server.stream_clients(), 0);
  EXPECT_EQ(server.clients_refused(), 1u);
  const std::string again = Get(server.port(), "GET /nothing HTTP/1.1\r\n\r\n");
  EXPECT_EQ(again.rfind("HTTP/1.1 404", 0), 0u) << again;  // served again
  server.Stop();
}

TEST(Http, ABadAddressIsNamed) {
  try {
    HttpServer server("localhost", 0);
    FAIL() << "accepted a host name";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--bind localhost"), std::string::npos) << e.what();
  }
}

// Invariants over a long run of points: bounded, on the grid of `every`, the newest last.
TEST(Decimated, KeepsABoundedEvenSampleAndTheNewestPoint) {
  for (std::int64_t total : {1, 99, 100, 101, 1000, 12345}) {
    Decimated d(100);
    for (std::int64_t s = 0; s < total; ++s) d.Add(s, {static_cast<double>(s)});
    const auto pts = d.points();
    ASSERT_FALSE(pts.empty());
    EXPECT_LE(pts.size(), 101u) << total;
    EXPECT_EQ(pts.front()[0], 0.0);
    EXPECT_EQ(pts.back()[0], static_cast<double>(total - 1)) << total;
    const std::int64_t every = d.every();
    EXPECT_EQ(every & (every - 1), 0) << "a power of two";
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      EXPECT_EQ(static_cast<std::int64_t>(pts[i][0]) % every, 0);
      if (i + 2 < pts.size()) {
        EXPECT_EQ(pts[i + 1][0] - pts[i][0], static_cast<double>(every));
      }
    }
    // Coarse only when it has to be: with half the cap, the points would not have fitted.
    if (every > 1) {
      EXPECT_GT(total / (every / 2), 100);
    }
  }
}

TEST(ViewModel, PosesMapsAndBadMapsOfThePaperScenario) {
  const config::Scenario s = config::LoadScenarioFile(kPaper);
  ViewModel m;
  m.SetMission(s, "test-1");
  const auto mission = m.MissionEvent();
  EXPECT_EQ(mission["drones"], 3);
  EXPECT_EQ(mission["grid"]["nx"], 100);
  EXPECT_EQ(mission["sigma_m"], 0.1);
  dds::PoseData p;
  p.drone_id = 1;
  p.tick = 7;
  p.p = {0.5, 0.25};
  p.others = {{2, {-1.0, 0.0}, false, 1.0, -1}, {3, {0.0, 1.0}, true, 1.0, -1}};
  m.OnPose(p);
  const auto st = m.StateEvent();
  EXPECT_EQ(st["drones"][0]["x"], 0.5);
  EXPECT_EQ(st["drones"][1]["live"], false);
  EXPECT_EQ(st["live_drones"], 2);
  std::string why;
  EXPECT_FALSE(m.OnMap(7, 0.35, 10, 10, std::vector<double>(100, 1.0), &why));
  EXPECT_NE(why.find("10 x 10"), std::string::npos) << why;
  std::vector<double> psi(10000, 1234.5678);
  psi[3] = -1.0;
  EXPECT_FALSE(m.OnMap(7, 0.35, 100, 100, psi, &why));
  psi[3] = 0.000123456789;
  ASSERT_TRUE(m.OnMap(7, 0.35, 100, 100, psi, &why)) << why;
  EXPECT_EQ(m.MapEvent()["psi"][0], 1235.0);
  EXPECT_EQ(m.MapEvent()["psi"][3], 0.0001235);
}

TEST(ViewModel, MarksAreTheChangesOfADronesLockstepMembership) {
  ViewModel m;
  m.SetMission(config::LoadScenarioFile(kPaper), "test-1");  // dt = 0.05 s
  auto pose = [&](std::int64_t tick, bool two, bool three) {
    dds::PoseData p;
    p.drone_id = 1;
    p.tick = tick;
    p.others = {{2, {-1.0, 0.0}, two, 1.0, -1}, {3, {0.0, 1.0}, three, 1.0, -1}};
    m.OnPose(p);
  };
  pose(0, true, false);  // drone 3 never booted: lost from the start
  pose(7, false, false);
  pose(8, false, false);  // still lost: no second mark
  pose(20, true, false);
  pose(21, true, true);
  const nlohmann::json want = {{{"drone", 3}, {"kind", "lost"}, {"t", 0.0}},
                               {{"drone", 2}, {"kind", "lost"}, {"t", 7 * 0.05}},
                               {{"drone", 2}, {"kind", "rejoined"}, {"t", 20 * 0.05}},
                               {{"drone", 3}, {"kind", "rejoined"}, {"t", 21 * 0.05}}};
  EXPECT_EQ(m.HistoryEvent()["marks"], want);
  // A drone that flaps keeps the newest kMaxMarks only.
  for (std::int64_t k = 22; k < 22 + 2 * static_cast<std::int64_t>(kMaxMarks); ++k)
    pose(k, k % 2 == 1, true);
  const nlohmann::json marks = m.HistoryEvent()["marks"];
  ASSERT_EQ(marks.size(), kMaxMarks);
  const std::int64_t last = 22 + 2 * static_cast<std::int64_t>(kMaxMarks) - 1;
  EXPECT_EQ(marks.back()["t"], static_cast<double>(last) * 0.05);
  EXPECT_EQ(marks.back()["kind"], "rejoined");
}

TEST(ViewModel, TheColourScalesAreTheFieldsAndTheTerrainsWholeRange) {
  // The sea floor of the topobathy model lies below 0: its shading starts there.
  const config::Scenario cao =
      config::LoadScenarioFile(VANTAGE_SOURCE_DIR "/deploy/scenarios/cao_topobathy_m10.yaml");
  ViewModel m;
  m.SetMission(cao, "");
  const nlohmann::json terrain = m.MissionEvent()["terrain"];
  const core::HeightMap h = mission::CaoTerrain(cao);
  const double lowest = *std::min_element(h.heights().begin(), h.heights().end());
  EXPECT_LT(lowest, 0.0);
  EXPECT_EQ(terrain["min_height"], lowest);
  EXPECT_EQ(terrain["max_height"], h.max_height());
  // ψ's initial maximum: ψ_0 counts, per field cell, the virtual cells seen from it (φ = 1 each:
  // all of them, none from outside), and ψ never grows, so no later map exceeds it.
  const config::Scenario paper = config::LoadScenarioFile(kPaper);
  ViewModel a;
  a.SetMission(paper, "");
  const double top = a.MissionEvent()["psi_max"];
  const core::CompressedImportance psi0 = core::MakeInitialImportance(paper.angle_aware);
  double sum = 0.0;
  for (double v : psi0.psi()) sum += v;
  const core::VirtualField field(paper.angle_aware.target, paper.angle_aware.altitude_m);
  EXPECT_EQ(sum, static_cast<double>(field.size()));
  EXPECT_GT(top, sum / static_cast<double>(psi0.psi().size()));  // a peak, above the mean
  EXPECT_EQ(top, *std::max_element(psi0.psi().begin(), psi0.psi().end()));
}

TEST(ViewModel, AReplaysMarksComeFromEveryRow) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_marks_" + std::to_string(getpid())))
          .string();
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(kPaper, dir + "/scenario.yaml");
  std::ofstream csv(dir + "/metrics.csv");
  csv << "tick,t_s,J,J_ratio,x_1,y_1,live_1,x_2,y_2,live_2,x_3,y_3,live_3\n";
  for (int k = 0; k < 10; ++k) {  // drone 2 out at ticks 3-5, drone 3 at the last tick
    csv << k << "," << 0.05 * k << ",1,1,0,0,1,0,0," << (k >= 3 && k <= 5 ? 0 : 1) << ",0,0,"
        << (k == 9 ? 0 : 1) << "\n";
  }
  csv.close();
  // Two frames asked for: a stride of 5 keeps rows 0 and 5 and the last; the marks come from
  // every row, at the times the file holds ("0.15": ostream's 6 digits).
  const nlohmann::json run = LoadRun(dir, 2);
  EXPECT_EQ(run["frames"].size(), 3u);
  const nlohmann::json want = {{{"drone", 2}, {"kind", "lost"}, {"t", 0.15}},
                               {{"drone", 2}, {"kind", "rejoined"}, {"t", 0.3}},
                               {{"drone", 3}, {"kind", "lost"}, {"t", 0.45}}};
  EXPECT_EQ(run["marks"], want);
  std::filesystem::remove_all(dir);
}

TEST(Npy, WhatTheRunRecordWritesReadsBack) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_npy_" + std::to_string(getpid())))
          .string();
  std::filesystem::create_directories(dir);
  const core::Grid2D grid({0.0, 3.0}, {0.0, 2.0}, 1.0, 1.0);
  const std::vector<double> v = {1, 2, 3, 4.5, -6, 1e-300};
  record::WriteNpy(dir + "/a.npy", grid, v);
  std::vector<std::size_t> shape;
  EXPECT_EQ(LoadNpy(dir + "/a.npy", &shape), v);
  EXPECT_EQ(shape, (std::vector<std::size_t>{2, 3}));
  std::ofstream(dir + "/b.npy") << "not numpy";
  EXPECT_THROW(LoadNpy(dir + "/b.npy", &shape), std::runtime_error);
  EXPECT_THROW(LoadRun(dir), std::runtime_error);  // no metrics: not a run
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vantage::view
