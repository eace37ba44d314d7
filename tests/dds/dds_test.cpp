// Two participants in one process on a domain derived from the pid, topics named after the
// test; every wait has a deadline.
#include <arpa/inet.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "common/dds/convert.hpp"
#include "common/dds/impairment.hpp"
#include "common/dds/liveness.hpp"
#include "common/dds/mission_link.hpp"
#include "common/dds/participant.hpp"
#include "common/dds/rtps_guard.hpp"
#include "tests/loopback_participant.hpp"
#include "tests/test_domains.hpp"
#include "vantagePubSubTypes.h"

namespace vantage::dds {
namespace {

using Clock = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;

// A domain this process holds (tests/test_domains.hpp): no other test process uses it meanwhile.
int TestDomain() { return vantage::test_domains::ReservedDomainBlock(220, 1, 4); }

// A block another process holds is passed over (that process: a Python flock on the block this
// one would start at); with every block held, the block is shared; asked twice, the same block.
TEST(TestDomains, ABlockAnotherProcessHoldsIsPassedOver) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  const int first = 900, size = 10, blocks = 2;
  const int start = getpid() % blocks;
  const std::string held = dir + "/vantage-test-domains-" + std::to_string(first) + "-" +
                           std::to_string(size) + "-" + std::to_string(start) + ".lock";
  const std::string all = dir + "/vantage-test-domains-950-1-0.lock";
  const std::string cmd =
      "/usr/bin/python3 -c \"import fcntl, sys, time\n"
      "fs = [open(p, 'a') for p in sys.argv[1:]]\n"
      "[fcntl.flock(f, fcntl.LOCK_EX) for f in fs]\n"
      "print('held', flush=True)\n"
      "sys.stdin.read()\" " +
      held + " " + all;
  FILE* holder = popen(cmd.c_str(), "w");
  ASSERT_NE(holder, nullptr);
  // popen gives us its stdin only: wait until the locks are taken by trying them ourselves.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  for (;;) {
    const int fd = ::open(held.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    ::close(fd);  // (closing drops a lock we took)
    if (!free) break;
    ASSERT_LT(Clock::now(), deadline) << "the holder never took " << held;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int mine = vantage::test_domains::ReservedDomainBlock(first, size, blocks);
  EXPECT_EQ(mine, first + (1 - start) * size);
  EXPECT_EQ(vantage::test_domains::ReservedDomainBlock(first, size, blocks), mine);
  EXPECT_EQ(vantage::test_domains::ReservedDomainBlock(950, 1, 1), 950);  // all held: shared
  pclose(holder);
}

std::string TopicName() {
  return std::string("vantage_test/") +
         ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

template <typename Pred>
bool WaitUntil(Notifier& n, Pred pred, std::chrono::seconds deadline = std::chrono::seconds(10)) {
  const auto end = Clock::now() + deadline;
  while (Clock::now() < end) {
    if (pred()) return true;
    n.WaitFor(std::chrono::milliseconds(20));
  }
  return pred();
}

const Limits kLimits{3, 100, 10.0, 100, 100};

PatchData Patch(int id, std::int64_t tick, core::PsiPatch p) {
  PatchData d;
  d.drone_id = id;
  d.tick = tick;
  d.patch = std::move(p);
  return d;
}

TEST(Convert, RoundTripsEveryType) {
  std::string why;
  const PoseData pose{2,   17,    {0.25, -1.5},
                      1.0, false, {{1, {0.5, 0.25}, true, 0.75, 4}, {3, {-1.0, 0.75}, false}}};
  const auto p = FromMsg(ToMsg(pose), kLimits, &why);
  ASSERT_TRUE(p) << why;
  EXPECT_EQ(p->drone_id, 2);
  EXPECT_EQ(p->tick, 17);
  EXPECT_EQ(p->p, pose.p);
  EXPECT_FALSE(p->member);
  EXPECT_EQ(p->others, pose.others);

  AgentStateData st;
  st.drone_id = 3;
  st.tick = 5;
  st.status = AgentStatus::kRunning;
  st.p = {0.1, 0.2};
  st.diag_tick = 4;
  st.u = {0.5, -0.5};
  st.importance = 0.3;
  st.slack = -0.01;
  st.active = 9;
  st.relaxed = true;
  const auto s = FromMsg(ToMsg(st), kLimits, &why);
  ASSERT_TRUE(s) << why;
  EXPECT_EQ(s->u, st.u);
  EXPECT_EQ(s->slack, st.slack);
  EXPECT_EQ(s->active, 9u);
  EXPECT_TRUE(s->relaxed);

  PatchData patch = Patch(1, 3, {{10, 20, 13, 22}, {1, 2, 3, 4, 5, 6}});
  patch.target = core::Vec2(0.25, -0.5);
  patch.stop_tick = 9;
  const auto q = FromMsg(ToMsg(patch), kLimits, &why);
  ASSERT_TRUE(q) << why;
  EXPECT_EQ(q->patch.values, patch.patch.values);
  EXPECT_EQ(q->patch.window.ix1, 13);
  EXPECT_EQ(q->patch.view().At(12, 21), 6.0);
  ASSERT_TRUE(q->target.has_value());
  EXPECT_EQ(*q->target, core::Vec2(0.25, -0.5));
  EXPECT_EQ(q->stop_tick, 9);

  Limits grid = kLimits;
  grid.grid_nx = 4;
  grid.grid_ny = 3;
  ObservationData obs{2, 7, 40, {1.0, 2.0, 0.5}, {0, 11}, {0.25, 1.0}, 3, false};
  const auto o = FromMsg(ToMsg(obs), grid, &why);
  ASSERT_TRUE(o) << why;
  EXPECT_EQ(o->cells, obs.cells);
  EXPECT_EQ(o->heights, obs.heights);
  EXPECT_EQ(o->violations, 3);
  EXPECT_FALSE(o->member);
  obs.member = true;
  EXPECT_TRUE(FromMsg(ToMsg(obs), grid, &why)->member);
  obs.cells[1] = 12;  // 4 x 3 cells: 0..11
  EXPECT_FALSE(FromMsg(ToMsg(obs), grid, &why));
}

TEST(Convert, RejectsHostileSamplesWithAReason) {
  std::string why;
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{0, 1, {0, 0}, 1}), kLimits, &why));
  EXPECT_NE(why.find("drone_id 0"), std::string::npos);
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{4, 1, {0, 0}, 1}), kLimits, &why));
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{1, -3, {0, 0}, 1}), kLimits, &why));
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{1, 101, {0, 0}, 1}), kLimits, &why));
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{1, 1, {NAN, 0}, 1}), kLimits, &why));
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{1, 1, {0, 1e9}, 1}), kLimits, &why));
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{1, 1, {0, 0}, 1, true, {{9, {0, 0}, true}}}), kLimits,
                       &why));  // no drone 9
  EXPECT_FALSE(
      FromMsg(ToMsg(PoseData{1, 1, {0, 0}, 1, true, {{2, {NAN, 0}, true}}}), kLimits, &why));
  EXPECT_FALSE(FromMsg(ToMsg(PoseData{1, 1, {0, 0}, 1, true, {{1, {0, 0}, true}}}), kLimits,
                       &why));  // itself
  EXPECT_NE(why.find("among its own others"), std::string::npos);
  {
    msg::Pose m = ToMsg(PoseData{1, 1, {0, 0}, 1});
    m.others_id().push_back(2);  // lists of unequal length
    EXPECT_FALSE(FromMsg(m, kLimits, &why));
    EXPECT_NE(why.find("others lists"), std::string::npos);
    m.others_x().push_back(0.0);
    m.others_y().push_back(0.0);
    m.others_member().push_back(true);
    m.others_z().push_back(0.5);
    EXPECT_FALSE(FromMsg(m, kLimits, &why));  // no heading yet
    m.others_heading().push_back(-1);
    EXPECT_TRUE(FromMsg(m, kLimits, &why)) << why;
    m.others_heading()[0] = -2;  // below "no report"
    EXPECT_FALSE(FromMsg(m, kLimits, &why));
    EXPECT_NE(why.find("others_heading -2"), std::string::npos) << why;
    m.others_heading()[0] = 3;
    m.others_z()[0] = NAN;
    EXPECT_FALSE(FromMsg(m, kLimits, &why));
    EXPECT_NE(why.find("others_z"), std::string::npos) << why;
    m.others_z()[0] = 0.5;
    for (int i = 0; i < 2; ++i) {  // as many others as drones: oversized
      m.others_id().push_back(3);
      m.others_x().push_back(0.0);
      m.others_y().push_back(0.0);
      m.others_member().push_back(true);
      m.others_z().push_back(0.0);
      m.others_heading().push_back(0);
    }
    EXPECT_FALSE(FromMsg(m, kLimits, &why));
  }
  EXPECT_FALSE(FromMsg(ToMsg(CommandData{1, 1, {INFINITY, 0}}), kLimits, &why));
  EXPECT_FALSE(
      FromMsg(ToMsg(Patch(1, 1, {{95, 0, 101, 1}, std::vector<double>(6, 1.0)})), kLimits, &why));
  EXPECT_NE(why.find("outside"), std::string::npos);
  EXPECT_FALSE(FromMsg(ToMsg(Patch(1, 1, {{0, 0, 2, 2}, {1, 2, 3}})), kLimits, &why));
  EXPECT_FALSE(FromMsg(ToMsg(Patch(1, 1, {{0, 0, 1, 1}, {-1.0}})), kLimits, &why));
  PatchData far_target = Patch(1, 1, {{0, 0, 1, 1}, {1.0}});
  far_target.target = core::Vec2(NAN, 0.0);
  EXPECT_FALSE(FromMsg(ToMsg(far_target), kLimits, &why));
  TermsData terms{1, 1, {}};
  terms.terms.I = -1.0;
  EXPECT_FALSE(FromMsg(ToMsg(terms), kLimits, &why));
  AgentStateData st;
  st.drone_id = 1;
  st.tick = 3;
  st.diag_tick = 3;  // diagnostics must be of an earlier step
  EXPECT_FALSE(FromMsg(ToMsg(st), kLimits, &why));
}

