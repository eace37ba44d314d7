// A filter between the UDP socket and Fast DDS: a datagram that claims a participant from a
// socket other than that participant's is dropped (Admit, "Who may speak for a participant"
// below), and GAP submessages that claim sequence numbers their writer has never used are turned
// into PAD submessages before Fast DDS parses the datagram.
//
// Why: RTPS has no authentication of clear submessages, and Fast DDS 2.9.1 accepts them even on
// protected topics. A GAP forged for a writer's *future* sequence numbers makes the reader skip
// every later sample of that writer (the lockstep's repair renews the writer, common/repair.hpp),
// and a *wide* one is a denial of service besides: Fast DDS walks the range one sequence number
// at a time under the reader's lock, ~2.3 µs each (tests/bench/gap_cost_bench: 1..10⁶ holds the
// reader, and every sample arriving on its socket, for 2.2 s; 1..3·10⁶ for 6–7 s).
//
// The rule. A real writer sends a GAP only for sequence numbers it has used; so the guard keeps,
// for every writer (GUID prefix of the message's source, writer entity id), the highest sequence
// number it has been seen to use here — a DATA or DATA_FRAG's writerSN, a HEARTBEAT's lastSN —
// and a GAP whose last sequence number (gapList.base − 1, or the last bit of its set) lies beyond
// it is PADded. A GAP of a writer never seen is PADded too: the writer sends it again after the
// reader's next ACKNACK, by which time its HEARTBEAT has come. A forger can still raise a writer's
// highest by forging a HEARTBEAT or a DATA of its own, so the rise per submessage is bounded:
// at most kMaxAdvance beyond the highest already known (a real writer that wrote more than that
// while this host heard nothing of it, a cut link, is caught up with by its next submessages: a
// DATA passes untouched whatever its number; only the GAP waits). A forged HEARTBEAT+GAP pair can
// so make a reader skip at most kMaxAdvance samples (which the repair then renews around) and
// costs it at most ~kMaxAdvance × 2.3 µs, instead of an unbounded time. The first submessage of
// a writer sets its highest to whatever it says (a forger who outruns the writer's first
// HEARTBEAT, a window of milliseconds after matching, is not caught).
//
// Who may speak for a participant. A forger needs no credentials to claim a participant's GUID
// prefix in an RTPS header: the prefixes are in the clear discovery data. It can then say, from
// its own UDP socket, anything that participant's writers could — a HEARTBEAT that makes the
// readers skip the writer's next samples (after every renewal of the writer, if it keeps at it),
// a DATA with the writer's next sequence number that the reader takes for the writer's own. So
// the guard also remembers which sources (IP address and UDP port) each participant speaks
// from. A Fast DDS participant sends everything from the sockets it bound at start, one per
// whitelisted interface, each datagram through each of them (UDPTransportInterface::send,
// 2.9.1): on one host (vantage's loopback whitelist) one source, across namespace hosts one per
// interface that reaches this host. Its announcements (DATA of its SPDP writer) come from them.
// The rule, for each prefix a datagram claims (its header's, each INFO_SRC's):
//   - never seen: the header's prefix is bound to the datagram's source;
//   - from a source it is bound to: passes;
//   - from another source: passes and takes the binding if the bound sources never announced
//     the participant and this datagram is its announcement (a forger that spoke first, to a
//     process that joined after the participant, is outranked by the participant's own
//     announcement, which follows within 0.25 s); passes and is added (up to kMaxSources) if it
//     is an announcement and the bound sources announced too (another interface of the
//     participant — or a forger replaying the announcement: then the forger is heard as before
//     this rule, and only the GAP bound and the renewal stand against it); is refused whole
//     otherwise, before Fast DDS reads it.
//   - A binding silent for kRebindAfter (a live participant announces itself every 0.25 s at
//     most) goes to the next source heard: a participant restarted with a fixed prefix.
// So a forger of GAPs, HEARTBEATs or DATA from a socket of its own is refused, whenever it
// starts, unless it forges the IP source (raw sockets, root) or replays the announcements.
// Bounded: kMaxParticipants prefixes; beyond it new ones pass unbound (as before this rule).
//
// What is not parsed is passed untouched: a datagram that is not RTPS, submessages of the
// security plugins (SEC_*, SRTPS_*: with --protect full every real submessage is inside them, so
// every clear GAP, all forged, is PADded), lengths that run past the datagram (Fast DDS refuses
// those itself).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace eprosima::fastdds::rtps {
struct TransportDescriptorInterface;
}

