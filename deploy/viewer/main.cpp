// vantage-view: watch a mission live in the browser, or replay a run directory.
//
//   vantage-view --domain D [--mission-id ID] [--port P]   joins the mission as an ordinary DDS
//                                                            subscriber, read-only
//   vantage-view RUN_DIR [--port P]                          replays a finished run, with a time
//   slider
//
// Serves http://127.0.0.1:P/ (--bind for another address): the page (page.html, built in: no
// file, CDN or library is fetched), /events (server-sent events, view_model.hpp), /state (the
// newest state as JSON), and in replay /run (the whole run). Live, it reads the mission (the
// scenario), metrics (J/J0), drone 1's pose (every drone's position and lockstep membership),
// importance_map (ψ) and, in the cao mission, observation (the cells each robot sees), each
// pinned to the role that may write it. Its readers are best effort and keep the last sample
// only (the map's too), so no writer ever waits for the viewer and no sample is resent for it:
// a slow or stopped viewer costs the mission nothing but the datagrams. Under --secure it uses its
// own identity ("viewer", read-only: deploy/pki/make_pki.sh).
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "common/cli.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/mission_link.hpp"
#include "common/dds/options.hpp"
#include "common/process.hpp"
#include "deploy/viewer/http_server.hpp"
#include "deploy/viewer/view_model.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::view {
extern const char* const kPageHtml;  // page.html, generated into the build (CMakeLists.txt)