TEST(Participant, LockstepTopicDeliversEverySampleInOrderToALateReader) {
  Participant a(TestDomain(), "test-writer"), b(TestDomain(), "test-reader");
  Writer<msg::PosePubSubType> w(a, TopicName(), qos::Lockstep());
  // Written before the reader exists: transient-local keeps the last 8 per drone.
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(w.Write(ToMsg(PoseData{1, k, {0.1 * k, 0.0}, 1.0})));
  Notifier n;
  Reader<msg::PosePubSubType> r(b, TopicName(), qos::Lockstep(), &n);
  std::vector<std::int64_t> ticks;
  ASSERT_TRUE(WaitUntil(n,
                        [&] {
                          for (auto& s : r.Drain()) ticks.push_back(s.msg.tick());
                          return ticks.size() >= 5;
                        }))
      << "got " << ticks.size();
  EXPECT_EQ(ticks, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
}

std::set<std::string> DataSharingSegments() {
  std::set<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("fast_datasharing", 0) == 0) out.insert(name);
  }
  return out;
}

// Fast DDS turns data-sharing on by itself for bounded plain types (the clock) even with the
// SHM transport removed, and a peer SIGKILLed inside a segment's mutex aborts the others
// ("owner died"). vantage keeps it off: no segment appears while a plain type flows.
TEST(Participant, NoDataSharingSegmentForAPlainType) {
  const std::set<std::string> before = DataSharingSegments();
  Participant a(TestDomain(), "test-writer"), b(TestDomain(), "test-reader");
  Notifier n;
  Reader<msg::ClockPubSubType> r(b, TopicName(), qos::Clock(), &n);
  Writer<msg::ClockPubSubType> w(a, TopicName(), qos::Clock());
  ASSERT_TRUE(WaitUntil(n, [&] { return w.matched() > 0 && r.matched() > 0; }));
  ASSERT_TRUE(w.Write(ToMsg(ClockData{3, 0.15, RunState::kRunning, 2})));
  ASSERT_TRUE(WaitUntil(n, [&] { return !r.Drain().empty(); }));
  std::vector<std::string> created;
  for (const auto& name : DataSharingSegments())
    if (!before.count(name)) created.push_back(name);
  EXPECT_TRUE(created.empty()) << created.size() << " new segment(s), e.g. /dev/shm/"
                               << created.front();
  EXPECT_EQ(detail::WriterQos(qos::Clock(), 0).data_sharing().kind(), eprosima::fastdds::dds::OFF);
  EXPECT_EQ(detail::ReaderQos(qos::Clock(), 0).data_sharing().kind(), eprosima::fastdds::dds::OFF);
}

