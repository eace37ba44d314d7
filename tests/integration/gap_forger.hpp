// A forger of RTPS GAP submessages for the tests and gap_cost_bench: what any host that sees the
// clear discovery traffic can send, from a plain UDP socket.
#pragma once

#include <arpa/inet.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastrtps/utils/IPLocator.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/loopback_participant.hpp"

namespace vantage::testing {

// A forger of RTPS GAP submessages, as any host on the network can send them: the GUIDs and
// locators are in the clear discovery data, which this passive participant only listens to.
class GapForger : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  // One socket for every forgery: they all come from one source, as an attacker's would.
  GapForger() : sock_(socket(AF_INET, SOCK_DGRAM, 0)) {}
  ~GapForger() override {
    listening_ = false;
    if (listener_.joinable()) listener_.join();
    if (capture_ >= 0) close(capture_);
    close(sock_);
  }
  /// Binds 127.0.0.1 at the metatraffic port of participant id `pid` on `domain` (RTPS's
  /// well-known ports: 7400 + 250 × domain + 10 + 2 × pid), one that no participant of the
  /// test uses but that every participant announces itself to (its initial peers), and keeps
  /// each participant's last announcement datagram, as heard: what any unprivileged user on
  /// the host can do. False when the port cannot be bound.
  bool Capture(int domain, int pid = 63) {
    capture_ = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(7400 + 250 * domain + 10 + 2 * pid));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(capture_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return false;
    timeval tv{0, 100000};
    setsockopt(capture_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    listening_ = true;
    listener_ = std::thread([this] {
      std::vector<unsigned char> buf(65536);
      while (listening_) {
        const ssize_t n = recv(capture_, buf.data(), buf.size(), 0);
        static constexpr unsigned char kSpdpWriter[4] = {0x00, 0x01, 0x00, 0xc2};
        if (n < 20 || std::memcmp(buf.data(), "RTPS", 4) != 0 ||
            std::search(buf.begin(), buf.begin() + n, kSpdpWriter, kSpdpWriter + 4) ==
                buf.begin() + n)
          continue;  // not an announcement
        Prefix p;
        std::memcpy(p.data(), buf.data() + 8, 12);
        std::lock_guard<std::mutex> lock(mutex_);
        heard_[p].assign(buf.begin(), buf.begin() + n);
      }
    });
    return true;
  }
  GapForger(const GapForger&) = delete;
  GapForger& operator=(const GapForger&) = delete;
  using Prefix = std::array<unsigned char, 12>;
  struct Endpoint {
    Prefix prefix;
    std::array<unsigned char, 4> entity;
    std::string topic;
  };
  void on_participant_discovery(
      eprosima::fastdds::dds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Prefix p;
    std::memcpy(p.data(), info.info.m_guid.guidPrefix.value, 12);
    names_[p] = info.info.m_participantName.to_string();
    departures_[names_[p]] = info.status;
    for (const auto& loc : info.info.default_locators.unicast) {
      if (loc.kind == LOCATOR_KIND_UDPv4) ports_[p].push_back(static_cast<std::uint16_t>(loc.port));
    }
  }
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Endpoint e;
    std::memcpy(e.prefix.data(), info.info.guid().guidPrefix.value, 12);
    std::memcpy(e.entity.data(), info.info.guid().entityId.value, 4);
    e.topic = info.info.topicName().to_string();
    writers_.push_back(e);
  }
  /// How each participant (by name) was last reported: discovered, removed (it said goodbye) or
  /// dropped (its lease lapsed).
  std::map<std::string, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS>
  departures() {
    std::lock_guard<std::mutex> lock(mutex_);
    return departures_;
  }
  /// Sends, to every participant named in `to`, a GAP declaring sequence numbers 1 .. base − 1 of
  /// every writer of `from` on `topics` irrelevant. Returns the number of datagrams sent.
  int Forge(const std::string& from, const std::set<std::string>& topics,
            const std::set<std::string>& to, std::uint32_t base) {
    return Send(from, topics, to, [&](std::vector<unsigned char>& m, const auto& u32) {
      m.insert(m.end(), {0x08, 0x01, 28, 0});  // GAP, little endian, 28 octets
      m.insert(m.end(), {0, 0, 0, 0});         // readerId: unknown (every reader of the writer)
      return [&, u32](const std::array<unsigned char, 4>& entity) {
        m.insert(m.end(), entity.begin(), entity.end());
        u32(0), u32(1);     // gapStart = 1
        u32(0), u32(base);  // gapList.base: 1 .. base − 1 irrelevant
        u32(0);             // numBits
      };
    });
  }
  /// Forges, for every writer of every participant whose name starts with `prefix`, a GAP for
  /// 1 .. gap_base − 1 and a HEARTBEAT at `heartbeat_first` to every other such participant (the
  /// campaign's RTPS forger: vantage-intruder --as gap-forger), after the participant's
  /// announcement when `announce`. Returns the datagrams sent.
  int ForgeForEveryone(const std::string& prefix, std::uint32_t gap_base,
                       std::uint32_t heartbeat_first, bool announce = false) {
    std::set<std::string> names, topics;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [p, name] : names_)
        if (name.rfind(prefix, 0) == 0) names.insert(name);
      for (const Endpoint& w : writers_) topics.insert(w.topic);
    }
    int sent = 0;
    for (const std::string& from : names) {
      std::set<std::string> to = names;
      to.erase(from);
      if (announce) sent += Announce(from, to);
      sent += Forge(from, topics, to, gap_base);
      sent += ForgeHeartbeat(from, topics, to, heartbeat_first);
    }
    return sent;
  }
  /// Adds `n` guessed writers of the participant named `from` under the topic name `topic`:
  /// user entity ids 1..n of both kinds (0x02 no key, 0x03 keyed; Fast DDS numbers its entities
  /// in order). What a forger does when discovery is encrypted (--secure) and it cannot read the
  /// writers' GUIDs. Returns the writers added (0 while `from` is not yet discovered).
  int Guess(const std::string& from, int n, const std::string& topic) {
    std::lock_guard<std::mutex> lock(mutex_);
    int added = 0;
    for (const auto& [prefix, name] : names_) {
      if (name != from) continue;
      for (int k = 1; k <= n; ++k) {
        for (unsigned char kind : {0x02, 0x03}) {
          writers_.push_back(
              {prefix,
               {static_cast<unsigned char>(k >> 16), static_cast<unsigned char>(k >> 8),
                static_cast<unsigned char>(k), kind},
               topic});
          ++added;
        }
      }
    }
    return added;
  }
  /// Replays, to every participant named in `to`, the last announcement of `from` heard by
  /// Capture, as it was, from this forger's socket: the guard then takes the socket for another
  /// of `from`'s (rtps_guard.hpp: it cannot tell a replay from a second interface); Fast DDS
  /// takes the copy for the duplicate it is. Returns the datagrams sent (0 before one is heard).
  int Announce(const std::string& from, const std::set<std::string>& to) {
    std::lock_guard<std::mutex> lock(mutex_);
    int sent = 0;
    for (const auto& [prefix, name] : names_) {
      const auto heard = heard_.find(prefix);
      if (name != from || heard == heard_.end()) continue;
      for (const auto& [dst, dst_name] : names_)
        if (to.count(dst_name)) sent += SendTo(heard->second, ports_[dst]);
    }
    return sent;
  }
  /// Announces `count` invented participants (numbered from `first`) to every participant whose
  /// name starts with `to_prefix`, at its metatraffic port (its user port − 1, RTPS's
  /// well-known layout), from this forger's one socket: each a copy of the last announcement
  /// Capture heard, its GUID prefix replaced wherever it stands, so every one is a well-formed
  /// participant of the mission that Fast DDS would take in (a proxy, endpoint exchange, a
  /// lease). Returns the datagrams sent (0 before an announcement is heard).
  int FloodParticipants(const std::string& to_prefix, std::uint32_t first, std::uint32_t count) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (heard_.empty()) return 0;
    auto copied = heard_.begin();  // one of the named participants', if one is heard
    for (auto it = heard_.begin(); it != heard_.end(); ++it)
      if (names_[it->first].rfind(to_prefix, 0) == 0) copied = it;
    const auto& [real, announcement] = *copied;
    std::vector<std::uint16_t> ports;
    for (const auto& [prefix, name] : names_) {
      if (name.rfind(to_prefix, 0) != 0) continue;
      for (std::uint16_t port : ports_[prefix])
        ports.push_back(static_cast<std::uint16_t>(port - 1));
    }
    int sent = 0;
    std::vector<unsigned char> m;
    for (std::uint32_t i = first; i < first + count; ++i) {
      Prefix fake = {0x01, 0x0f, 0xfa, 0xce};  // apart from Fast DDS's (vendor, host, pid)
      for (int k = 0; k < 4; ++k) fake[4 + k] = static_cast<unsigned char>(i >> (8 * k));
      m = announcement;
      for (auto at = m.begin();
           (at = std::search(at, m.end(), real.begin(), real.end())) != m.end();)
        at = std::copy(fake.begin(), fake.end(), at);
      sent += SendTo(m, ports);
    }
    return sent;
  }
  /// Sends a HEARTBEAT claiming that every writer of `from` on `topics` holds only sequence
  /// number `first` (firstSN = lastSN = first, the largest count): the readers take every earlier
  /// one for lost and skip what the writer sends below it. Returns the number of datagrams sent.
  int ForgeHeartbeat(const std::string& from, const std::set<std::string>& topics,
                     const std::set<std::string>& to, std::uint32_t first) {
    return Send(from, topics, to, [&](std::vector<unsigned char>& m, const auto& u32) {
      m.insert(m.end(), {0x07, 0x01 | 0x02, 28, 0});  // HEARTBEAT, little endian, final, 28 octets
      m.insert(m.end(), {0, 0, 0, 0});                // readerId: unknown
      return [&, u32](const std::array<unsigned char, 4>& entity) {
        m.insert(m.end(), entity.begin(), entity.end());
        u32(0), u32(first);  // firstSN
        u32(0), u32(first);  // lastSN
        u32(0x7fffffff);     // count: above any the writer has sent
      };
    });
  }

 private:
  // One datagram per (writer of `from` on `topics`, port of a participant named in `to`): the
  // RTPS header claiming the writer's participant, INFO_DST, then the submessage `build` makes.
  int SendTo(const std::vector<unsigned char>& m, const std::vector<std::uint16_t>& ports) {
    int sent = 0;
    for (std::uint16_t port : ports) {
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(port);
      a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      sent += sendto(sock_, m.data(), m.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a) ==
              static_cast<ssize_t>(m.size());
    }
    return sent;
  }
  template <typename Build>
  int Send(const std::string& from, const std::set<std::string>& topics,
           const std::set<std::string>& to, Build&& build) {
    std::lock_guard<std::mutex> lock(mutex_);
    int sent = 0;
    for (const Endpoint& w : writers_) {
      if (names_[w.prefix] != from || !topics.count(w.topic)) continue;
      for (const auto& [prefix, name] : names_) {
        if (!to.count(name)) continue;
        std::vector<unsigned char> m = {'R', 'T', 'P', 'S', 2, 3, 0x01, 0x0f};
        m.insert(m.end(), w.prefix.begin(), w.prefix.end());  // the writer's participant, claimed
        m.insert(m.end(), {0x0e, 0x01, 12, 0});               // INFO_DST
        m.insert(m.end(), prefix.begin(), prefix.end());
        auto u32 = [&m](std::uint32_t v) {
          for (int b = 0; b < 4; ++b) m.push_back(static_cast<unsigned char>(v >> (8 * b)));
        };
        build(m, u32)(w.entity);
        sent += SendTo(m, ports_[prefix]);
      }
    }
    return sent;
  }

  const int sock_;
  int capture_ = -1;
  std::atomic<bool> listening_{false};
  std::thread listener_;
  std::map<Prefix, std::vector<unsigned char>> heard_;  // each participant's last announcement
  std::mutex mutex_;
  std::map<Prefix, std::string> names_;
  std::map<Prefix, std::vector<std::uint16_t>> ports_;
  std::vector<Endpoint> writers_;
  std::map<std::string, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS>
      departures_;
};

/// A plain Fast DDS participant named `name` on `domain`, loopback only (as the missions of the
/// tests), with `forger` as its listener: how the forger learns GUIDs and ports. Null on failure.
inline eprosima::fastdds::dds::DomainParticipant* JoinAsListener(int domain,
                                                                 const std::string& name,
                                                                 GapForger* forger) {
  namespace fdds = eprosima::fastdds::dds;
  return fdds::DomainParticipantFactory::get_instance()->create_participant(
      domain, test_support::LoopbackParticipantQos(name), forger, fdds::StatusMask::none());
}

}  // namespace vantage::testing
