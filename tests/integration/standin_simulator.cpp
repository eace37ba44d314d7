// A stand-in for vantage-simulator in real time, written only from the contract in
// docs/realtime.md ("The simulator's place") and the IDL: plain Fast DDS, the generated types
// and yaml-cpp — none of vantage's own code. If agents and coordinator fly a mission with it in
// the simulator's place, the contract is enough for a bridge to a real flight stack.
//
//   vantage-standin --domain D --mission-id ID
//
// Exit 0 when the mission ran to its end, 2 on bad arguments, 3 when no mission or no agents came.
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "vantagePubSubTypes.h"

using namespace eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

namespace {

// The contract's QoS: reliable, transient-local, keep-last `depth`.
template <typename Q>
Q Qos(Q q, int depth) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  return q;
}

double Get(const YAML::Node& root, const char* section, const char* key, double fallback) {
  const YAML::Node n = root[section] ? root[section][key] : YAML::Node();
  return n && n.IsScalar() ? n.as<double>() : fallback;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1;
  std::string id;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--domain")) domain = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--mission-id")) id = argv[i + 1];
  }
  if (domain < 0 || id.empty()) {
    std::fprintf(stderr, "usage: vantage-standin --domain D --mission-id ID\n");
    return 2;
  }
  // Discovery on one host: UDPv4 on 127.0.0.1, 127.0.0.1 as the initial peer.
  DomainParticipantQos pq;
  pq.name("standin-simulator");
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = 64;
  pq.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  DomainParticipant* p = DomainParticipantFactory::get_instance()->create_participant(domain, pq);
  if (!p) return 3;
  TypeSupport mission_t(new vantage::msg::MissionPubSubType()),
      pose_t(new vantage::msg::PosePubSubType()), clock_type(new vantage::msg::ClockPubSubType()),
      state_t(new vantage::msg::AgentStatePubSubType()),
      cmd_t(new vantage::msg::VelocityCmdPubSubType());
  for (TypeSupport* t : {&mission_t, &pose_t, &clock_type, &state_t, &cmd_t}) t->register_type(p);
  Topic* mission_topic =
      p->create_topic("vantage/mission", mission_t.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* pose_topic = p->create_topic("vantage/pose", pose_t.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* clock_topic =
      p->create_topic("vantage/clock", clock_type.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* state_topic =
      p->create_topic("vantage/agent_state", state_t.get_type_name(), TOPIC_QOS_DEFAULT);
  Topic* cmd_topic =
      p->create_topic("vantage/velocity_cmd", cmd_t.get_type_name(), TOPIC_QOS_DEFAULT);
  auto subscriber_in = [&](const std::string& partition) {
    SubscriberQos q;
    q.partition().push_back(partition.c_str());
    return p->create_subscriber(q);
  };
  auto publisher_in = [&](const std::string& partition) {
    PublisherQos q;
    q.partition().push_back(partition.c_str());
    return p->create_publisher(q);
  };

  // 1. The mission (partition <id>): the scenario's YAML.
  DataReader* mission_reader =
      subscriber_in(id)->create_datareader(mission_topic, Qos(DATAREADER_QOS_DEFAULT, 1));
  vantage::msg::Mission mission;
  SampleInfo info;
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (mission_reader->take_next_sample(&mission, &info) != ReturnCode_t::RETCODE_OK ||
         !info.valid_data) {
    if (Clock::now() > give_up) return 3;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const YAML::Node s = YAML::Load(mission.scenario_yaml());
  std::vector<std::array<double, 2>> pos;
  for (const auto& xy : s["drones"]["start"])
    pos.push_back({xy[0].as<double>(), xy[1].as<double>()});
  const int n = static_cast<int>(pos.size());
  const double v = Get(s, "drones", "speed_limit_mps", 0.5),
               z = Get(s, "drones", "altitude_m", 1.0);
  const double rate = Get(s, "time", "rate", 1.0), physics_hz = Get(s, "time", "physics_hz", 200.0);
  const double pose_hz = Get(s, "time", "pose_hz", 50.0),
               timeout = Get(s, "time", "command_timeout_s", 0.25);
  const double duration = Get(s, "time", "duration_s", 200.0), h = 1.0 / physics_hz;
  const long last = std::lround(duration * physics_hz),
             per_pose = std::lround(physics_hz / pose_hz);
  std::printf("stand-in: mission %s, %d drones, %g s at rate %g\n", id.c_str(), n, duration, rate);

  // 2. Writers: each drone's pose in <id>.drone_N, the clock in <id>; readers of every
  //    drone's agent_state and velocity_cmd (<id>.drone_*).
  std::vector<DataWriter*> pose_writers;
  for (int i = 1; i <= n; ++i)
    pose_writers.push_back(publisher_in(id + ".drone_" + std::to_string(i))
                               ->create_datawriter(pose_topic, Qos(DATAWRITER_QOS_DEFAULT, 8)));
  DataWriter* clock_writer =
      publisher_in(id)->create_datawriter(clock_topic, Qos(DATAWRITER_QOS_DEFAULT, 1));
  Subscriber* drones = subscriber_in(id + ".drone_*");
  DataReader* state_reader = drones->create_datareader(state_topic, Qos(DATAREADER_QOS_DEFAULT, 8));
  DataReader* cmd_reader = drones->create_datareader(cmd_topic, Qos(DATAREADER_QOS_DEFAULT, 8));
  auto clock = [&](long step, int state) {
    vantage::msg::Clock c;
    c.tick(step);
    c.t_s(step * h);
    c.state(static_cast<uint8_t>(state));
    c.live_agents(static_cast<uint16_t>(n));
    clock_writer->write(&c);
  };
  auto poses = [&](long step) {
    for (int i = 0; i < n; ++i) {
      vantage::msg::Pose m;
      m.drone_id(static_cast<uint16_t>(i + 1));
      m.tick(step);
      m.x(pos[i][0]);
      m.y(pos[i][1]);
      m.z(z);
      m.member(true);
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        m.others_id().push_back(static_cast<uint16_t>(j + 1));
        m.others_x().push_back(pos[j][0]);
        m.others_y().push_back(pos[j][1]);
        m.others_member().push_back(true);
        m.others_z().push_back(z);
        m.others_heading().push_back(-1);
      }
      pose_writers[i]->write(&m);
    }
  };
  clock(0, 0);

  // 3. The start: every drone's agent has said it is ready (status 1); the first participant
  //    to speak for drone N is N's agent.
  std::map<int, eprosima::fastrtps::rtps::GuidPrefix_t> agent_of;
  auto drain_states = [&] {
    vantage::msg::AgentState st;
    while (state_reader->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || st.drone_id() < 1 || st.drone_id() > n) continue;
      if (st.status() >= 1 && !agent_of.count(st.drone_id())) {
        agent_of[st.drone_id()] = iHandle2GUID(info.publication_handle).guidPrefix;
      }
    }
  };
  const auto start_by = Clock::now() + std::chrono::seconds(30);
  while (static_cast<int>(agent_of.size()) < n) {
    if (Clock::now() > start_by) return 3;
    drain_states();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  // 4. Fly: physics at physics_hz on the wall clock (scaled by rate), the newest command of each
  //    drone's agent while it is no older than the time-out, hover otherwise; poses at pose_hz.
  std::vector<long> stamp(static_cast<std::size_t>(n), -1);
  std::vector<std::array<double, 2>> u(static_cast<std::size_t>(n), {0.0, 0.0});
  const auto t0 = Clock::now();
  long step = 0;
  long flown = 0, hovered = 0;
  poses(0);
  clock(0, 1);
  while (step < last) {
    drain_states();
    vantage::msg::VelocityCmd c;
    while (cmd_reader->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK) {
      const int d = c.drone_id();
      if (!info.valid_data || d < 1 || d > n || !std::isfinite(c.ux()) || !std::isfinite(c.uy()))
        continue;
      if (iHandle2GUID(info.publication_handle).guidPrefix != agent_of[d])
        continue;  // not its agent
      if (c.tick() > step || c.tick() < stamp[d - 1])
        continue;  // from the future, or older than held
      stamp[d - 1] = c.tick();
      u[d - 1] = {std::clamp(c.ux(), -v, v), std::clamp(c.uy(), -v, v)};
    }
    const double now_s = rate * std::chrono::duration<double>(Clock::now() - t0).count();
    while (step < last && (step + 1) * h <= now_s) {
      for (int i = 0; i < n; ++i) {
        const bool fresh = stamp[i] >= 0 && (step - stamp[i]) * h <= timeout;
        (fresh ? flown : hovered) += 1;
        if (fresh) {
          pos[i][0] += u[i][0] * h;
          pos[i][1] += u[i][1] * h;
        }
      }
      ++step;
      if (step % per_pose == 0 || step == last) {
        poses(step);
        clock(step, step == last ? 2 : 1);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  // 5. The end: the final round and the clock's "done", repeated until every reader has gone.
  const auto end_by = Clock::now() + std::chrono::seconds(10);
  auto readers_left = [&] {
    for (DataWriter* w : pose_writers) {
      PublicationMatchedStatus st;
      w->get_publication_matched_status(st);
      if (st.current_count > 0) return true;
    }
    return false;
  };
  while (readers_left() && Clock::now() < end_by) {
    poses(step);
    clock(step, 2);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::printf(
      "stand-in: the mission ran to step %ld (t = %g s): %ld drone-steps flown, %ld hovered\n",
      step, step * h, flown, hovered);
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