// Two missions on one domain: the mission id prefixes every partition, so a reader of mission
// "b" never sees mission "a"'s samples, while a reader of "a" does, with the writer's drone.
TEST(Participant, TwoMissionsOnOneDomainNeverMix) {
  TransportOptions ta, tb;
  ta.mission_id = "a";
  tb.mission_id = "b";
  Participant pa(TestDomain(), "mission-a", ta), pa2(TestDomain(), "mission-a-reader", ta),
      pb(TestDomain(), "mission-b", tb);
  Notifier n;
  Reader<msg::AgentStatePubSubType> same(pa2, TopicName(), qos::AgentState(), &n, kAllDrones);
  Reader<msg::AgentStatePubSubType> other(pb, TopicName(), qos::AgentState(), &n, kAllDrones);
  Writer<msg::AgentStatePubSubType> w(pa, TopicName(), qos::AgentState(), DronePartition(2));
  ASSERT_TRUE(WaitUntil(n, [&] { return w.matched() > 0; }));
  AgentStateData st;
  st.drone_id = 2;
  st.tick = 1;
  ASSERT_TRUE(w.Write(ToMsg(st)));
  std::vector<Reader<msg::AgentStatePubSubType>::Sample> got;
  ASSERT_TRUE(WaitUntil(n, [&] {
    for (auto& s : same.Drain()) got.push_back(s);
    return !got.empty();
  }));
  EXPECT_EQ(got[0].writer_drone, 2);
  EXPECT_EQ(pa.PartitionName(DronePartition(2)), "a.drone_2");
  EXPECT_EQ(pa.PartitionName(""), "a");
  EXPECT_EQ(w.matched(), 1);                                    // only mission a's reader
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // nothing is to come: a short look
  EXPECT_TRUE(other.Drain().empty());
  EXPECT_EQ(other.matched(), 0);
  // Nor do they discover each other (rtps_guard.hpp: a guard refuses the announcements of other
  // missions), while a participant that says no mission (a ROS 2 tool, say) sees and is seen by
  // both.
  Participant plain(TestDomain(), "no-mission");
  ASSERT_TRUE(WaitUntil(n, [&] {
    return pa.SeesParticipantNamed("mission-a-reader") && pa.SeesParticipantNamed("no-mission") &&
           pb.SeesParticipantNamed("no-mission") && plain.SeesParticipantNamed("mission-a") &&
           plain.SeesParticipantNamed("mission-b");
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(600));  // a few announcements more
  EXPECT_FALSE(pa.SeesParticipantNamed("mission-b"));
  EXPECT_FALSE(pa2.SeesParticipantNamed("mission-b"));
  EXPECT_FALSE(pb.SeesParticipantNamed("mission-a"));
  EXPECT_FALSE(pb.SeesParticipantNamed("mission-a-reader"));
  EXPECT_NE(CheckMissionId("a.b"), "");
  EXPECT_NE(CheckMissionId("a*"), "");
  EXPECT_NE(CheckMissionId(""), "");
  EXPECT_EQ(CheckMissionId("paper-0f3a_2"), "");
}

// Another program (any user may) holding all 64 discovery ports peers probe on the domain: Fast
// DDS moves the participant's port past them, where no peer looks, and the mission would wait
// for a coordinator that cannot find it. The participant names the port it bound, the range and
// the held ports at start, and WaitForMission's time-out says so instead of "is the coordinator
// running?". With the ports free the note is empty.
TEST(Participant, DiscoveryPortsHeldByAnotherProgramAreNamed) {
  const int domain = TestDomain();
  const int first = 7400 + 250 * domain + 10;  // RTPS's well-known ports, participant id 0
  std::vector<int> held;
  for (int k = 0; k < kProbedParticipantIds; ++k) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(first + 2 * k));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0) << first + 2 * k;
    held.push_back(fd);
  }
  std::ostringstream log;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log);
  spdlog::default_logger()->sinks().push_back(sink);
  {
    Participant hidden(domain, "hidden");
    const std::string& note = hidden.unreachable_note();
    EXPECT_NE(note.find("receives discovery on UDP port " +
                        std::to_string(first + 2 * kProbedParticipantIds)),
              std::string::npos)
        << note;
    EXPECT_NE(note.find(std::to_string(first) + ".." + std::to_string(first + 126)),
              std::string::npos)
        << note;
    EXPECT_FALSE(WaitForMission(hidden, std::chrono::milliseconds(300), "test", domain));
  }
  spdlog::default_logger()->sinks().pop_back();
  for (int fd : held) ::close(fd);
  EXPECT_NE(log.str().find("no mission received within 0.3 s on domain " + std::to_string(domain) +
                           ": this process receives discovery on UDP port"),
            std::string::npos)
      << log.str();
  Participant visible(domain, "visible");
  EXPECT_EQ(visible.unreachable_note(), "");
}

// An agent's watch for a second flyer of its drone: in its first second a running state of the
// drone from another participant stops it (a twin started at the same moment); after that the
// agent has flown and the others took it for the drone's role, so such a state (one forged
// "running" state made agent 2 quit before) is ignored, once logged per participant. Done
// states, other drones' and the agent's own never count.
// The writers have no liveliness lease: two participants of one process, made together, whose
// automatic liveliness assertions fire at once, can deadlock Fast DDS 2.9.1 (each WLP event
// thread holds its participant's mutex and delivers intraprocess to the other's WLP listener;
// seen here once in five runs, the ABBA of Fast-DDS PR #3115), and the watch needs none.
TEST(Participant, ASecondFlyerStopsAnAgentOnlyInItsFirstSecond) {
  Participant agent(TestDomain(), "agent-2"), other(TestDomain(), "other");
  Notifier n;
  TopicQos q = qos::AgentState();
  q.liveliness_lease = std::chrono::milliseconds(0);
  Reader<msg::AgentStatePubSubType> reader(agent, TopicName(), q, &n, DronePartition(2));
  Writer<msg::AgentStatePubSubType> own(agent, TopicName(), q, DronePartition(2));
  Writer<msg::AgentStatePubSubType> forger(other, TopicName(), q, DronePartition(2));
  ASSERT_TRUE(WaitUntil(n, [&] { return own.matched() > 0 && forger.matched() > 0; }));
  const auto now = std::chrono::steady_clock::now();
  SecondFlyerWatch flown(2, std::chrono::seconds(1), now - std::chrono::seconds(2)),
      starting(2, std::chrono::seconds(1), now);
  auto state = [](int drone, std::int64_t tick, AgentStatus status) {
    AgentStateData st;
    st.drone_id = drone;
    st.tick = tick;
    st.status = status;
    return ToMsg(st);
  };
  own.Write(state(2, 7, AgentStatus::kRunning));
  forger.Write(state(2, 7, AgentStatus::kDone));
  forger.Write(state(3, 7, AgentStatus::kRunning));
  forger.Write(state(2, 8, AgentStatus::kRunning));  // the forgery
  // Read by the watch of an agent that has flown: ignored, its writer named once.
  ASSERT_TRUE(WaitUntil(n, [&] {
    EXPECT_FALSE(flown.Stop(reader, own.handle(), kLimits, now));
    return !flown.ignored().empty();
  }));
  EXPECT_EQ(flown.ignored().size(), 1u);
  // In an agent's first second the same state stops it; the others do not.
  own.Write(state(2, 1, AgentStatus::kRunning));
  forger.Write(state(2, 1, AgentStatus::kDone));
  forger.Write(state(3, 1, AgentStatus::kRunning));
  bool stopped = false;
  WaitUntil(
      n, [&] { return stopped = starting.Stop(reader, own.handle(), kLimits, now); },
      std::chrono::seconds(1));
  EXPECT_FALSE(stopped);
  forger.Write(state(2, 2, AgentStatus::kRunning));
  EXPECT_TRUE(WaitUntil(n, [&] { return starting.Stop(reader, own.handle(), kLimits, now); }));
}

TEST(Participant, LargePatchArrivesIntact) {
  Participant a(TestDomain(), "test-writer"), b(TestDomain(), "test-reader");
  Notifier n;
  Reader<msg::ImportancePatchPubSubType> r(b, TopicName(), qos::Lockstep(), &n);
  Writer<msg::ImportancePatchPubSubType> w(a, TopicName(), qos::Lockstep());
  ASSERT_TRUE(WaitUntil(n, [&] { return w.matched() > 0 && r.matched() > 0; }));
  PatchData patch = Patch(2, 7, {{0, 0, 100, 100}, std::vector<double>(10000)});
  for (int i = 0; i < 10000; ++i) patch.patch.values[i] = std::sqrt(i);
  ASSERT_TRUE(w.Write(ToMsg(patch)));
  std::optional<PatchData> got;
  ASSERT_TRUE(WaitUntil(n, [&] {
    for (auto& s : r.Drain()) {
      std::string why;
      got = FromMsg(s.msg, kLimits, &why);
    }
    return got.has_value();
  }));
  EXPECT_EQ(got->patch.values, patch.patch.values);
}