namespace {

Response Json(const nlohmann::json& j) { return {200, "application/json", j.dump()}; }

void ServePage(HttpServer& server) {
  server.Route("/", [](const RequestLine&) {
    return Response{200, "text/html; charset=utf-8", kPageHtml};
  });
  server.Route("/favicon.ico", [](const RequestLine&) { return Response{404, "text/plain", ""}; });
}

int Replay(const std::string& dir, const std::string& bind, int port) {
  nlohmann::json run;
  try {
    run = LoadRun(dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-view: %s\n", e.what());
    return process::kExitBadInput;
  }
  run["mode"] = "replay";
  run["source"] = std::filesystem::absolute(dir).lexically_normal().string();
  const std::string body = run.dump();
  HttpServer server(bind, port);
  ServePage(server);
  server.Route("/run", [&](const RequestLine&) { return Response{200, "application/json", body}; });
  server.Route("/state", [&](const RequestLine&) {
    return Json(
        {{"mode", "replay"}, {"frames", run["frames"].size()}, {"mission", run["mission"]}});
  });
  server.Start();
  std::printf("vantage-view: replaying %s (%zu frames) at http://%s:%d/\n", dir.c_str(),
              run["frames"].size(), bind.c_str(), server.port());
  std::fflush(stdout);
  while (!process::StopRequested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.Stop();
  return process::kExitOk;
}

int Live(int domain, const dds::TransportOptions& transport, const std::string& bind, int port,
         const std::string& run_dir) {
  HttpServer server(bind, port);
  ViewModel model;
  std::mutex mu;  // the model, between this loop and /state
  ServePage(server);
  server.Route("/state", [&](const RequestLine&) {
    std::lock_guard<std::mutex> lock(mu);
    nlohmann::json j = model.StateEvent();
    j["mode"] = "live";
    j["mission"] = model.MissionEvent();
    return Json(j);
  });

  dds::Participant participant(domain, "vantage-view", transport);
  dds::Notifier notifier;
  // Best effort, keep-last 1, volatile: compatible with every writer's QoS, and nothing is
  // acknowledged or resent for the viewer.
  const dds::TopicQos watch{false, false, 1, {}};
  dds::Reader<msg::MissionPubSubType> mission_reader(participant, dds::topic::kMission,
                                                     dds::qos::Mission(), &notifier);
  dds::RolePin coordinator(participant, "coordinator");
  dds::RolePin simulator(participant, "simulator");
  mission_reader.PinTo(&coordinator);
  server.Start();
  std::printf("vantage-view: domain %d, mission id %s: http://%s:%d/\n", domain,
              transport.mission_id.c_str(), bind.c_str(), server.port());
  std::fflush(stdout);
  dds::DropCounter drops("viewer");
  auto dropped = [&](const std::string& topic) {
    return [&, topic](const std::string& why) { drops.Drop(topic, why); };
  };

  // The mission first (the scenario sizes everything else).
  std::optional<dds::MissionInfo> info;
  auto next_note = std::chrono::steady_clock::now();
  while (!info && !process::StopRequested()) {
    dds::DrainGated(
        mission_reader,
        [](const msg::Mission& m, std::string* why) -> std::optional<dds::MissionInfo> {
          try {
            return dds::MissionInfo{m.mission_id(),
                                    config::LoadScenarioText(m.scenario_yaml(), "mission topic")};
          } catch (const config::ScenarioError& e) {
            *why = e.what();
            return std::nullopt;
          }
        },
        dropped(dds::topic::kMission), [&](const dds::MissionInfo& m, const auto&) { info = m; });
    if (std::chrono::steady_clock::now() >= next_note) {
      server.Publish("mission", nlohmann::json{{"waiting", true}, {"domain", domain}}.dump());
      spdlog::info("waiting for the mission on domain {} (mission id {})", domain,
                   transport.mission_id);
      next_note = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    }
    notifier.WaitFor(std::chrono::milliseconds(100));
  }
  if (!info) return process::kExitStopped;
  const config::Scenario& s = info->scenario;
  const bool cao = s.mission == config::Mission::kCao;
  {
    std::lock_guard<std::mutex> lock(mu);
    model.SetMission(s, info->mission_id);
  }
  spdlog::info("mission '{}' ({}): {} drones", s.name, config::ToString(s.mission),
               cao ? s.cao.starts.size() : s.drone_count());
  dds::BoundMissionSamples(participant, s);
  const dds::Limits limits = dds::LimitsFor(s);
  dds::Reader<msg::MetricsPubSubType> metrics_reader(participant, dds::topic::kMetrics, watch,
                                                     &notifier);
  metrics_reader.PinTo(&coordinator);
  std::unique_ptr<dds::Reader<msg::PosePubSubType>> pose_reader;
  std::unique_ptr<dds::Reader<msg::ImportanceMapPubSubType>> map_reader;
  std::unique_ptr<dds::Reader<msg::ObservationPubSubType>> obs_reader;
  if (cao) {
    obs_reader = std::make_unique<dds::Reader<msg::ObservationPubSubType>>(
        participant, dds::topic::kObservation, watch, &notifier);
    obs_reader->PinTo(&simulator);
  } else {
    pose_reader = std::make_unique<dds::Reader<msg::PosePubSubType>>(
        participant, dds::topic::kPose, watch, &notifier, dds::DronePartition(1));
    pose_reader->PinTo(&simulator);
    map_reader = std::make_unique<dds::Reader<msg::ImportanceMapPubSubType>>(
        participant, dds::topic::kImportanceMap, watch, &notifier);
    map_reader->PinTo(&coordinator);
  }
  const std::string mission_json = model.MissionEvent().dump();
  server.Publish("mission", mission_json);
  std::uint64_t map_sent = 0;
  // The angle maps (Fig. 4) are written by the coordinator into the run directory at
  // output.angle_times_s; with --run-dir they are shown as they appear.
  std::filesystem::file_time_type angles_seen{};
  const std::string angles_path = run_dir.empty() ? "" : run_dir + "/angle_coverage.json";
  auto next_slow = std::chrono::steady_clock::now();
  auto next_fast = next_slow;
  while (!process::StopRequested()) {
    {
      std::lock_guard<std::mutex> lock(mu);
      dds::DrainGated(
          metrics_reader,
          [](const msg::Metrics& m, std::string* why) { return dds::FromMsg(m, why); },
          dropped(dds::topic::kMetrics),
          [&](const dds::MetricsData& m, const auto&) { model.OnMetrics(m); });
      if (pose_reader) {
        dds::DrainGated(
            *pose_reader,
            [&](const msg::Pose& m, std::string* why) { return dds::FromMsg(m, limits, why); },
            dropped(dds::topic::kPose),
            [&](const dds::PoseData& p, const auto&) { model.OnPose(p); });
      }
      if (obs_reader) {
        dds::DrainGated(
            *obs_reader,
            [&](const msg::Observation& m, std::string* why) {
              return dds::FromMsg(m, limits, why);
            },
            dropped(dds::topic::kObservation),
            [&](const dds::ObservationData& o, const auto&) { model.OnObservation(o); });
      }
      if (map_reader) {
        // Only a sample of consistent shape may claim the coordinator's role (DrainGated); the
        // model checks it against the mission's grid.
        dds::DrainGated(
            *map_reader,
            [](const msg::ImportanceMap& m, std::string* why) -> std::optional<msg::ImportanceMap> {
              if (m.nx() < 0 || m.ny() < 0 ||
                  m.psi().size() !=
                      static_cast<std::size_t>(m.nx()) * static_cast<std::size_t>(m.ny())) {
                *why = "map of " + std::to_string(m.nx()) + " x " + std::to_string(m.ny()) +
                       " cells with " + std::to_string(m.psi().size()) + " values";
                return std::nullopt;
              }
              return m;
            },
            dropped(dds::topic::kImportanceMap),
            [&](const msg::ImportanceMap& m, const auto&) {
              std::string why;
              if (!model.OnMap(m.tick(), m.t_s(), m.nx(), m.ny(), m.psi(), &why))
                drops.Drop(dds::topic::kImportanceMap, why);
            });
      }
      const auto now = std::chrono::steady_clock::now();
      // Events are made only while a page watches, at what a browser draws: the state at
      // 10 Hz, the map, the trails and the history at 2 Hz.
      const bool watched = server.stream_clients() > 0;
      if (watched && now >= next_fast) {
        server.Publish("state", model.StateEvent().dump());
        next_fast = now + std::chrono::milliseconds(100);
      }
      if (watched && now >= next_slow) {
        if (model.map_version() != map_sent) {
          server.Publish("map", model.MapEvent().dump());
          map_sent = model.map_version();
        }
        server.Publish("trails", model.TrailsEvent().dump());
        server.Publish("history", model.HistoryEvent().dump());
        server.Publish("mission", mission_json);
        std::error_code ec;
        if (!angles_path.empty()) {
          const auto t = std::filesystem::last_write_time(angles_path, ec);
          if (!ec && t != angles_seen) {
            try {
              server.Publish("angles", ReadJson(angles_path).dump());
              angles_seen = t;
            } catch (const std::exception& e) {  // written atomically, so only a real fault
              spdlog::warn("{}", e.what());
              angles_seen = t;
            }
          }
        }
        next_slow = now + std::chrono::milliseconds(500);
      }
    }
    notifier.WaitFor(std::chrono::milliseconds(50));
  }
  server.Stop();
  return process::kExitOk;
}

}  // namespace
}  // namespace vantage::view

int main(int argc, char** argv) {
  using namespace vantage;
  CLI::App app{
      "vantage-view: watch a vantage mission live in the browser (--domain D), or replay a run "
      "directory"};
  std::string run_dir, bind = "127.0.0.1";
  int port = 8080;
  int domain = 42;
  vantage::dds::TransportOptions transport;
  app.add_option("run_dir", run_dir,
                 "a finished run directory to replay (instead of joining a live mission)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--port", port, "HTTP port (0: any free one; the URL is printed)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--bind", bind, "address to serve on (127.0.0.1: this machine only)")
      ->capture_default_str();
  std::string live_dir;
  app.add_option("--run-dir", live_dir,
                 "live: the mission's run directory on this host, for what only files carry (the "
                 "angle maps, Fig. 4)");
  vantage::dds::AddDdsOptions(app, &domain, &transport, "DDS domain id of the mission to watch");
  if (const auto rc = process::ParseCommandLine(app, argc, argv)) return *rc;
  if (transport.identity.empty()) transport.identity = "viewer";
  process::SetupLogging("viewer");
  process::InstallStopHandler();
  try {
    if (!run_dir.empty()) return view::Replay(run_dir, bind, port);
    process::LeaveWithoutGoodbye();  // common/process.hpp: a clean leave can abort a peer
    process::ExitNow(view::Live(domain, transport, bind, port, live_dir));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-view: %s\n", e.what());
    return process::kExitFailure;
  }
}