namespace vantage::dds {

class SubmessageGuard {
 public:
  /// Largest rise of a writer's highest sequence number that one submessage may cause.
  static constexpr std::int64_t kMaxAdvance = 1 << 14;
  /// Writers remembered; beyond it the table starts again (a flood of invented GUIDs costs
  /// only the delay of some real GAPs until their writers speak again).
  static constexpr std::size_t kMaxWriters = 1 << 16;

  /// Reads the datagram, learns from it, and returns the byte offsets of the GAP submessages
  /// to turn into PADs (empty: pass it on as it is).
  std::vector<std::size_t> Inspect(const std::uint8_t* data, std::size_t size);
  /// Inspect, and PAD the offending submessages in place; true when anything was changed.
  bool Filter(std::uint8_t* data, std::size_t size);
  /// Turns the submessages at `offsets` (from Inspect) into PADs.
  static void Pad(std::uint8_t* data, const std::vector<std::size_t>& offsets);
  /// GAP submessages PADded so far.
  std::uint64_t padded() const { return padded_.load(); }

  /// Where a datagram came from (Fast DDS's Locator_t: address, IPv4 in its last 4 bytes; port).
  struct Source {
    std::array<std::uint8_t, 16> address{};
    std::uint32_t port = 0;
    bool operator==(const Source& o) const { return port == o.port && address == o.address; }
  };
  /// Participants (GUID prefixes) bound to a source at most; beyond it new ones pass unbound.
  static constexpr std::size_t kMaxParticipants = 1 << 14;
  /// A binding silent this long is handed to the next source that claims the prefix.
  static constexpr std::chrono::seconds kRebindAfter{5};
  /// Sources one participant may announce itself from (one per interface it sends on).
  static constexpr std::size_t kMaxSources = 4;
  /// Whether the datagram may pass: every participant it claims to speak for (its header's GUID
  /// prefix, each INFO_SRC's) speaks from `from`, or is bound to no source yet. The header's
  /// prefix, first seen, is bound to `from`. Not RTPS: passes.
  bool Admit(const std::uint8_t* data, std::size_t size, const Source& from,
             std::chrono::steady_clock::time_point now = std::chrono::steady_clock::now());
  /// Datagrams Admit refused so far.
  std::uint64_t refused() const { return refused_.load(); }

 private:
  using WriterKey = std::array<std::uint8_t, 16>;  // GUID prefix + entity id
  struct KeyHash {
    std::size_t operator()(const WriterKey& k) const noexcept;
  };
  void Saw(const WriterKey& w, std::int64_t sn);  // under mutex_

  using Prefix = std::array<std::uint8_t, 12>;
  struct PrefixHash {
    std::size_t operator()(const Prefix& k) const noexcept;
  };

  std::mutex mutex_;
  std::unordered_map<WriterKey, std::int64_t, KeyHash> highest_;
  struct Bound {
    std::vector<Source> allowed;  // the sockets the participant speaks from
    bool announced = false;       // one of them sent the participant's announcement
    std::chrono::steady_clock::time_point heard;
  };
  std::unordered_map<Prefix, Bound, PrefixHash> sources_;  // under mutex_
  std::atomic<std::uint64_t> padded_{0};
  std::atomic<std::uint64_t> refused_{0};
};

/// `low` (the UDP transport) wrapped in a Fast DDS ChainingTransport that runs every received
/// datagram through a SubmessageGuard of its own (Admit, then Inspect) and sends untouched. It
/// logs the first PADded GAP and then every 100th, and the first datagram refused and then at
/// most one line a second.
std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> GuardedTransport(
    std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> low);

}  // namespace vantage::dds