// A reader of a bounded type refuses a larger sample inside Fast DDS (a peer sending 35 MB
// poses grew an agent from 19 MB to 505 MB), and the samples after it still arrive.
TEST(Participant, ABoundedReaderRefusesALargerSampleAndTakesTheNext) {
  Participant a(TestDomain(), "test-writer"), b(TestDomain(), "test-reader");
  b.BoundSamples(msg::PosePubSubType().getName(), 4096);
  Notifier n;
  Reader<msg::PosePubSubType> r(b, TopicName(), qos::Lockstep(), &n);
  Writer<msg::PosePubSubType> w(a, TopicName(), qos::Lockstep());
  ASSERT_TRUE(WaitUntil(n, [&] { return w.matched() > 0 && r.matched() > 0; }));
  PoseData huge{1, 5, {0.0, 0.0}, 0.0, true, {}};
  huge.others.assign(100000, PoseData::Other{2, {0.5, 0.5}, true});  // ~3.5 MB
  ASSERT_TRUE(w.Write(ToMsg(huge)));
  const PoseData fine{1, 6, {0.25, 0.0}, 0.0, true, {{2, {0.5, 0.5}, true}}};
  ASSERT_TRUE(w.Write(ToMsg(fine)));
  std::vector<std::int64_t> ticks;
  ASSERT_TRUE(WaitUntil(n, [&] {
    for (auto& s : r.Drain()) ticks.push_back(s.msg.tick());
    return !ticks.empty();
  }));
  std::this_thread::sleep_for(
      std::chrono::milliseconds(300));  // anything else would be here by now
  for (auto& s : r.Drain()) ticks.push_back(s.msg.tick());
  EXPECT_EQ(ticks, std::vector<std::int64_t>{6});
}

// The bounds of a mission hold its largest real samples (serialized here by the generated
// code) without being loose by more than the fixed margin.
TEST(Participant, MissionSampleBoundsHoldTheLargestRealSamples) {
  auto size_of = [](auto pubsub, auto msg) {
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(64u << 20));
    EXPECT_TRUE(pubsub.serialize(&msg, &payload));
    return payload.length;
  };
  const config::Scenario paper = config::LoadScenarioFile(
      std::string(VANTAGE_SOURCE_DIR) + "/deploy/scenarios/angle_aware_scale32.yaml");
  const SampleSizes b = MissionSampleSizes(paper);
  const int n = paper.drone_count();
  PoseData pose{1, 1 << 30, {1.0, 1.0}, 1.0, true, {}};
  for (int i = 2; i <= n; ++i) pose.others.push_back({i, {1.0, 1.0}, true, 1.0, 1 << 30});
  const std::uint32_t pose_bytes = size_of(msg::PosePubSubType(), ToMsg(pose));
  EXPECT_LE(pose_bytes, b.pose);
  EXPECT_LE(b.pose, pose_bytes + 35 * 2 + 256);
  const core::Grid2D grid = core::MakeFieldGrid(paper.angle_aware);
  const PatchData patch =
      Patch(1, 1,
            {{0, 0, grid.nx(), grid.ny()},
             std::vector<double>(static_cast<std::size_t>(grid.nx()) * grid.ny(), 1.0)});
  const std::uint32_t patch_bytes = size_of(msg::ImportancePatchPubSubType(), ToMsg(patch));
  EXPECT_LE(patch_bytes, b.patch);
  EXPECT_LE(b.patch, patch_bytes + 256);
  const config::Scenario cao = config::LoadScenarioFile(std::string(VANTAGE_SOURCE_DIR) +
                                                        "/deploy/scenarios/cao_iv4_m20.yaml");
  const SampleSizes c = MissionSampleSizes(cao, 10000);
  ObservationData o;
  o.drone_id = 1;
  o.cells.resize(10000);
  o.heights.assign(10000, 1.0);
  const std::uint32_t obs_bytes = size_of(msg::ObservationPubSubType(), ToMsg(o));
  EXPECT_LE(obs_bytes, c.observation);
  EXPECT_LE(c.observation, obs_bytes + 256);
}

// network.latency_ms / jitter_ms: each sample on a chosen topic is held latency + U(0, jitter).
TEST(Impairment, DelaysAreDrawnWithinLatencyPlusJitterOnChosenTopicsOnly) {
  SetImpairment(0.0, 3, {"pose"}, "test");
  SetDelay(20.0, 10.0);
  double sum_ms = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double ms = DelayOnReceipt("vantage/pose").count() / 1000.0;
    ASSERT_GE(ms, 20.0);
    ASSERT_LE(ms, 30.0);
    sum_ms += ms;
  }
  EXPECT_NEAR(sum_ms / 2000, 25.0,
              0.3);  // uniform jitter: mean latency + jitter / 2 (σ of the mean 0.065)
  EXPECT_EQ(DelayOnReceipt("vantage/clock").count(), 0);
  SetDelay(0.0, 0.0);
  EXPECT_EQ(DelayOnReceipt("vantage/pose").count(), 0);
  SetImpairment(0.0, 1, {}, "test");
}

// On a real reader: nothing comes out before the latency, everything comes out (the wake-up
// notifies without a poll), in the order of the drawn delays, which jitter wider than the gap
// between writes makes differ from the order written.
TEST(Impairment, ADelayedReaderHoldsReordersAndWakes) {
  Participant a(TestDomain(), "test-writer"), b(TestDomain(), "test-reader");
  Notifier n;
  Reader<msg::ClockPubSubType> r(b, TopicName(), qos::Lockstep(), &n);
  Writer<msg::ClockPubSubType> w(a, TopicName(), qos::Lockstep());
  ASSERT_TRUE(WaitUntil(n, [&] { return w.matched() > 0 && r.matched() > 0; }));
  SetImpairment(0.0, 5, {}, "test");
  SetDelay(30.0, 30.0);
  const auto written = Clock::now();
  for (int i = 0; i < 20; ++i)
    ASSERT_TRUE(w.Write(ToMsg(ClockData{i, 0.0, RunState::kRunning, 0})));
  std::vector<std::int64_t> ticks;
  std::vector<Clock::time_point> dues;
  while (ticks.size() < 20 && Clock::now() - written < std::chrono::seconds(5)) {
    n.WaitFor(
        std::chrono::milliseconds(500));  // longer than any delay: only the wake-up ends it early
    for (auto& s : r.Drain()) {
      EXPECT_GE(Clock::now() - s.received, std::chrono::milliseconds(30));
      ticks.push_back(s.msg.tick());
      dues.push_back(s.due);
    }
  }
  SetDelay(0.0, 0.0);
  SetImpairment(0.0, 1, {}, "test");
  ASSERT_EQ(ticks.size(), 20u);
  EXPECT_LT(Clock::now() - written,
            std::chrono::milliseconds(1500));  // woken, not polled at 500 ms
  EXPECT_TRUE(std::is_sorted(dues.begin(), dues.end()));
  EXPECT_FALSE(std::is_sorted(ticks.begin(), ticks.end()));  // 1 chance in 20! to be in order
  std::sort(ticks.begin(), ticks.end());
  for (int i = 0; i < 20; ++i) EXPECT_EQ(ticks[i], i);
}

TEST(Participant, LivelinessLostWhenTheWriterGoesAway) {
  Participant b(TestDomain(), "test-reader");
  Notifier n;
  Reader<msg::AgentStatePubSubType> r(b, TopicName(), qos::AgentState(), &n);
  {
    Participant a(TestDomain(), "test-writer");
    Writer<msg::AgentStatePubSubType> w(a, TopicName(), qos::AgentState());
    AgentStateData st;
    st.drone_id = 1;
    ASSERT_TRUE(WaitUntil(n, [&] { return r.matched() > 0; }));
    w.Write(ToMsg(st));
    ASSERT_TRUE(WaitUntil(n, [&] { return !r.Drain().empty(); }));
  }
  bool lost = false;
  ASSERT_TRUE(WaitUntil(n, [&] {
    for (const auto& e : r.DrainLiveliness()) lost = lost || !e.alive;
    return lost || r.matched() == 0;
  }));
}

