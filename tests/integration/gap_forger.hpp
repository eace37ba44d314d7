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

#include <array>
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
#include <vector>

#include "tests/loopback_participant.hpp"

namespace vantage::testing {

// A forger of RTPS GAP submessages, as any host on the network can send them: the GUIDs and
// locators are in the clear discovery data, which this passive participant only listens to.
class GapForger : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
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
  /// campaign's RTPS forger: vantage-intruder --as gap-forger). Returns the datagrams sent.
  int ForgeForEveryone(const std::string& prefix, std::uint32_t gap_base,
                       std::uint32_t heartbeat_first) {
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
      sent += Forge(from, topics, to, gap_base);
      sent += ForgeHeartbeat(from, topics, to, heartbeat_first);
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
  template <typename Build>
  int Send(const std::string& from, const std::set<std::string>& topics,
           const std::set<std::string>& to, Build&& build) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int sock = socket(AF_INET, SOCK_DGRAM, 0);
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
        for (std::uint16_t port : ports_[prefix]) {
          sockaddr_in a{};
          a.sin_family = AF_INET;
          a.sin_port = htons(port);
          a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
          sent += sendto(sock, m.data(), m.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a) ==
                  static_cast<ssize_t>(m.size());
        }
      }
    }
    close(sock);
    return sent;
  }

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