// A sample that arrived before its writer went away (an agent's last state, then its exit) is
// still credited to the writer's drone partition: the partition outlives the writer.
TEST(Participant, ASampleKeepsItsWritersPartitionAfterTheWriterIsGone) {
  Participant b(TestDomain(), "test-reader");
  Notifier n;
  Reader<msg::AgentStatePubSubType> r(b, TopicName(), qos::AgentState(), &n, kAllDrones);
  {
    Participant a(TestDomain(), "test-writer");
    Writer<msg::AgentStatePubSubType> w(a, TopicName(), qos::AgentState(), DronePartition(2));
    ASSERT_TRUE(WaitUntil(n, [&] { return w.matched() > 0 && r.matched() > 0; }));
    AgentStateData st;
    st.drone_id = 2;
    st.tick = 7;
    ASSERT_TRUE(w.Write(ToMsg(st)));
    ASSERT_TRUE(w.WaitForAcks(std::chrono::milliseconds(3000)));  // in r's mailbox, not drained
  }
  ASSERT_TRUE(WaitUntil(n, [&] { return r.matched() == 0; }));  // the writer is gone
  const auto samples = r.Drain();
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].msg.tick(), 7);
  EXPECT_EQ(samples[0].writer_drone, 2);
}

// The tracker's rules, on plain handles: a drone is live while one of its writers is; a new
// writer for a lost drone (a restarted agent) brings it back; a finished writer's exit is no loss.
TEST(Liveness, LossRejoinFalseLossAndCleanExit) {
  struct Event {
    int publication;
    bool alive;
  };
  BasicLivenessTracker<int> t(3);
  EXPECT_EQ(t.live_count(), 3);  // before anything is seen every agent counts as live
  EXPECT_FALSE(t.Saw(1, 101));
  EXPECT_FALSE(t.Saw(2, 102));
  EXPECT_FALSE(t.Saw(3, 103));
  EXPECT_EQ(t.Apply(std::vector<Event>{{102, false}}), std::vector<int>{2});  // agent 2 killed
  EXPECT_FALSE(t.live(2));
  EXPECT_EQ(t.live_count(), 2);
  EXPECT_TRUE(t.Apply(std::vector<Event>{{102, false}}).empty());  // reported once
  EXPECT_TRUE(t.Saw(2, 202));                                      // restarted: a new writer
  EXPECT_TRUE(t.live(2));
  EXPECT_FALSE(t.Saw(2, 202));
  EXPECT_TRUE(t.Apply(std::vector<Event>{{102, false}}).empty());  // the old writer's late news
  EXPECT_TRUE(t.live(2));
  EXPECT_EQ(t.Apply(std::vector<Event>{{101, false}}), std::vector<int>{1});
  EXPECT_TRUE(t.Apply(std::vector<Event>{{101, true}}).empty());  // a false loss: it came back
  EXPECT_TRUE(t.live(1));
  EXPECT_FALSE(t.Saw(3, 103, /*done=*/true));
  EXPECT_TRUE(t.Apply(std::vector<Event>{{103, false}}).empty());  // finished, then exited
  EXPECT_TRUE(t.live(3));
  EXPECT_TRUE(t.Apply(std::vector<Event>{{999, false}}).empty());  // unknown writer: ignored
}

// A lapse is a loss once the writer has been silent the quiet, while this process listens; the
// time this process itself was stopped (a call of Apply long after the last) is no silence of
// theirs. Hand-timed: quiet 4 s, turns every 100 ms, one pause of 12 s.
TEST(Liveness, ThisProcesssOwnPauseIsNoSilenceOfTheAgents) {
  struct Event {
    int publication;
    bool alive;
  };
  using std::chrono::milliseconds;
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  const std::vector<Event> none;
  for (const bool paused : {false, true}) {
    SCOPED_TRACE(paused ? "stopped 12 s" : "listening");
    BasicLivenessTracker<int> t(2, milliseconds(4000));
    t.Saw(1, 101, false, t0);
    t.Saw(2, 102, false, t0);
    auto now = t0;
    if (paused) {
      EXPECT_TRUE(t.Apply(none, now).empty());
      now += milliseconds(12000);  // SIGSTOP ... SIGCONT: every lease lapsed meanwhile
      EXPECT_TRUE(t.Apply(std::vector<Event>{{101, false}, {102, false}}, now).empty());
      EXPECT_TRUE(t.live(1, now) && t.live(2, now));
    } else {
      EXPECT_TRUE(t.Apply(std::vector<Event>{{101, false}, {102, false}}, now).empty());
    }
    // From here on 100 ms turns: agent 2 is lost 4 s after it was last heard, counting only the
    // time this process listened (t0 while listening; the wake-up when paused).
    const auto heard2 = paused ? t0 + milliseconds(12000) : t0;
    std::vector<int> lost;
    auto lost_at = now;
    for (int turn = 1; turn <= 60 && lost.empty(); ++turn) {
      now += milliseconds(100);
      t.Saw(1, 101, false, now);  // agent 1 keeps speaking
      lost = t.Apply(none, now);
      lost_at = now;
    }
    EXPECT_EQ(lost, std::vector<int>{2});
    EXPECT_EQ(lost_at, heard2 + milliseconds(4000));
    EXPECT_TRUE(t.live(1, now));
  }
}

// Only a live agent's participant speaks for its drone, also once the agent said it is done.
TEST(Liveness, OnlyTheAgentsParticipantSpeaksForItsDrone) {
  struct Event {
    int publication;
    bool alive;
  };
  auto same = [](int a, int b) { return a / 100 == b / 100; };  // "participant" = hundreds
  BasicLivenessTracker<int> t(2);
  EXPECT_TRUE(t.SpeaksFor(1, 901, same));  // nothing seen yet: nothing to pin to
  t.Saw(1, 101);
  EXPECT_TRUE(t.SpeaksFor(1, 102, same));   // another writer of agent 1's participant
  EXPECT_FALSE(t.SpeaksFor(1, 901, same));  // a rogue
  EXPECT_TRUE(t.SpeaksFor(2, 901, same));   // drone 2 not seen yet
  t.Apply(std::vector<Event>{{101, false}});
  EXPECT_TRUE(t.SpeaksFor(1, 201, same));  // agent 1 lapsed: a restarted agent may take over
  t.Saw(2, 202, /*done=*/true);
  EXPECT_TRUE(t.SpeaksFor(2, 202, same));
  EXPECT_FALSE(
      t.SpeaksFor(2, 301, same));  // done, still its: a forged state for the last tick is refused
}

// A role is pinned to the first participant heard from, refused to others while it is alive,
// and handed on once it is gone (a restarted simulator) — but never to one that spoke in the
// role while the holder was still speaking (a flooding rogue waiting for the holder to die).
TEST(Liveness, ARolePinRefusesOthersWhileItsParticipantLives) {
  using Pin = BasicRolePin<int>;
  auto same = [](int a, int b) { return a / 100 == b / 100; };
  std::set<int> alive = {1, 2, 3, 4};
  auto is_alive = [&](int h) { return alive.count(h / 100) > 0; };
  Pin pin;
  EXPECT_EQ(pin.Check(101, same, is_alive), Pin::Verdict::kPinned);
  EXPECT_EQ(pin.Check(102, same, is_alive), Pin::Verdict::kSame);  // its other writer
  EXPECT_EQ(pin.Check(201, same, is_alive), Pin::Verdict::kRefused);
  EXPECT_EQ(pin.Check(101, same, is_alive),
            Pin::Verdict::kSame);  // the holder spoke after 2: 2 is an impostor
  EXPECT_EQ(pin.impostors(), 1u);
  alive.erase(1);  // the simulator was killed: its lease lapsed
  EXPECT_EQ(pin.Check(201, same, is_alive),
            Pin::Verdict::kImpostor);  // the impostor never takes it
  EXPECT_EQ(pin.Check(301, same, is_alive),
            Pin::Verdict::kRepinned);  // the restarted simulator does
  EXPECT_EQ(pin.Check(101, same, is_alive),
            Pin::Verdict::kRefused);  // nothing comes back from the dead
  EXPECT_EQ(*pin.pinned(), 301);
  // A restarted process heard before its predecessor's lease lapsed is refused, but not marked:
  // the predecessor says nothing after it.
  EXPECT_EQ(pin.Check(401, same, is_alive), Pin::Verdict::kRefused);
  alive.erase(3);
  EXPECT_EQ(pin.Check(401, same, is_alive), Pin::Verdict::kRepinned);
}

// The process's roles share one book of impostors: a forger caught beside the simulator is not
// taken for the coordinator when the coordinator dies, though it never spoke as the coordinator
// while the coordinator lived (fault campaign seed 5022). A pin with a book of its own, as before,
// hands the coordinator's role to it: the case the shared book exists for.
TEST(Liveness, ARogueCaughtInOneRoleTakesNoOther) {
  using Pin = BasicRolePin<int>;
  using Book = BasicImpostorBook<int>;
  auto same = [](int a, int b) { return a / 100 == b / 100; };
  std::set<int> alive = {1, 2, 9};  // 1: the simulator, 2: the coordinator, 9: the forger
  auto is_alive = [&](int h) { return alive.count(h / 100) > 0; };
  for (const bool shared : {true, false}) {
    SCOPED_TRACE(shared ? "one book" : "a book per role");
    auto book = std::make_shared<Book>();
    Pin simulator(std::chrono::milliseconds(0), book);
    Pin coordinator(std::chrono::milliseconds(0), shared ? book : nullptr);
    EXPECT_EQ(simulator.Check(101, same, is_alive), Pin::Verdict::kPinned);
    EXPECT_EQ(coordinator.Check(201, same, is_alive), Pin::Verdict::kPinned);
    EXPECT_EQ(simulator.Check(901, same, is_alive), Pin::Verdict::kRefused);  // a forged pose
    EXPECT_EQ(simulator.Check(101, same, is_alive), Pin::Verdict::kSame);     // caught
    EXPECT_EQ(simulator.impostors(), 1u);
    EXPECT_EQ(coordinator.impostors(), 0u);
    alive.erase(2);  // the coordinator is killed; the forger's patch comes first
    EXPECT_EQ(coordinator.Check(902, same, is_alive),
              shared ? Pin::Verdict::kImpostor : Pin::Verdict::kRepinned);
    if (shared) {
      EXPECT_EQ(coordinator.Check(301, same, is_alive),
                Pin::Verdict::kRepinned);  // the restarted coordinator
      EXPECT_EQ(*coordinator.pinned(), 301);
      EXPECT_EQ(book->size(), 1u);
    }
    alive.insert(2);
  }
}

// A resumed process expects the holder its log names: a peer that speaks first after the
// restart is refused, and an impostor once the holder speaks (fault campaign seed 6008: a
// restarted coordinator took a forger of poses for the simulator, and then the simulator for
// an impostor). If the expected holder is gone, the role is handed on after the quiet.
TEST(Liveness, AResumedRolePinExpectsTheHolderItsLogNames) {
  using Pin = BasicRolePin<int>;
  using T = Pin::Time;
  const T t0{};
  auto same = [](int a, int b) { return a / 100 == b / 100; };
  std::set<int> alive = {1, 9};
  auto is_alive = [&](int h) { return alive.count(h / 100) > 0; };
  Pin pin(std::chrono::milliseconds(2000));
  pin.Expect(101, t0);
  EXPECT_EQ(pin.Check(901, same, is_alive, t0), Pin::Verdict::kRefused);  // the forger speaks first
  EXPECT_EQ(pin.Check(102, same, is_alive, t0), Pin::Verdict::kSame);     // the simulator
  EXPECT_EQ(pin.Check(901, same, is_alive, t0), Pin::Verdict::kImpostor);
  Pin gone(std::chrono::milliseconds(2000));
  gone.Expect(301, t0);  // the simulator of the log was killed as well: not alive, not heard
  EXPECT_EQ(gone.Check(401, same, is_alive, t0 + std::chrono::milliseconds(100)),
            Pin::Verdict::kRefused);
  EXPECT_EQ(gone.Check(401, same, is_alive, t0 + std::chrono::milliseconds(2100)),
            Pin::Verdict::kRepinned);
}

// A participant caught writing drone 1's state beside agent 1 (refused, then agent 1 spoke)
// speaks for no drone once agent 1 is gone, and is in the process's book for every role; a
// restarted agent, which speaks only after its predecessor fell silent, takes the drone (fault
// campaign seed 6051: a forger of drone 1's state took drone 1 when agent 1 was killed, and the
// lockstep waited for its commands).
TEST(Liveness, AForgerOfAnAgentsStateNeverTakesItsDrone) {
  struct Event {
    int publication;
    bool alive;
  };
  using T = BasicLivenessTracker<int>::Time;
  const T t0{};
  auto same = [](int a, int b) { return a / 100 == b / 100; };
  auto book = std::make_shared<BasicImpostorBook<int>>();
  BasicLivenessTracker<int> t(2, std::chrono::milliseconds(2000), same, book);
  t.Saw(1, 101, false, t0);
  EXPECT_FALSE(t.SpeaksFor(1, 901, same, t0));  // the forger, refused: a suspect
  EXPECT_FALSE(t.SpeaksFor(1, 902, same, t0));  // its command writer: the same participant
  t.Saw(1, 101, false, t0 + std::chrono::milliseconds(50));  // agent 1 spoke after it: an impostor
  EXPECT_EQ(book->size(), 1u);
  EXPECT_FALSE(t.SpeaksFor(2, 903, same, t0));                              // for no drone
  t.Apply(std::vector<Event>{{101, false}}, t0 + std::chrono::seconds(1));  // agent 1 killed
  const T later = t0 + std::chrono::seconds(5);
  EXPECT_FALSE(t.SpeaksFor(1, 901, same, later));
  EXPECT_TRUE(t.SpeaksFor(1, 201, same, later));  // the restarted agent
  t.Saw(1, 201, false, later);
  EXPECT_TRUE(t.live(1, later));
  EXPECT_EQ(book->size(), 1u);
  // Without the agent speaking after it, a refused writer is only a suspect: a successor.
  BasicLivenessTracker<int> u(1, std::chrono::milliseconds(0), same);
  u.Saw(1, 101, false, t0);
  EXPECT_FALSE(u.SpeaksFor(1, 301, same, t0));
  u.Apply(std::vector<Event>{{101, false}}, t0);
  EXPECT_TRUE(u.SpeaksFor(1, 301, same, t0 + std::chrono::seconds(1)));
}

// A holder gone from discovery but heard within `quiet` keeps the role (a false loss under
// load), and so does an agent whose writer lapsed but that still speaks.
TEST(Liveness, AFalseLossHandsNothingOver) {
  using Pin = BasicRolePin<int>;
  using T = Pin::Time;
  const T t0{};
  auto same = [](int a, int b) { return a / 100 == b / 100; };
  bool holder_alive = true;
  auto is_alive = [&](int h) { return h / 100 != 1 || holder_alive; };
  Pin pin(std::chrono::milliseconds(2000));
  EXPECT_EQ(pin.Check(101, same, is_alive, t0), Pin::Verdict::kPinned);
  holder_alive = false;  // its lease lapsed, falsely
  EXPECT_EQ(pin.Check(201, same, is_alive, t0 + std::chrono::milliseconds(500)),
            Pin::Verdict::kRefused);
  EXPECT_EQ(pin.Check(101, same, is_alive, t0 + std::chrono::milliseconds(600)),
            Pin::Verdict::kSame);
  EXPECT_EQ(pin.Check(301, same, is_alive, t0 + std::chrono::milliseconds(2500)),
            Pin::Verdict::kRefused);
  EXPECT_EQ(pin.Check(301, same, is_alive, t0 + std::chrono::milliseconds(2700)),
            Pin::Verdict::kRepinned);

  struct Event {
    int publication;
    bool alive;
  };
  BasicLivenessTracker<int> t(1, std::chrono::milliseconds(2000));
  t.Saw(1, 101, false, t0);
  t.Apply(std::vector<Event>{{101, false}});  // lapsed, falsely
  EXPECT_FALSE(t.SpeaksFor(1, 901, same, t0 + std::chrono::milliseconds(1000)));
  EXPECT_TRUE(
      t.SpeaksFor(1, 901, same, t0 + std::chrono::milliseconds(2500)));  // silent since: gone
}

// A lapse alone loses no drone: the writer heard within `quiet` holds it (a false lapse under
// load, while the lockstep waits for someone else and the agent repeats itself every repair
// period); silent for `quiet` as well, it is lost — reported once, by the next Apply, events
// or not.
TEST(Liveness, ALapsedWriterHeardWithinTheQuietStaysLive) {
  struct Event {
    int publication;
    bool alive;
  };
  using T = BasicLivenessTracker<int>::Time;
  const T t0{};
  auto at = [&](int ms) { return t0 + std::chrono::milliseconds(ms); };
  BasicLivenessTracker<int> t(2, std::chrono::milliseconds(2000));
  t.Saw(1, 101, false, at(0));
  t.Saw(2, 202, false, at(0));
  EXPECT_TRUE(t.Apply(std::vector<Event>{{101, false}}, at(1000)).empty());  // lapsed, falsely
  EXPECT_TRUE(t.live(1, at(1500)));
  EXPECT_FALSE(t.Saw(1, 101, false, at(1800)));  // a repeat: still its, never reported lost
  // The caller's turns, every 100 ms (a longer gap would be this process's own pause, forgiven).
  for (int ms = 1100; ms < 3700; ms += 100)
    EXPECT_TRUE(t.Apply(std::vector<Event>{}, at(ms)).empty()) << ms;
  EXPECT_TRUE(t.Apply(std::vector<Event>{}, at(3700)).empty());
  EXPECT_TRUE(t.live(1, at(3700)));
  EXPECT_EQ(t.Apply(std::vector<Event>{}, at(3800)), std::vector<int>{1});  // 2 s silent: lost
  EXPECT_TRUE(t.Apply(std::vector<Event>{}, at(3900)).empty());             // reported once
  EXPECT_FALSE(t.live(1, at(3900)));
  EXPECT_TRUE(t.Saw(1, 101, false, at(4000)));  // it spoke again: back
  EXPECT_TRUE(t.live(2, at(9000)));             // never lapsed: live however long it is silent
  // An expected writer (after a restart) has no quiet: not heard by the grace's end, it is lost.
  BasicLivenessTracker<int> r(1, std::chrono::milliseconds(2000));
  r.Expect(1, 101);
  EXPECT_EQ(r.MarkUnseenLost(), std::vector<int>{1});
}

// On real participants: a participant that left is no longer alive; one that is there is.
TEST(Participant, AliveFollowsDiscovery) {
  Participant b(TestDomain(), "test-reader");
  Notifier n;
  Reader<msg::ClockPubSubType> r(b, TopicName(), qos::Clock(), &n);
  eprosima::fastdds::dds::InstanceHandle_t writer;
  {
    Participant a(TestDomain(), "test-writer");
    Writer<msg::ClockPubSubType> w(a, TopicName(), qos::Clock());
    ASSERT_TRUE(WaitUntil(n, [&] { return r.matched() > 0; }));
    w.Write(ToMsg(ClockData{}));
    ASSERT_TRUE(WaitUntil(n, [&] {
      for (auto& s : r.Drain()) writer = s.publication;
      return writer != eprosima::fastdds::dds::InstanceHandle_t();
    }));
    EXPECT_TRUE(b.Alive(writer));
    EXPECT_TRUE(b.Alive(w.handle()));
  }
  EXPECT_TRUE(WaitUntil(n, [&] { return !b.Alive(writer); }));
}

// After a restart the log's writers are expected: only their participants speak for their
// drones; one confirmed by a sample stays, one not heard by the end of the grace is lost.
TEST(Liveness, ExpectedWritersHoldTheirDronesUntilTheGraceEnds) {
  auto same = [](int a, int b) { return a / 100 == b / 100; };
  BasicLivenessTracker<int> t(2);
  t.Expect(1, 101);
  t.Expect(2, 202);
  EXPECT_FALSE(t.SpeaksFor(1, 901, same));  // a peer present at the restart
  EXPECT_TRUE(t.SpeaksFor(1, 102, same));
  EXPECT_FALSE(t.heard_live(1));
  EXPECT_FALSE(t.Saw(1, 101));  // agent 1 confirms
  EXPECT_TRUE(t.heard_live(1));
  EXPECT_EQ(t.MarkUnseenLost(), std::vector<int>{2});  // agent 2 died while we were down
  EXPECT_TRUE(t.live(1));
  EXPECT_FALSE(t.live(2));
  EXPECT_TRUE(t.SpeaksFor(2, 301, same));  // its restarted agent may take it
}

TEST(Liveness, AfterARestartUnseenDronesAreLostOnceTheGraceEnds) {
  BasicLivenessTracker<int> t(4);
  t.Saw(1, 11);
  t.Saw(3, 13);
  EXPECT_EQ(t.live_count(), 4);
  EXPECT_EQ(t.MarkUnseenLost(), (std::vector<int>{2, 4}));
  EXPECT_EQ(t.live_count(), 2);
  EXPECT_TRUE(t.Saw(4, 14));  // it turns up after all: live again
  EXPECT_EQ(t.live_count(), 3);
}

// --dds-profiles: a profile named after a topic sets that topic's QoS; other topics keep the
// presets; vantage's own limits stay (data sharing off, limits sized to the profile's depth);
// samples still flow with the profile's QoS; a bad file is refused naming it.
TEST(Participant, XmlProfilesNamedAfterATopicSetItsQos) {
  namespace fdds = eprosima::fastdds::dds;
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("vantage_prof_" + std::to_string(getpid())))
          .string();
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/profiles.xml";
  {
    std::ofstream out(file);
    out << R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="vantage/clock">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>5</depth></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
    </data_writer>
    <data_reader profile_name="vantage/clock">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos></topic>
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
)";
  }
  TransportOptions t;
  t.dds_profiles = file;
  Participant a(TestDomain(), "test-writer", t), b(TestDomain(), "test-reader", t);
  Notifier n;
  Writer<msg::ClockPubSubType> w(a, topic::kClock, qos::Lockstep());
  Reader<msg::ClockPubSubType> r(b, topic::kClock, qos::Lockstep(), &n);
  Writer<msg::ClockPubSubType> plain(a, "vantage_test/plain", qos::Lockstep());
  const fdds::DataWriterQos wq = w.qos();
  EXPECT_EQ(wq.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(wq.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(wq.history().depth, 5);
  EXPECT_EQ(wq.resource_limits().max_samples_per_instance, 5);
  EXPECT_EQ(wq.data_sharing().kind(), fdds::OFF);  // the profile's AUTOMATIC is not taken
  const fdds::DataReaderQos rq = r.qos();
  EXPECT_EQ(rq.reliability().kind, fdds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(rq.history().kind, fdds::KEEP_LAST_HISTORY_QOS);  // keep-all is bounded as keep-last
  const fdds::DataWriterQos pq = plain.qos();
  EXPECT_EQ(pq.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(pq.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(pq.history().depth, qos::kLockstepDepth);
  ASSERT_TRUE(WaitUntil(n, [&] { return r.matched() > 0 && w.matched() > 0; }));
  std::vector<std::int64_t> got;
  for (std::int64_t k = 0; k < 50 && got.empty(); ++k) {
    msg::Clock c;
    c.tick(k);
    w.Write(c);
    WaitUntil(
        n,
        [&] {
          for (auto& sample : r.Drain()) got.push_back(sample.msg.tick());
          return !got.empty();
        },
        std::chrono::seconds(1));
  }
  EXPECT_FALSE(got.empty());
  std::ofstream(dir + "/bad.xml") << "<dds><profiles><data_writer";
  TransportOptions bad;
  bad.dds_profiles = dir + "/bad.xml";
  try {
    Participant c(TestDomain(), "test-bad", bad);
    FAIL() << "a broken profiles file was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--dds-profiles " + dir + "/bad.xml"), std::string::npos)
        << e.what();
  }
  // A profile vantage would not apply is refused, named, instead of being ignored.
  std::ofstream(dir + "/unprefixed.xml")
      << R"(<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>
<data_writer profile_name="pose"><qos><reliability><kind>RELIABLE</kind></reliability></qos>
</data_writer></profiles></dds>)";
  TransportOptions unprefixed;
  unprefixed.dds_profiles = dir + "/unprefixed.xml";
  try {
    Participant c(TestDomain(), "test-unprefixed", unprefixed);
    FAIL() << "a profile named after no topic was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(
                  dir + "/unprefixed.xml: <data_writer profile_name=\"pose\">: names no vantage "
                        "topic (did you mean vantage/pose?)"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Participant, XmlProfilesVantageWouldNotApplyAreNamed) {
  auto problem = [](const std::string& body) {
    return ProfileNamesProblem("<dds><profiles>" + body + "</profiles></dds>");
  };
  EXPECT_EQ(problem(R"(<data_writer profile_name="vantage/pose"/>)"
                    R"(<data_reader  profile_name = 'vantage/metrics' is_default_profile="false"/>)"
                    R"(<!-- <data_writer profile_name="old"/> -->)"
                    R"(<transport_descriptors/>)"),
            "");
  for (const std::string& t : topic::kAll) {
    EXPECT_EQ(problem("<subscriber profile_name=\"" + t + "\"/>"), "") << t;
  }
  EXPECT_NE(problem(R"(<data_reader profile_name="metrics"/>)")
                .find("<data_reader profile_name=\"metrics\">: names no vantage topic (did you "
                      "mean vantage/metrics?); a topic's profile is named after it: "
                      "vantage/mission, vantage/clock"),
            std::string::npos);
  EXPECT_NE(problem(R"(<publisher profile_name="rt/vantage/pose"/>)")
                .find("(did you mean vantage/pose?)"),
            std::string::npos);
  const std::string none = problem(R"(<data_writer profile_name="vantage/nothing"/>)");
  EXPECT_NE(none.find("names no vantage topic;"), std::string::npos) << none;
  EXPECT_NE(problem(R"(<participant profile_name="mine"><rtps/></participant>)")
                .find("<participant profile_name=\"mine\">: vantage does not apply participant "
                      "profiles"),
            std::string::npos);
  EXPECT_NE(problem(R"(<topic profile_name="t"/>)").find("does not apply topic profiles"),
            std::string::npos);
}

// --ros2-names: a subscriber that is not vantage's - plain Fast DDS, knowing only the ROS 2 names
// (rt/vantage/metrics, vantage::msg::dds_::Metrics_) and the mission's partition - gets vantage's
// samples; one that asks for vantage's own names gets nothing.
TEST(Participant, Ros2NamesReachASubscriberThatUsesThem) {
  namespace fdds = eprosima::fastdds::dds;
  EXPECT_EQ(Ros2TypeName("vantage::msg::Metrics"), "vantage::msg::dds_::Metrics_");
  TransportOptions t;
  t.mission_id = "ros2test";
  t.ros2_names = true;
  Participant a(TestDomain(), "test-writer", t);
  Writer<msg::MetricsPubSubType> w(a, topic::kMetrics,
                                   qos::Mission());  // reliable, transient local

  // The outsider: loopback only, like every participant of the tests.
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* raw =
      factory->create_participant(TestDomain(), test_support::LoopbackParticipantQos("outsider"));
  ASSERT_NE(raw, nullptr);
  fdds::TypeSupport type(new msg::MetricsPubSubType());
  type->setName("vantage::msg::dds_::Metrics_");
  ASSERT_EQ(type.register_type(raw), ReturnCode_t::RETCODE_OK);
  fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
  sq.partition().push_back("ros2test");
  fdds::Subscriber* sub = raw->create_subscriber(sq);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.data_sharing().off();
  fdds::DataReader* ros = sub->create_datareader(
      raw->create_topic("rt/vantage/metrics", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT), rq);
  fdds::TypeSupport plain_type(new msg::MetricsPubSubType());
  ASSERT_EQ(plain_type.register_type(raw), ReturnCode_t::RETCODE_OK);
  fdds::DataReader* plain = sub->create_datareader(
      raw->create_topic("vantage/metrics", plain_type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
      rq);
  ASSERT_NE(ros, nullptr);
  ASSERT_NE(plain, nullptr);
  msg::Metrics m;
  m.tick(42);
  m.j_ratio(0.25);
  const auto end = Clock::now() + std::chrono::seconds(10);
  bool got = false;
  while (!got && Clock::now() < end) {
    w.Write(m);
    msg::Metrics in;
    fdds::SampleInfo info;
    if (ros->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
      EXPECT_EQ(in.tick(), 42);
      EXPECT_EQ(in.j_ratio(), 0.25);
      got = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(got) << "the ROS 2-named reader got nothing";
  msg::Metrics in;
  fdds::SampleInfo info;
  EXPECT_NE(plain->take_next_sample(&in, &info), ReturnCode_t::RETCODE_OK)
      << "vantage's plain name still carried data";
  raw->delete_contained_entities();
  factory->delete_participant(raw);
  TransportOptions secure = t;
  secure.pki_dir = "/nonexistent";
  EXPECT_THROW(Participant(TestDomain(), "test-secure", secure), std::invalid_argument);
}

}  // namespace
}  // namespace vantage::dds
